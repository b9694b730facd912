"""Laws written once: the functions that are both the numpy model and the compiled kernel.

A *law* is a plain Python function of numbers (a pressure drop, a lift, a row of parameters) that
uses nothing but arithmetic, ``**``, numpy's ufuncs (``np.exp``, ``np.minimum``, ``np.abs``...) and
other laws. Written that way, one text runs in two places:

* called from Python with arrays, it is the vectorised numpy model (every element at once): what
  :meth:`hisnet.assembly.system.System.rhs` evaluates, what the channels and the analyses read;
* copied into the compiled kernel (:func:`hisnet.assembly.compiled.kernel_source`) and called there with
  numbers, numba compiles it into the kernel's loop over the elements.

``@law`` marks such a function and changes nothing else (numba is not imported). The kernel's text
holds a copy of every law it calls, its globals written out as numbers, so that text is the whole
of what numba compiles and caches: a changed law is a changed text, compiled again, never a stale
cache.

What a law must not do, because one of the two places cannot: branch on a value that is an array
in the numpy call (``if dp > 0``; write ``np.maximum``, :func:`hisnet.physics.smooth.ramp`, :func:`where`,
or guard a branch with :func:`anywhere`; a branch on a parameter that is the same for every
element, such as the fluid's model switches, is fine), allocate, call a method or a Python builtin
other than ``abs``, or read a global other than a number, ``np``, ``math`` or another law.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

#: every function marked with :func:`law`, in the order they were marked
LAWS: list[Callable] = []


def law(fn: Callable) -> Callable:
    """Mark ``fn`` as a law (see the module docstring); returns ``fn`` itself."""
    fn.__hisnet_law__ = True
    LAWS.append(fn)
    return fn


def _anywhere_number(condition):
    return condition


def _where_number(condition, a, b):
    return a if condition else b


@law
def anywhere(condition) -> bool:
    """Whether ``condition`` holds anywhere: for an array (the numpy model) whether any element
    satisfies it, for a number (the kernel) whether it does. It is how a law branches on a value:
    the branch it guards must leave the elements that do not satisfy the condition exactly as they
    were (the cavity, which is exactly nothing above its onset), because on arrays it runs for all
    of them as soon as one needs it."""
    return bool(np.any(condition))


@law
def where(condition, a, b):
    """``a`` where ``condition`` holds, else ``b``: ``np.where`` on arrays, a choice on numbers."""
    return np.where(condition, a, b)


# in the kernel, where each is called with numbers, they are these
anywhere.__hisnet_kernel_form__ = _anywhere_number
where.__hisnet_kernel_form__ = _where_number

__all__ = ["LAWS", "anywhere", "law", "where"]
