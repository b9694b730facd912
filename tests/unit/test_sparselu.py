"""The sparse LU of CVODE's Newton matrix (hisnet.run.sparselu): exact solves on the shipped cars'
patterns, less work than the band LU it replaces, and a failed pivot said so."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

import hisnet
from hisnet.run import solve, sparselu


def _pattern(path):
    system = hisnet.assemble(hisnet.load(path))
    return sp.coo_matrix(system.jac_sparsity()), sp.csc_matrix(system.jac_sparsity())


def _factor_and_solve(plan, m, b):
    """``m^-1 b`` through :func:`sparselu.factor` and :func:`sparselu.solve` (plain Python)."""
    n = len(b)
    cols = np.repeat(np.arange(n), np.diff(plan["csc_indptr"]))
    data = m[plan["csc_indices"], cols]
    a = np.zeros(plan["n_fill"][0])
    lval, uval, dinv = np.zeros(len(plan["lfrom"])), np.zeros(len(plan["upos"])), np.zeros(n)
    keys = ("src", "diag", "dsrc", "lp", "lpos", "up", "upos", "upd")
    flag = sparselu.factor(data, a, *(plan[k] for k in keys), lval, plan["lfrom"], uval, dinv, np.empty(n))
    x = np.empty(n)
    keys = ("order", "lrp", "lcol", "up", "ucol")
    sparselu.solve(lval, uval, dinv, b, x, np.empty(n), *(plan[k] for k in keys))
    return flag, x


@pytest.mark.parametrize("car", ["halfcar.yaml", "fullcar.yaml"])
def test_solves_equal_dense_lu_on_the_shipped_cars_patterns(halfcar_path, car):
    """Random values on each car's Jacobian pattern, M = I - gamma*J from a small step to one far
    larger than any the integrator takes: the solve is numpy's dense one to round-off."""
    coo, _ = _pattern(halfcar_path.with_name(car))
    n = coo.shape[0]
    plan = sparselu.plan(coo.row, coo.col, n)
    rng = np.random.default_rng(7)
    jac = sp.coo_matrix((rng.normal(size=coo.nnz), (coo.row, coo.col)), shape=(n, n)).toarray()
    for gamma in (1e-5, 1e-2, 1.0):
        m = np.eye(n) - gamma * jac
        b = rng.normal(size=n)
        flag, x = _factor_and_solve(plan, m, b)
        assert flag == 0
        exact = np.linalg.solve(m, b)
        assert np.abs(x - exact).max() <= 1e-9 * np.abs(exact).max()


@pytest.mark.parametrize("car", ["halfcar.yaml", "fullcar.yaml"])
def test_the_factorisation_does_far_less_work_than_the_band_lu(halfcar_path, car):
    """The reason it exists: its updates and solve entries against the band LU's (``l*(l+u)`` per
    state and ``2l+u``) on the same pattern in the band order hisnet gives CVODE."""
    coo, csc = _pattern(halfcar_path.with_name(car))
    n = coo.shape[0]
    plan = sparselu.plan(coo.row, coo.col, n)
    lower, upper = solve.half_bandwidths(csc, solve.band_order(csc))
    assert len(plan["upd"]) * 4 < n * lower * (lower + upper)
    assert len(plan["lfrom"]) + len(plan["upos"]) + n < n * (2 * lower + upper) / 1.5


def test_the_order_is_a_permutation_that_eliminates_leaves_first():
    # a star: the hub (0) has every other node as neighbour; minimum degree takes the leaves first
    n = 6
    rows = np.array([0] * (n - 1) + list(range(1, n)))
    cols = np.array(list(range(1, n)) + [0] * (n - 1))
    s = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    order = sparselu.minimum_degree(s.indptr, s.indices, n)
    assert sorted(order) == list(range(n)) and 0 not in order[: n - 2]  # the hub ties the last leaf
    plan = sparselu.plan(rows, cols, n)
    assert len(plan["upd"]) == n - 1  # no fill: each leaf updates the hub's diagonal once


def test_a_vanishing_pivot_fails_the_factorisation_recoverably():
    """No pivoting: a matrix whose pivot in the fixed order is zero gives 1 (CVODE then retries with
    a smaller step, where M is nearer the identity), never a wrong solve."""
    rows, cols = np.array([0, 1]), np.array([1, 0])
    plan = sparselu.plan(rows, cols, 2)
    swap = np.array([[0.0, 1.0], [1.0, 0.0]])
    flag, _ = _factor_and_solve(plan, swap, np.ones(2))
    assert flag == 1
    flag, _ = _factor_and_solve(plan, swap + np.eye(2), np.ones(2))  # singular: its second pivot is 0
    assert flag == 1
    flag, x = _factor_and_solve(plan, swap + 2.0 * np.eye(2), np.array([3.0, 3.0]))
    assert flag == 0 and np.allclose(x, [1.0, 1.0])


def test_the_work_the_docs_quote_is_the_plans(halfcar_path):
    """README.md and this module's docstring quote the LU's and the band LU's work on the shipped
    cars: those numbers are the plans' and the band order's."""
    import re

    readme = (halfcar_path.parent.parent / "README.md").read_text(encoding="utf-8")
    readme = re.sub(r"\s+", " ", readme)
    doc = re.sub(r"\s+", " ", sparselu.__doc__)
    for car in ("halfcar.yaml", "fullcar.yaml"):
        coo, csc = _pattern(halfcar_path.with_name(car))
        n = coo.shape[0]
        plan = sparselu.plan(coo.row, coo.col, n)
        lower, upper = solve.half_bandwidths(csc, solve.band_order(csc))
        updates, entries = len(plan["upd"]), len(plan["lfrom"]) + len(plan["upos"]) + n
        band_factor, band_solve = n * lower * (lower + upper), n * (2 * lower + upper)
        if car == "fullcar.yaml":
            assert f"half-bandwidths {lower}/{upper}, about {round(band_factor, -4):,}" in doc
            assert f"and {round(band_solve, -3):,} per solve" in doc
            assert f"takes {updates:,} multiply-adds and a solve {entries:,}" in doc
            quoted = (
                f"a factorisation is {updates:,} multiply-adds against the band LU's some {round(band_factor, -4):,}"
            )
            assert quoted in readme
            assert f"a solve {entries:,} entries against {round(band_solve, -3):,}" in readme
        else:
            assert (
                f"(half car: {updates:,} and {entries:,} against the band's {band_factor:,} and {band_solve:,})" in doc
            )
