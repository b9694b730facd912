"""Gas-charged accumulators (adiabatic, the paper's eqs. 14-15), with a bounded gas volume.

The gas obeys ``p*V_g**gamma = p0*V0**gamma`` (eq. 14), so ``V_g(p) = V0*(p0/p)**(1/gamma)`` and
its small-signal stiffness is ``-dp/dV_g = gamma*p/V_g``. Eq. (15) is the same law written as a
pressure rate; here the rate follows from the node's fluid mass (:mod:`hisnet.assembly.system`), whose
oil volume is::

    V_oil(p) = V_res + V0 - V_g(p)

``V_res`` is the oil that stays in the port and shell when the accumulator is empty. The gas can
never occupy more than its precharge volume ``V0``: below the precharge pressure the bladder lies
against the shell, ``V_g = V0`` and the node is a rigid oil volume ``V_res``; the transition is a C1
blend of ``(p0/p)**(1/gamma)`` into 1 over a band of relative width ``empty_band`` (exact outside
it). A full accumulator needs no bound: as the gas is compressed its pressure rises without limit.

The gas stores the energy ``integral of -p dV_g``; above the band this is ``p*V_g/(gamma-1)`` up to
a constant.
"""

from __future__ import annotations

import numpy as np

from hisnet.input.params import Param, nonnegative, positive
from hisnet.physics.laws import law

from .base import NodeFamily, register

#: 16-point Gauss-Legendre nodes and weights on [-1, 1], for the gas work inside the empty band
_GAUSS_16 = np.polynomial.legendre.leggauss(16)


@law
def gas_volume(p, p0, v0, gamma, inv_gamma, eps):
    """The gas volume V_g and dV_g/dp of an accumulator of precharge ``p0``, ``v0`` and index
    ``gamma`` at oil pressure ``p`` (the module docstring): the adiabatic law, blended C1 into the
    full shell over the band ``eps`` below the precharge."""
    pg = np.maximum(p, 1.0)
    r = (p0 / pg) ** inv_gamma
    dr = -r / (gamma * pg)
    # C1 blend of r into 1 over [1-eps, 1+eps]: r - d^2/(4 eps), capped at 1 above the band
    d = np.minimum(np.maximum(r - (1.0 - eps), 0.0), 2.0 * eps)
    f = np.minimum(r - d * d / (4.0 * eps), 1.0)
    df = (1.0 - d / (2.0 * eps)) * dr  # d = 2 eps above the band: zero slope
    return v0 * f, v0 * df


@register("node", "accumulator")
class Accumulators(NodeFamily):
    """Adiabatic gas accumulator node."""

    params = (
        positive("precharge_pressure", "pressure", "absolute gas pressure of the empty accumulator", example="0.5 MPa"),
        positive(
            "precharge_volume",
            "volume",
            "gas volume at the precharge pressure (the shell's gas capacity)",
            example="200 ml",
        ),
        Param(
            "gamma",
            "dimensionless",
            "ratio of specific heats of the gas (adiabatic exponent)",
            default=1.4,
            low=1.0,
            high=1.67,
        ),
        nonnegative(
            "oil_volume",
            "volume",
            "oil left in the port and shell when the accumulator is empty",
            default=1.0e-6,
            example="1 ml",
        ),
        Param(
            "empty_band",
            "dimensionless",
            "relative width of the smooth transition to an empty accumulator",
            default=0.02,
            low=1e-4,
            high=0.5,
        ),
        # 0.1: the gas then stands at 25x its precharge (gamma 1.4), beyond the 4:1 to 10:1 pressure
        # ratios accumulators are built for; only a warning depends on it
        Param(
            "full_gas_fraction",
            "dimensionless",
            "gas volume, as a fraction of `precharge_volume`, below which a run reports the accumulator full",
            default=0.1,
            low=0.0,
            high=1.0,
            low_open=True,
        ),
    )

    def check(self, ctx) -> None:
        ps = ctx.p_static
        for e in self.elements:
            p0 = e["precharge_pressure"]
            if p0 >= ps:
                ctx.report(
                    e,
                    "precharge_pressure",
                    "warning",
                    f"precharge {p0 / 1e6:.3g} MPa is not below the static pressure {ps / 1e6:.3g} MPa: the "
                    "accumulator holds no oil at rest and gives no compliance until the pressure rises above "
                    "its precharge",
                    expected=f"a precharge below initial.pressure ({ps / 1e6:.3g} MPa; 0.3 to 0.9 of it is usual)",
                    found=f"{p0 / 1e6:.3g} MPa",
                    hint=f"lower `precharge_pressure`, e.g. to {0.5 * ps / 1e6:.2g} MPa, or raise initial.pressure",
                )
            elif (p0 / ps) ** (1.0 / e["gamma"]) <= e["full_gas_fraction"]:
                frac = (p0 / ps) ** (1.0 / e["gamma"])
                ctx.report(
                    e,
                    "precharge_pressure",
                    "warning",
                    f"the accumulator is full at rest: at the static pressure {ps / 1e6:.3g} MPa its gas fills "
                    f"only {100 * frac:.3g} % of the shell (full below {100 * e['full_gas_fraction']:.3g} %)",
                    expected=f"a gas fraction at rest above {e['full_gas_fraction']:.3g}",
                    found=f"{frac:.3g}",
                    hint=f"raise `precharge_pressure` towards {0.5 * ps / 1e6:.2g} MPa",
                )

    def build(self, b) -> None:
        self.index = np.array([b.node(e.name) for e in self.elements], dtype=int)
        self.p0 = self.array("precharge_pressure")
        self.V0 = self.array("precharge_volume")
        self.gamma = self.array("gamma")
        self.eps = self.array("empty_band")
        for e in self.elements:
            b.add_rigid(b.node(e.name), e["oil_volume"] + e["precharge_volume"])
        b.add_volume_term(self)

    def gas_volume(self, p):
        """Gas volume V_g(p) and dV_g/dp for the pressures ``p`` of this family's nodes."""
        return gas_volume(p, self.p0, self.V0, self.gamma, 1.0 / self.gamma, self.eps)

    def volume_terms(self, p):
        """Extra (oil) volume and its pressure derivative: -V_g(p), -dV_g/dp."""
        vg, dvg = self.gas_volume(p)
        return -vg, -dvg

    def gas_energy(self, p, p_ref):
        """Energy stored in the gas relative to ``p_ref``: integral of p*(-dV_g/dp) dp, J."""
        return self._gas_work(p) - self._gas_work(p_ref)

    def _gas_work(self, p):
        """integral of p*(-dV_g/dp) dp from the band's upper edge p_hi to p: closed form above the
        band, Gauss-Legendre inside it (the integrand is smooth there), constant below it."""
        p = np.asarray(p, dtype=float)
        g = self.gamma
        p_hi = self.p0 * (1.0 - self.eps) ** (-g)
        p_lo = self.p0 * (1.0 + self.eps) ** (-g)
        pc = np.maximum(p, p_hi)
        vc, _ = self.gas_volume(pc)
        v_hi, _ = self.gas_volume(p_hi)
        iso = g == 1.0
        gm1 = np.where(iso, 1.0, g - 1.0)
        above = np.where(iso, self.p0 * self.V0 * np.log(pc / p_hi), (pc * vc - p_hi * v_hi) / gm1)
        a = np.clip(p, p_lo, p_hi)
        x, wq = _GAUSS_16
        half = 0.5 * (p_hi - a)
        mid = 0.5 * (p_hi + a)
        pi = mid + half * x.reshape((-1,) + (1,) * np.ndim(mid))  # the 16 nodes along a first axis
        _, dvg = self.gas_volume(pi)
        band = np.tensordot(wq, pi * (-dvg), axes=1)
        return above - band * half
