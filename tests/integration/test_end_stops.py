"""Cylinder end stops: stiff, damped, passive contacts that only act beyond the stroke."""

from __future__ import annotations

import numpy as np
import pytest

import hisnet
from hisnet.results import Result
from hisnet.run.solve import SolverOptions, integrate_scenario

# One corner, one cylinder of +-10 mm travel, its top chamber behind an orifice to an accumulator;
# a 20 kN upward pulse on the body pulls the strut out to its rebound stop and the rebound after
# it drives it into the bump stop.
SHORT = """\
name: short_stroke
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1500 MPa}
vehicle:
  body: {mass: 300 kg, roll_inertia: 100 kg*m^2}
  corners:
    c: {y: 0 m, unsprung_mass: 40 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
cylinders:
  ram: {corner: c, bore: 30 mm, rod_diameter: 15 mm, stroke: 20 mm, dead_volume_top: 10 ml,
        dead_volume_bottom: 10 ml}
nodes:
  top: {type: chamber, cylinder: ram, side: top}
  j: {type: junction, volume: 2 ml}
  acc: {type: accumulator, precharge_pressure: 1 MPa, precharge_volume: 100 ml}
edges:
  o1: {type: orifice, from: top, to: j, diameter: 2 mm}
  o2: {type: orifice, from: j, to: acc, diameter: 2 mm}
initial: {pressure: 2 MPa}
scenarios:
  lift:
    end_time: 0.4 s
    output_interval: 0.2 ms
    loads: [{kind: bounce_force, value: 20 kN, start: 0.01 s, duration: 0.03 s}]
"""


@pytest.fixture(scope="module")
def run():
    circuit = hisnet.loads(SHORT, file="short.yaml")
    system = hisnet.assemble(circuit)
    scenario = circuit.scenario("lift")
    t, Y, stats = integrate_scenario(system, scenario, SolverOptions(rtol=1e-6, atol_scale=1e-7))
    assert stats.success, stats.message
    return system, scenario, t, Y, stats


def test_stops_hold_the_piston_within_a_fraction_of_a_millimetre(run):
    system, _, t, Y, _ = run
    bump, rebound = system.end_stop_penetration(Y[:, system.mq])
    assert rebound.max() > 1e-5 and bump.max() > 1e-5  # both stops were hit
    # 100 MN/m: the contact gives way by under a millimetre (54 kN), the 10 ml dead volumes (14 mm of
    # the top chamber's stroke) stay filled
    assert max(bump.max(), rebound.max()) < 1e-3


def test_stop_contacts_only_dissipate_and_the_energy_balance_closes(run):
    """dE/dt along the motion equals the load's power minus the dissipation, in and out of contact
    (the contact's spring energy is in energy(), its damping in power()); the stops dissipate."""
    system, scenario, t, Y, _ = run
    n = system.mech.n
    energy = np.array([system.energy(y)["total"] for y in Y])
    stored = np.array([system.energy(y)["end_stops"] for y in Y])
    assert stored.min() >= 0.0 and stored.max() > 0.0
    _, rebound = system.end_stop_penetration(Y[:, system.mq])
    contact = np.flatnonzero(rebound[:, 0] > 0)
    samples = np.unique(np.concatenate([contact[:: max(1, len(contact) // 40)], np.arange(0, len(t), 50)]))
    stops = []
    for k in samples:
        y, f_ext = Y[k], scenario.generalised_loads(t[k], n)
        dy = system.rhs(t[k], y, f_ext, np.zeros(0))
        h = 1e-7
        de_dt = (system.energy(y + h * dy)["total"] - system.energy(y - h * dy)["total"]) / (2 * h)
        pw = system.power(y, f_ext)
        assert de_dt == pytest.approx(pw["external"] - pw["dissipated"], abs=1e-3 + 1e-6 * pw["dissipated"])
        stops.append(pw["end_stops"])
    assert min(stops) >= 0.0 and max(stops) > 1.0
    load = scenario.loads[0]
    after = t > load.start + load.duration + 1e-9
    assert np.diff(energy[after]).max() <= 1e-6 * energy.max()  # passive once the load has stopped


def test_a_strut_within_its_travel_feels_no_stop():
    system = hisnet.assemble(hisnet.loads(SHORT))
    s = np.array([0.0099])  # 0.1 mm short of the bump stop, 10 smoothing widths
    assert system.end_stop_force(s, np.array([1.0])) == pytest.approx([0.0], abs=0)
    assert system.end_stop_force(-s, np.array([-1.0])) == pytest.approx([0.0], abs=0)
    assert system.end_stop_force(np.array([0.0101]), np.array([0.0]))[0] == pytest.approx(1e8 * 1e-4, rel=1e-9)


def test_the_run_reports_each_stop_it_reached(run):
    system, scenario, t, Y, stats = run
    r = Result.from_states(system, scenario, t, Y, stats, SolverOptions())
    stops = [e for e in r.meta["events"] if e["kind"] == "end_stop"]
    assert {e["message"].split(" stop ")[0] for e in stops} == {
        "cylinder ram reached its rebound",
        "cylinder ram reached its bump",
    }
    first = min(stops, key=lambda e: e["time"])
    assert first["path"] == "cylinders.ram.stroke" and first["time"] > scenario.loads[0].start
    text = [w for w in r.meta["warnings"] if "warning[end_stop]" in w]
    assert text and text[0].startswith("short.yaml:8:62:")  # the `stroke` key and "against a travel of" in text[0]
