"""Ride comfort and road holding of a run: ISO 2631-1 weighted accelerations, dynamic tyre loads,
suspension travel and power spectral densities.

Frequency weightings (ISO 2631-1:1997, Annex A; the same parameters are tabulated in ISO 8041,
Table 3.1 of the Larson Davis HVM200 manual reproduces them). Each weighting is the product of a
band limit, an acceleration-velocity transition and an upward step, with ``s = j*2*pi*f``::

    H_h = s^2 / (s^2 + w1*s/Q1 + w1^2)                 high pass, Q1 = 1/sqrt(2)
    H_l = w2^2 / (s^2 + w2*s/Q2 + w2^2)                low pass, Q2 = 1/sqrt(2)
    H_t = (1 + s/w3) / (1 + s/(Q4*w4) + s^2/w4^2)      acceleration-velocity transition
    H_s = (1 + s/(Q5*w5) + s^2/w5^2) / (1 + s/(Q6*w6) + s^2/w6^2) * (w5/w6)^2   upward step

    weighting  f1/Hz  f2/Hz  f3/Hz  f4/Hz  Q4    f5/Hz  Q5    f6/Hz  Q6
    Wk         0.4    100    12.5   12.5   0.63  2.37   0.91  3.35   0.91   vertical (z) at the seat
    Wd         0.4    100    2.0    2.0    0.63  -      -     -      -      horizontal (x, y) at the seat
    We         0.4    100    1.0    1.0    0.63  -      -     -      -      rotational (rx, ry, rz), rad/s^2

The standard assigns Wk to vertical, Wd to horizontal and We to rotational seat vibration; for
comfort it multiplies rotational values by 0.63 (roll, rx), 0.4 (pitch, ry) and 0.2 (yaw, rz) before
adding axes (ISO 2631-1, 8.2.3): :data:`ROTATION_FACTORS`. The figures here are per channel, without
those factors; :func:`ride_figures` reports them beside. hisnet's car has no horizontal degrees of
freedom, so Wd is there for user channels only.

Figures (:func:`weighted_rms` and friends): the weighted RMS ``a_w = sqrt(mean(a_w(t)^2))`` (8.2.1),
the vibration dose value ``VDV = (integral of a_w(t)^4 dt)^(1/4)`` (8.2.2.2, m/s^1.75) and the crest
factor ``max|a_w(t)|/a_w`` (6.2.1). The weighted time history is the acceleration filtered by the
weighting's complex response at every FFT bin of the record (the exact analogue filter, applied
circularly to the record without its mean), so its RMS equals the spectral one,
``sqrt(integral |W(f)|^2 S_a(f) df)``, up to the record's finite length.

Road holding: the RMS of each tyre's dynamic load over its static load (``tyre.<corner>.dynamic_load``
and ``tyre.<corner>.load`` of :mod:`hisnet.results`), its smallest load (negative: the wheel would
have left the road; the tyre is bilateral). Suspension working space: the RMS, least and greatest
strut compression.
"""

from __future__ import annotations

import math

import numpy as np

#: ISO 2631-1:1997 Annex A weighting parameters: f1, f2, f3, f4, Q4, f5, Q5, f6, Q6 (Hz; None: absent)
WEIGHTINGS = {
    "Wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wd": (0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None),
    "We": (0.4, 100.0, 1.0, 1.0, 0.63, None, None, None, None),
}
#: ISO 2631-1 comfort multiplying factors of rotational seat vibration (8.2.3)
ROTATION_FACTORS = {"roll": 0.63, "pitch": 0.4, "yaw": 0.2}
Q_BAND = 1.0 / math.sqrt(2.0)


def weighting_response(f, name: str = "Wk") -> np.ndarray:
    """Complex frequency response of weighting ``name`` at frequencies ``f`` (Hz)."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = WEIGHTINGS[name]
    s = 2j * np.pi * np.asarray(f, dtype=float)
    w1, w2, w3, w4 = (2 * np.pi * v for v in (f1, f2, f3, f4))
    h = s**2 / (s**2 + w1 * s / Q_BAND + w1**2)
    h = h * w2**2 / (s**2 + w2 * s / Q_BAND + w2**2)
    h = h * (1 + s / w3) / (1 + s / (q4 * w4) + (s / w4) ** 2)
    if f5 is not None:
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        h = h * (1 + s / (q5 * w5) + (s / w5) ** 2) / (1 + s / (q6 * w6) + (s / w6) ** 2) * (w5 / w6) ** 2
    return h


def weight(x, fs: float, name: str = "Wk") -> np.ndarray:
    """The record ``x`` (sampled at ``fs`` Hz) filtered by weighting ``name`` (its mean removed)."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    spec = np.fft.rfft(x - x.mean())
    f = np.fft.rfftfreq(n, 1.0 / fs)
    return np.fft.irfft(spec * weighting_response(f, name), n)


def weighted_figures(x, fs: float, name: str = "Wk") -> dict:
    """Unweighted and weighted RMS, VDV and crest factor of one acceleration record."""
    aw = weight(x, fs, name)
    rms = float(np.sqrt(np.mean(aw**2)))
    return {
        "weighting": name,
        "rms": float(np.sqrt(np.mean((np.asarray(x) - np.mean(x)) ** 2))),
        "weighted_rms": rms,
        "vdv": float((np.sum(aw**4) / fs) ** 0.25),
        "crest_factor": float(np.max(np.abs(aw)) / rms) if rms > 0 else float("nan"),
    }


def weighted_rms(x, fs: float, name: str = "Wk") -> float:
    return weighted_figures(x, fs, name)["weighted_rms"]


def psd(x, fs: float, resolution: float = 0.1):
    """One-sided Welch PSD of ``x`` (units^2/Hz): Hann windows of ``1/resolution`` seconds (or the
    whole record if shorter) overlapping by half. Returns (f, S)."""
    from scipy import signal

    x = np.asarray(x, dtype=float)
    nper = int(min(len(x), max(16, round(fs / resolution))))
    return signal.welch(x, fs=fs, nperseg=nper, detrend="constant")


def spectral_weighted_rms(f, s, name: str = "Wk") -> float:
    """``sqrt(integral |W(f)|^2 S(f) df)`` from a one-sided PSD ``s`` at frequencies ``f``."""
    w2 = np.abs(weighting_response(f, name)) ** 2
    return float(np.sqrt(np.trapezoid(w2 * s, f)))


def _comfort_channels(result) -> dict[str, str]:
    """Channel -> weighting: Wk for vertical accelerations, We for rotational ones."""
    out = {}
    for name in result.channels:
        if name == "body.bounce.ddot" or (name.startswith("body_point.") and name.endswith(".az")):
            out[name] = "Wk"
        elif name in ("body.roll.ddot", "body.pitch.ddot"):
            out[name] = "We"
    return out


def ride_figures(result, skip: float = 1.0) -> dict:
    """Comfort, road-holding and working-space figures of a run, from ``skip`` seconds on (the start
    from rest on a rough road is a transient). Needs a run with the ride channels."""
    t = np.asarray(result.time)
    keep = t >= t[0] + skip
    if keep.sum() < 16:
        raise ValueError(
            f"the run has {int(keep.sum())} samples after the first {skip:g} s (from {t[0]:g} to {t[-1]:g} s); "
            "the figures need at least 16"
        )
    fs = 1.0 / float(np.median(np.diff(t)))
    out: dict = {"fs": fs, "duration": float(t[keep][-1] - t[keep][0]), "skip": skip, "comfort": {}, "tyres": {}}
    for name, w in _comfort_channels(result).items():
        fig = weighted_figures(result[name][keep], fs, w)
        axis = name.split(".")[1] if name.startswith("body.") else None
        if axis in ROTATION_FACTORS:
            fig["comfort_factor"] = ROTATION_FACTORS[axis]
        out["comfort"][name] = fig
    corners = sorted({n.split(".")[1] for n in result.channels if n.startswith("tyre.") and n.endswith(".load")})
    for c in corners:
        load, dyn = result[f"tyre.{c}.load"][keep], result[f"tyre.{c}.dynamic_load"][keep]
        static = float(np.median(load - dyn))
        d_rms = float(np.sqrt(np.mean((dyn - dyn.mean()) ** 2)))
        out["tyres"][c] = {
            "static_load": static,
            "dynamic_rms": d_rms,
            "dynamic_over_static": d_rms / static if static else float("nan"),
            "min_load": float(load.min()),
        }
    out["suspension"] = {}
    for name in result.channels:
        if name.startswith("strut.") and name.endswith(".compression"):
            s = result[name][keep]
            out["suspension"][name.split(".")[1]] = {
                "rms": float(np.sqrt(np.mean((s - s.mean()) ** 2))),
                "min": float(s.min()),
                "max": float(s.max()),
            }
    return out


def plot_spectra(result, path, skip: float = 1.0, channels=None, format: str | None = None) -> None:
    """PSDs of the comfort channels (or ``channels``) and their weighted spectra, one figure
    (``format``: of the file, by default from its suffix)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.asarray(result.time)
    keep = t >= t[0] + skip
    fs = 1.0 / float(np.median(np.diff(t)))
    chosen = dict(_comfort_channels(result))
    for c in channels or ():
        chosen.setdefault(c, None)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for name, w in chosen.items():
        f, s = psd(result[name][keep], fs)
        unit = result.units.get(name, "1")
        axes[0].loglog(f[1:], s[1:], label=f"{name} [({unit})^2/Hz]")
        if w is not None:
            axes[1].loglog(f[1:], np.abs(weighting_response(f[1:], w)) ** 2 * s[1:], label=f"{name}, {w}")
    axes[0].set(xlabel="frequency [Hz]", ylabel="PSD", title="power spectral densities (Welch)")
    axes[1].set(xlabel="frequency [Hz]", ylabel="weighted PSD", title="ISO 2631-1 weighted spectra")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        ax.set_xlim(0.1, fs / 2)
    fig.suptitle(result.label)
    fig.tight_layout()
    try:
        fig.savefig(path, dpi=110, format=format)
    finally:
        plt.close(fig)
