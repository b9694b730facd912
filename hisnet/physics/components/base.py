"""Component families: the registry and the interfaces the assembler relies on.

A family is a class registered under its YAML ``type`` (``@register``). One instance holds the
parameter arrays of every element of that type, so that evaluating a family is one numpy expression
over all of its elements; the right-hand side never loops over individual components.

Two kinds exist:

* **node families** (chamber, junction, accumulator, reservoir, flow source) say, at assembly,
  what volume and compliance each node contributes to the storage equations, and, for
  accumulators, a pressure-dependent gas volume evaluated at run time;
* **edge families** (pipe, orifice, damper valve) give the flow from port ``from`` to port ``to``
  (positive in that direction) from the node pressures and their own states, and the time
  derivatives of their own states (pipe-segment flows, spool lifts and velocities).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from hisnet.input.params import Group, Param

FloatArray = np.ndarray

NODE_TYPES: dict[str, type] = {}
EDGE_TYPES: dict[str, type] = {}


def register(kind: str, type_name: str):
    """Class decorator: register a family under its YAML ``type``."""

    def deco(cls):
        cls.type_name = type_name
        cls.kind = kind
        (NODE_TYPES if kind == "node" else EDGE_TYPES)[type_name] = cls
        return cls

    return deco


@dataclass
class Element:
    """One declared component after loading: its name, type, SI values and source location."""

    name: str
    type: str
    values: dict[str, Any]
    path: str
    file: str | None = None
    marks: dict[str, tuple[int, int]] = field(default_factory=dict)

    def where(self, key: str | None = None) -> tuple[int | None, int | None]:
        if key is not None and key in self.marks:
            return self.marks[key]
        return self.marks.get("", (None, None))

    def __getitem__(self, key: str) -> Any:
        return self.values[key]


class Family:
    """Base of all component families. ``params`` declares the YAML keys of one element."""

    type_name: ClassVar[str]
    kind: ClassVar[str]
    params: ClassVar[tuple[Param | Group, ...]] = ()
    #: whether a node of this type carries a pressure state (reservoirs do not)
    has_pressure: ClassVar[bool] = True

    def __init__(self, elements: list[Element]):
        self.elements = elements
        self.names = [e.name for e in elements]

    def __len__(self) -> int:
        return len(self.elements)

    def array(self, key: str) -> FloatArray:
        """The SI values of parameter ``key`` over all elements of the family."""
        return np.array([float(e.values[key]) for e in self.elements])

    @classmethod
    def validate(cls, values: dict) -> list[dict]:
        """Consistency of one element's keys with each other, at load (``values``: its SI values, a
        key that could not be read is None): a list of problems, each a dict of ``key``,
        ``severity`` ("error" or "warning"), ``kind`` (``schema`` or ``physics``), ``message``,
        ``expected``, ``found`` and ``hint``, which the loader reports at that key's line."""
        return []

    def check(self, ctx) -> None:
        """Physical plausibility of this family's elements in their circuit, before a run.

        ``ctx`` (:class:`hisnet.assembly.system.CheckContext`) gives ``p_static`` and ``p_reach`` (the
        largest pressure the circuit is taken to reach, Pa, or None) and collects problems with
        ``ctx.report(element, key, severity, message, expected=..., found=..., hint=...)``."""


class NodeFamily(Family):
    """A family of nodes. ``build`` adds the nodes' volumes to the storage equations."""

    def build(self, b) -> None:  # pragma: no cover - interface
        raise NotImplementedError


class EdgeFamily(Family):
    """A family of edges between two ports ``from`` and ``to``."""

    def build(self, b) -> None:  # pragma: no cover - interface
        raise NotImplementedError

    def flows(self, w) -> FloatArray:  # pragma: no cover - interface
        """Flows (m^3/s at the reference density) of this family's flow columns."""
        raise NotImplementedError

    def derivatives(self, w, dy: FloatArray) -> None:
        """Write the time derivatives of this family's own states into ``dy``."""

    def pattern(self, ycol) -> list[tuple[FloatArray, FloatArray]]:
        """Jacobian sparsity of this family's own state rows, as (rows, cols) pairs of equal length.

        ``ycol(i)`` maps pressure-node indices to state columns (-1 for fixed pressures).
        """
        return []

    def flow_dependencies(self, ycol) -> list[tuple[FloatArray, FloatArray]]:
        """Which state columns each flow column depends on, as (flow cols, state cols) pairs."""
        return []


class TwoPortFamily(EdgeFamily):
    """An edge family written once, as one law: each element joins two ports, ``from`` and ``to``,
    and may carry states of its own (a poppet's lift and rate, say).

    A subclass provides, and nothing else is needed for it to run in the numpy model, in the
    compiled kernel (:mod:`hisnet.assembly.compiled` generates its loop), in the Jacobian's sparsity and in
    the energy balance:

    * ``params``: its YAML keys, with ``from`` and ``to`` among them;
    * ``element_states``: the suffix, kind and typical size of each of an element's own states
      (``(("lift", "lift", 1e-3), ...)``; empty for none); their names are
      ``edge.<name>.<suffix>``;
    * ``law``: a :func:`hisnet.physics.laws.law` as a ``staticmethod``,
      ``law(p_from, p_to, h_from, h_to, s, ds, par) -> q``: the flow from ``from`` to ``to``
      (m^3/s at the reference density) at the port pressures and enthalpies, with ``s[i]`` the
      element's own states, ``ds[i]`` to receive their rates (write each) and ``par[j]`` its
      parameters. The kernel calls it per element with numbers, the numpy model once with arrays
      (``s[i]``, ``par[j]``: one entry per element);
    * ``parameters(b)``: the ``(elements, n_par)`` float array of ``par``, computed at assembly
      (``b`` is the assembler's builder: ``b.rho_ref``, ``b.p_static``, ``b.fluid``);

    and may provide ``rest_states()`` (each element's own states at rest, ``(elements, states)``;
    zeros by default), ``couple(b)`` (further assembly, e.g. a moving part's displaced volume with
    ``b.add_spool_geom``), ``stored_energy(s)`` (each element's stored energy, J, for states ``s``
    of shape ``(..., elements, states)``) and ``dissipation(s, dp)`` (each element's power lost
    other than through its flow, W, at one state: its own damping; ``s`` is ``(elements,
    states)``, ``dp`` its drops).
    """

    element_states: ClassVar[tuple[tuple[str, str, float], ...]] = ()

    @staticmethod
    def law(p_from, p_to, h_from, h_to, s, ds, par):  # pragma: no cover - interface
        raise NotImplementedError

    def parameters(self, b) -> FloatArray:  # pragma: no cover - interface
        raise NotImplementedError

    @property
    def n_element_states(self) -> int:
        return len(self.element_states)

    def rest_states(self) -> FloatArray:
        """Each element's own states at rest, ``(elements, states)``."""
        return np.zeros((len(self), self.n_element_states))

    def couple(self, b) -> None:
        """Further assembly after the ports, flows, states and parameters (nothing by default)."""

    def build(self, b) -> None:
        self.a = np.array([b.node(e["from"]) for e in self.elements], dtype=int)
        self.z = np.array([b.node(e["to"]) for e in self.elements], dtype=int)
        self.cols = b.add_flows(self.a, self.z, [f"edge.{n}.q" for n in self.names])
        par = np.asarray(self.parameters(b), dtype=float).reshape(len(self), -1)
        self.par = np.ascontiguousarray(par)
        start = len(b.layout)
        for n in self.names:  # element by element: an element's states are contiguous
            for suffix, kind, typical in self.element_states:
                b.add_states(kind, [f"edge.{n}.{suffix}"], typical)
        self.states = slice(start, len(b.layout))
        self.couple(b)

    def own_states(self, y) -> FloatArray:
        """This family's own states of ``y`` (one state or rows) as ``(..., elements, states)``."""
        return y[..., self.states].reshape(y.shape[:-1] + (len(self), self.n_element_states))

    def evaluate(self, w) -> tuple[FloatArray, FloatArray]:
        """The law over every element at the workspace ``w``: the flows, and the own states' rates
        as ``(states, elements)``."""
        s = self.own_states(w.y).T
        ds = np.empty_like(s)
        p, h = w.p_all, w.h_all
        q = self.law(p[self.a], p[self.z], h[self.a], h[self.z], s, ds, self.par.T)
        return q, ds

    def flows(self, w) -> FloatArray:
        q, self._rates = self.evaluate(w)
        return q

    def derivatives(self, w, dy) -> None:
        """The own states' rates of the law evaluated by :meth:`flows` at the same workspace:
        ``System.rhs`` asks every family for its flows first, then for its derivatives."""
        if self.n_element_states:
            dy[self.states] = self._rates.T.ravel()

    def _own_columns(self) -> FloatArray:
        return np.arange(self.states.start, self.states.stop).reshape(len(self), self.n_element_states)

    def pattern(self, ycol):
        ns = self.n_element_states
        if not ns:
            return []
        own = self._own_columns()
        rows = np.repeat(own, ns, axis=1).ravel()  # each own state's rate <- every own state of its element
        cols = np.tile(own, (1, ns)).ravel()
        out = [(rows, cols)]
        for ports in (self.a, self.z):
            out.append((own.ravel(), np.repeat(ycol(ports), ns)))
        return out

    def flow_dependencies(self, ycol):
        cols = np.arange(self.cols.start, self.cols.stop)
        deps = [(cols, ycol(self.a)), (cols, ycol(self.z))]
        for i in range(self.n_element_states):
            deps.append((cols, self._own_columns()[:, i]))
        return deps
