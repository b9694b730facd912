"""Sharp-edged orifices: turbulent flow (the paper's eq. 8), regularised near zero pressure drop.

With ``dp = p_from - p_to`` the volume flow (positive from ``from`` to ``to``) is::

    Q = Cd * A0 * sqrt(2/rho) * reg_root(dp, dp_t)

where ``reg_root(x, d) = x/(x^2 + d^2)^(1/4)`` tends to ``sign(x)*sqrt(|x|)`` for ``|x| >> d``.
The paper writes eq. (8) as ``Q = cd*A0*sqrt(p1-p2)`` with ``sqrt(2/rho)`` absorbed into its
coefficient; here it is explicit, so ``Cd`` is the usual discharge coefficient (0.6-0.7).
The transition pressure ``dp_t`` stands for the laminar region at small drops: the flow is
15.9 % below the turbulent law at ``dp = dp_t``, 0.25 % at ``10*dp_t`` and 0.0025 % at
``100*dp_t`` (:mod:`hisnet.physics.smooth`). The conductance at zero drop is finite,
``Cd*A0*sqrt(2/rho)/sqrt(dp_t)``, so the Jacobian is too.
"""

from __future__ import annotations

import math

import numpy as np

from hisnet.input.params import Param, positive
from hisnet.physics.laws import law
from hisnet.physics.smooth import reg_root

from .base import TwoPortFamily, register

PORTS = (
    Param("from", "node", "node at the upstream port (positive flow leaves it)"),
    Param("to", "node", "node at the downstream port (positive flow enters it)"),
)


def orifice_flow(dp, cd_area, rho, dp_t):
    """Volume flow through an effective area ``cd_area`` = Cd*A0 (m^2) at drop ``dp`` (Pa)."""
    return cd_area * math.sqrt(2.0 / rho) * reg_root(dp, dp_t)


def discharge_coefficient(name: str, doc: str) -> Param:
    """A discharge coefficient: dimensionless, in (0, 1], 0.7 unless given."""
    return Param(name, "dimensionless", doc, default=0.7, low=0.0, high=1.0, low_open=True)


TRANSITION_PRESSURE = positive(
    "transition_pressure",
    "pressure",
    "pressure drop below which the flow turns smoothly laminar",
    default=5.0e3,
)


@law
def orifice(p_from, p_to, h_from, h_to, s, ds, par):
    """The orifice's flow (its :class:`~hisnet.physics.components.base.TwoPortFamily` law): ``par`` holds
    Cd*A0*sqrt(2/rho) and the transition pressure."""
    return par[0] * reg_root(p_from - p_to, par[1])


@register("edge", "orifice")
class Orifices(TwoPortFamily):
    """A fixed turbulent restriction."""

    params = PORTS + (
        positive("diameter", "length", "orifice diameter", example="1.5 mm"),
        discharge_coefficient("discharge_coefficient", "discharge coefficient Cd"),
        TRANSITION_PRESSURE,
    )
    law = staticmethod(orifice)

    def parameters(self, b):
        area = math.pi * self.array("diameter") ** 2 / 4.0
        gain = self.array("discharge_coefficient") * area * math.sqrt(2.0 / b.rho_ref)
        return np.column_stack([gain, self.array("transition_pressure")])
