"""Check valves: a one-way poppet on a preloaded spring, with an optional leak.

A check valve passes oil from ``from`` to ``to`` once the pressure drop ``dp = p_from - p_to``
exceeds its cracking pressure, and (but for its leak) none the other way: refill circuits and the
one-way paths of damper valves. Its poppet is a damper-valve spool that opens forward
(:mod:`hisnet.physics.components.valves`, eq. 9 of the paper), of lift ``x`` (0 on its seat)::

    m x'' = A_s*dp - (F_0 + k*x) - c*x' - K_f*w*ramp(x)*|dp| + F_c      F_0 = p_crack*A_s
    Q     = sqrt(2/rho) * reg_root(dp, dp_t) * (Cd_l*A_l + Cd*w*ramp(x))

with ``A_s`` the face the pressure acts on, ``w = pi*d_port`` the port edge, ``F_c`` the seat and
stop contacts and ``A_l`` the leak (none unless ``leakage_diameter`` is given). As the spool's,
the poppet's motion displaces ``A_s*dx`` of oil between the two ports, so mass and energy stay
exact.

**The steady characteristic.** At rest (``x' = 0``) between seat and stop the force balance gives
the lift in closed form, ``x(dp) = (A_s*dp - F_0) / (k + K_f*w*dp)`` (``dp`` above the cracking
pressure), so ``Q(dp)`` follows: the leak alone below the cracking pressure, the opening poppet
above it, the port's full area ``w*x_max`` beyond the drop that lifts it to its stop (pressed
further by ``1/k_c`` of the excess force). ``tests/unit/test_check_valve.py`` holds the simulated
valve to this characteristic, written there.

The family is a :class:`~hisnet.physics.components.base.TwoPortFamily`: its law, :func:`check_valve`, is
its only statement of the physics, and the numpy model, the compiled kernel and the Jacobian's
pattern all come from it.
"""

from __future__ import annotations

import math

import numpy as np

from hisnet.input.params import nonnegative
from hisnet.physics.laws import law
from hisnet.physics.smooth import ramp_integral

from .base import TwoPortFamily, register
from .orifices import PORTS, TRANSITION_PRESSURE, discharge_coefficient
from .valves import LIFT_EPS, SPOOL_PARAMS, open_area, spool_acceleration, spool_power, valve_flow

# the entries of the law's parameter row
(
    ROOT,  # sqrt(2/rho_ref)
    DP_T,  # transition pressure, Pa
    LEAK,  # Cd_l*A_l, m^2
    CD,  # discharge coefficient of the open port
    WIDTH,  # port edge w = pi*d_port, m
    FACE,  # A_s, m^2
    PRELOAD,  # F_0, N
    K,  # spring stiffness, N/m
    C,  # viscous damping, N*s/m
    KF_WIDTH,  # K_f*w, m
    K_C,  # contact stiffness, N/m
    C_C,  # contact damping, N*s/m
    X_MAX,  # lift at the stop, m
    INV_M,  # 1/m, 1/kg
    N_PAR,
) = range(15)


@law
def check_valve(p_from, p_to, h_from, h_to, s, ds, par):
    """The check valve's flow and its poppet's rates (the module docstring): ``s`` = (lift,
    lift rate), ``par`` the row of :class:`CheckValves.parameters`."""
    dp = p_from - p_to
    x = s[0]
    v = s[1]
    ds[0] = v
    ds[1] = spool_acceleration(
        dp, x, v, par[FACE], par[PRELOAD], par[K], par[C], par[KF_WIDTH], par[K_C], par[C_C], par[X_MAX], par[INV_M]
    )
    return valve_flow(dp, par[ROOT], par[DP_T], par[LEAK] + par[CD] * open_area(x, par[WIDTH]))


@register("edge", "check_valve")
class CheckValves(TwoPortFamily):
    """A one-way valve: a poppet on a preloaded spring opening for flow from `from` to `to`."""

    params = (
        PORTS
        + SPOOL_PARAMS
        + (
            nonnegative(
                "leakage_diameter",
                "length",
                "diameter of an always-open leak past the seat (0: none)",
                default=0.0,
                example="0.2 mm",
            ),
            discharge_coefficient("leakage_discharge_coefficient", "discharge coefficient of the leak"),
            TRANSITION_PRESSURE,
        )
    )
    element_states = (("lift", "lift", 1e-3), ("lift.dot", "lift_rate", 1e-1))
    law = staticmethod(check_valve)

    def check(self, ctx) -> None:
        """A poppet that cannot leave its seat at the largest reachable pressure drop."""
        dp = ctx.p_reach
        if dp is None:
            return
        for e in self.elements:
            if e["cracking_pressure"] >= dp:
                ctx.report(
                    e,
                    "cracking_pressure",
                    "warning",
                    f"the check valve cannot open: its cracking pressure {e['cracking_pressure'] / 1e6:.4g} MPa is "
                    f"above any pressure drop the circuit can reach ({dp / 1e6:.4g} MPa, see "
                    "hisnet.assembly.system.reachable_pressure)",
                    expected=f"a cracking pressure below {dp / 1e6:.4g} MPa",
                    found=f"{e['cracking_pressure'] / 1e6:.4g} MPa",
                    hint="check the unit (kPa or MPa?)",
                )

    def parameters(self, b):
        par = np.zeros((len(self), N_PAR))
        face = math.pi * self.array("spool_diameter") ** 2 / 4.0
        width = math.pi * self.array("port_diameter")
        mass = self.array("spool_mass")
        k_c = self.array("seat_stiffness")
        par[:, ROOT] = math.sqrt(2.0 / b.rho_ref)
        par[:, DP_T] = self.array("transition_pressure")
        par[:, LEAK] = self.array("leakage_discharge_coefficient") * math.pi * self.array("leakage_diameter") ** 2 / 4
        par[:, CD] = self.array("discharge_coefficient")
        par[:, WIDTH] = width
        par[:, FACE] = face
        par[:, PRELOAD] = self.array("cracking_pressure") * face
        par[:, K] = self.array("spring_stiffness")
        par[:, C] = self.array("damping")
        par[:, KF_WIDTH] = self.array("flow_force_coefficient") * width
        par[:, K_C] = k_c
        par[:, C_C] = 2.0 * self.array("seat_damping_ratio") * np.sqrt(k_c * mass)
        par[:, X_MAX] = self.array("max_lift")
        par[:, INV_M] = 1.0 / mass
        return par

    def couple(self, b) -> None:
        """The poppet displaces ``A_s*dx`` of oil from the ``to`` side to the ``from`` side."""
        for i in range(len(self)):
            x = self.states.start + i * self.n_element_states
            b.add_spool_geom(int(self.a[i]), x, self.par[i, FACE])
            b.add_spool_geom(int(self.z[i]), x, -self.par[i, FACE])

    def rest_states(self):
        """On its seat, pressed in by the preload; at rest."""
        out = np.zeros((len(self), self.n_element_states))
        out[:, 0] = -self.par[:, PRELOAD] / (self.par[:, K] + self.par[:, K_C])
        return out

    def stored_energy(self, s):
        """Kinetic, spring (with its preload) and contact energy of each poppet, J."""
        P = self.par
        x, v = s[..., 0], s[..., 1]
        contact = ramp_integral(-x, LIFT_EPS) + ramp_integral(x - P[:, X_MAX], LIFT_EPS)
        return 0.5 * v**2 / P[:, INV_M] + P[:, PRELOAD] * x + 0.5 * P[:, K] * x**2 + P[:, K_C] * contact

    def dissipation(self, s, dp):
        """Each poppet's damping loss (W, >= 0) and the power of its steady flow force (W)."""
        P = self.par
        return spool_power(s[:, 0], s[:, 1], dp, P[:, C], P[:, C_C], P[:, X_MAX], P[:, KF_WIDTH])
