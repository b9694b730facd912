"""The JSON Schema of circuit files (hisnet.input.schema): valid, current, and in step with the loader.

jsonschema is the reference validator of draft 2020-12 (what editors' YAML language servers follow);
checking the schema with it, not with a reading of the draft of our own, is the point of the test.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import jsonschema
import pytest

import hisnet
from hisnet.input import docgen, schema

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((ROOT / "circuits").glob("*.yaml")) + [ROOT / "tests" / "validation" / "water_hammer.yaml"]


@pytest.fixture(scope="module")
def validator():
    built = schema.build()
    jsonschema.Draft202012Validator.check_schema(built)
    return jsonschema.Draft202012Validator(built)


def test_the_committed_schema_is_current():
    assert (ROOT / "docs" / "circuit.schema.json").read_text() == schema.render(), (
        "regenerate with `hisnet schema -o docs/circuit.schema.json`"
    )


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_circuit_validates(validator, path):
    tree = hisnet.load(path).raw
    errors = [f"{list(e.absolute_path)}: {e.message}" for e in validator.iter_errors(tree)]
    assert not errors, errors


def _halfcar():
    return copy.deepcopy(dict(hisnet.load(ROOT / "circuits" / "halfcar.yaml").raw))


@pytest.mark.parametrize(
    ("mutate", "where"),
    [
        (lambda t: t["fluid"].update(viscosty="0.05 Pa*s"), ["fluid"]),  # unknown key
        (lambda t: t["cylinders"]["left"].update(bore=30), ["cylinders", "left", "bore"]),  # no unit
        (lambda t: t["nodes"]["acc1"].update(type="accumulater"), ["nodes", "acc1", "type"]),
        (lambda t: t["nodes"]["acc1"].update(volume="2 ml"), ["nodes", "acc1"]),  # a junction's key
        (lambda t: t["edges"]["line_1a"].update(segments=2.5), ["edges", "line_1a", "segments"]),
        (lambda t: t["edges"]["v_acc1"]["forward"].update(max_lif="1 mm"), ["edges", "v_acc1", "forward"]),
        (lambda t: t["solver"].update(method="RK45"), ["solver", "method"]),
        (lambda t: t.pop("initial"), []),
        (lambda t: t["scenarios"]["roll_50kNm"]["loads"][0].update(kind="yaw"), ["scenarios"]),
    ],
)
def test_the_schema_refuses_what_the_loader_refuses(validator, mutate, where):
    tree = _halfcar()
    mutate(tree)
    errors = list(validator.iter_errors(tree))
    assert errors
    assert any(list(e.absolute_path)[: len(where)] == where for e in errors), [list(e.absolute_path) for e in errors]
    with pytest.raises(hisnet.CircuitError):
        hisnet.loads(json.dumps(tree))  # JSON is YAML: the loader refuses it too


def test_schema_keys_are_the_loader_keys():
    """Every section's properties are the keys the format document describes (and so the loader reads)."""
    built = schema.build()
    defs = built["$defs"]
    documented = docgen.documented_keys()
    pairs = {
        "fluid": built["properties"]["fluid"],
        "initial": built["properties"]["initial"],
        "solver": built["properties"]["solver"],
        "vehicle.body": defs["body"],
        "vehicle.corners.<corner>": defs["corner"],
        "cylinders.<cylinder>": defs["cylinder"],
        "scenarios.<scenario>": defs["scenario"],
        "scenarios.<scenario>.loads[]": defs["load"],
        "scenarios.<scenario>.flows.<node>": defs["flow"],
        "scenarios.<scenario>.road.<corner>": defs["road"],
    }
    pairs.update({f"nodes.<node>[{t}]": defs[f"node.{t}"] for t in hisnet.physics.components.NODE_TYPES})
    pairs.update({f"edges.<edge>[{t}]": defs[f"edge.{t}"] for t in hisnet.physics.components.EDGE_TYPES})
    for section, sub in pairs.items():
        assert set(sub["properties"]) == documented[section], section
    assert set(built["properties"]) == documented[""]


def test_cli_schema_writes_the_schema(tmp_path):
    from hisnet.faces.cli import main

    out = tmp_path / "circuit.schema.json"
    assert main(["schema", "-o", str(out), "-q"]) == 0
    assert json.loads(out.read_text())["$schema"] == "https://json-schema.org/draft/2020-12/schema"
