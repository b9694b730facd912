"""Physics invariants of the assembled half-car: fluid mass, and energy of a passive system.

Formulation (hisnet.assembly.system): node pressures follow from the fluid mass m = V/v(p) with a density
exactly consistent with beta(p), and edges carry mass flows (divided by a constant reference
density). The fluid mass of each closed circuit is therefore conserved to solver tolerance, not
merely to O(dp/beta). Pipe momentum is written on enthalpy differences, spools sweep fluid volume
as they move, so the total stored energy (mechanical, fluid compression, walls, gas, fluid
kinetic, spools) changes only by the work of the external load and the (non-negative)
dissipation. The steady flow-force model of the spools is the one non-conservative term; it is
switched off where the energy balance is checked exactly. Every check runs twice: with the spools'
dynamics, and with every spool quasi-static (no states, no stored energy: its valve only dissipates,
whatever its flow force).
"""

import numpy as np
import pytest

import hisnet
from hisnet.run.solve import SolverOptions, integrate_scenario

SPOOLS = [
    f"edges.{v}.{d}"
    for v in ("v_left_top", "v_right_top", "v_left_bottom", "v_right_bottom", "v_acc1", "v_acc2")
    for d in ("forward", "reverse")
]
NO_FLOW_FORCE = {f"{s}.flow_force_coefficient": 0 for s in SPOOLS}
QUASI_STATIC = {f"{s}.model": "quasi_static" for s in SPOOLS}


@pytest.fixture(scope="module", params=["dynamic", "quasi_static"])
def run(halfcar_path, request):
    circuit = hisnet.load(halfcar_path, overrides=NO_FLOW_FORCE if request.param == "dynamic" else QUASI_STATIC)
    system = hisnet.assemble(circuit)
    scenario = circuit.scenario("roll_50kNm")
    scenario.end_time = 0.25
    scenario.output_interval = 2.5e-4
    t, Y, stats = integrate_scenario(system, scenario, SolverOptions(rtol=1e-7, atol_scale=1e-8))
    assert stats.success
    return system, scenario, t, Y


def test_fluid_mass_of_each_closed_circuit_is_conserved(run):
    system, _, t, Y = run
    mass = np.array([system.fluid_mass(y) for y in Y])
    assert mass.shape[1] == 2  # two fluid circuits
    # pressures swing by several MPa: a volume-flow model would drift by ~dp/beta ~ 3e-3
    rel = np.abs(mass / mass[0] - 1.0).max()
    assert rel < 1e-6, rel
    p = system.pressures(Y)
    assert p.max() - p.min() > 3e6  # the run really did compress the fluid


def test_energy_never_rises_once_the_pulse_has_ended(run):
    system, scenario, t, Y = run
    energy = np.array([system.energy(y)["total"] for y in Y])
    after = t >= 0.11
    e = energy[after]
    rises = np.diff(e)
    assert rises.max() <= 1e-6 * e[0], rises.max()
    assert e[-1] < 0.8 * e[0]  # the valves and dampers really dissipate


def test_energy_balance_is_exact_work_in_minus_dissipation(run):
    """E(t) - E(0) = integral of (load power - dissipation) dt, dissipation >= 0 everywhere."""
    system, scenario, t, Y = run
    energy = np.array([system.energy(y)["total"] for y in Y])
    n = system.mech.n
    pw = []
    for tk, y in zip(t, Y):
        f_ext = scenario.generalised_loads(tk, n)
        pw.append(system.power(y, f_ext))
    dissipated = np.array([p["dissipated"] for p in pw])
    assert dissipated.min() >= -1e-12 * dissipated.max()  # non-negative up to rounding
    # the pulse's power is piecewise: integrate load power only inside the pulse samples
    load = scenario.loads[0]
    inside = (t >= load.start - 1e-12) & (t <= load.start + load.duration + 1e-12)
    roll_rate = Y[:, system.index("body.roll.dot")]
    work = np.trapezoid(load.value * roll_rate[inside], t[inside])
    lost = np.trapezoid(dissipated, t)
    assert work > 100.0  # the 50 kNm pulse puts in some 460 J
    balance = energy[-1] - energy[0] - (work - lost)
    assert abs(balance) < 2e-3 * work, (energy[-1] - energy[0], work, lost)
