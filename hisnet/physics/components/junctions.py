"""Junctions and flow sources: fixed volumes where edges meet.

A ``junction`` is a rigid volume of fluid (a fitting, a valve port, a manifold). Pipes attached to
it add half a segment's volume each (see :mod:`hisnet.physics.components.pipes`). A ``flow_source`` is a
junction into which the scenario injects a prescribed flow history (positive into the circuit);
with a negative flow it draws fluid out, and a flow that stops at a given time acts as a valve
closing, which is how the water-hammer validation case is driven.
"""

from __future__ import annotations

from hisnet.input.params import nonnegative

from .base import NodeFamily, register


@register("node", "junction")
class Junctions(NodeFamily):
    """A fixed fluid volume."""

    params = (nonnegative("volume", "volume", "rigid fluid volume of the junction", default=0.0, example="2 ml"),)

    def build(self, b) -> None:
        for e in self.elements:
            b.add_rigid(b.node(e.name), e["volume"])


@register("node", "flow_source")
class FlowSources(NodeFamily):
    """A junction fed by the scenario's prescribed flow (``scenarios.<name>.flows.<node>``)."""

    params = Junctions.params

    def build(self, b) -> None:
        for e in self.elements:
            i = b.node(e.name)
            b.add_rigid(i, e["volume"])
            b.add_source(e.name, i)
