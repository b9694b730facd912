"""Smooth replacements for the non-smooth functions of hydraulics, with their stated errors.

``reg_root(x, delta)`` replaces ``sign(x)*sqrt(|x|)`` (turbulent orifice flow) by
``x / (x**2 + delta**2)**(1/4)``, the form Modelica uses in ``regRoot``. Its slope at zero is finite
(``1/sqrt(delta)``), so the Jacobian stays finite at zero pressure drop. Relative error against
``sqrt(|x|)``: -15.9 % at ``|x| = delta``, -0.25 % at ``10*delta``, -0.0025 % at ``100*delta``.

``ramp(x, eps)`` replaces ``max(x, 0)`` by a C1 function that equals it exactly outside
``[-eps, eps]`` and is the quadratic ``(x + eps)**2 / (4*eps)`` inside; ``step(x, eps)`` is its
derivative (0 below ``-eps``, 1 above ``eps``, linear between). Because both are exact outside the
band, a quantity away from a limit is not perturbed at all.

Each is a law (:mod:`hisnet.physics.laws`): the same text serves the numpy model on arrays and the compiled
kernel on scalars.
"""

from __future__ import annotations

import numpy as np

from hisnet.physics.laws import law


@law
def reg_root(x, delta):
    """Regularised signed square root, x/(x^2+delta^2)^(1/4)."""
    return x / (x * x + delta * delta) ** 0.25


@law
def reg_root_derivative(x, delta):
    """d/dx of :func:`reg_root`: (x^2/2 + delta^2)/(x^2+delta^2)^(5/4)."""
    s = x * x + delta * delta
    return (0.5 * x * x + delta * delta) / s**1.25


@law
def ramp(x, eps):
    """C1 smooth max(x, 0), exact outside [-eps, eps]."""
    # np.minimum/np.maximum rather than np.clip: the same values, without np.clip's per-call
    # dispatch overhead (a few microseconds, on a function the right-hand side calls ~5 times)
    u = np.minimum(np.maximum(x, -eps), eps) + eps
    return u * u / (4.0 * eps) + np.maximum(x - eps, 0.0)


@law
def step(x, eps):
    """Derivative of :func:`ramp`: a continuous step from 0 to 1 across [-eps, eps]."""
    return np.minimum(np.maximum((x + eps) / (2.0 * eps), 0.0), 1.0)


def ramp_integral(x, eps):
    """Antiderivative of :func:`ramp` that is 0 below ``-eps``: ``(x + eps)**3/(12*eps)`` inside the
    band and ``x**2/2 + eps**2/6`` above it (the energy of a contact whose force is a ramp)."""
    u = np.clip(x, -eps, eps)
    return (u + eps) ** 3 / (12.0 * eps) + 0.5 * (np.maximum(x, eps) ** 2 - eps * eps)
