"""The graph assembler: a circuit becomes one flat ODE system with named states.

``assemble(circuit)`` checks the hydraulic graph (networkx), expands each pipe into its segments,
lays out the state vector (:class:`~hisnet.assembly.layout.StateLayout`) and returns a :class:`System`
whose right-hand side is built from vectorised contributions of each component family.

Storage equations. Every node that is not a fixed-pressure boundary holds a fluid mass
``m = V(p, s, x)/v(p)``, with ``v(p)`` the fluid's specific volume (:mod:`hisnet.physics.fluid`) and the
node volume::

    V = V_rigid + C_w*(p - p_atm) + B s + B_x x + V_acc(p)

(rigid and nominal pipe volume; pipe-wall compliance; chamber volumes moved by the strut
compressions ``s``; volumes swept by valve spools ``x``; accumulator oil volume). Its balance is
``dm/dt = rho_ref*(sum of edge flows in - out + source)``, edge flows being mass flows divided by the
constant ``rho_ref`` (the density at the static pressure).

Why the node's state is its mass, not its pressure. With pressure as the state the balance reads
``dp/dt = (rho_ref*Q_net - (dV/dt)/v)/(dm/dp)``, and the mass an integration step loses is ``dm/dp``
times the pressure error the tolerances allow. Inside a vapour cavity (and an emptied accumulator's
band, and a near-rigid fluid's other extreme) ``dm/dp`` changes by some 1e6 across a few hundred
pascals, so a pressure tolerance of 100 Pa lets whole fluid volumes appear or vanish (issue 13: a
cavitating line lost 129-212 % of its fluid, the half car without air 24 %). The state of node ``i``
is therefore its mass, written in pressure-equivalent units so that tolerances keep their meaning
(and ``rtol`` does not act on the large absolute mass)::

    u_i = p_s + (m_i - m_i,s)/C_i,        du_i/dt = rho_ref*Q_net,i / C_i

with ``m_i,s`` the node's mass at static equilibrium and ``C_i = dm/dp`` there, so that ``u = p`` in
the linear liquid range. The rates are a linear function of the flows whose weighted sum over a closed
circuit vanishes identically, and linear multistep and Runge-Kutta methods (BDF, Radau) keep every
linear invariant of an ODE whatever their step or order (Hairer, Lubich & Wanner, *Geometric
Numerical Integration*, 2006, thm. IV.1.5; Shampine, "Conservation laws and the numerical solution of
ODEs", Comput. Math. Appl. 12B, 1986): each closed circuit's mass ``sum C_i u_i`` holds to round-off.
An open circuit gets one more state per boundary flow (an edge that ends on a reservoir, a flow
source's inflow): ``boundary.<...>.m``, the mass that has left the circuit through it, in units of the
circuit's total static capacitance, so that the total (nodes plus boundaries) is a linear invariant too.

The pressure follows from the masses and the geometry: ``g(p) = m*v(p) - V(p) = 0`` per node
(:meth:`System.pressures`), by Newton's method from the linearised pressures, safeguarded by
bisection inside the bracket it builds (``g`` is decreasing in ``p``; it is convex for the liquid,
air, cavity and wall laws, so Newton from below rises monotonically to the root, and only the
accumulators' precharge band can break convexity, which the bracket catches).

This is the paper's eq. (7) with ``beta(p)/V`` made exact, and with pipe momentum written on
enthalpy differences the total energy (mechanical, fluid compression, pipe walls, gas, fluid kinetic)
can only fall once the inputs stop.

Coupling to the vehicle. ``B`` (nodes x corners) holds the piston areas: ``-A_p`` for a top
chamber, ``+A_a`` for a bottom chamber. Chamber volume rates are ``B s'`` and the strut forces are
``-B^T (p - p_s)``: one matrix links piston areas to the wheel and body degrees of freedom both
ways, so the power the fluid delivers to the pistons equals the mechanical power received.
"""

from __future__ import annotations

import difflib

import networkx as nx
import numpy as np
import scipy.sparse as sp

from hisnet.assembly.layout import StateLayout
from hisnet.errors import Issue, PhysicalError, TopologyError, warn_issues
from hisnet.input.loader import Circuit
from hisnet.physics.components import EDGE_TYPES, NODE_TYPES
from hisnet.physics.components.base import Element
from hisnet.physics.fluid import CAVITY_BAND, CAVITY_STIFFNESS, P_ATM, P_GAS_FLOOR
from hisnet.physics.laws import law
from hisnet.physics.smooth import ramp_integral, step
from hisnet.physics.vehicle import STOP_EPS, Mechanics, end_stop_force

#: Newton iterations of the pressure recovery before a node's pressure is given up (NaN)
NEWTON_MAX_ITER = 100
#: relative step of the pressure recovery below which it has converged (the next error is its square)
NEWTON_RTOL = 1e-10
#: Pa: the absolute floor of that step (pressures near zero)
NEWTON_PTOL = 1e-5


#: how many times Newton's predicted error (``kappa*step**2``) must fit in the round-off to stop on it
NEWTON_SAFETY = 4.0
#: relative round-off of a pressure, which that predicted error must be below (4 eps)
ROUNDOFF = 4.0 * np.finfo(float).eps
#: Pa: the pressure recovery's steps without a bracket at most reach this far beyond twice |p|
NEWTON_GROW = 1e4


def liquid_pole(fluid) -> float:
    """The pressure where the liquid's bulk modulus ``beta0 + beta1*p`` vanishes (Pa; -inf for a
    constant modulus): its law is undefined below it."""
    b1 = fluid.bulk_modulus_slope
    return -fluid.bulk_modulus / b1 if b1 > 0 else -np.inf


def guess_floor(fluid) -> float:
    """The lowest start of the pressure recovery (Pa): a cavity of a hundred times the liquid's
    volume (see hisnet.physics.fluid), well above the liquid law's pole. A linearised guess far below it
    (a large cavity seen through the liquid's compliance) would start where the laws are undefined."""
    return fluid.vapour_pressure - 100.0 * CAVITY_STIFFNESS


@law
def recovery_start(d_lin, dm, m, slope_s, dv_s, d2v_s, d2vol_s):
    """Where the pressure recovery starts, as a change ``d`` from the static pressure ``p_s``
    (Pa): the root of ``g = m*v(p) - V(p)`` to second order about ``p_s``, from the linearised
    change ``d_lin`` (:meth:`System.linear_pressures`, the root with the static slope
    ``slope_s = m_s*v'(p_s) - V'(p_s)``), the mass's departure ``dm`` from static, the mass ``m`` and
    the static derivatives ``dv_s = v'``, ``d2v_s = v''`` and ``d2vol_s = V''``. With the slope at
    the node's mass, ``b = slope_s + dm*v'``, the linear root is ``d1 = d_lin*slope_s/b``; the
    curvature ``c = m*v'' - V''`` moves it by ``-c*d1**2/(2*b)`` (one step of the series reversion
    of ``g(p_s) + b*d + c*d**2/2 = 0``), limited to half of ``|d1|`` where the quadratic is no
    longer a guide (far from static, at a cavity). With every node of the half car moved 0.1 or
    0.2 MPa it is less than a tenth as far from the root as the linear one, and its error is third
    order in the move (tests/unit/test_fluid.py); the root Newton's method converges to is the same."""
    b = slope_s + dm * dv_s
    d1 = d_lin * slope_s / b
    shift = 0.5 * (m * d2v_s - d2vol_s) / b * d1 * d1
    cap = 0.5 * np.abs(d1)
    return d1 - np.minimum(np.maximum(shift, -cap), cap)


def quadratic_floor(fluid) -> float:
    """The pressure (Pa) above which the recovery's laws are smooth power laws, where Newton's
    error follows from its step (:func:`recover_pressure`): above the cavity's onset and the
    entrained gas's linear continuation (hisnet.physics.fluid), whose kinks a secant would miss."""
    return max(fluid.vapour_pressure + CAVITY_BAND, P_GAS_FLOOR)


def recover_pressure(fluid, m, volume, guess, ref=None) -> np.ndarray:
    """Pressures ``p`` (Pa) with ``m*v(p) = V(p)`` elementwise, for fluid masses ``m`` (kg) and
    ``volume(p) -> (V, dV/dp)`` (m^3, m^3/Pa). ``g(p) = m*v(p) - V(p)`` is decreasing (``v`` falls
    and ``V`` rises with pressure); Newton's method from ``guess`` (at least :func:`guess_floor`)
    keeps the bracket of its iterates (``g > 0`` below the root, ``g < 0`` above it) and bisects it
    when a step leaves it; a step
    with one side of the bracket unknown is limited (``NEWTON_GROW``, :func:`liquid_pole`). An entry is
    converged when its step is below ``NEWTON_RTOL*|p| + NEWTON_PTOL`` or ``g`` is at round-off
    (``8 eps`` of the volume, a near-rigid fluid); one that is not after ``NEWTON_MAX_ITER``
    iterations, or that has no root (``m <= 0``), is NaN.

    A Newton step ``s`` from an iterate near the root leaves an error of about ``kappa*s**2``, with
    ``kappa = |g''/(2 g')|`` (Newton's quadratic convergence; Dennis and Schnabel, *Numerical Methods
    for Unconstrained Optimization and Nonlinear Equations*, 1996, theorem 5.2.1). So an entry is
    also converged when ``NEWTON_SAFETY*kappa*s**2`` is below the new iterate's round-off
    (``ROUNDOFF*|p|``), ``kappa`` taken
    from the secant of ``g'`` between the iterate and the one before it (or ``ref = (p_ref, g'(p_ref))``,
    a point of known slope, for the first step from a guess within half of ``|p_ref|``), where
    both lie above :func:`quadratic_floor` and the step was Newton's own (not limited, not
    bisected). That saves the iteration that would only confirm a step whose result is already
    exact to round-off, and leaves the pressures as they were, to the last bit
    (tests/unit/test_fluid.py). Stopping on ``kappa*s**2`` below the tolerance instead saves more
    iterations but leaves errors of up to 1e-4 Pa that differ from one state to the next: they
    showed in the finite-difference Jacobian and moved the half car's ring-down by 0.2 % of its
    amplitude."""
    p = np.maximum(np.broadcast_to(guess, np.shape(m)), guess_floor(fluid))
    lo = np.full_like(p, -np.inf)
    hi = np.full_like(p, np.inf)
    todo = np.ones(p.shape, dtype=bool)
    eps8 = 8.0 * np.finfo(float).eps
    if ref is None:
        prev = (np.full_like(p, np.nan), np.full_like(p, np.nan))
    else:
        p_ref, dg_ref = (np.broadcast_to(np.asarray(x, dtype=float), p.shape) for x in ref)
        prev = (np.where(np.abs(p - p_ref) <= 0.5 * np.abs(p_ref), p_ref, np.nan), dg_ref)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        p = _newton(fluid, m, volume, p, lo, hi, todo, eps8, prev)
    p[todo | ~(m > 0)] = np.nan
    return p


def _newton(fluid, m, volume, p, lo, hi, todo, eps8, prev):
    """The iterations of :func:`recover_pressure` (``todo`` is cleared where converged; ``prev``:
    the point and slope of the secant for the first step)."""
    pole = liquid_pole(fluid)
    smooth_above = quadratic_floor(fluid)
    p_prev, dg_prev = prev
    for _ in range(NEWTON_MAX_ITER):
        v, dv, _ = fluid.properties(p)
        V, dV = volume(p)
        g = m * v - V
        dg = m * dv - dV
        lo = np.where(g > 0, p, lo)
        hi = np.where(g < 0, p, hi)
        newton = p - g / dg
        # without the bracket's other side, a step at most doubles the distance from zero (a
        # precharge band's flat side would send Newton far off) and stays above the liquid law's pole
        pn = np.minimum(newton, p + 3.0 * (np.abs(p) + NEWTON_GROW))
        pn = np.maximum(pn, np.maximum(p - (np.abs(p) + NEWTON_GROW), 0.5 * (p + pole)))
        outside = ~((pn > lo) & (pn < hi))
        both = np.isfinite(lo) & np.isfinite(hi)
        pn = np.where(outside & both, 0.5 * (lo + hi), pn)
        step = np.abs(pn - p)
        tol = NEWTON_RTOL * np.abs(p) + NEWTON_PTOL
        kappa = np.abs(dg - dg_prev) / (2.0 * np.abs(p - p_prev) * np.abs(dg))
        quadratic = (pn == newton) & (p > smooth_above) & (p_prev > smooth_above)
        quadratic &= NEWTON_SAFETY * kappa * step * step <= ROUNDOFF * np.abs(pn)
        at_root = np.abs(g) <= eps8 * np.abs(V)  # g at round-off: p is as good as it gets
        done = at_root | (step <= tol) | quadratic
        p_prev, dg_prev = p, dg
        p = np.where(todo & ~at_root, pn, p)
        todo &= ~done
        if not todo.any():
            break
    return p


class _Builder:
    """Assembly-time context handed to each family's ``build``."""

    def __init__(self, circuit: Circuit, mech: Mechanics, layout: StateLayout, node_index: dict[str, int], n_p: int):
        self.fluid = circuit.fluid
        self.p_static = circuit.initial_pressure
        #: density at the static pressure: internal flows are mass flows divided by it
        self.rho_ref = float(circuit.fluid.rho(circuit.initial_pressure))
        self.cylinders = {n: e.values for n, e in circuit.cylinders.items()}
        self._corner_index = {c: i for i, c in enumerate(mech.corner_names)}
        self._cyl_corner = {n: e.values["corner"] for n, e in circuit.cylinders.items()}
        self.layout = layout
        self.node_index = node_index
        self.n_p = n_p
        n_fixed = len(node_index) - n_p
        self.v_rigid = np.zeros(n_p)
        self.c_wall = np.zeros(n_p)
        self.B = np.zeros((n_p, len(mech.corner_names)))
        self.spool_geom: list[tuple[int, int, float]] = []
        self.volume_terms: list = []
        self.sources: list[tuple[str, int]] = []
        self.p_fixed = np.full(n_fixed, np.nan)
        self.flow_from: list[int] = []
        self.flow_to: list[int] = []
        self.flow_names: list[str] = []

    def node(self, name: str) -> int:
        return self.node_index[name]

    def corner_of_cylinder(self, cyl: str) -> int:
        return self._corner_index[self._cyl_corner[cyl]]

    def add_rigid(self, i: int, volume: float) -> None:
        if i < self.n_p:
            self.v_rigid[i] += volume

    def add_wall(self, i: int, volume: float, compliance: float) -> None:
        """A pipe volume at atmospheric pressure whose walls give ``compliance`` = (1/V) dV/dp."""
        if i < self.n_p:
            self.v_rigid[i] += volume
            self.c_wall[i] += volume * compliance

    def add_geom(self, i: int, corner: int, coeff: float) -> None:
        self.B[i, corner] += coeff

    def add_spool_geom(self, i: int, state: int, coeff: float) -> None:
        if i < self.n_p:
            self.spool_geom.append((i, state, coeff))

    def add_volume_term(self, family) -> None:
        self.volume_terms.append(family)

    def add_source(self, name: str, i: int) -> None:
        self.sources.append((name, i))

    def fix_pressure(self, name: str, p: float) -> None:
        self.p_fixed[self.node_index[name] - self.n_p] = p

    def add_flows(self, a, z, names) -> slice:
        start = len(self.flow_names)
        self.flow_from.extend(int(i) for i in a)
        self.flow_to.extend(int(i) for i in z)
        self.flow_names.extend(names)
        return slice(start, len(self.flow_names))

    def add_states(self, kind: str, names: list[str], typical) -> slice:
        return self.layout.add(kind, names, typical)


class Workspace:
    """Per-call values shared by the families (allocated once)."""

    __slots__ = ("y", "p_all", "h_all", "v_all", "dv_all", "t")


class System:
    """An assembled circuit: state layout, right-hand side, sparsity, energy and fluid mass."""

    def __init__(self, circuit, mech, layout, families, b: _Builder, graph, node_names, circuits_of_node, warnings):
        self.circuit = circuit
        self.fluid = circuit.fluid
        self.mech = mech
        self.layout = layout
        self.families = families
        self.edge_families = [f for f in families if f.kind == "edge"]
        self.node_families = [f for f in families if f.kind == "node"]
        self.graph = graph
        self.node_names = node_names  # p_all order: pressure states, then fixed nodes
        self.n_p = b.n_p
        self.p_static = circuit.initial_pressure
        #: legal but doubtful features of the circuit (:class:`~hisnet.errors.Issue`, severity "warning")
        self.warning_issues = list(warnings)
        #: the same, formatted as text (what the command line prints and results keep)
        self.warnings = [w.format() for w in warnings]
        self.fluid_circuit = circuits_of_node  # circuit id of each pressure node
        n = mech.n
        self.mq = slice(0, n)
        self.mv = slice(n, 2 * n)
        self.pp = slice(2 * n, 2 * n + self.n_p)
        self.v_rigid, self.c_wall, self.B = b.v_rigid, b.c_wall, b.B
        self.p_fixed = b.p_fixed
        self.volume_terms = [(f, f.index) for f in b.volume_terms]
        n_flow = len(b.flow_names)
        self.flow_names = b.flow_names
        self.flow_from = np.array(b.flow_from, dtype=int)
        self.flow_to = np.array(b.flow_to, dtype=int)
        inc = sp.lil_matrix((self.n_p, n_flow))
        for k, (a, z) in enumerate(zip(self.flow_from, self.flow_to)):
            if a < self.n_p:
                inc[a, k] -= 1.0
            if z < self.n_p:
                inc[z, k] += 1.0
        self.incidence = inc.tocsr()
        self.source_names = [s[0] for s in b.sources]
        self.source_nodes = np.array([s[1] for s in b.sources], dtype=int)
        ny = len(layout)
        bx = sp.lil_matrix((self.n_p, ny))
        for i, state, coeff in b.spool_geom:
            bx[i, state] += coeff
        self.Bx = bx.tocsr()
        self.spool_states = np.unique([s for _, s, _ in b.spool_geom]).astype(int)
        self.Bx_spool = self.Bx[:, self.spool_states].toarray()
        # incidence as index lists for np.bincount: flows entering / leaving pressure nodes
        to_state = self.flow_to < self.n_p
        from_state = self.flow_from < self.n_p
        self._in_flow, self._in_node = np.nonzero(to_state)[0], self.flow_to[to_state]
        self._out_flow, self._out_node = np.nonzero(from_state)[0], self.flow_from[from_state]
        self.rho_ref = b.rho_ref
        self.BS = self.B @ mech.S  # chamber volume per mechanical DOF
        self._w = Workspace()
        self._p_all = np.concatenate([np.zeros(self.n_p), self.p_fixed])
        self._flows = np.zeros(n_flow)
        self._init_end_stops(circuit, mech)
        self._init_boundaries(b)
        self._init_static_mass()

    def _init_boundaries(self, b: _Builder) -> None:
        """The boundary states: which flow (or flow source) each integrates, with which sign."""
        n_p = self.n_p
        self.bnd = b.boundary
        ends = [(k, a, z) for k, (a, z) in enumerate(zip(self.flow_from, self.flow_to)) if (a < n_p) != (z < n_p)]
        #: flow index of each edge boundary, and +1 where the flow leaves the circuit (towards the fixed node)
        self.bnd_flow = np.array([k for k, _, _ in ends], dtype=int)
        self.bnd_sign = np.array([1.0 if z >= n_p else -1.0 for _, _, z in ends])
        #: the pressure node of the circuit side of each boundary (edges, then flow sources)
        self.bnd_node = np.array([a if z >= n_p else z for _, a, z in ends] + list(self.source_nodes), dtype=int)

    def _init_static_mass(self) -> None:
        """Static mass ``m_s`` and capacitance ``C = dm/dp`` of every node, the boundary states'
        scale (their circuit's total capacitance) and the warm start of the pressure recovery."""
        y = self.initial_state()
        p = np.full(self.n_p, self.p_static)
        self._vg_static = self._geometric_volume(y)
        V, dV = self._volume_at(p, self._vg_static)
        v, dv, _ = self.fluid.properties(p)
        #: kg: each node's fluid mass at static equilibrium
        self.m_static = V / v
        #: kg/Pa: each node's dm/dp at static equilibrium (its mass state's scale)
        self.cap = dV / v - V * dv / v**2
        n_c = int(self.fluid_circuit.max()) + 1 if self.n_p else 0
        self.cap_circuit = np.bincount(self.fluid_circuit, self.cap, minlength=n_c)
        #: kg per unit of each boundary state: its circuit's total static capacitance
        self.bnd_cap = self.cap_circuit[self.fluid_circuit[self.bnd_node]] if len(self.bnd_node) else np.zeros(0)
        #: the recovery's slope at static pressure, g'(p_s) = m*dv - dV: dv (m^3/kg/Pa) and each node's dV (m^3/Pa)
        self._dv_static, self._dV_static = dv, dV
        # and its curvature, for recovery_start: v'' and each node's V'', by central differences of
        # the slopes 1 kPa either side (a start needs no more than a few digits)
        h = 1e3
        self._d2v_static = (self.fluid.properties(p + h)[1] - self.fluid.properties(p - h)[1]) / (2.0 * h)
        self._d2V_static = (self._volume_at(p + h, self._vg_static)[1] - self._volume_at(p - h, self._vg_static)[1]) / (
            2.0 * h
        )
        self._p_guess = p.copy()
        self._m_last = np.full(self.n_p, np.nan)
        self._vg_last = np.full(self.n_p, np.nan)

    def _init_end_stops(self, circuit, mech) -> None:
        """Travel limits and contact constants of every cylinder's end stops (see hisnet.physics.vehicle)."""
        corner_index = {c: i for i, c in enumerate(mech.corner_names)}
        cyls = [e for e in circuit.cylinders.values() if e["corner"] in corner_index]
        self.stop_cylinders = [e.name for e in cyls]
        self.stop_corner = np.array([corner_index[e["corner"]] for e in cyls], dtype=int)
        stroke = np.array([e["stroke"] for e in cyls], dtype=float)
        frac = np.array([e["top_fraction"] for e in cyls], dtype=float)
        self.s_bump = frac * stroke
        self.s_rebound = -(1.0 - frac) * stroke
        self.k_stop = np.array([e["end_stop_stiffness"] for e in cyls], dtype=float)
        m_u = mech.mass[mech.wheel][self.stop_corner] if len(cyls) else np.zeros(0)
        zeta = np.array([e["end_stop_damping_ratio"] for e in cyls], dtype=float)
        self.c_stop = 2.0 * zeta * np.sqrt(self.k_stop * m_u)
        # compressions beyond which a contact can act (the smoothing band starts STOP_EPS early)
        self._bump_on = self.s_bump - STOP_EPS
        self._rebound_on = self.s_rebound + STOP_EPS

    def end_stop_penetration(self, q) -> tuple[np.ndarray, np.ndarray]:
        """How far each cylinder's strut is beyond its bump and its rebound travel (m, > 0 in
        contact), for displacements ``q`` (one state or rows of states)."""
        s = (q @ self.mech.S.T)[..., self.stop_corner]
        return s - self.s_bump, self.s_rebound - s

    def end_stop_force(self, s, sd) -> np.ndarray:
        """End-stop force per corner (N, adds to the strut force) at compressions ``s``, rates ``sd``."""
        sc, vc = s[self.stop_corner], sd[self.stop_corner]
        f = end_stop_force(sc, vc, self.s_bump, self.s_rebound, self.k_stop, self.c_stop)
        return np.bincount(self.stop_corner, f, minlength=len(s))

    # -- state vector ----------------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        return len(self.layout)

    def index(self, name: str) -> int:
        """Where the state ``name`` lives in the state vector (see ``layout.names``)."""
        return self.layout.index(name)

    def initial_state(self) -> np.ndarray:
        """Static equilibrium: zero displacements and flows, every node at its static mass (so at
        the static pressure), every spool resting on its seat, no fluid through a boundary yet."""
        y = np.zeros(self.n_states)
        y[self.pp] = self.p_static
        for f in self.edge_families:
            if hasattr(f, "rest_lift") and f.n_spools:
                y[f.x] = f.rest_lift()
            if hasattr(f, "rest_states") and f.n_element_states:
                y[f.states] = f.rest_states().ravel()
        return y

    # -- masses and pressures ----------------------------------------------------------------------
    def node_mass(self, y) -> np.ndarray:
        """Fluid mass of every node (kg) from the mass states of ``y`` (one state or rows)."""
        return self.m_static + self.cap * (y[..., self.pp] - self.p_static)

    def mass_state(self, m) -> np.ndarray:
        """The mass states (pressure-equivalent, Pa) that hold node masses ``m`` (kg)."""
        return self.p_static + (m - self.m_static) / self.cap

    def _geometric_volume(self, y) -> np.ndarray:
        """The pressure-independent part of every node volume (m^3): rigid, chambers, spools."""
        V = self.v_rigid + y[..., self.mq] @ self.BS.T
        if len(self.spool_states):
            V = V + y[..., self.spool_states] @ self.Bx_spool.T
        return V

    def _volume_at(self, p, vg):
        """Node volumes V and dV/dp at pressures ``p`` given their geometric part ``vg``."""
        V = vg + self.c_wall * (p - P_ATM)
        dV = np.broadcast_to(self.c_wall, np.shape(p)).copy()
        for fam, idx in self.volume_terms:
            v, dv = fam.volume_terms(p[..., idx])
            V[..., idx] += v
            dV[..., idx] += dv
        return V, dV

    def all_pressures(self, P) -> np.ndarray:
        """Every node's pressure (Pa, ``node_names``' order) from the mass nodes' pressures ``P``
        (one row or rows, :meth:`pressures`): the fixed nodes' appended."""
        P = np.asarray(P, dtype=float)
        fixed = np.broadcast_to(self.p_fixed, P.shape[:-1] + self.p_fixed.shape)
        return np.concatenate([P, fixed], axis=-1)

    def pressures(self, y, guess=None) -> np.ndarray:
        """Node pressures (Pa, absolute) of state ``y`` (one state or rows): the root of
        ``g(p) = m*v(p) - V(p)`` per node (see the module docstring). ``guess`` (default:
        :meth:`linear_pressures`) starts Newton's method. The default start makes the pressures a function of the state
        alone, to the last bit (a start carried over from the last call would leave its round-off,
        some ``eps*beta``, in every difference quotient of the Jacobian); a node whose mass and
        geometry are those of the last call keeps its pressure without iterating."""
        y = np.asarray(y, dtype=float)
        m = self.node_mass(y)
        vg = self._geometric_volume(y)
        one = y.ndim == 1 and guess is None
        if one:  # a node whose mass and geometry are those of the last call: the same pressure
            same = (m == self._m_last) & (vg == self._vg_last)
            if same.all():
                return self._p_guess.copy()
        if guess is None:
            guess = self.start_pressures(y, m, vg)
        ref = (self.p_static, m * self._dv_static - self._dV_static)
        p = recover_pressure(self.fluid, m, lambda pp: self._volume_at(pp, vg), guess, ref)
        if one:
            p[same] = self._p_guess[same]
            ok = np.isfinite(p)
            self._p_guess[ok], self._m_last[ok], self._vg_last[ok] = p[ok], m[ok], vg[ok]
        return p

    def node_pressure(self, y, node: str):
        """Pressure of node ``node`` (its name; a pipe's interior node ``pipe[k]``) at state ``y``
        or rows of states (Pa): :meth:`pressures`, or the held pressure of a fixed node."""
        k = self.node_names.index(node)
        if k >= self.n_p:
            held = self.p_fixed[k - self.n_p]
            return np.full(np.shape(y)[:-1], held) if np.ndim(y) > 1 else held
        return self.pressures(y)[..., k]

    def linear_pressures(self, y, vg=None) -> np.ndarray:
        """The pressures of state ``y`` linearised about static equilibrium (Pa): exact in the linear
        liquid range, and where :meth:`pressures` starts Newton's method."""
        vg = self._geometric_volume(y) if vg is None else vg
        return y[..., self.pp] - (vg - self._vg_static) * self.rho_ref / self.cap

    def start_pressures(self, y, m=None, vg=None) -> np.ndarray:
        """Where :meth:`pressures` starts Newton's method (Pa): :func:`recovery_start` from the
        linearised pressures, a function of the state alone."""
        m = self.node_mass(y) if m is None else m
        vg = self._geometric_volume(y) if vg is None else vg
        d = self.linear_pressures(y, vg) - self.p_static
        slope = self.m_static * self._dv_static - self._dV_static
        dm = m - self.m_static
        return self.p_static + recovery_start(d, dm, m, slope, self._dv_static, self._d2v_static, self._d2V_static)

    def state_at(self, y, p) -> np.ndarray:
        """A copy of state ``y`` whose nodes hold pressures ``p`` (Pa) at its geometry: their mass
        states set to the masses ``V(p)/v(p)``."""
        y = np.array(y, dtype=float)
        p = np.broadcast_to(np.asarray(p, dtype=float), y[..., self.pp].shape)
        V, _ = self._volume_at(p, self._geometric_volume(y))
        y[..., self.pp] = self.mass_state(V / self.fluid.specific_volume(p))
        return y

    def element_of(self, state: str) -> Element | None:
        """The declared element that owns state ``state`` (a node, an edge, a corner), or None
        for the body's degrees of freedom."""
        c = self.circuit
        parts = state.split(".")
        if parts[0] == "node":
            key = ".".join(parts[1:-1])
            return c.nodes.get(key) or c.edges.get(key.split("[")[0])
        if parts[0] in ("edge", "valve"):
            return c.edges.get(parts[1].split("[")[0])
        if parts[0] == "wheel":
            return c.corners.get(parts[1])
        return None

    def atol(self, rtol_scale: float) -> np.ndarray:
        return rtol_scale * self.layout.typical_array()

    # -- right-hand side ---------------------------------------------------------------------------
    def _eval(self, t, y, p=None):
        w = self._w
        w.t = t
        w.y = y
        p_all = self._p_all
        p_all[: self.n_p] = self.pressures(y) if p is None else p
        w.p_all = p_all
        w.v_all, w.dv_all, w.h_all = self.fluid.properties(p_all)
        flows = self._flows
        for f in self.edge_families:
            flows[f.cols] = f.flows(w)
        return w, flows

    def node_volume(self, y, p=None):
        """Node volumes V and dV/dp at state ``y`` (m^3, m^3/Pa), at its pressures or at ``p``."""
        return self._volume_at(self.pressures(y) if p is None else p, self._geometric_volume(y))

    def rhs(self, t, y, f_ext, q_src, road=None, p=None):
        """dy/dt for external generalised loads ``f_ext``, source flows ``q_src`` and road input
        ``road`` = (z_r, z_r') per corner (None: flat road). ``p``: the node pressures, when the
        caller holds them exactly (see :class:`hisnet.assembly.operating.PressureCoordinates`); by default
        they are recovered from the mass states."""
        w, flows = self._eval(t, y, p)
        dy = np.empty_like(y)
        for f in self.edge_families:
            f.derivatives(w, dy)
        mech = self.mech
        q = y[self.mq]
        v = y[self.mv]
        n_p = self.n_p
        net = np.bincount(self._in_node, flows[self._in_flow], minlength=n_p) - np.bincount(
            self._out_node, flows[self._out_flow], minlength=n_p
        )
        if len(self.source_nodes):
            np.add.at(net, self.source_nodes, q_src)
        dy[self.pp] = self.rho_ref * net / self.cap
        if len(self.bnd_node):
            out = np.concatenate([self.bnd_sign * flows[self.bnd_flow], -np.asarray(q_src, dtype=float)])
            dy[self.bnd] = self.rho_ref * out / self.bnd_cap
        p = w.p_all[:n_p]
        s = mech.S @ q
        sd = mech.S @ v
        f_strut = mech.k_s * s + mech.c_s * sd - self.B.T @ (p - self.p_static)
        if len(self.stop_corner):  # the contacts cost nothing while every strut is within its travel
            sc = s[self.stop_corner]
            if (sc > self._bump_on).any() or (sc < self._rebound_on).any():
                f_strut += self.end_stop_force(s, sd)
        gen = -(mech.S.T @ f_strut) + f_ext
        gen[1] += (
            mech.roll_gravity * q[1]
        )  # the rolled body's weight about its roll axis (hisnet.physics.vehicle; 0 without)
        zw = q[mech.wheel]
        vw = v[mech.wheel]
        if road is None:  # Mechanics.tyre_force: linear, or unilateral where the corner asks (hisnet.physics.vehicle)
            gen[mech.wheel] += mech.tyre_force(-zw, -vw)
        else:
            gen[mech.wheel] += mech.tyre_force(road[0] - zw, road[1] - vw)
        dy[self.mq] = v
        dy[self.mv] = gen / mech.mass
        return dy

    # -- Jacobian structure ---------------------------------------------------------------------------
    def ycol(self, idx):
        """State column of pressure nodes ``idx`` (p_all order), -1 for fixed pressures."""
        idx = np.asarray(idx, dtype=int)
        return np.where(idx < self.n_p, self.pp.start + idx, -1)

    def jac_sparsity(self) -> sp.csr_matrix:
        """Structural non-zeros of d(rhs)/dy, from the graph and each family's declaration."""
        n = self.n_states
        rows: list = []
        cols: list = []

        def add(r, c):
            r = np.asarray(r, dtype=int).ravel()
            c = np.asarray(c, dtype=int).ravel()
            keep = (r >= 0) & (c >= 0)
            rows.append(r[keep])
            cols.append(c[keep])

        mech = self.mech
        nd = mech.n
        dof = np.arange(nd)
        add(self.mq.start + dof, self.mv.start + dof)
        coupled = (np.abs(mech.S.T) @ np.abs(mech.S) + np.eye(nd)) > 0
        r, c = np.nonzero(coupled)
        add(self.mv.start + r, self.mq.start + c)
        add(self.mv.start + r, self.mv.start + c)
        r, c = np.nonzero(np.abs(self.BS.T) > 0)  # DOF rows <- chamber pressures
        add(self.mv.start + r, self.pp.start + c)
        pn = np.arange(self.n_p)
        add(self.pp.start + pn, self.pp.start + pn)
        inc = self.incidence.tocsc()
        bnd_of_flow = {int(k): self.bnd.start + j for j, k in enumerate(self.bnd_flow)}
        for f in self.edge_families:
            for rr, cc in f.pattern(self.ycol):
                add(rr, cc)
            for fc, deps in f.flow_dependencies(self.ycol):
                for k, dcol in zip(np.asarray(fc), np.asarray(deps)):
                    nodes = inc.indices[inc.indptr[k] : inc.indptr[k + 1]]
                    add(self.pp.start + nodes, np.full(len(nodes), dcol))
                    if int(k) in bnd_of_flow:
                        add([bnd_of_flow[int(k)]], [dcol])
        r = np.concatenate(rows)
        c = np.concatenate(cols)
        # so far the columns of the nodes stand for their pressures
        by_pressure = sp.coo_matrix((np.ones(len(r)), (r, c)), shape=(n, n)).tocsr()
        m = (by_pressure @ self._pressure_dependence()).tocsr()
        m.data[:] = 1.0
        return m

    def _pressure_dependence(self) -> sp.csr_matrix:
        """The identity, but for the rows of the mass states, which stand for their node's pressure:
        a node's pressure depends on its mass state and on its volume, the displacements of its
        chambers and its spools' lifts (n by n, ones)."""
        n = self.n_states
        dr, dc = [np.arange(n)], [np.arange(n)]
        rq, cq = np.nonzero(np.abs(self.BS) > 0)
        dr.append(self.pp.start + rq)
        dc.append(self.mq.start + cq)
        bx = self.Bx.tocoo()
        dr.append(self.pp.start + bx.row)
        dc.append(bx.col)
        dp_dy = sp.coo_matrix((np.ones(sum(map(len, dr))), (np.concatenate(dr), np.concatenate(dc))), shape=(n, n))
        return dp_dy.tocsr()

    def strut_sparsity(self) -> sp.csr_matrix:
        """Structural non-zeros of the corners' strut forces by the states (n_corners by n, ones):
        a strut's spring, damper and end stops read its deflection ``S q`` and its rate ``S v``, its
        cylinder the pressures of its chambers (``B^T p``). The compiled Jacobian differences the
        strut forces to fill the body's rows, which read every strut (hisnet.assembly.compiled)."""
        mech, n = self.mech, self.n_states
        c, d = np.nonzero(np.abs(mech.S) > 0)
        rows, cols = [c, c], [self.mq.start + d, self.mv.start + d]  # deflection and its rate
        c, i = np.nonzero(np.abs(self.B.T) > 0)  # corners by their chambers' pressure nodes
        rows.append(c)
        cols.append(self.pp.start + i)
        by_pressure = sp.coo_matrix(
            (np.ones(sum(map(len, rows))), (np.concatenate(rows), np.concatenate(cols))), shape=(len(mech.S), n)
        )
        out = (by_pressure.tocsr() @ self._pressure_dependence()).tocsr()
        out.data[:] = 1.0
        return out

    # -- invariants ------------------------------------------------------------------------------
    def fluid_circuits(self):
        """(circuit id of each pressure node, the ids of the closed circuits, the fixed pressure of
        each circuit): a circuit is closed when no reservoir fixes its pressure and no flow source
        feeds it, so its fluid mass is conserved (NaN pressure); an open circuit's pressure is its
        reservoir's, or the static pressure for one fed by a flow source."""
        n_p = self.n_p
        ids = np.asarray(self.fluid_circuit, dtype=int)
        n_c = int(ids.max()) + 1 if n_p else 0
        fixed = np.full(n_c, np.nan)
        for a, z in zip(self.flow_from, self.flow_to):
            for inner, outer in ((a, z), (z, a)):
                if inner < n_p <= outer:
                    fixed[ids[inner]] = self.p_fixed[outer - n_p]
        for i in self.source_nodes:  # a circuit fed by a flow source holds no fixed fluid mass
            if np.isnan(fixed[ids[i]]):
                fixed[ids[i]] = self.p_static
        closed = np.nonzero(np.isnan(fixed))[0]
        return ids, closed, fixed

    def fluid_mass(self, y) -> np.ndarray:
        """Fluid mass held by each fluid circuit (kg), in the order of ``self.circuit_names``, from
        the mass states of ``y`` (one state)."""
        return np.bincount(self.fluid_circuit, self.node_mass(y), minlength=len(self.cap_circuit))

    def mass_map(self) -> tuple[np.ndarray, np.ndarray]:
        """``(M, c)`` with ``M @ y + c`` each fluid circuit's mass held plus the mass that left it
        through its boundaries (kg; :meth:`fluid_mass` plus :meth:`boundary_mass`), both linear in
        the state: one product for a check on every few output samples."""
        n_c = len(self.cap_circuit)
        M = np.zeros((n_c, self.n_states))
        c = np.zeros(n_c)
        np.add.at(M, (self.fluid_circuit, self.pp.start + np.arange(self.n_p)), self.cap)
        np.add.at(c, self.fluid_circuit, self.m_static - self.cap * self.p_static)
        if len(self.bnd_node):
            states = self.bnd.start + np.arange(len(self.bnd_node))
            np.add.at(M, (self.fluid_circuit[self.bnd_node], states), self.bnd_cap)
        return M, c

    def boundary_mass(self, y) -> np.ndarray:
        """Fluid mass that has left each fluid circuit through its boundaries (reservoirs, flow
        sources) since the start (kg; negative: it came in), for state ``y`` or rows of states."""
        y = np.asarray(y, dtype=float)
        out = np.zeros(y.shape[:-1] + (len(self.cap_circuit),))
        if len(self.bnd_node):
            per = y[..., self.bnd] * self.bnd_cap
            for j, c in enumerate(self.fluid_circuit[self.bnd_node]):
                out[..., c] += per[..., j]
        return out

    def mass_balance(self, Y, P=None) -> dict:
        """How well rows of states ``Y`` keep the fluid's mass (see :meth:`invariants`): per
        circuit, the largest change of the mass held plus the mass that left through the boundaries
        relative to the circuit's static mass; per node, the largest relative difference between
        the mass state and ``V(p)/v(p)`` at the recovered pressure (``P``: the pressures of ``Y``'s
        rows, when the caller has them)."""
        Y = np.atleast_2d(np.asarray(Y, dtype=float))
        m = self.node_mass(Y)
        held = m @ (self.fluid_circuit[:, None] == np.arange(len(self.cap_circuit))[None, :])  # per circuit
        total = held + self.boundary_mass(Y)
        m0 = np.bincount(self.fluid_circuit, self.m_static, minlength=len(self.cap_circuit))
        circ = np.max(np.abs(total - total[0]), axis=0) / m0 if len(Y) else np.zeros(len(m0))
        p = self.pressures(Y) if P is None else np.atleast_2d(P)
        V, _ = self._volume_at(p, self._geometric_volume(Y))
        node = np.max(np.abs(V / self.fluid.specific_volume(p) - m), axis=0) / self.m_static
        return {"circuit": circ, "node": node}

    def energy(self, y, road=None, p=None) -> dict:
        """Stored energy by kind, relative to static equilibrium (J). Their sum ``total`` can only
        fall once the inputs stop (passive system); see the module docstring for the bound.
        ``road`` = (z_r, z_r') per corner (None: flat road) measures each tyre's deflection from
        its road; ``p``: the pressures of ``y``, when the caller has them. ``y`` may be rows of
        states (with ``road`` and ``p`` rows alike): every kind is then an array, one entry a row,
        from one numpy expression over all of them (the run's energy check takes 400 rows)."""
        y = np.asarray(y, dtype=float)
        q, v = y[..., self.mq], y[..., self.mv]
        p = self.pressures(y) if p is None else p
        kinetic, springs, tyres = self.mech.energy(q, v, None if road is None else road[0])
        fl = self.fluid
        ps = self.p_static
        mass = self.node_mass(y)
        # fluid compression m*(e(p) - e(p_s)) (the sum of m*e(p_s) is constant in a closed circuit)
        # plus p_s times the chamber volume swept: the work of the static rod force, which the
        # spring preload carries (see vehicle.py)
        compression = np.sum(mass * (fl.internal_energy(p) - fl.internal_energy(ps)), axis=-1)
        compression = compression + ps * np.sum(q @ self.BS.T, axis=-1)
        wall = np.sum(0.5 * self.c_wall * (p**2 - ps**2), axis=-1)
        zero = np.zeros(y.shape[:-1])
        gas = zero.copy()
        for fam, idx in self.volume_terms:
            gas = gas + np.sum(fam.gas_energy(p[..., idx], ps), axis=-1)
        kin_fluid = zero.copy()
        friction_store = zero.copy()
        spool = zero.copy()
        for f in self.edge_families:
            if hasattr(f, "kinetic_energy"):
                kin_fluid = kin_fluid + np.sum(f.kinetic_energy(y[..., f.states]), axis=-1)
                friction_store = friction_store + f.friction_storage(y)
            if hasattr(f, "spool_energy") and f.n_spools:
                spool = spool + np.sum(f.spool_energy(y[..., f.x], y[..., f.v]), axis=-1)
            if hasattr(f, "stored_energy"):  # a two-port family's moving parts (a check valve's poppet)
                spool = spool + np.sum(f.stored_energy(f.own_states(y)), axis=-1)
        pb, pr = self.end_stop_penetration(q)
        stops = np.sum(self.k_stop * (ramp_integral(pb, STOP_EPS) + ramp_integral(pr, STOP_EPS)), axis=-1)
        out = {
            "kinetic": kinetic,
            "springs": springs,
            "tyres": tyres,
            "fluid_compression": compression,
            "pipe_walls": wall,
            "gas": gas,
            "fluid_kinetic": kin_fluid,
            "unsteady_friction": friction_store,
            "spools": spool,
            "end_stops": stops,
        }
        if y.ndim == 1:
            out = {k: float(val) for k, val in out.items()}
        out["total"] = sum(out.values())
        return out

    def power(self, y, f_ext=None, road=None) -> dict[str, float]:
        """Power flows at state ``y`` (W): ``dissipated`` (>= 0) by orifices, valves, pipe friction,
        strut and tyre dampers, end stops and spool damping; ``flow_force`` (the spools' steady flow force,
        not sign-definite); ``external`` (the loads ``f_ext`` times the velocities); ``road`` (the
        tyre forces times the road velocities, for ``road`` = (z_r, z_r') per corner). With these,
        dE/dt = external + road + flow_force - dissipated exactly, for a closed circuit (with
        ``energy(y, road)``)."""
        w, flows = self._eval(0.0, y)
        v = y[self.mv]
        h = w.h_all
        resistive = 0.0
        friction = 0.0
        spool_damping = 0.0
        flow_force = 0.0
        for f in self.edge_families:
            qf = flows[f.cols]
            if f.type_name == "pipe":
                friction += f.friction_dissipation(y, qf)
            else:
                resistive += float(np.sum(qf * self.rho_ref * (h[f.a] - h[f.z])))
            lost, forced = None, None
            if getattr(f, "n_spools", 0):
                from hisnet.physics.components.valves import spool_power

                dp = w.p_all[f.a[f.valve]] - w.p_all[f.z[f.valve]]
                lost, forced = spool_power(y[f.x], y[f.v], dp, f.c, f.c_c, f.x_max, f.k_f * f.width)
            elif hasattr(f, "dissipation"):  # a two-port family's moving parts
                lost, forced = f.dissipation(f.own_states(y), w.p_all[f.a] - w.p_all[f.z])
            if lost is not None:
                spool_damping += float(np.sum(lost))
                flow_force += float(np.sum(forced))
        mech = self.mech
        sd = mech.S @ v
        vw = v[mech.wheel]
        if road is None:
            tyre_rate, road_power = vw, 0.0
        else:
            zr, zr_dot = road
            tyre_rate = vw - zr_dot
            tyre_force = mech.k_t * (zr - y[self.mq][mech.wheel]) - mech.c_t * tyre_rate
            road_power = float(np.dot(tyre_force, zr_dot))
        dampers = float(np.sum(mech.c_s * sd**2) + np.sum(mech.c_t * tyre_rate**2))
        pb, pr = self.end_stop_penetration(y[self.mq])
        stops = float(np.sum(self.c_stop * (step(pb, STOP_EPS) + step(pr, STOP_EPS)) * sd[self.stop_corner] ** 2))
        external = float(np.dot(f_ext, v)) if f_ext is not None else 0.0
        return {
            "dissipated": resistive + friction + spool_damping + dampers + stops,
            "orifices_and_valves": resistive,
            "pipe_friction": friction,
            "spool_damping": spool_damping,
            "strut_and_tyre_dampers": dampers,
            "end_stops": stops,
            "flow_force": flow_force,
            "external": external,
            "road": road_power,
        }

    def describe(self) -> dict:
        return {
            "states": self.layout.count_by_kind(),
            "n_states": self.n_states,
            "pressure_nodes": self.n_p,
            "flows": len(self.flow_names),
        }


# -- topology ------------------------------------------------------------------------------------
def _topology_issue(el: Element, key: str | None, message: str, circuit: Circuit, kind="topology", **kw) -> Issue:
    line, col = el.where(key)
    src = circuit.source_lines[line - 1] if line and line <= len(circuit.source_lines) else None
    path = f"{el.path}.{key}" if key else el.path
    return Issue(kind, path, message, file=circuit.file, line=line, column=col, source_line=src, **kw)


#: the checks take a circuit to reach at most its static pressure plus the pressure that this many
#: times the whole vehicle's weight would need on the smallest piston area (a spool that cannot
#: open below it cannot open at all); ten weights is far beyond any road or load input
REACH_WEIGHTS = 10.0
G = 9.80665


def reachable_pressure(circuit: Circuit) -> float | None:
    """The largest pressure (Pa, absolute) the plausibility checks take a circuit to reach:
    ``p_s + REACH_WEIGHTS * W / A_min``, with ``W`` the weight of body and wheels and ``A_min`` the
    smallest piston or annulus area of any cylinder; None for a circuit without cylinders (its
    pressures are set by reservoirs and flow sources, which no bound covers)."""
    areas = []
    for cyl in circuit.cylinders.values():
        bore, rod = cyl["bore"], cyl["rod_diameter"]
        if rod < bore:
            areas.append(np.pi * (bore**2 - rod**2) / 4.0)
    if not areas:
        return None
    mass = circuit.body.get("mass", 0.0) + sum(c["unsprung_mass"] for c in circuit.corners.values())
    return circuit.initial_pressure + REACH_WEIGHTS * mass * G / min(areas)


class CheckContext:
    """What a family's ``check`` sees: the static and reachable pressures, and a report method."""

    def __init__(self, circuit: Circuit):
        self.circuit = circuit
        self.p_static = circuit.initial_pressure
        self.p_reach = reachable_pressure(circuit)
        self.issues: list[Issue] = []

    def report(self, el: Element, key: str, severity: str, message: str, **kw) -> None:
        self.issues.append(_topology_issue(el, key, message, self.circuit, kind="physics", severity=severity, **kw))


def build_graph(circuit: Circuit) -> tuple[nx.MultiDiGraph, list[Issue]]:
    """The hydraulic graph (nodes and edges as declared) and the problems found in it."""
    g = nx.MultiDiGraph()
    issues: list[Issue] = []
    corners = set(circuit.corners)
    for cyl in circuit.cylinders.values():
        if cyl["corner"] not in corners:
            close = difflib.get_close_matches(cyl["corner"], list(corners), n=1)
            issues.append(
                _topology_issue(
                    cyl,
                    "corner",
                    f"no corner named {cyl['corner']!r}",
                    circuit,
                    expected="a corner under vehicle.corners",
                    found=repr(cyl["corner"]),
                    hint=f"did you mean '{close[0]}'?" if close else f"corners: {', '.join(corners) or 'none'}",
                )
            )
    for name, el in circuit.nodes.items():
        g.add_node(name, type=el.type, element=el)
    seen_sides: dict = {}
    for name, el in circuit.nodes.items():
        if el.type == "chamber":
            cyl = el["cylinder"]
            if cyl not in circuit.cylinders:
                close = difflib.get_close_matches(cyl, list(circuit.cylinders), n=1)
                issues.append(
                    _topology_issue(
                        el,
                        "cylinder",
                        f"chamber bound to a missing cylinder {cyl!r}",
                        circuit,
                        expected="a cylinder under `cylinders`",
                        found=repr(cyl),
                        hint=f"did you mean '{close[0]}'?"
                        if close
                        else f"cylinders: {', '.join(circuit.cylinders) or 'none (add a `cylinders` section)'}",
                    )
                )
            key = (cyl, el["side"])
            if key in seen_sides:
                other = "bottom" if el["side"] == "top" else "top"
                issues.append(
                    _topology_issue(
                        el,
                        "side",
                        f"cylinder {cyl!r} {el['side']} side is already node {seen_sides[key]!r}",
                        circuit,
                        expected="each side of a cylinder once",
                        found=f"a second {el['side']} chamber",
                        hint=f"did you mean `side: {other}`?",
                    )
                )
            seen_sides[key] = name
    for name, el in circuit.edges.items():
        ends = []
        for key in ("from", "to"):
            target = el[key]
            if target not in circuit.nodes:
                close = difflib.get_close_matches(target, list(circuit.nodes), n=1)
                issues.append(
                    _topology_issue(
                        el,
                        key,
                        f"dangling edge: no node named {target!r}",
                        circuit,
                        expected="a node under `nodes`",
                        found=repr(target),
                        hint=f"did you mean '{close[0]}'?" if close else "declare the node under `nodes`",
                    )
                )
            ends.append(target)
        if ends[0] == ends[1]:
            issues.append(
                _topology_issue(
                    el,
                    "to",
                    "edge connects a node to itself",
                    circuit,
                    expected=f"a node other than `from` ({ends[0]!r})",
                    found=repr(ends[1]),
                    hint="connect two different nodes",
                )
            )
        if all(t in circuit.nodes for t in ends):
            g.add_edge(ends[0], ends[1], key=name, type=el.type, element=el)
    for name in g.nodes:
        if g.degree(name) == 0:
            issues.append(
                _topology_issue(
                    circuit.nodes[name],
                    None,
                    "node has no edges",
                    circuit,
                    expected="at least one edge from or to the node",
                    found="none",
                    hint="connect it with an edge or remove it",
                )
            )
    return g, issues


def assemble(circuit: Circuit) -> System:
    """Check the circuit's graph and build its :class:`System`."""
    graph, issues = build_graph(circuit)
    if issues:
        raise TopologyError(issues)
    mech = Mechanics(circuit.body, {n: e.values for n, e in circuit.corners.items()})
    families = []
    for table, elements in ((NODE_TYPES, circuit.nodes), (EDGE_TYPES, circuit.edges)):
        for tname, cls in table.items():
            els = [e for e in elements.values() if e.type == tname]
            if els:
                families.append(cls(els))
    # pressure nodes: declared nodes with a pressure, then pipe interior nodes; fixed nodes last
    state_nodes = [n for n, e in circuit.nodes.items() if NODE_TYPES[e.type].has_pressure]
    interior: list[str] = []
    origin: dict[str, Element] = {}

    class _Declarer:
        fluid = circuit.fluid  # a pipe's `segments: auto` needs its wave speed at the static pressure
        p_static = circuit.initial_pressure

        def new_node(self, name, element):
            interior.append(name)
            origin[name] = element

    for f in families:
        if hasattr(f, "declare_nodes"):
            f.declare_nodes(_Declarer())
    fixed = [n for n, e in circuit.nodes.items() if not NODE_TYPES[e.type].has_pressure]
    node_names = state_nodes + interior + fixed
    node_index = {n: i for i, n in enumerate(node_names)}
    n_p = len(state_nodes) + len(interior)

    layout = StateLayout()
    layout.add("displacement", mech.dof_names, typical=1e-2)
    layout.add("velocity", [f"{n}.dot" for n in mech.dof_names], typical=1e-1)
    # node masses, in pressure-equivalent units (see the module docstring)
    layout.add("mass", [f"node.{n}.m" for n in node_names[:n_p]], typical=1e6)
    b = _Builder(circuit, mech, layout, node_index, n_p)
    for f in families:
        f.build(b)
    # the boundary flows: each edge end on a fixed-pressure node, each flow source
    bnd_names = []
    for k, (a, z) in enumerate(zip(b.flow_from, b.flow_to)):
        if (a < n_p) != (z < n_p):
            fixed_node = node_names[z] if z >= n_p else node_names[a]
            flow = b.flow_names[k].removeprefix("edge.").removesuffix(".q")
            bnd_names.append(f"boundary.{fixed_node}.{flow}.m")
    bnd_names += [f"boundary.{name}.m" for name, _ in b.sources]
    b.boundary = layout.add("boundary", bnd_names, typical=1e6)

    # no-volume nodes: two resistive edges meeting there would be algebraic
    for i, name in enumerate(node_names[:n_p]):
        if b.v_rigid[i] <= 0 and not np.any(b.B[i]):
            el = circuit.nodes.get(name) or origin.get(name)
            issues.append(
                _topology_issue(
                    el,
                    None,
                    f"node {name!r} has no fluid volume: the edges meeting there would have no compliance between them",
                    circuit,
                    expected="a fluid volume above zero",
                    found="0",
                    hint="give the junction a `volume` (e.g. 1 ml) or join it with a pipe",
                )
            )
    # fluid circuits: connected components through edges, fixed-pressure nodes cut the graph
    ug = nx.Graph()
    ug.add_nodes_from(node_names[:n_p])
    for a, z in zip(b.flow_from, b.flow_to):
        if a < n_p and z < n_p:
            ug.add_edge(node_names[a], node_names[z])
    comps = sorted(nx.connected_components(ug), key=lambda c: min(node_index[n] for n in c))
    circuit_of = np.zeros(n_p, dtype=int)
    warnings: list[Issue] = list(circuit.warnings)
    p_s = circuit.initial_pressure
    acc_nodes = {n for n, e in circuit.nodes.items() if e.type == "accumulator" and e["precharge_pressure"] < p_s}
    open_nodes = (
        {node_names[a] for a, z in zip(b.flow_from, b.flow_to) if z >= n_p}
        | {node_names[z] for a, z in zip(b.flow_from, b.flow_to) if a >= n_p}
        | {s[0] for s in b.sources}
    )
    for cid, comp in enumerate(comps):
        for n in comp:
            circuit_of[node_index[n]] = cid
        if not (comp & acc_nodes) and not (comp & open_nodes):
            first = min(comp, key=node_index.get)
            members = sorted(comp, key=node_index.get)
            warnings.append(
                _topology_issue(
                    circuit.nodes.get(first) or origin[first],
                    None,
                    f"fluid circuit {cid + 1} ({', '.join(members[:4])}{', ...' if len(members) > 4 else ''}) has no "
                    "compliance but the oil's: no accumulator holding oil at rest and no boundary (hydraulically "
                    "locked: its struts are as stiff as the oil)",
                    circuit,
                    kind="physics",
                    severity="warning",
                    expected="an accumulator (precharged below initial.pressure) or a reservoir in each circuit",
                    found="none",
                    hint="add an accumulator to the circuit, e.g. `{type: accumulator, precharge_pressure: 0.5 MPa, "
                    "precharge_volume: 200 ml}` behind a damper valve",
                )
            )
    ctx = CheckContext(circuit)
    for f in families:
        f.check(ctx)
    issues += [i for i in ctx.issues if i.severity == "error"]
    warnings += [i for i in ctx.issues if i.severity == "warning"]
    if issues:
        raise TopologyError(issues)
    system = System(circuit, mech, layout, families, b, graph, node_names, circuit_of, warnings)
    system.circuit_members = [sorted(c, key=node_index.get) for c in comps]
    _check_static_state(system)
    warn_issues(system.warning_issues)  # InputWarning & co. for Python users (the CLI prints them)
    return system


def _check_static_state(system: System) -> None:
    """The static state and its rates must be finite: values that pass every bound one by one can
    still overflow together (a 1e300 m bore). Raises PhysicalError at the component concerned."""
    y0 = system.initial_state()
    with np.errstate(all="ignore"):
        try:
            dy0 = system.rhs(0.0, y0, np.zeros(system.mech.n), np.zeros(len(system.source_names)))
        except (ArithmeticError, ValueError):
            dy0 = np.full_like(y0, np.nan)
    bad = ~(np.isfinite(y0) & np.isfinite(dy0))
    if not bad.any():
        return
    i = int(np.argmax(bad))
    name = system.layout.names[i]
    el = system.element_of(name)
    c = system.circuit
    line, col = el.where() if el is not None else (1, 1)
    src = c.source_lines[line - 1] if line and line <= len(c.source_lines) else None
    raise PhysicalError(
        [
            Issue(
                "physics",
                el.path if el is not None else "vehicle.body",
                f"the static state is not finite: state {name} = {y0[i]:.6g}, its rate {dy0[i]}",
                file=c.file,
                line=line,
                column=col,
                source_line=src,
                expected="finite volumes, masses and rates at rest",
                found=f"{dy0[i]} for the rate of {name}",
                hint="check the magnitudes and units of this component's values (and the fluid's)",
            )
        ]
    )


def pipe_wave_speed(system: System, pipe: str) -> float:
    """Wave speed of a declared pipe at the static pressure (m/s)."""
    from hisnet.physics.fluid import wave_speed

    e = system.circuit.edges[pipe]
    return wave_speed(system.fluid, system.p_static, e["inner_diameter"], e["wall_thickness"], e["wall_modulus"])


__all__ = ["assemble", "System", "build_graph", "pipe_wave_speed"]


def colour_columns(pattern: sp.csc_matrix) -> list[list[int]]:
    """Greedy colouring of a sparsity pattern's columns: each column takes the first colour none of
    whose columns shares a row with it, so the columns of one colour can be perturbed together in a
    finite-difference Jacobian (the compiled kernel's and the frequency response's)."""
    n_rows = pattern.shape[0]
    taken: list[np.ndarray] = []  # rows touched by each colour
    groups: list[list[int]] = []
    for j in range(pattern.shape[1]):
        rows = pattern.indices[pattern.indptr[j] : pattern.indptr[j + 1]]
        for g, mask in enumerate(taken):
            if not mask[rows].any():
                mask[rows] = True
                groups[g].append(j)
                break
        else:
            mask = np.zeros(n_rows, dtype=bool)
            mask[rows] = True
            taken.append(mask)
            groups.append([j])
    return groups
