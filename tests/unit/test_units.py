"""Quantity strings to SI floats (hisnet.input.units.to_si) and unit errors reported by the loader.

Expected values are hand conversions (1 mm = 1e-3 m, 1 ml = 1e-6 m^3, 1 deg = pi/180 rad, ...),
never the code's own output.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import hisnet
from hisnet.errors import UnitError
from hisnet.input.units import QuantityError, to_si

HALFCAR = Path(__file__).resolve().parents[2] / "circuits" / "halfcar.yaml"


@pytest.mark.parametrize(
    ("text", "dimension", "expected"),
    [
        ("7.07 mm", "length", 7.07e-3),
        ("0.75 m", "length", 0.75),
        ("20 kN/m", "stiffness", 20.0e3),
        ("200 ml", "volume", 200.0e-6),
        ("0.5 l", "volume", 0.5e-3),
        ("0.05 Pa*s", "viscosity", 0.05),
        ("124 kN*m/rad", "angular_stiffness", 124.0e3),
        ("105 deg", "angle", 105.0 * math.pi / 180.0),
        ("1400 MPa", "pressure", 1.4e9),
        ("1.2 bar", "pressure", 1.2e5),
        ("210 GPa", "pressure", 2.1e11),
        ("870 kg/m^3", "density", 870.0),
        ("250 kg*m^2", "inertia", 250.0),
        ("3000 N*s/m", "damping", 3000.0),
        ("5 g", "mass", 5.0e-3),
        ("50 kN*m", "moment", 50.0e3),
        ("20 kN", "force", 20.0e3),
        ("38 mm^2", "area", 38.0e-6),
        ("1 ms", "time", 1.0e-3),
        ("12 l/min", "flow", 12.0e-3 / 60.0),
        ("36 km/h", "velocity", 10.0),
        ("0.002", "dimensionless", 0.002),
    ],
)
def test_to_si_converts_to_si(text, dimension, expected):
    assert to_si(text, dimension) == pytest.approx(expected, rel=1e-12)


def test_plain_numbers_for_dimensionless_and_zero():
    assert to_si(6, "dimensionless") == 6.0
    assert to_si(1.45, "dimensionless") == 1.45
    # zero needs no unit, whatever the dimension
    assert to_si(0, "length") == 0.0
    assert to_si(0.0, "pressure") == 0.0


@pytest.mark.parametrize(
    ("text", "dimension", "expected_name", "found_name"),
    [
        ("20 kN", "stiffness", "force/length", "a force"),
        ("1.2 bar", "length", "a length", "a pressure"),
        ("200 ml", "pressure", "a pressure", "a volume"),
        ("700 m", "mass", "a mass", "a length"),
        ("1 m", "angle", "an angle", "a length"),
        ("3000 N*s/m", "stiffness", "force/length", "force/velocity"),
    ],
)
def test_wrong_dimension_names_expected_and_found(text, dimension, expected_name, found_name):
    with pytest.raises(QuantityError) as info:
        to_si(text, dimension)
    msg = str(info.value)
    assert f"expected {expected_name}" in msg
    assert f"'{text}'" in msg
    assert found_name in msg
    assert info.value.found_dimension == found_name


@pytest.mark.parametrize("dimension", ["length", "pressure", "stiffness", "volume", "angle"])
@pytest.mark.parametrize("value", [5, 2.5, -1])
def test_bare_number_refused_for_dimensional_quantity(value, dimension):
    with pytest.raises(QuantityError, match="bare number"):
        to_si(value, dimension)


@pytest.mark.parametrize("dimension", ["length", "pressure", "volume"])
def test_number_written_as_string_refused_for_dimensional_quantity(dimension):
    with pytest.raises(QuantityError, match="a plain number"):
        to_si("0.002", dimension)


@pytest.mark.parametrize("value", [True, None, [1, "mm"], {"value": 1}])
def test_non_quantity_values_refused(value):
    with pytest.raises(QuantityError):
        to_si(value, "length")


@pytest.mark.parametrize("text", ["seven mm", "1 mmm", "3 +* m"])
def test_unparsable_string_refused(text):
    with pytest.raises(QuantityError):
        to_si(text, "length")


# -- through the loader ---------------------------------------------------------------------------
def _line_of(text: str, needle: str, start_after: str | None = None) -> int:
    """1-based number of the first line containing ``needle`` (after the line with ``start_after``)."""
    lines = text.splitlines()
    first = 0
    if start_after is not None:
        first = next(i for i, ln in enumerate(lines) if start_after in ln) + 1
    return next(i for i in range(first, len(lines)) if needle in lines[i]) + 1


def test_loader_reports_wrong_dimension_with_path_and_line():
    text = HALFCAR.read_text()
    old = "spring_stiffness: 20 kN/m  # [T1]"
    assert old in text
    bad = text.replace(old, "spring_stiffness: 20 kN     # [T1]", 1)  # the left corner comes first
    with pytest.raises(UnitError) as info:
        hisnet.loads(bad, file="halfcar.yaml")
    issues = info.value.issues
    assert len(issues) == 1
    issue = issues[0]
    assert issue.kind == "unit"
    assert issue.path == "vehicle.corners.left.spring_stiffness"
    assert issue.line == _line_of(bad, "spring_stiffness: 20 kN ", start_after="    left:")
    assert issue.file == "halfcar.yaml"
    assert "expected force/length, got '20 kN'" in issue.message
    assert issue.expected == "force/length"
    assert "20 kN" in issue.found
    assert issue.hint is not None and "kN/m" in issue.hint
    # the column points at the value, and the formatted error quotes the offending line
    assert issue.column == issue.source_line.index("20 kN") + 1
    assert "halfcar.yaml:" in str(info.value) and "20 kN" in str(info.value)


def test_loader_reports_every_unit_error_with_its_own_path():
    text = HALFCAR.read_text()
    bad = text.replace("mass: 700 kg ", "mass: 700 m ", 1).replace("bore: 28 mm ", "bore: 28 MPa ", 1)
    with pytest.raises(UnitError) as info:
        hisnet.loads(bad)
    by_path = {i.path: i for i in info.value.issues}
    assert set(by_path) == {"vehicle.body.mass", "cylinders.left.bore"}
    assert "expected a mass, got '700 m'" in by_path["vehicle.body.mass"].message
    assert by_path["vehicle.body.mass"].line == _line_of(bad, "mass: 700 m ")
    assert "expected a length, got '28 MPa'" in by_path["cylinders.left.bore"].message
    assert by_path["cylinders.left.bore"].line == _line_of(bad, "bore: 28 MPa")


def test_loader_refuses_bare_number_for_a_dimensional_key():
    text = HALFCAR.read_text()
    bad = text.replace("y: 0.75 m ", "y: 0.75 ", 1)
    with pytest.raises(UnitError) as info:
        hisnet.loads(bad)
    (issue,) = info.value.issues
    assert issue.path == "vehicle.corners.left.y"
    assert "bare number" in issue.message


def test_loader_converts_halfcar_values_to_si():
    c = hisnet.load(HALFCAR)
    assert c.edges["line_1a"]["inner_diameter"] == pytest.approx(7.07e-3)
    assert c.corners["left"]["spring_stiffness"] == pytest.approx(20.0e3)
    assert c.nodes["acc1"]["precharge_volume"] == pytest.approx(200.0e-6)
    assert c.fluid.viscosity == pytest.approx(0.05)
    assert c.initial_pressure == pytest.approx(2.0e6)
    assert c.scenarios["roll_50kNm"].loads[0].value == pytest.approx(50.0e3)
