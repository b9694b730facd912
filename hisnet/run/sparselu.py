"""A sparse LU of CVODE's Newton matrix ``M = I - gamma*J`` on a pattern known before the run.

Why: CVODE's band LU treats the full car's 346 states as a band of half-bandwidths 35/37, about
870,000 multiply-adds per factorisation and 37,000 per solve, and the two took 29 % of the full
car's ``roll_100kNm`` (``perf`` over four runs: ``SUNDlsMat_bandGBTRS`` 17.1 %,
``SUNDlsMat_bandGBTRF`` 11.6 %). The Jacobian's own pattern is much thinner: a hub (the body)
joined to chains (the lines), whose elimination in a minimum-degree order fills in little. On the
full car's pattern the factorisation below takes 14,755 multiply-adds and a solve 4,544 (half car:
5,723 and 1,902 against the band's 72,960 and 7,144). SUNDIALS' own sparse solver, SuperLU_MT,
took as long as the band there (30 % of the run): its symbolic work and supernodes cost more than
such a small matrix saves.

How: :func:`plan` orders the states once per system by minimum degree on the symmetrised pattern
(a node of fewest neighbours eliminated first, its neighbours then joined; ties to the lowest index)
and records the filled pattern of ``L`` and ``U`` and, in loop order, where every update of the
factorisation lands. :func:`factor` and :func:`solve` then run those lists: no search, no
allocation. They are plain Python on numpy arrays, compiled by numba inside CVODE's callbacks
(:mod:`hisnet.run.native`), and run as they are in the tests.

Pivoting: none, the order is fixed. A pivot that falls below :data:`PIVOT_FLOOR` of its
diagonal entry (or is not finite) makes :func:`factor` return 1, SUNDIALS' recoverable failure:
CVODE then retries with a smaller step, where ``M`` is nearer the identity (whose pivots are all
1). ``tests/unit/test_sparselu.py`` checks the solves against dense LU on the shipped cars'
patterns with random values, from ``M`` near the identity to ``M`` far from diagonal
dominance, and
``tests/unit/test_native.py`` a run against the band LU's.
"""

from __future__ import annotations

import numpy as np

#: a pivot smaller than this fraction of its diagonal entry before the elimination fails the
#: factorisation (recoverably)
PIVOT_FLOOR = 1e-10


def minimum_degree(indptr, indices, n: int) -> np.ndarray:
    """The elimination order (an array of the ``n`` indices) of the symmetric pattern given as CSR
    ``indptr``, ``indices`` (with or without its diagonal): repeatedly the node of fewest
    neighbours, lowest index first among equals, its neighbours then made a clique."""
    adj = [set(indices[indptr[i] : indptr[i + 1]].tolist()) - {i} for i in range(n)]
    alive = set(range(n))
    order = []
    for _ in range(n):
        v = min(alive, key=lambda i: (len(adj[i]), i))
        alive.discard(v)
        order.append(v)
        nb = adj[v]
        for a in nb:
            adj[a] |= nb
            adj[a].discard(a)
            adj[a].discard(v)
        adj[v] = set()
    return np.array(order, dtype=np.int64)


def plan(rows, cols, n: int) -> dict[str, np.ndarray]:
    """The arrays :func:`factor` and :func:`solve` run on, for matrices whose nonzeros lie in
    the pattern ``(rows, cols)`` (states as the integrator numbers them) plus the diagonal, stored
    column by column (CSC, rows sorted in each column: ``csc_indptr``, ``csc_indices``, the layout
    of the SUNDIALS sparse matrix the callbacks fill).

    Keys: ``csc_indptr``, ``csc_indices`` (the matrix's structure), ``pos`` (where each
    ``(rows[e], cols[e])`` sits in the matrix's data), ``order`` (new index -> old), ``src``
    (where each matrix entry goes in the filled storage), ``diag`` (each pivot's place there),
    ``dsrc`` (each pivot's entry in the matrix's data), ``lp``/``lpos`` (column ``k`` of ``L``:
    places), ``lrp``/``lcol``/``lfrom`` (row ``i`` of ``L``: columns and places),
    ``up``/``upos``/``ucol`` (row ``k`` of ``U``: places and columns), ``upd`` (the place of every
    update ``a_ij -= l_ik*u_kj``, in loop order), and ``n_fill`` (the filled storage's size, in a
    one-element array)."""
    rows = np.asarray(rows, dtype=np.int64)
    cols = np.asarray(cols, dtype=np.int64)
    r = np.concatenate([rows, np.arange(n)])
    c = np.concatenate([cols, np.arange(n)])
    key = np.unique(c * n + r)  # column-major: the CSC order
    csc_indices = key % n
    csc_indptr = np.searchsorted(key // n, np.arange(n + 1))
    pos = np.searchsorted(key, cols * n + rows)

    # the symmetrised pattern, its minimum-degree order and the fill of the elimination in it
    sym = np.unique(np.concatenate([key, (key % n) * n + key // n]))
    s_rows, s_cols = sym // n, sym % n
    s_ptr = np.searchsorted(s_rows, np.arange(n + 1))
    order = minimum_degree(s_ptr, s_cols, n)
    new = np.empty(n, dtype=np.int64)
    new[order] = np.arange(n)
    higher = [set() for _ in range(n)]
    for a, b in zip(new[s_rows], new[s_cols]):
        if b > a:
            higher[a].add(int(b))
    for k in range(n):
        hk = higher[k]
        for a in hk:
            higher[a] |= {j for j in hk if j > a}
    higher = [sorted(h) for h in higher]
    # filled storage: for each k the diagonal, then column k of L below it, then row k of U right of it
    place = {}
    for k in range(n):
        place[(k, k)] = len(place)
        for i in higher[k]:
            place[(i, k)] = len(place)
        for j in higher[k]:
            place[(k, j)] = len(place)
    diag = np.array([place[(k, k)] for k in range(n)], dtype=np.int64)
    lp, up = [0], [0]
    lpos, upos, ucol, upd = [], [], [], []
    for k in range(n):
        hk = higher[k]
        for i in hk:
            lpos.append(place[(i, k)])
            for j in hk:
                upd.append(place[(i, j)])
        for j in hk:
            upos.append(place[(k, j)])
            ucol.append(j)
        lp.append(len(lpos))
        up.append(len(upos))
    # L row by row (for the forward substitution): row i's entries (i, k), k < i, in order of k
    lower_of = [[] for _ in range(n)]
    for k in range(n):
        for i in higher[k]:
            lower_of[i].append(k)
    lrp = np.cumsum([0] + [len(r) for r in lower_of])
    lcol = [k for r in lower_of for k in r]
    lfrom = [place[(i, k)] for i, r in enumerate(lower_of) for k in r]
    mr, mc = csc_indices, np.repeat(np.arange(n), np.diff(csc_indptr))
    src = np.array([place[(int(new[i]), int(new[j]))] for i, j in zip(mr, mc)], dtype=np.int64)
    dsrc = np.searchsorted(key, order * n + order)  # each pivot's own entry in the matrix's data

    def i64(x):
        return np.ascontiguousarray(x, dtype=np.int64)

    return dict(
        csc_indptr=i64(csc_indptr),
        csc_indices=i64(csc_indices),
        pos=i64(pos),
        order=i64(order),
        src=i64(src),
        diag=i64(diag),
        dsrc=i64(dsrc),
        lp=i64(lp),
        lpos=i64(lpos),
        lrp=i64(lrp),
        lcol=i64(lcol),
        lfrom=i64(lfrom),
        up=i64(up),
        upos=i64(upos),
        ucol=i64(ucol),
        upd=i64(upd),
        n_fill=i64([len(place)]),
    )


def factor(data, a, src, diag, dsrc, lp, lpos, up, upos, upd, lval, lfrom, uval, dinv, row) -> int:
    """LU of the matrix whose CSC data is ``data`` (the structure of :func:`plan`) into the filled
    storage ``a``, in place, and the factors as :func:`solve` reads them: ``lval`` (``L`` row by
    row, from ``a`` at ``lfrom``), ``uval`` (``U`` row by row) and ``dinv`` (one over each pivot);
    0, or 1 when a pivot is below :data:`PIVOT_FLOOR` of its diagonal entry or not finite (the
    arrays are then not a factorisation). ``row`` (n of scratch) holds the pivot's row of ``U``
    while the rows below it are updated, which no update touches: the same arithmetic as reading
    it from ``a``, without an indirect load in the inner loop."""
    for p in range(len(a)):
        a[p] = 0.0
    for e in range(len(src)):
        a[src[e]] = data[e]
    t = 0
    for k in range(len(diag)):
        d = a[diag[k]]
        if not abs(d) > PIVOT_FLOOR * abs(data[dsrc[k]]):
            return 1
        inv = 1.0 / d
        u0 = up[k]
        nu = up[k + 1] - u0
        for ui in range(nu):
            row[ui] = a[upos[u0 + ui]]
        for li in range(lp[k], lp[k + 1]):
            p = lpos[li]
            m = a[p] * inv
            a[p] = m
            for ui in range(nu):
                a[upd[t + ui]] -= m * row[ui]
            t += nu
    for k in range(len(diag)):
        dinv[k] = 1.0 / a[diag[k]]
    for e in range(len(lfrom)):
        lval[e] = a[lfrom[e]]
    for e in range(len(upos)):
        uval[e] = a[upos[e]]
    return 0


def solve(lval, uval, dinv, b, x, z, order, lrp, lcol, up, ucol) -> None:
    """``x`` = M^-1 ``b`` from the factors of :func:`factor` (``z``: n of scratch; ``b`` and
    ``x`` may be the same array): forward substitution row by row of ``L`` (``lrp``, ``lcol``),
    then back substitution row by row of ``U`` (``up``, ``ucol``), each a gather into one sum."""
    n = len(order)
    for i in range(n):
        s = b[order[i]]
        for e in range(lrp[i], lrp[i + 1]):
            s -= lval[e] * z[lcol[e]]
        z[i] = s
    for k in range(n - 1, -1, -1):
        s = z[k]
        for e in range(up[k], up[k + 1]):
            s -= uval[e] * z[ucol[e]]
        z[k] = s * dinv[k]
    for k in range(n):
        x[order[k]] = z[k]
