"""Results: every channel named and unit-tagged, with the run's provenance.

Channels (SI units):

* ``body.bounce`` (m), ``body.roll`` (rad), ``body.pitch`` (rad, when the body pitches),
  ``wheel.<corner>.z`` (m), and their rates ``<name>.dot``;
* ``strut.<corner>.compression`` (m, positive in bump); ``tyre.<corner>.deflection`` (m, tyre
  compressed positive) and, when the scenario moves the road, ``road.<corner>.z`` (m, up);
* ``node.<node>.p`` (Pa, absolute) for every node, pipe-interior nodes ``node.<pipe>[k].p`` too;
* ``edge.<edge>.q`` (m^3/s, positive from ``from`` to ``to``; mass flow over the reference
  density); for pipes the mean over its segments, and ``edge.<pipe>[k].q`` per segment;
* ``valve.<edge>.lift`` (m, forward lift positive, reverse lift negative) and
  ``valve.<edge>.forward.lift`` / ``.reverse.lift`` (spool positions, negative on the seat);
* ``accumulator.<node>.gas_volume`` (m^3);
* accelerations ``<dof>.ddot``, ``body_point.<name>.az``, ``strut.<corner>.force`` and
  ``tyre.<corner>.load`` / ``.dynamic_load`` (:func:`ride_channels`).

``Result.save(dir)`` writes ``timeseries.csv`` (first column ``time [s]``, headers ``name [unit]``)
and ``summary.json`` (``channels``: max, min, their times and the final value of every channel;
``solver``: statistics; ``meta``: the run's provenance); both are written to a temporary file
first and renamed, so a reader never sees half a file. A folder that already holds a run of another
circuit or scenario is refused (:class:`~hisnet.errors.OutputError`) unless ``overwrite=True``; an
earlier run of the same circuit and scenario is replaced whole, its plots included, so two runs never
mix in one folder (:func:`check_output_dir`). ``Result.load(dir)`` reads a run back with its units and
metadata.

``meta`` holds: ``circuit`` (the circuit file as given), ``circuit_sha256`` (of its text),
``circuit_name``, ``scenario``, ``scenario_settings`` (``end_time``, ``output_interval``, s; ``start``:
``rest``, ``steady`` or ``y0``, a state given to :func:`~hisnet.run.solve.simulate`),
``hisnet_version``, ``solver_settings`` (``method``, ``rtol``, ``atol_scale``, ``max_step``, ``max_order``,
``backend``, ``linear_solver``, ``steps_per_cycle``, ``trace_steps``),
``n_states``, ``node_types`` (node name -> YAML type), ``corners``, ``warnings`` (the circuit's
warnings, then the run's hard-physics events: :mod:`hisnet.run.events`), ``events`` (those events as
data: ``kind``, ``path``, ``time``, ``message``), ``created`` (UTC, ISO 8601) and ``run_id``.

A channel in other units, and channels by pattern::

    result.get("node.right_top.p", "MPa")     # numpy array, converted with pint
    result.select("node.*_top.p")             # names matching shell-style patterns
"""

from __future__ import annotations

import contextlib
import csv
import datetime
import fnmatch
import hashlib
import json
import math
import os
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hisnet.input.scenarios import road_record
from hisnet.input.units import unit_factor  # noqa: F401 - hisnet.results.unit_factor, as before
from hisnet.physics.smooth import ramp
from hisnet.run import events

UNITS_BY_PREFIX = (
    ("body.roll", "rad"),
    ("body.pitch", "rad"),
    ("body.bounce", "m"),
    ("wheel.", "m"),
    ("strut.", "m"),
    ("road.", "m"),
    ("tyre.", "m"),
    ("node.", "Pa"),
    ("edge.", "m^3/s"),
    ("valve.", "m"),
    ("accumulator.", "m^3"),
)


def unit_of(name: str) -> str:
    if name.startswith("body_point."):
        return "m/s^2"
    for suffix, unit in UNITS_BY_SUFFIX:
        if name.endswith(suffix):
            return unit if not unit.startswith("/") else unit_of(name[: -len(suffix)]) + unit
    for prefix, unit in UNITS_BY_PREFIX:
        if name.startswith(prefix):
            if name.endswith(".dot"):
                return unit + "/s"
            return unit
    return "1"


@dataclass
class Result:
    """Time histories of a run. ``result["body.roll"]`` is a numpy array over ``result.time``."""

    time: np.ndarray
    channels: dict[str, np.ndarray]
    units: dict[str, str]
    solver: dict
    meta: dict = field(default_factory=dict)
    #: the run's hard-physics events as :class:`~hisnet.errors.Issue` (for ``warnings.warn``; not saved)
    event_issues: list = field(default_factory=list, repr=False, compare=False)

    # -- display ------------------------------------------------------------------------------------
    def _headline(self) -> str:
        m, s = self.meta, self.solver
        name = f"{m.get('circuit_name', '?')} / {m.get('scenario', '?')}"
        reach = s.get("t_reached", self.time[-1] if len(self.time) else 0.0)
        return f"{name}: {s.get('status', '?')} to t = {reach:.4g} s"

    def __repr__(self) -> str:
        n_warn = len(self.meta.get("warnings", []))
        return (
            f"<Result {self._headline()}, {len(self.time)} samples x {len(self.channels)} channels"
            + (f", {n_warn} warning(s)" if n_warn else "")
            + ">"
        )

    def _repr_html_(self) -> str:
        """A notebook's view: the headline, the solver's figures, the warnings and a channel table."""
        from html import escape

        s = self.solver
        rows = []
        for name, x in self.channels.items():
            if len(x) == 0:
                continue
            i = int(np.nanargmax(np.abs(x)))
            rows.append(
                f"<tr><td><code>{escape(name)}</code></td><td>{escape(self.units.get(name, ''))}</td>"
                f"<td>{x[i]:.4g}</td><td>{self.time[i]:.4g}</td><td>{x[-1]:.4g}</td></tr>"
            )
        solver = ", ".join(
            f"{k} {escape(str(s[k]))}" for k in ("method", "backend", "steps", "nfev", "wall_s") if k in s
        )
        warns = "".join(f"<li><pre>{escape(w)}</pre></li>" for w in self.meta.get("warnings", []))
        return (
            f"<div><b>hisnet Result</b> {escape(self._headline())}<br><small>{solver}</small>"
            + (
                f"<details><summary>{len(self.meta['warnings'])} warning(s)</summary><ul>{warns}</ul></details>"
                if warns
                else ""
            )
            + "<details><summary>"
            + f"{len(self.channels)} channels, {len(self.time)} samples</summary>"
            + "<table><tr><th>channel</th><th>unit (SI)</th><th>peak |x|</th><th>at t [s]</th><th>final</th></tr>"
            + "".join(rows)
            + "</table></details></div>"
        )

    # -- other containers ---------------------------------------------------------------------------
    def to_dataframe(self):
        """The time histories as a pandas DataFrame indexed by ``time [s]``, one column per channel
        named ``name [unit]`` (SI), as in ``timeseries.csv``. Needs pandas (``pip install
        'hisnet[pandas]'``); ``df.attrs`` holds the units, the solver figures and the run's meta."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("Result.to_dataframe needs pandas: pip install 'hisnet[pandas]'") from None
        cols = {f"{k} [{self.units.get(k, '1')}]": v for k, v in self.channels.items()}
        df = pd.DataFrame(cols, index=pd.Index(self.time, name="time [s]"))
        df.attrs.update({"units": dict(self.units), "solver": dict(self.solver), "meta": dict(self.meta)})
        return df

    def to_xarray(self):
        """The time histories as an xarray Dataset over the coordinate ``time`` (s), one variable
        per channel with its SI unit in ``attrs["units"]``; the solver figures and the run's
        identity are in the Dataset's attributes (as JSON text where they are nested). Needs xarray
        (``pip install 'hisnet[xarray]'``)."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("Result.to_xarray needs xarray: pip install 'hisnet[xarray]'") from None
        data = {k: ("time", v, {"units": self.units.get(k, "1")}) for k, v in self.channels.items()}
        attrs = {}
        for key, value in {**{f"solver_{k}": v for k, v in self.solver.items()}, **self.meta}.items():
            if isinstance(value, (str, int, float)) and not isinstance(value, bool):
                attrs[key] = value
            elif value is not None:
                attrs[key] = json.dumps(value, default=_json_default)
        return xr.Dataset(data, coords={"time": ("time", self.time, {"units": "s"})}, attrs=attrs)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.channels[name]
        except KeyError:
            import difflib

            close = difflib.get_close_matches(name, list(self.channels), n=3)
            raise KeyError(f"no channel {name!r}" + (f"; did you mean {', '.join(close)}?" if close else "")) from None

    def __contains__(self, name: str) -> bool:
        return name in self.channels

    @property
    def success(self) -> bool:
        return bool(self.solver.get("success"))

    @property
    def label(self) -> str:
        """A short name for legends: ``meta["label"]`` if set, else ``circuit / scenario``."""
        if self.meta.get("label"):
            return str(self.meta["label"])
        parts = [str(self.meta[k]) for k in ("circuit_name", "scenario") if self.meta.get(k)]
        return " / ".join(parts) or "run"

    def get(self, name: str, unit: str | None = None) -> np.ndarray:
        """Channel ``name`` converted to ``unit`` (any pint unit of the same dimension, e.g. "MPa",
        "mm", "deg", "l/min"); in its SI unit when ``unit`` is None."""
        x = self[name]
        if unit is None or unit == self.units[name]:
            return x
        return x * unit_factor(self.units[name], unit)

    def select(self, *patterns: str) -> list[str]:
        """Channel names matching any of the shell-style ``patterns`` (``*``, ``?``, ``[seq]``), in
        channel order. A pattern that matches nothing raises KeyError with close names.

        Brackets in pipe-segment names (``node.line_1b[2].p``) are matched literally when the
        pattern is itself a channel name."""
        out: list[str] = []
        for pat in patterns:
            if pat in self.channels:
                hits = [pat]
            else:
                hits = [n for n in self.channels if fnmatch.fnmatchcase(n, pat)]
            if not hits:
                self[pat]  # raises KeyError with "did you mean"
            out.extend(h for h in hits if h not in out)
        return out

    def plot(self, channels=None, **kwargs):
        """A matplotlib Figure of this run's time histories; see :func:`hisnet.faces.plot.plot_results`."""
        from hisnet.faces.plot import plot_results

        return plot_results([self], channels, **kwargs)

    # -- construction ------------------------------------------------------------------------------
    @classmethod
    def from_states(cls, system, scenario, t, Y, stats, options) -> Result:
        P = getattr(stats, "pressures", None)  # as the run's checks recovered them
        if P is None or P.shape != (len(Y), system.n_p):
            P = record_pressures(system, Y)
        ch = derive_channels(system, Y, t, scenario, P)
        from hisnet import __version__

        circuit = system.circuit
        mech = system.mech
        text = "\n".join(circuit.source_lines)
        meta = {
            "circuit": circuit.file,
            "circuit_sha256": hashlib.sha256(text.encode()).hexdigest() if circuit.source_lines else None,
            "circuit_name": circuit.name,
            "scenario": scenario.name,
            "scenario_settings": {
                "end_time": scenario.end_time,
                "output_interval": scenario.output_interval,
                "start": getattr(scenario, "start", "rest"),
            },
            "hisnet_version": __version__,
            "solver_settings": {
                "method": options.method,
                "rtol": options.rtol,
                "atol_scale": options.atol_scale,
                "max_step": options.max_step,
                "max_order": options.max_order,
                "backend": options.backend,
                "linear_solver": options.linear_solver,
                "steps_per_cycle": options.steps_per_cycle,
                "trace_steps": options.trace_steps,
            },
            "n_states": system.n_states,
            "node_types": {name: el.type for name, el in circuit.nodes.items()},
            "corners": list(system.mech.corner_names),
            "corner_positions": {c: [float(x), float(y)] for c, x, y in zip(mech.corner_names, mech.x, mech.y)},
            "mode_inertia": mech.mode_inertias(),
            "warnings": list(system.warnings),
            "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "run_id": uuid.uuid4().hex,
        }
        found = events.scan(system, t, Y, ch, P)
        meta["warnings"] += [w.format() for _, w in found]
        meta["events"] = [{"kind": w.kind, "path": w.path, "time": tw, "message": w.message} for tw, w in found]
        issues = [w for _, w in found]
        return cls(np.asarray(t), ch, {k: unit_of(k) for k in ch}, stats.as_dict(), meta, event_issues=issues)

    # -- summaries -------------------------------------------------------------------------------------
    def peak(self, name: str, after: float = 0.0) -> tuple[float, float]:
        """Largest value of a channel after time ``after`` and its time."""
        mask = self.time >= after
        x = self[name][mask]
        i = int(np.nanargmax(x))
        return float(x[i]), float(self.time[mask][i])

    def summary(self) -> dict:
        chans = {}
        for name, x in self.channels.items():
            if len(x) == 0:
                continue
            imax, imin = int(np.nanargmax(x)), int(np.nanargmin(x))
            chans[name] = {
                "unit": self.units[name],
                "max": float(x[imax]),
                "t_max": float(self.time[imax]),
                "min": float(x[imin]),
                "t_min": float(self.time[imin]),
                "final": float(x[-1]),
            }
        solver = {
            k: self.solver[k]
            for k in ("method", "nfev", "njev", "nlu", "steps", "wall_s", "success", "status", "message", "t_reached")
            if k in self.solver
        }
        if self.solver.get("step_limits"):
            solver["step_limits"] = self.solver["step_limits"]
        return {"channels": chans, "solver": solver, "meta": self.meta}

    # -- files ----------------------------------------------------------------------------------------
    def save(self, directory: str | Path, overwrite: bool = False) -> Path:
        """Write ``timeseries.csv`` and ``summary.json`` into ``directory`` (created if needed).

        Both are written to temporary files of unique names first and then renamed over the old
        ones, so a reader never sees half a file; the plots of an earlier run there are removed. The
        folder is locked while it is written (:func:`run_lock`). Refuses a folder holding another
        circuit's or scenario's run unless ``overwrite`` (:func:`check_output_dir`). A run that did
        not finish (interrupted or failed) never replaces a complete one there without
        ``overwrite``: it goes to the sibling folder ``<directory>.partial`` instead, and the
        folder it went to is returned."""
        d = Path(directory)
        with run_lock(d):
            check_output_dir(
                d,
                self.meta.get("circuit_name"),
                self.meta.get("scenario"),
                overwrite,
                circuit_file=self.meta.get("circuit"),
                circuit_sha256=self.meta.get("circuit_sha256"),
            )
            if not overwrite and self.solver.get("status") not in (None, "success") and _holds_complete_run(d):
                partial = d.with_name(d.name + ".partial")
                if partial != d:
                    return self.save(partial, overwrite=True)
            self._write(d)
        return d

    def _write(self, d: Path) -> None:
        d.mkdir(parents=True, exist_ok=True)
        names = list(self.channels)
        tmp_csv = _temp_name(d, "timeseries.csv")
        tmp_json = _temp_name(d, "summary.json")
        try:
            with open(tmp_csv, "w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(["time [s]"] + [f"{n} [{self.units[n]}]" for n in names])
                data = np.column_stack([self.time] + [self.channels[n] for n in names])
                for row in data:
                    w.writerow([f"{v:.9g}" for v in row])
            tmp_json.write_text(json.dumps(_finite(self.summary()), indent=2, default=_json_default))
            os.replace(tmp_csv, d / "timeseries.csv")
            os.replace(tmp_json, d / "summary.json")
        finally:
            tmp_csv.unlink(missing_ok=True)
            tmp_json.unlink(missing_ok=True)
        for stale in RUN_FILES[2:]:  # plots of an earlier run; `hisnet run --plot` writes new ones after
            (d / stale).unlink(missing_ok=True)

    @classmethod
    def load(cls, directory: str | Path) -> Result:
        """Read a run saved by :meth:`save` (a directory with ``timeseries.csv`` and, optionally,
        ``summary.json``). Raises FileNotFoundError or ValueError with a message naming the file
        and what is wrong with it (a corrupt or truncated file, a table without samples, values
        that are not finite numbers)."""
        d = Path(directory)
        ts = d / "timeseries.csv"
        if not ts.is_file():
            raise FileNotFoundError(f"{ts}: no such file (is {d} a run directory written by `hisnet run --out`?)")
        sj = d / "summary.json"
        summary = _read_summary(sj) if sj.exists() else {}
        names, units, data = _read_table(ts)
        ch = {n: data[:, i + 1] for i, n in enumerate(names)}
        meta = dict(summary.get("meta", {}))
        meta.setdefault("run_dir", str(d))
        return cls(data[:, 0], ch, units, summary.get("solver", {}), meta)


#: the files a run writes into its folder (the plots only with ``hisnet run --plot``)
RUN_FILES = ("timeseries.csv", "summary.json", "timeseries.png", "timeseries.svg")
#: the lock file a run holds in its folder while it writes there
LOCK_FILE = ".hisnet.lock"
#: a run folder's files larger than this are refused unread
MAX_RUN_FILE_BYTES = 4 * 2**30


def _temp_name(d: Path, name: str) -> Path:
    """A temporary file name in ``d`` that no other writer uses (pid and a random part)."""
    return d / f".{name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp"


def _read_summary(sj: Path) -> dict:
    """summary.json as a dict with a ``meta`` dict and a ``solver`` dict; ValueError naming the file
    and the problem otherwise."""
    if not sj.is_file():
        raise ValueError(f"{sj}: not a regular file")
    if sj.stat().st_size > MAX_RUN_FILE_BYTES:
        raise ValueError(f"{sj}: {sj.stat().st_size / 2**30:.1f} GiB, too large for a run summary")
    try:
        summary = json.loads(sj.read_bytes().decode("utf-8"), object_hook=_unfinite)
    except UnicodeDecodeError as exc:
        raise ValueError(f"{sj}: not UTF-8 text (byte {exc.start}): a corrupt run summary") from None
    except RecursionError:
        raise ValueError(f"{sj}: nested too deeply to be a run summary (corrupt?)") from None
    except ValueError as exc:
        raise ValueError(f"{sj}: not valid JSON ({exc}): a corrupt or truncated run summary") from None
    if not isinstance(summary, dict):
        raise ValueError(f"{sj}: expected a JSON object with channels, solver and meta, found {_json_kind(summary)}")
    for key in ("meta", "solver", "channels"):
        if key in summary and not isinstance(summary[key], dict):
            raise ValueError(f"{sj}: '{key}' must be a JSON object, found {_json_kind(summary[key])}")
    return summary


def _json_kind(x) -> str:
    if x is None:
        return "null"
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean"}.get(type(x), "a number")


def _read_table(ts: Path) -> tuple[list[str], dict[str, str], np.ndarray]:
    """The channel names, their units and the data of timeseries.csv; ValueError naming the file,
    the row and what is wrong."""
    if ts.stat().st_size > MAX_RUN_FILE_BYTES:
        raise ValueError(f"{ts}: {ts.stat().st_size / 2**30:.1f} GiB, more than a run's table may have")
    try:
        with open(ts, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise ValueError(f"{ts}: not a CSV text table ({exc})") from None
    if not rows or not rows[0] or rows[0][0] != "time [s]":
        raise ValueError(f"{ts}: the first column must be 'time [s]'")
    header = rows[0]
    if len(rows) < 2:
        raise ValueError(f"{ts}: a header without samples (the run wrote no rows: truncated?)")
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ValueError(
                f"{ts}: row {i} has {len(row)} values, the header {len(header)} (a truncated or mixed file)"
            )
    try:
        data = np.array(rows[1:], dtype=float)
    except ValueError as exc:
        raise ValueError(f"{ts}: not a table of numbers ({exc})") from None
    bad = ~np.isfinite(data)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise ValueError(
            f"{ts}: row {i + 2}, column {header[j]!r} is {data[i, j]} (a saved run holds finite numbers only: corrupt?)"
        )
    t = data[:, 0]
    if len(t) > 1 and not (np.diff(t) > 0).all():
        i = int(np.argmax(~(np.diff(t) > 0)))
        raise ValueError(f"{ts}: time does not increase at row {i + 3} ({t[i]:g} s, then {t[i + 1]:g} s)")
    names, units = [], {}
    for h in header[1:]:
        name, _, unit = h.rpartition(" [")
        if not name or not unit.endswith("]"):
            raise ValueError(f"{ts}: column header {h!r} is not 'name [unit]'")
        names.append(name)
        units[name] = unit[:-1]
    if len(set(names)) < len(names):
        raise ValueError(f"{ts}: a channel appears twice in the header")
    return names, units, data


def _holds_complete_run(d: Path) -> bool:
    """Whether ``d`` holds the files of a run that finished (status success)."""
    try:
        return (
            bool(_read_summary(d / "summary.json").get("solver", {}).get("status") == "success")
            and (d / "timeseries.csv").is_file()
        )
    except (OSError, ValueError):
        return False


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, another user's
        return True
    except OSError:
        return False
    return True


class run_lock:  # noqa: N801 - used as a context manager, like open()
    """Hold ``<directory>/.hisnet.lock`` while a run writes there: a second run into the same
    folder at the same time is refused (:class:`~hisnet.errors.OutputError`, naming the pid that
    holds it). The lock is made with O_CREAT|O_EXCL, so of two runs starting together one wins; a
    lock left by a process that no longer runs is taken over. Re-entrant within a process."""

    _held: dict[str, int] = {}

    def __init__(self, directory: str | Path):
        self.dir = Path(directory)
        self.path = self.dir / LOCK_FILE
        self.key = str(self.dir.resolve()) if self.dir.exists() else str(self.dir.absolute())

    def __enter__(self):
        from hisnet.errors import OutputError

        if self._held.get(self.key):
            self._held[self.key] += 1
            return self
        self.dir.mkdir(parents=True, exist_ok=True)
        self.key = str(self.dir.resolve())
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                holder = _lock_holder(self.path)
                if holder is not None and holder != os.getpid() and _pid_alive(holder):
                    raise OutputError(
                        f"{self.dir} is being written by another run (process {holder}, lock file {self.path}): "
                        "wait for it to finish, or choose another output folder"
                    ) from None
                self.path.unlink(missing_ok=True)  # left by a run that no longer exists
                continue
            with os.fdopen(fd, "w") as fh:
                fh.write(f"{os.getpid()}\n")
            self._held[self.key] = 1
            return self
        raise OutputError(f"{self.dir}: cannot take the lock {self.path}")

    def __exit__(self, *exc):
        self._held[self.key] -= 1
        if self._held[self.key] == 0:
            del self._held[self.key]
            if _lock_holder(self.path) == os.getpid():
                self.path.unlink(missing_ok=True)
        return False


def _lock_holder(path: Path) -> int | None:
    try:
        return int(path.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None


@contextlib.contextmanager
def replaced(path: str | Path):
    """Write a file whole or not at all: yields a temporary name next to ``path`` that replaces
    it when the block ends without an error (and is removed when it does not), so a full disk or a
    folder that vanishes leaves no truncated file. A ``path`` that exists and is not a regular file
    (``/dev/stdout``, a FIFO) is yielded as it is: it is never replaced."""
    p = Path(path)
    if p.exists() and not p.is_file():
        yield p
        return
    tmp = _temp_name(p.parent, p.name)
    try:
        yield tmp
        os.replace(tmp, p)
    finally:
        tmp.unlink(missing_ok=True)


def check_writable(path: str | Path, folder: bool) -> None:
    """Raise :class:`~hisnet.errors.OutputError` unless ``path`` can be written: a folder (``folder``)
    or a file, with the folders above it that do not exist yet. Checked by creating a file in the
    nearest existing folder and removing it (nothing else is created), so a path under a file, a
    dangling link or a read-only place is found before a run, not after it."""
    from hisnet.errors import OutputError

    p = Path(path)
    target = p if folder else p.parent
    if not folder and p.is_dir():
        raise OutputError(f"{p} is a folder: give a file name")
    if p.is_symlink() and not p.exists():
        raise OutputError(f"{p} is a dangling symbolic link (to {os.readlink(p)}): remove it or choose another path")
    for anc in [target, *target.parents]:
        if anc.exists() or anc.is_symlink():
            if not anc.is_dir():
                what = "a dangling symbolic link" if anc.is_symlink() and not anc.exists() else "a file"
                raise OutputError(f"cannot write {p}: {anc} is {what}, not a folder")
            break
    existing = next((a for a in [target, *target.parents] if a.exists()), None)
    if existing is None:
        return
    try:  # nothing is created: a folder that does not exist yet is made when the results are written
        probe = _temp_name(existing, "probe")
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise OutputError(f"cannot write {p}: {exc.strerror or exc} ({existing})") from None


def check_output_dir(
    directory: str | Path,
    circuit_name,
    scenario,
    overwrite: bool = False,
    circuit_file: str | None = None,
    circuit_sha256: str | None = None,
) -> str | None:
    """Whether a run of ``circuit_name`` / ``scenario`` may be written into ``directory``.

    Returns None for a folder without a run, a note for one holding an earlier run of the same
    circuit and scenario (it will be replaced), and raises :class:`~hisnet.errors.OutputError` for a
    folder holding any other run, unless ``overwrite``. Another circuit file with the same ``name:``
    (``circuit_file``, when both runs know their file) is another run, unless its text is the same
    (``circuit_sha256``: the same file reached by another relative path)."""
    from hisnet.errors import OutputError

    d = Path(directory)
    if d.exists() and not d.is_dir():
        raise OutputError(f"{d} is a file, not a folder: choose another output folder")
    present = [f for f in RUN_FILES if (d / f).exists()]
    if not present:
        return None
    try:
        meta = _read_summary(d / "summary.json").get("meta", {})
    except (OSError, ValueError):
        meta = {}
    before = f"{meta.get('circuit_name', '?')} / {meta.get('scenario', '?')}"
    same = meta.get("circuit_name") == circuit_name and meta.get("scenario") == scenario
    moved = circuit_sha256 is not None and meta.get("circuit_sha256") == circuit_sha256  # same text elsewhere
    if (
        same
        and circuit_file
        and isinstance(meta.get("circuit"), str)
        and not _same_file(meta["circuit"], circuit_file)
        and not moved
    ):
        same = False
        before += f" from {meta['circuit']}"
    if same:
        return f"replaced the earlier run of {before} in {d}"
    if overwrite:
        return f"replaced the run of {before} in {d}"
    raise OutputError(
        f"{d} already holds another run ({before}, {meta.get('created', 'time unknown')}; files "
        f"{', '.join(present)}): writing {circuit_name} / {scenario} there would mix the two. Choose another "
        "output folder, or pass --force (overwrite=True) to replace it"
    )


def _same_file(a: str, b: str) -> bool:
    try:
        return Path(a).resolve() == Path(b).resolve()
    except (OSError, RuntimeError):
        return a == b


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(type(o))


def _finite(o):
    """JSON has no infinity: non-finite floats become {"float": "inf"} (read back by _unfinite)."""
    if isinstance(o, dict):
        return {k: _finite(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite(v) for v in o]
    if isinstance(o, (float, np.floating)) and not math.isfinite(o):
        return {"float": str(float(o))}
    return o


def _unfinite(d: dict):
    if len(d) == 1 and "float" in d and isinstance(d["float"], str):
        return float(d["float"])
    return d


def _cached_kernel(system):
    """The compiled kernel hisnet.run.solve.rhs_backend left on ``system``, or None (never
    compiled, or not compilable): what the post-processing recovers a record with."""
    return getattr(system, "_compiled_rhs", None) or None


def record_pressures(system, Y: np.ndarray) -> np.ndarray:
    """The node pressures (Pa) of the rows of states ``Y``, recovered once for a run's channels and
    events: by the compiled kernel a run left on the system (hisnet.run.solve.rhs_backend), as the
    run's checks do (hisnet.run.solve.check_invariants), faster than numpy's vectorised Newton
    iteration and equal to it to the recovery's tolerance; by numpy's where there is none."""
    if not system.n_p:
        return np.zeros((Y.shape[0], 0))
    kernel = _cached_kernel(system)
    return kernel.pressures(Y) if kernel is not None else system.pressures(Y)


def derive_channels(system, Y: np.ndarray, t=None, scenario=None, P=None) -> dict[str, np.ndarray]:
    """Every output channel from the state history ``Y`` (rows: output times ``t``). With a
    scenario that moves the road, ``road.<corner>.z`` (tyre-contact height) is added; every run
    has ``tyre.<corner>.deflection`` (m, positive when the tyre is compressed). ``P``: the node
    pressures of ``Y``'s rows when the caller holds them (default: recovered from the states)."""
    lay = system.layout
    mech = system.mech
    ch: dict[str, np.ndarray] = {}
    for i in range(system.mq.start, system.mv.stop):
        ch[lay.names[i]] = Y[:, i]
    S = Y[:, system.mq] @ mech.S.T
    for j, c in enumerate(mech.corner_names):
        ch[f"strut.{c}.compression"] = S[:, j]
    road = np.zeros((Y.shape[0], len(mech.corner_names)))
    rec = road_record(scenario, t, mech.corner_names) if scenario is not None and t is not None else None
    if rec is not None:
        road = rec[0]
        for j, c in enumerate(mech.corner_names):
            ch[f"road.{c}.z"] = road[:, j]
    wheels = Y[:, system.mq][:, mech.wheel]
    for j, c in enumerate(mech.corner_names):
        ch[f"tyre.{c}.deflection"] = road[:, j] - wheels[:, j]
    n_t = Y.shape[0]
    if P is None:
        P = system.pressures(Y) if system.n_p else np.zeros((n_t, 0))
    p_all = system.all_pressures(P)
    for k, name in enumerate(system.node_names):
        ch[f"node.{name}.p"] = p_all[:, k]
    kernel = _cached_kernel(system)
    if kernel is not None:  # the compiled right-hand side's flows (System._eval's to the recovery's tolerance)
        flows = kernel.flows(Y)
    else:
        flows = np.empty((n_t, len(system.flow_names)))
        for r in range(n_t):
            _, fl = system._eval(0.0, Y[r], P[r] if system.n_p else None)
            flows[r] = fl
    for f in system.edge_families:
        block = flows[:, f.cols]
        if f.type_name == "pipe":
            for k in range(block.shape[1]):
                ch[system.flow_names[f.cols.start + k][: -len(".q")] + ".q"] = block[:, k]
            for j, name in enumerate(f.names):
                ch[f"edge.{name}.q"] = block[:, f.seg_pipe == j].mean(axis=1)
        else:
            for j, name in enumerate(f.names):
                ch[f"edge.{name}.q"] = block[:, j]
        if getattr(f, "n_spools", 0) or getattr(f, "n_static", 0):
            X = Y[:, f.x]
            lift = np.zeros((n_t, len(f.names)))
            for i in range(f.n_spools):
                ch[lay.names[f.x.start + i]] = X[:, i]
                lift[:, f.valve[i]] += f.sigma[i] * ramp(X[:, i], 1e-6)
            if f.n_static:  # a quasi-static spool's lift is its drop's (no state)
                X = f.static_lifts(p_all[:, f.a] - p_all[:, f.z])
                for i, name in enumerate(f.qs_names):
                    ch[name] = X[:, i]
                    lift[:, f.qs_valve[i]] += f.qs_sigma[i] * ramp(X[:, i], 1e-6)
            for j, name in enumerate(f.names):
                ch[f"valve.{name}.lift"] = lift[:, j]
    for fam, idx in system.volume_terms:
        vg, _ = fam.gas_volume(P[:, idx])
        for j, name in enumerate(fam.names):
            ch[f"accumulator.{name}.gas_volume"] = vg[:, j]
    ch.update(ride_channels(system, Y, t, scenario, road_rec=rec))
    return ch


#: channels of :func:`ride_channels` whose unit is not their prefix's
UNITS_BY_SUFFIX = ((".ddot", "/s^2"), (".force", "N"), (".load", "N"), (".dynamic_load", "N"))


def ride_channels(
    system, Y: np.ndarray, t=None, scenario=None, g: float = 9.80665, road_rec=None
) -> dict[str, np.ndarray]:
    """Accelerations, strut forces and tyre loads from the state history ``Y`` at times ``t``.

    * ``<dof>.ddot`` for every mechanical degree of freedom (``body.bounce.ddot`` m/s^2,
      ``body.roll.ddot`` and ``body.pitch.ddot`` rad/s^2, ``wheel.<corner>.z.ddot`` m/s^2): the
      velocity rows of the right-hand side, ``System.rhs`` evaluated at each sample with the inputs
      of that time (the scenario's loads, source flows and road), not differences of sampled
      velocities;
    * ``body_point.<name>.az`` (m/s^2) for the scenario's ``body_points``: ``z'' + y*phi'' - x*theta''``;
    * ``tyre.<corner>.dynamic_load`` (N), the tyre force's departure from its static value,
      ``k_t*(z_r - z_w) + c_t*(z_r' - z_w')``, and ``tyre.<corner>.load`` (N, pushing the wheel up),
      the static load (the corner's share of the body's weight, as the rigid body's equilibrium on
      its corners, plus the wheel's weight) plus the dynamic part; a bilateral tyre's negative load is
      a wheel that would have left the road, a unilateral tyre's never falls below zero
      (:meth:`hisnet.physics.vehicle.Mechanics.tyre_force`);
    * ``strut.<corner>.force`` (N, departure from static; positive pushes body up and wheel down:
      spring, damper, hydraulic and end-stop forces together), from the wheel's equation of motion,
      ``f = F_tyre + F_w - m_u*z_w''`` (``F_w``: the load a lateral acceleration puts on the wheel,
      :mod:`hisnet.physics.vehicle`; zero otherwise).

    ``road_rec``: the scenario's :func:`~hisnet.input.scenarios.road_record` at ``t`` when the caller holds it.
    """
    if t is None or Y.shape[0] == 0:
        return {}
    mech = system.mech
    n_t = Y.shape[0]
    kernel = _cached_kernel(system)
    rhs = kernel.rhs if kernel is not None else system.rhs
    names = list(getattr(system, "source_names", ()))
    acc = np.empty((n_t, mech.n))
    wheel_load = np.zeros((n_t, len(mech.corner_names)))
    road = np.zeros((n_t, len(mech.corner_names)))
    road_rate = np.zeros_like(road)
    zeros_f, zeros_q = np.zeros(mech.n), np.zeros(len(names))
    rec = road_rec if road_rec is not None or scenario is None else road_record(scenario, t, mech.corner_names)
    for k in range(n_t):
        tk = float(t[k])
        if scenario is None:
            f_ext, q_src, r = zeros_f, zeros_q, None
        else:
            f_ext = (
                scenario.load_input(tk, mech.n)
                if hasattr(scenario, "load_input")
                else scenario.generalised_loads(tk, mech.n)
            )
            q_src = scenario.source_flows(tk, names) if names else zeros_q
            r = None if rec is None else (rec[0][k], rec[1][k])
        if r is not None:
            road[k], road_rate[k] = r
        dy = rhs(tk, Y[k], f_ext, q_src, r)
        acc[k] = dy[system.mv]
        wheel_load[k] = f_ext[mech.wheel]  # a lateral acceleration's load transfer at the wheels
    ch: dict[str, np.ndarray] = {}
    for i, name in enumerate(mech.dof_names):
        ch[f"{name}.ddot"] = acc[:, i]
    for name, pt in (getattr(scenario, "body_points", None) or {}).items():
        a = acc[:, 0] + pt.y * acc[:, 1]
        if mech.has_pitch:
            a = a - pt.x * acc[:, mech.pitch_index]
        ch[f"body_point.{name}.az"] = a
    q, v = Y[:, system.mq], Y[:, system.mv]
    zw, vw = q[:, mech.wheel], v[:, mech.wheel]
    dyn = mech.tyre_force(road - zw, road_rate - vw)  # linear, or unilateral where the corner asks
    static = static_tyre_loads(mech, g)
    m_u = mech.mass[mech.wheel]
    for j, c in enumerate(mech.corner_names):
        ch[f"tyre.{c}.dynamic_load"] = dyn[:, j]
        ch[f"tyre.{c}.load"] = static[j] + dyn[:, j]
        ch[f"strut.{c}.force"] = dyn[:, j] + wheel_load[:, j] - m_u[j] * acc[:, mech.wheel[j]]
    return ch


def static_tyre_loads(mech, g: float = 9.80665) -> np.ndarray:
    """Static vertical load on each tyre (N): the corner's share of the body's weight (the rigid
    body's equilibrium on its corner supports, least-norm for more than three corners, as
    :meth:`hisnet.physics.vehicle.Mechanics.spring_preload`) plus the wheel's own weight."""
    nb = mech.n_body
    A = -mech.S[:, :nb].T
    load = np.zeros(nb)
    load[0] = mech.body_mass * g
    share = np.linalg.lstsq(A, load, rcond=None)[0]
    return share + mech.mass[mech.wheel] * g
