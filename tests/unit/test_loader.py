"""The circuit loader (schema, duplicate keys, merge keys, overrides) and assembly's topology checks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import hisnet
from hisnet.errors import CircuitError, SchemaError, TopologyError, UnitError

HALFCAR_TEXT = (Path(__file__).resolve().parents[2] / "circuits" / "halfcar.yaml").read_text()

# A small valid circuit: tank - orifice - junction - orifice - accumulator, and one cylinder chamber.
SMALL = """\
name: small
fluid:
  density: 870 kg/m^3
  viscosity: 0.05 Pa*s
  bulk_modulus: 1500 MPa
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
cylinders:
  ram: {corner: left, bore: 30 mm, rod_diameter: 15 mm, stroke: 200 mm}
nodes:
  top: {type: chamber, cylinder: ram, side: top}
  mid: {type: junction, volume: 2 ml}
  acc: {type: accumulator, precharge_pressure: 0.5 MPa, precharge_volume: 200 ml}
edges:
  o1: {type: orifice, from: top, to: mid, diameter: 1 mm}
  o2: {type: orifice, from: mid, to: acc, diameter: 1 mm}
initial:
  pressure: 2 MPa
"""


def line_of(text: str, needle: str) -> int:
    """1-based line number of the first line of ``text`` containing ``needle``."""
    for k, line in enumerate(text.splitlines(), start=1):
        if needle in line:
            return k
    raise AssertionError(f"{needle!r} not in text")


def replace_once(text: str, old: str, new: str) -> str:
    assert text.count(old) >= 1, old
    return text.replace(old, new, 1)


def issues_of(excinfo) -> dict:
    return {i.path: i for i in excinfo.value.issues}


def test_small_circuit_is_valid():
    c = hisnet.loads(SMALL)
    system = hisnet.assemble(c)
    assert set(c.nodes) == {"top", "mid", "acc"}
    assert system.n_p == 3


# -- schema ---------------------------------------------------------------------------------------
def test_unknown_key_has_did_you_mean_hint():
    text = replace_once(SMALL, "  viscosity: 0.05 Pa*s", "  viscosty: 0.05 Pa*s")
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text, file="small.yaml")
    by_path = issues_of(info)
    issue = by_path["fluid.viscosty"]
    assert issue.kind == "schema"
    assert issue.message == "unknown key"
    assert issue.hint == "did you mean 'viscosity'?"
    assert issue.line == line_of(text, "viscosty")
    assert issue.file == "small.yaml"
    # the real key is then missing: reported in the same error
    assert "fluid.viscosity" in by_path
    assert "missing required key" in by_path["fluid.viscosity"].message


@pytest.mark.parametrize(
    ("old", "new", "path", "suggestion"),
    [
        ("nodes:\n", "nodez:\n", "nodez", "nodes"),
        ("diameter: 1 mm}", "diamter: 1 mm}", "edges.o1.diamter", "diameter"),
        ("stroke: 200 mm}", "strok: 200 mm}", "cylinders.ram.strok", "stroke"),
        (
            "spring_stiffness: 20 kN/m}",
            "spring_stifness: 20 kN/m}",
            "vehicle.corners.left.spring_stifness",
            "spring_stiffness",
        ),
    ],
)
def test_unknown_keys_everywhere_get_a_hint(old, new, path, suggestion):
    text = replace_once(SMALL, old, new)
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text)
    issue = issues_of(info)[path]
    assert issue.message == "unknown key"
    assert issue.hint == f"did you mean '{suggestion}'?"
    assert issue.line == line_of(text, new.strip().split(":")[0] + ":")


def test_unknown_type_has_hint():
    text = replace_once(SMALL, "{type: orifice, from: top", "{type: orifce, from: top")
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text)
    issue = issues_of(info)["edges.o1.type"]
    assert "orifce" in issue.message
    assert issue.hint == "did you mean 'orifice'?"
    assert issue.line == line_of(text, "orifce")


def test_duplicate_key_names_both_lines():
    text = replace_once(SMALL, "  bulk_modulus: 1500 MPa\n", "  bulk_modulus: 1500 MPa\n  density: 900 kg/m^3\n")
    first = line_of(text, "density: 870")
    second = line_of(text, "density: 900")
    assert second > first
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text, file="dup.yaml")
    (issue,) = info.value.issues
    assert issue.line == second
    assert "duplicate key 'density'" in issue.message
    assert f"first at line {first}" in issue.message
    assert f"dup.yaml:{second}:" in str(info.value)


def test_duplicate_element_name_is_an_error():
    text = replace_once(SMALL, "  o2: {type: orifice", "  o1: {type: orifice")
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text)
    assert "duplicate key 'o1'" in info.value.first.message
    assert info.value.first.line == line_of(text, "  o1: {type: orifice, from: mid")


def test_missing_required_key():
    text = replace_once(SMALL, " bore: 30 mm,", "")
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text)
    (issue,) = info.value.issues
    assert issue.path == "cylinders.ram.bore"
    assert issue.message == "missing required key"
    assert "bore:" in issue.hint
    assert issue.line == line_of(text, "  ram: {corner")


def test_missing_required_section():
    text = SMALL.replace("initial:\n  pressure: 2 MPa\n", "")
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text)
    assert [i.path for i in info.value.issues] == ["initial"]
    assert "missing" in info.value.first.message


def test_several_errors_are_reported_together():
    text = SMALL
    text = replace_once(text, "  viscosity: 0.05 Pa*s", "  viscosty: 0.05 Pa*s")  # unknown + missing
    text = replace_once(text, "mass: 700 kg", "mass: 700 m")  # unit
    text = replace_once(text, " stroke: 200 mm", "")  # missing required
    text = replace_once(text, "precharge_volume: 200 ml", "precharge_volume: -200 ml")  # out of range
    text = replace_once(text, "side: top", "side: middle")  # bad choice
    with pytest.raises(CircuitError) as info:
        hisnet.loads(text)
    err = info.value
    assert isinstance(err, SchemaError)  # mixed kinds: a schema error
    assert len(err.issues) > 1
    by_path = {i.path: i for i in err.issues}
    assert {
        "fluid.viscosty",
        "fluid.viscosity",
        "vehicle.body.mass",
        "cylinders.ram.stroke",
        "nodes.acc.precharge_volume",
        "nodes.top.side",
    } <= set(by_path)
    assert by_path["vehicle.body.mass"].kind == "unit"
    assert by_path["vehicle.body.mass"].line == line_of(text, "mass: 700 m")
    assert by_path["nodes.acc.precharge_volume"].kind == "value"
    assert by_path["nodes.acc.precharge_volume"].line == line_of(text, "-200 ml")
    assert by_path["nodes.top.side"].line == line_of(text, "side: middle")
    # each issue is one block of the message
    assert str(err).count("error[") == len(err.issues)


def test_not_yaml_reports_line():
    text = replace_once(SMALL, "  mid: {type: junction, volume: 2 ml}", "  mid: {type: junction, volume: 2 ml")
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text)
    assert "not valid YAML" in info.value.first.message
    assert info.value.first.line is not None


# -- merge keys -----------------------------------------------------------------------------------
MERGE = SMALL.replace(
    "edges:\n",
    """\
templates:
  hole: &hole {diameter: 1 mm, discharge_coefficient: 0.6}
edges:
""",
).replace(
    "  o1: {type: orifice, from: top, to: mid, diameter: 1 mm}\n"
    "  o2: {type: orifice, from: mid, to: acc, diameter: 1 mm}\n",
    "  o1: {type: orifice, from: top, to: mid, <<: *hole}\n"
    "  o2: {type: orifice, <<: *hole, from: mid, to: acc, diameter: 2 mm}\n"
    "  o3: {diameter: 3 mm, type: orifice, from: top, to: acc, <<: *hole}\n",
)


def test_merge_keys_with_explicit_overrides():
    c = hisnet.loads(MERGE)
    e = c.edges
    assert e["o1"]["diameter"] == pytest.approx(1e-3)
    assert e["o1"]["discharge_coefficient"] == pytest.approx(0.6)
    # an explicit key wins over the merged one, whether written before or after `<<`
    assert e["o2"]["diameter"] == pytest.approx(2e-3)
    assert e["o3"]["diameter"] == pytest.approx(3e-3)
    assert e["o2"]["discharge_coefficient"] == pytest.approx(0.6)
    assert e["o3"]["discharge_coefficient"] == pytest.approx(0.6)
    # an explicit key overriding a merged one is not a duplicate, two explicit ones are
    bad = MERGE.replace("diameter: 2 mm}", "diameter: 2 mm, from: top}")
    with pytest.raises(SchemaError, match="duplicate key 'from'"):
        hisnet.loads(bad)


def test_halfcar_merge_keys_give_asymmetric_spools():
    c = hisnet.loads(HALFCAR_TEXT)
    for name in ("v_left_top", "v_right_bottom", "v_right_top", "v_left_bottom"):
        e = c.edges[name]
        assert e["bleed_diameter"] == pytest.approx(1.0e-3)
        assert e["forward"]["cracking_pressure"] == pytest.approx(0.4e6)
        assert e["reverse"]["cracking_pressure"] == pytest.approx(0.5e6)
        assert e["reverse"]["spool_diameter"] == pytest.approx(8e-3)  # merged from the base spool
        assert e["forward"]["max_lift"] == pytest.approx(3e-3)  # its own key wins over the merged one
        assert e["reverse"]["max_lift"] == pytest.approx(1.5e-3)
    for name in ("v_acc1", "v_acc2"):
        e = c.edges[name]
        assert e["bleed_diameter"] == pytest.approx(1.5e-3)
        assert e["forward"]["cracking_pressure"] == pytest.approx(0.3e6)
        assert e["reverse"]["cracking_pressure"] == pytest.approx(0.3e6)
        assert e["forward"]["spring_stiffness"] == pytest.approx(20e3)  # the base spool's, not the chambers' 9 kN/m
        assert e["forward"]["spring_stiffness"] == pytest.approx(20e3)
    assert c.edges["line_2b"]["wall_modulus"] == pytest.approx(210e9)
    assert c.edges["line_2b"]["length"] == pytest.approx(1.5)


def test_unknown_key_from_a_template_is_reported_at_the_template():
    text = MERGE.replace("discharge_coefficient: 0.6}", "discharge_coeficient: 0.6}")
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text)
    by_path = issues_of(info)
    assert {"edges.o1.discharge_coeficient", "edges.o2.discharge_coeficient"} <= set(by_path)
    issue = by_path["edges.o1.discharge_coeficient"]
    assert issue.hint == "did you mean 'discharge_coefficient'?"
    assert issue.line == line_of(text, "hole: &hole")


def test_nested_merge_keeps_the_intermediate_override():
    text = SMALL.replace(
        "edges:\n",
        """\
templates:
  base_hole: &base_hole {diameter: 1 mm, discharge_coefficient: 0.6}
  big_hole: &big_hole {<<: *base_hole, diameter: 2 mm}
edges:
""",
    ).replace("to: mid, diameter: 1 mm}", "to: mid, <<: *big_hole}")
    c = hisnet.loads(text)
    assert c.raw["templates"]["big_hole"]["diameter"] == "2 mm"  # the template itself is right
    assert c.edges["o1"]["discharge_coefficient"] == pytest.approx(0.6)
    assert c.edges["o1"]["diameter"] == pytest.approx(2e-3)  # YAML: big_hole's own key wins


# -- overrides ------------------------------------------------------------------------------------
def test_override_changes_a_value():
    base = hisnet.loads(HALFCAR_TEXT)
    c = hisnet.loads(HALFCAR_TEXT, overrides={"nodes.acc1.precharge_pressure": "0.6 MPa"})
    assert base.nodes["acc1"]["precharge_pressure"] == pytest.approx(0.5e6)
    assert c.nodes["acc1"]["precharge_pressure"] == pytest.approx(0.6e6)
    assert c.nodes["acc2"]["precharge_pressure"] == pytest.approx(0.5e6)
    # the assembled accumulator follows: V_g(p_s) = V0*(p0/p_s)^(1/gamma)
    system = hisnet.assemble(c)
    acc = next(f for f in system.node_families if f.type_name == "accumulator")
    vg, _ = acc.gas_volume(np.full(2, 2.0e6))
    expected = 200e-6 * (np.array([0.6, 0.5]) / 2.0) ** (1 / 1.45)
    order = [acc.names.index("acc1"), acc.names.index("acc2")]
    assert vg[order] == pytest.approx(expected, rel=1e-12)
    # the original text is untouched by the override
    assert hisnet.loads(HALFCAR_TEXT).nodes["acc1"]["precharge_pressure"] == pytest.approx(0.5e6)


def test_override_of_a_scalar_section_and_new_key():
    c = hisnet.loads(SMALL, overrides={"initial.pressure": "3 MPa", "nodes.acc.gamma": 1.2})
    assert c.initial_pressure == pytest.approx(3e6)
    assert c.nodes["acc"]["gamma"] == pytest.approx(1.2)


def test_override_is_validated_like_the_file():
    with pytest.raises(UnitError) as info:
        hisnet.loads(SMALL, overrides={"nodes.acc.precharge_pressure": "0.6 ml"})
    assert info.value.first.path == "nodes.acc.precharge_pressure"
    assert "expected a pressure, got '0.6 ml'" in info.value.first.message
    with pytest.raises(SchemaError) as info:
        hisnet.loads(SMALL, overrides={"nodes.acx.precharge_pressure": "0.6 MPa"})
    assert "override path not found at 'acx'" in info.value.first.message


def test_a_switch_takes_true_or_false_and_nothing_else():
    text = SMALL + "solver:\n  trace_steps: yes please\n"
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text)
    issue = info.value.first
    assert issue.path == "solver.trace_steps" and issue.line == line_of(text, "trace_steps")
    assert issue.expected == "true or false" and "yes please" in issue.found
    assert hisnet.loads(SMALL + "solver:\n  trace_steps: true\n").solver["trace_steps"] is True
    assert hisnet.loads(SMALL).solver.get("trace_steps", False) is False


def test_override_through_an_anchor_changes_only_its_path():
    base = hisnet.loads(HALFCAR_TEXT)
    c = hisnet.loads(HALFCAR_TEXT, overrides={"edges.v_left_top.forward.cracking_pressure": "2 MPa"})
    assert c.edges["v_left_top"]["forward"]["cracking_pressure"] == pytest.approx(2e6)
    for other in ("v_right_bottom", "v_right_top", "v_left_bottom"):
        shared = base.edges[other]["forward"]["cracking_pressure"]
        assert shared != pytest.approx(2e6)
        assert c.edges[other]["forward"]["cracking_pressure"] == pytest.approx(shared), other


# -- topology (assemble) --------------------------------------------------------------------------
def test_edge_to_unknown_node():
    text = replace_once(SMALL, "from: mid, to: acc,", "from: mid, to: acc1,")
    c = hisnet.loads(text, file="t.yaml")
    with pytest.raises(TopologyError) as info:
        hisnet.assemble(c)
    by_path = issues_of(info)
    # the accumulator has lost its only edge: that is reported in the same error
    assert set(by_path) == {"edges.o2.to", "nodes.acc"}
    issue = by_path["edges.o2.to"]
    assert issue.kind == "topology"
    assert issue.path == "edges.o2.to"
    assert "acc1" in issue.message
    assert issue.hint == "did you mean 'acc'?"
    assert issue.line == line_of(text, "to: acc1")
    assert issue.column == issue.source_line.index("acc1") + 1
    assert issue.file == "t.yaml"


def test_edge_to_unknown_node_in_halfcar():
    text = replace_once(HALFCAR_TEXT, "to: j_acc1, length: 0.5 m", "to: j_ac1, length: 0.5 m")
    with pytest.raises(TopologyError) as info:
        hisnet.assemble(hisnet.loads(text))
    (issue,) = info.value.issues
    assert issue.path == "edges.line_1a.to"
    assert issue.hint == "did you mean 'j_acc1'?"
    assert issue.line == line_of(text, "to: j_ac1,")


def test_chamber_bound_to_missing_cylinder():
    text = replace_once(SMALL, "cylinder: ram,", "cylinder: rams,")
    with pytest.raises(TopologyError) as info:
        hisnet.assemble(hisnet.loads(text))
    (issue,) = info.value.issues
    assert issue.path == "nodes.top.cylinder"
    assert "missing cylinder 'rams'" in issue.message
    assert issue.hint == "did you mean 'ram'?"
    assert issue.line == line_of(text, "cylinder: rams")


def test_zero_volume_junction_between_two_orifices():
    text = replace_once(SMALL, "mid: {type: junction, volume: 2 ml}", "mid: {type: junction}")
    with pytest.raises(TopologyError) as info:
        hisnet.assemble(hisnet.loads(text))
    (issue,) = info.value.issues
    assert issue.path == "nodes.mid"
    assert "no fluid volume" in issue.message
    assert "compliance" in issue.message
    assert issue.line == line_of(text, "mid: {type: junction}")
    # a zero-volume junction at a pipe end is fine: the pipe gives it half a segment of volume
    piped = text.replace(
        "o1: {type: orifice, from: top, to: mid, diameter: 1 mm}",
        "o1: {type: pipe, from: top, to: mid, length: 1 m, inner_diameter: 7 mm, wall_thickness: 2 mm, "
        "wall_modulus: 210 GPa}",
    )
    system = hisnet.assemble(hisnet.loads(piped))
    mid = system.node_names.index("mid")
    area = np.pi * 0.007**2 / 4
    assert system.v_rigid[mid] == pytest.approx(area * 1.0 / 4 / 2)  # 4 segments, half of one


def test_node_with_no_edges():
    text = replace_once(
        SMALL,
        "  mid: {type: junction, volume: 2 ml}\n",
        "  mid: {type: junction, volume: 2 ml}\n  spare: {type: junction, volume: 1 ml}\n",
    )
    with pytest.raises(TopologyError) as info:
        hisnet.assemble(hisnet.loads(text))
    (issue,) = info.value.issues
    assert issue.path == "nodes.spare"
    assert "no edges" in issue.message
    assert issue.line == line_of(text, "spare:")


def test_topology_errors_are_reported_together():
    text = replace_once(SMALL, "cylinder: ram,", "cylinder: rams,")
    text = replace_once(text, "from: mid, to: acc,", "from: mid, to: acx,")
    text = replace_once(text, "corner: left,", "corner: lft,")
    with pytest.raises(TopologyError) as info:
        hisnet.assemble(hisnet.loads(text))
    paths = {i.path for i in info.value.issues}
    assert {"nodes.top.cylinder", "edges.o2.to", "cylinders.ram.corner"} <= paths
    # the accumulator lost its only edge, so it is reported too
    assert "nodes.acc" in paths


def test_edge_from_a_node_to_itself():
    text = replace_once(SMALL, "from: mid, to: acc,", "from: mid, to: mid,")
    text = replace_once(text, "  acc: {type: accumulator, precharge_pressure: 0.5 MPa, precharge_volume: 200 ml}\n", "")
    with pytest.raises(TopologyError) as info:
        hisnet.assemble(hisnet.loads(text))
    assert any(i.path == "edges.o2.to" and "itself" in i.message for i in info.value.issues)
