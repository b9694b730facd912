"""Operating points and linearisations of an assembled system: where a run starts and what the
analyses linearise about.

Takes a :class:`~hisnet.assembly.system.System`; gives states and Jacobians:

* :func:`static_equilibrium` (the static state under constant loads and road heights),
  :func:`steady_state` (every rate zero under constant source flows too) and :func:`start_state`
  (what a scenario's ``start`` key asks for: rest or steady);
* :func:`jacobian` (dense central differences over the state), :class:`GroupedJacobian` (sparse,
  columns of one colour together) and :func:`pressure_jacobian` in :class:`PressureCoordinates`
  (clean at any stiffness of the oil).

This stage sits between the assembly and the integration: :mod:`hisnet.run.solve` starts its runs here,
and :mod:`hisnet.analysis`, :mod:`hisnet.analysis.frequency` and :mod:`hisnet.analysis.handling` linearise here, so
none of them reaches another for these. :mod:`hisnet.analysis` re-exports every public name.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from hisnet.assembly.system import colour_columns
from hisnet.errors import AnalysisError, Issue, PhysicalError, SchemaError

FloatArray = np.ndarray

#: relative step of the central differences (times each state's typical size). 1e-8: with the
#: mass-like fluid states of the newer assembly a step of 1e-6 typical sizes already left the
#: linear range of the right-hand side (the static gain of a test circuit came out 10 % stiff and
#: grew with the step); 1e-8 agrees with the static stiffness and an independent impedance model on
#: both formulations.
REL_STEP = 1e-8


def jacobian(system, y=None, f_ext=None, rel_step: float = 1e-6, states=None) -> np.ndarray:
    """Dense d(rhs)/dy at state ``y`` (default: static equilibrium) by central differences, each
    state stepped by ``rel_step`` (one value, or one per state) times its typical size. ``states``
    (indices) restricts rows and columns to those states, e.g. the hydraulic block of a rig."""
    y0 = system.initial_state() if y is None else np.asarray(y, dtype=float)
    return _dense_differences(system, system.rhs, y0, f_ext, rel_step, states)


def _dense_differences(system, fun, x0, f_ext, rel_step, states=None) -> np.ndarray:
    """Dense d(fun)/dx at ``x0`` by central differences, one column at a time, each coordinate
    stepped by ``rel_step`` (one value, or one per coordinate) times its typical size; ``states``
    restricts rows and columns."""
    f = np.zeros(system.mech.n) if f_ext is None else f_ext
    q = np.zeros(len(system.source_names))
    typical = system.layout.typical_array()
    idx = np.arange(len(x0)) if states is None else np.asarray(states, dtype=int)
    J = np.empty((len(idx), len(idx)))
    steps = np.broadcast_to(np.asarray(rel_step, dtype=float), typical.shape)
    for col, j in enumerate(idx):
        h = steps[j] * typical[j]
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        J[:, col] = (fun(0.0, xp, f, q)[idx] - fun(0.0, xm, f, q)[idx]) / (2.0 * h)
    return J


class PressureCoordinates:
    """The state with each node's mass state replaced by its pressure (Pa), for linearising.

    The right-hand side recovers a node's pressure from its mass, and that recovery carries a
    round-off of some ``eps*beta`` (:func:`hisnet.assembly.system.recover_pressure`): 0.2 to 2 Pa with a
    near-rigid oil of 1e15 Pa, as much as a difference step of the Jacobian may move a pressure
    before it reaches into a valve's regularised law at rest. In these coordinates the pressures
    are held, not recovered, a stroke moves no pressure, and the difference quotients are clean at
    any stiffness and insensitive to the step (1e-6 and 1e-8 of the typical sizes give the shipped
    half car's slow eigenvalues to 5e-8). A node's mass is ``m = V(p, V_g)/v(p)``
    with ``V_g`` its geometric volume (chamber strokes, spool lifts), so its pressure moves as

        dp/dt = (dm/dt - (dV_g/dt)/v) / (dm/dp),   dm/dp = (dV/dp)/v - V (dv/dp)/v^2,

    and every other state is as in the right-hand side. The change of coordinates is smooth, so
    the Jacobians in both have the same eigenvalues at an equilibrium; :meth:`tangent` maps a
    vector of these coordinates to the state's."""

    def __init__(self, system):
        self.system = system
        self.pp = system.pp

    def coordinates(self, y) -> np.ndarray:
        """``y`` with its mass states replaced by the node pressures."""
        z = np.array(y, dtype=float)
        z[..., self.pp] = self.system.pressures(y)
        return z

    def state(self, z) -> np.ndarray:
        """The state whose nodes hold the pressures of ``z`` at its geometry."""
        return self.system.state_at(z, z[..., self.pp])

    def _dm_dp(self, z):
        s = self.system
        p = z[self.pp]
        V, dV = s._volume_at(p, s._geometric_volume(z))
        v, dv = s.fluid.properties(p)[:2]
        return dV / v - V * dv / v**2, v

    def rhs(self, t, z, f_ext, q_src, road=None) -> np.ndarray:
        """dz/dt: the right-hand side at the held pressures, its mass rates turned into pressure rates."""
        s = self.system
        p = z[self.pp]
        dy = s.rhs(t, self.state(z), f_ext, q_src, road, p=p)
        dm_dp, v = self._dm_dp(z)
        m_dot = s.cap * dy[self.pp]  # the mass state is p_static + (m - m_static)/cap
        vg_dot = s._geometric_volume(dy) - s.v_rigid  # linear in the strokes and lifts
        dz = dy.copy()
        dz[self.pp] = (m_dot - vg_dot / v) / dm_dp
        return dz

    def sparsity(self) -> sp.csr_matrix:
        """Structural non-zeros of d(dz/dt)/dz: the state Jacobian's, and in a node's row also
        those of its strokes' and lifts' rates and the strokes and lifts themselves (its volume)."""
        s = self.system
        P = sp.csr_matrix(s.jac_sparsity(), dtype=float)
        P.data[:] = 1.0
        n = s.n_states
        bs = sp.csr_matrix((np.abs(s.BS) > 0).astype(float))
        extra = bs @ P[s.mq] + _columns(bs, np.arange(s.mq.start, s.mq.stop), n)
        if len(s.spool_states):
            bx = sp.csr_matrix((np.abs(s.Bx_spool) > 0).astype(float))
            extra = extra + bx @ P[s.spool_states] + _columns(bx, s.spool_states, n)
        rows = np.arange(s.pp.start, s.pp.stop)
        lift = sp.csr_matrix((np.ones(s.n_p), (rows, np.arange(s.n_p))), shape=(n, s.n_p))
        out = (P + lift @ extra).tocsr()
        out.data[:] = 1.0
        return out

    def tangent(self, z, dz) -> np.ndarray:
        """The state's change for a small change ``dz`` of these coordinates at ``z``."""
        s = self.system
        dm_dp, v = self._dm_dp(z)
        d = np.array(dz)
        dvg = s._geometric_volume(d) - s.v_rigid
        d[self.pp] = (dm_dp * dz[self.pp] + dvg / v) / s.cap
        return d


def _columns(block, cols, n) -> sp.csr_matrix:
    """``block`` (rows, len(cols)) placed at columns ``cols`` of a matrix of ``n`` columns."""
    block = sp.coo_matrix(block)
    return sp.csr_matrix((block.data, (block.row, np.asarray(cols)[block.col])), shape=(block.shape[0], n))


def pressure_jacobian(system, y=None, f_ext=None, rel_step: float = 1e-6) -> np.ndarray:
    """Dense Jacobian in :class:`PressureCoordinates` at state ``y`` (default: static
    equilibrium), by central differences, each coordinate stepped by ``rel_step`` of its typical
    size (a mass state's typical size is a pressure's). Exact to the difference quotient however
    stiff the fluid, where :func:`jacobian`'s quotients of the mass states carry the pressure
    recovery's round-off."""
    y0 = system.initial_state() if y is None else np.asarray(y, dtype=float)
    pc = PressureCoordinates(system)
    return _dense_differences(system, pc.rhs, pc.coordinates(y0), f_ext, rel_step)


class GroupedJacobian:
    """Central-difference d(rhs)/dy over the structural pattern, columns of one colour together,
    each stepped by ``rel_step`` of its typical size. ``columns`` (indices) differences only those
    columns; the others are left structurally empty."""

    def __init__(self, system, rhs, pattern=None, rel_step: float = REL_STEP, columns=None):
        pattern = sp.csc_matrix(system.jac_sparsity() if pattern is None else pattern, dtype=float)
        eye = sp.identity(system.n_states, format="csc")
        if columns is not None:
            keep = sp.diags(np.isin(np.arange(system.n_states), columns).astype(float))
            pattern, eye = pattern @ keep, eye @ keep
        pattern = (pattern + eye).tocsc()
        if columns is not None:
            pattern.eliminate_zeros()  # the columns left out
        pattern.sum_duplicates()
        pattern.sort_indices()
        self.pattern = pattern
        groups = [np.asarray(g, dtype=int) for g in colour_columns(pattern)]
        if columns is not None:  # an empty column is in no colour: it is not differenced
            groups = [g[np.isin(g, columns)] for g in groups]
        self.groups = [g for g in groups if len(g)]
        self.rhs = rhs
        self.h = rel_step * system.layout.typical_array()
        col_of = np.repeat(np.arange(pattern.shape[1]), np.diff(pattern.indptr))
        #: per colour: the data entries it fills, their rows and their columns' steps
        self.fill = []
        for g in self.groups:
            sel = np.nonzero(np.isin(col_of, g))[0]
            self.fill.append((sel, pattern.indices[sel], self.h[col_of[sel]]))

    def __call__(self, y, f, q, road, central: bool = True) -> sp.csc_matrix:
        p = self.pattern
        return sp.csc_matrix((self.data(y, f, q, road, central), p.indices, p.indptr), shape=p.shape)

    def data(self, y, f, q, road, central: bool = True) -> FloatArray:
        """The non-zeros in the order of ``pattern``'s CSC data."""
        p = self.pattern
        data = np.empty(p.nnz)
        f0 = None if central else self.rhs(0.0, y, f, q, road).copy()
        for g, (sel, rows, hs) in zip(self.groups, self.fill):
            d = np.zeros_like(y)
            d[g] = self.h[g]
            fp = self.rhs(0.0, y + d, f, q, road).copy()
            fm = self.rhs(0.0, y - d, f, q, road) if central else f0
            data[sel] = (fp[rows] - fm[rows]) / ((2.0 if central else 1.0) * hs)
        return data


#: load shares of the continuation static_equilibrium falls back on when the full load fails
CONTINUATION_SHARES = (0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0)
#: absolute step of the central differences of static_equilibrium's Jacobian, in its scaled unknowns
#: (1e-8 m of a displacement, 2 Pa of a circuit pressure at 2 MPa static)
STATIC_JACOBIAN_STEP = 1e-6


def static_equilibrium(system, f_ext=None, road=None, fixed_dofs=None, fixed_values=None, tol: float = 1e-10):
    """The static state under constant generalised loads ``f_ext`` and a constant road height
    ``road`` (m per corner): velocities, flows and spool motions zero, every node of a fluid
    circuit at one pressure, and the fluid mass of every closed circuit that of the initial state.

    Newton's method (``scipy.optimize.root``, hybrid Powell) on the displacements and the circuit
    pressures, with the residual taken from the assembled right-hand side (the body and wheel
    accelerations, times their masses) and :meth:`System.fluid_mass`, and its Jacobian from central
    differences of absolute step ``STATIC_JACOBIAN_STEP`` in the scaled unknowns (MINPACK's own
    difference step is relative to each unknown: on one that symmetry holds at zero but round-off
    leaves at 1e-14, such as the pitch under a lateral load, it falls to 1e-18 and below, its column of the
    Jacobian comes out zero, and the step that follows is NaN). ``fixed_dofs`` (indices of
    mechanical degrees of freedom) are held at ``fixed_values``; their rows of the force balance
    are left out (the constraint carries them). Returns ``(y, reaction)``: the state, and the
    generalised force of each mechanical degree of freedom left unbalanced (non-zero only on the
    fixed ones)."""
    from scipy.optimize import root

    mech = system.mech
    n = mech.n
    y0 = system.initial_state()
    f = np.zeros(n) if f_ext is None else np.asarray(f_ext, dtype=float)
    road_in = None if road is None else (np.asarray(road, dtype=float), np.zeros(len(mech.corner_names)))
    fixed_dofs = np.asarray([] if fixed_dofs is None else fixed_dofs, dtype=int)
    free = np.setdiff1d(np.arange(n), fixed_dofs)
    ids, closed, p_open = system.fluid_circuits()
    m0 = system.fluid_mass(y0)
    q_src = np.zeros(len(system.source_names))
    q_scale = 1e-2
    p_scale = max(system.p_static, 1e5)
    f_scale = max(float(np.max(np.abs(f))) if f.size else 0.0, float(mech.body_mass) * 9.80665 * 1e-3)
    y_base = y0.copy()
    if len(fixed_dofs):
        y_base[fixed_dofs] = np.zeros(len(fixed_dofs)) if fixed_values is None else fixed_values
    p_nodes = np.where(np.isnan(p_open[ids]), 0.0, p_open[ids]) if system.n_p else np.zeros(0)

    def state(u):
        y = y_base.copy()
        y[free] = u[: len(free)] * q_scale
        pc = np.full(len(p_open), np.nan)
        pc[closed] = system.p_static + u[len(free) :] * p_scale
        p = p_nodes.copy()
        sel = np.isin(ids, closed)
        p[sel] = pc[ids[sel]]
        return system.state_at(y, p)

    def residual(u, share=1.0):
        y = state(u)
        rd = None if road_in is None else (share * road_in[0], road_in[1])
        gen = system.rhs(0.0, y, share * f, q_src, rd)[system.mv] * mech.mass
        mass = (system.fluid_mass(y)[closed] - m0[closed]) / m0[closed]
        return np.concatenate([gen[free] / f_scale, mass * 1e3])

    def jacobian(u, share=1.0):
        h = STATIC_JACOBIAN_STEP
        jac = np.empty((len(u), len(u)))
        for j in range(len(u)):
            e = np.zeros(len(u))
            e[j] = h
            jac[:, j] = (residual(u + e, share) - residual(u - e, share)) / (2.0 * h)
        return jac

    def solve(u_start, share):
        sol = root(residual, u_start, args=(share,), jac=jacobian, method="hybr", options={"xtol": tol})
        r = residual(sol.x, share)
        return sol, bool(np.all(np.isfinite(r)) and np.max(np.abs(r)) <= 1e-6), r

    u0 = np.zeros(len(free) + len(closed))
    sol, ok, r = solve(u0, 1.0)
    if not ok:
        # continuation in the load, should a large load leave Newton's start (the unloaded state)
        # outside its basin: each share starts from the equilibrium of the one before
        u = u0
        for share in CONTINUATION_SHARES:
            sol, ok, r = solve(u, share)
            if not ok:
                break
            u = sol.x
    if not ok:
        raise AnalysisError(f"no static equilibrium found ({sol.message.strip()}; residual {np.max(np.abs(r)):.3g})")
    y = state(sol.x)
    reaction = system.rhs(0.0, y, f, q_src, road_in)[system.mv] * mech.mass
    reaction[free] = 0.0
    return y, reaction


# -- steady state ---------------------------------------------------------------------------------
#: largest scaled residual of a steady state: each rate over the largest change that a step of one
#: typical size (:meth:`StateLayout.typical_array`) of any state makes to it, so every state lies
#: within about 1e-10 of its typical size of the root (some 1e-4 Pa of a pressure). The floor is
#: near 1e-12: the pressures recovered from the mass states carry their recovery's last Newton step
#: (:data:`hisnet.assembly.system.NEWTON_PTOL`; some 1e-6 Pa), a circuit's mass constraint some eps*beta
STEADY_TOL = 1e-10
#: Newton iterations steady_state allows at each share of the source flows
STEADY_MAX_ITER = 40


class SteadyStateError(AnalysisError):
    """No steady state exists, or none was found. ``expected``, ``found`` and ``hint`` complete
    the message, for :func:`start_state`'s located error."""

    def __init__(self, message: str, expected: str, found: str, hint: str):
        super().__init__(message)
        self.expected, self.found, self.hint = expected, found, hint


def _reservoir_circuits(system) -> set[int]:
    """The fluid circuits that an edge joins to a reservoir (a fixed-pressure node)."""
    n_p = system.n_p
    ids = np.asarray(system.fluid_circuit, dtype=int)
    return {int(ids[min(a, z)]) for a, z in zip(system.flow_from, system.flow_to) if (a < n_p) != (z < n_p)}


def _members(system, c: int) -> str:
    names = system.circuit_members[c]
    return ", ".join(names[:4]) + (f" and {len(names) - 4} more" if len(names) > 4 else "")


def steady_state(
    system,
    f_ext=None,
    q_src=None,
    road=None,
    road_rate=None,
    rhs=None,
    tol: float = STEADY_TOL,
    full_output: bool = False,
):
    """The steady state under constant generalised loads ``f_ext`` (N, N*m per degree of freedom),
    source flows ``q_src`` (m^3/s per flow source, positive into the circuit), road heights
    ``road`` (m per corner) and road rates ``road_rate`` (m/s per corner; both None: a flat road):
    every state's rate zero, except the boundary states (the mass that has left through each
    reservoir and flow source), which integrate a steady outflow and keep their initial value, 0.

    A fluid circuit that no reservoir holds (closed, or fed by flow sources alone) keeps the fluid
    mass of :meth:`System.initial_state`: its node equations sum to the rate of that mass, so they
    are singular, and one of them (its first node's) gives way to the mass constraint (the mass
    :func:`static_equilibrium` holds too). Such a circuit has no steady state when its source flows do not sum
    to zero (its mass grows without bound): :class:`SteadyStateError`.

    Newton's method on all other states from :func:`static_equilibrium` under the same loads and
    road (the steady state when nothing flows), with the Jacobian of the right-hand side by central
    differences over its sparsity pattern, the columns of one colour together
    (:class:`GroupedJacobian`), and the constraint rows exact (a node's mass is linear in
    its state). The unknowns are scaled by their typical sizes and each residual row by the largest
    entry of its scaled Jacobian row at the start, so ``tol`` bounds each rate relative to what a
    typical-size change of a state does to it. Each step is halved until the residual's 2-norm
    falls. Should Newton fail, the source flows are brought in by the shares of
    ``CONTINUATION_SHARES``, each started from the state of the one before. ``rhs`` (default
    :meth:`System.rhs`) is the right-hand side to use, e.g. a compiled kernel's
    (:func:`hisnet.run.solve.rhs_backend`).

    Returns the state; with ``full_output``, ``(y, info)`` with ``info`` holding ``iterations``
    (Newton steps in all), ``jacobians`` and ``residual`` (the largest scaled residual). Raises
    :class:`SteadyStateError` when there is no steady state, when Newton's method fails, and when
    the state found holds a negative absolute pressure (a cavity beyond the model's range).
    """
    import scipy.sparse as sp
    from scipy.sparse.linalg import splu

    mech = system.mech
    n = system.n_states
    f = np.zeros(mech.n) if f_ext is None else np.asarray(f_ext, dtype=float)
    q = np.zeros(len(system.source_names)) if q_src is None else np.asarray(q_src, dtype=float)
    corners = len(mech.corner_names)
    road_in = None
    if road is not None or road_rate is not None:
        road_in = tuple(np.zeros(corners) if r is None else np.asarray(r, dtype=float) for r in (road, road_rate))
    fun = system.rhs if rhs is None else rhs
    ids = np.asarray(system.fluid_circuit, dtype=int)
    held = _reservoir_circuits(system)
    sealed = np.array([c for c in range(len(system.cap_circuit)) if c not in held], dtype=int)
    for c in sealed:
        mine = [j for j, node in enumerate(system.source_nodes) if ids[node] == c]
        inflow = float(np.sum(q[mine])) if mine else 0.0
        if abs(inflow) > 1e-12 * float(np.sum(np.abs(q[mine]))):  # more than the round-off of their sum
            raise SteadyStateError(
                f"no steady state: the flow sources feed {inflow * 6e4:+.6g} l/min into the fluid circuit of "
                f"{_members(system, c)}, which no reservoir holds, so its fluid mass grows without bound",
                expected="source flows that sum to zero at t = 0+ into each circuit without a reservoir",
                found=f"a net inflow of {inflow:+.6g} m^3/s ({', '.join(system.source_names[j] for j in mine)})",
                hint="join the circuit to a reservoir, balance its flow sources at t = 0, or write `start: rest`",
            )
    rest = system.initial_state()
    m_rest = system.fluid_mass(rest)
    cap_c = system.cap_circuit
    free = np.setdiff1d(np.arange(n), np.arange(n)[system.bnd])
    pos = {int(s): k for k, s in enumerate(free)}
    first = [int(np.nonzero(ids == c)[0][0]) for c in sealed]  # the node equation each constraint replaces
    keep = np.setdiff1d(np.arange(len(free)), [pos[system.pp.start + i] for i in first])
    G = np.zeros((len(sealed), len(free)))
    for r, c in enumerate(sealed):
        for i in np.nonzero(ids == c)[0]:
            G[r, pos[system.pp.start + int(i)]] = system.cap[i] / cap_c[c]
    G = sp.csr_matrix(G)
    T = system.layout.typical_array()[free]
    jac = GroupedJacobian(system, fun)

    def raw(y, share):
        dy = fun(0.0, y, f, share * q, road_in)
        mass = (system.fluid_mass(y)[sealed] - m_rest[sealed]) / cap_c[sealed]
        return np.concatenate([np.asarray(dy)[free][keep], mass])

    def jacobian(y, share):
        J = jac(y, f, share * q, road_in).tocsr()[free][:, free]
        return sp.vstack([J[keep], G]).tocsr() @ sp.diags(T)

    info = {"iterations": 0, "jacobians": 0, "residual": np.inf}

    def newton(y, share, S=None):
        """Newton's method from ``y`` at ``share`` of the source flows: (y, converged, row scales)."""
        J = None
        if S is None:  # the row scales, from the Jacobian at the first start
            J = jacobian(y, share)
            info["jacobians"] += 1
            big = np.asarray(abs(J).max(axis=1).todense()).ravel()
            S = 1.0 / np.where(big > 0, big, 1.0)
        r = S * raw(y, share)
        for _ in range(STEADY_MAX_ITER):
            info["residual"] = float(np.max(np.abs(r))) if len(r) else 0.0
            if not np.all(np.isfinite(r)):
                return y, False, S
            if info["residual"] <= tol:
                return y, True, S
            if J is None:
                J = jacobian(y, share)
                info["jacobians"] += 1
            try:
                du = splu((sp.diags(S) @ J).tocsc()).solve(-r)
            except RuntimeError:  # an exactly singular Jacobian
                return y, False, S
            info["iterations"] += 1
            norm, lam = float(np.linalg.norm(r)), 1.0
            for _ in range(30):
                trial = y.copy()
                trial[free] += lam * T * du
                rt = S * raw(trial, share)
                if np.all(np.isfinite(rt)) and np.linalg.norm(rt) < norm:
                    break
                lam *= 0.5
            else:  # no step lowers the residual: no root nearby
                return y, False, S
            y, r, J = trial, rt, None
        info["residual"] = float(np.max(np.abs(r))) if len(r) else 0.0
        return y, info["residual"] <= tol, S

    try:
        y_start, _ = static_equilibrium(system, f, road_in[0] if road_in is not None else None)
    except AnalysisError:
        y_start = rest
    share = 1.0
    with np.errstate(all="ignore"):
        y, ok, S = newton(y_start.copy(), share)
        if not ok and np.any(q):
            y = y_start.copy()
            for share in CONTINUATION_SHARES:
                y, ok, S = newton(y, share, S)
                if not ok:
                    break
        r = np.abs(S * raw(y, share))
    if not ok:
        k = int(np.argmax(np.where(np.isfinite(r), r, np.inf)))
        where = free[keep[k]] if k < len(keep) else None
        what = f"the rate of {system.layout.names[where]}" if where is not None else "a closed circuit's mass"
        at = "" if share == 1.0 else f", at {100 * share:g} % of the source flows"
        raise SteadyStateError(
            f"no steady state found: Newton's method stopped after {info['iterations']} iterations with a scaled "
            f"residual of {info['residual']:.3g} (tolerance {tol:g})",
            expected="a state at which every rate is zero under the inputs at t = 0+",
            found=f"the largest residual, {r[k]:.3g}, in {what}{at}",
            hint="check that the inputs at t = 0 can be held steadily (a flow the circuit can pass), "
            "or write `start: rest`",
        )
    if system.n_p:
        p = system.pressures(y)
        i = int(np.argmin(p))
        if not p[i] >= 0.0:
            raise SteadyStateError(
                f"no steady state within the model: it needs an absolute pressure of {p[i] / 1e6:.4g} MPa at node "
                f"{system.node_names[i]} (a cavity beyond the model's range)",
                expected="a steady state with every absolute pressure above zero",
                found=f"{p[i]:.6g} Pa at node {system.node_names[i]}",
                hint="lower the flows at t = 0 or raise the supply pressure, or write `start: rest`",
            )
    return (y, info) if full_output else y


def start_state(system, scenario, rhs=None) -> np.ndarray:
    """The state a run of ``scenario`` starts from, as its ``start`` key says: ``rest``, the
    system's :meth:`~hisnet.assembly.system.System.initial_state`; ``steady``, :func:`steady_state` under
    the scenario's inputs just after t = 0 (:meth:`hisnet.input.scenarios.Scenario.start_inputs`).
    ``rhs``: the right-hand side the run uses (see :func:`steady_state`). A steady state that
    does not exist or is not found raises :class:`~hisnet.errors.PhysicalError` located at the
    scenario's ``start`` key."""
    start = getattr(scenario, "start", "rest")
    if start == "rest":
        return system.initial_state()
    if start != "steady":  # a Scenario made in Python (the loader refuses it in a file)
        raise SchemaError(
            [
                _start_issue(
                    system,
                    scenario,
                    f"unknown start {start!r}",
                    kind="schema",
                    expected="`rest` or `steady`",
                    found=repr(start),
                    hint="write `start: rest` or `start: steady`",
                )
            ]
        )
    mech = system.mech
    f, q, road = scenario.start_inputs(mech.n, system.source_names, mech.corner_names)
    z, zd = (None, None) if road is None else road
    try:
        return steady_state(system, f, q, z, zd, rhs=rhs)
    except SteadyStateError as exc:
        raise PhysicalError(
            [_start_issue(system, scenario, str(exc), expected=exc.expected, found=exc.found, hint=exc.hint)]
        ) from None


def _start_issue(system, scenario, message: str, kind: str = "physics", **kw) -> Issue:
    """An error at the ``start`` key of ``scenario`` (its line when it came from the circuit file)."""
    c = system.circuit
    line, col = getattr(scenario, "start_mark", None) or (None, None)
    src = c.source_lines[line - 1] if line and line <= len(c.source_lines) else None
    return Issue(
        kind,
        f"scenarios.{scenario.name}.start",
        message,
        file=c.file,
        line=line,
        column=col,
        source_line=src,
        **kw,
    )
