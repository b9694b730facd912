"""The steady start (``start: steady``, :func:`hisnet.analysis.steady_state`) against physics:
without flows it is the static equilibrium, and a car held by a constant load stays where it
starts; each circuit without a reservoir keeps its fluid mass at rest; the flow a pair of flow
sources drives through a pipe is theirs, at Poiseuille's drop; and a start that has no steady
state is an error at the ``start`` key. (The water-hammer line's steady flow is checked in
``tests/validation/test_water_hammer.py``.)"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

import hisnet
from hisnet.analysis import start_state, static_equilibrium, steady_state
from hisnet.errors import PhysicalError
from hisnet.run.solve import rhs_backend

ROOT = Path(__file__).resolve().parents[2]
CIRCUITS = ROOT / "circuits"
WATER_HAMMER = ROOT / "tests" / "validation" / "water_hammer.yaml"

# One corner, one chamber pair and an accumulator; the flow source `feed` pushes oil into the
# junction, `drain` draws it from the accumulator, so the oil flows along the pipe between them.
# No reservoir holds the circuit: its fluid mass is fixed, and the two flows must balance.
SOURCES = """\
name: fed
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1500 MPa}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
cylinders:
  ram: {corner: left, bore: 30 mm, rod_diameter: 15 mm, stroke: 200 mm, dead_volume_top: 10 ml,
        dead_volume_bottom: 10 ml}
nodes:
  top: {type: chamber, cylinder: ram, side: top}
  bottom: {type: chamber, cylinder: ram, side: bottom}
  mid: {type: junction, volume: 2 ml}
  acc: {type: accumulator, precharge_pressure: 0.5 MPa, precharge_volume: 200 ml}
  feed: {type: flow_source, volume: 1 ml}
  drain: {type: flow_source, volume: 1 ml}
edges:
  o1: {type: orifice, from: top, to: mid, diameter: 1 mm}
  o2: {type: orifice, from: bottom, to: mid, diameter: 1 mm}
  line: {type: pipe, from: mid, to: acc, length: 1 m, inner_diameter: 7 mm, wall_thickness: 2 mm,
         wall_modulus: 210 GPa, segments: 4, friction: steady}
  in: {type: orifice, from: feed, to: mid, diameter: 2 mm}
  out: {type: orifice, from: acc, to: drain, diameter: 2 mm}
initial: {pressure: 2 MPa}
scenarios:
  through:
    end_time: 0.05 s
    start: steady
    flows:
      feed: {flow: 0.05 l/s}
      drain: {flow: -0.05 l/s}
solver: {backend: numpy}
"""


def fed(drain: str = "-0.05 l/s", file: str = "fed.yaml"):
    circuit = hisnet.loads(SOURCES.replace("-0.05 l/s", drain), file=file)
    return hisnet.assemble(circuit), circuit.scenario("through")


def non_boundary(system) -> np.ndarray:
    keep = np.ones(system.n_states, dtype=bool)
    keep[system.bnd] = False
    return keep


def test_half_car_without_inputs_starts_at_its_static_equilibrium():
    """The half car with `start: steady` and no input at t = 0+ (its pulse starts at 0.1 s) starts
    at the static equilibrium: the same state as static_equilibrium's, every velocity, flow and
    rate zero to round-off."""
    circuit = hisnet.load(CIRCUITS / "halfcar.yaml", overrides={"scenarios.roll_50kNm.start": "steady"})
    system = hisnet.assemble(circuit)
    scenario = circuit.scenario("roll_50kNm")
    t0 = time.perf_counter()
    y = start_state(system, scenario)
    wall = time.perf_counter() - t0
    y_static, _ = static_equilibrium(system)
    typical = system.layout.typical_array()
    assert np.max(np.abs(y - y_static) / typical) < 1e-12
    dy = system.rhs(0.0, y, *scenario.start_inputs(system.mech.n, system.source_names, system.mech.corner_names))
    # each rate over its state's typical size per second: nothing moves by 1e-12 of it in a second
    print(f"half car: start in {wall:.3f} s, largest rate {np.max(np.abs(dy) / typical):.2e} typical sizes/s")
    assert np.max(np.abs(dy) / typical) < 1e-9
    accel = dy[system.mv]
    assert np.max(np.abs(accel)) < 1e-9 * 9.80665


@pytest.mark.parametrize("name", ["halfcar", "fullcar"])
def test_steady_start_under_a_constant_moment_is_the_static_equilibrium(name):
    """A constant roll moment from t = 0: the steady start is the static equilibrium under it
    (static_equilibrium's own solver, on displacements and circuit pressures alone, agrees), and
    each closed circuit holds the fluid mass it has at rest."""
    system = hisnet.assemble(hisnet.load(CIRCUITS / f"{name}.yaml"))
    f = np.zeros(system.mech.n)
    f[1] = 5e3  # N*m
    kernel = rhs_backend(system, "auto")
    t0 = time.perf_counter()
    y, info = steady_state(system, f, rhs=None if kernel is None else kernel.rhs, full_output=True)
    wall = time.perf_counter() - t0
    y_static, _ = static_equilibrium(system, f)
    print(f"{name}: {info['iterations']} Newton iterations, {info['jacobians']} Jacobians, {wall:.3f} s")
    typical = system.layout.typical_array()
    assert np.max(np.abs(y - y_static) / typical) < 1e-9
    assert y[1] > 0.01  # it rolled: the moment is no small one
    _, closed, _ = system.fluid_circuits()
    assert len(closed) >= 2
    m_rest = system.fluid_mass(system.initial_state())
    np.testing.assert_allclose(system.fluid_mass(y)[closed], m_rest[closed], rtol=1e-12)


def test_a_car_held_by_a_constant_moment_stays_where_it_starts():
    """The half car under a roll moment held from t = 0, started steady: nothing moves."""
    circuit = hisnet.load(
        CIRCUITS / "halfcar.yaml",
        overrides={
            "scenarios.roll_50kNm.start": "steady",
            "scenarios.roll_50kNm.end_time": "0.2 s",
            "scenarios.roll_50kNm.loads[0]": {"kind": "roll_moment", "shape": "step", "value": "5 kN*m"},
        },
    )
    result = hisnet.simulate(hisnet.assemble(circuit), "roll_50kNm")
    assert result.success, result.solver["message"]
    roll = result["body.roll"]
    assert roll[0] > 0.01
    print(f"roll {roll[0]:.6f} rad, drift {np.max(np.abs(roll - roll[0])):.2e} rad")
    assert np.max(np.abs(roll - roll[0])) < 1e-6 * roll[0]
    p = result["node.right_top.p"]
    assert np.max(np.abs(p - p[0])) < 1.0  # Pa
    assert result.meta["scenario_settings"]["start"] == "steady"


def test_a_car_cornering_steadily_from_t_0_starts_at_the_handling_steady_state():
    """The full car at a constant 0.5 g from t = 0, started steady: the run (a handling run, with
    the rolled body's weight moment) starts at the roll of hisnet.analysis.handling.steady_state and holds it."""
    from hisnet.analysis import handling

    circuit = hisnet.load(
        CIRCUITS / "fullcar.yaml",
        overrides={
            "scenarios.handling_steady_05g.start": "steady",
            "scenarios.handling_steady_05g.end_time": "0.3 s",
            "scenarios.handling_steady_05g.lateral_acceleration": {"shape": "step", "value": "0.5 g_n"},
        },
    )
    system = hisnet.assemble(circuit)
    result = hisnet.simulate(system, "handling_steady_05g")
    assert result.success, result.solver["message"]
    roll = result["body.roll"]
    expected = handling.steady_state(system, 0.5 * 9.80665)["roll"]
    assert roll[0] == pytest.approx(expected, rel=1e-9)
    assert np.max(np.abs(roll - roll[0])) < 1e-6 * abs(roll[0])


def test_balanced_sources_drive_their_flow_through_the_pipe_at_poiseuilles_drop():
    """Two flow sources, one in and one out, on a circuit without a reservoir: in the steady start
    the pipe between them carries the sources' flow in every segment, its pressure falls by
    Poiseuille's 128*mu*L*q/(pi*d^4), the chambers (no flow through them) sit at the junction's
    pressure, and the circuit holds the fluid mass it has at rest. (The drop is Poiseuille's in the
    pipe's enthalpy form rho_ref*(h(p_a) - h(p_b)), to round-off, and so differs from the pressure
    drop by the pipe's mean (p - p_s)/beta, 1.2e-5 here: hisnet.physics.components.pipes.)"""
    system, scenario = fed()
    y = start_state(system, scenario)
    q = 0.05e-3
    flows = [system.index(f"edge.line[{k}].q") for k in range(4)]
    np.testing.assert_allclose(y[flows], q, rtol=1e-9)
    p = dict(zip(system.node_names, system.pressures(y)))
    mu = system.circuit.fluid.viscosity
    poiseuille = 128.0 * mu * 1.0 * q / (math.pi * 0.007**4)
    fluid = system.circuit.fluid
    enthalpy_drop = system.rho_ref * (fluid.enthalpy(p["mid"]) - fluid.enthalpy(p["acc"]))
    print(f"pipe drop {p['mid'] - p['acc']:.3f} Pa ({enthalpy_drop:.6f} as rho*dh), Poiseuille {poiseuille:.6f} Pa")
    assert enthalpy_drop == pytest.approx(poiseuille, rel=1e-9)
    assert p["mid"] - p["acc"] == pytest.approx(poiseuille, rel=1e-4)
    assert p["top"] == pytest.approx(p["mid"], abs=1e-3) and p["bottom"] == pytest.approx(p["mid"], abs=1e-3)
    assert p["feed"] > p["mid"] > p["acc"] > p["drain"]
    m_rest = system.fluid_mass(system.initial_state())
    np.testing.assert_allclose(system.fluid_mass(y), m_rest, rtol=1e-12)
    dy = system.rhs(0.0, y, *scenario.start_inputs(system.mech.n, system.source_names, system.mech.corner_names))
    keep = non_boundary(system)
    assert np.max(np.abs(dy[keep]) / system.layout.typical_array()[keep]) < 1e-6
    # the boundary states integrate the flows through the sources: steady, and still zero
    assert np.all(y[system.bnd] == 0.0) and np.all(dy[system.bnd] != 0.0)


def test_a_given_y0_wins_over_the_start():
    system, scenario = fed()
    rest = system.initial_state()
    result = hisnet.simulate(system, scenario, y0=rest)
    assert result["edge.line[0].q"][0] == 0.0
    assert result.meta["scenario_settings"]["start"] == "y0"
    steady = hisnet.simulate(system, scenario)
    assert steady["edge.line[0].q"][0] == pytest.approx(0.05e-3, rel=1e-9)


def located(exc: PhysicalError, file: str, text: str):
    """The one issue of ``exc``, checked to point at the `start: steady` line of ``text``."""
    (issue,) = exc.issues
    line = next(k for k, s in enumerate(text.splitlines(), start=1) if s.strip().startswith("start: steady"))
    assert issue.file == file and issue.kind == "physics" and issue.severity == "error"
    assert (issue.line, issue.column) == (line, text.splitlines()[line - 1].index("steady") + 1)
    assert issue.expected and issue.found and issue.hint and "start: rest" in issue.hint
    assert issue.format().startswith(f"{file}:{issue.line}:{issue.column}: error[physics] {issue.path}: ")
    return issue


def test_a_source_feeding_a_circuit_without_reservoir_has_no_steady_state():
    """An unbalanced flow source on a circuit no reservoir holds: its mass would grow without
    bound. The run refuses before it starts, at the scenario's start key."""
    system, scenario = fed(drain="-0.02 l/s")
    with pytest.raises(PhysicalError) as info:
        hisnet.simulate(system, scenario)
    issue = located(info.value, "fed.yaml", SOURCES)
    assert issue.path == "scenarios.through.start"
    assert "grows without bound" in issue.message and "+1.8 l/min" in issue.message
    assert "3e-05 m^3/s" in issue.found and "feed, drain" in issue.found


@pytest.mark.parametrize(
    ("flow", "message"),
    [
        ("-1500 l/min", ("absolute pressure of",)),  # Poiseuille's drop would exceed the 2 MPa supply
        # ten times the drop: Newton's method either stops or ends in the cavity beyond the model's
        # range, which of the two depends on the round-off along its path
        ("-15000 l/min", ("Newton's method stopped", "absolute pressure of")),
    ],
)
def test_a_flow_the_line_cannot_pass_steadily_is_a_located_error(flow, message):
    """The water-hammer line asked to draw a flow whose laminar drop exceeds its supply pressure:
    at 1500 l/min the steady state would need a negative absolute pressure (beyond the cavity
    model), at 15000 l/min too, or Newton's method finds no state at all. Both are errors at the
    start key."""
    circuit = hisnet.load(WATER_HAMMER, overrides={"edges.line.segments": 8, "scenarios.closure.flows.end.flow": flow})
    system = hisnet.assemble(circuit)
    with pytest.raises(PhysicalError) as info:
        start_state(system, circuit.scenario("closure"))
    issue = located(info.value, str(WATER_HAMMER), WATER_HAMMER.read_text())
    assert issue.path == "scenarios.closure.start"
    assert any(m in issue.message for m in message), issue.format()
