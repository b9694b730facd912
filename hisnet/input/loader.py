"""Circuit files: YAML -> a validated :class:`Circuit` of SI values that remember their source.

Every problem in a file is collected and reported together as one :class:`~hisnet.errors.CircuitError`
whose ``issues`` give file, line, column, YAML path, what was expected and what was found.
Unknown keys are errors, with a "did you mean" hint.
"""

from __future__ import annotations

import copy
import difflib
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from hisnet.errors import Issue, PhysicalError, SchemaError, UnitError
from hisnet.input import plausibility, units
from hisnet.input import scenarios as sc
from hisnet.input.params import Group, Param, positive
from hisnet.input.yamlio import (
    MAX_DEPTH,
    DuplicateKey,
    InputFileError,
    MarkedList,
    MarkedMap,
    deep_flow,
    describe,
    nesting_problem,
    read_text_file,
    read_yaml,
    surrogate_problem,
)
from hisnet.physics import fluid as fluid_mod
from hisnet.physics import vehicle as veh
from hisnet.physics.components import EDGE_TYPES, NODE_TYPES
from hisnet.physics.components.base import Element

#: fewer output samples than this in a scenario is warned of
MIN_SAMPLES = 10
INITIAL_PARAMS = (positive("pressure", "pressure", "static system pressure (absolute)", example="2.0 MPa"),)
SOLVER_PARAMS = (
    Param(
        "method",
        "choice",
        "integrator: `CVODE` (SUNDIALS BDF, order at most `max_order`), or scipy's `Radau`, `BDF`, `LSODA`",
        default="CVODE",
        choices=("CVODE", "Radau", "BDF", "LSODA"),
    ),
    Param("rtol", "dimensionless", "relative tolerance", default=1e-4, low=1e-12, high=0.1),
    Param(
        "atol_scale",
        "dimensionless",
        "absolute tolerance as a fraction of each state's typical size",
        default=1e-4,
        low=1e-14,
        high=1.0,
    ),
    Param("max_step", "time", "largest step the integrator may take", default=float("inf"), low=0.0, low_open=True),
    Param(
        "max_order",
        "int",
        "highest BDF order of `CVODE` (2: A-stable, not held back by lightly damped line modes)",
        default=2,
        low=1,
        high=5,
    ),
    Param(
        "steps_per_cycle",
        "dimensionless",
        "CVODE's fewest steps per period of the vehicle's fastest mechanical mode (0: no such bound); "
        "BDF2's phase error grows as (omega*h)^2",
        default=80.0,
        low=0.0,
    ),
    Param(
        "backend",
        "choice",
        "right-hand side: `numba` (compiled), `numpy`, or `auto` (numba where installed)",
        default="auto",
        choices=("auto", "numba", "numpy"),
    ),
    Param(
        "linear_solver",
        "choice",
        "CVODE's linear solver: `auto` (a sparse LU in a fill-reducing order where CVODE is driven from C, "
        "else `band`), `band` (states reordered to a narrow band) or `dense`",
        default="auto",
        choices=("auto", "band", "dense"),
    ),
    Param(
        "callbacks",
        "choice",
        "how CVODE calls the compiled right-hand side: `auto` (from C, no Python in a step, where a "
        "segment's loads and flows are constant, its road flat or ISO 8608 at a constant speed, and the "
        "linear solver `auto` or `band`) or `python` (scikit-sundae's callbacks)",
        default="auto",
        choices=("auto", "python"),
    ),
    Param(
        "trace_steps",
        "bool",
        "record which state limited each of CVODE's steps (where CVODE is driven from C; the run is the "
        "same, slower): the run's summary and `solver.step_limits` list them",
        default=False,
    ),
)
TOP_KEYS = {
    "name": "circuit name",
    "description": "free text",
    "fluid": "hydraulic fluid properties",
    "vehicle": "body and corners",
    "cylinders": "double-acting cylinders, one per strut",
    "nodes": "chambers, junctions, accumulators, reservoirs, flow sources",
    "edges": "pipes, orifices, damper valves",
    "initial": "static state",
    "scenarios": "named inputs",
    "solver": "integrator settings",
    "templates": "free-form YAML anchors to reuse (ignored by the loader)",
}


@dataclass
class Circuit:
    """A loaded circuit: SI values, with the source location of every element."""

    file: str | None
    name: str
    description: str
    fluid: fluid_mod.Fluid
    body: dict[str, Any]
    corners: dict[str, Element]
    cylinders: dict[str, Element]
    nodes: dict[str, Element]
    edges: dict[str, Element]
    initial_pressure: float
    scenarios: dict[str, sc.Scenario]
    solver: dict[str, Any]
    raw: Any = field(repr=False, default=None)
    source_lines: list[str] = field(repr=False, default_factory=list)
    #: legal but probably unintended values (:class:`~hisnet.errors.Issue` with severity "warning")
    warnings: list[Issue] = field(default_factory=list)

    def scenario(self, name: str) -> sc.Scenario:
        if name not in self.scenarios:
            hint = difflib.get_close_matches(name, list(self.scenarios), n=1)
            known = ", ".join(self.scenarios) or "none"
            raise SchemaError(
                [
                    Issue(
                        "schema",
                        f"scenarios.{name}",
                        f"no scenario named '{name}' (known: {known})",
                        file=self.file,
                        expected="a scenario under `scenarios`",
                        found=repr(name),
                        hint=f"did you mean '{hint[0]}'?" if hint else f"choose one of: {known}",
                    )
                ]
            )
        return self.scenarios[name]


class _KeyMark:
    """Where a key itself is written (MarkedMap.where prefers the value's position)."""

    def __init__(self, m):
        self.m = m

    def where(self, key=None):
        return self.m.key_marks.get(key, self.m.mark)


class _Reader:
    """Walks the marked YAML tree, converts values and collects issues."""

    def __init__(self, file: str | None, text: str):
        self.file = file
        self.text = text
        self.lines = text.splitlines()
        self.issues: list[Issue] = []
        #: warnings found while reading (legal but probably unintended values)
        self.warnings: list[Issue] = []

    def parse(self):
        """The YAML tree of the text; a duplicate key or invalid YAML raises SchemaError with its
        line, column and source line."""
        if deep_flow(self.text) is not None:
            self._too_deep()
            raise SchemaError(self.issues)
        try:
            return read_yaml(self.text)
        except RecursionError:
            self._too_deep()
            raise SchemaError(self.issues) from None
        except DuplicateKey as exc:
            line, col = exc.second
            self.issues.append(
                Issue(
                    "schema",
                    str(exc.key),
                    f"duplicate key {exc.key!r} (first at line {exc.first[0]})",
                    file=self.file,
                    line=line,
                    column=col,
                    source_line=self.lines[line - 1] if line <= len(self.lines) else None,
                    expected="each key once in its mapping",
                    found=f"{exc.key!r} a second time",
                    hint="each name may appear once in a mapping: rename or remove one of them",
                )
            )
            raise SchemaError(self.issues) from None
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            line = mark.line + 1 if mark else None
            col = mark.column + 1 if mark else None
            self.issues.append(
                Issue(
                    "schema",
                    "",
                    f"not valid YAML: {getattr(exc, 'problem', None) or exc}" + _yaml_context(exc),
                    file=self.file,
                    line=line or 1,
                    column=col or 1,
                    source_line=self.lines[(line or 1) - 1] if (line or 1) <= len(self.lines) else None,
                    expected="valid YAML (safe tags only)",
                    found=str(getattr(exc, "problem", None) or exc).splitlines()[0],
                    hint="check the indentation and quoting near this line; tags such as !!python/... are refused",
                )
            )
            raise SchemaError(self.issues) from None

    def _too_deep(self) -> None:
        depth, line, col = deep_flow(self.text) or nesting_problem(self.text) or (MAX_DEPTH + 1, 1, 1)
        self.issues.append(
            Issue(
                "schema",
                "",
                f"lists and mappings nested more than {MAX_DEPTH} deep",
                file=self.file,
                line=line,
                column=col,
                source_line=self.lines[line - 1][:200] if line <= len(self.lines) else None,
                expected=f"at most {MAX_DEPTH} levels of nesting (a circuit needs about 5)",
                found=f"level {depth} here",
                hint="close the brackets you opened, or remove the nesting",
            )
        )

    def file_problem(self, exc: InputFileError, what: str = "circuit") -> SchemaError:
        """A located error for a file that could not be read as text."""
        return SchemaError(
            [
                Issue(
                    "schema",
                    "",
                    f"cannot read {what} file: {exc}",
                    file=self.file,
                    line=exc.line,
                    column=exc.column,
                    expected="a regular UTF-8 text file",
                    found=str(exc),
                    hint=exc.hint or "check the path",
                )
            ]
        )

    def refuse_surrogates(self, tree) -> None:
        """A text holding a lone surrogate (written ``"\\ud800"``) can be neither printed nor saved."""
        found = surrogate_problem(tree)
        if found is None:
            return
        path, mark = found
        line, col = mark or (None, None)
        self.issues.append(
            Issue(
                "schema",
                path,
                "text holds a lone surrogate escape (such as \\ud800), which no file or terminal can encode",
                file=self.file,
                line=line,
                column=col,
                source_line=self.lines[line - 1] if line and line <= len(self.lines) else None,
                expected="text of real characters",
                found="a \\uD800-\\uDFFF escape",
                hint="remove the escape or write the character itself",
            )
        )
        raise SchemaError(self.issues)

    def issue(self, kind, path, message, container=None, key=None, **kw):
        line = col = None
        if container is not None and hasattr(container, "where"):
            line, col = container.where(key)
        src = self.lines[line - 1] if line and line <= len(self.lines) else None
        self.issues.append(Issue(kind, path, message, file=self.file, line=line, column=col, source_line=src, **kw))

    def located(self, el: Element, key: str, severity: str, message: str, **kw) -> Issue:
        """A physics issue at key ``key`` of element ``el``."""
        line, col = el.where(key)
        src = self.lines[line - 1] if line and line <= len(self.lines) else None
        return Issue(
            "physics",
            f"{el.path}.{key}",
            message,
            file=self.file,
            line=line,
            column=col,
            source_line=src,
            severity=severity,
            **kw,
        )

    def plausibility(self, el: Element, key: str, severity: str, message: str, **kw) -> Issue:
        """A plausibility warning at key ``key`` of element ``el``."""
        issue = self.located(el, key, severity, message, **kw)
        issue.kind = "plausibility"
        return issue

    def is_mapping(self, value, path, parent, key, hint, what="", expected="a mapping") -> bool:
        """Whether ``value`` (``parent[key]``, at YAML path ``path``) is a mapping; if not, a located
        schema issue (``expected a mapping<what>, got ...``, with ``hint``) is recorded."""
        if isinstance(value, dict):
            return True
        self.issue(
            "schema",
            path,
            f"expected a mapping{what}, got {describe(value)}",
            parent,
            key,
            expected=expected,
            found=describe(value),
            hint=hint,
        )
        return False

    def mapping(self, parent, key, path, required=True):
        value = parent.get(key) if isinstance(parent, dict) else None
        if value is None:
            if required:
                self.issue(
                    "schema",
                    path,
                    "missing section" if key not in (parent or {}) else "empty section",
                    parent,
                    key if key in (parent or {}) else None,
                    expected="a mapping",
                    found="nothing",
                    hint=f"add the `{key}:` section with its keys indented below it (see docs/circuit-format.md)",
                )
            return None
        if not self.is_mapping(value, path, parent, key, f"write `{key}:` followed by indented `name: value` lines"):
            return None
        return value

    def unknown_keys(self, m: MarkedMap, path: str, allowed):
        allowed = list(allowed)
        for key in m:
            if key not in allowed:
                close = difflib.get_close_matches(str(key), [str(a) for a in allowed], n=1)
                hint = f"did you mean '{close[0]}'?" if close else f"allowed keys: {', '.join(map(str, allowed))}"
                self.issue(
                    "schema",
                    f"{path}.{key}" if path else str(key),
                    "unknown key",
                    _KeyMark(m),
                    key,
                    expected="one of the documented keys",
                    found=str(key),
                    hint=hint,
                )

    def value(self, m: MarkedMap, key: str, path: str, p: Param, context: dict | None = None):
        raw = m[key]
        full = f"{path}.{key}"
        dim = p.dimension
        if dim == "load":  # force or moment, by the load's kind
            kind = (context or {}).get("kind")
            dim = sc.LOAD_KINDS.get(kind if isinstance(kind, str) else "", ("force",))[0]
        if dim != "choice" and isinstance(raw, str) and raw in p.choices:
            # a named value of an integer or quantity key, e.g. `segments: auto`, `wall_modulus: rigid`
            out = raw
        elif dim in units.DIMENSIONS:
            try:
                out = units.to_si(raw, dim)
            except units.QuantityError as exc:
                named = "".join(f" or `{c}`" for c in p.choices)
                close = difflib.get_close_matches(raw, p.choices, n=1) if isinstance(raw, str) else []
                if close:
                    hint = f"did you mean '{close[0]}'?"
                elif dim == "dimensionless":
                    hint = f"write a plain number{named}"
                else:
                    hint = f'write e.g. "{_example(p, dim)}"{named}'
                self.issue(
                    "unit",
                    full,
                    str(exc),
                    m,
                    key,
                    expected=units.describe_dimension(dim) + named,
                    found=describe(raw),
                    hint=hint,
                )
                return None
        elif dim == "int":
            if isinstance(raw, bool) or not isinstance(raw, int):
                named = "".join(f" or `{c}`" for c in p.choices)
                self.issue(
                    "schema",
                    full,
                    f"expected an integer, got {describe(raw)}",
                    m,
                    key,
                    expected="an integer",
                    found=describe(raw),
                    hint=f"write a whole number without a unit{named}, e.g. `{p.name}: {_int_example(p)}`",
                )
                return None
            out = raw
        elif dim == "bool":
            if not isinstance(raw, bool):
                self.issue(
                    "schema",
                    full,
                    f"expected true or false, got {describe(raw)}",
                    m,
                    key,
                    expected="true or false",
                    found=describe(raw),
                    hint=f"write `{p.name}: true` or `{p.name}: false`",
                )
                return None
            out = raw
        elif dim == "choice":
            if raw not in p.choices:
                close = difflib.get_close_matches(str(raw), p.choices, n=1)
                self.issue(
                    "schema",
                    full,
                    f"expected one of {', '.join(p.choices)}, got {raw!r}",
                    m,
                    key,
                    expected=" | ".join(p.choices),
                    found=describe(raw),
                    hint=f"did you mean '{close[0]}'?" if close else f"write one of: {', '.join(p.choices)}",
                )
                return None
            out = raw
        else:  # str, node
            if not isinstance(raw, str):
                what = "a node name (a key under `nodes`)" if dim == "node" else "a name"
                self.issue(
                    "schema",
                    full,
                    f"expected {what}, got {describe(raw)}",
                    m,
                    key,
                    expected=what,
                    found=describe(raw),
                    hint=f"write the name as text, e.g. `{p.name}: left`",
                )
                return None
            out = raw
        if isinstance(out, (int, float)) and not isinstance(out, bool):
            bad = None
            if p.low is not None and (out < p.low or (p.low_open and out == p.low)):
                bad = f"must be {'>' if p.low_open else '>='} {p.low:g}"
            if p.high is not None and out > p.high:
                bad = f"must be <= {p.high:g}"
            if bad:
                self.issue(
                    "value",
                    full,
                    f"{raw!r} out of range: {bad} (SI)",
                    m,
                    key,
                    expected=f"a value that {bad} (SI units)",
                    found=describe(raw),
                    hint=f'{p.doc} {bad}: write e.g. "{_example(p, dim)}"',
                )
                return None
        return out

    def params(self, m: MarkedMap, path: str, params, extra=(), context=None) -> tuple[dict, dict]:
        """Read the declared ``params`` of mapping ``m``; returns SI values and their marks."""
        values: dict[str, Any] = {}
        marks: dict[str, tuple] = {"": m.where()}
        names = [p.name for p in params]
        conditional: list[Param] = []
        self.unknown_keys(m, path, names + list(extra))
        ctx = dict(context or {})
        ctx.update({k: v for k, v in m.items() if k == "kind"})
        for p in params:
            if isinstance(p, Group):
                sub = m.get(p.name)
                if sub is None:
                    if not p.optional:
                        self.issue(
                            "schema",
                            f"{path}.{p.name}",
                            "missing section",
                            m,
                            expected="a mapping",
                            found="nothing",
                            hint=f"add `{p.name}:` ({p.doc})",
                        )
                    values[p.name] = None
                    continue
                if not self.is_mapping(
                    sub, f"{path}.{p.name}", m, p.name, f"write `{p.name}:` followed by its keys, indented ({p.doc})"
                ):
                    values[p.name] = None
                    continue
                values[p.name], sub_marks = self.params(sub, f"{path}.{p.name}", p.params)
                marks[p.name] = m.where(p.name)
                marks.update({f"{p.name}.{k}": v for k, v in sub_marks.items() if k})
                continue
            if p.name in m:
                values[p.name] = self.value(m, p.name, path, p, ctx)
                marks[p.name] = m.where(p.name)
            elif p.required_unless is not None:
                conditional.append(p)
            elif p.required:
                self.issue(
                    "schema",
                    f"{path}.{p.name}",
                    "missing required key",
                    m,
                    expected=f"`{p.name}: {_example(p, p.dimension)}`",
                    found="no such key",
                    hint=f"add `{p.name}: {_example(p, p.dimension)}` ({p.doc})",
                )
            else:
                values[p.name] = p.default
        for p in conditional:  # required unless another key has a given value: read that key first
            other, named = p.required_unless
            values[p.name] = p.default
            if values.get(other) is None or values[other] == named:
                continue  # not needed, or the other key is missing or wrong and reported already
            self.issue(
                "schema",
                f"{path}.{p.name}",
                f"missing required key (needed unless `{other}: {named}`)",
                m,
                expected=f"`{p.name}: {_example(p, p.dimension)}`",
                found="no such key",
                hint=f"add `{p.name}: {_example(p, p.dimension)}`, or write `{other}: {named}`",
            )
        return values, marks

    def elements(self, section: MarkedMap | None, path: str, types: dict | None, params=None):
        """Read a name -> element mapping; ``types`` maps a ``type`` key to its family."""
        out: dict[str, Element] = {}
        if section is None:
            return out
        for name, m in section.items():
            epath = f"{path}.{name}"
            if not self.is_mapping(
                m,
                epath,
                section,
                name,
                f"write `{name}: {{type: ..., ...}}` or its keys indented below `{name}:`",
                expected="a mapping of the element's keys",
            ):
                continue
            if types is not None:
                tname = m.get("type")
                if not isinstance(tname, str) or tname not in types:
                    close = difflib.get_close_matches(str(tname), list(types), n=1)
                    self.issue(
                        "schema",
                        f"{epath}.type",
                        "missing type" if tname is None else f"unknown type {tname!r}",
                        m,
                        "type" if "type" in m else None,
                        expected=" | ".join(types),
                        found=describe(tname),
                        hint=f"did you mean '{close[0]}'?" if close else f"types: {', '.join(types)}",
                    )
                    continue
                values, marks = self.params(m, epath, types[tname].params, extra=("type",))
            else:
                tname = path
                values, marks = self.params(m, epath, params)
            out[str(name)] = Element(str(name), tname, values, epath, self.file, marks)
        return out

    def scenarios(self, section, path, has_pitch: bool, corners=(), node_types: dict | None = None, body=None):
        """Read ``scenarios``; ``corners`` are the vehicle's corner names, which road inputs name;
        ``node_types`` (node name -> type) the nodes a ``flows:`` entry may name (flow sources);
        ``body`` the vehicle's body values (a lateral acceleration loads it about its roll axis)."""
        out = {}
        if section is None:
            return out
        for name, m in section.items():
            spath = f"{path}.{name}"
            if not self.is_mapping(
                m, spath, section, name, f"write `{name}:` followed by `end_time: ...` and its inputs, indented"
            ):
                continue
            extra = ("loads", "flows", "road", "track", "body_points", "lateral_acceleration")
            values, marks = self.params(m, spath, sc.SCENARIO_PARAMS, extra=extra)
            loads = []
            raw_loads = m.get("loads") or []
            if not isinstance(raw_loads, list):
                self.issue(
                    "schema",
                    f"{spath}.loads",
                    f"expected a list of loads, got {describe(raw_loads)}",
                    m,
                    "loads",
                    expected="a list",
                    found=describe(raw_loads),
                    hint="write each load as a list item: `- {kind: roll_moment, value: 50 kN*m, duration: 0.01 s}`",
                )
                raw_loads = []
            for i, ld in enumerate(raw_loads):
                lpath = f"{spath}.loads[{i}]"
                if not self.is_mapping(
                    ld, lpath, raw_loads, i, "write the load as `{kind: ..., value: ..., start: ..., duration: ...}`"
                ):
                    continue
                load = sc.read_load(self, ld, lpath, has_pitch)  # its signal's keys, with located errors
                if load is not None:
                    loads.append(load)
            flows = {}
            raw_flows = m.get("flows") or {}
            if not self.is_mapping(
                raw_flows,
                f"{spath}.flows",
                m,
                "flows",
                "write `flows:` followed by `<node>: {flow: ..., stop: ...}` lines",
                what=" node -> flow history",
            ):
                raw_flows = {}
            for node, fm in raw_flows.items():
                fpath = f"{spath}.flows.{node}"
                source = node_types is None or node_types.get(node) == "flow_source"
                if not source:  # its keys are still checked below, so every mistake is reported at once
                    self._not_a_flow_source(raw_flows, node, fpath, node_types)
                if not self.is_mapping(fm, fpath, raw_flows, node, f"write `{node}: {{flow: -0.1 l/s, stop: 0.05 s}}`"):
                    continue
                fl = sc.read_flow(self, fm, fpath)
                if source and fl is not None:
                    flows[str(node)] = fl
            road = self.road(m, spath, corners)
            track = sc.read_track(self, m, spath, corners, values.get("end_time"))
            if track is not None:  # each corner's input on the road at a speed adds to its profiles
                for c, wheel in sc.track_wheels(track, corners).items():
                    road.setdefault(c, []).append(wheel)
            points = sc.read_body_points(self, m, spath)
            self._few_samples(m, spath, values)
            lateral = sc.read_lateral(self, m, spath, body, corners)  # a_y(t) and its load per unit a_y
            if _complete(values, sc.SCENARIO_PARAMS):
                out[str(name)] = sc.Scenario(
                    str(name),
                    values["end_time"],
                    values["output_interval"],
                    loads,
                    flows,
                    road,
                    track,
                    points,
                    start=values["start"],
                    start_mark=marks.get("start", marks[""]),
                )
                if lateral is not None:
                    out[str(name)].lateral, out[str(name)].lateral_gain = lateral
        return out

    def _not_a_flow_source(self, raw_flows, node, fpath: str, node_types: dict) -> None:
        """A ``flows:`` entry for a node that is missing or not a flow source would be dropped."""
        sources = [n for n, t in node_types.items() if t == "flow_source"]
        if node in node_types:
            message = f"node {node!r} is of type {node_types[node]}: only a flow_source takes a flow history"
        else:
            message = f"no node named {node!r}"
        close = difflib.get_close_matches(str(node), sources, n=1)
        self.issue(
            "value" if node in node_types else "schema",
            fpath,
            message,
            _KeyMark(raw_flows),
            node,
            expected="a node of type flow_source" + (f" ({', '.join(sources)})" if sources else ""),
            found=f"{node} ({node_types.get(node, 'not declared')})",
            hint=f"did you mean '{close[0]}'?"
            if close
            else "declare a node of `type: flow_source` joined to where the flow enters, and name it here",
        )

    def _few_samples(self, m, spath: str, values: dict) -> None:
        """Warn of an output interval that leaves fewer than 10 samples: peaks and events are read
        from the samples."""
        end, dt = values.get("end_time"), values.get("output_interval")
        if end is None or dt is None or dt * MIN_SAMPLES <= end:
            return
        line, col = m.where("output_interval" if "output_interval" in m else "end_time")
        self.warnings.append(
            Issue(
                "value",
                f"{spath}.output_interval",
                f"an output interval of {dt:g} s leaves {int(end / dt) + 1} sample(s) in {end:g} s: peaks and "
                "events are read from the samples",
                file=self.file,
                line=line,
                column=col,
                source_line=self.lines[line - 1] if line and line <= len(self.lines) else None,
                severity="warning",
                expected=f"at least {MIN_SAMPLES} samples (output_interval <= end_time/{MIN_SAMPLES})",
                found=f"output_interval {dt:g} s, end_time {end:g} s",
                hint=f"write e.g. `output_interval: {end / 1000:g} s`",
            )
        )

    def road(self, m, spath, corners) -> dict[str, list[sc.RoadProfile]]:
        """Read ``<scenario>.road``: corner -> one profile mapping, or a list of them (summed)."""
        out: dict[str, list[sc.RoadProfile]] = {}
        raw = m.get("road")
        if raw is None:
            return out
        rpath = f"{spath}.road"
        if not self.is_mapping(
            raw,
            rpath,
            m,
            "road",
            "write `road:` followed by `<corner>: {kind: bump, height: 2 cm, duration: 0.1 s}` lines",
            what=" corner -> road profile",
        ):
            return out
        for corner, rm in raw.items():
            cpath = f"{rpath}.{corner}"
            if corner not in corners:
                close = difflib.get_close_matches(str(corner), list(corners), n=1)
                self.issue(
                    "schema",
                    cpath,
                    f"no corner named {corner!r} (corners: {', '.join(corners) or 'none'})",
                    _KeyMark(raw),
                    corner,
                    expected="a corner under vehicle.corners",
                    found=str(corner),
                    hint=f"did you mean '{close[0]}'?" if close else f"corners: {', '.join(corners) or 'none'}",
                )
                continue
            items, where = (rm, rm) if isinstance(rm, list) else ([rm], None)
            profiles = []
            for i, pm in enumerate(items):
                ppath = f"{cpath}[{i}]" if where is not None else cpath
                if not isinstance(pm, dict):
                    self.issue(
                        "schema",
                        ppath,
                        f"expected a road profile mapping {{kind, height, start, duration}}, got {describe(pm)}",
                        where if where is not None else raw,
                        i if where is not None else corner,
                        expected="a mapping",
                        found=describe(pm),
                        hint="write `{kind: bump, height: 2 cm, start: 0.1 s, duration: 0.1 s}`",
                    )
                    continue
                pr = sc.read_road_profile(self, pm, ppath)
                if pr is not None:
                    profiles.append(pr)
            out[str(corner)] = profiles
        return out


def _check_initial_pressure(r: _Reader, im, initial: dict, fvals: dict) -> None:
    """A static pressure at or below the fluid's vapour pressure starts every node in a cavity."""
    p = initial.get("pressure")
    pv = fvals.get("vapour_pressure", fluid_mod.Fluid.vapour_pressure)
    if p is None or pv is None or p > pv:
        return
    r.issue(
        "value",
        "initial.pressure",
        f"a static pressure of {p:g} Pa (absolute) is at or below the fluid's vapour pressure of {pv:g} Pa: "
        "the oil would start as vapour",
        im,
        "pressure",
        expected=f"an absolute pressure above {pv:g} Pa (a HIS runs at 1 to 3 MPa)",
        found=f"{p:g} Pa",
        hint='write e.g. "2.0 MPa" (absolute, not gauge)',
    )


def _yaml_context(exc) -> str:
    """PyYAML's "while parsing ... started at" note, e.g. where an unclosed bracket opened."""
    context, mark = getattr(exc, "context", None), getattr(exc, "context_mark", None)
    if not context or mark is None:
        return ""
    return f" ({context}, which started at line {mark.line + 1}, column {mark.column + 1})"


def _example(p: Param, dimension: str) -> str:
    """A value to suggest for ``p`` in a hint: its declared example, else a typical one."""
    if p.example is not None:
        return p.example
    if dimension in ("choice",) and p.choices:
        return p.choices[0]
    if dimension == "int":
        return _int_example(p)
    if dimension in ("str", "node"):
        return "left"
    ex = units.example_unit(dimension) if dimension in units.DIMENSIONS else None
    if dimension == "dimensionless" or not ex:
        return "0.5" if p.high is None or p.high >= 0.5 else f"{p.high:g}"
    return f"1 {ex}"


def _int_example(p: Param) -> str:
    return str(p.default) if not p.required and isinstance(p.default, int) else "1"


def _complete(values: dict, params) -> bool:
    """Whether every declared parameter was read without an issue (an issue leaves it absent or None)."""
    return all(values.get(p.name) is not None for p in params)


_OVERRIDE_TOKEN = re.compile(r"([^.\[\]]+)|\[\s*(-?\d+)\s*\]")


def override_keys(path: str) -> list[str | int] | None:
    """The keys of an override path: ``scenarios.roll.loads[0].value`` (or ``loads.0.value``) ->
    ``['scenarios', 'roll', 'loads', 0, 'value']`` (digits stay text: they index a list only where
    the path meets one). None for a malformed path."""
    keys: list[str | int] = []
    pos = 0
    path = path.strip()
    while pos < len(path):
        m = _OVERRIDE_TOKEN.match(path, pos)
        if m is None:
            return None
        keys.append(m.group(1).strip() if m.group(1) is not None else int(m.group(2)))
        pos = m.end()
        if pos < len(path) and path[pos] == ".":
            pos += 1
            if pos == len(path):
                return None
    return keys or None


def _apply_overrides(r: _Reader, tree, overrides: dict[str, Any]) -> None:
    """Set each ``path: value`` of ``overrides`` in ``tree``; every path that leads nowhere becomes
    an issue at the line of the deepest mapping or list it reached."""
    for path, value in overrides.items():
        keys = override_keys(path)
        if keys is None or any(k == "" for k in keys):
            r.issue(
                "schema",
                path,
                f"malformed override path {path!r}",
                tree,
                expected="a YAML path such as nodes.acc1.precharge_pressure or scenarios.roll.loads[0].value",
                found=repr(path),
                hint="names joined by dots, list items as [0]",
            )
            continue
        if keys[0] == "templates":
            r.issue(
                "value",
                path,
                "templates are YAML anchors, copied where they are used when the file is read: overriding "
                "them changes nothing",
                _KeyMark(tree),
                "templates",
                expected="the path where the value is used",
                found=path,
                hint="override the key of each element that uses the template, e.g. edges.line_1a.inner_diameter",
            )
            continue
        _apply_override(r, tree, path, keys, value)


def _apply_override(r: _Reader, tree, path: str, keys: list, value) -> None:
    node = tree
    for depth, k in enumerate(keys):
        last = depth == len(keys) - 1
        where = ".".join(str(x) for x in keys[:depth]) or "the file"
        if isinstance(node, list):
            try:
                i = int(k)
            except ValueError:
                i = None
            if i is None or not -len(node) <= i < len(node):
                r.issue(
                    "schema",
                    path,
                    f"override path: {where} is a list of {len(node)} item(s), no item [{k}]",
                    node,
                    expected=f"an index from 0 to {len(node) - 1}",
                    found=str(k),
                    hint=f"write {where}[0] for its first item",
                )
                return
            k = i % len(node)
        elif isinstance(node, dict):
            if isinstance(k, int):
                k = str(k)
            if k not in node and not last:
                close = difflib.get_close_matches(str(k), [str(x) for x in node], n=1)
                r.issue(
                    "schema",
                    path,
                    f"override path not found at {k!r}: {where} has no such key",
                    node,
                    expected=f"one of the keys of {where}",
                    found=str(k),
                    hint=f"did you mean '{close[0]}'?" if close else f"keys there: {', '.join(map(str, node))[:200]}",
                )
                return
        else:
            r.issue(
                "schema",
                path,
                f"override path: {where} is a value ({describe(node)}), not a mapping or list",
                None,
                expected="a path that ends at a key",
                found=describe(node),
                hint=f"override {where} itself",
            )
            return
        if last:
            mark = node.where(k) if hasattr(node, "where") else (0, 0)
            node[k] = _marked(value, mark)
            if isinstance(node, MarkedMap):
                node.value_marks.setdefault(k, mark)
                node.key_marks.setdefault(k, node.name_mark or node.mark)
            return
        child = node[k]
        if isinstance(child, (dict, list)):
            child = copy.copy(child)  # a YAML alias shares its mapping: copy before writing
            if isinstance(child, MarkedMap):
                child.key_marks, child.value_marks = dict(child.key_marks), dict(child.value_marks)
            node[k] = child
        node = child


def _marked(value, mark: tuple[int, int]):
    """``value`` (plain YAML from the command line) as marked containers located at ``mark``, the
    line of the key it replaces."""
    if isinstance(value, dict):
        out = MarkedMap({k: _marked(v, mark) for k, v in value.items()})
        out.mark = mark
        out.key_marks = {k: mark for k in out}
        out.value_marks = {k: mark for k in out}
        return out
    if isinstance(value, list):
        out = MarkedList(_marked(v, mark) for v in value)
        out.mark = mark
        out.item_marks = [mark] * len(out)
        return out
    return value


def loads(text: str, file: str | None = None, overrides: dict[str, Any] | None = None) -> Circuit:
    """Load a circuit from YAML text. ``overrides`` maps YAML paths to replacement values."""
    r = _Reader(file, text)
    tree = r.parse()
    r.refuse_surrogates(tree)
    if not isinstance(tree, dict):
        raise SchemaError(
            [
                Issue(
                    "schema",
                    "",
                    "a circuit file must be a YAML mapping",
                    file=file,
                    line=1,
                    column=1,
                    expected="a mapping with `fluid`, `vehicle`, `initial`, ... sections",
                    found=describe(tree),
                    hint="start from circuits/template.yaml",
                )
            ]
        )
    if overrides:
        tree = copy.deepcopy(tree)
        _apply_overrides(r, tree, overrides)
        if r.issues:
            raise SchemaError(r.issues)

    r.unknown_keys(tree, "", TOP_KEYS)
    fl = r.mapping(tree, "fluid", "fluid")
    fvals = r.params(fl, "fluid", fluid_mod.PARAMS)[0] if fl is not None else {}
    vm = r.mapping(tree, "vehicle", "vehicle")
    body, corners = {}, {}
    if vm is not None:
        r.unknown_keys(vm, "vehicle", ("body", "corners"))
        bm = r.mapping(vm, "body", "vehicle.body")
        if bm is not None:
            body = r.params(bm, "vehicle.body", veh.BODY_PARAMS)[0]
        corners = r.elements(r.mapping(vm, "corners", "vehicle.corners"), "vehicle.corners", None, veh.CORNER_PARAMS)
    cylinders = r.elements(
        r.mapping(tree, "cylinders", "cylinders", required=False), "cylinders", None, veh.CYLINDER_PARAMS
    )
    nodes = r.elements(r.mapping(tree, "nodes", "nodes", required=False), "nodes", NODE_TYPES)
    edges = r.elements(r.mapping(tree, "edges", "edges", required=False), "edges", EDGE_TYPES)
    im = r.mapping(tree, "initial", "initial")
    initial = r.params(im, "initial", INITIAL_PARAMS)[0] if im is not None else {}
    sm = r.mapping(tree, "solver", "solver", required=False)
    solver = r.params(sm, "solver", SOLVER_PARAMS)[0] if sm is not None else {p.name: p.default for p in SOLVER_PARAMS}
    scen = r.scenarios(
        r.mapping(tree, "scenarios", "scenarios", required=False),
        "scenarios",
        body.get("pitch_inertia") is not None,
        corners,  # names and positions: a road at a speed reaches each corner at its own x
        {name: n.type for name, n in nodes.items()},
        body,  # a lateral acceleration loads the body about its roll axis
    )
    warnings: list[Issue] = list(r.warnings)
    _check_initial_pressure(r, im, initial, fvals)
    for problem in veh.check_geometry(body, {n: c.values for n, c in corners.items()}):  # lateral-load geometry
        el = corners[problem.pop("corner")]
        (warnings if problem["severity"] == "warning" else r.issues).append(r.located(el, **problem))
    for el, family in [(n, NODE_TYPES[n.type]) for n in nodes.values()] + [
        (e, EDGE_TYPES[e.type]) for e in edges.values()
    ]:  # each family's own consistency of an element's keys (e.g. a pipe's model and friction)
        for problem in family.validate(el.values):
            kind = problem.pop("kind", "physics")
            issue = r.located(el, **problem)
            issue.kind = kind
            (warnings if problem["severity"] == "warning" else r.issues).append(issue)
    for cyl in cylinders.values():
        for problem in veh.check_cylinder(cyl.values):
            (warnings if problem["severity"] == "warning" else r.issues).append(r.located(cyl, **problem))
    for key in ("name", "description"):
        if key in tree and not isinstance(tree[key], str):
            r.issue(
                "schema",
                key,
                f"expected text, got {describe(tree[key])}",
                tree,
                key,
                expected="text",
                found=describe(tree[key]),
                hint=f'quote it: `{key}: "..."`',
            )
    if r.issues:
        kinds = {i.kind for i in r.issues}
        cls = UnitError if kinds == {"unit"} else PhysicalError if kinds == {"physics"} else SchemaError
        raise cls(r.issues)
    circuit = Circuit(
        file=file,
        name=str(tree.get("name", Path(file).stem if file else "circuit")),
        description=str(tree.get("description", "")),
        fluid=fluid_mod.Fluid(**fvals),
        body=body,
        corners=corners,
        cylinders=cylinders,
        nodes=nodes,
        edges=edges,
        initial_pressure=initial["pressure"],
        scenarios=scen,
        solver=solver,
        raw=tree,
        source_lines=r.lines,
        warnings=warnings,
    )
    circuit.warnings += plausibility.check(circuit, r.plausibility)
    return circuit


def load(path: str | Path, overrides: dict[str, Any] | None = None) -> Circuit:
    """Load a circuit file. See :func:`loads`."""
    path = Path(path)
    return loads(read_source(path), str(path), overrides)


def read_source(path: str | Path, what: str = "circuit") -> str:
    """The text of an input file (circuit or study); a located SchemaError for a path that is not a
    regular UTF-8 file (a FIFO, a device, Latin-1 or UTF-16 text), without blocking or guessing."""
    try:
        return read_text_file(path)
    except InputFileError as exc:
        raise _Reader(str(path), "").file_problem(exc, what) from None


__all__ = ["Circuit", "load", "loads", "MarkedList", "MarkedMap"]
