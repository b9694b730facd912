"""CVODE, the default integrator: the band order of the states, agreement with Radau and between
the right-hand sides, and the stability limit that holds its BDF to order 2."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.sparse.csgraph import reverse_cuthill_mckee

import hisnet
from hisnet import compiled
from hisnet.solve import SolverOptions, band_order, integrate_scenario

needs_numba = pytest.mark.skipif(not compiled.available(), reason="numba is not installed")


def half_bandwidths(pattern, perm):
    iperm = np.argsort(perm)
    coo = pattern.tocoo()
    r, c = iperm[coo.row], iperm[coo.col]
    return int((r - c).max()), int((c - r).max())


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
    assert max(lower, upper) <= 16 < half.n_states // 8  # a narrow band: 12 and 14 of 152
    np.testing.assert_array_equal(band_order(pattern), perm)  # seeded: the same order every time


def peaks(system, t, Y):
    out = {"roll": float(Y[:, system.index("body.roll")].max())}
    for n in ("node.right_top.p", "node.left_top.p"):
        out[n] = float(Y[:, system.index(n)].max())
    return out


@pytest.mark.parametrize("options", [SolverOptions(backend="numpy"), SolverOptions(linear_solver="dense")])
def test_cvode_agrees_with_radau_on_the_first_roll_peak(half, options):
    """The first peak of the roll pulse (to 0.25 s) with CVODE, banded or dense, numba or numpy,
    against Radau at a tight tolerance: within the accuracy targets of the default settings."""
    sc = roll_pulse(half, 0.25)
    t, Y, st = integrate_scenario(half, sc, SolverOptions(method="Radau", rtol=1e-7, atol_scale=1e-8))
    ref = peaks(half, t, Y)
    for opts in (SolverOptions(), options):
        t, Y, st = integrate_scenario(half, sc, opts)
        assert st.success and st.method == "CVODE" and st.steps > 0 and st.njev > 0
        got = peaks(half, t, Y)
        assert got["roll"] == pytest.approx(ref["roll"], rel=5e-3)
        for n in ("node.right_top.p", "node.left_top.p"):
            assert got[n] == pytest.approx(ref[n], rel=2e-2)


@needs_numba
def test_numba_and_numpy_right_hand_sides_take_the_same_path(half):
    """The two right-hand sides are equal to rounding; CVODE's runs differ only where its
    finite-difference Jacobians do (the numpy path uses CVODE's own difference quotients), which
    moves the steps, not the figures."""
    sc = roll_pulse(half, 0.25)
    ta, Ya, sa = integrate_scenario(half, sc, SolverOptions(backend="numba"))
    tb, Yb, sb = integrate_scenario(half, sc, SolverOptions(backend="numpy"))
    assert sa.backend == "numba" and sb.backend == "numpy"
    a, b = peaks(half, ta, Ya), peaks(half, tb, Yb)
    for k in a:
        assert a[k] == pytest.approx(b[k], rel=1e-3), k
    assert abs(sa.steps - sb.steps) < 0.1 * sb.steps


@needs_numba
def test_higher_bdf_orders_are_held_back_by_the_lightly_damped_line_modes(half):
    """BDF3-5 are not A-stable: near the imaginary axis (the lines' water-hammer modes, damping
    ratios of a few percent) their error control holds the step down long after the pulse."""
    sc = roll_pulse(half, 2.0)
    counts = {}
    for order in (2, 5):
        _, _, st = integrate_scenario(half, sc, SolverOptions(max_order=order))
        assert st.success
        counts[order] = st.nfev
    assert counts[5] > 5 * counts[2], counts


def test_unknown_settings_are_refused(half):
    sc = roll_pulse(half, 0.01)
    with pytest.raises(hisnet.SolveError, match="linear solver"):
        integrate_scenario(half, sc, SolverOptions(linear_solver="sparse"))
    with pytest.raises(hisnet.SolveError, match="backend"):
        integrate_scenario(half, sc, SolverOptions(backend="fortran"))
