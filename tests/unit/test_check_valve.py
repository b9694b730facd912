"""The check valve (hisnet.physics.components.check_valves) against its closed-form steady characteristic,
one-way, conserving oil and passive, at compiled speed.

The characteristic is written here from the force balance of the poppet at rest, independently of
the family's law: ``A_s*dp = F_0 + k*x + K_f*w*x*|dp|`` between seat and stop, plus the contact
spring ``k_c`` beyond them, and the turbulent law ``Q = Cd*A*sqrt(2*dp/rho)`` through the leak and
the open port (regularised over the transition pressure as hisnet.physics.smooth.reg_root states)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import hisnet
from hisnet.analysis import steady_state
from hisnet.run.solve import SolverOptions, integrate_scenario

RHO = 870.0
VALVE = dict(
    cracking=0.3e6,
    spool_d=6e-3,
    port_d=6e-3,
    x_max=1.0e-3,
    k=5e3,
    kf=0.43,
    k_c=1.0e7,
    cd=0.7,
    leak_d=0.3e-3,
    leak_cd=0.7,
    dp_t=5e3,
)

# A flow source `feed` pushes oil through the check valve into a tank held at 1 MPa: at steady
# state the valve passes the source's flow, at the drop its characteristic needs.
RIG = """\
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1500 MPa, reference_pressure: 1 MPa}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
    right: {y: -0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
nodes:
  feed: {type: flow_source, volume: 5 ml}
  tank: {type: reservoir, pressure: 1 MPa}
edges:
  cv: {type: check_valve, from: feed, to: tank, cracking_pressure: 0.3 MPa, spool_diameter: 6 mm,
       port_diameter: 6 mm, max_lift: 1 mm, spring_stiffness: 5 kN/m, spool_mass: 3 g, leakage_diameter: 0.3 mm}
initial: {pressure: 1 MPa}
scenarios:
  push:
    end_time: 0.2 s
    output_interval: 1 ms
    flows:
      feed: {flow: 0.2 l/s, stop: 0.05 s}
"""

# Two struts of a roll pair, each chamber on its own accumulator; the check valve lets oil pass
# from the left top chamber to the right one, an orifice lets it back. No reservoir: the oil of
# the circuit is fixed, and no power enters but the roll pulse's.
CLOSED = """\
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1500 MPa}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
    right: {y: -0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
cylinders:
  cl: {corner: left, bore: 30 mm, rod_diameter: 15 mm, stroke: 200 mm, dead_volume_top: 10 ml,
       dead_volume_bottom: 10 ml}
  cr: {corner: right, bore: 30 mm, rod_diameter: 15 mm, stroke: 200 mm, dead_volume_top: 10 ml,
       dead_volume_bottom: 10 ml}
nodes:
  lt: {type: chamber, cylinder: cl, side: top}
  rt: {type: chamber, cylinder: cr, side: top}
  al: {type: accumulator, precharge_pressure: 1 MPa, precharge_volume: 100 ml}
  ar: {type: accumulator, precharge_pressure: 1 MPa, precharge_volume: 100 ml}
edges:
  cv: {type: check_valve, from: lt, to: rt, cracking_pressure: 0.1 MPa, spool_diameter: 6 mm, port_diameter: 6 mm,
       max_lift: 1 mm, spring_stiffness: 5 kN/m, spool_mass: 3 g, flow_force_coefficient: 0}
  back: {type: orifice, from: rt, to: lt, diameter: 0.8 mm}
  ol: {type: orifice, from: lt, to: al, diameter: 2 mm}
  or: {type: orifice, from: rt, to: ar, diameter: 2 mm}
initial: {pressure: 2 MPa}
scenarios:
  roll:
    end_time: 0.6 s
    output_interval: 1 ms
    loads: [{kind: roll_moment, value: 1 kN*m, duration: 0.1 s}]
"""


def smooth_max0(x: float) -> float:
    """max(x, 0) smoothed over the 1 um band of the family's contacts and open area, as
    hisnet.physics.smooth.ramp states it: exact outside [-1 um, 1 um], (x + e)^2/(4 e) inside."""
    e = 1e-6
    if x <= -e:
        return 0.0
    return x if x >= e else (x + e) ** 2 / (4 * e)


def reference_lift(dp: float) -> float:
    """The poppet's lift at rest under the drop ``dp``: the root of its force balance, on its seat
    (pressed in by the preload against the seat contact), between seat and stop, or pressed into
    its stop."""
    v = VALVE
    face = math.pi * v["spool_d"] ** 2 / 4
    width = math.pi * v["port_d"]
    preload = v["cracking"] * face

    def force(x):
        contact = v["k_c"] * (smooth_max0(-x) - smooth_max0(x - v["x_max"]))
        return face * dp - preload - v["k"] * x - v["kf"] * width * smooth_max0(x) * abs(dp) + contact

    return brentq(force, -1e-2, 1e-2, xtol=1e-16, rtol=1e-14)


def reference_flow(dp: float) -> float:
    """The steady flow at drop ``dp`` (m^3/s), written from the module docstring's law."""
    v = VALVE
    leak = v["leak_cd"] * math.pi * v["leak_d"] ** 2 / 4
    area = leak + v["cd"] * math.pi * v["port_d"] * smooth_max0(reference_lift(dp))
    return math.sqrt(2.0 / RHO) * dp / (dp * dp + v["dp_t"] ** 2) ** 0.25 * area


def rig():
    circuit = hisnet.loads(RIG, file="check_rig.yaml")
    return hisnet.assemble(circuit), circuit


@pytest.mark.parametrize(
    "flow",
    [
        0.5e-6,  # the leak alone: the poppet stays on its seat
        0.05e-3,  # partly open
        0.3e-3,  # partly open, near its stop
        2.0e-3,  # against its stop
        -1e-6,  # backwards: the poppet is pressed shut, the leak passes it
    ],
)
def test_steady_drop_is_the_closed_form_characteristic(flow):
    system, _ = rig()
    y = steady_state(system, q_src=[flow])
    p = system.pressures(y)
    dp = float(p[system.node_names.index("feed")] - 1e6)
    # the density of the reference flow: hisnet's flows are mass flows over rho at 1 MPa, where
    # the fluid is given its density
    expected = brentq(lambda d: reference_flow(d) - flow, -5e7, 5e7, xtol=1e-6, rtol=1e-13)
    assert dp == pytest.approx(expected, rel=1e-6, abs=1e-3)
    lift = y[system.index("edge.cv.lift")]
    assert lift == pytest.approx(reference_lift(expected), rel=1e-5, abs=1e-12)
    if flow < 1e-6:
        assert lift < 0.0  # on its seat
    assert y[system.index("edge.cv.lift.dot")] == pytest.approx(0.0, abs=1e-9)


def test_the_valve_opens_one_way():
    """Backwards, a 25th of the flow needs a larger drop (through the leak) than forwards."""
    system, _ = rig()
    feed = system.node_names.index("feed")
    forward = system.pressures(steady_state(system, q_src=[0.05e-3]))[feed] - 1e6
    backward = system.pressures(steady_state(system, q_src=[-2e-6]))[feed] - 1e6
    assert backward < 0 < forward
    assert -backward > 1.5 * forward


@pytest.fixture(scope="module")
def closed_run():
    circuit = hisnet.loads(CLOSED, file="check_closed.yaml")
    system = hisnet.assemble(circuit)
    scenario = circuit.scenario("roll")
    t, Y, stats = integrate_scenario(system, scenario, SolverOptions(rtol=1e-8, atol_scale=1e-8))
    return system, scenario, t, Y, stats


def test_runs_compiled_and_conserves_the_oil(closed_run):
    system, _, t, Y, stats = closed_run
    assert stats.success
    assert stats.backend == "numba"  # the family needs nothing for the kernel but its law
    m = np.array([system.fluid_mass(y) for y in Y])
    assert np.max(np.abs(m - m[0]) / m[0]) < 1e-12
    lift = Y[:, system.index("edge.cv.lift")]
    assert lift.max() > 1e-4  # the roll opened the poppet: the case tests its motion


def test_energy_never_rises_once_the_pulse_has_ended(closed_run):
    """A passive circuit (flow force off) only loses energy once the load is gone."""
    system, _, t, Y, _ = closed_run
    energy = np.array([system.energy(y)["total"] for y in Y])
    after = energy[t >= 0.1]
    rises = np.diff(after)
    assert rises.max() < 1e-6 * (energy.max() - energy[0])
    assert after[-1] < after[0]


def test_energy_balance_closes(closed_run):
    """E(t) - E(0) = the pulse's work - the dissipation, the poppet's damping among it."""
    system, scenario, t, Y, _ = closed_run
    energy = np.array([system.energy(y)["total"] for y in Y])
    lost = np.array([system.power(y)["dissipated"] for y in Y])
    assert lost.min() >= -1e-9
    after = t >= 0.1
    tt, ee, ll = t[after], energy[after], lost[after]
    dissipated = np.trapezoid(ll, tt) if hasattr(np, "trapezoid") else np.trapz(ll, tt)
    assert ee[0] - ee[-1] == pytest.approx(dissipated, rel=2e-3)
