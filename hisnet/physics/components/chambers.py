"""Cylinder chambers: the nonlinear coupling of strut stroke and fluid volume.

A double-acting cylinder sits between body (cylinder barrel, above) and wheel (rod, below). Its
``top`` chamber is the cap side, of full bore area ``A_p = pi*bore^2/4``; its ``bottom`` chamber
is the rod side, of annulus area ``A_a = A_p - pi*rod^2/4``. With the strut compression ``s``
(wheel relative to body, positive in bump) the chamber volumes are::

    V_top(s)    = V_dead_top    + A_p * (f*L - s)
    V_bottom(s) = V_dead_bottom + A_a * ((1-f)*L + s)

where ``L`` is the stroke and ``f`` the fraction of it lying in the top chamber at static
equilibrium. The pressure rate follows from the fluid mass ``m = rho(p) V`` (see
:mod:`hisnet.assembly.system`), so a shrinking chamber raises its pressure by ``beta(p)/V`` times the
volume it loses: the paper's eq. (7) with its nonlinear volume coupling, because ``V`` in the
denominator varies with ``s``.

The same areas give the force the strut applies (upward on the body, downward on the wheel)::

    F_h = A_p*(p_top - p_s) - A_a*(p_bottom - p_s)

relative to the static pressure ``p_s``, whose static rod force is carried, with gravity, by the
spring preload (see :mod:`hisnet.physics.vehicle`).
"""

from __future__ import annotations

import math

from hisnet.input.params import Param

from .base import NodeFamily, register


def piston_area(bore: float) -> float:
    """Full bore area, m^2."""
    return math.pi * bore**2 / 4.0


def annulus_area(bore: float, rod_diameter: float) -> float:
    """Rod-side annulus area, m^2."""
    return math.pi * (bore**2 - rod_diameter**2) / 4.0


@register("node", "chamber")
class Chambers(NodeFamily):
    """One side (top or bottom) of a declared cylinder."""

    params = (
        Param("cylinder", "str", "name of the cylinder (under `cylinders`) this chamber belongs to"),
        Param(
            "side", "choice", "`top` (cap side, full bore) or `bottom` (rod side, annulus)", choices=("top", "bottom")
        ),
    )

    def build(self, b) -> None:
        for e in self.elements:
            cyl = b.cylinders[e["cylinder"]]
            bore, rod, stroke = cyl["bore"], cyl["rod_diameter"], cyl["stroke"]
            f = cyl["top_fraction"]
            i = b.node(e.name)
            if e["side"] == "top":
                area, length, dead, sign = piston_area(bore), f * stroke, cyl["dead_volume_top"], -1.0
            else:
                area = annulus_area(bore, rod)
                length, dead, sign = (1.0 - f) * stroke, cyl["dead_volume_bottom"], +1.0
            b.add_rigid(i, dead + area * length)
            b.add_geom(i, b.corner_of_cylinder(e["cylinder"]), sign * area)
