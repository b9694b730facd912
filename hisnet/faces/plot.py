"""Time-history figures of runs, in engineering units, laid out as the paper's figures.

``plot_results(results, channels)`` returns a matplotlib :class:`~matplotlib.figure.Figure` with
one panel per quantity (angles, displacements, pressures, flows, valve lifts, gas volumes) and a
shared time axis. With no ``channels`` it draws the paper's layout: body roll (and pitch) in one
panel, body bounce and wheel displacements in another, chamber and accumulator pressures in a
third. Several results share the figure for comparison (e.g. half car against full car): a
channel keeps its colour, each run its line style.

The time axis spans the response by default (:func:`response_window`: from just before the first
channel leaves its initial value until the last one has settled); legends name what each line is
(:func:`channel_label`: ``node.left_top.p`` is the "left top chamber"); runs that share a circuit
and a scenario are told apart by their ``--set`` overrides, recorded in ``meta["overrides"]``; the
legend of the runs sits under the figure, clear of the title.

Displayed units: displacements and valve lifts in mm, angles in rad (or deg), pressures in MPa,
flows in l/min, volumes in ml; velocities in m/s (rad/s or deg/s).

The figures are built on matplotlib's object API with the Agg canvas, never pyplot, so plotting
works without a display and leaves a notebook's own pyplot state alone (a returned Figure shows
itself in Jupyter)::

    fig = result.plot(["body.roll", "node.*_top.p"])
    fig.savefig("roll.png", dpi=150)
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hisnet.input.units import unit_factor

if TYPE_CHECKING:  # the faces read results; results reach a face only through Result.plot
    from hisnet.results import Result

#: panel kinds in display order: (kind, title, axis quantity)
PANELS = (
    ("angle", "Body angles", "angle"),
    ("displacement", "Displacements", "displacement"),
    ("strut", "Strut compressions", "compression"),
    ("pressure", "Pressures (absolute)", "pressure"),
    ("flow", "Flows", "flow"),
    ("lift", "Valve spool lifts", "lift"),
    ("gas", "Accumulator gas volumes", "gas volume"),
    ("velocity", "Velocities", "velocity"),
    ("angular_velocity", "Angular velocities", "angular velocity"),
    ("other", "Other channels", "value"),
)
_PANEL_ORDER = {k: i for i, (k, _, _) in enumerate(PANELS)}
LINE_STYLES = ("-", "--", ":", "-.")
FORMATS = ("png", "svg")


def panel_of(name: str, unit: str) -> str:
    """The panel kind a channel is drawn in."""
    if unit == "rad":
        return "angle"
    if unit == "rad/s":
        return "angular_velocity"
    if unit == "m/s":
        return "velocity"
    if unit == "Pa":
        return "pressure"
    if unit == "m^3/s":
        return "flow"
    if unit == "m^3":
        return "gas"
    if unit == "m":
        if name.startswith("valve."):
            return "lift"
        if name.startswith("strut."):
            return "strut"
        return "displacement"
    return "other"


def display_unit(kind: str, unit: str, angle_unit: str = "rad") -> str:
    """The engineering unit a panel kind is drawn in."""
    return {
        "angle": angle_unit,
        "angular_velocity": f"{angle_unit}/s",
        "displacement": "mm",
        "strut": "mm",
        "lift": "mm",
        "pressure": "MPa",
        "flow": "l/min",
        "gas": "ml",
        "velocity": "m/s",
    }.get(kind, unit)


def default_channels(result: Result) -> list[str]:
    """The paper's layout: body angles; body bounce and wheel displacements; the pressures of the
    chambers and accumulators (or, for a result without node types, of every declared node that
    is not a pipe interior node or a ``j_`` junction)."""
    names = [n for n in ("body.roll", "body.pitch", "body.bounce") if n in result]
    names += [n for n in result.channels if n.startswith("wheel.") and n.endswith(".z")]
    types = result.meta.get("node_types") or {}
    for n in result.channels:
        if not (n.startswith("node.") and n.endswith(".p")):
            continue
        node = n[len("node.") : -len(".p")]
        if types:
            if types.get(node) in ("chamber", "accumulator"):
                names.append(n)
        elif "[" not in node and not node.startswith("j_"):
            names.append(n)
    return names


_BODY = {"roll": "body roll", "pitch": "body pitch", "bounce": "body bounce"}
_CORNER_QUANTITY = {"z": "wheel", "compression": "strut", "deflection": "tyre"}
_SEGMENT = re.compile(r"^(?P<base>.+)\[(?P<k>\d+)\]$")


def _words(name: str) -> str:
    """A corner name as prose: ``front_left`` -> ``front-left``."""
    return name.replace("_", "-")


def _chamber_words(node: str) -> str:
    for side in ("top", "bottom"):
        if node.endswith(f"_{side}") and len(node) > len(side) + 1:
            return f"{_words(node[: -len(side) - 1])} {side} chamber"
    return f"chamber {node}"


def channel_label(name: str, node_types: Mapping[str, str] | None = None) -> str:
    """What a channel is, in words, for a legend: ``node.left_top.p`` -> ``left top chamber``,
    ``wheel.front_left.z`` -> ``front-left wheel``, ``edge.line_1.q`` -> ``flow in line_1``.

    ``node_types`` (``Result.meta["node_types"]``: node name -> YAML type) tells a chamber from a
    junction; a chamber named ``<corner>_top`` or ``<corner>_bottom`` reads as that corner's top or
    bottom chamber. A name of no known form is returned as it is.

    >>> channel_label("node.left_top.p", {"left_top": "chamber"})
    'left top chamber'
    >>> channel_label("body.roll.dot"), channel_label("valve.v_acc1.forward.lift")
    ('body roll rate', 'v_acc1 forward spool')
    """
    types = node_types or {}
    rate = name.endswith(".dot")
    base = name[: -len(".dot")] if rate else name
    parts = base.split(".")
    text = None
    if parts[0] == "body" and len(parts) == 2 and parts[1] in _BODY:
        text = _BODY[parts[1]]
    elif parts[0] in ("wheel", "strut", "tyre") and len(parts) == 3 and parts[2] in _CORNER_QUANTITY:
        text = f"{_words(parts[1])} {_CORNER_QUANTITY[parts[2]]}"
    elif parts[0] == "road" and len(parts) == 3 and parts[2] == "z":
        text = f"road under {_words(parts[1])}"
    elif parts[0] == "node" and len(parts) == 3 and parts[2] == "p":
        node = parts[1]
        seg = _SEGMENT.match(node)
        kind = types.get(node)
        if seg:
            text = f"pipe {seg['base']}, point {seg['k']}"
        elif kind == "chamber" or (kind is None and node.endswith(("_top", "_bottom")) and not node.startswith("j_")):
            text = _chamber_words(node)
        elif kind is not None:
            text = f"{kind.replace('_', ' ')} {node}"
        else:
            text = f"node {node}"
    elif parts[0] == "edge" and len(parts) == 3 and parts[2] == "q":
        seg = _SEGMENT.match(parts[1])
        text = f"flow in {seg['base']}, segment {seg['k']}" if seg else f"flow in {parts[1]}"
    elif parts[0] == "valve" and parts[-1] == "lift" and len(parts) in (3, 4):
        text = f"{parts[1]} {parts[2]} spool" if len(parts) == 4 else f"{parts[1]} spool"
    elif parts[0] == "accumulator" and len(parts) == 3 and parts[2] == "gas_volume":
        text = f"{parts[1]} gas"
    if text is None:
        return name
    return f"{text} rate" if rate else text


def response_window(
    results: Sequence[Result], channels: Sequence[str], tol: float = 0.02, margin: float = 0.08
) -> tuple[float, float]:
    """The time span (s) over which ``channels`` respond: from just before the first of them
    leaves its initial value until the last has settled at its final value.

    A channel starts responding where it first differs from its initial value by more than ``tol``
    of its largest excursion, and has settled after the last time it differs from its final value
    by more than ``tol`` of that excursion (a 2 % settling band, the control engineer's usual
    choice). The span is widened by ``margin`` of its length on both sides, within the run. A run
    with nothing that moves, or one still moving at its end, keeps its full length on that side.
    """
    t_first, t_last = np.inf, -np.inf
    t_min = min(float(r.time[0]) for r in results)
    t_max = max(float(r.time[-1]) for r in results)
    for r in results:
        t = np.asarray(r.time, dtype=float)
        for n in channels:
            if n not in r:
                continue
            y = np.asarray(r[n], dtype=float)
            ok = np.isfinite(y)
            if ok.sum() < 2:
                continue
            tt, y = t[ok], y[ok]
            scale = float(np.max(np.abs(y - y[0])))
            if scale <= 1e-12 * max(1.0, float(np.max(np.abs(y)))):
                continue  # a channel that never moves says nothing about the window
            moving = np.nonzero(np.abs(y - y[0]) > tol * scale)[0]
            unsettled = np.nonzero(np.abs(y - y[-1]) > tol * scale)[0]
            t_first = min(t_first, float(tt[max(moving[0] - 1, 0)]))
            t_last = max(t_last, float(tt[min(unsettled[-1] + 1, len(tt) - 1)]) if len(unsettled) else t_first)
    if not np.isfinite(t_first) or t_last <= t_first:
        return t_min, t_max
    pad = margin * (t_last - t_first)
    return max(t_min, t_first - pad), min(t_max, t_last + pad)


def _resolve(results: Sequence[Result], channels: Sequence[str] | None) -> list[str]:
    """Channel names to draw: patterns expanded over every run, in first-seen order."""
    if not channels:
        out: list[str] = []
        for r in results:
            out.extend(n for n in default_channels(r) if n not in out)
        return out
    out = []
    for pat in channels:
        hits: list[str] = []
        for r in results:
            try:
                hits.extend(h for h in r.select(pat) if h not in hits)
            except KeyError:
                continue
        if not hits:
            results[0].select(pat)  # raises KeyError naming close channels
        out.extend(h for h in hits if h not in out)
    return out


def plot_results(
    results: Result | Sequence[Result],
    channels: Sequence[str] | None = None,
    *,
    labels: Sequence[str] | None = None,
    angle_unit: str = "rad",
    time_range: tuple[float, float] | str | None = None,
    title: str | None = None,
    width: float = 9.0,
    panel_height: float = 2.6,
    channel_labels: Mapping[str, str] | None = None,
):
    """A Figure of time histories of one or more results.

    ``channels``: channel names or shell-style patterns (``"node.*_top.p"``); None draws the
    paper's layout (:func:`default_channels`). ``labels``: one legend name per result (default
    :attr:`Result.label`, or the runs' overrides where those labels coincide). ``angle_unit``:
    ``"rad"`` or ``"deg"``. ``time_range``: (start, end), s; None (default) is the response
    (:func:`response_window`), ``"all"`` the whole run. ``width``, ``panel_height``: inches.
    ``channel_labels``: legend text of channels, by name (default :func:`channel_label`).
    """
    from matplotlib.figure import Figure

    runs = [results] if hasattr(results, "channels") else list(results)  # one Result, or several
    if not runs:
        raise ValueError("nothing to plot: no results")
    if angle_unit not in ("rad", "deg"):
        raise ValueError(f"angle_unit must be 'rad' or 'deg', got {angle_unit!r}")
    if labels is not None and len(labels) != len(runs):
        raise ValueError(f"{len(labels)} labels for {len(runs)} results")
    names = _resolve(runs, channels)
    if not names:
        raise ValueError("nothing to plot: no channels")
    run_labels = list(labels) if labels is not None else _unique_labels(runs)
    if time_range is None:
        time_range = response_window(runs, names)
    elif isinstance(time_range, str):
        if time_range != "all":
            raise ValueError(f"time_range must be (start, end), None or 'all', got {time_range!r}")
        time_range = (min(float(r.time[0]) for r in runs), max(float(r.time[-1]) for r in runs))
    node_types: dict[str, str] = {}
    for r in runs:
        node_types.update(r.meta.get("node_types") or {})
    legend_text = {n: (channel_labels or {}).get(n) or channel_label(n, node_types) for n in names}

    groups: dict[str, list[str]] = {}
    for n in names:
        unit = next(r.units[n] for r in runs if n in r)
        groups.setdefault(panel_of(n, unit), []).append(n)
    kinds = sorted(groups, key=_PANEL_ORDER.get)

    fig = Figure(figsize=(width, panel_height * len(kinds) + 0.6), layout="constrained")
    axes = fig.subplots(len(kinds), 1, sharex=True, squeeze=False)[:, 0]
    colours = _colours()
    for ax, kind in zip(axes, kinds):
        title_text, quantity = next((t, q) for k, t, q in PANELS if k == kind)
        si_unit = next(r.units[n] for n in groups[kind] for r in runs if n in r)
        shown = display_unit(kind, si_unit, angle_unit)
        for c, n in enumerate(groups[kind]):
            colour = colours[c % len(colours)]
            label: str | None = legend_text[n]
            for k, r in enumerate(runs):
                if n not in r:
                    continue
                t, y = r.time, r[n] * unit_factor(r.units[n], shown)
                keep = (t >= time_range[0]) & (t <= time_range[1])
                t, y = t[keep], y[keep]
                ax.plot(t, y, color=colour, ls=LINE_STYLES[k % len(LINE_STYLES)], lw=1.3, label=label)
                label = None  # one legend entry per channel; the runs' line styles have their own
        ax.set_ylabel(f"{quantity} [{shown}]")
        ax.set_title(title_text, loc="left", fontsize="medium")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    axes[-1].set_xlabel("time [s]")
    axes[-1].set_xlim(*time_range)
    if len(runs) > 1:
        from matplotlib.lines import Line2D

        handles = [
            Line2D([], [], color="black", ls=LINE_STYLES[k % len(LINE_STYLES)], label=lab)
            for k, lab in enumerate(run_labels)
        ]
        # under the figure: the title keeps the top, so the two never overlap
        fig.legend(handles=handles, loc="outside lower center", ncol=min(len(runs), 3), fontsize="small")
    elif title is None:
        title = run_labels[0]
        overrides = runs[0].meta.get("overrides") or {}
        if labels is None and overrides:  # a report figure says what was changed from the file
            title += " (" + ", ".join(f"{p}={v}" for p, v in overrides.items()) + ")"
    if title:
        fig.suptitle(title)
    return fig


def _colours() -> list[str]:
    return [f"C{i}" for i in range(10)]


def _unique_labels(runs: Sequence[Result]) -> list[str]:
    """Legend names of runs: :attr:`Result.label`; runs sharing one are told apart by the overrides
    (``meta["overrides"]``, ``--set PATH=VALUE``) in which they differ, then by their directory."""
    labels = [r.label for r in runs]
    for lab in {x for x in labels if labels.count(x) > 1}:
        group = [k for k, x in enumerate(labels) if x == lab]
        sets = [dict(runs[k].meta.get("overrides") or {}) for k in group]
        keys = sorted({p for s in sets for p in s})
        differ = [p for p in keys if len({str(s.get(p)) for s in sets}) > 1]
        for k, s in zip(group, sets):
            if differ:
                shown = [f"{p}={s[p]}" for p in differ if p in s]
                labels[k] = f"{lab}: {', '.join(shown)}" if shown else f"{lab}: as in the file"
    if len(set(labels)) < len(labels):  # still alike: tell them apart by directory
        labels = [f"{lab} ({r.meta['run_dir']})" if r.meta.get("run_dir") else lab for lab, r in zip(labels, runs)]
    return labels


def save_figure(fig, path: str | Path, formats: Sequence[str] | None = None, dpi: int = 150) -> list[Path]:
    """Write ``fig`` to ``path``. A path with a ``.png`` or ``.svg`` suffix is written as given;
    a path without a suffix is a stem, and one file per format in ``formats`` (default both) is
    written; any other suffix is a ValueError. Returns the files written."""
    p = Path(path)
    suffix = p.suffix.lower().lstrip(".")
    if suffix and suffix not in FORMATS:
        raise ValueError(f"{p}: unsupported format {suffix!r} (write .png or .svg, or give a stem without suffix)")
    if suffix and not formats:
        targets = [p]
    else:
        stem = p.with_suffix("") if suffix else p
        targets = [stem.with_name(f"{stem.name}.{f}") for f in (formats or FORMATS)]
    for t in targets:
        fmt = t.suffix.lower().lstrip(".")
        if fmt not in FORMATS:
            raise ValueError(f"{t}: unsupported format {fmt!r} (use {' or '.join(FORMATS)})")
        t.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(t, dpi=dpi, format=fmt)
    return targets


__all__ = [
    "PANELS",
    "channel_label",
    "default_channels",
    "display_unit",
    "panel_of",
    "plot_results",
    "response_window",
    "save_figure",
]
