"""Input signals: one design for every scenario input (loads, source flows, road heights).

A signal is a function of time with its rate and the times where it is not smooth. Every input
of a scenario takes one, chosen by its ``shape`` (a road profile under a corner names it ``kind``):

``pulse``   ``m`` from ``start`` for ``duration``, zero elsewhere (a rectangle; the default of loads).
``step``    zero before ``start``, ``m`` after; with ``rise_time`` > 0 the rise is a raised cosine.
``ramp``    a raised-cosine rise by ``m`` over ``duration``, ``m*(1 - cos(pi*tau))/2``, then held.
``bump``    a raised-cosine rise and fall, ``m*(1 - cos(2*pi*tau))/2``, zero after ``duration``.
``sine``    ``amplitude*sin(2*pi*frequency*(t - start) + phase)`` from ``start`` for ``duration``.
``chirp``   a sine whose frequency sweeps from ``start_frequency`` to ``stop_frequency`` over
            ``duration``, linearly in time (``sweep: linear``) or geometrically (``logarithmic``).
``table``   values at times, inline (``points: [[0 s, 0 kN], [1 s, 2 kN]]``) or from a CSV file
            whose header names each column's unit (``time [s], value [kN]``), interpolated
            ``linear``, ``cubic`` (a not-a-knot spline, C2), ``pchip`` (monotone cubic, C1) or
            ``previous`` (held); held at its end values outside its times.

``m`` is the input's magnitude key: ``value`` for a load, ``flow`` for a flow, ``height`` for a road.
``tau = (t - start)/duration``.

Breakpoints. The integrator restarts at every breakpoint (:meth:`hisnet.input.scenarios.Scenario.breakpoints`).
A signal lists the times where it, its rate or its second derivative jump (a road's height enters the
tyre force with its rate, so a jump of the rate's slope still changes the force's smoothness): pulse
and step edges, both ends of a ramp, bump, sine or chirp, every node of a ``linear``, ``pchip`` or
``previous`` table, and the two end nodes of a ``cubic`` table (C2 inside).

``piece``. A signal evaluated with ``piece`` (a time inside the integration segment) takes the piece
of its definition that holds at ``piece`` and evaluates that piece's formula at ``t``, so a segment
ending on a jump keeps its own piece up to its end (as :class:`hisnet.input.scenarios.FlowHistory` does).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

SHAPES = ("pulse", "step", "ramp", "bump", "sine", "chirp", "table")
INTERPOLATIONS = ("linear", "cubic", "pchip", "previous")
SWEEPS = ("linear", "logarithmic")


@dataclass
class Signal:
    """A scalar input history (SI). ``magnitude`` is the pulse/step/ramp/bump height."""

    shape: str
    magnitude: float = 0.0
    start: float = 0.0
    duration: float = math.inf
    rise_time: float = 0.0
    amplitude: float = 0.0
    frequency: float = 0.0
    phase: float = 0.0
    stop_frequency: float = 0.0
    sweep: str = "linear"
    times: np.ndarray | None = None
    values: np.ndarray | None = None
    interpolation: str = "linear"
    _spline: object = field(default=None, repr=False)

    def __post_init__(self):
        if self.shape == "table":
            self.times = np.asarray(self.times, dtype=float)
            self.values = np.asarray(self.values, dtype=float)
            if self.interpolation == "cubic" and len(self.times) >= 3:
                from scipy.interpolate import CubicSpline

                self._spline = CubicSpline(self.times, self.values, bc_type="not-a-knot")
            elif self.interpolation == "pchip" and len(self.times) >= 3:
                from scipy.interpolate import PchipInterpolator

                self._spline = PchipInterpolator(self.times, self.values)

    # -- evaluation -------------------------------------------------------------------------------
    def __call__(self, t: float, piece: float | None = None) -> tuple[float, float]:
        """Value and rate (per second) at time ``t``; ``piece`` picks the piece (default ``t``)."""
        tp = t if piece is None else piece
        s = self.shape
        if s == "table":
            return self._table(t, tp)
        end = self.start + self.duration
        if s == "step":
            if tp < self.start:
                return 0.0, 0.0
            if self.rise_time > 0 and tp < self.start + self.rise_time:
                return _raised(self.magnitude, (t - self.start) / self.rise_time, self.rise_time, math.pi)
            return self.magnitude, 0.0
        if tp < self.start or tp >= end:
            if s == "ramp" and tp >= end:
                return self.magnitude, 0.0
            return 0.0, 0.0
        if s == "pulse":
            return self.magnitude, 0.0
        if s in ("ramp", "bump"):
            w = math.pi if s == "ramp" else 2.0 * math.pi
            return _raised(self.magnitude, (t - self.start) / self.duration, self.duration, w)
        if s == "sine":
            arg = 2.0 * math.pi * self.frequency * (t - self.start) + self.phase
            return self.amplitude * math.sin(arg), self.amplitude * 2.0 * math.pi * self.frequency * math.cos(arg)
        if s == "chirp":
            ph, f = self._chirp_phase(t - self.start)
            return self.amplitude * math.sin(ph), self.amplitude * 2.0 * math.pi * f * math.cos(ph)
        raise ValueError(f"unknown signal shape {s!r}")

    def value(self, t: float, piece: float | None = None) -> float:
        return self(t, piece)[0]

    def _chirp_phase(self, tau: float) -> tuple[float, float]:
        """Phase (rad, from ``phase``) and instantaneous frequency (Hz) ``tau`` seconds in."""
        f0, f1, d = self.frequency, self.stop_frequency, self.duration
        if self.sweep == "logarithmic" and f0 > 0 and f1 > 0 and f1 != f0:
            k = math.log(f1 / f0) / d
            return self.phase + 2.0 * math.pi * f0 * math.expm1(k * tau) / k, f0 * math.exp(k * tau)
        rate = (f1 - f0) / d
        return self.phase + 2.0 * math.pi * (f0 * tau + 0.5 * rate * tau * tau), f0 + rate * tau

    def _table(self, t: float, tp: float) -> tuple[float, float]:
        x, y = self.times, self.values
        if len(x) == 1 or tp <= x[0]:
            return float(y[0]), 0.0
        if tp >= x[-1]:
            return float(y[-1]), 0.0
        if self._spline is not None:
            tt = min(max(t, x[0]), x[-1])
            return float(self._spline(tt)), float(self._spline(tt, 1))
        i = bisect.bisect_right(x, tp) - 1  # the interval [x_i, x_i+1) holding the piece time
        if self.interpolation == "previous":
            return float(y[i]), 0.0
        slope = (y[i + 1] - y[i]) / (x[i + 1] - x[i])
        return float(y[i] + slope * (t - x[i])), float(slope)

    # -- what the integrator needs ----------------------------------------------------------------
    def breakpoints(self) -> list[float]:
        """Times where the signal, its rate or its second derivative jump (see the module text)."""
        s = self.shape
        if s == "table":
            if self.interpolation == "cubic" and len(self.times) >= 3:
                return [float(self.times[0]), float(self.times[-1])]
            return [float(v) for v in self.times]
        if s == "step":
            return [self.start] + ([self.start + self.rise_time] if self.rise_time > 0 else [])
        return [self.start, self.start + self.duration]

    def active_until(self) -> float:
        """The last time the signal changes (its last breakpoint; infinity for an endless sine)."""
        return max(self.breakpoints())


def _raised(m: float, tau: float, length: float, w: float) -> tuple[float, float]:
    """``m*(1 - cos(w*tau))/2`` and its time rate, ``tau`` in [0, 1] over ``length`` seconds."""
    tau = min(max(tau, 0.0), 1.0)
    return 0.5 * m * (1.0 - math.cos(w * tau)), 0.5 * m * w / length * math.sin(w * tau)


def read_csv_table(path, columns: tuple[str, ...], dims: tuple[str, ...]) -> tuple[list[np.ndarray], str | None]:
    """Columns of a CSV file whose header names each column and its unit, ``time [s], value [kN]``
    (or ``time (s)``), converted to SI with the dimensions ``dims`` in column order. Returns the
    arrays, or ``([], message)`` saying what is wrong. ``#`` starts a comment line."""
    from hisnet.input import units

    try:
        lines = [ln.strip() for ln in open(path, encoding="utf-8").read().splitlines()]
    except OSError as exc:
        return [], f"cannot read {path}: {exc.strerror}"
    lines = [ln for ln in lines if ln and not ln.startswith("#")]
    if len(lines) < 2:
        return [], f"{path}: expected a header line and at least one row"
    head = [h.strip() for h in lines[0].split(",")]
    if len(head) != len(columns):
        return [], f"{path}: expected {len(columns)} columns ({', '.join(columns)}), the header has {len(head)}"
    scales = []
    for h, name, dim in zip(head, columns, dims):
        unit = None
        for a, b in (("[", "]"), ("(", ")")):
            if a in h and h.endswith(b):
                unit = h[h.index(a) + 1 : -1].strip()
        if not unit:
            return [], f"{path}: header column {h!r} names no unit; write e.g. `{name} [{_si(dim)}]`"
        try:
            scales.append(units.to_si(f"1 {unit}", dim))
        except units.QuantityError as exc:
            return [], f"{path}: header column {h!r}: {exc}"
    rows = []
    for k, ln in enumerate(lines[1:], start=2):
        try:
            rows.append([float(v) for v in ln.split(",")])
        except ValueError:
            return [], f"{path}: data line {k} is not {len(columns)} numbers: {ln!r}"
        if len(rows[-1]) != len(columns):
            return [], f"{path}: data line {k} has {len(rows[-1])} values, expected {len(columns)}"
    arr = np.array(rows, dtype=float)
    return [arr[:, j] * scales[j] for j in range(len(columns))], None


def _si(dim: str) -> str:
    from hisnet.input import units

    return units.DIMENSIONS.get(dim, (dim,))[0].replace("**", "^")


def check_times(times: np.ndarray) -> str | None:
    """Why ``times`` cannot be a table's abscissa (strictly increasing, finite), or None."""
    if len(times) == 0:
        return "the table has no points"
    if not np.all(np.isfinite(times)):
        return "the table's abscissae are not all finite"
    if len(times) > 1 and np.any(np.diff(times) <= 0):
        k = int(np.argmax(np.diff(times) <= 0))
        return f"the table's abscissae must increase strictly (point {k + 1} is not before point {k + 2})"
    return None
