"""Vehicle mechanics: body and wheel degrees of freedom over any number of corners.

Coordinates follow ISO 8855: x forward, y left, z up; every coordinate is the displacement from
static equilibrium.

* ``body.bounce`` z (m, positive up), ``body.roll`` phi (rad, positive = right side down, a
  right-hand rotation about x), ``body.pitch`` theta (rad, positive = nose down, a right-hand
  rotation about y); pitch is a degree of freedom only when the body declares ``pitch_inertia``.
* ``wheel.<corner>.z`` (m, positive up) for every corner.

A corner at ``(x_j, y_j)`` from the body's centre of gravity moves the body point above it by
``z + y_j*phi - x_j*theta`` (small angles, as in the paper). The strut compression is
``s_j = z_wj - (z + y_j*phi - x_j*theta)`` (positive in bump), or ``s = S q`` over all degrees of
freedom ``q``. The strut force ``f_j = k_s*s_j + c_s*s_j' + F_h,j`` pushes the body up and the
wheel down; the tyre force ``k_t*(z_road - z_w) + c_t*(z_road' - z_w')`` pushes the wheel up. The
equations of motion are::

    M q'' = -S^T f + F_tyre + F_ext

which for two corners at ``y = +-b`` is the paper's eqs. (1)-(6) (its roll angle has the opposite
sign: the paper's theta lifts the right side).

Gravity and the static forces: in static equilibrium each corner carries its share of the weight
through the spring preload and the static rod force ``p_s*(A_p - A_a)`` of its cylinder, and the
tyre's static deflection carries the wheel. Since springs and tyres are linear, writing every
force relative to that state cancels gravity and all preloads exactly; only the hydraulic force's
departure from its static value, ``F_h - F_h(p_s)``, remains (:mod:`hisnet.physics.components.chambers`).
The preload the spring must carry is reported by ``Mechanics.spring_preload``.

End stops. A cylinder's piston travels ``top_fraction*stroke`` in bump and
``(1 - top_fraction)*stroke`` in rebound from its static position. Beyond them it meets an end stop,
a stiff damped contact acting on the strut compression ``s``::

    F_stop = k_e*(ramp(s - s_bump) - ramp(s_rebound - s)) + c_e*(step(s - s_bump) + step(s_rebound - s))*s'

(``ramp``/``step``: the C1 smooth ``max(x, 0)`` and its slope over ``STOP_EPS``, exact outside it;
``c_e = 2*zeta_e*sqrt(k_e*m_u)`` with the corner's unsprung mass). It adds to the strut force, so
it pushes body and wheel apart in bump and together in rebound, only while in contact. It stores
``k_e * integral of ramp`` and dissipates ``c_e*step*s'^2 >= 0``: the energy balance stays exact
and the contact is passive. A strut within its travel does not feel it at all.

The unilateral tyre (``tyre_contact: unilateral``). A tyre pushes the wheel up and never pulls it
down: with ``F_0`` its static load (:meth:`Mechanics.static_tyre_loads`), ``d = z_r - z_w`` and the
elastic load ``F_e = F_0 + k_t d``, its total force is ``ramp(F_e + c_t d' step(F_e))`` (the damper
acts only in contact, and the total never pulls), written relative to ``F_0`` like every force here
(:meth:`Mechanics.tyre_force`). ``ramp``/``step`` are :mod:`hisnet.physics.smooth`'s over ``k_t*TYRE_EPS``:
in contact (``F_e`` above 20 N on the paper's tyre) the force is exactly the bilateral one. A wheel
that lifts is reported as an event (:mod:`hisnet.run.events`). The clamp only ever removes force while
the damper pulls, so the contact stays passive.

Lateral acceleration (handling). With ``body.cg_height`` declared, a scenario's lateral acceleration
``a_y(t)`` (m/s^2, ISO 8855 y: positive to the left, a left-hand turn) loads the car as the roll-axis
model does (Gillespie, *Fundamentals of Vehicle Dynamics*, 1992, ch. 6 "suspension roll" and ch. 9
"suspended vehicle" rollover; Barton & Fieldhouse, *Automotive Chassis Engineering*, 2018, sec. 3,
eq. 3.18 and its worked load transfer; Milliken & Milliken, *Race Car Vehicle Dynamics*, 1995, ch. 18).
An axle is the set of corners at one ``x``; its track ``t_i`` is the mean ``y`` of its left corners
minus that of its right ones, its roll centre at ``roll_centre_height`` ``h_rc,i``. The body's weight
share ``w_i`` of axle ``i`` is that of :meth:`Mechanics.spring_preload` (the rigid body on its corners),
the roll axis at the centre of gravity is at ``h_ra = sum(w_i h_rc,i)`` (the line through the two
roll centres, for two axles) and ``h' = cg_height - h_ra``. Per unit ``a_y``:

* the body's roll degree of freedom takes the inertial moment about the roll axis, ``m_s h'``;
* each axle's wheels take the couple ``C_i = m_s w_i h_rc,i + sum_j m_u,j h_u,j`` (the lateral force
  at its roll centre and the unsprung masses' own inertia, reacted at the ground): an upward force
  ``C_i/(t_i n_left)`` on each left wheel and a downward ``C_i/(t_i n_right)`` on each right one, so
  they reach the tyres without passing the springs (the geometric and unsprung load transfer);
* the rolled body's weight adds the moment ``m_s g h' phi`` (state-dependent, in the right-hand
  side: a negative roll stiffness ``-m_s g h'``, :attr:`Mechanics.weight_roll_coefficient`).

The weight's moment acts in the runs that have a lateral acceleration (the roll-axis model:
:func:`hisnet.run.solve.handling_system` switches it on, through :attr:`Mechanics.roll_gravity`,
for :func:`hisnet.simulate` and for the static figures of :mod:`hisnet.analysis.handling`). Every other run,
mode and stiffness keeps the paper's model (its eqs. 1-6: the body turns about its centre of gravity
and no weight moment), so declaring a car's geometry changes none of them.

Positive ``a_y`` rolls the body to the right (``phi > 0``, the outer side down) and loads the right
tyres. At steady state the tyres' load moment is ``sum_i dF_i t_i = (m_s h + sum m_u h_u) a_y +
m_s g h' phi`` (the whole car's overturning moment, with the rolled body's shift of weight).
Without ``cg_height`` the body has no roll axis: no lateral input and no gravity moment (the paper's
model, eqs. 1-6).
"""

from __future__ import annotations

import numpy as np

from hisnet.input.params import Group, Param, nonnegative, positive
from hisnet.physics.laws import anywhere, law, where
from hisnet.physics.smooth import ramp, step

G = 9.80665  # standard gravity, m/s^2
# Smoothing band of the unilateral tyre's contact, in deflection: 0.1 mm, 20 N on a 200 kN/m tyre
# (0.5 % of the paper's static wheel load); the force is exact outside it (hisnet.physics.smooth.ramp)
TYRE_EPS = 1.0e-4

BODY_PARAMS = (
    positive("mass", "mass", "sprung mass", example="700 kg"),
    positive("roll_inertia", "inertia", "roll moment of inertia about the centre of gravity", example="250 kg*m^2"),
    Param(
        "pitch_inertia",
        "inertia",
        "pitch moment of inertia; omit for a roll-plane (half) car",
        default=None,
        low=0.0,
        low_open=True,
    ),
    Param(
        "cg_height",
        "length",
        "height of the sprung mass's centre of gravity above the ground; with it the body feels a scenario's "
        "lateral acceleration and the gravity moment of its roll (every corner then gives `roll_centre_height` "
        "and `unsprung_cg_height`)",
        default=None,
        low=0.0,
        low_open=True,
        example="0.55 m",
    ),
)

CORNER_PARAMS = (
    Param("x", "length", "longitudinal position from the centre of gravity (forward positive)", default=0.0),
    Param("y", "length", "lateral position from the centre of gravity (left positive)"),
    positive("unsprung_mass", "mass", "wheel-station mass", example="50 kg"),
    positive("tyre_stiffness", "stiffness", "tyre vertical stiffness", example="200 kN/m"),
    nonnegative("tyre_damping", "damping", "tyre vertical damping", default=0.0),
    nonnegative("spring_stiffness", "stiffness", "suspension spring stiffness", example="20 kN/m"),
    nonnegative("strut_damping", "damping", "strut (viscous) damping", default=0.0),
    Param(
        "tyre_contact",
        "choice",
        "`bilateral`: the tyre force is linear, it can pull the wheel down; `unilateral`: the tyre pushes and never "
        "pulls, the wheel lifts off when its load reaches zero (smoothed over `TYRE_EPS`)",
        default="bilateral",
        choices=("bilateral", "unilateral"),
    ),
    Param(
        "roll_centre_height",
        "length",
        "height above the ground of the roll centre of this corner's axle (the corners at one x share it); "
        "read with `body.cg_height`",
        default=None,
        example="0.1 m",
    ),
    Param(
        "unsprung_cg_height",
        "length",
        "height above the ground of the wheel station's centre of gravity (about the wheel centre); "
        "read with `body.cg_height`",
        default=None,
        low=0.0,
        example="0.3 m",
    ),
)

VEHICLE_PARAMS = (Group("body", "the sprung body", BODY_PARAMS, optional=False),)

CYLINDER_PARAMS = (
    Param("corner", "str", "corner (under `vehicle.corners`) whose strut this cylinder is"),
    positive("bore", "length", "bore diameter", example="30 mm"),
    positive("rod_diameter", "length", "piston-rod diameter", example="15 mm"),
    positive("stroke", "length", "total stroke", example="200 mm"),
    nonnegative(
        "dead_volume_top", "volume", "top-chamber volume at the end of its stroke", default=0.0, example="10 ml"
    ),
    nonnegative(
        "dead_volume_bottom", "volume", "bottom-chamber volume at the end of its stroke", default=0.0, example="10 ml"
    ),
    Param(
        "top_fraction",
        "dimensionless",
        "fraction of the stroke in the top chamber at static equilibrium",
        default=0.5,
        low=0.0,
        high=1.0,
    ),
    # 100 MN/m: a 100 kN blow compresses the stop by 1 mm, far less than the dead volumes allow
    positive(
        "end_stop_stiffness",
        "stiffness",
        "contact stiffness of the piston on its end stops (strut compression beyond top_fraction*stroke in bump, "
        "(1 - top_fraction)*stroke in rebound)",
        default=1.0e8,
    ),
    # 0.5: a coefficient of restitution of about 0.16, a hard elastomer-faced stop
    Param(
        "end_stop_damping_ratio",
        "dimensionless",
        "damping ratio of the end-stop contact, with the corner's unsprung mass",
        default=0.5,
        low=0.0,
    ),
)


def check_cylinder(v: dict) -> list[dict]:
    """Physical consistency of one cylinder's SI values ``v``: a list of problems, each a dict of
    ``key``, ``severity`` ("error" or "warning"), ``message``, ``expected``, ``found``, ``hint``."""
    out: list[dict] = []
    bore, rod = v.get("bore"), v.get("rod_diameter")
    if bore is not None and rod is not None and rod >= bore:
        out.append(
            dict(
                key="rod_diameter",
                severity="error",
                message=f"the rod ({rod * 1e3:g} mm) is at least as wide as the bore ({bore * 1e3:g} mm): "
                "the bottom chamber would have no annulus",
                expected=f"a rod diameter below the bore, {bore * 1e3:g} mm",
                found=f"{rod * 1e3:g} mm",
                hint=f"a rod of about half the bore is usual, e.g. `rod_diameter: {bore * 500:g} mm`",
            )
        )
    f, stroke = v.get("top_fraction"), v.get("stroke")
    if f is not None and stroke is not None and (f <= 0.0 or f >= 1.0):
        side = "top" if f <= 0.0 else "bottom"
        out.append(
            dict(
                key="top_fraction",
                severity="error",
                message=f"the piston would rest on its {'bump' if f <= 0 else 'rebound'} stop at static equilibrium "
                f"(no stroke left in the {side} chamber)",
                expected="a fraction strictly between 0 and 1",
                found=f"{f:g}",
                hint="place the piston inside its stroke, e.g. `top_fraction: 0.5`",
            )
        )
    for side, stop in (("top", "bump"), ("bottom", "rebound")):
        key = f"dead_volume_{side}"
        if v.get(key) == 0.0:
            out.append(
                dict(
                    key=key,
                    severity="warning",
                    message=f"the {side} chamber holds no oil at its {stop} stop: its volume, and so its pressure, "
                    "become singular there",
                    expected="the clearance and porting volume left at the end of the stroke (> 0)",
                    found="0 (the default)",
                    hint=f"give the end-of-stroke volume, e.g. `{key}: 10 ml`",
                )
            )
    return out


def axles(corners: dict[str, dict]) -> list[list[str]]:
    """Corner names grouped by axle (the same ``x`` within a micrometre), front first."""
    groups: dict[float, list[str]] = {}
    for name, c in corners.items():
        x = float(c.get("x") or 0.0)
        key = next((k for k in groups if abs(k - x) < 1e-6), x)
        groups.setdefault(key, []).append(name)
    return [groups[k] for k in sorted(groups, reverse=True)]


def check_geometry(body: dict, corners: dict[str, dict]) -> list[dict]:
    """Problems of the lateral-load geometry (SI values): a list of dicts with ``corner`` (None for
    the body), ``key``, ``severity``, ``message``, ``expected``, ``found``, ``hint``. Empty without
    ``body.cg_height``."""
    out: list[dict] = []
    h = body.get("cg_height")
    if h is None or any(not isinstance(c.get("y"), float | int) for c in corners.values()):
        return out  # no geometry asked for, or the corners' own errors come first
    for name, c in corners.items():
        for key, ex in (("roll_centre_height", "0.1 m"), ("unsprung_cg_height", "0.3 m")):
            if c.get(key) is None:
                out.append(
                    dict(
                        corner=name,
                        key=key,
                        severity="error",
                        message=f"missing {key}: the body declares cg_height, so lateral loads need it",
                        expected=f"`{key}: {ex}`",
                        found="no such key",
                        hint=f"add `{key}: {ex}`, or remove vehicle.body.cg_height",
                    )
                )
    if out:
        return out
    for axle in axles(corners):
        ys = [corners[n]["y"] for n in axle]
        if not (any(y > 0 for y in ys) and any(y < 0 for y in ys)):
            out.append(
                dict(
                    corner=axle[0],
                    key="y",
                    severity="error",
                    message=f"the axle of {', '.join(axle)} has no {'right' if min(ys) >= 0 else 'left'} corner: "
                    "lateral load transfer needs a track",
                    expected="corners at y > 0 and y < 0 at this x",
                    found=", ".join(f"{n} at y = {corners[n]['y']:g} m" for n in axle),
                    hint="give the axle a corner on each side",
                )
            )
        rc = [corners[n]["roll_centre_height"] for n in axle]
        if max(rc) - min(rc) > 1e-9:
            out.append(
                dict(
                    corner=axle[-1],
                    key="roll_centre_height",
                    severity="error",
                    message=f"the corners of one axle ({', '.join(axle)}) give different roll-centre heights",
                    expected="one roll_centre_height per axle",
                    found=", ".join(f"{n}: {corners[n]['roll_centre_height']:g} m" for n in axle),
                    hint=f"write `roll_centre_height: {rc[0]:g} m` at every corner of this axle",
                )
            )
        elif rc[0] >= h:
            out.append(
                dict(
                    corner=axle[0],
                    key="roll_centre_height",
                    severity="warning",
                    message=f"the roll centre ({rc[0]:g} m) is not below the centre of gravity ({h:g} m): "
                    "the body would lean into the turn",
                    expected=f"a roll centre below cg_height {h:g} m",
                    found=f"{rc[0]:g} m",
                    hint="roll centres of road cars lie between the ground and about 0.3 m",
                )
            )
    return out


#: width of the smoothing of the end stops' contact, m (hisnet.physics.smooth.ramp: exact outside it)
STOP_EPS = 1.0e-5


@law
def end_stop_force(s, sd, s_bump, s_rebound, k_stop, c_stop):
    """The force of a cylinder's end stops on its strut (N, adds to the strut force) at strut
    compression ``s`` and rate ``sd``: a stiff spring with damping beyond the bump travel
    ``s_bump`` and the rebound travel ``s_rebound`` (< 0), nothing between (the module docstring)."""
    pb = s - s_bump
    pr = s_rebound - s
    f = k_stop * (ramp(pb, STOP_EPS) - ramp(pr, STOP_EPS))
    return f + c_stop * (step(pb, STOP_EPS) + step(pr, STOP_EPS)) * sd


@law
def tyre_force(d, d_rate, k_t, c_t, static, unilateral):
    """A tyre's force on its wheel relative to its static load (N, up), for its deflection
    ``d = z_r - z_w`` (m) and rate (m/s) from static: ``k_t d + c_t d'``, or where ``unilateral``
    ``ramp(F_e + c_t d' step(F_e)) - F_0`` with ``F_e = F_0 + k_t d`` (the module docstring)."""
    f = k_t * d + c_t * d_rate
    lifts = unilateral > 0.0
    if anywhere(lifts):
        eps = k_t * TYRE_EPS
        el = static + k_t * d
        f = where(lifts, ramp(el + c_t * d_rate * step(el, eps), eps) - static, f)
    return f


class Mechanics:
    """Mass, stiffness and damping of body and wheels, and the strut kinematics ``s = S q``."""

    def __init__(self, body: dict, corners: dict[str, dict]):
        self.corner_names = list(corners)
        self.has_pitch = body.get("pitch_inertia") is not None
        body_dofs = ["body.bounce", "body.roll"] + (["body.pitch"] if self.has_pitch else [])
        self.dof_names = body_dofs + [f"wheel.{c}.z" for c in self.corner_names]
        nb, nc = len(body_dofs), len(self.corner_names)
        self.n_body, self.n = nb, nb + nc
        masses = [body["mass"], body["roll_inertia"]] + ([body["pitch_inertia"]] if self.has_pitch else [])
        masses += [corners[c]["unsprung_mass"] for c in self.corner_names]
        self.mass = np.array(masses, dtype=float)

        def arr(key):
            return np.array([corners[c][key] for c in self.corner_names], dtype=float)

        self.x, self.y = arr("x"), arr("y")
        self.unilateral = np.array([corners[c].get("tyre_contact") == "unilateral" for c in self.corner_names])
        self.k_s, self.c_s = arr("spring_stiffness"), arr("strut_damping")
        self.k_t, self.c_t = arr("tyre_stiffness"), arr("tyre_damping")
        S = np.zeros((nc, self.n))
        S[:, 0] = -1.0
        S[:, 1] = -self.y
        if self.has_pitch:
            S[:, 2] = self.x
        S[np.arange(nc), nb + np.arange(nc)] = 1.0
        self.S = S
        self.wheel = nb + np.arange(nc)  # DOF index of each corner's wheel
        self.body_mass = body["mass"]
        self.pitch_index = 2 if self.has_pitch else None
        self.tyre_static = self.static_tyre_loads()
        self._lateral_geometry(body, corners)

    def _lateral_geometry(self, body: dict, corners: dict[str, dict]) -> None:
        """``cg_height``, ``roll_axis_height``, ``roll_arm`` (h'), ``axle_names``, ``tracks``, the load
        vector per unit lateral acceleration ``lateral_load`` and ``weight_roll_coefficient`` ``m_s g h'``
        (module text); the last two are zero without ``body.cg_height``. ``roll_gravity``, the weight
        moment's coefficient the right-hand side applies, is 0 here (the paper's model) and
        ``weight_roll_coefficient`` in a handling run."""
        self.cg_height = body.get("cg_height")
        self.lateral_load = np.zeros(self.n)
        self.roll_gravity = 0.0
        self.weight_roll_coefficient = 0.0
        self.axle_names = axles(corners)
        self.tracks = np.zeros(len(self.axle_names))
        self.roll_axis_height = self.roll_arm = None
        self.unsprung_heights = np.array([corners[c].get("unsprung_cg_height") or 0.0 for c in self.corner_names])
        if self.cg_height is None or check_geometry(body, corners):
            return
        idx = {c: i for i, c in enumerate(self.corner_names)}
        share = self.static_corner_loads() / (self.body_mass * G)
        m_s, h_ra = self.body_mass, 0.0
        for a, axle in enumerate(self.axle_names):
            j = np.array([idx[c] for c in axle])
            left, right = j[self.y[j] > 0], j[self.y[j] < 0]
            t = self.tracks[a] = self.y[left].mean() - self.y[right].mean()
            w = share[j].sum()
            h_rc = corners[axle[0]]["roll_centre_height"]
            h_ra += w * h_rc
            couple = m_s * w * h_rc + sum(corners[c]["unsprung_mass"] * corners[c]["unsprung_cg_height"] for c in axle)
            self.lateral_load[self.wheel[left]] += couple / (t * len(left))
            self.lateral_load[self.wheel[right]] -= couple / (t * len(right))
        self.roll_axis_height = h_ra
        self.roll_arm = self.cg_height - h_ra
        self.lateral_load[1] = m_s * self.roll_arm
        self.weight_roll_coefficient = m_s * G * self.roll_arm

    def static_tyre_loads(self, g: float | None = None) -> np.ndarray:
        """Static load of each tyre (N): its corner's share of the body's weight plus the wheel's."""
        return self.static_corner_loads(g) + self.mass[self.wheel] * (G if g is None else g)

    def tyre_force(self, d, d_rate):
        """Each tyre's force on its wheel relative to its static load (N, up), for its deflection
        ``d = z_r - z_w`` (m) and rate (m/s) from static (corners on the last axis): ``k_t d + c_t d'``,
        or for a unilateral tyre ``ramp(F_e + c_t d' step(F_e)) - F_0`` (module text)."""
        return tyre_force(d, d_rate, self.k_t, self.c_t, self.tyre_static, self.unilateral)

    def static_corner_loads(self, g: float | None = None) -> np.ndarray:
        """Each corner's share of the body's weight (N): the rigid body's static equilibrium on its
        corner supports (least-norm share when more than three corners)."""
        nb = self.n_body
        A = -self.S[:, :nb].T  # generalised body force of a unit upward corner force
        load = np.zeros(nb)
        load[0] = self.body_mass * (G if g is None else g)
        return np.linalg.lstsq(A, load, rcond=None)[0]

    # -- linear matrices (the paper's eq. 5, generalised) --------------------------------------
    def stiffness_matrix(self) -> np.ndarray:
        K = self.S.T @ np.diag(self.k_s) @ self.S
        K[self.wheel, self.wheel] += self.k_t
        K[1, 1] -= self.roll_gravity  # the rolled body's weight moment (zero but in a handling run)
        return K

    def damping_matrix(self) -> np.ndarray:
        C = self.S.T @ np.diag(self.c_s) @ self.S
        C[self.wheel, self.wheel] += self.c_t
        return C

    def mass_matrix(self) -> np.ndarray:
        return np.diag(self.mass)

    def spring_preload(self, rod_force: np.ndarray, g: float = 9.80665) -> np.ndarray:
        """Static spring force each corner needs, given the static rod force of its cylinder, N.

        The body's weight is shared by the corners as the static equilibrium of a rigid body on
        the corner supports (least-norm share when more than three corners).
        """
        return self.static_corner_loads(g) - rod_force

    def warp_pattern(self) -> np.ndarray | None:
        """The diagonal wheel pattern of a four-corner car with pitch: +1 at front-left and
        rear-right, -1 at the other two (the sign of x*y); None for any other layout. The warp
        coordinate ``w = sum(s_i z_i)/4`` moves each wheel by ``s_i w``."""
        if len(self.corner_names) != 4 or not self.has_pitch:
            return None
        s = np.sign(self.x) * np.sign(self.y)
        return s if np.all(s != 0) and s.sum() == 0 else None

    def mode_inertias(self) -> dict[str, float]:
        """Inertia of each mode coordinate the model has: body mass (bounce), roll and pitch
        inertia, and for warp the generalised mass of the wheel pattern, ``sum(m_u)``."""
        out = {"bounce": float(self.mass[0]), "roll": float(self.mass[1])}
        if self.has_pitch:
            out["pitch"] = float(self.mass[2])
        if self.warp_pattern() is not None:
            out["warp"] = float(self.mass[self.wheel].sum())
        return out

    # -- energy --------------------------------------------------------------------------------
    def energy(self, q, v, road=None):
        """Kinetic energy, spring and tyre energy (relative to static equilibrium), J."""
        kinetic = 0.5 * (v**2 * self.mass).sum(axis=-1)
        s = q @ self.S.T
        springs = 0.5 * (self.k_s * s**2).sum(axis=-1)
        springs = springs - 0.5 * self.roll_gravity * q[..., 1] ** 2  # the rolled body's weight (lowered)
        zt = q[..., self.wheel] - (0.0 if road is None else road)
        stored = 0.5 * self.k_t * zt**2
        if self.unilateral.any():  # the unilateral tyre's elastic energy, relative to static (module text)
            from hisnet.physics.smooth import ramp_integral

            d0 = self.tyre_static / self.k_t
            uni = self.k_t * (ramp_integral(d0 - zt, TYRE_EPS) - ramp_integral(d0, TYRE_EPS)) + self.tyre_static * zt
            stored = np.where(self.unilateral, uni, stored)
        tyres = stored.sum(axis=-1)
        return kinetic, springs, tyres
