"""Road profiles along the distance travelled: ISO 8608 random roads and measured profiles.

A profile gives the height of the left and the right wheel path at a distance ``x`` along the road
(m, z up), with its slope. :class:`hisnet.input.scenarios.RoadTrack` drives a vehicle over one at a speed.

ISO 8608 random roads
---------------------
ISO 8608:2016 classes roads by the displacement power spectral density of their longitudinal profile,
fitted as ``G_d(n) = G_d(n0) * (n/n0)^(-w)`` over the spatial frequency ``n`` (cycles/m), with
``n0 = 0.1 cycles/m`` and the waviness ``w = 2``. The classes A to H step ``G_d(n0)`` by a factor of 4
from ``16e-6 m^3`` (A, the geometric mean of its range 8e-6 to 32e-6 m^3) to ``262144e-6 m^3`` (H);
class C is ``256e-6 m^3``. As summarised by Agostinacchio, Ciampa and Olita, "The vibrations induced
by surface irregularities in road pavements - a Matlab approach", Eur. Transp. Res. Rev. 6 (2014)
267-275, who also give the harmonic-sum method used here.

The profile is a sum of harmonics ``z(x) = sum_k A_k cos(2*pi*n_k*x + phi_k)`` at ``n_k = k/L`` over
the band ``[1/longest_wavelength, 1/shortest_wavelength]`` of a road of length ``L``, with
``A_k = sqrt(2*G_d(n_k)*dn)``, ``dn = 1/L`` and phases ``phi_k`` uniform in ``[0, 2*pi)`` from the seed
(``numpy.random.default_rng(seed)``: the same seed gives the same road). Its one-sided PSD is
``G_d`` over the band, and its variance ``sum A_k^2/2`` is the midpoint sum of the closed form

    sigma^2 = integral of G_d over [n1, n2] = G_d(n0) * n0^w * (n1^(1-w) - n2^(1-w)) / (w - 1)   (w != 1)

(``G_d(n0)*n0*ln(n2/n1)`` for ``w = 1``). It is computed on a grid of spacing ``spacing`` by an inverse
FFT and read between the grid points by a periodic cubic spline (C2), so a road has no breakpoints;
the profile repeats with period ``L`` (a wheel behind the start reads the road's end).

Coherence of the two wheel paths
--------------------------------
The right path is built from the left one's harmonics and independent ones::

    Z_R(n_k) = A_k * (c(n_k) * exp(i*phi_k) + sqrt(1 - c(n_k)^2) * exp(i*psi_k))

so both paths have the PSD ``G_d`` on average and the magnitude-squared coherence of the two is
``gamma^2(n) = c(n)^2``. ``coherence: exponential`` sets ``gamma^2(n) = exp(-coherence_decay * n * B)``
with ``B`` the distance between the wheel paths (the track): long waves lift both wheels together,
waves much shorter than the track are independent. The exponential model is one of the coherence
models fitted to 3492 measured profiles by Kropac and Mucka ("Model of coherence function of road
unevenness in parallel tracks for vehicle simulation", Vehicle System Dynamics, 2009), who found the
Ammon-Bormann model fits better; the exponential one keeps one parameter, which ``coherence_decay``
(default 1) sets. ``identical`` gives one profile under both paths (``gamma^2 = 1``),
``independent`` two unrelated ones (``gamma^2 = 0``).

Measured profiles
-----------------
A CSV file with a header naming three columns and their units, ``distance [m], left [mm], right [mm]``,
read by :func:`hisnet.input.signals.read_csv_table`. Heights between the samples are a cubic spline (C2, no
breakpoints; the default) or linear (a breakpoint each time a wheel passes a sample).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: ISO 8608 class -> G_d(n0) at n0 = 0.1 cycles/m, m^3 (geometric mean of each class's range)
ISO_CLASSES = {c: 16e-6 * 4.0**k for k, c in enumerate("ABCDEFGH")}
N0 = 0.1  # ISO 8608 reference spatial frequency, cycles/m
#: ISO 8608's range of spatial frequencies, cycles/m (wavelengths 90.9 m to 0.353 m)
ISO_BAND = (0.011, 2.83)
COHERENCE_MODELS = ("exponential", "identical", "independent")


def iso_psd(n, gd0: float, waviness: float = 2.0, n0: float = N0):
    """ISO 8608 displacement PSD ``G_d(n) = G_d(n0)*(n/n0)^-w`` (m^3, i.e. m^2 per cycle/m)."""
    return gd0 * (np.asarray(n, dtype=float) / n0) ** (-waviness)


def iso_variance(gd0: float, waviness: float, n1: float, n2: float, n0: float = N0) -> float:
    """Closed-form variance of the ISO 8608 profile over the band ``[n1, n2]`` (m^2)."""
    if abs(waviness - 1.0) < 1e-12:
        return gd0 * n0 * math.log(n2 / n1)
    return gd0 * n0**waviness * (n1 ** (1.0 - waviness) - n2 ** (1.0 - waviness)) / (waviness - 1.0)


def coherence(n, model: str, track: float, decay: float = 1.0):
    """Magnitude-squared coherence of the two wheel paths at spatial frequency ``n`` (cycles/m)."""
    n = np.asarray(n, dtype=float)
    if model == "identical":
        return np.ones_like(n)
    if model == "independent":
        return np.zeros_like(n)
    return np.exp(-decay * n * track)


@dataclass
class _Periodic:
    """A periodic cubic spline on a uniform grid, evaluated fast for one scalar distance."""

    spacing: float
    coef: np.ndarray  # (4, N): c0*u^3 + c1*u^2 + c2*u + c3 on each interval
    length: float

    @classmethod
    def fit(cls, z: np.ndarray, spacing: float) -> _Periodic:
        from scipy.interpolate import CubicSpline

        x = np.arange(len(z) + 1) * spacing
        sp = CubicSpline(x, np.append(z, z[0]), bc_type="periodic")
        return cls(spacing, np.ascontiguousarray(sp.c), len(z) * spacing)

    def __post_init__(self):
        self._rows = list(zip(*(self.coef[j].tolist() for j in range(4))))  # Python floats: fast scalar reads

    def __call__(self, x: float) -> tuple[float, float]:
        xm = x % self.length
        i = min(int(xm / self.spacing), len(self._rows) - 1)
        u = xm - i * self.spacing
        c0, c1, c2, c3 = self._rows[i]
        return ((c0 * u + c1) * u + c2) * u + c3, (3.0 * c0 * u + 2.0 * c1) * u + c2

    def many(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`__call__` at each of the distances ``x``, operation for operation (the same floats)."""
        xm = np.mod(x, self.length)
        i = np.minimum((xm / self.spacing).astype(np.int64), self.coef.shape[1] - 1)
        u = xm - i * self.spacing
        c0, c1, c2, c3 = (self.coef[j, i] for j in range(4))
        return ((c0 * u + c1) * u + c2) * u + c3, (3.0 * c0 * u + 2.0 * c1) * u + c2


@dataclass
class Profile:
    """Heights of the left and right wheel paths along the road (m) and their slopes."""

    left: object
    right: object
    x_range: tuple[float, float] = (-math.inf, math.inf)  # where the profile is defined
    nodes: np.ndarray | None = None  # sample distances where the heights' slope jumps (linear)
    meta: dict = field(default_factory=dict)

    def __call__(self, x: float, side: str) -> tuple[float, float]:
        """Height (m) and slope dz/dx of the ``side`` ("left" or "right") path at distance ``x``."""
        return (self.left if side == "left" else self.right)(x)


def iso8608(
    gd0: float,
    waviness: float = 2.0,
    n_band: tuple[float, float] = ISO_BAND,
    length: float = 1000.0,
    spacing: float = 0.05,
    seed: int = 0,
    model: str = "exponential",
    track: float = 1.5,
    decay: float = 1.0,
) -> Profile:
    """An ISO 8608 random road, two wheel paths ``track`` apart (see the module text)."""
    n_pts = int(round(length / spacing))
    n_pts += n_pts % 2
    L = n_pts * spacing
    k = np.arange(n_pts // 2 + 1)
    n = k / L
    band = (n >= n_band[0]) & (n <= n_band[1]) & (k > 0) & (k < n_pts // 2)
    amp = np.zeros(len(k))
    amp[band] = np.sqrt(2.0 * iso_psd(n[band], gd0, waviness) / L)
    rng = np.random.default_rng(seed)
    phi = rng.uniform(0.0, 2.0 * np.pi, len(k))
    psi = rng.uniform(0.0, 2.0 * np.pi, len(k))
    c = np.sqrt(coherence(n, model, track, decay))
    left_h = amp * np.exp(1j * phi)
    right_h = amp * (c * np.exp(1j * phi) + np.sqrt(1.0 - c**2) * np.exp(1j * psi))
    # z_m = sum_k A_k cos(2 pi k m / N + phi_k) = irfft(X) with X_k = N A_k e^{i phi_k} / 2
    zl = np.fft.irfft(0.5 * n_pts * left_h, n_pts)
    zr = np.fft.irfft(0.5 * n_pts * right_h, n_pts)
    meta = dict(
        kind="iso8608",
        gd0=gd0,
        waviness=waviness,
        n_band=(float(n[band].min()), float(n[band].max())) if band.any() else n_band,
        length=L,
        spacing=spacing,
        seed=seed,
        coherence=model,
        track=track,
        decay=decay,
        n_harmonics=int(band.sum()),
        variance_sum=float(0.5 * (amp**2).sum()),
        samples=(zl, zr),
    )
    return Profile(_Periodic.fit(zl, spacing), _Periodic.fit(zr, spacing), meta=meta)


class _Sampled:
    """Heights at sample distances, read by a cubic spline (C2) or linearly."""

    def __init__(self, x: np.ndarray, z: np.ndarray, interpolation: str):
        self.x, self.z = x, z
        self.linear = interpolation == "linear" or len(x) < 3
        if not self.linear:
            from scipy.interpolate import CubicSpline

            self.sp = CubicSpline(x, z, bc_type="not-a-knot")

    def __call__(self, x: float) -> tuple[float, float]:
        if self.linear:
            i = min(max(int(np.searchsorted(self.x, x, side="right")) - 1, 0), len(self.x) - 2)
            slope = (self.z[i + 1] - self.z[i]) / (self.x[i + 1] - self.x[i])
            return float(self.z[i] + slope * (x - self.x[i])), float(slope)
        return float(self.sp(x)), float(self.sp(x, 1))


def measured(distance: np.ndarray, left: np.ndarray, right: np.ndarray, interpolation: str = "cubic") -> Profile:
    """A measured profile: heights of both paths at increasing ``distance`` (SI)."""
    return Profile(
        _Sampled(distance, left, interpolation),
        _Sampled(distance, right, interpolation),
        x_range=(float(distance[0]), float(distance[-1])),
        nodes=np.asarray(distance, dtype=float) if interpolation == "linear" else None,
        meta=dict(kind="measured", interpolation=interpolation, samples=len(distance)),
    )
