"""Laws written once: the functions that are both the numpy model and the compiled kernel.

A *law* is a plain Python function of numbers (a pressure drop, a lift, a row of parameters) that
uses nothing but arithmetic, ``**``, numpy's ufuncs (``np.exp``, ``np.minimum``, ``np.abs``...) and
other laws. Written that way, one text runs in two places:

* called from Python with arrays, it is the vectorised numpy model (every element at once): what
  :meth:`hisnet.assembly.System.rhs` evaluates, what the channels and the analyses read;
* called from the compiled kernel (:mod:`hisnet.compiled`) with scalars, numba compiles it into the
  kernel's loop over the elements.

``@law`` marks such a function. It changes nothing at import (numba is not imported then): the
kernel registers every marked function with numba (``numba.extending.register_jitable``) before it
compiles, and the text of every module that holds a law is part of the kernel's cache key, so a
changed law is never run from a stale cache.

What a law must not do, because one of the two places cannot: branch on a value that is an array
in the numpy call (``if dp > 0``; write ``np.maximum``, :func:`hisnet.smooth.ramp` or a product with
:func:`hisnet.smooth.step` instead; a branch on a parameter that is the same for every element, such
as the fluid's model switches, is fine), allocate, call a method or a Python builtin other than
``abs``, or read a global other than a number, a module (``np``, ``math``) or another law.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

import numpy as np

#: every function marked with :func:`law`, in the order they were marked
LAWS: list[Callable] = []
_registered: set[int] = set()


def law(fn: Callable) -> Callable:
    """Mark ``fn`` as a law (see the module docstring); returns ``fn`` itself, unchanged."""
    fn.__hisnet_law__ = True
    LAWS.append(fn)
    return fn


def anywhere(condition) -> bool:
    """Whether ``condition`` holds anywhere: for an array (the numpy model) whether any element
    satisfies it, for a number (the kernel) whether it does. It is how a law branches on a value:
    the branch it guards must leave the elements that do not satisfy the condition exactly as they
    were (the cavity, which is exactly nothing above its onset), because on arrays it runs for all
    of them as soon as one needs it."""
    return bool(np.any(condition))


def where(condition, a, b):
    """``a`` where ``condition`` holds, else ``b``: ``np.where`` on arrays, a choice on numbers."""
    return np.where(condition, a, b)


def modules() -> list[str]:
    """The names of the modules that hold laws, sorted (their text keys the kernel's cache)."""
    return sorted({fn.__module__ for fn in LAWS})


def sources() -> str:
    """The text of every module that holds a law, in :func:`modules` order."""
    import inspect

    return "\n".join(inspect.getsource(sys.modules[name]) for name in modules())


def register_with_numba() -> None:
    """Make every law callable from numba-compiled code (once per law and process)."""
    from numba import types
    from numba.extending import overload, register_jitable

    if id(anywhere) not in _registered:

        @overload(anywhere)
        def _anywhere(condition):
            if isinstance(condition, types.Boolean):
                return lambda condition: condition
            if isinstance(condition, types.Array):
                return lambda condition: condition.any()
            return None

        @overload(where)
        def _where(condition, a, b):
            if isinstance(condition, types.Boolean):
                return lambda condition, a, b: a if condition else b
            return None

        _registered.add(id(anywhere))
    for fn in LAWS:
        if id(fn) not in _registered:
            # the numpy error model, as the kernel's: a division by zero gives inf, it raises nothing
            register_jitable(error_model="numpy")(fn)
            _registered.add(id(fn))


__all__ = ["LAWS", "anywhere", "law", "where", "modules", "register_with_numba", "sources"]
