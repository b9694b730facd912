"""docs/circuit-format.md and the loader agree.

The document is generated from the parameter declarations (``python -m hisnet.input.docgen``). These tests
fail when the committed document is stale, when a declared key is missing from it, when the loader
accepts a key the document does not describe (a new structural key, a new section), or when an
example or default in the document is not a valid value of its dimension.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import hisnet
from hisnet.input import docgen, loader, scenarios, units
from hisnet.input.params import Group, Param
from hisnet.physics import fluid, vehicle
from hisnet.physics.components import EDGE_TYPES, NODE_TYPES

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "circuit-format.md"
REGENERATE = "python -m hisnet.input.docgen > docs/circuit-format.md"

# Every node type, edge type and scenario input, so the loader reads every kind of mapping.
KITCHEN_SINK = """\
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1500 MPa}
vehicle:
  body: {mass: 1400 kg, roll_inertia: 500 kg*m^2, pitch_inertia: 2000 kg*m^2}
  corners:
    fl: {x: 1.3 m, y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
    rr: {x: -1.3 m, y: -0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
cylinders:
  ram: {corner: fl, bore: 30 mm, rod_diameter: 15 mm, stroke: 200 mm}
nodes:
  top: {type: chamber, cylinder: ram, side: top}
  mid: {type: junction, volume: 2 ml}
  src: {type: flow_source, volume: 1 ml}
  acc: {type: accumulator, precharge_pressure: 0.5 MPa, precharge_volume: 200 ml}
  tank: {type: reservoir, pressure: 2 MPa}
edges:
  o1: {type: orifice, from: top, to: mid, diameter: 1 mm}
  v1:
    type: damper_valve
    from: mid
    to: acc
    bleed_diameter: 1 mm
    forward: {cracking_pressure: 1 MPa, spool_diameter: 8 mm, port_diameter: 8 mm, max_lift: 1 mm,
              spring_stiffness: 20 kN/m, spool_mass: 5 g}
    reverse: {cracking_pressure: 1 MPa, spool_diameter: 8 mm, port_diameter: 8 mm, max_lift: 1 mm,
              spring_stiffness: 20 kN/m, spool_mass: 5 g}
  p1: {type: pipe, from: src, to: mid, length: 1 m, inner_diameter: 7 mm, wall_thickness: 2 mm, wall_modulus: 210 GPa}
  p2: {type: pipe, from: mid, to: tank, length: 1 m, inner_diameter: 7 mm, wall_thickness: 2 mm, wall_modulus: 210 GPa}
  c1: {type: check_valve, from: tank, to: mid, cracking_pressure: 50 kPa, spool_diameter: 6 mm, port_diameter: 6 mm,
       max_lift: 1 mm, spring_stiffness: 5 kN/m, spool_mass: 3 g, leakage_diameter: 0.2 mm}
initial: {pressure: 2 MPa}
solver: {method: BDF}
scenarios:
  all:
    end_time: 1 s
    loads: [{kind: pitch_moment, value: 1 kN*m, duration: 0.01 s}]
    flows: {src: {flow: 1 l/min, stop: 0.1 s}}
    road:
      fl: {kind: bump, height: 1 cm, duration: 0.1 s}
      rr: [{kind: ramp, height: 1 cm, duration: 0.1 s}, {kind: bump, height: 1 cm, start: 0.5 s, duration: 0.1 s}]
"""


def test_committed_document_is_up_to_date():
    assert DOC.read_text() == docgen.render(), f"docs/circuit-format.md is stale: regenerate with `{REGENERATE}`"


def _declared() -> dict[str, tuple]:
    """Section id -> declared parameters, straight from the declaring modules."""
    out = {
        "fluid": fluid.PARAMS,
        "vehicle.body": vehicle.BODY_PARAMS,
        "vehicle.corners.<corner>": vehicle.CORNER_PARAMS,
        "cylinders.<cylinder>": vehicle.CYLINDER_PARAMS,
        "initial": loader.INITIAL_PARAMS,
        "solver": loader.SOLVER_PARAMS,
        "scenarios.<scenario>": scenarios.SCENARIO_PARAMS,
        "scenarios.<scenario>.loads[]": scenarios.LOAD_PARAMS,
        "scenarios.<scenario>.flows.<node>": scenarios.FLOW_PARAMS,
    }
    if hasattr(scenarios, "ROAD_PARAMS"):
        out["scenarios.<scenario>.road.<corner>"] = scenarios.ROAD_PARAMS
    for t, cls in NODE_TYPES.items():
        out[f"nodes.<node>[{t}]"] = cls.params
    for t, cls in EDGE_TYPES.items():
        out[f"edges.<edge>[{t}]"] = cls.params
        for g in cls.params:
            if isinstance(g, Group):
                out[f"edges.<edge>.{g.name}[{t}]"] = g.params
    return out


def test_every_declared_key_is_documented():
    documented = docgen.documented_keys()
    doc_text = DOC.read_text()
    assert set(loader.TOP_KEYS) <= documented[""]
    for section, params in _declared().items():
        assert section in documented, f"no section for {section} in the format document"
        missing = {p.name for p in params} - documented[section]
        assert not missing, f"{section}: {sorted(missing)} not documented; regenerate with `{REGENERATE}`"
        for p in params:
            if isinstance(p, Param):
                assert f"| `{p.name}` | {p.doc}" in doc_text.replace("\\|", "|"), (section, p.name)


def _section_of(path: str, mapping, types: dict[str, str]) -> str:
    """The document's section id for a mapping the loader read at YAML ``path``."""
    parts = path.split(".") if path else []
    if not parts:
        return ""
    head = parts[0]
    if head in ("fluid", "initial", "solver") or path in ("vehicle", "vehicle.body"):
        return path
    if head == "vehicle" and len(parts) == 3 and parts[1] == "corners":
        return "vehicle.corners.<corner>"
    if head == "cylinders" and len(parts) == 2:
        return "cylinders.<cylinder>"
    if head in ("nodes", "edges") and len(parts) == 2:
        types[path] = mapping.get("type")
        return f"{head}.<{head[:-1]}>[{mapping.get('type')}]"
    if head == "edges" and len(parts) == 3:
        return f"edges.<edge>.{parts[2]}[{types['.'.join(parts[:2])]}]"
    if head == "scenarios":
        if len(parts) == 2:
            return "scenarios.<scenario>"
        rest = ".".join(parts[2:])
        if re.fullmatch(r"loads\[\d+\]", rest):
            return "scenarios.<scenario>.loads[]"
        if parts[2] == "flows" and len(parts) == 4:
            return "scenarios.<scenario>.flows.<node>"
        if parts[2] == "road" and len(parts) == 4:
            return "scenarios.<scenario>.road.<corner>"
        if rest == "track":
            return "scenarios.<scenario>.track"
        if rest == "track.profile":
            return f"scenarios.<scenario>.track.profile[{mapping.get('type')}]"
        if parts[2] == "body_points" and len(parts) == 4:
            return "scenarios.<scenario>.body_points.<point>"
        if re.fullmatch(r"lateral_acceleration(\[\d+\])?", rest):
            return "scenarios.<scenario>.lateral_acceleration"
    raise AssertionError(f"the loader reads a mapping at {path!r} that the format document has no section for")


def accepted_keys(texts: list[str], monkeypatch) -> dict[str, set[str]]:
    """Section id -> every key the loader accepts there, recorded while loading ``texts``."""
    seen: dict[str, set[str]] = {}
    types: dict[str, str] = {}
    original = loader._Reader.unknown_keys

    def record(self, m, path, allowed):
        allowed = list(allowed)
        seen.setdefault(_section_of(path, m, types), set()).update(str(a) for a in allowed)
        return original(self, m, path, allowed)

    monkeypatch.setattr(loader._Reader, "unknown_keys", record)
    for text in texts:  # a text, or (text, file) when the circuit reads files beside it
        hisnet.loads(*text) if isinstance(text, tuple) else hisnet.loads(text)
    return seen


def undocumented(accepted: dict[str, set[str]], documented: dict[str, set[str]]) -> dict[str, set[str]]:
    out = {}
    for section, keys in accepted.items():
        extra = keys - documented.get(section, set())
        if extra:
            out[section] = extra
    return out


def _shipped_texts() -> list[str]:
    tests = [f for f in (ROOT / "tests").rglob("*.yaml") if "input_errors" not in f.parts]  # wrong on purpose
    files = sorted((ROOT / "circuits").glob("*.yaml")) + sorted(tests)
    return [(f.read_text(), str(f)) for f in files] + [KITCHEN_SINK]


def test_loader_accepts_no_key_the_document_does_not_describe(monkeypatch):
    accepted = accepted_keys(_shipped_texts(), monkeypatch)
    expected_sections = set(_declared()) | {"", "vehicle"}
    assert expected_sections <= set(accepted), f"not exercised: {sorted(expected_sections - set(accepted))}"
    assert undocumented(accepted, docgen.documented_keys()) == {}


def test_the_check_catches_an_undocumented_key(monkeypatch):
    """The comparison above would notice a structural key added to the loader without documentation."""
    accepted = accepted_keys([KITCHEN_SINK], monkeypatch)
    accepted["scenarios.<scenario>"].add("wind")
    assert undocumented(accepted, docgen.documented_keys()) == {"scenarios.<scenario>": {"wind"}}


def _all_params():
    for section, params in _declared().items():
        for p in params:
            if isinstance(p, Param):
                yield section, p


@pytest.mark.parametrize(("section", "param"), list(_all_params()), ids=lambda x: getattr(x, "name", x))
def test_documented_example_and_default_are_valid_values(section, param):
    ex = docgen.example_of(param, section).strip("`")
    dim = param.dimension
    if dim == "load":
        dim = "moment"
    if dim in units.DIMENSIONS:
        units.to_si(ex if dim != "dimensionless" else float(ex), dim)
        default = docgen._default_text(param).strip("`")
        if default not in ("required", "none (omit)", "unbounded") and not default.startswith("required unless"):
            written = float(default) if dim == "dimensionless" or default == "0" else default
            value = units.to_si(written, dim)
            assert value == pytest.approx(float(param.default), rel=1e-5, abs=1e-12)
    elif dim == "choice":
        assert ex in param.choices
    elif dim == "int":
        assert int(ex) >= (param.low or 0)


def test_format_quantity_picks_engineering_units():
    assert docgen.format_quantity(1e-6, "volume") == "1 ml"
    assert docgen.format_quantity(5e3, "pressure") == "5 kPa"
    assert docgen.format_quantity(1e7, "stiffness") == "10 MN/m"
    assert docgen.format_quantity(0.0, "length") == "0"
    assert docgen.format_quantity(1e-3, "time") == "1 ms"


def test_docgen_check_flags_a_stale_file(tmp_path, capsys):
    stale = tmp_path / "format.md"
    stale.write_text("# old\n")
    assert docgen.main(["--check", str(stale)]) == 1
    assert "regenerate" in capsys.readouterr().err
    assert docgen.main(["--check", str(DOC)]) == 0
