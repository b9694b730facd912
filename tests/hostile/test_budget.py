"""The run budget (hisnet/run/budget.py) against closed forms: the memory of the samples, the wheel-hop
time scale sqrt(m/k) of a corner whose tyre dominates, and the fewest steps that a step bound
implies; plausibility warnings name the key and its line."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import hisnet
from hisnet.run.budget import estimate
from hisnet.run.solve import SolverOptions

from .corpus import HALFCAR, SMALL


def test_memory_is_samples_times_states_times_8_bytes_three_times():
    system = hisnet.assemble(hisnet.load(SMALL))
    scenario = system.circuit.scenario("roll")
    b = estimate(system, scenario, SolverOptions.from_circuit(system.circuit), memory=1e12)
    samples = round(0.05 / 1e-3) + 2  # both ends and one for a final partial interval
    assert b.bytes == pytest.approx(3 * samples * system.n_states * 8)
    assert not b.errors
    small = estimate(system, scenario, SolverOptions.from_circuit(system.circuit), memory=b.bytes / 2)
    (err,) = small.errors
    assert "GiB" in err.message or "MiB" in err.message
    assert err.path == "scenarios.roll.output_interval" and err.line is not None


def test_a_stiff_tyre_gives_its_sqrt_m_over_k_and_the_steps_it_forces():
    k = 1e15
    circuit = hisnet.load(SMALL, overrides={"vehicle.corners.left.tyre_stiffness": f"{k} N/m"})
    system = hisnet.assemble(circuit)
    scenario = circuit.scenario("roll")
    opts = SolverOptions.from_circuit(circuit)
    b = estimate(system, scenario, opts)
    tau = math.sqrt(50.0 / (k + 20e3))  # the wheel on its tyre: the body hardly moves at this frequency
    assert b.time_scale == pytest.approx(tau, rel=1e-6)
    assert b.steps == pytest.approx(0.05 * opts.steps_per_cycle / (2 * math.pi * tau), rel=1e-6)
    paths = [w.path for w in b.warnings]
    assert "vehicle.corners.left.tyre_stiffness" in paths
    assert all(w.line is not None for w in b.warnings)


def test_the_shipped_cars_run_within_budget_without_warnings():
    for path in (HALFCAR, HALFCAR.with_name("fullcar.yaml")):
        system = hisnet.assemble(hisnet.load(path))
        opts = SolverOptions.from_circuit(system.circuit)
        for scenario in system.circuit.scenarios.values():
            b = estimate(system, scenario, opts)
            assert not b.errors and not b.warnings, [i.format() for i in b.errors + b.warnings]
            assert b.steps < 1e5


@pytest.mark.parametrize(
    ("old", "new", "path"),
    [
        ("bore: 28 mm ", "bore: 28 furlongs ", "cylinders.left.bore"),
        ("stroke: 200 mm ", "stroke: 200 m ", "cylinders.left.stroke"),
        ("length: 1.5 m,", "length: 1.5 km,", "edges.line_1b.length"),
        ("precharge_volume: 200 ml ", "precharge_volume: 200 l ", "nodes.acc1.precharge_volume"),
    ],
)
def test_an_absurd_size_is_warned_at_its_key_and_line(old, new, path):
    text = HALFCAR.read_text()
    assert old in text
    bad = text.replace(old, new, 1)
    circuit = hisnet.loads(bad, file="halfcar.yaml")
    found = [w for w in circuit.warnings if w.path == path and w.kind == "plausibility"]
    assert found, [w.format() for w in circuit.warnings]
    line = next(i for i, ln in enumerate(bad.splitlines(), 1) if new.strip() in ln)
    assert found[0].line == line and found[0].file == "halfcar.yaml"


def test_the_shipped_circuits_are_plausible():
    for path in sorted(HALFCAR.parent.glob("*.yaml")):
        assert not [w for w in hisnet.load(path).warnings if w.kind == "plausibility"], path


NODE_ON_AN_ORIFICE = """
name: node_on_an_orifice
fluid: {density: 870 kg/m^3, viscosity: 10 mPa*s, bulk_modulus: BULK, bulk_modulus_slope: 0, air_fraction: 0}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
    right: {y: -0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
nodes:
  tank: {type: reservoir, pressure: 2 MPa}
  cell: {type: junction, volume: 1 l}
edges:
  hole: {type: orifice, from: tank, to: cell, diameter: 1 mm, discharge_coefficient: 0.7, transition_pressure: 5 kPa}
initial: {pressure: 2 MPa}
scenarios:
  rest: {end_time: 0.01 s, output_interval: 1 ms}
"""


def _node_on_an_orifice(tmp_path, bulk: str):
    path = tmp_path / "cell.yaml"
    path.write_text(NODE_ON_AN_ORIFICE.replace("BULK", bulk))
    return hisnet.assemble(hisnet.load(path))


def test_the_hydraulic_time_scale_of_a_node_on_an_orifice_is_its_compliance_over_the_conductance(tmp_path):
    """A 1 l node of liquid (bulk modulus beta, no air) behind an orifice from a reservoir at its own
    pressure relaxes at G0*beta/V, where G0 = Cd*A*sqrt(2/rho)/sqrt(dp_t) is the orifice's
    conductance at zero drop (its regularised root's slope there)."""
    from hisnet.run.budget import hydraulic_time_scale

    for beta in (1.4e9, 1e13):
        system = _node_on_an_orifice(tmp_path, f"{beta:g} Pa")
        tau, node = hydraulic_time_scale(system)
        rho = float(system.fluid.rho(np.array([2e6]))[0])
        g0 = 0.7 * math.pi * 1e-3**2 / 4 * math.sqrt(2.0 / rho) / math.sqrt(5e3)
        assert node == "cell"
        assert tau == pytest.approx(1e-3 / (g0 * beta), rel=1e-3)


def test_a_near_rigid_fluid_is_refused_before_the_run_and_air_makes_it_compliant():
    """The air-free half car at 1e15 Pa (its stiffest node 1.5e-10 s) is refused with the time
    scale, the node and what to change, at fluid.bulk_modulus's line; at 1e13 Pa (1.5e-8 s) it is
    warned of; with the shipped 0.2 % of entrained air the same liquid is no stiffer than oil, and
    nothing is said."""
    opts = SolverOptions()

    def budget(bulk, air):
        circuit = hisnet.load(HALFCAR, overrides={"fluid.bulk_modulus": bulk, "fluid.air_fraction": air})
        system = hisnet.assemble(circuit)
        return estimate(system, circuit.scenario("roll_50kNm"), opts)

    def scale(message):
        return float(re.search(r"hydraulic time scale is ([0-9.e+-]+) s", message).group(1))

    (err,) = budget("1e15 Pa", 0).errors
    assert err.path == "fluid.bulk_modulus" and err.line is not None
    assert scale(err.message) == pytest.approx(1.5e-10, rel=0.05) and "node left_bottom" in err.message
    assert "air_fraction" in err.hint
    slow = budget("1e13 Pa", 0)
    assert not slow.errors
    assert [pytest.approx(1.5e-8, rel=0.05)] == [scale(w.message) for w in slow.warnings if "hydraulic" in w.message]
    aerated = budget("1e15 Pa", 0.002)
    assert not aerated.errors and not any("hydraulic" in w.message for w in aerated.warnings)
