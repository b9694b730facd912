"""Scenarios: the inputs of a run and the times at which they are discontinuous.

A scenario is declared under ``scenarios.<name>`` of a circuit file::

    roll_50kNm:
      end_time: 3 s
      output_interval: 1 ms
      loads:                       # rectangular pulses at the body's centre of gravity
        - {kind: roll_moment, value: 50 kN*m, start: 0.1 s, duration: 0.01 s}
      flows:                       # prescribed flow histories into flow_source nodes
        tip: {flow: -0.1 l/s, start: 0 s, stop: 0.05 s, closing_time: 0 s}
      road:                        # tyre-contact displacements (z up) of named corners
        front_left: {kind: ramp, height: 3 cm, start: 0.1 s, duration: 0.3 s}
        rear_right:                # a list: its profiles add up
          - {kind: ramp, height: 3 cm, start: 0.1 s, duration: 0.3 s}
          - {kind: bump, height: -1 cm, start: 0.6 s, duration: 0.1 s}

Load kinds: ``bounce_force`` (N, positive up), ``roll_moment`` (N*m, positive pushes the right
side down), ``pitch_moment`` (N*m, positive pushes the nose down). A flow is constant between
``start`` and ``stop`` and then falls linearly to zero over ``closing_time`` (zero: at once).

Road profiles (:class:`RoadProfile`), with ``tau = (t - start)/duration`` and ``h`` the height
(positive raises the tyre contact): a ``ramp`` rises by ``h`` along a raised cosine,
``z = h*(1 - cos(pi*tau))/2``, and then stays at ``h``; a ``bump`` rises and falls back,
``z = h*(1 - cos(2*pi*tau))/2``. Both are C1 (displacement and velocity are continuous, the
acceleration jumps at ``start`` and ``start + duration``, where the integrator restarts). A corner
the scenario does not name stays on a flat road.

Signals (:mod:`hisnet.input.signals`). Every input takes one signal design: a load's ``shape`` (default
``pulse``, the rectangle above), a flow's ``shape`` (default ``history``, the flow above) and a road
profile's ``kind`` choose among ``pulse``, ``step``, ``ramp``, ``bump``, ``sine``, ``chirp`` and
``table``, with the keys each shape reads (a road takes no ``pulse`` or ``step``: its height enters
the tyre force with its rate)::

    loads:
      - {kind: roll_moment, shape: sine, amplitude: 1 kN*m, frequency: 2 Hz, duration: 5 s}
      - {kind: bounce_force, shape: table, points: [[0 s, 0 N], [1 s, 500 N]], interpolation: cubic}
    road:
      front_left: {kind: chirp, amplitude: 5 mm, frequency: 0.5 Hz, stop_frequency: 20 Hz, duration: 20 s}

Roads at a speed (``track``, :class:`RoadTrack`): a profile along the distance (:mod:`hisnet.input.roads`:
an ISO 8608 random road or a measured CSV profile) driven at ``speed``; each corner reads its side's
wheel path at its own distance ``start_distance + s(t) + x_corner``, so a rear wheel follows the front
one with the wheelbase delay ``(x_front - x_rear)/v``::

    track:
      speed: 20 m/s                # or {points: [[0 s, 10 m/s], [10 s, 30 m/s]]} (linear)
      profile: {type: iso8608, road_class: C, length: 1.5 km, seed: 1}

Lateral acceleration (``lateral_acceleration``, handling): one signal, or a list of them (summed), of
the car's lateral acceleration ``a_y`` (ISO 8855 y: positive to the left, a left-hand turn), with its
magnitude in ``value`` (``0.5 g_n``, ``4.9 m/s^2``). It needs ``vehicle.body.cg_height`` and loads the
body about its roll axis and the wheels through the roll centres and the unsprung masses
(:mod:`hisnet.physics.vehicle`, "Lateral acceleration")::

    lateral_acceleration: {shape: ramp, value: 0.8 g_n, start: 0.5 s, duration: 8 s}

Start (``start``). A run starts at ``rest`` (the default: :meth:`hisnet.assembly.system.System.initial_state`,
nothing moving or flowing, every node at the circuit's initial pressure) or ``steady``: at the steady
state of the inputs just after t = 0, as the first integration segment sees them (a pulse, a flow or
a step that begins at 0 is on; :meth:`Scenario.start_inputs`), found by
:func:`hisnet.assembly.operating.steady_state`. Every rate is zero there except those of the boundary states,
the mass that has left through each reservoir and flow source, which grow with a steady outflow from
0; a circuit that no reservoir holds keeps the fluid mass it has at rest. A line that draws a steady
flow before a valve closes, the classic water-hammer case::

    closure:
      end_time: 115 ms
      start: steady                # every segment already carries the 1.5 l/min, at Poiseuille's drop
      flows:
        end: {flow: -1.5 l/min, stop: 1 ms}

The inputs are held at their values at 0+ (a road's rate too, through the tyre's damping), so an
input that changes from 0 (a sine, a chirp) leaves the steady state at once. A flow source that
feeds a circuit without a reservoir has no steady state (its mass grows without bound); that, a
Newton iteration that does not converge and a steady state below zero absolute pressure are errors
at the ``start`` key, before the run. A ``y0`` given to
:func:`hisnet.run.solve.simulate` replaces the start. Every command that runs a scenario (``run``,
``analyze``, ``compare``, ``sweep``, ``layouts``, ``handling``'s manoeuvres) starts it so, and ``check``
finds its steady state; ``frf`` and ``modes`` read no scenario (they linearise at the static
equilibrium).

``body_points`` names points of the body (``{driver_seat: {x: 0.4 m, y: 0.35 m}}``) whose vertical
acceleration becomes the channel ``body_point.<name>.az`` (:mod:`hisnet.results`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from hisnet.input import roads
from hisnet.input.params import Param, nonnegative, positive
from hisnet.input.signals import INTERPOLATIONS, SHAPES, SWEEPS, Signal, check_times, read_csv_table

LOAD_KINDS = {"bounce_force": ("force", 0), "roll_moment": ("moment", 1), "pitch_moment": ("moment", 2)}
ROAD_KINDS = ("ramp", "bump", "sine", "chirp", "table")
FLOW_SHAPES = ("history",) + SHAPES

#: what a run starts from (see the module docstring, "Start")
STARTS = ("rest", "steady")
SCENARIO_PARAMS = (
    positive("end_time", "time", "simulated end time", example="3 s"),
    positive("output_interval", "time", "spacing of the output samples", default=1e-3),
    Param(
        "start",
        "choice",
        "the state at t = 0: `rest` (static, nothing flowing) or `steady` (the steady state of the inputs at 0+)",
        default="rest",
        choices=STARTS,
        example="steady",
    ),
)


_EXAMPLE = {"length": "3 cm", "flow": "-0.1 l/s", "load": "1 kN*m", "velocity": "20 m/s"}


def _signal_keys(mag: str, dim: str, mag_doc: str, shapes: tuple[str, ...]) -> dict[str, Param]:
    """Every signal key of an input whose magnitude key is ``mag`` (of dimension ``dim``)."""
    keys = {
        mag: Param(mag, dim, mag_doc, example=_EXAMPLE.get(dim)),
        "start": nonnegative("start", "time", "time the signal starts", default=0.0, example="0.1 s"),
        "duration": positive("duration", "time", "length of the pulse, ramp, bump, chirp (or sine)", example="0.3 s"),
        "rise_time": nonnegative(
            "rise_time", "time", "`step`: raised-cosine rise time (0: a jump)", default=0.0, example="20 ms"
        ),
        "amplitude": Param("amplitude", dim, "`sine`, `chirp`: amplitude", example=_EXAMPLE.get(dim)),
        "frequency": positive("frequency", "frequency", "`sine`: frequency; `chirp`: start frequency", example="2 Hz"),
        "stop_frequency": positive("stop_frequency", "frequency", "`chirp`: frequency at the end", example="20 Hz"),
        "phase": Param("phase", "angle", "`sine`, `chirp`: phase at `start`", default=0.0, example="90 deg"),
        "sweep": Param(
            "sweep", "choice", "`chirp`: frequency `linear` in time or `logarithmic`", default="linear", choices=SWEEPS
        ),
        "interpolation": Param(
            "interpolation",
            "choice",
            "`table`: between points `linear`, `cubic` (spline, C2), `pchip` (monotone, C1) or `previous` (held)",
            default="linear",
            choices=INTERPOLATIONS,
        ),
        "file": Param(
            "file", "str", "`table`: CSV file (relative to the circuit file), header `time [s], value [unit]`", None
        ),
    }
    per_shape = {
        "pulse": (mag, "start", "duration"),
        "step": (mag, "start", "rise_time"),
        "ramp": (mag, "start", "duration"),
        "bump": (mag, "start", "duration"),
        "sine": ("amplitude", "frequency", "phase", "start", "duration"),
        "chirp": ("amplitude", "frequency", "stop_frequency", "phase", "start", "duration", "sweep"),
        "table": ("interpolation", "file"),
    }
    optional = {("sine", "duration"): math.inf}
    out = {}
    for shape in shapes:
        if shape not in per_shape:
            continue
        ps = []
        for k in per_shape[shape]:
            p = keys[k]
            if (shape, k) in optional:
                p = replace(p, default=optional[(shape, k)])
            ps.append(p)
        out[shape] = tuple(ps)
    return keys, out


def _union(head: tuple[Param, ...], keys: dict[str, Param], shapes_of: dict[str, tuple]) -> tuple[Param, ...]:
    """One declaration per key for the documentation and the schema: a key some shape needs is
    optional here and says which shapes read it (the loader checks each shape's own keys)."""
    out = list(head)
    seen = {p.name for p in head}
    for name, p in keys.items():
        if name in seen:
            continue
        users = [s for s, ps in shapes_of.items() if any(q.name == name for q in ps)]
        default = p.default if not p.required else None
        doc = p.doc if p.doc.startswith("`") else f"{p.doc} ({', '.join(f'`{u}`' for u in users)})"
        out.append(replace(p, doc=doc, default=default))
    return tuple(out)


_LOAD_KEYS, LOAD_SHAPE_PARAMS = _signal_keys(
    "value", "load", "force (N) for bounce_force, moment (N*m) for roll and pitch moments", SHAPES
)
_LOAD_HEAD = (
    Param("kind", "choice", "what the load applies", choices=tuple(LOAD_KINDS)),
    Param("shape", "choice", "the signal's shape (`pulse`: a rectangle)", default="pulse", choices=SHAPES),
)
LOAD_PARAMS = _union(_LOAD_HEAD, _LOAD_KEYS, LOAD_SHAPE_PARAMS)
_LATERAL_KEYS, LATERAL_SHAPE_PARAMS = _signal_keys(
    "value", "acceleration", "lateral acceleration (positive to the left: a left-hand turn)", SHAPES
)
_LATERAL_HEAD = (Param("shape", "choice", "the signal's shape", default="step", choices=SHAPES),)
LATERAL_PARAMS = _union(_LATERAL_HEAD, _LATERAL_KEYS, LATERAL_SHAPE_PARAMS)
_HISTORY = (
    Param("flow", "flow", "flow into the circuit while the source runs (negative draws fluid out)"),
    nonnegative("start", "time", "time the flow starts", default=0.0),
    Param("stop", "time", "`history`: time the flow begins to stop", default=float("inf")),
    nonnegative("closing_time", "time", "`history`: time over which the flow falls to zero", default=0.0),
)
_FLOW_KEYS, FLOW_SHAPE_PARAMS = _signal_keys("flow", "flow", "flow into the circuit (negative draws fluid out)", SHAPES)
FLOW_SHAPE_PARAMS = {"history": _HISTORY, **FLOW_SHAPE_PARAMS}
_FLOW_HEAD = (
    Param(
        "shape",
        "choice",
        "the signal's shape (`history`: constant from `start` to `stop`, then closing)",
        default="history",
        choices=FLOW_SHAPES,
    ),
) + _HISTORY
FLOW_PARAMS = _union(_FLOW_HEAD, _FLOW_KEYS, FLOW_SHAPE_PARAMS)
_ROAD_KEYS, ROAD_SHAPE_PARAMS = _signal_keys(
    "height", "length", "rise of the tyre contact (negative lowers it)", ROAD_KINDS
)
_ROAD_HEAD = (
    Param(
        "kind",
        "choice",
        "shape: `ramp` (raised-cosine rise to `height`), `bump` (rise and fall), `sine`, `chirp`, `table`",
        choices=ROAD_KINDS,
    ),
)
ROAD_PARAMS = _union(_ROAD_HEAD, _ROAD_KEYS, ROAD_SHAPE_PARAMS)

TRACK_PARAMS = (
    Param(
        "speed",
        "velocity",
        "forward speed: a constant, or a mapping `{points: [[t, v], ...]}` read linearly",
        example="20 m/s",
    ),
    Param(
        "start_distance",
        "length",
        "distance along the road of the centre of gravity at t = 0",
        default=0.0,
        example="10 m",
    ),
)
PROFILE_TYPES = ("iso8608", "csv")
ISO8608_PARAMS = (
    Param("type", "choice", "`iso8608`: a random road to ISO 8608", choices=PROFILE_TYPES),
    Param(
        "road_class",
        "choice",
        "ISO 8608 class (sets `displacement_psd`)",
        default=None,
        choices=tuple(roads.ISO_CLASSES),
    ),
    Param(
        "displacement_psd",
        "volume",
        "G_d(n0) at n0 = 0.1 cycles/m, in m^3 (m^2 per cycle/m); instead of `road_class`",
        default=None,
        low=0.0,
        low_open=True,
        example="256e-6 m^3",
    ),
    Param("waviness", "dimensionless", "exponent w of G_d(n) = G_d(n0)*(n/n0)^-w", default=2.0, low=0.0, high=5.0),
    positive("longest_wavelength", "length", "longest wavelength of the band (1/n1)", default=1.0 / roads.ISO_BAND[0]),
    positive(
        "shortest_wavelength", "length", "shortest wavelength of the band (1/n2)", default=1.0 / roads.ISO_BAND[1]
    ),
    positive("length", "length", "length of the generated road (it repeats after it)", default=1000.0),
    positive("spacing", "length", "grid spacing of the generated heights (read by a C2 spline)", default=0.05),
    Param("seed", "int", "random seed of the phases (the same seed gives the same road)", default=0, low=0),
    Param(
        "coherence",
        "choice",
        "coherence of the left and right paths: `exponential` gamma^2 = exp(-decay*n*track), `identical`, "
        "`independent`",
        default="exponential",
        choices=roads.COHERENCE_MODELS,
    ),
    Param("coherence_decay", "dimensionless", "`exponential`: the decay constant", default=1.0, low=0.0),
    Param(
        "track",
        "length",
        "distance between the wheel paths (default: the vehicle's track, left minus right corner y)",
        default=None,
        low=0.0,
        low_open=True,
    ),
)
CSV_PROFILE_PARAMS = (
    Param("type", "choice", "`csv`: a measured profile", choices=PROFILE_TYPES),
    Param("file", "str", "CSV file (relative to the circuit file), header `distance [m], left [mm], right [mm]`"),
    Param(
        "interpolation",
        "choice",
        "between samples: `cubic` (spline, C2) or `linear` (a breakpoint at each sample)",
        default="cubic",
        choices=("cubic", "linear"),
    ),
)
BODY_POINT_PARAMS = (
    Param(
        "x",
        "length",
        "longitudinal position from the centre of gravity (forward positive)",
        default=0.0,
        example="0.4 m",
    ),
    Param("y", "length", "lateral position from the centre of gravity (left positive)", default=0.0, example="0.35 m"),
)


@dataclass
class Load:
    """A load at the centre of gravity: ``kind`` says what it applies, ``signal`` its history
    (default: the rectangular pulse of ``value`` from ``start`` for ``duration``)."""

    kind: str
    value: float = 0.0
    start: float = 0.0
    duration: float = 0.0
    signal: Signal | None = None

    def __post_init__(self):
        if self.signal is None:
            self.signal = Signal("pulse", magnitude=self.value, start=self.start, duration=self.duration)


@dataclass
class FlowHistory:
    flow: float
    start: float = 0.0
    stop: float = float("inf")
    closing_time: float = 0.0

    def __call__(self, t: float, piece: float | None = None) -> float:
        """Flow at time t. ``piece`` (default t) picks which piece of the history applies, so
        that an integration segment ending on a jump keeps its own piece up to its end."""
        tp = t if piece is None else piece
        if tp < self.start:
            return 0.0
        if tp < self.stop:
            return self.flow
        if self.closing_time > 0 and tp < self.stop + self.closing_time:
            return self.flow * max(0.0, 1.0 - (t - self.stop) / self.closing_time)
        return 0.0

    def breakpoints(self) -> list[float]:
        return [self.start, self.stop, self.stop + self.closing_time]


@dataclass
class RoadProfile:
    """A raised-cosine ``ramp`` or ``bump`` of the tyre contact of one corner (SI)."""

    kind: str
    height: float
    start: float = 0.0
    duration: float = 1.0

    def __call__(self, t: float, piece: float | None = None) -> tuple[float, float]:
        """Displacement (m) and velocity (m/s) at time t. ``piece`` (default t) picks the piece
        (before, during, after), as for :meth:`FlowHistory.__call__`."""
        tp = t if piece is None else piece
        end = self.start + self.duration
        if tp < self.start:
            return 0.0, 0.0
        if tp >= end:
            return (self.height if self.kind == "ramp" else 0.0), 0.0
        tau = min(max((t - self.start) / self.duration, 0.0), 1.0)
        w = np.pi if self.kind == "ramp" else 2.0 * np.pi  # phase rate over tau
        z = 0.5 * self.height * (1.0 - np.cos(w * tau))
        zd = 0.5 * self.height * w / self.duration * np.sin(w * tau)
        return float(z), float(zd)

    def breakpoints(self) -> list[float]:
        return [self.start, self.start + self.duration]


def _held(sig: Signal) -> bool:
    """Whether ``sig`` is constant between its breakpoints."""
    if sig.shape == "pulse" or (sig.shape == "step" and not sig.rise_time):
        return True
    return sig.shape == "table" and sig.interpolation == "previous"


class SignalFlow:
    """A source flow given by a :class:`~hisnet.input.signals.Signal` (m^3/s)."""

    def __init__(self, signal: Signal):
        self.signal = signal

    def __call__(self, t: float, piece: float | None = None) -> float:
        return self.signal(t, piece)[0]

    def breakpoints(self) -> list[float]:
        return self.signal.breakpoints()


class Speed:
    """Forward speed: a constant, or a table read linearly (held at its ends), with the distance
    travelled ``s(t)`` (its exact integral, piecewise quadratic)."""

    def __init__(self, constant: float | None = None, times=None, values=None):
        self.constant = constant
        if constant is None:
            self.t = np.asarray(times, dtype=float)
            self.v = np.asarray(values, dtype=float)
            seg = 0.5 * (self.v[1:] + self.v[:-1]) * np.diff(self.t)
            self.s_nodes = np.concatenate([[0.0], np.cumsum(seg)])

    def __call__(self, t: float, piece: float | None = None) -> tuple[float, float]:
        """Distance travelled since t = 0 (m) and speed (m/s) at time ``t``."""
        if self.constant is not None:
            return self.constant * t, self.constant
        tp = t if piece is None else piece
        t0, v0 = self.t[0], self.v[0]
        if tp <= t0:
            return v0 * (t - t0) - self._s0(), v0
        if tp >= self.t[-1]:
            return self.s_nodes[-1] + self.v[-1] * (t - self.t[-1]) - self._s0(), float(self.v[-1])
        i = int(np.searchsorted(self.t, tp, side="right")) - 1
        a = (self.v[i + 1] - self.v[i]) / (self.t[i + 1] - self.t[i])
        dt = t - self.t[i]
        return float(self.s_nodes[i] + self.v[i] * dt + 0.5 * a * dt * dt - self._s0()), float(self.v[i] + a * dt)

    def _s0(self) -> float:
        """Distance the table reaches at t = 0 (the table may start before or after 0)."""
        t0 = self.t[0]
        if 0.0 <= t0:
            return -self.v[0] * t0  # held speed before the table's first time
        i = int(np.searchsorted(self.t, 0.0, side="right")) - 1
        if i >= len(self.t) - 1:
            return self.s_nodes[-1] + self.v[-1] * (0.0 - self.t[-1])
        a = (self.v[i + 1] - self.v[i]) / (self.t[i + 1] - self.t[i])
        dt = -self.t[i]
        return self.s_nodes[i] + self.v[i] * dt + 0.5 * a * dt * dt

    def breakpoints(self) -> list[float]:
        """A speed table's times: the acceleration jumps there."""
        return [] if self.constant is not None else [float(v) for v in self.t]

    def distance_bounds(self, end_time: float) -> tuple[float, float]:
        """Least and greatest distance travelled over [0, end_time] (m)."""
        ts = np.concatenate([[0.0, end_time], [] if self.constant is not None else self.t])
        ts = ts[(ts >= 0) & (ts <= end_time)]
        s = [self(float(t))[0] for t in ts]
        return min(s), max(s)


@dataclass
class RoadTrack:
    """A road profile driven at a speed: each corner reads its side's wheel path at its own
    distance ``start_distance + s(t) + x_corner`` (see the module text)."""

    profile: roads.Profile
    speed: Speed
    start_distance: float = 0.0

    def wheel(self, x: float, side: str) -> TrackWheel:
        return TrackWheel(self, x, side)


class TrackWheel:
    """The road input of one corner on a :class:`RoadTrack`: height (m) and its rate (m/s)."""

    def __init__(self, track: RoadTrack, x: float, side: str):
        self.track, self.x, self.side = track, x, side
        self._path = track.profile.left if side == "left" else track.profile.right

    def __call__(self, t: float, piece: float | None = None) -> tuple[float, float]:
        s, v = self.track.speed(t, piece)
        z, slope = self._path(self.track.start_distance + s + self.x)
        return z, slope * v

    def many(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """:meth:`__call__` at each of the times ``t`` (the same floats), or None where it cannot be
        vectorised (a speed table or a profile other than a periodic spline)."""
        v = self.track.speed.constant
        many = getattr(self._path, "many", None)
        if v is None or many is None:
            return None
        z, slope = many(self.track.start_distance + v * t + self.x)
        return z, slope * v

    def breakpoints(self) -> list[float]:
        out = list(self.track.speed.breakpoints())
        nodes = self.track.profile.nodes
        v = self.track.speed.constant
        if nodes is not None and v:  # a linear profile's slope jumps at each sample the wheel passes
            out += list((nodes - self.track.start_distance - self.x) / v)  # (the loader asks a constant speed)
        return out


@dataclass
class BodyPoint:
    """A point of the body at ``(x, y)`` from the centre of gravity (m), whose vertical motion is
    ``z + y*phi - x*theta`` (:mod:`hisnet.physics.vehicle`)."""

    x: float = 0.0
    y: float = 0.0


@dataclass
class Scenario:
    """The inputs of one run, in SI."""

    name: str
    end_time: float
    output_interval: float = 1e-3
    loads: list[Load] = field(default_factory=list)
    flows: dict[str, FlowHistory] = field(default_factory=dict)
    road: dict[str, list[RoadProfile]] = field(default_factory=dict)
    track: RoadTrack | None = None  # the road at a speed; its corners' inputs are in ``road`` too
    body_points: dict[str, BodyPoint] = field(default_factory=dict)
    lateral: list[Signal] = field(default_factory=list)  # a_y(t) (m/s^2), summed
    lateral_gain: np.ndarray | None = None  # generalised load per unit a_y (Mechanics.lateral_load)
    start: str = "rest"  # one of STARTS: what the run starts from
    #: (line, column) of the ``start`` key in the circuit file (of the scenario when the key is not
    #: written), for the located error of a steady state that cannot be found; None: not from a file
    start_mark: tuple[int | None, int | None] | None = None

    def lateral_acceleration(self, t: float, piece: float | None = None) -> float:
        """The lateral acceleration a_y at time t (m/s^2, positive to the left)."""
        return float(sum(sig(t, piece)[0] for sig in self.lateral))

    def breakpoints(self) -> list[float]:
        """Sorted times inside (0, end_time) where an input jumps: the integrator restarts there."""
        pts = set()
        for sig in self.lateral:
            pts.update(sig.breakpoints())
        for ld in self.loads:
            pts.update(ld.signal.breakpoints())
        for fl in self.flows.values():
            pts.update(fl.breakpoints())
        for profiles in self.road.values():
            for pr in profiles:
                pts.update(pr.breakpoints())
        return sorted(t for t in pts if 0.0 < t < self.end_time and np.isfinite(t))

    def generalised_loads(self, t: float, n_dof: int) -> np.ndarray:
        """Force/moment on each mechanical degree of freedom at time t (body DOFs first).

        Pitch moments go to DOF 2, which exists only on a body with pitch inertia (the loader
        refuses a pitch moment otherwise).

        The integrator (hisnet/run/solve.py, ``_Inputs``) holds a segment's loads when they cannot
        change inside it (:meth:`loads_vary` false: pulses, held steps) and otherwise reads
        :meth:`load_input` at every time."""
        return self.load_input(t, n_dof)

    def load_input(self, t: float, n_dof: int, piece: float | None = None) -> np.ndarray:
        """Force/moment on each mechanical degree of freedom at time t, each load's signal taking
        its piece from ``piece`` (default t), as :meth:`road_input` does."""
        f = np.zeros(n_dof)
        for ld in self.loads:
            f[LOAD_KINDS[ld.kind][1]] += ld.signal(t, piece)[0]
        if self.lateral and self.lateral_gain is not None:
            f += self.lateral_gain * self.lateral_acceleration(t, piece)
        return f

    def loads_vary(self) -> bool:
        """Whether a load changes inside a segment between breakpoints (a sine, chirp, ramp, bump,
        step rise or non-held table): the integrator must then evaluate the loads at every time."""
        return any(not _held(sig) for sig in [ld.signal for ld in self.loads] + list(self.lateral))

    def road_input(
        self, t: float, corners: list[str], piece: float | None = None
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Tyre-contact displacement (m) and velocity (m/s) of each of ``corners`` at time t (s),
        as two arrays in that order, or None when the scenario has no road input (flat road).

        ``piece`` (s, default t) is a time inside the integration segment: each profile takes its
        piece (before, during or after) from it, so a segment ending where a ramp starts or stops
        evaluates its own piece up to its end.
        """
        if not self.road:
            return None
        z = np.zeros(len(corners))
        zd = np.zeros(len(corners))
        for k, c in enumerate(corners):
            for pr in self.road.get(c, ()):
                dz, dzd = pr(t, piece)
                z[k] += dz
                zd[k] += dzd
        return z, zd

    def road_record(self, times, corners: list[str]) -> tuple[np.ndarray, np.ndarray] | None:
        """:meth:`road_input` at each of ``times``, as two arrays of rows (times) by ``corners``, or
        None for a flat road: a road driven at a constant speed evaluated for all times at once (the
        same floats as time by time), any other input time by time."""
        if not self.road:
            return None
        t = np.asarray(times, dtype=float)
        z = np.zeros((len(t), len(corners)))
        zd = np.zeros((len(t), len(corners)))
        for k, c in enumerate(corners):
            for pr in self.road.get(c, ()):
                both = pr.many(t) if hasattr(pr, "many") else None
                if both is None:
                    both = np.array([pr(float(tk), None) for tk in t]).reshape(len(t), 2).T
                z[:, k] += both[0]
                zd[:, k] += both[1]
        return z, zd

    def source_flows(self, t: float, names: list[str], piece: float | None = None) -> np.ndarray:
        return np.array([self.flows[n](t, piece) if n in self.flows else 0.0 for n in names])

    def start_inputs(self, n_dof: int, sources: list[str], corners: list[str]):
        """The inputs just after t = 0, as the run's first integration segment sees them at its
        start (each signal on the piece that begins at 0, so a pulse or a flow starting at 0 is on):
        the generalised loads (N, N*m per degree of freedom), the flows of ``sources`` (m^3/s) and
        the road input ``(z_r, z_r')`` of ``corners`` (m, m/s; None: a flat road)."""
        pts = self.breakpoints()
        piece = 0.5 * (pts[0] if pts else self.end_time)  # inside the first segment, as solve._Inputs
        return (
            self.load_input(0.0, n_dof, piece),
            self.source_flows(0.0, sources, piece),
            self.road_input(0.0, corners, piece),
        )


def road_record(scenario, times, corners: list[str]) -> tuple[np.ndarray, np.ndarray] | None:
    """``scenario.road_input`` at each of ``times`` as two arrays of rows (times) by ``corners`` (m
    and m/s), or None for a flat road: :meth:`Scenario.road_record` where the scenario has it, time
    by time for any other object with a ``road_input`` (the frequency responses' drives)."""
    if not getattr(scenario, "road", None):
        return None
    if hasattr(scenario, "road_record"):
        return scenario.road_record(times, corners)
    rows = [scenario.road_input(float(tk), corners) for tk in times]
    if not rows or rows[0] is None:
        return None
    return np.array([r[0] for r in rows]), np.array([r[1] for r in rows])


# -- reading scenario inputs from a circuit file ---------------------------------------------------
# hisnet.input.loader calls these with its reader ``r`` (``r.params`` reads declared keys with located
# errors, ``r.issue`` records one); they return the input, or None after recording what is wrong.


def _describe(raw) -> str:
    from hisnet.input.yamlio import describe

    return describe(raw)


def _base_dir(r) -> Path:
    return Path(r.file).parent if getattr(r, "file", None) else Path.cwd()


def _shape(r, m, path, head) -> str | None:
    """The shape named by the first declared key of ``head`` (``shape`` or a road's ``kind``)."""
    p = next((q for q in head if q.name == "shape"), head[0])
    raw = m.get(p.name, p.default if not p.required else None)
    if raw is None or raw not in p.choices:
        return None  # r.params reports it
    return raw


def _read_signal(r, m, path, head, shape_params, magnitude: str, dim: str):
    """A :class:`Signal` from mapping ``m`` with the keys of its shape (``head`` are read too)."""
    shape = _shape(r, m, path, head)
    params = shape_params.get(shape, ())
    names = {p.name for p in params}
    extra_head = tuple(p for p in head if p.name not in names)
    values, _ = r.params(m, path, extra_head + params, extra=("points",) if shape == "table" else ())
    if shape is None or any(values.get(p.name) is None and p.required for p in extra_head + params):
        return None, values
    if shape not in {"pulse", "step", "ramp", "bump", "sine", "chirp", "table"}:
        return None, values  # not a signal shape (a flow's `history`): the caller builds it
    if shape == "table":
        sig = _read_table(r, m, path, values, dim)
        return sig, values
    kw = {k: values[k] for k in ("start", "duration", "rise_time", "amplitude", "frequency", "phase") if k in values}
    if magnitude in values:
        kw["magnitude"] = values[magnitude]
    if shape == "chirp":
        kw.update(stop_frequency=values["stop_frequency"], sweep=values["sweep"])
    return Signal(shape, **kw), values


def _read_table(r, m, path, values, dim: str):
    pts, fname = m.get("points"), values.get("file")
    if (pts is None) == (fname is None):
        r.issue(
            "schema",
            path,
            "a table needs its points inline or from a file, one of the two",
            m,
            "points" if pts is not None else None,
            expected="`points: [[0 s, 0 kN], [1 s, 2 kN]]` or `file: inputs.csv`",
            found="both" if pts is not None else "neither",
            hint="keep one of `points` and `file`",
        )
        return None
    if fname is not None:
        f = _base_dir(r) / fname
        cols, err = read_csv_table(f, ("time", "value"), ("time", dim))
        if err:
            r.issue(
                "value",
                f"{path}.file",
                err,
                m,
                "file",
                expected="a CSV table with units in its header",
                found=str(fname),
                hint="write a header such as `time [s], value [kN]` and one row per point",
            )
            return None
        times, vals = cols
    else:
        times, vals = _read_points(r, m, f"{path}.points", "points", ("time", dim))
        if times is None:
            return None
    bad = check_times(times)
    if bad:
        r.issue(
            "value",
            f"{path}.{'file' if fname else 'points'}",
            bad,
            m,
            "file" if fname else "points",
            expected="increasing times",
            found=f"{len(times)} points",
            hint="sort the points by time",
        )
        return None
    return Signal("table", times=times, values=vals, interpolation=values["interpolation"])


def _read_points(r, m, path, key, dims):
    """Inline ``[[a, b], ...]`` pairs of quantities, converted to SI with ``dims``."""
    from hisnet.input import units

    raw = m.get(key)
    if not isinstance(raw, list) or not raw:
        r.issue(
            "schema",
            path,
            f"expected a list of [{dims[0]}, value] pairs, got {_describe(raw)}",
            m,
            key,
            expected="`[[0 s, 0 kN], [1 s, 2 kN]]`",
            found=_describe(raw),
            hint="write one [time, value] per point",
        )
        return None, None
    cols = [[], []]
    ok = True
    for i, item in enumerate(raw):
        if not isinstance(item, list) or len(item) != 2:
            r.issue(
                "schema",
                f"{path}[{i}]",
                f"expected a [{dims[0]}, value] pair, got {_describe(item)}",
                raw,
                i,
                expected="a list of two quantities",
                found=_describe(item),
                hint="write e.g. `[0.5 s, 2 kN]`",
            )
            ok = False
            continue
        for j, (q, dim) in enumerate(zip(item, dims)):
            try:
                cols[j].append(units.to_si(q, dim))
            except units.QuantityError as exc:
                r.issue(
                    "unit",
                    f"{path}[{i}][{j}]",
                    str(exc),
                    raw,
                    i,
                    expected=units.describe_dimension(dim),
                    found=_describe(q),
                    hint=f"write the unit with the number, e.g. `1 {_si_unit(dim)}`",
                )
                ok = False
    if not ok:
        return None, None
    return np.array(cols[0]), np.array(cols[1])


def _si_unit(dim: str) -> str:
    from hisnet.input import units

    return units.DIMENSIONS.get(dim, ("",))[0].replace("**", "^")


def read_load(r, m, path, has_pitch: bool) -> Load | None:
    """One entry of ``<scenario>.loads``."""
    kind = m.get("kind")
    dim = LOAD_KINDS[kind][0] if isinstance(kind, str) and kind in LOAD_KINDS else "force"  # else refused below
    sig, values = _read_signal(r, m, path, _LOAD_HEAD, LOAD_SHAPE_PARAMS, "value", dim)
    if values.get("kind") == "pitch_moment" and not has_pitch:
        r.issue(
            "value",
            f"{path}.kind",
            "a pitch moment needs a body with pitch_inertia",
            m,
            "kind",
            expected="a body with `pitch_inertia`",
            found="a body without it (a roll-plane car)",
            hint="add vehicle.body.pitch_inertia, or remove this load",
        )
        return None
    if sig is None or values.get("kind") is None:
        return None
    return Load(values["kind"], sig.magnitude, sig.start, sig.duration, signal=sig)


def read_flow(r, m, path):
    """One entry of ``<scenario>.flows``: a :class:`FlowHistory` or a :class:`SignalFlow`."""
    sig, values = _read_signal(r, m, path, _FLOW_HEAD[:1], FLOW_SHAPE_PARAMS, "flow", "flow")
    if values.get("shape") == "history":
        if all(values.get(p.name) is not None for p in _HISTORY):
            return FlowHistory(**{p.name: values[p.name] for p in _HISTORY})
        return None
    return SignalFlow(sig) if sig is not None else None


def read_road_profile(r, m, path):
    """One road profile under a corner (a :class:`Signal` of the tyre-contact height)."""
    sig, _ = _read_signal(r, m, path, _ROAD_HEAD, ROAD_SHAPE_PARAMS, "height", "length")
    if sig is not None and sig.shape in ("ramp", "bump"):
        return RoadProfile(sig.shape, sig.magnitude, sig.start, sig.duration)
    return sig


def read_lateral(r, m, path, body, corners):
    """``<scenario>.lateral_acceleration``: ``(signals, load per unit a_y)``, or None (absent, or
    wrong after recording what is wrong). ``body`` holds the body's SI values, ``corners`` the loaded
    corner elements."""
    raw = m.get("lateral_acceleration")
    if raw is None:
        return None
    lpath = f"{path}.lateral_acceleration"
    items = raw if isinstance(raw, list) else [raw]
    signals = []
    for i, item in enumerate(items):
        ipath = f"{lpath}[{i}]" if isinstance(raw, list) else lpath
        if not isinstance(item, dict):
            r.issue(
                "schema",
                ipath,
                f"expected a signal mapping, got {_describe(item)}",
                raw if isinstance(raw, list) else m,
                i if isinstance(raw, list) else "lateral_acceleration",
                expected="a mapping such as `{shape: step, value: 0.5 g_n, start: 1 s}`",
                found=_describe(item),
                hint="write the signal's keys in braces, or a list of such signals",
            )
            continue
        sig, _ = _read_signal(r, item, ipath, _LATERAL_HEAD, LATERAL_SHAPE_PARAMS, "value", "acceleration")
        if sig is not None:
            signals.append(sig)
    body = body or {}
    if body.get("cg_height") is None:
        r.issue(
            "value",
            lpath,
            "a lateral acceleration needs the height of the body's centre of gravity",
            m,
            "lateral_acceleration",
            expected="`vehicle.body.cg_height` and each corner's `roll_centre_height` and `unsprung_cg_height`",
            found="a body without `cg_height`",
            hint="add e.g. `cg_height: 0.55 m` under vehicle.body",
        )
        return None
    if not signals or r.issues:
        return None
    from hisnet.physics.vehicle import Mechanics

    values = {n: getattr(c, "values", c) for n, c in corners.items()}
    return signals, Mechanics(body, values).lateral_load


def read_body_points(r, m, path) -> dict[str, BodyPoint]:
    out: dict[str, BodyPoint] = {}
    raw = m.get("body_points")
    if raw is None:
        return out
    if not r.is_mapping(
        raw, f"{path}.body_points", m, "body_points", "write `{seat: {x: 0.4 m, y: 0.35 m}}`", what=" name -> point"
    ):
        return out
    for name, pm in raw.items():
        ppath = f"{path}.body_points.{name}"
        if not r.is_mapping(pm, ppath, raw, name, "write `{x: 0.4 m, y: 0.35 m}`", what=" {x, y}"):
            continue
        v, _ = r.params(pm, ppath, BODY_POINT_PARAMS)
        if v.get("x") is not None and v.get("y") is not None:
            out[str(name)] = BodyPoint(v["x"], v["y"])
    return out


def read_track(r, m, path, corners, end_time) -> RoadTrack | None:
    """``<scenario>.track``: a profile driven at a speed. ``corners`` maps corner names to their
    loaded elements (``values`` with ``x`` and ``y``)."""
    raw = m.get("track")
    if raw is None:
        return None
    tpath = f"{path}.track"
    if not r.is_mapping(
        raw, tpath, m, "track", "write `track: {speed: 20 m/s, profile: {type: iso8608, road_class: C}}`"
    ):
        return None
    sp_raw = raw.get("speed")
    speed_params = TRACK_PARAMS[1:] if isinstance(sp_raw, dict) else TRACK_PARAMS
    v, _ = r.params(raw, tpath, speed_params, extra=("profile",) + (("speed",) if isinstance(sp_raw, dict) else ()))
    speed = None
    if isinstance(sp_raw, dict):
        for key in sp_raw:
            if key != "points":
                r.issue(
                    "schema",
                    f"{tpath}.speed.{key}",
                    "unknown key",
                    sp_raw,
                    key,
                    expected="`points`",
                    found=str(key),
                    hint="a speed table is `speed: {points: [[0 s, 10 m/s], [10 s, 30 m/s]]}`",
                )
        t, vals = _read_points(r, sp_raw, f"{tpath}.speed.points", "points", ("time", "velocity"))
        if t is not None:
            bad = check_times(t)
            if bad:
                r.issue(
                    "value",
                    f"{tpath}.speed.points",
                    bad,
                    sp_raw,
                    "points",
                    expected="increasing times",
                    found=f"{len(t)} points",
                    hint="sort the points by time",
                )
            else:
                speed = Speed(None, t, vals)
    elif v.get("speed") is not None:
        speed = Speed(v["speed"])
    pm = raw.get("profile")
    ppath = f"{tpath}.profile"
    if not isinstance(pm, dict):
        r.issue(
            "schema",
            ppath,
            "missing profile" if pm is None else f"expected a mapping, got {_describe(pm)}",
            raw,
            "profile" if pm is not None else None,
            expected="a mapping with `type: iso8608` or `type: csv`",
            found=_describe(pm),
            hint="write `profile: {type: iso8608, road_class: C, seed: 1}`",
        )
        return None
    ptype = pm.get("type")
    if ptype not in PROFILE_TYPES:
        r.params(pm, ppath, ISO8608_PARAMS[:1], extra=tuple(p.name for p in ISO8608_PARAMS + CSV_PROFILE_PARAMS))
        return None
    ys = [c.values.get("y") for c in corners.values()]
    lefts = [y for y in ys if y is not None and y > 0]
    rights = [y for y in ys if y is not None and y < 0]
    vehicle_track = (np.mean(lefts) - np.mean(rights)) if lefts and rights else None
    profile = None
    if ptype == "iso8608":
        pv, _ = r.params(pm, ppath, ISO8608_PARAMS)
        if not all(pv.get(p.name) is not None for p in ISO8608_PARAMS if p.required or p.default is not None):
            return None
        if (pv["road_class"] is None) == (pv["displacement_psd"] is None):
            r.issue(
                "schema",
                ppath,
                "give the road's roughness as `road_class` or `displacement_psd`, one of the two",
                pm,
                "road_class" if pv["road_class"] is not None else None,
                expected="`road_class: C` or `displacement_psd: 256e-6 m^3`",
                found="both" if pv["road_class"] is not None else "neither",
                hint="keep one of the two",
            )
            return None
        if pv["shortest_wavelength"] >= pv["longest_wavelength"]:
            r.issue(
                "value",
                f"{ppath}.shortest_wavelength",
                "the band is empty: shortest >= longest wavelength",
                pm,
                "shortest_wavelength",
                expected="a wavelength below `longest_wavelength`",
                found=f"{pv['shortest_wavelength']:g} m",
                hint="e.g. `shortest_wavelength: 0.35 m`",
            )
            return None
        if pv["length"] < pv["longest_wavelength"] or pv["spacing"] > pv["shortest_wavelength"] / 4:
            key = "length" if pv["length"] < pv["longest_wavelength"] else "spacing"
            r.issue(
                "value",
                f"{ppath}.{key}",
                "the road cannot hold its band: its length must reach the longest "
                "wavelength and its spacing at most a quarter of the shortest",
                pm,
                key if key in pm else None,
                expected="length >= longest_wavelength, spacing <= shortest_wavelength/4",
                found=f"length {pv['length']:g} m, spacing {pv['spacing']:g} m",
                hint="lengthen the road or refine its spacing",
            )
            return None
        track_width = pv["track"] if pv["track"] is not None else vehicle_track
        if track_width is None and pv["coherence"] == "exponential":
            r.issue(
                "value",
                f"{ppath}.track",
                "the exponential coherence needs the distance between the wheel paths",
                pm,
                None,
                expected="`track: 1.5 m`",
                found="corners on one side only",
                hint="give `track`, or `coherence: identical`",
            )
            return None
        gd0 = roads.ISO_CLASSES[pv["road_class"]] if pv["road_class"] else pv["displacement_psd"]
        profile = roads.iso8608(
            gd0,
            pv["waviness"],
            (1.0 / pv["longest_wavelength"], 1.0 / pv["shortest_wavelength"]),
            pv["length"],
            pv["spacing"],
            pv["seed"],
            pv["coherence"],
            track_width or 0.0,
            pv["coherence_decay"],
        )
    else:
        pv, _ = r.params(pm, ppath, CSV_PROFILE_PARAMS)
        if pv.get("file") is None:
            return None
        cols, err = read_csv_table(_base_dir(r) / pv["file"], ("distance", "left", "right"), ("length",) * 3)
        if err:
            r.issue(
                "value",
                f"{ppath}.file",
                err,
                pm,
                "file",
                expected="a CSV profile with units in its header",
                found=str(pv["file"]),
                hint="header `distance [m], left [mm], right [mm]`, one row per sample",
            )
            return None
        bad = check_times(cols[0])
        if bad:
            r.issue(
                "value",
                f"{ppath}.file",
                bad.replace("abscissae", "distances"),
                pm,
                "file",
                expected="increasing distances",
                found=str(pv["file"]),
                hint="sort the rows by distance",
            )
            return None
        if pv["interpolation"] == "linear" and (speed is None or speed.constant is None):
            r.issue(
                "value",
                f"{ppath}.interpolation",
                "a linear profile needs a constant speed (its breakpoints are the times each wheel passes a sample)",
                pm,
                "interpolation",
                expected="`interpolation: cubic`",
                found="linear with a speed table",
                hint="use `interpolation: cubic`",
            )
            return None
        profile = roads.measured(cols[0], cols[1], cols[2], pv["interpolation"])
    if speed is None or profile is None:
        return None
    track = RoadTrack(profile, speed, v.get("start_distance") or 0.0)
    xs = [c.values.get("x") or 0.0 for c in corners.values()]
    lo, hi = profile.x_range
    if end_time is not None and xs and np.isfinite(lo):
        s_lo, s_hi = speed.distance_bounds(end_time)
        reach = (track.start_distance + s_lo + min(xs), track.start_distance + s_hi + max(xs))
        if reach[0] < lo or reach[1] > hi:
            r.issue(
                "value",
                f"{ppath}.file",
                f"the wheels travel from {reach[0]:.4g} m to {reach[1]:.4g} m, beyond "
                f"the profile's {lo:.4g} m to {hi:.4g} m",
                pm,
                "file",
                expected="a profile covering the run",
                found=f"{lo:.4g} m to {hi:.4g} m",
                hint="shorten end_time, lower the speed or set start_distance",
            )
            return None
    return track


def track_wheels(track: RoadTrack, corners) -> dict[str, TrackWheel]:
    """The road input of each corner on ``track``: left for ``y > 0``, right for ``y < 0`` (a
    corner on the centre line reads the left path)."""
    out = {}
    for name, c in corners.items():
        vals = getattr(c, "values", c)
        side = "right" if (vals.get("y") or 0.0) < 0 else "left"
        out[str(name)] = track.wheel(vals.get("x") or 0.0, side)
    return out
