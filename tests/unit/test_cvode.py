"""CVODE, the default integrator: the band order of the states, agreement with Radau and between
the right-hand sides, and the stability limit that holds its BDF to order 2."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.sparse.csgraph import reverse_cuthill_mckee

import hisnet
from hisnet.assembly import compiled
from hisnet.run.solve import SolverOptions, band_order, half_bandwidths, integrate_scenario

needs_numba = pytest.mark.skipif(not compiled.available(), reason="numba is not installed")


@pytest.fixture(scope="module")
def half(halfcar_path):
    return hisnet.assemble(hisnet.load(halfcar_path))


def roll_pulse(system, end_time):
    return dataclasses.replace(system.circuit.scenario("roll_50kNm"), end_time=end_time)


def test_band_order_is_a_permutation_narrower_than_plain_rcm(half):
    pattern = half.jac_sparsity().tocsc()
    perm = band_order(pattern)
    assert sorted(perm.tolist()) == list(range(half.n_states))
    lower, upper = half_bandwidths(pattern, perm)
    sym = (pattern + pattern.T).tocsr()
    plain = half_bandwidths(pattern, np.asarray(reverse_cuthill_mckee(sym, symmetric_mode=True)))
    assert lower * (lower + upper) <= plain[0] * (plain[0] + plain[1])
    # a narrow band: 15 and 17 of 152 (12 and 14 with pressure states; with mass states every flow out of
    # a chamber also sees the displacements that set the chamber's volume)
    assert max(lower, upper) <= 20 < half.n_states // 7
    np.testing.assert_array_equal(band_order(pattern), perm)  # seeded: the same order every time


@pytest.mark.parametrize("name", ["fullcar", "triaxle"])
def test_the_spectral_order_narrows_the_band_of_a_body_joined_to_long_lines(halfcar_path, name, monkeypatch):
    """A hub (the body's velocities, which every chamber sees) joined to long chains (the lines):
    RCM's level sets hold a segment of every line at once, the Fiedler vector lays the chains end
    to end. Band LU costs ``l*(l+u)`` a column: at least 40 % less than the best of RCM's tries."""
    from hisnet.run import solve

    system = hisnet.assemble(hisnet.load(halfcar_path.with_name(f"{name}.yaml")))
    pattern = system.jac_sparsity().tocsc()
    lower, upper = half_bandwidths(pattern, band_order(pattern))
    monkeypatch.setattr(solve, "_spectral_orders", lambda sym: [])
    rcm_lower, rcm_upper = half_bandwidths(pattern, band_order(pattern))
    assert lower * (lower + upper) < 0.6 * rcm_lower * (rcm_lower + rcm_upper)
    assert max(lower, upper) < system.n_states // 6


def peaks(system, t, Y):
    out = {"roll": float(Y[:, system.index("body.roll")].max())}
    for n in ("right_top", "left_top"):
        out[f"node.{n}.p"] = float(system.node_pressure(Y, n).max())
    return out


@pytest.fixture(scope="module")
def first_peak(half):
    """The roll pulse to its first peak (0.25 s), and Radau's run of it at a tight tolerance."""
    sc = roll_pulse(half, 0.25)
    t, Y, _ = integrate_scenario(half, sc, SolverOptions(method="Radau", rtol=1e-7, atol_scale=1e-8))
    return sc, peaks(half, t, Y)


@pytest.fixture(scope="module")
def numpy_run(half, first_peak):
    """CVODE's default settings with the numpy right-hand side (slow: shared by two tests)."""
    return integrate_scenario(half, first_peak[0], SolverOptions(backend="numpy"))


@pytest.mark.parametrize("options", ["numpy", SolverOptions(linear_solver="dense")])
def test_cvode_agrees_with_radau_on_the_first_roll_peak(half, first_peak, numpy_run, options):
    """The first peak of the roll pulse (to 0.25 s) with CVODE, banded or dense, numba or numpy,
    against Radau at a tight tolerance: within the accuracy targets of the default settings."""
    sc, ref = first_peak
    runs = [integrate_scenario(half, sc, SolverOptions())]
    runs.append(numpy_run if options == "numpy" else integrate_scenario(half, sc, options))
    for t, Y, st in runs:
        assert st.success and st.method == "CVODE" and st.steps > 0 and st.njev > 0
        got = peaks(half, t, Y)
        assert got["roll"] == pytest.approx(ref["roll"], rel=5e-3)
        for n in ("node.right_top.p", "node.left_top.p"):
            assert got[n] == pytest.approx(ref[n], rel=2e-2)


@needs_numba
def test_numba_and_numpy_right_hand_sides_take_the_same_path(half, first_peak, numpy_run):
    """The two right-hand sides are equal to rounding; CVODE's runs differ only where its
    finite-difference Jacobians do (the numpy path uses CVODE's own difference quotients), which
    moves the steps, not the figures."""
    ta, Ya, sa = integrate_scenario(half, first_peak[0], SolverOptions(backend="numba"))
    tb, Yb, sb = numpy_run
    assert sa.backend == "numba" and sb.backend == "numpy"
    a, b = peaks(half, ta, Ya), peaks(half, tb, Yb)
    for k in ("roll", "node.right_top.p"):  # the first peaks (left_top still rises at 0.25 s)
        assert a[k] == pytest.approx(b[k], rel=1e-3), k
    assert abs(sa.steps - sb.steps) < 0.1 * sb.steps


@needs_numba
def test_higher_bdf_orders_are_held_back_by_the_lightly_damped_line_modes(half):
    """BDF3-5 are not A-stable: near the imaginary axis (the lines' water-hammer modes, damping
    ratios of a few percent) their error control holds the step down long after the pulse. On the
    half car's 2 s roll pulse orders 3, 4 and 5 took 12.1, 9.9 and 3.3 times BDF2's right-hand
    sides (8,762); order 5's count moves most with round-off (7.8 times before a change of the
    pressure recovery's start that left the pressures as they were to 1e-10), so each order is held
    to twice BDF2's and their median to four times."""
    sc = roll_pulse(half, 2.0)
    counts = {}
    for order in (2, 3, 4, 5):
        _, _, st = integrate_scenario(half, sc, SolverOptions(max_order=order))
        assert st.success
        counts[order] = st.nfev
    higher = [counts[k] / counts[2] for k in (3, 4, 5)]
    assert min(higher) > 2 and np.median(higher) > 4, counts  # on a smooth problem they take far fewer


def test_unknown_settings_are_refused(half):
    sc = roll_pulse(half, 0.01)
    with pytest.raises(hisnet.SolveError, match="linear solver"):
        integrate_scenario(half, sc, SolverOptions(linear_solver="sparse"))
    with pytest.raises(hisnet.SolveError, match="backend"):
        integrate_scenario(half, sc, SolverOptions(backend="fortran"))


def test_the_cycle_bound_keeps_bdf2_phase_lag_out_of_the_ring_down(half):
    """After the pulse BDF2's error control would stretch the step, where its phase error, about
    (omega*h)^2/3, builds up over the ring-down; 80 steps per wheel-hop period (the default) hold
    it. Measured against a tight run (CVODE at rtol 1e-8 and 200 steps per period, which agreed
    with scipy's Radau at rtol 1e-6 to 3e-5 in the fitted roll stiffness): after 1 s, where the
    roll has decayed to 0.22 % of its peak, the bounded run's error is 0.39 % of that tail's
    amplitude and the unbounded run's 2.8 %, 7.3 times more (medians over rtol 0.8e-4 to 1.2e-4 in
    nine steps); over the whole record the bounded runs are within 2.6e-5 of the peak (their
    median) and 4.2e-5 at worst.

    Why medians over neighbouring tolerances: so small a tail's error follows the step sequence,
    which a change at round-off reshuffles. Over those nine tolerances the bounded run's tail error
    ranges from 0.11 % to 1.0 %, the unbounded run's from 1.8 % to 3.5 %. The fluid's laws
    written again to the same values within a few ulp (their enthalpy taken from the pressure
    recovery's last iterate) moved the median of five of them, rtol 0.9e-4 to 1.1e-4, from 0.48 %
    to 0.66 %; over seventeen, 0.8e-4 to 1.2e-4, it is 0.32 % (the unbounded 2.3 %).

    Why not the stiffness fitted to that tail: it moves by 3 % (71,682 against 73,903 N*m/rad) for
    a record error of 3.6e-5 of the peak, most of it a static offset of 5e-8 rad, while
    neighbouring settings (rtol 0.95e-4 to 1.02e-4, 78 to 82 steps per period) fit within 0.5 %:
    the fit of so small a tail is too sensitive to judge an integrator by."""
    from hisnet.run.solve import cycle_step

    assert cycle_step(half, 40.0) == pytest.approx(1.0 / (40.0 * 10.57), rel=2e-3)  # wheel hop 10.57 Hz
    assert cycle_step(half, 0.0) == float("inf")
    tight = hisnet.simulate(half, "roll_50kNm", SolverOptions(rtol=1e-8, steps_per_cycle=200))
    ref = tight["body.roll"]
    late = tight.time >= 1.0  # the ring-down, where the step would stretch
    tail = np.max(np.abs(ref[late]))
    assert tail < 0.01 * np.max(np.abs(ref))

    def errors(options):
        roll = hisnet.simulate(half, "roll_50kNm", options)["body.roll"]
        e = np.abs(roll - ref)
        return e.max() / np.max(np.abs(ref)), e[late].max() / tail

    bounded, free, record = [], [], []
    for rtol in np.linspace(0.8e-4, 1.2e-4, 9):
        whole, late_error = errors(SolverOptions(rtol=rtol))
        record.append(whole)
        bounded.append(late_error)
        free.append(errors(SolverOptions(rtol=rtol, steps_per_cycle=0))[1])
    assert np.median(record) < 1e-4 and max(record) < 1e-3  # issue 21's whole-record bound
    assert np.median(bounded) < 6e-3 and np.median(free) > 3 * np.median(bounded), (bounded, free)


def test_a_step_that_loses_fluid_mass_is_redone_and_the_mass_holds(halfcar_path):
    """An accumulator precharged near the static pressure empties during the roll pulse: its
    node's compliance falls some 1e5-fold within the 2 % band, where CVODE's modified Newton
    iteration, on a Jacobian from before, accepted steps that lost 73 % of a circuit's fluid. The
    mass guard finds the loss and Radau redoes the segment; the run then holds every closed
    circuit's mass and empties the accumulator to the vapour pressure, as a tight run does."""
    overrides = {"nodes.acc1.precharge_pressure": "1.6 MPa"}
    system = hisnet.assemble(hisnet.load(halfcar_path, overrides=overrides))
    sc = roll_pulse(system, 0.2)
    t, Y, st = integrate_scenario(system, sc, SolverOptions())
    assert st.success
    m = np.array([system.fluid_mass(y) for y in Y])
    assert np.all(np.abs(m - m[0]) <= 50 * 1e-4 * m[0])
    tight_t, tight_Y, _ = integrate_scenario(system, sc, SolverOptions(rtol=1e-6, atol_scale=1e-6))
    acc, tight_acc = system.node_pressure(Y, "acc1"), system.node_pressure(tight_Y, "acc1")
    assert acc.min() == pytest.approx(tight_acc.min(), rel=0.5)  # both near 2 kPa
    assert acc.min() < 10e3


def test_the_mass_guard_does_not_scale_with_rtol(half):
    """At rtol 0.1 the guard used to allow 50 x rtol = 500 % of the mass (issue 13)."""
    from hisnet.run.solve import MASS_TOL, _MassGuard

    guard = _MassGuard(half, 0.1)
    assert guard.active and guard.tol == MASS_TOL <= 1e-6
    y = half.initial_state()
    guard.start(0.0, y, 1)
    lost = y.copy()
    m0 = half.fluid_mass(y)[0]
    lost[half.index("node.acc1.m")] -= 1e-5 * m0 / half.cap[half.node_names.index("acc1")]  # 1e-5 of the oil
    assert guard._holds(y) and not guard._holds(lost)
    rng = np.random.default_rng(3)
    z = y + rng.uniform(-0.2, 0.2, len(y)) * half.layout.typical_array()
    assert guard._total(z) == pytest.approx(half.fluid_mass(z) + half.boundary_mass(z), rel=1e-14)


def test_the_step_count_read_from_the_rhs_calls_is_cvodes_own():
    """The rule that counts CVODE's steps from its rhs calls' times (scikit-sundae reports none),
    applied to the calls of a loop of CVODE's own onestep mode on a damped oscillator (each new
    time that loop returns is one step): the same count, within the few start-up calls of the
    first-step estimate; the retries it sees are retries (fewer than the steps)."""
    from sksundae.cvode import CVODE

    from hisnet.run.solve import _StepCounter

    omega, zeta = 2 * np.pi * 10.0, 0.02
    count = _StepCounter(0.0)

    def rhs(t, y, out):
        count(t)
        out[0] = y[1]
        out[1] = -(omega**2) * y[0] - 2 * zeta * omega * y[1]

    t_end = 1.0
    cv = CVODE(rhs, method="BDF", rtol=1e-6, atol=1e-9, max_order=2, linsolver="dense")
    cv.init_step(0.0, np.array([1.0, 0.0]))
    own, t = 0, 0.0
    while t < t_end:
        r = cv.step(t_end, method="onestep", tstop=t_end)
        assert r.success
        own, t = own + 1, float(r.t)
    assert own > 1000
    assert own <= count.steps <= own + 3, (count.steps, own)
    assert 0 < count.rejected < 0.1 * own
