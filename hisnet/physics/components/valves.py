"""Damper valves: a bleed orifice in parallel with spring-preloaded spools (eq. 9, Fig. 4).

Each damper valve has a fixed **bleed** (always open) and up to two one-way **spools**: ``forward``
opens for flow from ``from`` to ``to``, ``reverse`` for the opposite direction, each with its own
settings, so that compression and rebound differ. With ``dp = p_from - p_to`` and ``sigma = +1``
(forward) or ``-1`` (reverse), a spool of lift ``x`` (0 on its seat) obeys eq. (9)::

    m_s x'' = F_p + F_s + F_d + F_f + F_c
    F_p = A_s*sigma*dp                        pressure on the spool face (A_s = pi*d_s^2/4)
    F_s = -(F_0 + k_s*x)                      preload F_0 = p_crack*A_s, spring k_s
    F_d = -c_s*x'                             viscous damping
    F_f = -K_f*A(x)*|dp|                      steady flow force (K_f = 2*Cd*cos(69 deg) ~ 0.43)
    F_c                                       seat (x < 0) and stop (x > x_max) contacts:
                                              stiff springs with damping, only while in contact

The open area is ``A(x) = w*ramp(x)`` with ``w = pi*d_port`` (a circular port edge), and the valve
flow is the turbulent law (:mod:`hisnet.physics.components.orifices`) through the total effective area::

    Q = sqrt(2/rho) * reg_root(dp, dp_t) * (Cd_b*A_b + sum of Cd_v*A(x) over its spools)

This gives the three regions of the paper's Fig. 4: below the cracking pressure only the bleed
flows (``Q ~ sqrt(dp)`` through ``A_b``); above it the spool lifts in proportion to the excess
pressure (transition); at ``x_max`` the area is fixed again, now large (fully open).

A moving spool displaces ``A_s*dx`` of fluid from the downstream to the upstream side (its face is
pushed by ``sigma*dp``), so the fluid work ``A_s*sigma*dp*x'`` on the spool is taken from the
nodes' volumes: the coupling is exact in mass and energy. The steady flow-force model is not
strictly conservative; set ``flow_force_coefficient: 0`` to remove it.

**Quasi-static spools** (``model: quasi_static`` in a spool's group). The spool is taken to sit at
the rest point of eq. (9) for the drop of the moment (``x' = x'' = 0``), so it has no states and
its lift is a function of ``dp`` (:func:`static_lift`)::

    x_free = (A_s*sigma*dp - F_0) / (k_s + K_f*w*|dp|)          (between seat and stop)
    x      = x_free - ramp(x_free - x_max) * k_c/(k_s + K_f*w*|dp| + k_c)

which is the dynamic spool's steady state exactly (on the stop it yields by the excess force over
``k_c``; below the cracking pressure ``x_free < 0`` and the open area ``w*ramp(x)`` is zero). It
drops the spool's inertia and damping, a lag of about ``c_s/k_s`` (2.2 ms for the shipped
chamber valves' 20 N*s/m on 9 kN/m) and the displaced volume ``A_s*dx``, so the valve stores no
energy and only dissipates ``Q*dp``: mass and energy stay exact for this model too. It removes
the spools' fast states, which set most of the steps on a rough road (``tools/bench.py --ride``
reports the ride figures both ways); ``spool_mass``, ``damping`` and ``seat_damping_ratio`` are
then not used.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from hisnet.input.params import Group, Param, nonnegative, positive
from hisnet.physics.laws import law
from hisnet.physics.smooth import ramp, reg_root, step

from .base import EdgeFamily, register
from .orifices import PORTS, TRANSITION_PRESSURE, discharge_coefficient

SPOOL_PARAMS = (
    positive("cracking_pressure", "pressure", "pressure drop at which the spool leaves its seat", example="1.0 MPa"),
    positive("spool_diameter", "length", "diameter of the spool face the pressure acts on", example="8 mm"),
    positive("port_diameter", "length", "diameter of the port edge: open area = pi*d*lift", example="8 mm"),
    positive("max_lift", "length", "lift at the stop (fully open)", example="1.5 mm"),
    positive("spring_stiffness", "stiffness", "spool spring stiffness", example="20 kN/m"),
    positive("spool_mass", "mass", "moving mass of spool and spring", example="5 g"),
    nonnegative("damping", "damping", "viscous damping of the spool", default=5.0),
    discharge_coefficient("discharge_coefficient", "discharge coefficient of the open port"),
    nonnegative(
        "flow_force_coefficient",
        "dimensionless",
        "steady flow-force coefficient K_f (2*Cd*cos 69 deg = 0.43 for a sharp edge)",
        default=0.43,
    ),
    positive("seat_stiffness", "stiffness", "contact stiffness of seat and stop", default=1.0e7),
    Param("seat_damping_ratio", "dimensionless", "damping ratio of the contact on seat and stop", default=1.0, low=0.0),
)

#: a damper valve spool's models (module docstring): eq. (9) with its states, or its rest point
SPOOL_MODELS = ("dynamic", "quasi_static")
#: a damper valve's spool: :data:`SPOOL_PARAMS` and the choice of model (a check valve's poppet is
#: always dynamic); a quasi-static spool needs no mass
DAMPER_SPOOL_PARAMS = tuple(
    replace(p, default=None, required_unless=("model", "quasi_static")) if p.name == "spool_mass" else p
    for p in SPOOL_PARAMS
) + (
    Param(
        "model",
        "choice",
        "`dynamic` (eq. 9: the spool's lift and rate are states) or `quasi_static` (the lift is eq. 9's "
        "rest point for the drop of the moment: no states; mass and damping are then not used)",
        default="dynamic",
        choices=SPOOL_MODELS,
    ),
)

#: width of the smoothing of contacts and open area, m (well below any lift of interest)
LIFT_EPS = 1.0e-6
#: m: the typical size of a spool's lift state (its rate's: :func:`rate_typical`)
LIFT_TYPICAL = 1e-3


def rate_typical(k, m):
    """The typical size of each spool's lift rate (m/s) for its spring stiffness ``k`` and mass ``m``:
    ``LIFT_TYPICAL*omega_n/10``, ``omega_n = sqrt(k/m)``: 0.2 m/s on the paper's spools (20 kN/m,
    5 g: 2,000 rad/s), where a fixed 0.1 m/s stood before.

    Why: a velocity error e moves a free spool by at most ``e/omega_n`` (its amplitude undamped,
    less with damping), so ``LIFT_TYPICAL*omega_n`` would put the lift's own tolerance on the rate;
    but the rate's error also shifts when a spool seats and when a cavity closes, and a whole
    record shows it. Full car ``roll_100kNm`` against CVODE at rtol 1e-8 (200 steps per period),
    largest error over the record of the roll, the pitch and the worst chamber pressure, each over
    its peak: a tenth, 18,622 steps, 6.7e-5, 2.2e-3 and 1.0e-2; a twentieth (the former 0.1 m/s),
    21,010 steps, 2.8e-5, 2.3e-3 and 5.7e-3; a half, 14,519 steps, 9.2e-4, 3.0e-2 and 0.11 (its
    first peaks were as good: the departure comes later in the record)."""
    return LIFT_TYPICAL * np.sqrt(np.asarray(k, dtype=float) / np.asarray(m, dtype=float)) / 10.0


@law
def spool_acceleration(dp, x, v, face_sigma, preload, k, c, kf_width, k_c, c_c, x_max, inv_m):
    """x'' of a spool (or poppet) of lift ``x`` and rate ``v`` under the drop ``dp`` across its
    valve: eq. (9) of the module docstring, with ``face_sigma`` its face area signed by the
    direction it opens for, ``kf_width`` the flow-force coefficient times the port width, ``k_c``
    and ``c_c`` the contact's stiffness and damping on seat and stop, ``inv_m`` one over its mass."""
    contact = k_c * (ramp(-x, LIFT_EPS) - ramp(x - x_max, LIFT_EPS))
    contact_damping = c_c * (step(-x, LIFT_EPS) + step(x - x_max, LIFT_EPS))
    force = (
        face_sigma * dp
        - preload
        - k * x
        - (c + contact_damping) * v
        - kf_width * ramp(x, LIFT_EPS) * np.abs(dp)
        + contact
    )
    return force * inv_m


@law
def static_lift(dp, face_sigma, preload, k, kf_width, k_c, x_max):
    """The lift of a quasi-static spool at the drop ``dp`` (the module docstring): eq. (9)'s rest
    point, negative below the cracking pressure (a closed spool, no open area), past ``x_max`` by
    the excess force over the stop's ``k_c``. The arguments are :func:`spool_acceleration`'s."""
    stiffness = k + kf_width * np.abs(dp)
    free = (face_sigma * dp - preload) / stiffness
    return free - ramp(free - x_max, LIFT_EPS) * (k_c / (stiffness + k_c))


@law
def open_area(x, width):
    """The open area of a port edge of ``width`` at lift ``x``, m^2: ``w*ramp(x)``."""
    return width * ramp(x, LIFT_EPS)


@law
def valve_flow(dp, root, dp_t, cda):
    """The turbulent flow through an effective area ``cda`` (Cd*A, m^2) at drop ``dp``, with
    ``root`` = sqrt(2/rho): :mod:`hisnet.physics.components.orifices`'s law."""
    return root * reg_root(dp, dp_t) * cda


def spool_power(x, v, dp, c, c_c, x_max, kf_width):
    """The power a spool (or poppet) of lift ``x`` and rate ``v`` under the drop ``dp`` loses to its
    damping and to its seat and stop contacts' damping (W, >= 0), and the power of its steady flow
    force (W, either sign): the two non-conservative terms of :func:`spool_acceleration`."""
    c_tot = c + c_c * (step(-x, LIFT_EPS) + step(x - x_max, LIFT_EPS))
    return c_tot * v**2, -kf_width * ramp(x, LIFT_EPS) * np.abs(dp) * v


@register("edge", "damper_valve")
class DamperValves(EdgeFamily):
    """Bleed orifice plus one-way spool valves for each flow direction."""

    params = PORTS + (
        positive("bleed_diameter", "length", "diameter of the always-open bleed hole", example="1.0 mm"),
        discharge_coefficient("bleed_discharge_coefficient", "discharge coefficient of the bleed"),
        TRANSITION_PRESSURE,
        Group("forward", "spool opening for flow from `from` to `to` (omit: bleed only)", DAMPER_SPOOL_PARAMS),
        Group("reverse", "spool opening for flow from `to` to `from` (omit: bleed only)", DAMPER_SPOOL_PARAMS),
    )

    def check(self, ctx) -> None:
        """A spool that cannot leave its seat at the largest reachable pressure drop, or that the
        steady flow force holds short of its stop there (``ctx.p_reach``, see
        :func:`hisnet.assembly.system.reachable_pressure`)."""
        dp = ctx.p_reach
        if dp is None:
            return
        for e in self.elements:
            for direction in ("forward", "reverse"):
                sp = e.values.get(direction)
                if sp is None:
                    continue
                key = f"{direction}.cracking_pressure"
                if sp["cracking_pressure"] >= dp:
                    ctx.report(
                        e,
                        key,
                        "warning",
                        f"the {direction} spool cannot open: its cracking pressure "
                        f"{sp['cracking_pressure'] / 1e6:.4g} MPa is above any pressure drop the circuit can "
                        f"reach ({dp / 1e6:.4g} MPa, see hisnet.assembly.system.reachable_pressure)",
                        expected=f"a cracking pressure below {dp / 1e6:.4g} MPa",
                        found=f"{sp['cracking_pressure'] / 1e6:.4g} MPa",
                        hint="check the unit (kPa or MPa?), or remove the spool to keep the bleed alone",
                    )
                    continue
                face = math.pi * sp["spool_diameter"] ** 2 / 4.0
                width = math.pi * sp["port_diameter"]
                # static lift at drop dp: A_s*dp = F_0 + k*x + K_f*w*x*dp
                lift = (face * (dp - sp["cracking_pressure"])) / (
                    sp["spring_stiffness"] + sp["flow_force_coefficient"] * width * dp
                )
                if lift < sp["max_lift"]:
                    ctx.report(
                        e,
                        f"{direction}.max_lift",
                        "warning",
                        f"the {direction} spool never opens fully: at the largest reachable pressure drop "
                        f"({dp / 1e6:.4g} MPa) spring and flow force hold it at {lift * 1e3:.3g} mm, short of its "
                        f"max_lift {sp['max_lift'] * 1e3:.3g} mm",
                        expected=f"a max_lift the spool can reach (below {lift * 1e3:.3g} mm)",
                        found=f"{sp['max_lift'] * 1e3:.3g} mm",
                        hint="a larger spool_diameter, a softer spring_stiffness or a smaller max_lift",
                    )

    def build(self, b) -> None:
        rho = b.rho_ref
        self.a = np.array([b.node(e["from"]) for e in self.elements], dtype=int)
        self.z = np.array([b.node(e["to"]) for e in self.elements], dtype=int)
        self.cols = b.add_flows(self.a, self.z, [f"edge.{n}.q" for n in self.names])
        self.root = math.sqrt(2.0 / rho)
        bleed = math.pi * self.array("bleed_diameter") ** 2 / 4.0
        self.bleed_cda = self.array("bleed_discharge_coefficient") * bleed
        self.dp_t = self.array("transition_pressure")
        spools, static = [], []
        for j, e in enumerate(self.elements):
            for direction, sigma in (("forward", 1.0), ("reverse", -1.0)):
                sp = e.values.get(direction)
                if sp is not None:
                    (static if sp.get("model") == "quasi_static" else spools).append((j, direction, sigma, sp))
        # the dynamic spools (eq. 9, with states): n_spools, valve, sigma and the arrays below
        self.n_spools = len(spools)
        self.valve = np.array([s[0] for s in spools], dtype=int)
        self.sigma = np.array([s[2] for s in spools])

        def col(key, of=spools):
            return np.array([s[3][key] for s in of], dtype=float)

        self.face = math.pi * col("spool_diameter") ** 2 / 4.0
        self.preload = col("cracking_pressure") * self.face
        self.k = col("spring_stiffness")
        self.m = col("spool_mass")
        self.c = col("damping")
        self.width = math.pi * col("port_diameter")
        self.x_max = col("max_lift")
        self.cd = col("discharge_coefficient")
        self.k_f = col("flow_force_coefficient")
        self.k_c = col("seat_stiffness")
        self.c_c = 2.0 * col("seat_damping_ratio") * np.sqrt(self.k_c * self.m)
        self._spool_a = self.a[self.valve]
        self._spool_z = self.z[self.valve]
        self._face_sigma = self.face * self.sigma
        self._kf_width = self.k_f * self.width
        self._inv_m = 1.0 / self.m
        # the quasi-static spools (no states, :func:`static_lift`): the same arrays, prefixed qs_
        self.n_static = len(static)
        self.qs_valve = np.array([s[0] for s in static], dtype=int)
        self.qs_sigma = np.array([s[2] for s in static])
        face = math.pi * col("spool_diameter", static) ** 2 / 4.0
        self.qs_face_sigma = face * self.qs_sigma
        self.qs_preload = col("cracking_pressure", static) * face
        self.qs_k = col("spring_stiffness", static)
        self.qs_width = math.pi * col("port_diameter", static)
        self.qs_kf_width = col("flow_force_coefficient", static) * self.qs_width
        self.qs_k_c = col("seat_stiffness", static)
        self.qs_x_max = col("max_lift", static)
        self.qs_cd = col("discharge_coefficient", static)
        self.qs_names = [f"valve.{self.names[s[0]]}.{s[1]}.lift" for s in static]
        base = [f"valve.{self.names[s[0]]}.{s[1]}.lift" for s in spools]
        self.x = b.add_states("lift", base, typical=LIFT_TYPICAL)
        self.v = b.add_states("lift_rate", [n + ".dot" for n in base], typical=rate_typical(self.k, self.m))
        # a spool moving by dx adds sigma*A_s*dx to the upstream-side volume (see module doc)
        for i in range(self.n_spools):
            j = self.valve[i]
            b.add_spool_geom(int(self.a[j]), self.x.start + i, self.sigma[i] * self.face[i])
            b.add_spool_geom(int(self.z[j]), self.x.start + i, -self.sigma[i] * self.face[i])

    def static_lifts(self, dp):
        """The lift of each quasi-static spool (m, :func:`static_lift`) at the valves' drops ``dp``
        (the last axis runs over the valves)."""
        return static_lift(
            dp[..., self.qs_valve],
            self.qs_face_sigma,
            self.qs_preload,
            self.qs_k,
            self.qs_kf_width,
            self.qs_k_c,
            self.qs_x_max,
        )

    # -- initial state --------------------------------------------------------------------------
    def rest_lift(self):
        """Lift of each spool at rest with no pressure drop: pressed into its seat by the preload."""
        return -self.preload / (self.k + self.k_c)

    def flows(self, w):
        dp = w.p_all[self.a] - w.p_all[self.z]
        cda = self.bleed_cda.copy()
        if self.n_spools:
            x = w.y[self.x]
            cda += np.bincount(self.valve, self.cd * open_area(x, self.width), minlength=len(self.a))
        if self.n_static:
            area = self.qs_cd * open_area(self.static_lifts(dp), self.qs_width)
            cda += np.bincount(self.qs_valve, area, minlength=len(self.a))
        return valve_flow(dp, self.root, self.dp_t, cda)

    def derivatives(self, w, dy):
        if not self.n_spools:
            return
        x = w.y[self.x]
        v = w.y[self.v]
        dp = w.p_all[self._spool_a] - w.p_all[self._spool_z]
        acc = spool_acceleration(
            dp,
            x,
            v,
            self._face_sigma,
            self.preload,
            self.k,
            self.c,
            self._kf_width,
            self.k_c,
            self.c_c,
            self.x_max,
            self._inv_m,
        )
        dy[self.x] = v
        dy[self.v] = acc

    def pattern(self, ycol):
        if not self.n_spools:
            return []
        xs = np.arange(self.x.start, self.x.stop)
        vs = np.arange(self.v.start, self.v.stop)
        a = ycol(self.a[self.valve])
        z = ycol(self.z[self.valve])
        return [(xs, vs), (vs, xs), (vs, vs), (vs, a), (vs, z)]

    def flow_dependencies(self, ycol):
        cols = np.arange(self.cols.start, self.cols.stop)
        deps = [(cols, ycol(self.a)), (cols, ycol(self.z))]
        if self.n_spools:
            deps.append((cols[self.valve], np.arange(self.x.start, self.x.stop)))
        return deps

    def spool_energy(self, x, v):
        """Kinetic, spring (incl. preload) and contact energy of every spool, J."""
        e = 0.5 * self.m * v**2 + self.preload * x + 0.5 * self.k * x**2
        pen_seat = np.maximum(-x, 0.0)
        pen_stop = np.maximum(x - self.x_max, 0.0)
        return e + 0.5 * self.k_c * (pen_seat**2 + pen_stop**2)
