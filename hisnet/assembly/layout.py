"""StateLayout: the flat state vector as named, contiguous slots.

Each block of states (mechanical displacements, velocities, node pressures, pipe-segment flows,
spool lifts and their rates) occupies one contiguous slice. A name maps to its index and back::

    >>> lay = StateLayout()
    >>> lay.add("pressure", ["node.a.p", "node.b.p"], typical=1e6)
    slice(0, 2, None)
    >>> lay.index("node.b.p"), lay.names[1]
    (1, 'node.b.p')
"""

from __future__ import annotations

import difflib

import numpy as np


class StateLayout:
    """Names, kinds and typical magnitudes of every state, in order."""

    def __init__(self):
        self.names: list[str] = []
        self.kinds: list[str] = []
        self.typical: list[float] = []
        self._index: dict[str, int] = {}
        self.blocks: dict[str, list[slice]] = {}

    def add(self, kind: str, names: list[str], typical) -> slice:
        """Append states ``names`` of ``kind``, each of typical size ``typical`` (one value for all,
        or one per name)."""
        start = len(self.names)
        sizes = np.broadcast_to(np.asarray(typical, dtype=float), (len(names),))
        for n, size in zip(names, sizes):
            if n in self._index:
                raise ValueError(f"duplicate state name {n!r}")
            self._index[n] = len(self.names)
            self.names.append(n)
            self.kinds.append(kind)
            self.typical.append(float(size))
        sl = slice(start, len(self.names))
        self.blocks.setdefault(kind, []).append(sl)
        return sl

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Position of state ``name`` in the state vector."""
        try:
            return self._index[name]
        except KeyError:
            close = difflib.get_close_matches(name, self.names, n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise KeyError(f"no state named {name!r}{hint}") from None

    def __contains__(self, name: str) -> bool:
        return name in self._index

    def count_by_kind(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for k in self.kinds:
            out[k] = out.get(k, 0) + 1
        return out

    def typical_array(self) -> np.ndarray:
        return np.array(self.typical)
