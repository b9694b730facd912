"""Parameter declarations: one place that says what a key means, its dimension, default and bounds.

Validation in the loader, the format documentation and "did you mean" hints all read these
declarations, so a parameter is described once.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

REQUIRED = object()  # marker: the key has no default


@dataclass(frozen=True)
class Param:
    """A scalar key of a circuit-file section.

    ``dimension`` is a key of :data:`hisnet.input.units.DIMENSIONS` for quantities, or one of the
    non-quantity kinds ``"int"``, ``"str"``, ``"node"`` (a node name), ``"choice"``.
    ``low``/``high`` bound the SI value; ``low_open`` makes the lower bound strict.
    ``choices`` of an ``"int"`` or quantity key are named values it takes beside its numbers (e.g.
    ``segments: auto``, ``wall_modulus: rigid``); the value read is then the name itself.
    ``required_unless = (key, value)`` makes a key with no default required except when the
    section's ``key`` is ``value`` (``wall_thickness`` is not needed with ``wall_modulus: rigid``).
    """

    name: str
    dimension: str
    doc: str
    default: Any = REQUIRED
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple[str, ...] = ()
    example: str | None = None
    required_unless: tuple[str, Any] | None = None

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


@dataclass(frozen=True)
class Group:
    """A nested mapping of parameters (e.g. a damper valve's ``forward`` spool)."""

    name: str
    doc: str
    params: tuple[Param, ...]
    optional: bool = True
    extra: dict = field(default_factory=dict)


def positive(name: str, dimension: str, doc: str, default: Any = REQUIRED, example=None) -> Param:
    """A parameter that must be strictly positive."""
    return Param(name, dimension, doc, default, low=0.0, low_open=True, example=example)


def nonnegative(name: str, dimension: str, doc: str, default: Any = REQUIRED, example=None) -> Param:
    """A parameter that must be zero or positive."""
    return Param(name, dimension, doc, default, low=0.0, example=example)
