"""CVODE driven directly (hisnet.run.native): the same integration as through scikit-sundae, its
failures and interruptions handled like the other path's, and used only where it applies."""

from __future__ import annotations

import os
import signal
import threading

import numpy as np
import pytest

import hisnet
from hisnet.assembly import compiled
from hisnet.run import native, solve
from hisnet.run.solve import SolverOptions, integrate_scenario

pytestmark = pytest.mark.skipif(not compiled.available(), reason="no numba")


@pytest.fixture(scope="module")
def half(halfcar_path):
    return hisnet.assemble(hisnet.load(halfcar_path))


@pytest.fixture(scope="module")
def full(halfcar_path):
    return hisnet.assemble(hisnet.load(halfcar_path.with_name("fullcar.yaml")))


def test_the_libraries_are_found_and_their_layout_is_the_expected_one():
    # a machine where this fails runs every scenario through scikit-sundae: slower, not wrong
    assert native.available() is None
    assert native.sparse_lu() is None  # and the sparse LU can take over a band solver's operations


def test_the_direct_calls_integrate_exactly_as_scikit_sundae_does(half):
    """The same CVODE with the same settings, right-hand side and Jacobian: the same output to the
    last bit, the same right-hand side and Jacobian counts. The step counts differ only by the
    scikit-sundae path's count of CVODE's start-up calls (one to three a segment)."""
    sc = half.circuit.scenario("roll_50kNm")
    sc.end_time = 0.4
    opts = {cb: SolverOptions(callbacks=cb, linear_solver="band") for cb in ("python", "auto")}
    runs = {cb: integrate_scenario(half, sc, opts[cb]) for cb in opts}
    (t_py, y_py, st_py), (t_c, y_c, st_c) = runs["python"], runs["auto"]
    assert st_py.success and st_c.success
    np.testing.assert_array_equal(t_py, t_c)
    scale = np.abs(y_py).max(axis=0) + 1e-300
    assert (np.abs(y_c - y_py).max(axis=0) / scale).max() < 1e-12
    assert st_c.nfev == st_py.nfev and st_c.njev == st_py.njev
    assert 0 <= st_py.steps - st_c.steps <= 3 * st_c.segments
    assert st_c.steps > 1000  # the pulse and the first roll peak: thousands of steps


def test_the_sparse_lu_integrates_as_the_band_lu_does(full, monkeypatch):
    """``linear_solver: auto`` (the default) drives CVODE with the sparse LU (hisnet.run.sparselu),
    ``band`` with CVODE's band LU: two exact solvers of the same Newton systems, so the same run
    to within its tolerance (the step sequences part at round-off) at about the same step count."""
    used = []
    original = native.NativeCvodeStepper.__init__

    def spy(self, *args, **kwargs):
        original(self, *args, **kwargs)
        used.append(self.linear_solver)

    monkeypatch.setattr(native.NativeCvodeStepper, "__init__", spy)
    sc = full.circuit.scenario("roll_100kNm")
    sc.end_time = 0.5
    runs = {ls: integrate_scenario(full, sc, SolverOptions(linear_solver=ls)) for ls in ("auto", "band")}
    assert set(used) == {"sparse", "band"}
    (t_s, y_s, st_s), (t_b, y_b, st_b) = runs["auto"], runs["band"]
    assert st_s.success and st_b.success
    np.testing.assert_array_equal(t_s, t_b)
    roll = full.layout.index("body.roll")
    peak = np.abs(y_b[:, roll]).max()
    assert peak > 1e-3  # the pulse did roll the body
    assert np.abs(y_s[:, roll] - y_b[:, roll]).max() < 1e-3 * peak
    assert abs(st_s.steps - st_b.steps) < 0.1 * st_b.steps


def test_only_segments_whose_inputs_are_constant_are_driven_directly(half, monkeypatch):
    made = []
    original = native.NativeCvodeStepper.__init__

    def spy(self, *args, **kwargs):
        made.append(args[2])  # the segment's start time
        original(self, *args, **kwargs)

    monkeypatch.setattr(native.NativeCvodeStepper, "__init__", spy)
    pulse = half.circuit.scenario("roll_50kNm")
    pulse.end_time = 0.15  # three segments: before, during and after the 10 ms pulse
    _, _, st = integrate_scenario(half, pulse, SolverOptions())
    assert st.success and st.segments == 3 and made == pytest.approx([0.0, 0.1, 0.11])
    made.clear()
    ramp = half.circuit.scenario("handling_ramp_08g")  # a lateral acceleration: loads that change in time
    ramp.end_time = 0.05
    _, _, st = integrate_scenario(half, ramp, SolverOptions())
    assert st.success and not made
    _, _, st = integrate_scenario(half, pulse, SolverOptions(callbacks="python"))
    assert st.success and not made


def test_a_non_finite_rate_in_the_c_callback_fails_the_run_naming_the_state(half, monkeypatch):
    """The kernel's roll-gravity coefficient made NaN: the initial check (numpy's right-hand side)
    passes, the C callback's first rates are not finite, CVODE retries and gives up, and the run
    fails with the state whose rate went bad, as the Python path's message says it."""
    kernel = solve.rhs_backend(half, "numba")
    monkeypatch.setattr(solve, "rhs_backend", lambda system, backend="auto": kernel.with_roll_gravity(np.nan))
    sc = half.circuit.scenario("roll_50kNm")
    sc.end_time = 0.05
    r = hisnet.simulate(half, sc, SolverOptions())
    assert r.solver["status"] == "failed" and not r.success
    assert "the rate of state body.roll.dot became nan" in r.solver["message"]
    assert "CVODE returned" in r.solver["message"]
    assert len(r.time) == 1  # nothing past the start was computed


def test_a_failure_inside_a_batch_of_output_times_keeps_the_ones_before_it(half, monkeypatch):
    """A step() passes native.BATCH output times; CVODE failing in the middle of the second batch
    ends the run there with the output times before it written, and CVODE's message."""
    lib = native._sundials()
    original, calls = lib.CVode, []
    fail_at = native.BATCH + native.BATCH // 2

    def cvode(*args):
        calls.append(args[1])
        return -3 if len(calls) == fail_at else original(*args)  # -3: CV_ERR_FAILURE

    monkeypatch.setattr(lib, "CVode", cvode)
    sc = half.circuit.scenario("roll_50kNm")
    sc.end_time = 0.09  # one segment, before the pulse: 90 output times
    r = hisnet.simulate(half, sc, SolverOptions())
    assert r.solver["status"] == "failed"
    assert "CVODE returned CV_ERR_FAILURE" in r.solver["message"]
    assert len(r.time) == fail_at  # the start, then the fail_at - 1 reached
    assert r.time[-1] == pytest.approx(calls[fail_at - 2])
    assert np.all(np.isfinite(r["body.roll"]))


def test_an_interrupt_during_a_direct_run_keeps_what_was_computed(half, monkeypatch):
    """Ctrl-C while CVODE runs in C: Python sees it when CVODE returns at the next output time."""
    original = native.NativeCvodeStepper.step
    timer = []

    def step(self):
        if not timer:  # a SIGINT 0.2 s into the first direct step's run
            timer.append(threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT)))
            timer[0].start()
        return original(self)

    monkeypatch.setattr(native.NativeCvodeStepper, "step", step)
    sc = half.circuit.scenario("roll_50kNm")
    sc.end_time = 30.0  # far longer than 0.2 s of wall time
    # Ctrl-C as a user's process takes it, whatever handler an earlier test in this process left
    found = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        r = hisnet.simulate(half, sc, SolverOptions())
    finally:
        timer[0].cancel()
        signal.signal(signal.SIGINT, found)
    assert r.solver["status"] == "interrupted", (r.solver["status"], found)
    assert 0.0 < r.time[-1] < 30.0 and np.all(np.isfinite(r["body.roll"]))


def test_a_random_road_evaluated_in_c_gives_the_python_road_to_the_last_bit(full):
    """The class C road at 20 m/s (circuits/fullcar.yaml): the callbacks read the ISO 8608 profile
    themselves (native.pack_road), each wheel at its own distance; the run is the Python path's."""
    sc = full.circuit.scenario("road_class_c_20ms")
    sc.end_time = 0.08
    road = native.pack_road(sc, full.mech.corner_names)
    assert road is not None and road[0][0] == 4  # one track entry per corner
    opts = {cb: SolverOptions(callbacks=cb, linear_solver="band") for cb in ("python", "auto")}
    runs = {cb: integrate_scenario(full, sc, opts[cb]) for cb in opts}
    (_, y_py, st_py), (_, y_c, st_c) = runs["python"], runs["auto"]
    assert st_py.success and st_c.success and st_c.nfev == st_py.nfev
    np.testing.assert_array_equal(y_c, y_py)
    wheels = [full.layout.index(f"wheel.{c}.z") for c in full.mech.corner_names]
    assert np.ptp(y_c[:, wheels], axis=0).min() > 1e-4  # the wheels did follow a rough road


def test_roads_the_callbacks_cannot_read_keep_python(full):
    corners = full.mech.corner_names
    assert native.pack_road(full.circuit.scenario("hump_profile_8ms"), corners) is None  # a measured profile
    assert native.pack_road(full.circuit.scenario("warp"), corners) is None  # raised-cosine ramps
    assert native.pack_road(full.circuit.scenario("roll_100kNm"), corners) is None  # no road at all


def test_a_traced_run_is_the_untraced_one_and_records_each_step_once(half):
    """``trace_steps`` steps CVODE one step at a time and interpolates the output times as its
    normal mode does: the same run to the last bit. Every step is in the trace once: their sizes
    add up to the time integrated, and the summary's shares to one."""
    sc = half.circuit.scenario("roll_50kNm")
    sc.end_time = 0.4
    t0, y0, st0 = integrate_scenario(half, sc, SolverOptions())
    t1, y1, st1 = integrate_scenario(half, sc, SolverOptions(trace_steps=True))
    assert st0.success and st1.success
    np.testing.assert_array_equal(t0, t1)
    np.testing.assert_array_equal(y0, y1)
    assert st1.steps == st0.steps and st1.nfev == st0.nfev
    times, sizes, who = st1.step_trace
    assert len(times) == st1.steps and np.all(np.diff(times) > 0)
    assert abs(sum(sizes) - sc.end_time) < 1e-9 * sc.end_time
    limits = st1.step_limits
    assert limits["traced_steps"] == st1.steps and limits["untraced_steps"] == 0
    assert abs(limits["at_max_step"] + sum(limits["kinds"].values()) - 1.0) < 1e-12
    assert sum(s["steps"] for s in limits["states"]) <= st1.steps
    assert all(a["steps"] >= b["steps"] for a, b in zip(limits["states"], limits["states"][1:]))
    assert not st0.step_limits  # untraced: nothing recorded


def test_the_trace_names_the_spool_that_chatters_on_a_cavitating_chamber(full):
    """Two detectors that share nothing: the run's event scan (hisnet.run.events) sees from the
    pressures that the full car's roll pulse opens cavities; CVODE's weighted local errors say
    which state limited each step. The state that limited the most steps is the lift rate of a
    spool of a damper valve on a chamber that cavitated, and it limited them after that cavity
    opened: the refill spool chattering on its seat while the cavity fills."""
    sc = full.circuit.scenario("roll_100kNm")
    sc.end_time = 0.4
    result = solve.simulate(full, sc, SolverOptions(trace_steps=True))
    assert result.success
    cavities = {e["path"].split(".", 1)[1]: e["time"] for e in result.meta["events"] if e["kind"] == "cavitation"}
    assert cavities
    top = result.solver["step_limits"]["states"][0]
    assert top["state"].startswith("valve.") and top["state"].endswith(".lift.dot")
    valve = top["state"].split(".")[1]
    ends = {full.circuit.edges[valve].values[k] for k in ("from", "to")}
    assert full.circuit.edges[valve].type == "damper_valve"
    chamber = ends & set(cavities)
    assert chamber, f"{valve} joins {ends}, none of which cavitated ({sorted(cavities)})"
    assert top["from"] >= min(cavities[c] for c in chamber) - 0.005
    assert top["share"] > 0.25  # one spool, a quarter and more of the run's steps


def test_the_full_cars_chatter_converges_with_the_tolerance_and_leaves_with_finer_lines(full, halfcar_path):
    """The refill spool that the trace finds limiting most of the full car's steps opens and
    closes some hundred times while its chamber cavitates, within 5 % as many times at rtol 1e-6
    as at the default 1e-4 (105 and 106 on this machine): not a chatter the integrator made, which
    would change with its tolerance. With every line cut into 8 segments instead of the shipped 4
    it opens a few times at most and stays open: the chatter is the 4-segment lumping's, a line
    mode of the coarse lines beating against the spool (tools/bench.py --step-limits sweeps 4 to
    16 segments), not the circuit's."""
    sc = full.circuit.scenario("roll_100kNm")
    sc.end_time, sc.output_interval = 0.21, 10e-6
    name = "valve.v_rear_right_bottom.reverse.lift"

    def openings(system, rtol):
        t, Y, st = integrate_scenario(system, sc, SolverOptions(rtol=rtol, atol_scale=rtol))
        assert st.success
        x = Y[(t >= 0.11) & (t <= 0.21), system.index(name)]
        return int(np.sum((x[:-1] <= 0.0) & (x[1:] > 0.0)))

    coarse = [openings(full, rtol) for rtol in (1e-4, 1e-6)]
    assert coarse[0] > 50
    assert abs(coarse[0] - coarse[1]) <= 0.05 * coarse[1], coarse
    pipes = [n for n, e in full.circuit.edges.items() if e.type == "pipe"]
    fine = hisnet.load(halfcar_path.with_name("fullcar.yaml"), overrides={f"edges.{n}.segments": 8 for n in pipes})
    assert openings(hisnet.assemble(fine), 1e-4) <= 5
