"""Input signals (hisnet/input/signals.py) and how scenarios read them: values against closed forms,
rates against the values' derivatives, breakpoints where the signals are not smooth, and located
errors for bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import hisnet
from hisnet.errors import CircuitError
from hisnet.input.signals import Signal

SHAPES = [
    Signal("pulse", magnitude=2.0, start=0.1, duration=0.3),
    Signal("step", magnitude=-1.5, start=0.2, rise_time=0.1),
    Signal("ramp", magnitude=0.03, start=0.1, duration=0.3),
    Signal("bump", magnitude=0.02, start=0.2, duration=0.25),
    Signal("sine", amplitude=3.0, frequency=2.5, phase=0.3, start=0.05, duration=0.6),
    Signal("chirp", amplitude=1.0, frequency=1.0, stop_frequency=12.0, start=0.1, duration=0.5),
    Signal("chirp", amplitude=1.0, frequency=1.0, stop_frequency=12.0, start=0.1, duration=0.5, sweep="logarithmic"),
    Signal("table", times=[0.0, 0.2, 0.35, 0.7], values=[0.0, 1.0, -0.5, 0.2], interpolation="cubic"),
    Signal("table", times=[0.0, 0.2, 0.35, 0.7], values=[0.0, 1.0, -0.5, 0.2], interpolation="pchip"),
    Signal("table", times=[0.0, 0.2, 0.35, 0.7], values=[0.0, 1.0, -0.5, 0.2], interpolation="linear"),
]


@pytest.mark.parametrize("sig", SHAPES, ids=lambda s: f"{s.shape}-{s.sweep}-{s.interpolation}")
def test_rate_is_the_derivative_of_the_value_between_breakpoints(sig):
    bps = sig.breakpoints()
    h = 1e-6
    for t in np.linspace(0.0, 0.8, 161):
        if any(abs(t - b) < 1e-3 for b in bps):
            continue
        num = (sig.value(t + h, t) - sig.value(t - h, t)) / (2 * h)
        assert sig(t)[1] == pytest.approx(num, rel=1e-5, abs=1e-5), t


@pytest.mark.parametrize("sig", SHAPES, ids=lambda s: f"{s.shape}-{s.sweep}-{s.interpolation}")
def test_value_and_rate_are_continuous_away_from_breakpoints(sig):
    """Where no breakpoint is declared, value and rate have no jump (the integrator may cross)."""
    bps = sig.breakpoints()
    ts = np.linspace(0.0, 0.8, 4001)
    v = np.array([sig(t) for t in ts])
    dv = np.abs(np.diff(v, axis=0))
    for k in np.flatnonzero(dv[:, 0] > 0.05 * (np.abs(v[:, 0]).max() + 1e-12)):
        assert any(ts[k] - 1e-9 <= b <= ts[k + 1] + 1e-9 for b in bps), ts[k]


def test_sine_and_chirp_against_closed_forms():
    s = Signal("sine", amplitude=3.0, frequency=2.5, phase=0.3, start=0.05, duration=0.6)
    t = 0.4
    assert s.value(t) == pytest.approx(3.0 * math.sin(2 * math.pi * 2.5 * 0.35 + 0.3))
    assert s.value(0.7) == 0.0 and s.value(0.01) == 0.0
    assert Signal("sine", amplitude=1.0, frequency=1.0).breakpoints()[-1] == math.inf
    # a linear chirp from f0 to f1 over d turns through (f0 + f1)/2 * d cycles; a geometric one f0*d*(r-1)/ln r
    f0, f1, d = 1.0, 12.0, 0.5
    lin = Signal("chirp", amplitude=1.0, frequency=f0, stop_frequency=f1, duration=d)
    log = Signal("chirp", amplitude=1.0, frequency=f0, stop_frequency=f1, duration=d, sweep="logarithmic")
    assert lin._chirp_phase(d)[0] == pytest.approx(2 * math.pi * (f0 + f1) / 2 * d)
    assert log._chirp_phase(d)[0] == pytest.approx(2 * math.pi * f0 * d * (f1 / f0 - 1) / math.log(f1 / f0))
    assert lin._chirp_phase(d)[1] == pytest.approx(f1) and log._chirp_phase(d)[1] == pytest.approx(f1)


def test_tables_interpolate_as_asked():
    x = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    cubic = Signal("table", times=x, values=x**3 - 2 * x, interpolation="cubic")
    for t in (0.25, 0.8, 1.7):  # a not-a-knot spline reproduces a cubic exactly
        assert cubic(t) == pytest.approx((t**3 - 2 * t, 3 * t**2 - 2))
    lin = Signal("table", times=x, values=[0.0, 1.0, 0.0, 2.0, 2.0])
    assert lin(0.25) == pytest.approx((0.5, 2.0))
    assert lin(0.5, piece=0.4) == pytest.approx((1.0, 2.0))  # the piece before the node keeps its slope
    assert lin(0.5, piece=0.6) == pytest.approx((1.0, -2.0))
    assert lin(5.0) == (2.0, 0.0) and lin(-1.0) == (0.0, 0.0)  # held outside
    held = Signal("table", times=x, values=[0.0, 1.0, 0.0, 2.0, 2.0], interpolation="previous")
    assert held(0.7) == (1.0, 0.0)
    mono = Signal("table", times=x, values=[0.0, 0.1, 0.9, 1.0, 1.0], interpolation="pchip")
    vals = [mono.value(t) for t in np.linspace(0, 2, 201)]
    assert np.all(np.diff(vals) >= -1e-12)  # pchip does not overshoot a monotone table
    assert cubic.breakpoints() == [0.0, 2.0] and lin.breakpoints() == list(x)


CIRCUIT = """
name: signals
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1578 MPa}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
    right: {y: -0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
nodes:  # flows name flow sources (the scenario is read, not assembled)
  feed: {type: flow_source}
  tip: {type: flow_source}
initial: {pressure: 2 MPa}
scenarios:
  s:
    end_time: 1 s
    loads:
      - {kind: roll_moment, shape: sine, amplitude: 1 kN*m, frequency: 2 Hz, duration: 0.5 s}
      - {kind: bounce_force, shape: table, file: force.csv, interpolation: linear}
      - {kind: bounce_force, value: 100 N, duration: 0.1 s}
    flows:
      feed: {shape: sine, amplitude: 0.1 l/s, frequency: 1 Hz}
      tip: {flow: -0.2 l/s, stop: 0.5 s}
    road:
      left: {kind: chirp, amplitude: 5 mm, frequency: 1 Hz, stop_frequency: 5 Hz, duration: 0.8 s}
      right: {kind: table, points: [[0 s, 0 mm], [0.5 s, 10 mm]], interpolation: cubic}
"""


def _load(tmp_path, text=CIRCUIT, csv="time [ms], value [kN]\n0, 0\n500, 2\n1000, 2\n"):
    (tmp_path / "force.csv").write_text(csv)
    f = tmp_path / "c.yaml"
    f.write_text(text)
    return hisnet.load(f)


def test_a_scenario_reads_every_signal_in_si(tmp_path):
    sc = _load(tmp_path).scenario("s")
    f = sc.load_input(0.3, 2)
    # roll: 1 kN*m sine at 2 Hz; bounce: the CSV's 2 kN at 500 ms read linearly (in N), plus nothing (pulse over)
    assert f[1] == pytest.approx(1e3 * math.sin(2 * math.pi * 2 * 0.3))
    assert f[0] == pytest.approx(2e3 * 0.3 / 0.5)
    assert sc.load_input(0.05, 2)[0] == pytest.approx(2e3 * 0.05 / 0.5 + 100.0)
    z, zd = sc.road_input(0.25, ["left", "right"])
    assert z[1] == pytest.approx(0.01 * 0.25 / 0.5)  # a two-point cubic table is a line
    assert abs(z[0]) <= 5e-3
    q = sc.source_flows(0.3, ["feed", "tip", "other"])
    assert q == pytest.approx([1e-4 * math.sin(2 * math.pi * 0.3), -2e-4, 0.0])
    bps = sc.breakpoints()
    for t in (0.1, 0.5, 0.8):
        assert t in bps
    assert sc.loads_vary()


@pytest.mark.parametrize(
    ("old", "new", "path", "words"),
    [
        ("duration: 0.5 s}", "duration: 0.5 s, value: 3 N}", "scenarios.s.loads[0].value", "unknown key"),
        ("frequency: 2 Hz, ", "", "scenarios.s.loads[0].frequency", "missing required key"),
        ("file: force.csv, ", "", "scenarios.s.loads[1]", "neither"),
        ("[0.5 s, 10 mm]", "[0.5 s, 10 kg]", "scenarios.s.road.right.points[1][1]", "length"),
        ("[[0 s, 0 mm], [0.5 s", "[[0.6 s, 0 mm], [0.5 s", "scenarios.s.road.right.points", "increase"),
        ("kind: chirp", "kind: step", "scenarios.s.road.left.kind", "expected one of"),
    ],
)  # fmt: skip
def test_bad_signals_get_located_errors(tmp_path, old, new, path, words):
    with pytest.raises(CircuitError) as info:
        _load(tmp_path, CIRCUIT.replace(old, new, 1))
    issues = {i.path: i for i in info.value.issues}
    assert path in issues, list(issues)
    assert words in str(issues[path])
    assert issues[path].line is not None


def test_a_csv_without_units_is_refused_with_its_file(tmp_path):
    with pytest.raises(CircuitError) as info:
        _load(tmp_path, csv="time, value\n0, 0\n1, 2\n")
    (issue,) = info.value.issues
    assert issue.path == "scenarios.s.loads[1].file" and "names no unit" in issue.message
    assert "force.csv" in issue.message


def test_a_varying_load_is_read_at_each_time(tmp_path):
    """A sine load changes inside a segment: the scenario says so (loads_vary), and the loads it
    gives are those of the time asked, so the integrator (which then reads them at every time)
    never runs it frozen."""
    circuit = _load(tmp_path)
    sc = circuit.scenario("s")
    assert sc.loads_vary()
    a, b = sc.generalised_loads(0.30, 2), sc.generalised_loads(0.31, 2)
    np.testing.assert_array_equal(a, sc.load_input(0.30, 2))
    assert not np.array_equal(a, b)
    sc.loads = [ld for ld in sc.loads if ld.signal.shape == "pulse"]
    assert not sc.loads_vary() and sc.generalised_loads(0.05, 2)[0] == 100.0
