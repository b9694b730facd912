"""Reservoirs: nodes held at a fixed pressure (a tank, a test-rig supply). No pressure state."""

from __future__ import annotations

from hisnet.input.params import positive

from .base import NodeFamily, register


@register("node", "reservoir")
class Reservoirs(NodeFamily):
    """A fixed-pressure boundary."""

    params = (positive("pressure", "pressure", "absolute pressure held at the node", example="2 MPa"),)
    has_pressure = False

    def build(self, b) -> None:
        for e in self.elements:
            b.fix_pressure(e.name, e["pressure"])
