"""Fit the exponential-sum weighting function of hisnet's unsteady pipe friction.

Laminar unsteady friction (Zielke 1968) adds to the steady Poiseuille drop a convolution of the
flow acceleration with a weighting function W(tau), tau = nu*t/R^2. In the Laplace domain, with
s the dimensionless frequency s*R^2/nu, the friction impedance relative to the steady resistance
is z_f(s) = 1 + (s/2)*W(s). Its exact value follows from the oscillating-Poiseuille solution
(Womersley 1955; D'Souza & Oldenburger 1964)::

    z(s) = (s/8) / (1 - 2*J1(k)/(k*J0(k))),   k = i*sqrt(s),   z_f = z - s/8

hisnet approximates W(tau) by sum(m_i*exp(-n_i*tau)) (Trikha's 1975 form), i.e.
W(s) = sum(m_i/(s + n_i)), which a lumped pipe segment realises with one extra state per term.
This script fixes the n_i on a geometric ladder from the first Zielke rate j_{2,1}^2 = 26.37 up to
``--top`` and fits non-negative m_i by least squares on the relative error of z_f(i*w) over
w = 1 ... ``--w-max``. Non-negative m_i keep the friction passive (see hisnet.physics.components.pipes).

    python tools/fit_unsteady_friction.py --terms 4 --w-max 1e4
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy import optimize, special


def exact_friction_impedance(w: np.ndarray) -> np.ndarray:
    """z_f(i*w): exact laminar friction impedance over the steady resistance."""
    s = 1j * w
    k = 1j * np.sqrt(s)
    ratio = special.jve(1, k) / special.jve(0, k)  # scaling of jve cancels in the ratio
    z = (s / 8.0) / (1.0 - 2.0 * ratio / k)
    return z - s / 8.0


def model_friction_impedance(w, m, n):
    s = 1j * np.asarray(w)[:, None]
    return 1.0 + (s[:, 0] / 2.0) * np.sum(m / (s + n), axis=1)


def fit(terms: int, w_max: float, top: float):
    n = np.geomspace(special.jn_zeros(2, 1)[0] ** 2, top, terms)
    w = np.geomspace(1.0, w_max, 400)
    target = exact_friction_impedance(w)
    s = 1j * w[:, None]
    basis = (s / 2.0) / (s + n)  # z_f - 1 = basis @ m
    rhs = target - 1.0
    scale = np.abs(target)[:, None]
    A = np.vstack([(basis / scale).real, (basis / scale).imag])
    b = np.concatenate([(rhs / scale[:, 0]).real, (rhs / scale[:, 0]).imag])
    m, _ = optimize.nnls(A, b)
    err = np.abs(model_friction_impedance(w, m, n) / target - 1.0)
    return m, n, w, err


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--terms", type=int, default=4)
    ap.add_argument("--w-max", type=float, default=1e4, help="highest dimensionless frequency w*R^2/nu")
    ap.add_argument("--top", type=float, default=None, help="largest rate n_i (default 2*w_max)")
    args = ap.parse_args()
    m, n, w, err = fit(args.terms, args.w_max, args.top or 2.0 * args.w_max)
    print("m =", np.array2string(m, precision=6, separator=", "))
    print("n =", np.array2string(n, precision=6, separator=", "))
    for lo, hi in ((1, 10), (10, 100), (100, 1e3), (1e3, 1e4 + 1)):
        sel = (w >= lo) & (w < hi)
        if sel.any():
            print(f"  w in [{lo:g}, {hi:g}): max relative error of z_f {err[sel].max() * 100:.2f} %")


if __name__ == "__main__":
    main()
