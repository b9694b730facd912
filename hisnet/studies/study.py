"""The study file: its keys, parameters, design and figures, checked against the circuit before any run;
the variants it makes (:mod:`hisnet.studies`)."""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hisnet.errors import CircuitError, Issue, SchemaError, UnitError
from hisnet.input import units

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
    "handling": "`roll_gradient`: the static roll gradient under lateral acceleration (hisnet.analysis.handling)",
}
FIT_KEYS = ("mode", "window", "relative_to_axle")
STATIC_KEYS = ("mode", "tyres")
RESULTS_CSV, STUDY_JSON = "results.csv", "study.json"
#: the status column's values
ROW_STATUSES = ("success", "failed", "partial", "interrupted")
#: a study of more variants is refused before any is built (at a second a run, 1e5 runs take a day)
MAX_VARIANTS = 100_000
_NUMBER = re.compile(r"^\s*[-+]?(\d|\.\d)")
_ANGLE_UNITS = {"radian", "degree", "arcminute", "arcsecond", "turn", "revolution"}


# -- the study -----------------------------------------------------------------------------------
@dataclass
class Parameter:
    """One swept parameter: a YAML path (and ``also`` paths set to the same value).

    Either ``values`` (a list, as written) or a range ``low``..``high`` (SI) with ``steps``.
    ``dimension`` is a key of :data:`hisnet.input.units.DIMENSIONS`, or None for names (``Radau``)."""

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
            from hisnet.analysis import MODE_UNITS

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
        from hisnet.results import unit_of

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
    from hisnet.input.loader import _Reader, read_source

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
    from hisnet.input.loader import loads, read_source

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
    from hisnet.input.loader import _KeyMark, loads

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
    from hisnet.input.loader import override_keys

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
    from hisnet.analysis import MODES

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
    from hisnet.analysis import AnalysisError, mode_inertia
    from hisnet.assembly.system import assemble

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
        if spec.kind == "handling":  # hisnet.analysis.handling: a figure of the car, needing its roll axis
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

    from hisnet.analysis import fit_transient

    window = inspect.signature(fit_transient).parameters["window"].default
    return (0.0, None) if window is None else (window[0] or 0.0, window[1])


def channel_names(circuit, scenario: str) -> list[str]:
    """The channel names a run of ``scenario`` on ``circuit`` has."""
    import numpy as np

    from hisnet.assembly.system import assemble
    from hisnet.results import derive_channels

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
