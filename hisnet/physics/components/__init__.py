"""Component families, one module each, registered under their YAML ``type``.

**Where a new family goes, and what it must provide.** One file, named for the component, holds
the family: its YAML keys, its checks and its physics, written once. Its equations are *laws*
(:mod:`hisnet.physics.laws`): functions of numbers that use arithmetic, numpy's ufuncs and other laws only,
so that the same text is the numpy model (called with arrays) and the compiled kernel (called with
numbers, compiled by numba into the kernel's loop). Nothing else states the family's physics:

* an edge between two ports, with or without states of its own, subclasses
  :class:`~hisnet.physics.components.base.TwoPortFamily` and gives ``params``, ``element_states``, its
  ``law`` and ``parameters(b)`` (and, if it has moving parts, ``rest_states``, ``couple``,
  ``stored_energy`` and ``dissipation``). The kernel generates its loop
  (:func:`hisnet.assembly.compiled.kernel_source`), the Jacobian's pattern and the energy balance follow
  from the same declaration. :mod:`~hisnet.physics.components.check_valves` is the example: a family in
  one file, its registration one import below, its test, and its section of the format document
  generated from its ``params``;
* the other families (chambers, accumulators, pipes with their segments, damper valves with their
  spools) keep their own loops over their elements in ``System.rhs`` and in the kernel, and call
  their laws from both: a law changed in the family's file changes both, and the kernel's cache
  key (the text of every module that holds a law) makes it compile again.

Register the family with ``@register("edge" or "node", "<type>")`` and import its module below.
"""

# The order of registration is the order of the families' states in the state vector: a family
# added later is imported after these, so that the states of existing circuits keep their places.
from . import accumulators, boundaries, chambers, junctions, orifices, pipes, valves  # noqa: F401

from . import check_valves  # noqa: F401  # isort: skip
from .base import EDGE_TYPES, NODE_TYPES, Element

__all__ = ["EDGE_TYPES", "NODE_TYPES", "Element"]
