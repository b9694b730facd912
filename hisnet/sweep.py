"""Parameter studies: one scenario of one circuit, run for many values of its parameters.

    hisnet sweep STUDY --out DIR [--workers N] [--scheduler tcp://HOST:PORT] [--quiet]

A study file (YAML; a relative ``circuit`` path is relative to the study file)::

    circuit: ../halfcar.yaml
    scenario: roll_50kNm
    end_time: 0.2 s                         # optional: replaces the scenario's end time
    parameters:                             # YAML path in the circuit file -> the values it takes
      nodes.acc1.precharge_pressure: [0.3 MPa, 0.5 MPa, 0.7 MPa]      # a list: these values
      cylinders.left.bore: {from: 25 mm, to: 35 mm, steps: 3}         # a range: evenly spaced
      nodes.acc2.precharge_volume:                                    # the mapping form; `also`
        values: [150 ml, 250 ml]                                      # sets the same value at
        also: [nodes.acc1.precharge_volume]                           # more paths (symmetry)
    latin_hypercube: {samples: 50, seed: 1}  # optional; without it, every combination (grid)
    figures:                                # what to collect from each run
      - peak: body.roll                     # max |x| over the run, and its time
      - max: node.right_top.p               # largest value, and its time
      - min: node.left_top.p                # smallest value, and its time
      - final: body.roll                    # value at the end time
      - fit: roll                           # or {mode: roll, window: [1 s, 3 s]}
      - static_stiffness: roll              # or {mode: roll, tyres: false}
      - handling: roll_gradient             # static roll gradient, rad per m/s^2 (needs cg_height)

Parameters are YAML paths as ``hisnet run --set`` takes them (``edges.v_left_top.bleed_diameter``,
``edges.v_left_top.forward.cracking_pressure``), with values in units (``"0.5 MPa"``; plain
numbers for dimensionless values; names such as ``Radau`` in lists only). A range
``{from, to, steps}`` gives ``steps`` evenly spaced values, ends included (integers stay integers).
``peak``, ``max``, ``min`` and ``final`` name any :class:`~hisnet.results.Result` channel.
``fit`` fits a damped sinusoid to a mode's transient (:func:`hisnet.analysis.fit_transient`:
bounce, roll, pitch or warp; default window 1 s to the end; ``relative_to_axle: true`` fits the
body's motion relative to its wheels) and gives the natural frequency (Hz), damping ratio,
effective stiffness ``I*omega_n^2`` and damping, and the fit's R^2; ``static_stiffness`` gives a
mode's static stiffness (:func:`hisnet.analysis.static_stiffness`), on the tyres or, with
``tyres: false``, with the wheels held.

Designs. Without ``latin_hypercube`` the variants are the full-factorial grid: every combination
of the parameters' values, the first parameter varying slowest. With ``latin_hypercube:
{samples: N, seed: S}`` the variants are N points of a Latin hypercube in the unit cube
(:class:`scipy.stats.qmc.LatinHypercube`, seeded, so a study is reproducible), mapped linearly
onto each range ``{from, to}`` (no ``steps``); a list parameter takes value ``floor(u*k)`` of its
k values.

Checked before any run, with the circuit loader's file:line messages pointing into the study
file: the keys of the study (did-you-mean for unknown ones), the circuit and the scenario, each
parameter path (every value of a list, both ends of a range, each ``also`` path, by loading the
circuit with that override) and its units, and each figure's channel. A value the circuit
rejects as out of range only makes the variants that use it fail: it is reported as a warning,
and those variants are recorded with the loader's message.

Output, in ``DIR``:

* ``results.csv``: one row per variant, appended (and flushed to disk) as each finishes, in the
  order they finish. Columns: ``id`` (a hash of the variant's parameter values in SI, stable
  across runs), ``variant`` (its number in the design), one column per parameter headed
  ``path [SI unit]`` (SI values), one per figure value headed e.g. ``peak |body.roll| [rad]``,
  ``peak |body.roll| time [s]``, then ``status``, ``failure`` (the message, empty on success)
  and ``wall_s``. Status ``success``; ``failed``: a rejected value, an assembly or solver
  failure, the figures empty; ``partial``: the run succeeded but some figure could not be
  computed (e.g. a fit window without one damped period), whose columns are empty. Either way
  the study goes on.
* ``study.json``: the study's definition and its SHA-256 (of the circuit's text, the scenario,
  the end time, the parameters, the design and the figures). Re-running a study into the same
  folder skips the variants already in ``results.csv`` (failed ones included: their failure is
  deterministic; delete a row to run it again); a *different* study is refused.
* ``sensitivity.png``: each figure against each numeric parameter, one scatter panel per pair.
* ``tornado.png``: per figure, the parameters ranked by how much they move it.

Sensitivity measure (see :func:`sensitivity`): the figure is fitted over the successful variants
by least squares with a linear model in the numeric parameters, each scaled to 0..1 over its
swept span; a parameter's *effect* is its coefficient: the change in the figure that the fit
attributes to moving that parameter from the low end of its range to the high end with the
others held. On a full grid this is the main effect of the parameter's linear trend; on a Latin
hypercube it is a multiple linear regression. The fit's R^2 says how much of the variation the
linear model explains; the standardized coefficient (effect x std of the scaled parameter / std
of the figure) is printed too. Non-numeric parameters are left out of the ranking.

Execution: local processes by default (:class:`concurrent.futures.ProcessPoolExecutor`, spawned,
``--workers`` of them, default ``os.cpu_count()``); with ``--scheduler`` an existing Dask
cluster (``pip install 'hisnet[distributed]'``; hisnet must be installed on its workers, the
circuit's text is sent with each task). Progress over variants, with the estimated time left,
goes to stderr. From Python::

    study = load_study("circuits/studies/halfcar_sweep.yaml")
    report = run_study(study, "runs/halfcar-sweep", workers=2)   # a SweepReport
    results, files = write_sensitivity(study, report.table.rows, Path("runs/halfcar-sweep"))

(the workers are spawned, so a script that calls :func:`run_study` keeps its top level under
``if __name__ == "__main__":``, as with any ``multiprocessing`` code).

Exit codes: 0 the study is complete (every variant has its row; some may have failed, which is
reported as a warning), 2 bad input (study file, circuit, arguments, or ``DIR`` holding another
study), 3 incomplete (a worker process or the cluster lost variants: re-run to resume them) or
no variant succeeded, 130 interrupted (the rows written are kept; re-run to resume).
"""

from __future__ import annotations

import copy
import csv
import datetime
import difflib
import hashlib
import io
import itertools
import json
import math
import os
import re
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from . import units
from .errors import CircuitError, HisnetError, Issue, SchemaError, UnitError

STUDY_KEYS = {
    "circuit": "circuit file, relative to the study file",
    "scenario": "scenario of the circuit",
    "end_time": "replaces the scenario's end time",
    "description": "free text",
    "parameters": "YAML path -> values",
    "latin_hypercube": "{samples, seed}: sample the ranges instead of the full grid",
    "figures": "what to collect from each run",
}
PARAMETER_KEYS = ("values", "from", "to", "steps", "also")
#: figure kind -> what it collects (each also gives its time, except ``final``)
FIGURE_KINDS = {
    "peak": "largest |x| of a channel over the run, and its time",
    "max": "largest value of a channel, and its time",
    "min": "smallest value of a channel, and its time",
    "final": "value of a channel at the end time",
    "fit": "damped-sinusoid fit of a mode's transient: natural frequency, damping ratio, effective stiffness "
    "and damping (hisnet.analysis.fit_transient)",
    "static_stiffness": "static stiffness of a mode (hisnet.analysis.static_stiffness)",
    "handling": "`roll_gradient`: the static roll gradient under lateral acceleration (hisnet.handling)",
}
FIT_KEYS = ("mode", "window", "relative_to_axle")
STATIC_KEYS = ("mode", "tyres")
RESULTS_CSV, STUDY_JSON = "results.csv", "study.json"
#: the status column's values
ROW_STATUSES = ("success", "failed", "partial", "interrupted")
#: a study of more variants is refused before any is built (at a second a run, 1e5 runs take a day)
MAX_VARIANTS = 100_000
SCHEDULER_TIMEOUT = "10s"  # to connect to a Dask scheduler
_NUMBER = re.compile(r"^\s*[-+]?(\d|\.\d)")
_ANGLE_UNITS = {"radian", "degree", "arcminute", "arcsecond", "turn", "revolution"}


# -- the study -----------------------------------------------------------------------------------
@dataclass
class Parameter:
    """One swept parameter: a YAML path (and ``also`` paths set to the same value).

    Either ``values`` (a list, as written) or a range ``low``..``high`` (SI) with ``steps``.
    ``dimension`` is a key of :data:`hisnet.units.DIMENSIONS`, or None for names (``Radau``)."""

    path: str
    also: tuple[str, ...] = ()
    values: list | None = None
    low: float | None = None
    high: float | None = None
    steps: int | None = None
    dimension: str | None = "dimensionless"
    integer: bool = False

    @property
    def paths(self) -> tuple[str, ...]:
        return (self.path, *self.also)

    @property
    def unit(self) -> str:
        """The SI unit of the column ("1" for plain numbers, "" for names)."""
        if self.dimension is None:
            return ""
        if self.dimension == "dimensionless":
            return "1"
        return units.DIMENSIONS[self.dimension][0].replace("**", "^")

    @property
    def column(self) -> str:
        return f"{self.path} [{self.unit}]" if self.dimension is not None else self.path

    @property
    def numeric(self) -> bool:
        return self.dimension is not None

    def si(self, value) -> float | str:
        """The SI value of ``value`` (a value as written or as produced for a range)."""
        if self.dimension is None:
            return str(value)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        return units.to_si(value, "dimensionless" if self.dimension == "angle" else self.dimension)

    def from_si(self, x: float):
        """The override value for SI value ``x`` (a range's point), exact in SI."""
        if self.integer:
            return int(round(x))
        if self.dimension in ("dimensionless", "angle"):
            return float(x)
        return f"{float(x)!r} {units.DIMENSIONS[self.dimension][0]}"

    def levels(self) -> list:
        """The grid values of this parameter, as override values."""
        if self.values is not None:
            return list(self.values)
        n = self.steps or 2
        xs = [self.low + (self.high - self.low) * k / (n - 1) for k in range(n)]
        out = []
        for x in xs:
            v = self.from_si(x)
            if v not in out:
                out.append(v)
        return out

    def sample(self, u: float):
        """The override value at ``u`` in [0, 1) (a Latin hypercube coordinate)."""
        if self.values is not None:
            return self.values[min(int(u * len(self.values)), len(self.values) - 1)]
        return self.from_si(self.low + u * (self.high - self.low))

    def definition(self) -> dict:
        d: dict[str, Any] = {"path": self.path, "also": list(self.also)}
        if self.values is not None:
            d["values"] = [self.si(v) for v in self.values]
        else:
            d.update({"from": self.low, "to": self.high, "steps": self.steps, "integer": self.integer})
        return d


@dataclass
class FigureSpec:
    """One figure to collect: ``kind`` (a key of :data:`FIGURE_KINDS`) of ``target``, a channel
    name (peak, max, min, final) or a mode (fit, static_stiffness: bounce, roll, pitch, warp).
    ``window`` (s, end None: the run's end) and ``relative_to_axle`` are the fit's options
    (:func:`hisnet.analysis.fit_transient`; window None: its default), ``tyres`` the static
    stiffness's (:func:`hisnet.analysis.static_stiffness`)."""

    kind: str
    target: str
    window: tuple[float, float | None] | None = None
    relative_to_axle: bool = False
    tyres: bool = True

    def definition(self) -> list:
        if self.kind == "fit":
            return [self.kind, self.target, self.window, self.relative_to_axle]
        if self.kind == "static_stiffness":
            return [self.kind, self.target, self.tyres]
        return [self.kind, self.target]

    def columns(self) -> list[tuple[str, bool]]:
        """(CSV header, whether it is a value to rank: not a time or a fit quality) per column."""
        if self.kind in ("fit", "static_stiffness"):
            from .analysis import MODE_UNITS

            su = MODE_UNITS[self.target][1]
            if self.kind == "static_stiffness":
                return [(f"static_stiffness {self.target}{'' if self.tyres else ' wheels_held'} [{su}]", True)]
            du = su.replace("/", "*s/") if "/" in su else su + "*s"
            name = f"fit {self.target}{' relative_to_axle' if self.relative_to_axle else ''}"
            return [
                (f"{name} natural_frequency [Hz]", True),
                (f"{name} damping_ratio [1]", True),
                (f"{name} effective_stiffness [{su}]", True),
                (f"{name} effective_damping [{du}]", True),
                (f"{name} fit_r2 [1]", False),
            ]
        if self.kind == "handling":  # rad of roll per m/s^2 of lateral acceleration
            return [(f"handling {self.target} [rad*s^2/m]", True)]
        from .results import unit_of

        unit = unit_of(self.target)
        name = f"peak |{self.target}|" if self.kind == "peak" else f"{self.kind} {self.target}"
        cols = [(f"{name} [{unit}]", True)]
        if self.kind != "final":
            cols.append((f"{name} time [s]", False))
        return cols


@dataclass
class Variant:
    """One point of the design: parameter path -> override value, and its stable ``id``."""

    index: int
    values: dict[str, Any]
    si: dict[str, float | str]
    id: str

    def overrides(self, parameters: list[Parameter]) -> dict[str, Any]:
        """The loader overrides: every path of every parameter."""
        return {p: self.values[par.path] for par in parameters for p in par.paths}


@dataclass
class Study:
    """A validated study: the circuit's text, the scenario, the parameters, the variants."""

    file: str
    circuit_file: str
    circuit_text: str
    scenario: str
    end_time: float | None
    parameters: list[Parameter]
    figures: list[FigureSpec]
    design: str  # "grid" or "latin_hypercube"
    samples: int | None = None
    seed: int | None = None
    variants: list[Variant] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    circuit_name: str = ""

    def definition(self) -> dict:
        """What makes two studies the same (the study's hash is of this)."""
        return {
            "circuit_sha256": hashlib.sha256(self.circuit_text.encode()).hexdigest(),
            "scenario": self.scenario,
            "end_time": self.end_time,
            "parameters": [p.definition() for p in self.parameters],
            "design": {"kind": self.design, "samples": self.samples, "seed": self.seed},
            "figures": [f.definition() for f in self.figures],
        }

    @property
    def sha256(self) -> str:
        return hashlib.sha256(json.dumps(self.definition(), sort_keys=True).encode()).hexdigest()

    def figure_columns(self) -> list[tuple[str, bool]]:
        return [c for f in self.figures for c in f.columns()]

    def columns(self) -> list[str]:
        """The header of ``results.csv``."""
        return (
            ["id", "variant"]
            + [p.column for p in self.parameters]
            + [c for c, _ in self.figure_columns()]
            + ["status", "failure", "wall_s"]
        )


def load_study(path: str | Path) -> Study:
    """Read and validate a study file; raises :class:`~hisnet.errors.CircuitError` listing every
    problem (file, line, YAML path, expected, found, hint), before anything runs."""
    from .loader import _Reader, read_source

    path = Path(path)
    text = read_source(path, "study")
    r = _Reader(str(path), text)
    tree = r.parse()  # a duplicate key or invalid YAML: the circuit loader's message, with line and column
    r.refuse_surrogates(tree)
    if not isinstance(tree, dict):
        raise SchemaError([Issue("schema", "", "a study file must be a YAML mapping", file=str(path))])
    r.unknown_keys(tree, "", STUDY_KEYS)
    for key in ("circuit", "scenario", "parameters", "figures"):
        if key not in tree:
            r.issue("schema", key, "missing required key", tree, expected=f"{key}: {_EXAMPLES[key]}")

    base = _read_circuit(r, tree, path)
    scenario = _read_scenario(r, tree, base)
    end_time = None
    if "end_time" in tree:
        try:
            end_time = units.to_si(tree["end_time"], "time")
            if end_time <= 0:
                r.issue("value", "end_time", "must be positive", tree, "end_time", found=repr(tree["end_time"]))
        except units.QuantityError as exc:
            r.issue("unit", "end_time", str(exc), tree, "end_time", expected="a time", found=repr(tree["end_time"]))
            end_time = None
    design, samples, seed = _read_design(r, tree)
    parameters = _read_parameters(r, tree, design)
    _check_paths_distinct(r, tree, parameters)
    _check_design_size(r, tree, design, [p for p, *_ in parameters])
    figures = _read_figures(r, tree)
    warnings: list[str] = []
    if base is not None:
        circuit, circuit_text = base
        for par, pm, container, values in parameters:
            _check_against_circuit(r, par, pm, container, values, circuit, circuit_text, warnings)
        if scenario is not None:
            _check_figures(r, figures, circuit, scenario, end_time)
    if r.issues:
        kinds = {i.kind for i in r.issues}
        raise (UnitError if kinds == {"unit"} else SchemaError)(r.issues)
    circuit, circuit_text = base
    study = Study(
        file=str(path),
        circuit_file=str(circuit.file),
        circuit_text=circuit_text,
        scenario=scenario,
        end_time=end_time,
        parameters=[p for p, *_ in parameters],
        figures=[f for f, *_ in figures],
        design=design,
        samples=samples,
        seed=seed,
        warnings=warnings,
        circuit_name=circuit.name,
    )
    study.variants = make_variants(study.parameters, design, samples, seed)
    n_unique = len({v.id for v in study.variants})
    if n_unique < len(study.variants):
        study.warnings.append(f"{len(study.variants) - n_unique} variants repeat another's values: each runs once")
        seen: set[str] = set()
        study.variants = [v for v in study.variants if not (v.id in seen or seen.add(v.id))]
    return study


def _check_paths_distinct(r, tree, parameters) -> None:
    """Each YAML path is set by one parameter: an ``also`` path that another parameter (or this one)
    also sets would override it silently, recording two values for one run."""
    owner: dict[str, str] = {}
    for par, *_ in parameters:
        owner.setdefault(par.path, par.path)
    for par, pm, _container, _ in parameters:
        spec = pm.get(par.path)
        for path in par.also:
            first = owner.get(path)
            if first is not None:
                what = "its own path" if first == par.path else f"the path of parameter {first}"
                r.issue(
                    "value",
                    f"parameters.{par.path}.also",
                    f"also: {path} is {what}: one of the two values would silently override the other",
                    spec if isinstance(spec, dict) else pm,
                    "also" if isinstance(spec, dict) else par.path,
                    expected="paths no other parameter sets",
                    found=path,
                    hint="remove it from also, or sweep the two paths as one parameter",
                )
            else:
                owner[path] = par.path


def design_size(design: str, samples: int | None, parameters: list[Parameter]) -> int:
    """How many variants the design has, counted without building any."""
    if design != "grid":
        return samples or 0
    n = 1
    for p in parameters:
        n *= len(p.values) if p.values is not None else (p.steps or 2)
    return n


def _check_design_size(r, tree, design: str, parameters: list[Parameter]) -> None:
    samples = (tree.get("latin_hypercube") or {}).get("samples") if design != "grid" else None
    if design != "grid" and not isinstance(samples, int):
        return
    n = design_size(design, samples, parameters)
    if n <= MAX_VARIANTS:
        return
    if design == "grid":
        counts = " x ".join(str(len(p.values) if p.values is not None else p.steps or 2) for p in parameters)
        r.issue(
            "value",
            "parameters",
            f"the grid has {counts} = {n:.3g} variants, more than the {MAX_VARIANTS} a study may have",
            tree,
            "parameters",
            expected=f"at most {MAX_VARIANTS} variants",
            found=f"{n:.3g}",
            hint="use fewer steps or values, or sample the ranges with `latin_hypercube: {samples: 200, seed: 1}`",
        )
    else:
        r.issue(
            "value",
            "latin_hypercube.samples",
            f"{n:.3g} samples, more than the {MAX_VARIANTS} a study may have",
            tree["latin_hypercube"],
            "samples",
            expected=f"at most {MAX_VARIANTS} samples",
            found=f"{n}",
            hint="a Latin hypercube needs about 10 samples per parameter",
        )


_EXAMPLES = {
    "circuit": "../halfcar.yaml",
    "scenario": "roll_50kNm",
    "parameters": "{nodes.acc1.precharge_pressure: [0.3 MPa, 0.5 MPa]}",
    "figures": "[{peak: body.roll}]",
}


def _read_circuit(r, tree, study_path: Path):
    """The base circuit (loaded without overrides) and its text, or None after an issue."""
    from .loader import loads, read_source

    name = tree.get("circuit")
    if name is None:
        return None
    if not isinstance(name, str):
        r.issue("schema", "circuit", "expected a file name", tree, "circuit", found=repr(name))
        return None
    cpath = Path(name) if Path(name).is_absolute() else study_path.parent / name
    try:
        text = read_source(cpath)
    except SchemaError as exc:
        r.issue(
            "schema",
            "circuit",
            f"{exc.first.message} ({cpath})",
            tree,
            "circuit",
            hint="a relative path is relative to the study file's folder",
        )
        return None
    circuit = loads(text, _display_path(cpath))  # an error of the circuit itself is the circuit's
    return circuit, text


def _display_path(p: Path) -> str:
    try:
        return os.path.relpath(p)
    except ValueError:  # another drive
        return str(p)


def _read_scenario(r, tree, base) -> str | None:
    name = tree.get("scenario")
    if name is None:
        return None
    if not isinstance(name, str):
        r.issue("schema", "scenario", "expected a scenario name", tree, "scenario", found=repr(name))
        return None
    if base is not None and name not in base[0].scenarios:
        known = list(base[0].scenarios)
        close = difflib.get_close_matches(name, known, n=1)
        r.issue(
            "schema",
            "scenario",
            f"no scenario named {name!r} in {base[0].file} (known: {', '.join(known) or 'none'})",
            tree,
            "scenario",
            expected="a scenario of the circuit",
            found=repr(name),
            hint=f"did you mean '{close[0]}'?" if close else None,
        )
        return None
    return name


def _read_design(r, tree) -> tuple[str, int | None, int | None]:
    lhs = tree.get("latin_hypercube")
    if lhs is None:
        return "grid", None, None
    if not isinstance(lhs, dict):
        r.issue(
            "schema",
            "latin_hypercube",
            "expected a mapping",
            tree,
            "latin_hypercube",
            expected="{samples: 50, seed: 1}",
        )
        return "latin_hypercube", None, None
    r.unknown_keys(lhs, "latin_hypercube", ("samples", "seed"))
    out = []
    for key, low, required in (("samples", 1, True), ("seed", 0, False)):
        v = lhs.get(key)
        if v is None:
            if required:
                r.issue("schema", f"latin_hypercube.{key}", "missing required key", lhs, expected=f"{key}: 50")
            out.append(None if required else 0)
            continue
        if isinstance(v, bool) or not isinstance(v, int) or v < low:
            r.issue(
                "schema",
                f"latin_hypercube.{key}",
                f"expected an integer >= {low}, got {v!r}",
                lhs,
                key,
                expected=f"an integer >= {low}",
                found=repr(v),
            )
            out.append(None)
            continue
        out.append(v)
    return "latin_hypercube", out[0], out[1]


def _read_parameters(r, tree, design: str) -> list[tuple[Parameter, Any, Any, list]]:
    """Each parameter with where it is written and the values to check against the circuit:
    (parameter, the parameters mapping, the parameter's own mapping (or the parameters mapping
    for a plain list), [(value, container, key, YAML path), ...])."""
    pm = tree.get("parameters")
    if pm is None:
        return []
    if not isinstance(pm, dict) or not pm:
        r.issue(
            "schema",
            "parameters",
            "expected a mapping of YAML paths to values",
            tree,
            "parameters",
            expected=f"parameters: {_EXAMPLES['parameters']}",
            found=repr(pm),
        )
        return []
    out = []
    for key, spec in pm.items():
        ypath = f"parameters.{key}"
        if not isinstance(key, str) or not key or any(not k for k in key.split(".")):
            r.issue("schema", ypath, "expected a YAML path such as nodes.acc1.precharge_pressure", pm, key)
            continue
        parsed = _read_parameter(r, pm, key, spec, ypath, design)
        if parsed is not None:
            par, container, _, values = parsed
            out.append((par, pm, container, values))
    return out


def _read_parameter(r, pm, key: str, spec, ypath: str, design: str):
    also: tuple[str, ...] = ()
    if isinstance(spec, list):
        return _list_parameter(r, key, also, spec, ypath, pm, key)
    if not isinstance(spec, dict):
        r.issue(
            "schema",
            ypath,
            f"expected a list of values or a range, got {spec!r}",
            pm,
            key,
            expected="[v1, v2, ...] or {from: A, to: B, steps: N}",
            found=repr(spec),
            hint=f"for one value write [{spec}]",
        )
        return None
    r.unknown_keys(spec, ypath, PARAMETER_KEYS)
    if "also" in spec:
        a = spec["also"]
        a = [a] if isinstance(a, str) else a
        if not isinstance(a, list) or not all(isinstance(x, str) and x for x in a):
            r.issue("schema", f"{ypath}.also", "expected a list of YAML paths", spec, "also", found=repr(spec["also"]))
            return None
        also = tuple(a)
    if "values" in spec:
        extra = [k for k in ("from", "to", "steps") if k in spec]
        if extra:
            r.issue("schema", f"{ypath}.{extra[0]}", "give either values or a range, not both", spec, extra[0])
            return None
        vals = spec["values"]
        if not isinstance(vals, list):
            r.issue("schema", f"{ypath}.values", "expected a list", spec, "values", found=repr(vals))
            return None
        return _list_parameter(r, key, also, vals, f"{ypath}.values", spec, "values")
    return _range_parameter(r, key, also, spec, ypath, design)


def _list_parameter(r, key, also, values: list, ypath: str, container, ckey):
    if not values:
        r.issue("schema", ypath, "an empty list of values", container, ckey, expected="at least one value")
        return None
    dims = []
    for i, v in enumerate(values):
        dim = _dimension_of(v)
        if dim == "?":
            r.issue(
                "unit",
                f"{ypath}[{i}]",
                f"cannot read {v!r} as a quantity",
                values,
                i,
                expected="a value with its unit, e.g. '0.5 MPa'",
                found=repr(v),
            )
            return None
        dims.append(dim)
    numeric = [d for d in dims if d is not None]
    if numeric and len(numeric) < len(dims):
        i = next(i for i, d in enumerate(dims) if d is None)
        r.issue(
            "schema",
            f"{ypath}[{i}]",
            f"mixes names and quantities: {values[i]!r} among numbers",
            values,
            i,
            expected="all quantities or all names",
            found=repr(values[i]),
        )
        return None
    for i, d in enumerate(dims):
        if d is not None and d != dims[0] and {d, dims[0]} != {"dimensionless", "angle"}:
            r.issue(
                "unit",
                f"{ypath}[{i}]",
                f"expected {units.describe_dimension(dims[0])} like the first value, got {values[i]!r}",
                values,
                i,
                expected=units.describe_dimension(dims[0]),
                found=f"{values[i]!r} ({units.describe_dimension(d)})",
            )
            return None
    par = Parameter(key, also, values=list(values), dimension=dims[0])
    return par, container, ckey, [(v, values, i, f"{ypath}[{i}]") for i, v in enumerate(values)]


def _range_parameter(r, key, also, spec, ypath: str, design: str):
    missing = [k for k in ("from", "to") if k not in spec]
    if missing:
        r.issue(
            "schema",
            f"{ypath}.{missing[0]}",
            "missing required key",
            spec,
            expected="{from: A, to: B, steps: N} or {values: [...]}",
            hint=f"add `{missing[0]}: ...`",
        )
        return None
    ends, dims = [], []
    for k in ("from", "to"):
        v = spec[k]
        dim = _dimension_of(v)
        if dim is None or dim == "?":
            r.issue(
                "unit",
                f"{ypath}.{k}",
                f"a range needs numbers or quantities, got {v!r}",
                spec,
                k,
                expected="a value with its unit, e.g. '0.5 MPa'",
                found=repr(v),
                hint="list names as values: [Radau, BDF]" if dim is None else None,
            )
            return None
        dims.append(dim)
    if dims[0] != dims[1]:
        r.issue(
            "unit",
            f"{ypath}.to",
            f"expected {units.describe_dimension(dims[0])} like from, got {spec['to']!r}",
            spec,
            "to",
            expected=units.describe_dimension(dims[0]),
            found=f"{spec['to']!r} ({units.describe_dimension(dims[1])})",
        )
        return None
    par = Parameter(key, also, dimension=dims[0])
    ends = [par.si(spec["from"]), par.si(spec["to"])]
    par.low, par.high = ends
    par.integer = all(isinstance(spec[k], int) and not isinstance(spec[k], bool) for k in ("from", "to"))
    steps = spec.get("steps")
    if design == "latin_hypercube":
        if steps is not None:
            r.issue(
                "schema",
                f"{ypath}.steps",
                "a latin_hypercube samples the range: steps has no meaning",
                spec,
                "steps",
                hint="remove steps, or drop latin_hypercube for the full grid",
            )
            return None
    elif steps is None:
        r.issue(
            "schema",
            f"{ypath}.steps",
            "a range in a grid study needs steps",
            spec,
            expected="steps: an integer >= 2",
            hint="add `steps: 3`, or sample the ranges with `latin_hypercube: {samples: 20, seed: 1}`",
        )
        return None
    elif isinstance(steps, bool) or not isinstance(steps, int) or steps < 2:
        r.issue(
            "schema",
            f"{ypath}.steps",
            f"expected an integer >= 2, got {steps!r}",
            spec,
            "steps",
            expected="an integer >= 2",
            found=repr(steps),
        )
        return None
    par.steps = steps
    return par, spec, None, [(spec[k], spec, k, f"{ypath}.{k}") for k in ("from", "to")]


def _dimension_of(value) -> str | None:
    """The dimension of a written value: a key of DIMENSIONS, None for a name, "?" if unreadable."""
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return "dimensionless"
    if not isinstance(value, str):
        return "?"
    if not _NUMBER.match(value):
        return None
    try:
        q = units.parse(value)
    except units.QuantityError:
        return "?"
    if not hasattr(q, "dimensionality"):
        return "dimensionless"
    if q.dimensionless:
        return "angle" if str(q.units) in _ANGLE_UNITS else "dimensionless"
    for dim, (si, _) in units.DIMENSIONS.items():
        if dim in ("dimensionless", "angle"):
            continue
        if units.registry().Quantity(1, si).dimensionality == q.dimensionality:
            return dim
    return "?"


def _check_against_circuit(r, par: Parameter, pm, container, values, circuit, text: str, warnings: list) -> None:
    """Load the circuit with each value at every path of ``par``; report bad paths and units."""
    from .loader import _KeyMark, loads

    for p in par.paths:
        problem = _path_problem(circuit.raw, p)
        if problem:
            where = (_KeyMark(pm), par.path) if p == par.path else (container, "also")
            ypath = f"parameters.{par.path}" + ("" if p == par.path else ".also")
            r.issue("schema", ypath, problem[0], *where, expected="an existing YAML path", found=p, hint=problem[1])
            return
    for value, vc, vk, vpath in values:
        try:
            loads(text, circuit.file, {p: value for p in par.paths})
        except CircuitError as exc:
            for issue in exc.issues:
                if issue.kind == "value":
                    w = f"{par.path} = {value!r}: the circuit rejects it ({issue.message}); variants with it will fail"
                    if w not in warnings:
                        warnings.append(w)
                    continue
                r.issue(
                    issue.kind,
                    vpath,
                    f"at {issue.path}: {issue.message}",
                    vc,
                    vk,
                    expected=issue.expected,
                    found=issue.found,
                    hint=issue.hint,
                )
            if any(i.kind != "value" for i in exc.issues):
                return


def _path_problem(tree, path: str) -> tuple[str, str | None] | None:
    """Why ``path`` cannot be overridden in ``tree`` (message, hint), or None. The last key may
    be new (an optional key the file does not write): the loader checks it."""
    from .loader import override_keys

    keys = override_keys(path)
    if keys is None:
        return f"malformed path {path!r}", "names joined by dots, list items as [0]"
    if keys[0] == "templates":
        return "templates are YAML anchors copied where they are used: overriding them changes nothing", (
            "sweep the key of each element that uses the template (list them in also:)"
        )
    node = tree
    for i, k in enumerate(keys):
        if isinstance(node, list):
            if not str(k).lstrip("-").isdigit() or not -len(node) <= int(k) < len(node):
                return f"{'.'.join(map(str, keys[:i]))} is a list of {len(node)} item(s): no item [{k}]", None
            node = node[int(k)]
            continue
        k = str(k)
        if not isinstance(node, dict):
            return f"{'.'.join(map(str, keys[:i]))} is a value, not a mapping", None
        if k not in node:
            if i == len(keys) - 1:
                return None
            close = difflib.get_close_matches(k, [str(x) for x in node], n=1)
            at = ".".join(map(str, keys[:i])) or "the top level"
            known = ", ".join(str(x) for x in list(node)[:12])
            return f"no key {k!r} at {at}", f"did you mean '{close[0]}'?" if close else f"keys there: {known}"
        node = node[k]
    if isinstance(node, dict):
        return f"{path} is a mapping, not a value", f"name one of its keys, e.g. {path}.{next(iter(node), '...')}"
    if isinstance(node, list):
        return f"{path} is a list: its items have no YAML path", None
    return None


def _read_figures(r, tree) -> list[tuple[FigureSpec, Any, int]]:
    fl = tree.get("figures")
    if fl is None:
        return []
    if not isinstance(fl, list) or not fl:
        r.issue("schema", "figures", "expected a list of figures", tree, "figures", expected="[{peak: body.roll}]")
        return []
    out = []
    for i, item in enumerate(fl):
        ypath = f"figures[{i}]"
        if not isinstance(item, dict) or len(item) != 1:
            r.issue(
                "schema",
                ypath,
                f"expected one `kind: channel` pair, got {item!r}",
                fl,
                i,
                expected="e.g. peak: body.roll",
                found=repr(item),
                hint=f"kinds: {', '.join(FIGURE_KINDS)}",
            )
            continue
        kind, target = next(iter(item.items()))
        if kind not in FIGURE_KINDS:
            close = difflib.get_close_matches(str(kind), list(FIGURE_KINDS), n=1)
            r.issue(
                "schema",
                f"{ypath}.{kind}",
                f"unknown figure kind {kind!r}",
                item,
                kind,
                expected=" | ".join(FIGURE_KINDS),
                found=repr(kind),
                hint=f"did you mean '{close[0]}'?" if close else None,
            )
            continue
        if kind in ("fit", "static_stiffness"):
            spec = _read_mode_figure(r, item, kind, target, f"{ypath}.{kind}")
            if spec is not None:
                out.append((spec, item, kind))
            continue
        if not isinstance(target, str):
            r.issue("schema", f"{ypath}.{kind}", "expected a channel name", item, kind, found=repr(target))
            continue
        out.append((FigureSpec(str(kind), target), item, kind))
    return out


def _read_mode_figure(r, item, kind: str, target, ypath: str) -> FigureSpec | None:
    """``fit: roll`` or ``fit: {mode: roll, window: [1 s, 3 s], relative_to_axle: false}``;
    ``static_stiffness: roll`` or ``static_stiffness: {mode: roll, tyres: false}``."""
    from .analysis import MODES

    spec = FigureSpec(kind, "")
    if isinstance(target, dict):
        r.unknown_keys(target, ypath, FIT_KEYS if kind == "fit" else STATIC_KEYS)
        opts, mode, where = target, target.get("mode"), (target, "mode")
        if mode is None:
            r.issue("schema", f"{ypath}.mode", "missing required key", target, expected="mode: roll")
            return None
    else:
        opts, mode, where = {}, target, (item, kind)
    if mode not in MODES:
        close = difflib.get_close_matches(str(mode), MODES, n=1)
        r.issue(
            "schema",
            f"{ypath}.mode" if opts else ypath,
            f"unknown mode {mode!r}",
            *where,
            expected=" | ".join(MODES),
            found=repr(mode),
            hint=f"did you mean '{close[0]}'?" if close else None,
        )
        return None
    spec.target = mode
    for key in ("relative_to_axle", "tyres"):
        if key in opts:
            if not isinstance(opts[key], bool):
                r.issue("schema", f"{ypath}.{key}", "expected true or false", opts, key, found=repr(opts[key]))
                return None
            setattr(spec, key, opts[key])
    if "window" in opts:
        w = opts["window"]
        ok = isinstance(w, list) and len(w) == 2 and w[0] is not None
        try:
            spec.window = (units.to_si(w[0], "time"), None if w[1] is None else units.to_si(w[1], "time"))
        except (units.QuantityError, TypeError, IndexError, KeyError):
            ok = False
        if not ok or (spec.window[1] is not None and spec.window[1] <= spec.window[0]):
            r.issue(
                "schema",
                f"{ypath}.window",
                f"expected [start, end] times, end after start (end null: the run's end), got {w!r}",
                opts,
                "window",
                expected="[1.0 s, 3.0 s]",
                found=repr(w),
            )
            return None
    return spec


def _check_figures(r, figures, circuit, scenario: str, end_time: float | None) -> None:
    """Each figure's channel must be a channel of the base circuit's runs; a mode must be one the
    vehicle has; a fit window must start before the run ends."""
    from .analysis import AnalysisError, mode_inertia
    from .assembly import assemble

    names = set(channel_names(circuit, scenario))
    mech = assemble(circuit).mech
    t_end = end_time if end_time is not None else circuit.scenarios[scenario].end_time
    for spec, item, key in figures:
        if spec.kind in ("fit", "static_stiffness"):
            try:
                mode_inertia(mech, spec.target)
            except AnalysisError as exc:
                r.issue("value", f"figures.{spec.kind}", str(exc), item, key, found=repr(spec.target))
                continue
            start = (spec.window or _default_fit_window())[0]
            if spec.kind == "fit" and start >= t_end:
                r.issue(
                    "value",
                    f"figures.{spec.kind}",
                    f"the fit window starts at {start:g} s, not before the run's end at {t_end:g} s",
                    item,
                    key,
                    expected=f"a window inside 0..{t_end:g} s",
                    hint=f"give `{{mode: {spec.target}, window: [START, END]}}` or a later end_time",
                )
            continue
        if spec.kind == "handling":  # hisnet.handling: a figure of the car, needing its roll axis
            if spec.target != "roll_gradient" or mech.roll_arm is None:
                r.issue("value", "figures.handling", "expected `roll_gradient` of a car with cg_height", item, key)
            continue
        if spec.target not in names:
            close = difflib.get_close_matches(spec.target, sorted(names), n=3)
            r.issue(
                "schema",
                f"figures.{spec.kind}",
                f"no channel {spec.target!r} in a run of this circuit",
                item,
                key,
                expected="a Result channel name",
                found=repr(spec.target),
                hint=f"did you mean {', '.join(close)}?" if close else "see `hisnet run ... --out` timeseries.csv",
            )


def _default_fit_window() -> tuple[float, float | None]:
    import inspect

    from .analysis import fit_transient

    window = inspect.signature(fit_transient).parameters["window"].default
    return (0.0, None) if window is None else (window[0] or 0.0, window[1])


def channel_names(circuit, scenario: str) -> list[str]:
    """The channel names a run of ``scenario`` on ``circuit`` has."""
    import numpy as np

    from .assembly import assemble
    from .results import derive_channels

    system = assemble(circuit)
    y0 = system.initial_state()[None, :]
    return list(derive_channels(system, y0, np.array([0.0]), circuit.scenario(scenario)))


def make_variants(parameters: list[Parameter], design: str, samples: int | None, seed: int | None) -> list[Variant]:
    """The design's points, numbered from 0 (grid: first parameter slowest)."""
    if design == "grid":
        points = [
            dict(zip([p.path for p in parameters], combo))
            for combo in itertools.product(*(p.levels() for p in parameters))
        ]
    else:
        from scipy.stats import qmc

        try:
            sampler = qmc.LatinHypercube(d=len(parameters), rng=seed)
        except TypeError:  # scipy before 1.15 names it seed
            sampler = qmc.LatinHypercube(d=len(parameters), seed=seed)
        u = sampler.random(samples)
        points = [{p.path: p.sample(float(u[k, j])) for j, p in enumerate(parameters)} for k in range(samples)]
    out = []
    for k, values in enumerate(points):
        si = {p.path: p.si(values[p.path]) for p in parameters}
        out.append(Variant(k, values, si, variant_id(si)))
    return out


def variant_id(si: dict[str, float | str]) -> str:
    """A stable id of a variant: the start of the SHA-256 of its parameter values in SI."""
    return hashlib.sha256(json.dumps(si, sort_keys=True).encode()).hexdigest()[:12]


# -- running one variant -------------------------------------------------------------------------
@dataclass
class Task:
    """Everything a worker needs to run one variant (picklable; the circuit travels as text)."""

    circuit_text: str
    circuit_file: str
    scenario: str
    end_time: float | None
    overrides: dict[str, Any]
    figures: list[FigureSpec]
    variant: int
    id: str


def run_variant(task: Task) -> dict:
    """Load, assemble and simulate one variant and compute its figures. Never raises for a
    failing variant: returns ``{"id", "status", "failure", "figures", "wall_s"}`` with status
    ``success``, ``partial`` (the run succeeded, some figures could not be computed: ``failure``
    says which and why), ``failed`` (no figures; the message says why) or ``interrupted`` (not to
    be recorded)."""
    from .assembly import assemble
    from .loader import loads
    from .solve import simulate

    t0 = time.perf_counter()
    figures: dict[str, float] = {}
    status, failure = "success", ""
    problems: list[str] = []
    try:
        circuit = loads(task.circuit_text, task.circuit_file, task.overrides)
        system = assemble(circuit)
        scenario = copy.copy(circuit.scenario(task.scenario))
        if task.end_time is not None:
            scenario.end_time = task.end_time
        result = simulate(system, scenario)
        status = result.solver["status"]
        if status == "success":
            figures, problems = compute_figures(task.figures, result, system)
            if problems:
                status, failure = "partial", "; ".join(problems)
        else:
            failure = _one_line(result.solver["message"]) or status
    except KeyboardInterrupt:
        status, failure = "interrupted", "interrupted"
    except CircuitError as exc:  # the override's line would point at the value it replaced: no lines
        status, failure = "failed", "; ".join(f"{i.path}: {i.message}" for i in exc.issues)
    except HisnetError as exc:
        status, failure = "failed", _one_line(str(exc))
    except Exception as exc:  # a variant must not stop the study: record what happened
        status, failure = "failed", _one_line(f"{type(exc).__name__}: {exc}")
    return {
        "id": task.id,
        "status": status,
        "failure": failure,
        "figures": figures,
        "wall_s": time.perf_counter() - t0,
    }


def compute_figures(specs: list[FigureSpec], result, system=None) -> tuple[dict[str, float], list[str]]:
    """The figure columns of one successful run, in SI, and the problems of the figures that
    could not be computed (``column: message``; their columns are left out). ``system`` is
    needed by static stiffness figures."""
    out: dict[str, float] = {}
    problems: list[str] = []
    for spec in specs:
        try:
            out.update(_figure(spec, result, system))
        except (HisnetError, KeyError) as exc:
            problems.append(f"{spec.kind} {spec.target}: {_one_line(str(exc).strip(chr(34) + chr(39)))}")
    return out, problems


def _figure(spec: FigureSpec, result, system) -> dict[str, float]:
    import numpy as np

    cols = [c for c, _ in spec.columns()]
    if spec.kind == "fit":
        from .analysis import fit_transient

        kw = {} if spec.window is None else {"window": spec.window}
        f = fit_transient(result, spec.target, relative_to_axle=spec.relative_to_axle, **kw)
        values = (f.natural_frequency_hz, f.damping_ratio, f.effective_stiffness, f.effective_damping, f.fit_r2)
        return {c: float(v) for c, v in zip(cols, values)}
    if spec.kind == "static_stiffness":
        from .analysis import static_stiffness

        return {cols[0]: float(static_stiffness(system, spec.target, tyres=spec.tyres).value)}
    if spec.kind == "handling":
        from .handling import static_roll_gradient

        return {cols[0]: float(static_roll_gradient(system))}
    x = result[spec.target]
    if spec.kind == "final":
        return {cols[0]: float(x[-1])}
    if spec.kind == "peak":
        i = int(np.nanargmax(np.abs(x)))
        value = abs(float(x[i]))
    elif spec.kind == "max":
        i = int(np.nanargmax(x))
        value = float(x[i])
    else:
        i = int(np.nanargmin(x))
        value = float(x[i])
    return {cols[0]: value, cols[1]: float(result.time[i])}


def _one_line(message: str) -> str:
    return "; ".join(line.strip() for line in message.splitlines() if line.strip())


# -- the results table ---------------------------------------------------------------------------
class ResultsTable:
    """``DIR/results.csv``: read on resume, one row appended and synced to disk per variant."""

    def __init__(self, path: Path, columns: list[str]):
        self.path = path
        self.columns = columns
        self.rows: list[dict[str, str]] = []

    def open(self) -> None:
        """Read the rows already written (dropping a last line cut short by a crash) or write
        the header."""
        if self.path.exists() and self.path.stat().st_size > 0:
            data = self.path.read_bytes()
            if not data.endswith(b"\n"):
                data = data[: data.rfind(b"\n") + 1]
                with open(self.path, "r+b") as fh:
                    fh.truncate(len(data))
            try:
                text = data.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise SchemaError(
                    [self._bad(data[: exc.start].count(b"\n") + 1, "a row that is not UTF-8 text")]
                ) from None
            reader = csv.reader(io.StringIO(text))
            header = next(reader, None)
            if header != self.columns:
                raise SchemaError(
                    [
                        Issue(
                            "schema",
                            "",
                            "the table's columns are not this study's",
                            file=str(self.path),
                            line=1,
                            expected=",".join(self.columns),
                            found=",".join(header or []),
                            hint="write the study into an empty folder",
                        )
                    ]
                )
            self.rows = []
            for row in reader:
                if row:
                    self._check_row(reader.line_num, row)
                    self.rows.append(dict(zip(header, row)))
        else:
            self.path.write_text(_csv_line(self.columns))

    def _bad(self, line: int, found: str) -> Issue:
        return Issue(
            "schema",
            "",
            f"row at line {line} is not a row this study writes: {found}",
            file=str(self.path),
            line=line,
            expected=f"{len(self.columns)} values: " + ",".join(self.columns)[:200],
            found=found,
            hint="delete that line (its variant runs again on resume), or write the study into another folder",
        )

    def _check_row(self, line: int, row: list[str]) -> None:
        """A row read back on resume must be one this table wrote: its width, an id (a word), a
        known status and numbers in the numeric columns."""
        problem = None
        if len(row) != len(self.columns):
            problem = f"{len(row)} values"
        else:
            values = dict(zip(self.columns, row))
            if not re.fullmatch(r"[0-9A-Za-z_-]{1,64}", values.get("id", "")):
                problem = f"id {values.get('id', '')[:40]!r}"
            elif values.get("status") not in ROW_STATUSES:
                problem = f"status {values.get('status', '')[:40]!r}"
            else:
                for col in self.columns:
                    if col.endswith("]") or col == "wall_s":
                        v = values[col]
                        try:
                            if v:
                                float(v)
                        except ValueError:
                            problem = f"{col} = {v[:40]!r}, not a number"
                            break
        if problem:
            raise SchemaError([self._bad(line, problem)])

    def done(self) -> set[str]:
        return {row["id"] for row in self.rows}

    def append(self, row: dict[str, str]) -> None:
        with open(self.path, "a", newline="") as fh:
            fh.write(_csv_line([row.get(c, "") for c in self.columns]))
            fh.flush()
            os.fsync(fh.fileno())
        self.rows.append(row)


def _csv_line(values: list[str]) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(values)
    return buf.getvalue()


def _fmt(x: float) -> str:
    return repr(float(x)) if math.isfinite(x) else str(float(x))


def table_row(study: Study, variant: Variant, outcome: dict) -> dict[str, str]:
    """One CSV row from a variant and the outcome :func:`run_variant` returned."""
    row = {"id": variant.id, "variant": str(variant.index)}
    for p in study.parameters:
        v = variant.si[p.path]
        row[p.column] = _fmt(v) if p.numeric else str(v)
    for col, _ in study.figure_columns():
        row[col] = _fmt(outcome["figures"][col]) if col in outcome["figures"] else ""
    row.update(status=outcome["status"], failure=outcome["failure"], wall_s=f"{outcome['wall_s']:.3f}")
    return row


def _prepare_folder(study: Study, out: Path) -> ResultsTable:
    """Create ``out`` or check it holds this study; returns the opened results table."""
    out.mkdir(parents=True, exist_ok=True)
    meta_path = out / STUDY_JSON
    csv_path = out / RESULTS_CSV
    sha = study.sha256
    if meta_path.exists():
        try:
            meta = json.loads(meta_path.read_bytes().decode("utf-8"))
        except (ValueError, RecursionError) as exc:
            raise SchemaError(
                [Issue("schema", "", f"not a study record: {exc.__class__.__name__}: {exc}", file=str(meta_path))]
            ) from None
        if not isinstance(meta, dict):
            raise SchemaError(
                [Issue("schema", "", f"not a study record: a JSON {type(meta).__name__}", file=str(meta_path))]
            )
        if meta.get("study_sha256") != sha:
            old = meta.get("definition", {})
            new = study.definition()
            differ = [k for k in new if old.get(k) != new[k]] or ["definition"]
            raise SchemaError(
                [
                    Issue(
                        "schema",
                        "study_sha256",
                        f"{out} holds the results of another study ({meta.get('study_file')}): "
                        f"its {', '.join(differ)} differ from {study.file}'s",
                        file=str(meta_path),
                        expected=f"study_sha256 {sha[:16]}...",
                        found=f"study_sha256 {str(meta.get('study_sha256'))[:16]}...",
                        hint="write this study into another folder (--out), or delete that one",
                    )
                ]
            )
    elif csv_path.exists():
        raise SchemaError(
            [
                Issue(
                    "schema",
                    "",
                    f"{out} has a {RESULTS_CSV} but no {STUDY_JSON}: not written by `hisnet sweep`",
                    file=str(csv_path),
                    hint="write the study into another folder (--out)",
                )
            ]
        )
    else:
        from . import __version__

        record = {
            "study_file": study.file,
            "study_sha256": sha,
            "circuit": study.circuit_file,
            "variants": len(study.variants),
            "columns": study.columns(),
            "hisnet_version": __version__,
            "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "definition": study.definition(),
        }
        tmp = out / f".{STUDY_JSON}.tmp"
        tmp.write_text(json.dumps(record, indent=2))
        os.replace(tmp, meta_path)
    table = ResultsTable(csv_path, study.columns())
    table.open()
    return table


# -- execution -----------------------------------------------------------------------------------
@dataclass
class SweepReport:
    """What :func:`run_study` did."""

    total: int
    skipped: int  # already in results.csv
    ran: int  # finished now (success or failed)
    failed: int  # of all rows, now and before
    partial: int  # rows whose run succeeded but some figure could not be computed
    lost: list[str]  # variant ids that could not run (a worker died): no row, re-run to resume
    lost_reason: str
    interrupted: bool
    wall_s: float
    executor: str
    table: ResultsTable

    @property
    def complete(self) -> bool:
        return not self.lost and not self.interrupted and len(self.table.rows) >= self.total


def run_study(
    study: Study,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    on_start: Callable[[int, int], None] | None = None,
    on_finish: Callable[[Variant, dict], None] | None = None,
) -> SweepReport:
    """Run every variant of ``study`` not yet in ``out/results.csv``, appending rows as they
    finish. ``workers``: local processes (default ``os.cpu_count()``); ``scheduler``: the
    address of a Dask scheduler instead (raises :class:`SchedulerError` if it cannot be used).
    ``on_start(total, skipped)`` is called once the folder is read, ``on_finish(variant, row)``
    after each row is written (progress). A Ctrl-C stops the workers and returns with
    ``interrupted`` set."""
    client = _dask_client(scheduler) if scheduler else None
    try:
        table = _prepare_folder(study, Path(out))
        done = table.done()
        pending = [v for v in study.variants if v.id not in done]
        if on_start is not None:
            on_start(len(study.variants), len(study.variants) - len(pending))
        tasks = [
            Task(
                study.circuit_text,
                study.circuit_file,
                study.scenario,
                study.end_time,
                v.overrides(study.parameters),
                study.figures,
                v.index,
                v.id,
            )
            for v in pending
        ]
        by_id = {v.id: v for v in pending}
        if client is not None:
            executor = f"the Dask cluster at {scheduler}"
            outcomes = _run_dask(tasks, client)
        else:
            n = max(1, min(workers or os.cpu_count() or 1, len(tasks) or 1))
            executor = f"{n} local worker process{'es' if n > 1 else ''}"
            outcomes = _run_local(tasks, n)
        t0 = time.perf_counter()
        lost: list[str] = []
        lost_reason = ""
        ran = 0
        interrupted = False
        try:
            for task, outcome in outcomes:
                if isinstance(outcome, BaseException):
                    lost.append(task.id)
                    lost_reason = lost_reason or _one_line(f"{type(outcome).__name__}: {outcome}")
                    continue
                if outcome["status"] == "interrupted":
                    interrupted = True
                    continue
                row = table_row(study, by_id[task.id], outcome)
                table.append(row)
                ran += 1
                if on_finish is not None:
                    on_finish(by_id[task.id], row)
        except KeyboardInterrupt:
            interrupted = True
        finally:
            outcomes.close()  # stops the workers if the loop ended early
    finally:
        if client is not None:
            client.close()
    failed = sum(1 for row in table.rows if row["status"] == "failed")
    partial = sum(1 for row in table.rows if row["status"] == "partial")
    return SweepReport(
        len(study.variants),
        len(study.variants) - len(pending),
        ran,
        failed,
        partial,
        lost,
        lost_reason,
        interrupted,
        time.perf_counter() - t0,
        executor,
        table,
    )


def _run_local(tasks: list[Task], workers: int) -> Iterator[tuple[Task, dict | BaseException]]:
    """Run ``tasks`` on ``workers`` spawned processes; yields (task, outcome) as each finishes.
    On Ctrl-C (the workers ignore it) the worker processes are terminated."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    if not tasks:
        return
    pool = ProcessPoolExecutor(
        workers, mp_context=multiprocessing.get_context("spawn"), initializer=_ignore_sigint, initargs=(os.getpid(),)
    )
    try:
        futures = {pool.submit(run_variant, t): t for t in tasks}
        for fut in as_completed(futures):
            try:
                yield futures[fut], fut.result()
            except Exception as exc:  # the worker process died (BrokenProcessPool)
                yield futures[fut], exc
    except BaseException:
        for proc in list(getattr(pool, "_processes", {}).values()):  # our own workers, by handle
            proc.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _ignore_sigint(parent: int | None = None) -> None:
    """Workers leave Ctrl-C to the parent, which stops them, and die with their parent (process id
    ``parent``, given by the parent itself: a worker still importing when its parent is killed
    would otherwise take its new parent, init, for its own): a watcher thread ends the worker
    within a second of its parent id changing, so a SIGKILLed sweep leaves no worker running.
    (Linux's PR_SET_PDEATHSIG is not used: it follows the parent *thread* that started the worker.)"""
    import os
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent is None:
        parent = os.getppid()
    if os.getppid() != parent:
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="hisnet-parent-watch", daemon=True).start()


class SchedulerError(HisnetError):
    """The Dask scheduler cannot be used (dask.distributed missing, or the address unreachable)."""


def _dask_client(address: str):
    try:
        from distributed import Client
    except ImportError:
        raise SchedulerError("--scheduler needs dask.distributed: pip install 'hisnet[distributed]'") from None
    try:
        return Client(address, timeout=SCHEDULER_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as exc:
        raise SchedulerError(f"cannot reach the Dask scheduler at {address}: {exc}") from None


def _run_dask(tasks: list[Task], client) -> Iterator[tuple[Task, dict | BaseException]]:
    """Run ``tasks`` on a Dask cluster; yields (task, outcome) as each finishes."""
    from distributed import as_completed

    if not tasks:
        return
    futures = {}
    for t in tasks:
        fut = client.submit(run_variant, t, key=f"hisnet-variant-{t.id}", pure=False)
        futures[fut.key] = (fut, t)
    try:
        for fut in as_completed([f for f, _ in futures.values()]):
            task = futures[fut.key][1]
            try:
                yield task, fut.result()
            except Exception as exc:  # a worker died (KilledWorker) or the cluster went away
                yield task, exc
    except BaseException:
        client.cancel([f for f, _ in futures.values()])
        raise


# -- sensitivity ---------------------------------------------------------------------------------
@dataclass
class Sensitivity:
    """How the parameters move one figure (see the module docstring for the method).

    ``effects``: parameter path -> change of the figure (its SI unit) from the low to the high
    end of the parameter's swept range, by the linear least-squares fit; ``standardized``: the
    same as a standardized regression coefficient; ``r2``: the fit's coefficient of
    determination; ``n``: successful variants used."""

    figure: str
    unit: str
    effects: dict[str, float]
    standardized: dict[str, float]
    r2: float
    n: int

    def ranked(self) -> list[tuple[str, float]]:
        """(parameter, effect), largest ``|effect|`` first."""
        return sorted(self.effects.items(), key=lambda kv: -abs(kv[1]))


def read_table(study: Study, rows: list[dict[str, str]]):
    """Parameter values and figure values of the successful rows, as float arrays by column."""
    import numpy as np

    ok = [row for row in rows if row["status"] in ("success", "partial")]
    params = {p.path: np.array([_num(row[p.column]) for row in ok]) for p in study.parameters if p.numeric}
    figs = {c: np.array([_num(row[c]) for row in ok]) for c, is_value in study.figure_columns() if is_value}
    return params, figs


def _num(s: str) -> float:
    return float(s) if s != "" else float("nan")


def sensitivity(params: dict[str, Any], figures: dict[str, Any]) -> list[Sensitivity]:
    """Rank the parameters by their effect on each figure.

    ``params``: path -> values (SI) over the successful variants; ``figures``: column -> values.
    For each figure, fits ``y = b0 + sum_j b_j z_j`` by least squares, with ``z_j`` parameter
    j scaled to 0..1 over its observed span, so ``b_j`` is the change in the figure across the
    parameter's range, others held. Parameters that take one value are left out. Needs more
    successful variants than parameters; otherwise returns an empty list.

    >>> import numpy as np
    >>> x1, x2 = np.array([0.0, 1, 0, 1]), np.array([0.0, 0, 2, 2])
    >>> s = sensitivity({"a": x1, "b": x2}, {"y [m]": 3 * x1 - 0.5 * x2})[0]
    >>> [(k, round(v, 9)) for k, v in s.ranked()], round(s.r2, 9)
    ([('a', 3.0), ('b', -1.0)], 1.0)
    """
    import numpy as np

    out = []
    for col, y in figures.items():
        keep = np.isfinite(y)
        names, Z = [], []
        for name, x in params.items():
            xk = x[keep]
            span = float(np.ptp(xk)) if len(xk) else 0.0
            if span > 0:
                names.append(name)
                Z.append((xk - xk.min()) / span)
        yk = y[keep]
        if not names or len(yk) <= len(names):
            continue
        A = np.column_stack([np.ones(len(yk))] + Z)
        coef, *_ = np.linalg.lstsq(A, yk, rcond=None)
        resid = yk - A @ coef
        ss_tot = float(np.sum((yk - yk.mean()) ** 2))
        r2 = 1.0 - float(resid @ resid) / ss_tot if ss_tot > 0 else 1.0
        sy = float(np.std(yk))
        effects = {n: float(b) for n, b in zip(names, coef[1:])}
        std = {n: float(b) * float(np.std(z)) / sy if sy > 0 else 0.0 for n, b, z in zip(names, coef[1:], Z)}
        name, _, unit = col.rpartition(" [")
        out.append(Sensitivity(name, unit.rstrip("]"), effects, std, r2, len(yk)))
    return out


#: engineering units for display (SI unit -> shown unit)
_DISPLAY = {
    "N*m/rad": "kN*m/rad",
    "Pa": "MPa",
    "m": "mm",
    "m^3": "ml",
    "m^2": "mm^2",
    "m^3/s": "l/min",
    "N/m": "kN/m",
    "N*m": "kN*m",
    "N": "kN",
}


def display(unit: str) -> tuple[str, float]:
    """(shown unit, factor from SI) for a column's SI unit."""
    shown = _DISPLAY.get(unit)
    if shown is None:
        return unit, 1.0
    from .results import unit_factor

    return shown, unit_factor(unit, shown)


def format_sensitivity(results: list[Sensitivity], parameters: list[Parameter]) -> str:
    """The ranking as a text table, in engineering units."""
    also = {p.path: len(p.also) for p in parameters}
    lines = []
    for s in results:
        shown, f = display(s.unit)
        lines.append(f"  {s.figure} [{shown}]  (linear fit R^2 {s.r2:.3f}, {s.n} variants)")
        width = max(len(_label(n, also)) for n in s.effects)
        for name, effect in s.ranked():
            lines.append(
                f"    {_label(name, also):<{width}}  {effect * f:+11.4g} {shown:<6}"
                f"  standardized {s.standardized[name]:+.3f}"
            )
    return "\n".join(lines)


def _label(path: str, also: dict[str, int]) -> str:
    return f"{path} (+{also[path]} more)" if also.get(path) else path


# -- figures -------------------------------------------------------------------------------------
def plot_sensitivity(study: Study, rows: list[dict[str, str]]):
    """A Figure: each figure value (rows of panels) against each numeric parameter (columns),
    one point per successful variant, in engineering units."""
    from matplotlib.figure import Figure

    params, figs = read_table(study, rows)
    pars = [p for p in study.parameters if p.numeric]
    if not pars or not figs:
        raise ValueError("nothing to plot: no numeric parameter or no figure")
    nr, nc = len(figs), len(pars)
    fig = Figure(figsize=(2.6 * nc + 0.8, 2.1 * nr + 0.8), layout="constrained")
    axes = fig.subplots(nr, nc, squeeze=False, sharex="col", sharey="row")
    for i, (col, y) in enumerate(figs.items()):
        name, _, unit = col.rpartition(" [")
        yshown, yf = display(unit.rstrip("]"))
        for j, p in enumerate(pars):
            ax = axes[i, j]
            xshown, xf = display(p.unit)
            ax.plot(params[p.path] * xf, y * yf, "o", ms=3.5, color="C0", alpha=0.8)
            ax.grid(True, alpha=0.3)
            if i == nr - 1:
                ax.set_xlabel(f"{p.path}\n[{xshown}]", fontsize="small")
            if j == 0:
                ax.set_ylabel(f"{name}\n[{yshown}]", fontsize="small")
            ax.tick_params(labelsize="x-small")
    n = len(next(iter(figs.values())))
    fig.suptitle(f"{study.circuit_name} / {study.scenario}: {n} successful variants")
    return fig


def plot_tornado(results: list[Sensitivity], parameters: list[Parameter], title: str = ""):
    """A Figure: per figure, the parameters' effects as horizontal bars, largest at the top
    (blue: the figure rises with the parameter, red: it falls)."""
    from matplotlib.figure import Figure

    if not results:
        raise ValueError("nothing to plot: no sensitivity")
    also = {p.path: len(p.also) for p in parameters}
    n_par = max(len(s.effects) for s in results)
    fig = Figure(figsize=(8.5, (0.32 * n_par + 0.9) * len(results) + 0.5), layout="constrained")
    axes = fig.subplots(len(results), 1, squeeze=False)[:, 0]
    for ax, s in zip(axes, results):
        shown, f = display(s.unit)
        ranked = s.ranked()[::-1]
        vals = [e * f for _, e in ranked]
        ax.barh(range(len(ranked)), vals, color=["C0" if v >= 0 else "C3" for v in vals])
        ax.set_yticks(range(len(ranked)), [_label(n, also) for n, _ in ranked], fontsize="small")
        ax.axvline(0.0, color="black", lw=0.8)
        ax.set_xlabel(f"change of {s.figure} across the parameter's range [{shown}]", fontsize="small")
        ax.set_title(f"{s.figure}  (linear fit R^2 {s.r2:.2f})", loc="left", fontsize="medium")
        ax.grid(True, axis="x", alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig


def write_sensitivity(study: Study, rows: list[dict[str, str]], out: Path) -> tuple[list[Sensitivity], list[Path]]:
    """Compute the ranking and write ``sensitivity.png`` and ``tornado.png`` into ``out``."""
    params, figs = read_table(study, rows)
    results = sensitivity(params, figs)
    written = []
    if figs and params and len(next(iter(figs.values()))) > 0:
        p = out / "sensitivity.png"
        plot_sensitivity(study, rows).savefig(p, dpi=110)
        written.append(p)
    if results:
        p = out / "tornado.png"
        plot_tornado(results, study.parameters, f"{study.circuit_name} / {study.scenario}").savefig(p, dpi=110)
        written.append(p)
    return results, written


# -- command line --------------------------------------------------------------------------------
class SweepProgress:
    """Progress over variants on ``stream``: on a terminal one line redrawn in place, otherwise
    one line per finished variant; with the estimated time left (from the rate so far)."""

    def __init__(self, total: int, skipped: int, stream, clock=time.monotonic):
        self.total, self.skipped = total, skipped
        self.stream = stream
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.clock = clock
        self.start = clock()
        self.ran = 0
        self.failed = 0

    def __call__(self, variant: Variant, row: dict[str, str]) -> None:
        self.ran += 1
        self.failed += row["status"] == "failed"
        wall = self.clock() - self.start
        left = self.total - self.skipped - self.ran
        eta = wall / self.ran * left
        done = self.skipped + self.ran
        text = (
            f"{done}/{self.total} variants ({self.failed} failed), elapsed {_hms(wall)}, "
            f"eta {_hms(eta) if left else '0s'}"
        )
        if self.tty:
            bar = "#" * int(round(24 * done / self.total))
            print(f"\r  [{bar:<24}] {text}   ", end="", file=self.stream, flush=True)
        else:
            status = {"failed": "FAILED", "partial": "succeeded, some figures missing,"}.get(
                row["status"], row["status"]
            )
            print(
                f"  variant {variant.index} ({variant.id}) {status} in {float(row['wall_s']):.1f} s; {text}",
                file=self.stream,
                flush=True,
            )

    def close(self) -> None:
        if self.tty and self.ran:
            print(file=self.stream)


def _hms(s: float) -> str:
    s = int(round(s))
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s // 3600}h{s % 3600 // 60:02d}m"


def add_parser(sub) -> None:
    """Add the ``sweep`` subcommand to the ``hisnet`` parser's subparsers ``sub``."""
    s = sub.add_parser(
        "sweep",
        help="run a parameter study: every variant of a study file, in parallel, into one CSV table",
        description="Run every variant of a study file (see hisnet/sweep.py for the format) and write "
        "DIR/results.csv, DIR/sensitivity.png and DIR/tornado.png. Re-running into the same DIR resumes.",
    )
    s.add_argument("study", help="study YAML file")
    s.add_argument("--out", "-o", required=True, metavar="DIR", help="folder for results.csv and the figures")
    s.add_argument("--workers", "-j", type=int, metavar="N", help="local worker processes (default: all cores)")
    s.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask cluster instead")
    s.add_argument("--quiet", "-q", action="store_true", help="print nothing but warnings and errors")
    s.set_defaults(func=cmd_sweep)


def cmd_sweep(args) -> int:
    """``hisnet sweep``: see the module docstring for the exit codes."""
    from .errors import EXIT_INPUT, EXIT_INTERRUPT, EXIT_OK, EXIT_SOLVER, InputError

    if args.workers is not None and not 1 <= args.workers <= max(64, 4 * (os.cpu_count() or 1)):
        raise InputError(f"--workers must be from 1 to {max(64, 4 * (os.cpu_count() or 1))}")
    from .errors import OutputError
    from .results import check_writable

    try:
        check_writable(args.out, folder=True)
    except OutputError as exc:
        raise InputError(str(exc)) from None
    if args.workers is not None and args.scheduler:
        raise InputError("--workers is for local runs: a Dask cluster has its own workers")
    study = load_study(args.study)
    for w in study.warnings:
        print(f"warning: {w}", file=sys.stderr)
    out = Path(args.out)
    progress: SweepProgress | None = None

    def on_start(total: int, skipped: int) -> None:
        nonlocal progress
        if args.quiet:
            return
        before = f", {skipped} already in {out / RESULTS_CSV}" if skipped else ""
        print(
            f"{study.circuit_name} / {study.scenario}: {total} variants ({study.design.replace('_', ' ')}) "
            f"of {len(study.parameters)} parameters{before}",
            file=sys.stderr,
        )
        progress = SweepProgress(total, skipped, sys.stderr)

    try:
        report = run_study(
            study, out, args.workers, args.scheduler, on_start, lambda v, row: progress and progress(v, row)
        )
    except SchedulerError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    finally:
        if progress is not None:
            progress.close()
    results, written = write_sensitivity(study, report.table.rows, out)
    if not args.quiet:
        print(
            f"{study.circuit_name} / {study.scenario}: {report.ran} variants run in {report.wall_s:.1f} s on "
            f"{report.executor}, {report.skipped} done before; {report.failed} of {len(report.table.rows)} failed"
        )
        print(f"  wrote {', '.join(str(p) for p in [report.table.path, *written])}")
        if results:
            print("sensitivity: change of each figure across each parameter's range (linear least-squares fit)")
            print(format_sensitivity(results, study.parameters))
    if report.failed:
        print(
            f"warning: {report.failed} of {len(report.table.rows)} variants failed: see the failure column of "
            f"{report.table.path}",
            file=sys.stderr,
        )
    if report.partial:
        print(
            f"warning: {report.partial} variants ran but some of their figures could not be computed: see the "
            f"failure column of {report.table.path}",
            file=sys.stderr,
        )
    if report.interrupted:
        print(
            f"interrupted: {len(report.table.rows)} rows are in {report.table.path}; re-run to resume", file=sys.stderr
        )
        return EXIT_INTERRUPT
    if report.lost:
        print(
            f"error: {len(report.lost)} variants could not run ({report.lost_reason}); re-run to resume them",
            file=sys.stderr,
        )
        return EXIT_SOLVER
    if report.table.rows and report.failed == len(report.table.rows):
        print("error: no variant succeeded", file=sys.stderr)
        return EXIT_SOLVER
    return EXIT_OK


__all__ = [
    "FIGURE_KINDS",
    "FigureSpec",
    "Parameter",
    "Sensitivity",
    "SchedulerError",
    "Study",
    "SweepReport",
    "Variant",
    "add_parser",
    "compute_figures",
    "format_sensitivity",
    "load_study",
    "make_variants",
    "plot_sensitivity",
    "plot_tornado",
    "run_study",
    "run_variant",
    "sensitivity",
    "write_sensitivity",
]
