"""Pipelines: a lumped line of N compressible, inertive, resistive segments (eqs. 10-13), or a
simpler resistive-inertive or resistive edge, chosen per pipe with ``model``.

The lumped line (``model: lumped``, the default). A pipe of length ``L``, inner diameter ``d``
(area ``A``) is cut into ``N`` segments of length ``l = L/N``. Each segment owns a flow state
``Q_k`` obeying the momentum equation (10)::

    (rho*l/A) dQ_k/dt = rho*(h(p_a) - h(p_b)) - k*l*Q_k,     k = 8*pi*nu*rho/A^2

(``rho = rho_ref``, the density at the static pressure; ``rho*(h(p_a)-h(p_b))`` is the pressure
difference ``p_a - p_b`` to a relative O((p - p_s)/beta); the enthalpy makes the energy balance
exact). The pressure nodes are *staggered* between the
flows: the ``N-1`` interior nodes carry one segment's volume ``A*l`` each, and the two end nodes
(the nodes the pipe connects) receive half a segment's volume ``A*l/2`` each, all with the wall
compliance ``D/(e*E)`` (:mod:`hisnet.physics.fluid`; zero with ``wall_modulus: rigid``, which needs no
``wall_thickness``: the wave speed is then the fluid's own ``sqrt(beta/rho)``), so the continuity
equation (11) holds for each node's own volume.

Equivalence with the paper's element. The paper's element ``i`` carries a mean pressure
``p_i = (p_i1 + p_i2)/2`` and a mean flow ``Q_i = (Q_i1 + Q_i2)/2`` (eq. 12) and distributes the
continuity of its volume between its end junctions (eq. 13). Summed over a chain the two schemes
hold the same total inertance ``rho*L/A``, resistance ``k*L`` and compliance ``A*L/beta``; the
staggered scheme places the compliance at the element ends and the inertance between them, which
is the paper's element with its mean-value averaging shifted by half an element. Both are the
same second-order central discretisation of the telegraph equations, converge to the water-hammer
wave speed ``c = sqrt(beta_eff/rho)`` as ``N`` grows (period ``4L/c`` of a closed line, tested in
``tests/validation``), and agree for ``N = 1`` with a single resistive-inertive line between two
half-volumes. (The paper treats each pipe of constant diameter as one element: ``N = 1``.)

The other models. ``model: resistive_inertive`` is that single element: one flow state with the
whole line's inertance ``rho*L/A`` and laminar resistance ``R = k*L = 128*mu*L/(pi*d^4)`` (and,
with ``friction: unsteady``, the same unsteady-friction states), the pipe's volume ``A*L`` lumped
half into each end node with its wall compliance; it is ``model: lumped`` with ``segments: 1``,
exactly. Its flow follows a pressure step with the time constant ``tau = (rho*L/A)/R = d^2/(32*nu)``
(27 ms for the paper's 7.07 mm line and 0.05 Pa*s oil). ``model: resistive`` drops the inertia
too: no state, the algebraic Hagen-Poiseuille flow::

    Q = rho*(h(p_from) - h(p_to))/R     (= (p_from - p_to)/R to O(dp/beta))

like an orifice (a flow from two pressures), with the same volume split to the end nodes, so the
line's compliance is kept. It is the limit ``tau -> 0``: right far below ``1/(2*pi*tau)`` (6 Hz on
the paper's line), wrong above it, where the fluid's inertia, not its viscosity, sets the pressure
drop. Unsteady friction acts on the flow's acceleration, which a resistive pipe does not have:
its ``friction`` key is ignored, except ``none``, which the loader refuses (without friction the
resistive pipe has no law). Positive flow runs from ``from`` to ``to`` in every model.

A lossless line (``friction: none``, models ``lumped`` and ``resistive_inertive``): the segment
resistance is zero and no unsteady-friction states are made, so the line stores and returns
energy without loss (``tests/unit/test_pipe_models.py`` checks that the stored energy of a
closed line stays constant, and its modes against the chain's closed form below). It is the
line of the textbook wave solutions, for verification; a real line has friction.

Choosing N (``segments: auto``). Without friction the staggered line is a chain of inertances
``rho*l/A`` between compliances ``A*l/beta_eff``, whose waves obey the discrete dispersion
relation ``omega = (2*c/l)*sin(kappa*l/2)``. The scheme represents a closed end (the end node's
half segment volume, mirrored) and a fixed-pressure end exactly, so for the ideal end conditions
its modes have the exact wavenumbers, ``kappa = n*pi/L`` (both ends closed, or both held: the
half-wave modes ``f_n = n*c/(2L)``) or ``kappa = (2n-1)*pi/(2L)`` (one closed, one held: the
quarter-wave modes ``f_n = (2n-1)*c/(4L)``), and each lumped mode lies below the exact one by::

    f_lumped/f = sin(x)/x,     x = pi*f*l/c = pi*f*L/(N*c)

an error ``1 - sin(x)/x ~ x^2/6`` set by the segment length in wavelengths alone. ``segments:
auto`` takes the smallest N that holds every mode up to ``max_frequency`` within
``AUTO_TOLERANCE`` (1 %)::

    N = ceil(pi*f_max*L/(x_1 * c)),   sin(x_1)/x_1 = 0.99, x_1 = 0.2452,   i.e. N >= 12.8*f_max*L/c

(a segment at most 1/12.8 of the wavelength ``c/f_max``; c at the static pressure). With finite end
volumes (chambers, junctions, accumulators) the modes are not the ideal ones, but they still lie
within 1 % below ``max_frequency`` (checked against a 256-segment line).

The default ``max_frequency``, 400 Hz, is chosen for vehicle dynamics through a HIS. The body modes
(1-3 Hz) and wheel hop (8-15 Hz) are driven through the circuit, whose own fast dynamics are the
fluid inertia of its lines against the chamber and junction volumes (110-200 Hz on the paper's half
car) and the damper valves' spools (``sqrt(k/m)/(2*pi)`` = 318 Hz for 20 kN/m and 5 g); 400 Hz
keeps the lines accurate to 1 % through that band. A coarser line is not cheaper: the chamber
valves reopen more often behind it and the solver takes more steps. On the paper's roll pulses
(docs/pipe-models.md), one element per pipe takes 2.6 times the shipped 4 segments' steps on the
full car and 1.5 times on the half car, ``max_frequency: 100 Hz`` (N = 2 and 1 on the half car) 1.8
and 1.2 times, while 400 Hz (N = 13, 7 and 3 for the 3, 1.5 and 0.5 m lines) takes 0.74 times on
the full car and as many on the half car, every paper figure within 0.1 % of the shipped lines. The
default of ``segments`` stays 4, so circuits written before ``auto`` keep their results. Water
hammer needs ``max_frequency`` above the line's own modes (the half car's 1.5 m line rings at 418
Hz and its harmonics; 2 kHz gives N = 31). ``tests/unit/test_pipe_models.py`` checks the rule
against the exact half- and quarter-wave frequencies.

Unsteady friction (``friction: unsteady``, the default). Steady laminar friction leaves the
water-hammer modes of a line almost undamped (damping ratios 0.002-0.04 on the half car), while
real lines damp them far more: the velocity profile of a fast oscillation is not parabolic and the
wall shear rises with frequency. Zielke (1968) writes the friction drop as the steady drop plus a
convolution of the flow acceleration with a weighting function W of ``tau = nu*t/R^2``. Following
Trikha (1975), W is approximated by ``sum(m_i*exp(-n_i*tau))``, which each segment realises with one
extra state ``y_i`` per term::

    dp_friction = k*l*(Q + (1/2)*sum(y_i)),     dy_i/dt = -n_i*(nu/R^2)*y_i + m_i*dQ/dt

The coefficients below are hisnet's own fit (``tools/fit_unsteady_friction.py``) of the exact
laminar friction impedance (the oscillating Poiseuille solution, Womersley 1955): within 3 % for
``w*R^2/nu`` from 1 to 1e4 (up to 7 kHz in the paper's 7.07 mm line with 0.05 Pa*s oil, well above
its highest line mode of 2.9 kHz); above that the friction is underestimated. The friction is passive:
with ``u_i = y_i - m_i*Q`` it stores ``sum(k*l*u_i^2/(4*n_i*(nu/R^2)*m_i))`` and dissipates
``k*l*(Q^2 + sum(y_i^2/(2*m_i))) >= 0``, so the energy balance stays exact.
"""

from __future__ import annotations

import math

import numpy as np

from hisnet.input.params import Param, positive
from hisnet.physics.fluid import RIGID, wall_compliance, wave_speed
from hisnet.physics.laws import law

from .base import EdgeFamily, register
from .orifices import PORTS

#: exponential-sum weighting function of unsteady laminar friction, W(tau) = sum(m*exp(-n*tau));
#: fitted by tools/fit_unsteady_friction.py --terms 5 --w-max 1e4 --top 4e4
UNSTEADY_M = np.array(
    [1.2436004011908681, 3.816515350789133, 9.390057567281396, 21.106924609908564, 105.71334146628158]
)
UNSTEADY_N = np.array([26.374616427163392, 164.59044220478535, 1027.124460368136, 6409.756501983944, 40000.0])


#: m^3/s: the typical size of a segment's flow state
FLOW_TYPICAL = 1e-4


def friction_typical(flow_typical: float = FLOW_TYPICAL) -> np.ndarray:
    """The typical size of each unsteady-friction term's state (m^3/s), ``flow_typical*max(1, n_i/4)``.

    Why not the flow's: an error ``e`` in a term's state ``y_i`` adds ``(k*l/2)*e`` to the segment's
    friction drop and decays with it at the rate ``n_i*nu/R^2``, so the flow it leaves behind is
    ``e*(k*l/(2*I))*R^2/(n_i*nu)``, with ``k*l/I = 8*nu/R^2`` for the inertance ``I = rho*l/A``
    and the laminar ``k*l = 8*mu*l/(pi*R^4)``: ``e*4/n_i``, whatever the pipe. The same tolerance on
    the flow then allows ``n_i/4`` times the flow's on the term (10,000 times for the fastest,
    whose state decays in some 5 us in the paper's line). Held to the flow's tolerance instead, that
    term set the step on a rough road."""
    return flow_typical * np.maximum(1.0, UNSTEADY_N / 4.0)


#: the pipe models, see the module docstring
MODELS = ("lumped", "resistive_inertive", "resistive")
#: the friction laws of a pipe with a flow state (``none``: a lossless line)
FRICTIONS = ("unsteady", "steady", "none")
#: relative frequency error that ``segments: auto`` allows every line mode below ``max_frequency``
AUTO_TOLERANCE = 0.01
#: most segments a pipe may have (declared or chosen by ``segments: auto``)
MAX_SEGMENTS = 4096


def mode_frequency_ratio(frequency: float, length: float, speed: float, segments: int) -> float:
    """``f_lumped/f`` of a line mode of exact frequency ``frequency`` (Hz) in a lossless lumped line of
    ``length`` (m), wave speed ``speed`` (m/s) and ``segments`` segments: ``sin(x)/x``,
    ``x = pi*f*L/(N*c)`` (exact for closed and fixed-pressure ends; see the module docstring).

    >>> round(mode_frequency_ratio(418.0, 1.5, 1254.0, 4), 4)  # the half car's 1.5 m line: 2.6 % low
    0.9745
    """
    x = math.pi * frequency * length / (segments * speed)
    return math.sin(x) / x if x > 0 else 1.0


def _x_for(tolerance: float) -> float:
    """The ``x`` in (0, pi/2] with ``1 - sin(x)/x = tolerance`` (bisection: sin(x)/x falls on it)."""
    if not 0.0 < tolerance < 1.0 - 2.0 / math.pi:
        raise ValueError(f"tolerance must lie in (0, {1 - 2 / math.pi:.3f}), got {tolerance!r}")
    lo, hi = 0.0, math.pi / 2.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if 1.0 - math.sin(mid) / mid < tolerance:
            lo = mid
        else:
            hi = mid
    return lo


def segments_for(length: float, speed: float, max_frequency: float, tolerance: float = AUTO_TOLERANCE) -> int:
    """The fewest segments that hold every mode of a line of ``length`` (m) and wave speed ``speed``
    (m/s) up to ``max_frequency`` (Hz) within ``tolerance`` (relative frequency error): the rule of
    ``segments: auto``, ``N = ceil(pi*f_max*L/(x*c))`` with ``1 - sin(x)/x = tolerance``.

    >>> segments_for(1.5, 1254.0, 400.0), segments_for(0.5, 1254.0, 400.0), segments_for(1.5, 1254.0, 2000.0)
    (7, 3, 31)
    """
    need = math.pi * max_frequency * length / (_x_for(tolerance) * speed)
    return max(1, math.ceil(need * (1.0 - 1e-12)))


@law
def segment_acceleration(dh, drop, rho, inertance):
    """dQ/dt of a segment's flow: the enthalpy difference of its ends (``rho*dh``, the pressure
    difference of the module docstring) less its friction ``drop``, over its inertance."""
    return (rho * dh - drop) / inertance


@law
def friction_drop(q, total, resistance):
    """The friction pressure drop of a segment of flow ``q``: ``R*q`` steady, plus ``R/2`` times
    the sum ``total`` of its unsteady-friction states (0 for steady friction)."""
    return resistance * q + 0.5 * resistance * total


@law
def unsteady_friction_rate(yk, qdot, rate, weight):
    """The rates of a segment's unsteady-friction states ``yk``: ``-n_k*yk + m_k*dQ/dt``."""
    return -rate * yk + weight * qdot


@law
def resistive_flow(dh, rho, resistance):
    """The flow through a resistive (inertia-free) pipe: the drop ``rho*dh`` over its resistance."""
    return rho * dh / resistance


@register("edge", "pipe")
class Pipes(EdgeFamily):
    """A compressible line with fluid inertia and laminar friction (``model``: lumped in
    ``segments`` pieces, resistive-inertive, or resistive)."""

    params = PORTS + (
        positive("length", "length", "pipe length", example="1.5 m"),
        positive("inner_diameter", "length", "inner diameter", example="7.07 mm"),
        Param(
            "wall_thickness",
            "length",
            "wall thickness (wall compliance; not needed, and ignored, with `wall_modulus: rigid`)",
            default=None,
            low=0.0,
            low_open=True,
            example="2 mm",
            required_unless=("wall_modulus", RIGID),
        ),
        Param(
            "wall_modulus",
            "pressure",
            "Young's modulus of the wall, or `rigid`: a wall that does not stretch (no wall compliance, "
            "the wave speed is the fluid's own sqrt(beta/rho))",
            low=0.0,
            low_open=True,
            choices=(RIGID,),
            example="210 GPa",
        ),
        Param(
            "model",
            "choice",
            "`lumped` (a line of `segments` inertive, compressible pieces), `resistive_inertive` (one flow "
            "state: inertia and friction, the volume at the ends) or `resistive` (no state: laminar flow "
            "dp/R, the volume at the ends)",
            default="lumped",
            choices=MODELS,
        ),
        Param(
            "segments",
            "int",
            "number of lumped segments (model `lumped`), or `auto`: the fewest that hold every line mode up "
            f"to `max_frequency` within {AUTO_TOLERANCE:.0%}",
            default=4,
            low=1,
            high=MAX_SEGMENTS,
            choices=("auto",),
        ),
        positive(
            "max_frequency",
            "frequency",
            "highest frequency a `lumped` line with `segments: auto` must resolve",
            default=400.0,
        ),
        Param(
            "friction",
            "choice",
            "`unsteady` (frequency-dependent laminar friction), `steady` (Poiseuille) or `none` (a lossless "
            "line: models `lumped` and `resistive_inertive` only)",
            default="unsteady",
            choices=FRICTIONS,
        ),
    )

    @classmethod
    def validate(cls, values: dict) -> list[dict]:
        """A resistive pipe has no law without friction: `friction: none` is refused with it."""
        if values.get("model") == "resistive" and values.get("friction") == "none":
            return [
                dict(
                    key="friction",
                    severity="error",
                    kind="schema",
                    message="a `resistive` pipe without friction has no flow law: its flow is dp/R, and R is "
                    "the friction",
                    expected="`friction: steady` or `unsteady` with `model: resistive`, or another model",
                    found="`friction: none` with `model: resistive`",
                    hint="for a lossless line write `model: lumped` or `model: resistive_inertive` with "
                    "`friction: none`, or drop `friction` (a resistive pipe's friction is always steady)",
                )
            ]
        return []

    def segment_counts(self, fluid, p_static: float) -> list[int]:
        """Flow states of each pipe: its lumped segments (``segments: auto`` resolved with the wave
        speed at ``p_static``), 1 for a resistive-inertive pipe, 0 for a resistive one."""
        out = []
        for e in self.elements:
            if e["model"] == "resistive":
                out.append(0)
            elif e["model"] == "resistive_inertive":
                out.append(1)
            elif e["segments"] == "auto":
                c = wave_speed(fluid, p_static, e["inner_diameter"], e["wall_thickness"], e["wall_modulus"])
                out.append(min(MAX_SEGMENTS, segments_for(e["length"], c, e["max_frequency"])))
            else:
                out.append(int(e["segments"]))
        return out

    def declare_nodes(self, b) -> None:
        """Create the interior pressure nodes ``<pipe>[1] ... <pipe>[N-1]`` of each lumped line."""
        self.n_seg = self.segment_counts(b.fluid, b.p_static)
        for e, n in zip(self.elements, self.n_seg):
            for k in range(1, n):
                b.new_node(f"{e.name}[{k}]", e)

    def build(self, b) -> None:
        seg_from, seg_to, inert, resist, names = [], [], [], [], []
        unsteady, rates = [], []
        # flow columns, in element order: a lumped pipe's segments, or a resistive pipe's one flow
        col_from, col_to, col_names, col_pipe, col_state = [], [], [], [], []
        res_cols, res_resist = [], []
        rho = b.rho_ref
        mu = b.fluid.viscosity
        nu = mu / rho
        self.n_seg = self.segment_counts(b.fluid, b.p_static)
        for j, (e, n) in enumerate(zip(self.elements, self.n_seg)):
            area = math.pi * e["inner_diameter"] ** 2 / 4.0
            comp = wall_compliance(e["inner_diameter"], e["wall_thickness"], e["wall_modulus"])
            ends = (b.node(e["from"]), b.node(e["to"]))
            if n == 0:  # resistive: the volume split to the ends, one algebraic flow
                for i in ends:
                    b.add_wall(i, 0.5 * area * e["length"], comp)
                res_cols.append(len(col_names))
                res_resist.append(8.0 * math.pi * mu / area**2 * e["length"])
                col_from.append(ends[0])
                col_to.append(ends[1])
                col_names.append(f"edge.{e.name}.q")
                col_pipe.append(j)
                col_state.append(-1)
                continue
            l = e["length"] / n
            chain = [ends[0]] + [b.node(f"{e.name}[{k}]") for k in range(1, n)] + [ends[1]]
            for k in range(n + 1):
                vol = area * l * (0.5 if k in (0, n) else 1.0)
                b.add_wall(chain[k], vol, comp)
            for k in range(n):
                seg_from.append(chain[k])
                seg_to.append(chain[k + 1])
                inert.append(rho * l / area)
                # k*l with k = 8*pi*nu*rho/A^2; none for a lossless line
                resist.append(0.0 if e["friction"] == "none" else 8.0 * math.pi * mu / area**2 * l)
                names.append(f"edge.{e.name}[{k}].q")
                col_from.append(chain[k])
                col_to.append(chain[k + 1])
                col_names.append(names[-1])
                col_pipe.append(j)
                col_state.append(len(names) - 1)
                if e["friction"] == "unsteady":
                    unsteady.append(len(names) - 1)
                    rates.append(UNSTEADY_N * nu / (e["inner_diameter"] / 2.0) ** 2)
        self.a = np.array(seg_from, dtype=int)
        self.z = np.array(seg_to, dtype=int)
        self.inertance = np.array(inert)
        self.resistance = np.array(resist)
        #: pipe (index into ``names``) of every flow column
        self.seg_pipe = np.array(col_pipe, dtype=int)
        self.states = b.add_states("flow", names, typical=FLOW_TYPICAL)
        self.cols = b.add_flows(np.array(col_from, dtype=int), np.array(col_to, dtype=int), col_names)
        self.rho = rho
        # resistive pipes: their flow columns (local to self.cols), ends and resistances
        col_state = np.array(col_state, dtype=int)
        self.n_res = len(res_cols)
        self.dyn_cols = np.nonzero(col_state >= 0)[0]
        self.res_cols = np.array(res_cols, dtype=int)
        self.res_a = np.array(col_from, dtype=int)[self.res_cols]
        self.res_z = np.array(col_to, dtype=int)[self.res_cols]
        self.res_resistance = np.array(res_resist)
        # unsteady friction: a (segments x terms) block of states, row-major per segment
        self.uf_seg = np.array(unsteady, dtype=int)
        self.uf_rate = np.array(rates).reshape(len(unsteady), len(UNSTEADY_N))
        self.uf_m = UNSTEADY_M
        uf_names = [f"{names[i][:-2]}.friction[{t}]" for i in unsteady for t in range(len(UNSTEADY_N))]
        self.uf = b.add_states("friction", uf_names, typical=np.tile(friction_typical(), len(unsteady)))
        self.n_uf = len(unsteady)

    def flows(self, w):
        if not self.n_res:
            return w.y[self.states]
        q = np.empty(len(self.seg_pipe))
        q[self.dyn_cols] = w.y[self.states]
        q[self.res_cols] = resistive_flow(w.h_all[self.res_a] - w.h_all[self.res_z], self.rho, self.res_resistance)
        return q

    def _uf(self, y):
        """The unsteady-friction states as (segments x terms), of one state or of rows."""
        return y[..., self.uf].reshape(y.shape[:-1] + (self.n_uf, len(UNSTEADY_N)))

    def friction_drop(self, y):
        """Friction pressure drop of every segment with a flow state, Pa."""
        total = np.zeros(len(self.a))
        if self.n_uf:
            total[self.uf_seg] = self._uf(y).sum(axis=1)
        return friction_drop(y[self.states], total, self.resistance)

    def derivatives(self, w, dy):
        dh = w.h_all[self.a] - w.h_all[self.z]
        qdot = segment_acceleration(dh, self.friction_drop(w.y), self.rho, self.inertance)
        dy[self.states] = qdot
        if self.n_uf:
            yy = self._uf(w.y)
            dy[self.uf] = unsteady_friction_rate(yy, qdot[self.uf_seg, None], self.uf_rate, self.uf_m).ravel()

    def pattern(self, ycol):
        rows = np.arange(self.states.start, self.states.stop)
        out = [(rows, rows), (rows, ycol(self.a)), (rows, ycol(self.z))]
        if self.n_uf:
            nt = len(UNSTEADY_N)
            seg_rows = self.states.start + self.uf_seg
            uf_idx = self.uf.start + np.arange(self.n_uf * nt).reshape(self.n_uf, nt)
            owner = np.repeat(seg_rows, nt)  # flow state of the segment each friction state belongs to
            out.append((np.repeat(seg_rows, nt), uf_idx.ravel()))  # dQ/dt <- y_i
            urows = np.repeat(uf_idx.ravel(), nt)  # dy_i/dt <- every y_j of its segment
            out.append((urows, np.repeat(uf_idx, nt, axis=0).ravel()))
            out.append((uf_idx.ravel(), owner))  # dy_i/dt <- Q
            seg_a = ycol(self.a[self.uf_seg])
            seg_z = ycol(self.z[self.uf_seg])
            out.append((uf_idx.ravel(), np.repeat(seg_a, nt)))
            out.append((uf_idx.ravel(), np.repeat(seg_z, nt)))
        return out

    def flow_dependencies(self, ycol):
        """A segment's flow is its state; a resistive pipe's flow depends on its two end pressures."""
        cols = self.cols.start + self.dyn_cols
        out = [(cols, np.arange(self.states.start, self.states.stop))]
        if self.n_res:
            res = self.cols.start + self.res_cols
            out += [(res, ycol(self.res_a)), (res, ycol(self.res_z))]
        return out

    def kinetic_energy(self, q):
        """Fluid kinetic energy of every segment, (1/2)(rho*l/A) Q^2, J."""
        return 0.5 * self.inertance * q**2

    def friction_storage(self, y):
        """Energy held by the unsteady-friction states (see the module docstring), J: one value,
        or one a row of ``y``."""
        if not self.n_uf:
            return np.zeros(np.shape(y)[:-1])
        q = y[..., self.states][..., self.uf_seg, None]
        u = self._uf(y) - self.uf_m * q
        r = self.resistance[self.uf_seg, None]
        return np.sum(r * u**2 / (4.0 * self.uf_rate * self.uf_m), axis=(-2, -1))

    def friction_dissipation(self, y, flows=None):
        """Power dissipated by pipe friction, k*l*(Q^2 + sum(y_i^2/(2*m_i))) over the segments plus
        R*Q^2 over the resistive pipes, W. ``flows`` are this family's flow columns at ``y`` (from
        ``System._eval``); they are needed only when the family has resistive pipes."""
        q = y[self.states]
        d = float(np.sum(self.resistance * q**2))
        if self.n_uf:
            r = self.resistance[self.uf_seg, None]
            d += float(np.sum(r * self._uf(y) ** 2 / (2.0 * self.uf_m)))
        if self.n_res:
            if flows is None:
                raise ValueError("friction_dissipation of resistive pipes needs their flows")
            qr = np.asarray(flows)[self.res_cols]
            d += float(np.sum(self.res_resistance * qr**2))
        return d
