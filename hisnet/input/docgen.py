"""Generate ``docs/circuit-format.md`` from the parameter declarations.

Every key's meaning, dimension, default and bounds is declared once, in the code (the ``params``
of each component family, :data:`hisnet.physics.fluid.PARAMS`, :mod:`hisnet.physics.vehicle`,
:mod:`hisnet.input.scenarios`, :mod:`hisnet.input.loader`); this module renders those declarations as the
format document, so the document cannot drift from what the loader accepts. Regenerate with::

    python -m hisnet.input.docgen > docs/circuit-format.md

``python -m hisnet.input.docgen --check docs/circuit-format.md`` exits 1 when the file is stale.
The structural keys that are not parameters (``loads``, ``flows``, ``road`` of a scenario, a
vehicle's ``body`` and ``corners``, a node's or edge's ``type``) are described in
:data:`STRUCTURE` below; the test suite checks that every key the loader accepts is described.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

from hisnet.input import loader, scenarios, units
from hisnet.input.params import Group, Param
from hisnet.physics import fluid, vehicle
from hisnet.physics.components import EDGE_TYPES, NODE_TYPES

#: a unit ladder per dimension, small to large: a default is shown in the largest unit it reaches 1 in
LADDERS: dict[str, tuple[tuple[str, float], ...]] = {
    "length": (("um", 1e-6), ("mm", 1e-3), ("m", 1.0)),
    "area": (("mm^2", 1e-6), ("m^2", 1.0)),
    "volume": (("mm^3", 1e-9), ("ml", 1e-6), ("l", 1e-3), ("m^3", 1.0)),
    "mass": (("g", 1e-3), ("kg", 1.0)),
    "time": (("us", 1e-6), ("ms", 1e-3), ("s", 1.0)),
    "force": (("N", 1.0), ("kN", 1e3)),
    "moment": (("N*m", 1.0), ("kN*m", 1e3)),
    "pressure": (("Pa", 1.0), ("kPa", 1e3), ("MPa", 1e6), ("GPa", 1e9)),
    "stiffness": (("N/m", 1.0), ("kN/m", 1e3), ("MN/m", 1e6)),
    "damping": (("N*s/m", 1.0), ("kN*s/m", 1e3)),
    "flow": (("l/min", 1e-3 / 60.0),),
    "frequency": (("Hz", 1.0), ("kHz", 1e3)),
}

#: keys that are structure, not parameters: section -> key -> (meaning, dimension, example)
STRUCTURE: dict[str, dict[str, tuple[str, str, str]]] = {
    "vehicle": {
        "body": ("the sprung body, see `vehicle.body`", "mapping", "`{mass: 700 kg, roll_inertia: 250 kg*m^2}`"),
        "corners": (
            "the wheel stations, see `vehicle.corners.<corner>`",
            "mapping of corner name -> corner",
            "`{left: {...}, right: {...}}`",
        ),
    },
    "nodes.<node>": {"type": ("the node's type: one of the subsections below", "type name", "`accumulator`")},
    "edges.<edge>": {"type": ("the edge's type: one of the subsections below", "type name", "`pipe`")},
    "scenarios.<scenario>": {
        "loads": (
            "rectangular load pulses at the body's centre of gravity, see `scenarios.<scenario>.loads[]`",
            "list of mappings",
            "`[{kind: roll_moment, value: 50 kN*m, start: 0.1 s, duration: 0.01 s}]`",
        ),
        "flows": (
            "flow histories of `flow_source` nodes, see `scenarios.<scenario>.flows.<node>`",
            "mapping of node name -> flow history",
            "`{tip: {flow: -0.1 l/s, stop: 0.05 s}}`",
        ),
        "road": (
            "tyre-contact displacements, see `scenarios.<scenario>.road.<corner>`",
            "mapping of corner name -> road profile, or a list of them (they add)",
            "`{left: {kind: bump, height: 2 cm, start: 0.1 s, duration: 0.1 s}}`",
        ),
        "track": (
            "a road profile driven at a speed, see `scenarios.<scenario>.track`",
            "mapping",
            "`{speed: 20 m/s, profile: {type: iso8608, road_class: C}}`",
        ),
        "lateral_acceleration": (
            "lateral acceleration a_y(t) (handling), see `scenarios.<scenario>.lateral_acceleration`",
            "a signal mapping, or a list of them (they add)",
            "`{shape: step, value: 0.5 g_n, start: 0.5 s, rise_time: 1 s}`",
        ),
        "body_points": (
            "points of the body whose vertical acceleration is recorded, "
            "see `scenarios.<scenario>.body_points.<point>`",
            "mapping of point name -> point",
            "`{driver_seat: {x: 0.4 m, y: 0.35 m}}`",
        ),
    },
    "scenarios.<scenario>.loads[]": {
        "points": (
            "`table`: the points `[time, value]` (instead of `file`)",
            "list of pairs of quantities",
            "`[[0 s, 0 N], [1 s, 500 N]]`",
        ),
    },
    "scenarios.<scenario>.flows.<node>": {
        "points": (
            "`table`: the points `[time, value]` (instead of `file`)",
            "list of pairs of quantities",
            "`[[0 s, 0 N], [1 s, 500 N]]`",
        ),
    },
    "scenarios.<scenario>.road.<corner>": {
        "points": (
            "`table`: the points `[time, value]` (instead of `file`)",
            "list of pairs of quantities",
            "`[[0 s, 0 N], [1 s, 500 N]]`",
        ),
    },
    "scenarios.<scenario>.lateral_acceleration": {
        "points": (
            "`table`: the points `[time, value]` (instead of `file`)",
            "list of pairs of quantities",
            "`[[0 s, 0 m/s^2], [8 s, 0.8 g_n]]`",
        ),
    },
    "scenarios.<scenario>.track": {
        "profile": (
            "the profile: `scenarios.<scenario>.track.profile[iso8608]` or `[csv]`",
            "mapping",
            "`{type: iso8608, road_class: C, seed: 1}`",
        ),
    },
}

#: examples for declarations that carry none (section id, key) -> example
EXAMPLES: dict[tuple[str, str], str] = {
    ("vehicle.corners.<corner>", "x"): "1.3 m",
    ("vehicle.corners.<corner>", "y"): "0.75 m",
    ("vehicle.corners.<corner>", "tyre_damping"): "3000 N*s/m",
    ("vehicle.corners.<corner>", "strut_damping"): "100 N*s/m",
    ("vehicle.body", "pitch_inertia"): "2000 kg*m^2",
    ("solver", "max_step"): "1 ms",
    ("scenarios.<scenario>.loads[]", "start"): "0.1 s",
    ("scenarios.<scenario>.flows.<node>", "flow"): "-0.1 l/s",
    ("scenarios.<scenario>.flows.<node>", "start"): "0 s",
    ("scenarios.<scenario>.flows.<node>", "stop"): "0.05 s",
    ("scenarios.<scenario>.flows.<node>", "closing_time"): "5 ms",
    ("scenarios.<scenario>.road.<corner>", "start"): "0.1 s",
    ("fluid", "bulk_modulus_slope"): "6",
    ("fluid", "air_fraction"): "0.002",
}
PORT_EXAMPLES = {"from": "left_top", "to": "j_left_top"}


@dataclass
class Key:
    """One documented key of a section."""

    name: str
    meaning: str
    dimension: str
    default: str
    example: str


@dataclass
class Section:
    """A mapping of the circuit file: its id (YAML path pattern, with ``[type]`` for a node or
    edge type), its heading, prose and keys."""

    path: str
    title: str
    intro: str
    keys: list[Key]


# -- formatting of declared values --------------------------------------------------------------
def format_quantity(value: float, dimension: str) -> str:
    """An SI value written in a unit an engineer would use: ``format_quantity(1e-6, "volume")``
    is ``"1 ml"``."""
    if dimension == "dimensionless" or value == 0:
        return f"{value:g}"
    ladder = LADDERS.get(dimension)
    if ladder is None:
        return f"{value:g} {units.DIMENSIONS[dimension][0].replace('**', '^')}"
    unit, scale = ladder[0]
    for u, s in ladder:
        if abs(value) >= s * (1 - 1e-12):
            unit, scale = u, s
    return f"{value / scale:.6g} {unit}"


def _dimension_text(p: Param) -> str:
    if p.dimension == "choice":
        return "one of " + ", ".join(f"`{c}`" for c in p.choices)
    if p.dimension == "int":
        return "integer" + "".join(f" or `{c}`" for c in p.choices)
    if p.dimension == "bool":
        return "`true` or `false`"
    if p.dimension == "str":
        return "name"
    if p.dimension == "node":
        return "node name (under `nodes`)"
    if p.dimension == "load":
        return "force (N) or moment (N*m), by `kind`"
    if p.dimension == "dimensionless":
        return "number"
    si = units.DIMENSIONS[p.dimension][0].replace("**", "^")
    return f"{p.dimension.replace('_', ' ')} ({si})" + "".join(f" or `{c}`" for c in p.choices)


def _default_text(p: Param) -> str:
    if p.required:
        return "required"
    if p.required_unless is not None:
        other, value = p.required_unless
        return f"required unless `{other}: {value}`"
    d = p.default
    if d is None:
        return "none (omit)"
    if isinstance(d, float) and math.isinf(d):
        return "unbounded"
    if isinstance(d, str):
        return f"`{d}`"
    if isinstance(d, bool):
        return f"`{str(d).lower()}`"
    if p.dimension in units.DIMENSIONS:
        return f"`{format_quantity(float(d), p.dimension)}`"
    return f"`{d}`"


def _bounds_text(p: Param) -> str:
    if p.dimension not in units.DIMENSIONS or (p.low is None and p.high is None):
        return ""
    dim = p.dimension

    def q(v):
        return format_quantity(v, dim) if v != 0 else "0"

    if p.low is not None and p.high is not None:
        lo = ">" if p.low_open else ">="
        return f" ({lo} {q(p.low)}, <= {q(p.high)})"
    if p.low is not None:
        return f" ({'>' if p.low_open else '>='} {q(p.low)})"
    return f" (<= {q(p.high)})"


def example_of(p: Param, section: str = "") -> str:
    """The value a user would write for ``p``: its declared example, else one from
    :data:`EXAMPLES`, else its default, else a typical value of its dimension."""
    if p.example is not None:
        return f"`{p.example}`"
    if (section, p.name) in EXAMPLES:
        return f"`{EXAMPLES[(section, p.name)]}`"
    if p.dimension == "choice":
        return f"`{p.default if not p.required else p.choices[0]}`"
    if p.dimension == "load":
        return "`50 kN*m`"
    if p.dimension == "node":
        return f"`{PORT_EXAMPLES.get(p.name, 'j_acc1')}`"
    if p.dimension == "str":
        return "`left`"
    if p.dimension == "int":
        return f"`{p.default if not p.required else 1}`"
    if p.dimension == "bool":
        return "`true`"
    if not p.required and p.default is not None and not (isinstance(p.default, float) and math.isinf(p.default)):
        return _default_text(p)
    ex = units.example_unit(p.dimension)
    return f"`1 {ex}`" if ex else "`1`"


def keys_of(params, section: str) -> list[Key]:
    """Documented keys of a parameter tuple (groups become links to their own section)."""
    out = [
        Key(name, meaning, dim, "-", example) for name, (meaning, dim, example) in STRUCTURE.get(section, {}).items()
    ]
    for p in params:
        if isinstance(p, Group):
            opt = "optional" if p.optional else "required"
            base = section.split("[")[0]
            out.append(Key(p.name, f"{p.doc}: see `{base}.{p.name}`", "mapping", opt, "see below"))
            continue
        out.append(Key(p.name, p.doc + _bounds_text(p), _dimension_text(p), _default_text(p), example_of(p, section)))
    return out


def _doc_head(obj) -> str:
    """First paragraph of a docstring, on one line."""
    doc = (getattr(obj, "__doc__", None) or "").strip()
    return " ".join(doc.split("\n\n")[0].split())


# -- the sections --------------------------------------------------------------------------------
def sections() -> list[Section]:
    """Every mapping of a circuit file, in document order."""
    out = [
        Section(
            "",
            "Top level",
            "A circuit file is one YAML mapping with these sections. `fluid`, `vehicle` and `initial` are "
            "required; the others may be omitted.",
            [
                Key(k, doc, "mapping" if k not in ("name", "description") else "text", _top_default(k), _top_example(k))
                for k, doc in loader.TOP_KEYS.items()
            ],
        ),
        Section("fluid", "`fluid`", _doc_head(fluid), keys_of(fluid.PARAMS, "fluid")),
        Section("vehicle", "`vehicle`", "The sprung body and its wheel stations (corners).", keys_of((), "vehicle")),
        Section(
            "vehicle.body",
            "`vehicle.body`",
            "The sprung body. A body with `pitch_inertia` pitches (full car: 7 degrees of freedom with four "
            "corners); without it the model is a roll-plane half car.",
            keys_of(vehicle.BODY_PARAMS, "vehicle.body"),
        ),
        Section(
            "vehicle.corners.<corner>",
            "`vehicle.corners.<corner>`",
            "A wheel station: unsprung mass, tyre, suspension spring and strut damper, at `(x, y)` from the "
            "body's centre of gravity (ISO 8855: x forward, y left). Each corner is named by its key.",
            keys_of(vehicle.CORNER_PARAMS, "vehicle.corners.<corner>"),
        ),
        Section(
            "cylinders.<cylinder>",
            "`cylinders.<cylinder>`",
            "A double-acting cylinder: the strut of one corner. Its two chambers are `chamber` nodes "
            "(`side: top` is the cap side, full bore; `side: bottom` the rod side, annulus).",
            keys_of(vehicle.CYLINDER_PARAMS, "cylinders.<cylinder>"),
        ),
        Section(
            "nodes.<node>",
            "`nodes.<node>`",
            "Storage nodes, each named by its key and given a `type`: "
            + ", ".join(f"`{t}`" for t in NODE_TYPES)
            + ". Every node except a `reservoir` carries a pressure state.",
            keys_of((), "nodes.<node>"),
        ),
    ]
    for t, cls in NODE_TYPES.items():
        path = f"nodes.<node>[{t}]"
        out.append(Section(path, f"`nodes.<node>` of `type: {t}`", _family_intro(cls), keys_of(cls.params, path)))
    out.append(
        Section(
            "edges.<edge>",
            "`edges.<edge>`",
            "Transport edges between two nodes, each named by its key and given a `type`: "
            + ", ".join(f"`{t}`" for t in EDGE_TYPES)
            + ". A positive flow runs from `from` to `to`.",
            keys_of((), "edges.<edge>"),
        )
    )
    for t, cls in EDGE_TYPES.items():
        path = f"edges.<edge>[{t}]"
        out.append(Section(path, f"`edges.<edge>` of `type: {t}`", _family_intro(cls), keys_of(cls.params, path)))
        for g in cls.params:
            if isinstance(g, Group):
                gpath = f"edges.<edge>.{g.name}[{t}]"
                title = f"`edges.<edge>.{g.name}` of a `{t}`"
                out.append(Section(gpath, title, g.doc[0].upper() + g.doc[1:] + ".", keys_of(g.params, gpath)))
    out += [
        Section(
            "initial",
            "`initial`",
            "The static state a run starts from at rest (and whose fluid masses a steady start keeps).",
            keys_of(loader.INITIAL_PARAMS, "initial"),
        ),
        Section(
            "scenarios.<scenario>",
            "`scenarios.<scenario>`",
            "Named inputs of a run (`hisnet run CIRCUIT --scenario NAME`). The integrator restarts at every "
            "time an input jumps. A run starts at rest, or with `start: steady` at the steady state of the "
            "inputs just after t = 0: every rate zero but the outflows through reservoirs and flow sources, "
            'each circuit without a reservoir holding its fluid mass at rest (hisnet/input/scenarios.py, "Start").',
            keys_of(scenarios.SCENARIO_PARAMS, "scenarios.<scenario>"),
        ),
        Section(
            "scenarios.<scenario>.loads[]",
            "`scenarios.<scenario>.loads[]`",
            "One load at the body's centre of gravity, a rectangular pulse unless `shape` says otherwise "
            "(`step`, `ramp`, `bump`, `sine`, `chirp`, `table`: see hisnet/input/signals.py; each shape reads the keys "
            "marked with it). `bounce_force` is positive up, "
            "`roll_moment` positive pushes the right side down, `pitch_moment` positive pushes the nose "
            "down (needs `vehicle.body.pitch_inertia`).",
            keys_of(scenarios.LOAD_PARAMS, "scenarios.<scenario>.loads[]"),
        ),
        Section(
            "scenarios.<scenario>.flows.<node>",
            "`scenarios.<scenario>.flows.<node>`",
            "The flow history of a `flow_source` node: constant from `start` to `stop`, then falling "
            "linearly to zero over `closing_time` (`shape: history`), or another signal shape.",
            keys_of(scenarios.FLOW_PARAMS, "scenarios.<scenario>.flows.<node>"),
        ),
    ]
    out.append(
        Section(
            "scenarios.<scenario>.lateral_acceleration",
            "`scenarios.<scenario>.lateral_acceleration`",
            "The car's lateral acceleration a_y(t) (ISO 8855 y: positive to the left, a left-hand turn), one "
            "signal or a list of them (they add), in the shapes of loads. It needs `vehicle.body.cg_height` and "
            "each corner's `roll_centre_height` and `unsprung_cg_height`: the body takes the moment m_s*a_y*h' "
            "about its roll axis, the wheels the load through the roll centres and the unsprung masses, and "
            "the rolled body its weight's moment (hisnet/physics/vehicle.py). Write `g_n` for standard gravity.",
            keys_of(scenarios.LATERAL_PARAMS, "scenarios.<scenario>.lateral_acceleration"),
        )
    )
    if hasattr(scenarios, "ROAD_PARAMS"):
        out.append(
            Section(
                "scenarios.<scenario>.road.<corner>",
                "`scenarios.<scenario>.road.<corner>`",
                "A road profile under one corner (z up), or a list of them, which add. A `ramp` rises by "
                "`height` along a raised cosine and stays there; a `bump` rises and falls back; `sine`, "
                "`chirp` and `table` are the signals of loads. A corner not named stays on a flat road.",
                keys_of(scenarios.ROAD_PARAMS, "scenarios.<scenario>.road.<corner>"),
            )
        )
    if hasattr(scenarios, "TRACK_PARAMS"):
        out += [
            Section(
                "scenarios.<scenario>.track",
                "`scenarios.<scenario>.track`",
                "A road profile along the distance, driven at `speed`: each corner reads its side's wheel path "
                "(left for y > 0) at `start_distance + s(t) + x`, so the rear wheels follow the front ones with "
                "the wheelbase delay. Its input adds to the corner's `road` profiles (hisnet/input/scenarios.py).",
                keys_of(scenarios.TRACK_PARAMS, "scenarios.<scenario>.track"),
            ),
            Section(
                "scenarios.<scenario>.track.profile[iso8608]",
                "`scenarios.<scenario>.track.profile` of `type: iso8608`",
                "A random road to ISO 8608: G_d(n) = G_d(n0)*(n/n0)^-w over the band, as a sum of harmonics with "
                "seeded phases, and the right path coherent with the left one by the chosen model "
                "(hisnet/input/roads.py).",
                keys_of(scenarios.ISO8608_PARAMS, "scenarios.<scenario>.track.profile[iso8608]"),
            ),
            Section(
                "scenarios.<scenario>.track.profile[csv]",
                "`scenarios.<scenario>.track.profile` of `type: csv`",
                "A measured profile: a CSV file of distance, left and right heights with their units in the header.",
                keys_of(scenarios.CSV_PROFILE_PARAMS, "scenarios.<scenario>.track.profile[csv]"),
            ),
            Section(
                "scenarios.<scenario>.body_points.<point>",
                "`scenarios.<scenario>.body_points.<point>`",
                "A point of the body (a seat) whose vertical acceleration is the channel `body_point.<point>.az`.",
                keys_of(scenarios.BODY_POINT_PARAMS, "scenarios.<scenario>.body_points.<point>"),
            ),
        ]
    out.append(
        Section("solver", "`solver`", "Integrator settings (optional).", keys_of(loader.SOLVER_PARAMS, "solver"))
    )
    return out


def _top_default(key: str) -> str:
    if key in ("fluid", "vehicle", "initial"):
        return "required"
    if key == "name":
        return "the file's stem"
    if key == "solver":
        return "the defaults below"
    return "empty"


def _top_example(key: str) -> str:
    return {"name": "`halfcar`", "description": "`Half-car roll-plane HIS`"}.get(key, "see below")


def _family_intro(cls) -> str:
    import importlib

    module = importlib.import_module(cls.__module__)
    where = "hisnet/" + cls.__module__.split(".", 1)[1].replace(".", "/") + ".py"
    return f"{_doc_head(cls)} {_doc_head(module)} Equations and sign conventions: `{where}`."


# -- rendering -----------------------------------------------------------------------------------
PREAMBLE = """\
# Circuit file format

<!-- Generated from the parameter declarations by `python -m hisnet.input.docgen > docs/circuit-format.md`.
     Do not edit by hand: change the parameter declarations in hisnet/ and regenerate. -->

A circuit file is YAML. It declares the fluid, the vehicle (body and corners), the cylinders
(one per strut), the hydraulic network as named nodes and edges, the static pressure, named
scenarios (the inputs of a run) and, optionally, solver settings. Start from
[`circuits/template.yaml`](../circuits/template.yaml) (every line commented) or the paper's
half car [`circuits/halfcar.yaml`](../circuits/halfcar.yaml); `hisnet check CIRCUIT` prints what
a file assembles to and `hisnet draw CIRCUIT -o circuit.png` draws its network.

Rules:

- **Names are mapping keys.** A corner, cylinder, node, edge or scenario is named by its key, so
  an error names a path such as `edges.v_left_top.bleed_diameter`. Names must be unique within
  their section; a duplicate key is an error.
- **Quantities carry their unit**, as a string: `7.07 mm`, `20 kN/m`, `200 ml`, `0.5 MPa`. They
  are converted to SI once, at load; a value of the wrong dimension is an error naming the key,
  the line and the expected dimension. Plain numbers are accepted for dimensionless keys, and `0`
  for any key. Pressures are absolute.
- **Unknown keys are errors**, with a "did you mean" hint. Keys marked *required* must be given;
  the others take the default shown.
- **Reuse with YAML anchors.** Put shared settings under `templates` (ignored by the loader) and
  merge them with `<<: *name`; keys written next to a merge win over merged ones.
- **Overrides.** `hisnet.load(path, overrides={"nodes.acc1.precharge_pressure": "0.6 MPa"})` or
  `hisnet run ... --set nodes.acc1.precharge_pressure="0.6 MPa"` replaces a value by its YAML
  path before validation.

In the tables, *dimension* names the physical quantity and its SI unit (any unit of that
dimension may be written), *default* is the value used when the key is omitted, and the bounds
after a meaning apply to the SI value.
"""


def _units_table() -> list[str]:
    lines = ["## Quantities", "", "| dimension | SI unit | write e.g. |", "|---|---|---|"]
    for dim, (si, name) in units.DIMENSIONS.items():
        ex = units.example_unit(dim)
        lines.append(
            f"| {dim.replace('_', ' ')} ({name}) | `{si.replace('**', '^')}` | `{('1 ' + ex) if ex else '0.7'}` |"
        )
    return lines + [""]


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def render() -> str:
    """The whole document."""
    lines = [PREAMBLE, *_units_table()]
    for s in sections():
        nested = "[" in s.path or s.path.startswith("scenarios.<scenario>.")
        depth = "####" if s.path.startswith("edges.<edge>.") else "###" if nested else "##"
        lines += [f"{depth} {s.title}", ""]
        if s.intro:
            lines += [s.intro, ""]
        if s.keys:
            lines += ["| key | meaning | dimension | default | example |", "|---|---|---|---|---|"]
            for k in s.keys:
                cells = [f"`{k.name}`", k.meaning, k.dimension, k.default, k.example]
                lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
            lines.append("")
    lines += [
        "## `templates`",
        "",
        "Free-form YAML, ignored by the loader: a place for anchors (`&name`) to merge elsewhere with `<<: *name`.",
        "",
    ]
    return "\n".join(lines).rstrip() + "\n"


def documented_keys() -> dict[str, set[str]]:
    """Section id -> the keys the document describes (what the tests compare with the loader).
    Ids are YAML path patterns; a node or edge type is written ``nodes.<node>[accumulator]``."""
    out = {s.path: {k.name for k in s.keys} for s in sections()}
    for path in list(out):  # a node or edge type's mapping also holds the keys of its parent (`type`)
        parent = path.split("[")[0]
        if path.endswith("]") and parent in out:
            out[path] |= out[parent]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m hisnet.input.docgen", description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", metavar="FILE", help="exit 1 if FILE differs from the generated document")
    args = ap.parse_args(argv)
    text = render()
    if args.check:
        if Path(args.check).read_text() != text:
            print(
                f"{args.check} is stale: regenerate with `python -m hisnet.input.docgen > {args.check}`",
                file=sys.stderr,
            )
            return 1
        return 0
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
