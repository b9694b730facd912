"""A JSON Schema (draft 2020-12) of circuit files, generated from the parameter declarations.

The loader, the format document (:mod:`hisnet.input.docgen`) and this schema read the same declarations:
the ``params`` of every component family, :data:`hisnet.physics.fluid.PARAMS`, :mod:`hisnet.physics.vehicle`,
:mod:`hisnet.input.scenarios` and :mod:`hisnet.input.loader`. ``hisnet schema`` prints it (``-o FILE`` writes
it); an editor with a YAML language server then validates and completes circuit files that name it
in their first line::

    # yaml-language-server: $schema=../docs/circuit.schema.json

``docs/circuit.schema.json`` is this schema, kept current by a test.

What the schema checks and what only the loader does. Keys (unknown keys are refused), required
keys, the types of values, the node and edge ``type`` names with each type's own keys, choices,
integer and plain-number bounds, and the shape of a quantity: a number and a unit in one string
(``"7.07 mm"``) or a bare ``0``. The loader alone checks a quantity's dimension (pint parses the
unit), the bounds of SI values, cross references (an edge's nodes, a chamber's cylinder) and the
physical checks; its messages say file, line, column and what to write instead.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from hisnet import __version__
from hisnet.input import loader, scenarios, units
from hisnet.input.params import Group, Param
from hisnet.physics import fluid, vehicle
from hisnet.physics.components import EDGE_TYPES, NODE_TYPES

DRAFT = "https://json-schema.org/draft/2020-12/schema"

#: a number followed by a unit expression (pint syntax: ``kN/m``, ``kg*m^2``, ``N*s/m``, ``l/min``)
QUANTITY_PATTERN = (
    r"^\s*[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*"  # the number
    r"[A-Za-z%\u00b5\u00b0\u03bc][A-Za-z0-9%\u00b5\u00b0\u03bc_*/^.()\s-]*$"  # the unit
)
#: a plain number written as text (``"0.7"``), which dimensionless keys also accept
NUMBER_PATTERN = r"^\s*[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*%?\s*$"


def _quantity(p: Param, dimension: str, example: str | None) -> dict:
    si = units.DIMENSIONS[dimension][0].replace("**", "^")
    return {
        "anyOf": [
            {"type": "string", "pattern": QUANTITY_PATTERN},
            {"const": 0},
        ],
        "description": f"{p.doc}. {units.describe_dimension(dimension).capitalize()} with its unit (SI: {si}).",
        "examples": [example] if example else [],
    }


def _number(p: Param) -> dict:
    bounds: dict = {}
    if p.low is not None:
        bounds["exclusiveMinimum" if p.low_open else "minimum"] = p.low
    if p.high is not None and math.isfinite(p.high):
        bounds["maximum"] = p.high
    return {"anyOf": [{"type": "number", **bounds}, {"type": "string", "pattern": NUMBER_PATTERN}]}


def param_schema(p: Param) -> dict:
    """The schema of one declared scalar key."""
    dim = p.dimension
    example = p.example
    if dim == "load":
        out = {
            "anyOf": [{"type": "string", "pattern": QUANTITY_PATTERN}, {"const": 0}],
            "description": f"{p.doc} (with its unit)",
            "examples": ["50 kN*m", "100 kN"],
        }
    elif dim == "dimensionless":
        out = _number(p)
        out["description"] = p.doc
    elif dim in units.DIMENSIONS:
        out = _quantity(p, dim, example)
        if p.choices:  # named values beside the quantities, e.g. `wall_modulus: rigid`
            out["anyOf"].append({"enum": list(p.choices)})
    elif dim == "int":
        out = {"type": "integer", "description": p.doc}
        if p.low is not None:
            out["minimum"] = int(p.low)
        if p.high is not None:
            out["maximum"] = int(p.high)
        if p.choices:  # named values beside the integers, e.g. `segments: auto`
            out = {
                "anyOf": [{k: v for k, v in out.items() if k != "description"}, {"enum": list(p.choices)}],
                "description": p.doc,
            }
    elif dim == "choice":
        out = {"enum": list(p.choices), "description": p.doc}
    elif dim == "bool":
        out = {"type": "boolean", "description": p.doc}
    else:  # str, node
        out = {"type": "string", "minLength": 1, "description": p.doc}
    if not p.required and p.default is not None and dim not in ("load",):
        d = p.default
        if isinstance(d, float) and not math.isfinite(d):
            pass
        elif dim in units.DIMENSIONS and dim != "dimensionless":
            from hisnet.input.docgen import format_quantity

            out["default"] = format_quantity(float(d), dim) if d != 0 else 0
        else:
            out["default"] = d
    if not out.get("examples"):
        out.pop("examples", None)
    return out


def object_schema(params, extra: dict | None = None, description: str | None = None) -> dict:
    """A closed mapping of declared keys (groups become nested mappings) plus ``extra`` keys."""
    props: dict = {}
    required: list[str] = []
    conditional: list[dict] = []
    for p in params:
        if isinstance(p, Group):
            sub = object_schema(p.params, description=p.doc)
            props[p.name] = sub
            if not p.optional:
                required.append(p.name)
            continue
        props[p.name] = param_schema(p)
        if p.required:
            required.append(p.name)
        elif p.required_unless is not None:  # required unless another key has a given value
            other, value = p.required_unless
            conditional.append(
                {
                    "if": {"properties": {other: {"const": value}}, "required": [other]},
                    "else": {"required": [p.name]},
                }
            )
    props.update(extra or {})
    out: dict = {"type": "object", "properties": props, "additionalProperties": False}
    if required:
        out["required"] = required
    if conditional:
        out["allOf"] = conditional
    if description:
        out["description"] = description
    return out


def _typed(types: dict, kind: str) -> tuple[dict, dict]:
    """The ``$defs`` of each node or edge type, and the schema of one element dispatching on ``type``."""
    defs = {}
    for name, cls in types.items():
        doc = " ".join((cls.__doc__ or "").strip().split("\n\n")[0].split())
        defs[f"{kind}.{name}"] = object_schema(
            cls.params, extra={"type": {"const": name}}, description=f"`type: {name}`: {doc}"
        )
        defs[f"{kind}.{name}"]["required"] = ["type"] + defs[f"{kind}.{name}"].get("required", [])
    element = {
        "type": "object",
        "required": ["type"],
        "properties": {"type": {"enum": list(types), "description": f"the {kind}'s type"}},
        "allOf": [
            {
                "if": {"properties": {"type": {"const": name}}, "required": ["type"]},
                "then": {"$ref": f"#/$defs/{kind}.{name}"},
            }
            for name in types
        ],
    }
    return defs, element


def _named(ref: str, description: str) -> dict:
    """A mapping of names to elements of one kind."""
    return {"type": "object", "additionalProperties": {"$ref": ref}, "description": description}


_PAIRS = {"type": "array", "items": {"type": "array", "minItems": 2, "maxItems": 2}, "minItems": 1}
#: a table signal's inline points
_POINTS = {"points": {**_PAIRS, "description": "`table`: the points [time, value] (instead of `file`)"}}


def _track_schema() -> dict:
    """``track`` (a road at a speed) and ``body_points`` of a scenario, when the scenarios declare them."""
    if not hasattr(scenarios, "TRACK_PARAMS"):
        return {}
    track = object_schema(scenarios.TRACK_PARAMS, description="a road profile driven at a speed")
    track["properties"]["speed"] = {
        "anyOf": [
            track["properties"]["speed"],
            {"type": "object", "properties": {"points": _PAIRS}, "required": ["points"], "additionalProperties": False},
        ],
        "description": "forward speed: a constant, or `{points: [[t, v], ...]}` read linearly",
    }
    iso = object_schema(scenarios.ISO8608_PARAMS, description="an ISO 8608 random road")
    csv = object_schema(scenarios.CSV_PROFILE_PARAMS, description="a measured profile")
    iso["properties"]["type"] = {"const": "iso8608"}
    csv["properties"]["type"] = {"const": "csv"}
    track["properties"]["profile"] = {"oneOf": [iso, csv], "description": "the road profile"}
    track["required"] = ["speed", "profile"]
    point = object_schema(scenarios.BODY_POINT_PARAMS, description="a point of the body")
    return {
        "track": track,
        "body_points": {"type": "object", "additionalProperties": point, "description": "recorded body points"},
    }


def build() -> dict:
    """The JSON Schema of a circuit file, as a dict."""
    node_defs, node = _typed(NODE_TYPES, "node")
    edge_defs, edge = _typed(EDGE_TYPES, "edge")
    road = object_schema(scenarios.ROAD_PARAMS, extra=_POINTS, description="a road profile under one corner")
    scenario = object_schema(
        scenarios.SCENARIO_PARAMS,
        extra={
            "loads": {"type": "array", "items": {"$ref": "#/$defs/load"}, "description": "load pulses at the body"},
            "flows": _named("#/$defs/flow", "flow histories of flow_source nodes"),
            "road": {
                "type": "object",
                "additionalProperties": {
                    "anyOf": [{"$ref": "#/$defs/road"}, {"type": "array", "items": {"$ref": "#/$defs/road"}}]
                },
                "description": "road profiles by corner",
            },
            **_track_schema(),
            "lateral_acceleration": {  # handling: a_y(t), one signal or a list (summed)
                "anyOf": [{"$ref": "#/$defs/lateral"}, {"type": "array", "items": {"$ref": "#/$defs/lateral"}}],
                "description": "lateral acceleration a_y(t), positive to the left (needs vehicle.body.cg_height)",
            },
        },
        description="named inputs of a run",
    )
    defs = {
        "body": object_schema(vehicle.BODY_PARAMS, description="the sprung body"),
        "corner": object_schema(vehicle.CORNER_PARAMS, description="a wheel station"),
        "cylinder": object_schema(vehicle.CYLINDER_PARAMS, description="a double-acting cylinder: one strut"),
        "node": node,
        "edge": edge,
        **node_defs,
        **edge_defs,
        "scenario": scenario,
        "load": object_schema(scenarios.LOAD_PARAMS, extra=_POINTS, description="a load at the centre of gravity"),
        "flow": object_schema(scenarios.FLOW_PARAMS, extra=_POINTS, description="a flow history"),
        "road": road,
        "lateral": object_schema(scenarios.LATERAL_PARAMS, extra=_POINTS, description="a lateral acceleration"),
    }
    props = {
        "name": {"type": "string", "description": loader.TOP_KEYS["name"]},
        "description": {"type": "string", "description": loader.TOP_KEYS["description"]},
        "fluid": object_schema(fluid.PARAMS, description=loader.TOP_KEYS["fluid"]),
        "vehicle": {
            "type": "object",
            "properties": {
                "body": {"$ref": "#/$defs/body"},
                "corners": _named("#/$defs/corner", "wheel stations by name"),
            },
            "required": ["body", "corners"],
            "additionalProperties": False,
            "description": loader.TOP_KEYS["vehicle"],
        },
        "cylinders": _named("#/$defs/cylinder", loader.TOP_KEYS["cylinders"]),
        "nodes": _named("#/$defs/node", loader.TOP_KEYS["nodes"]),
        "edges": _named("#/$defs/edge", loader.TOP_KEYS["edges"]),
        "initial": object_schema(loader.INITIAL_PARAMS, description=loader.TOP_KEYS["initial"]),
        "scenarios": _named("#/$defs/scenario", loader.TOP_KEYS["scenarios"]),
        "solver": object_schema(loader.SOLVER_PARAMS, description=loader.TOP_KEYS["solver"]),
        "templates": {"description": loader.TOP_KEYS["templates"]},
    }
    assert set(props) == set(loader.TOP_KEYS), "every top-level key the loader accepts has a schema"
    return {
        "$schema": DRAFT,
        "$id": f"urn:hisnet:circuit:{__version__}",
        "title": "hisnet circuit file",
        "description": "A hydraulically interconnected suspension circuit for hisnet "
        "(docs/circuit-format.md). Generated by `hisnet schema` from the parameter declarations.",
        "type": "object",
        "properties": props,
        "required": ["fluid", "vehicle", "initial"],
        "additionalProperties": False,
        "$defs": defs,
    }


def render() -> str:
    """The schema as JSON text (what ``hisnet schema`` prints and docs/circuit.schema.json holds)."""
    return json.dumps(build(), indent=2, ensure_ascii=False) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m hisnet.input.schema", description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--output", help="write the schema to this file (default: standard output)")
    args = ap.parse_args(argv)
    text = render()
    if args.output:
        Path(args.output).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
