"""Scenarios: road profiles against their closed forms, the pieces and breakpoints the solver relies
on, and the loader's reading of ``scenarios.<name>.road`` (units, unknown keys, unknown corners)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import hisnet
from hisnet.errors import SchemaError, UnitError
from hisnet.input.scenarios import FlowHistory, Load, RoadProfile, Scenario

CORNERS = ["front_left", "front_right", "rear_left", "rear_right"]

# A vehicle with no hydraulics: four Table 1 corners under a 1400 kg body.
MECHANICS = """\
name: four_corners
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1400 MPa}
vehicle:
  body: {mass: 1400 kg, roll_inertia: 500 kg*m^2, pitch_inertia: 2000 kg*m^2}
  corners:
    front_left: &c {x: 1.3 m, y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m,
                    tyre_damping: 3000 N*s/m, spring_stiffness: 20 kN/m, strut_damping: 4000 N*s/m}
    front_right: {<<: *c, y: -0.75 m}
    rear_left: {<<: *c, x: -1.3 m}
    rear_right: {<<: *c, x: -1.3 m, y: -0.75 m}
initial: {pressure: 2 MPa}
scenarios:
  lift:
    end_time: 2.5 s
    output_interval: 5 ms
    road:
      front_left: {kind: ramp, height: 3 cm, start: 0.1 s, duration: 0.3 s}
      front_right: {kind: ramp, height: 30 mm, start: 0.1 s, duration: 0.3 s}
      rear_left: {kind: ramp, height: 0.03 m, start: 0.1 s, duration: 0.3 s}
      rear_right:
        - {kind: ramp, height: 3 cm, start: 0.1 s, duration: 0.3 s}
        - {kind: bump, height: -1 cm, start: 0.5 s, duration: 0.2 s}
"""


def line_of(text: str, needle: str) -> int:
    for k, line in enumerate(text.splitlines(), start=1):
        if needle in line:
            return k
    raise AssertionError(f"{needle!r} not in text")


# -- profiles --------------------------------------------------------------------------------------
def test_ramp_is_a_raised_cosine_from_zero_to_its_height():
    r = RoadProfile("ramp", 0.03, start=0.1, duration=0.3)
    assert r(0.05) == (0.0, 0.0)
    assert r(0.1)[0] == pytest.approx(0.0, abs=1e-15)
    z, zd = r(0.25)  # midway: half the height at the largest speed h*pi/(2*d)
    assert z == pytest.approx(0.015, rel=1e-12)
    assert zd == pytest.approx(0.03 * math.pi / 0.6, rel=1e-12)
    assert r(0.1 + 0.3 * 0.25)[0] == pytest.approx(0.03 * (1 - math.cos(math.pi / 4)) / 2, rel=1e-12)
    assert r(0.4) == (0.03, 0.0)
    assert r(2.0) == (0.03, 0.0)


def test_bump_rises_and_returns_to_the_road():
    b = RoadProfile("bump", -0.01, start=0.5, duration=0.2)
    assert b(0.6)[0] == pytest.approx(-0.01, rel=1e-12)  # lowest at mid-bump
    assert b(0.6)[1] == pytest.approx(0.0, abs=1e-12)
    assert b(0.55)[1] == pytest.approx(-0.01 * math.pi / 0.2, rel=1e-12)
    assert b(0.7) == (0.0, 0.0)
    assert b(0.4) == (0.0, 0.0)


@pytest.mark.parametrize("kind", ["ramp", "bump"])
def test_velocity_is_the_derivative_and_both_are_continuous(kind):
    p = RoadProfile(kind, 0.02, start=0.2, duration=0.25)
    t = np.linspace(0.21, 0.44, 47)
    h = 1e-6
    numeric = np.array([(p(tk + h)[0] - p(tk - h)[0]) / (2 * h) for tk in t])
    analytic = np.array([p(tk)[1] for tk in t])
    np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-9)
    for edge in p.breakpoints():  # C1: value and velocity agree on both sides of each end
        before, after = p(edge - 1e-9), p(edge + 1e-9)
        assert after[0] == pytest.approx(before[0], abs=1e-10)
        assert after[1] == pytest.approx(before[1], abs=1e-6)


def test_piece_decides_which_formula_applies_at_a_breakpoint():
    """A segment [0.1, 0.4] of a ramp asks with its midpoint: at t = 0.4 it still sees the cosine
    (which has reached the height with zero speed); a segment ending at 0.1 sees the flat road."""
    r = RoadProfile("ramp", 0.03, start=0.1, duration=0.3)
    assert r(0.1, piece=0.05) == (0.0, 0.0)
    z, zd = r(0.4, piece=0.25)
    assert z == pytest.approx(0.03, rel=1e-12) and zd == pytest.approx(0.0, abs=1e-12)
    # a step evaluated slightly past the segment's end keeps its own piece, clipped to its range
    assert r(0.4000001, piece=0.25)[0] == pytest.approx(0.03, rel=1e-12)
    assert r(0.0999999, piece=0.25) == pytest.approx((0.0, 0.0), abs=1e-12)


# -- scenario --------------------------------------------------------------------------------------
def test_road_input_is_none_without_a_road_and_ordered_by_corner_with_one():
    assert Scenario("flat", end_time=1.0).road_input(0.3, CORNERS) is None
    sc = Scenario(
        "twist",
        end_time=1.0,
        road={
            "rear_right": [RoadProfile("ramp", 0.03, 0.1, 0.3), RoadProfile("bump", 0.01, 0.2, 0.1)],
            "front_left": [RoadProfile("ramp", -0.02, 0.1, 0.3)],
        },
    )
    z, zd = sc.road_input(0.25, CORNERS)
    assert z.shape == zd.shape == (4,)
    assert z[1] == z[2] == 0.0 and zd[1] == zd[2] == 0.0  # not named: flat road
    assert z[0] == pytest.approx(-0.01, rel=1e-12)
    assert z[3] == pytest.approx(0.015 + 0.01, rel=1e-12)  # the two profiles add up
    assert zd[3] == pytest.approx(0.03 * math.pi / 0.6 + 0.0, abs=1e-12)  # mid-bump: zero speed
    z, _ = sc.road_input(0.25, ["rear_right", "front_left"])  # the order asked for
    assert z == pytest.approx([0.025, -0.01], rel=1e-12)


def test_breakpoints_include_ramp_ends_inside_the_run():
    sc = Scenario(
        "mixed",
        end_time=0.5,
        loads=[Load("roll_moment", 1e3, 0.1, 0.01)],
        flows={"feed": FlowHistory(1e-5, start=0.05, stop=0.3)},
        road={"front_left": [RoadProfile("ramp", 0.03, 0.2, 0.2)], "rear_left": [RoadProfile("bump", 0.01, 0.45, 0.1)]},
    )
    assert sc.breakpoints() == pytest.approx([0.05, 0.1, 0.11, 0.2, 0.3, 0.4, 0.45])


def test_generalised_loads_put_each_kind_on_its_degree_of_freedom():
    sc = Scenario(
        "all",
        end_time=1.0,
        loads=[
            Load("bounce_force", -100e3, 0.1, 0.01),
            Load("roll_moment", 100e3, 0.1, 0.01),
            Load("pitch_moment", 50e3, 0.2, 0.01),
        ],
    )
    assert sc.generalised_loads(0.105, 7)[:3] == pytest.approx([-100e3, 100e3, 0.0])
    assert sc.generalised_loads(0.205, 7)[:3] == pytest.approx([0.0, 0.0, 50e3])
    assert not sc.generalised_loads(0.11, 7).any()  # the pulse has ended


def test_start_inputs_are_what_the_first_segment_sees_at_t_0():
    """The inputs a steady start holds: a pulse and a flow that begin at 0 are on, a pulse that
    begins later is off, and a ramp starting at 0 is at the foot of its rise, at rest."""
    sc = Scenario(
        "from_zero",
        end_time=1.0,
        loads=[Load("roll_moment", 2e3, 0.0, 0.5), Load("bounce_force", 1e3, 0.2, 0.1)],
        flows={"feed": FlowHistory(1e-5, start=0.0, stop=0.3)},
        road={"front_left": [RoadProfile("ramp", 0.03, 0.0, 0.2)]},
    )
    f, q, (z, zd) = sc.start_inputs(7, ["feed", "other"], CORNERS)
    assert f[:3] == pytest.approx([0.0, 2e3, 0.0])
    assert q == pytest.approx([1e-5, 0.0])
    assert z == pytest.approx(np.zeros(4), abs=1e-15) and zd == pytest.approx(np.zeros(4), abs=1e-15)
    assert Scenario("flat", end_time=1.0).start_inputs(7, [], CORNERS)[2] is None


def test_start_is_rest_by_default_and_steady_is_read_with_its_line():
    c = hisnet.loads(MECHANICS, file="mech.yaml")
    assert c.scenario("lift").start == "rest"
    text = MECHANICS.replace("    output_interval: 5 ms\n", "    output_interval: 5 ms\n    start: steady\n")
    sc = hisnet.loads(text, file="mech.yaml").scenario("lift")
    line = line_of(text, "start: steady")
    assert sc.start == "steady" and sc.start_mark == (line, 12)


def test_an_unknown_start_names_the_two_starts():
    text = MECHANICS.replace("    output_interval: 5 ms\n", "    output_interval: 5 ms\n    start: moving\n")
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text, file="mech.yaml")
    issue = next(i for i in info.value.issues if i.path == "scenarios.lift.start")
    assert issue.line == line_of(text, "start: moving")
    assert "rest" in issue.format() and "steady" in issue.format()


# -- loader ----------------------------------------------------------------------------------------
def test_loader_reads_road_profiles_in_si():
    c = hisnet.loads(MECHANICS)
    road = c.scenario("lift").road
    assert set(road) == set(CORNERS)
    for corner in ("front_left", "front_right", "rear_left"):
        (p,) = road[corner]
        assert (p.kind, p.height, p.start, p.duration) == ("ramp", pytest.approx(0.03), 0.1, pytest.approx(0.3))
    ramp, bump = road["rear_right"]
    assert bump.kind == "bump" and bump.height == pytest.approx(-0.01) and bump.duration == pytest.approx(0.2)
    assert c.scenario("lift").breakpoints() == pytest.approx([0.1, 0.4, 0.5, 0.7])


def test_road_profile_defaults():
    text = MECHANICS.replace(
        "front_left: {kind: ramp, height: 3 cm, start: 0.1 s, duration: 0.3 s}",
        "front_left: {kind: bump, height: 3 cm, duration: 0.3 s}",
    )
    (p,) = hisnet.loads(text).scenario("lift").road["front_left"]
    assert p.start == 0.0


def test_unknown_corner_is_an_error_naming_its_yaml_path_and_line():
    text = MECHANICS.replace("      front_right: {kind: ramp", "      front_rigth: {kind: ramp")
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text, file="four.yaml")
    (issue,) = info.value.issues
    assert issue.path == "scenarios.lift.road.front_rigth"
    assert "no corner named 'front_rigth'" in issue.message
    assert issue.hint == "did you mean 'front_right'?"
    assert issue.line == line_of(text, "front_rigth:")
    assert issue.file == "four.yaml"
    assert "four.yaml:" in str(info.value)


@pytest.mark.parametrize(
    ("old", "new", "path", "cls", "message"),
    [
        ("height: 30 mm,", "height: 30 kPa,", "scenarios.lift.road.front_right.height", UnitError, "expected a length"),
        ("height: 30 mm,", "hieght: 30 mm,", "scenarios.lift.road.front_right.hieght", SchemaError, "unknown key"),
        ("{kind: ramp, height: 30 mm", "{kind: rampe, height: 30 mm", "scenarios.lift.road.front_right.kind",
         SchemaError, "expected one of ramp, bump"),
        ("duration: 0.2 s}", "duration: 0 s}", "scenarios.lift.road.rear_right[1].duration", SchemaError,
         "out of range"),
        ("{kind: ramp, height: 0.03 m, start: 0.1 s, duration: 0.3 s}", "0.03 m",
         "scenarios.lift.road.rear_left", SchemaError, "expected a road profile mapping"),
    ],
)  # fmt: skip
def test_bad_road_profiles_are_reported_with_their_path(old, new, path, cls, message):
    text = MECHANICS.replace(old, new, 1)
    assert text != MECHANICS
    with pytest.raises(cls) as info:
        hisnet.loads(text)
    by_path = {i.path: i for i in info.value.issues}
    assert path in by_path, list(by_path)
    assert message in by_path[path].message
    assert by_path[path].line == line_of(text, new.split(",")[0].strip("{"))


def test_road_must_be_a_mapping_of_corners():
    text = MECHANICS.replace("    road:\n      front_left:", "    road: [front_left]\n    unused:\n      front_left:")
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text)
    paths = {i.path for i in info.value.issues}
    assert "scenarios.lift.road" in paths
    assert "scenarios.lift.unused" in paths  # and the other problems of the file in the same error


def test_missing_height_and_bad_corner_are_reported_together():
    text = MECHANICS.replace("height: 3 cm, start: 0.1 s, duration: 0.3 s}", "start: 0.1 s, duration: 0.3 s}", 1)
    text = text.replace("      rear_left: {", "      rear_lft: {")
    with pytest.raises(SchemaError) as info:
        hisnet.loads(text)
    paths = {i.path for i in info.value.issues}
    assert {"scenarios.lift.road.front_left.height", "scenarios.lift.road.rear_lft"} <= paths


# -- through the solver ------------------------------------------------------------------------------
def test_raised_road_lifts_the_car_by_the_ramp_height():
    """Positive height raises the tyre contact: with all four corners ramped up by 3 cm, the
    car ends 3 cm higher, level, with no spring or tyre force left; the rear-right bump leaves no
    trace; the integration restarts at each profile end."""
    c = hisnet.loads(MECHANICS)
    system = hisnet.assemble(c)
    r = hisnet.simulate(system, c.scenario("lift"))
    assert r.success
    assert r.solver["segments"] == 5  # [0, .1], [.1, .4], [.4, .5], [.5, .7], [.7, 2.5]
    for ch in ["body.bounce"] + [f"wheel.{k}.z" for k in CORNERS]:
        assert r[ch][-1] == pytest.approx(0.03, abs=2e-4), ch
        assert r[ch][r.time < 0.1] == pytest.approx(0.0, abs=1e-12), ch
    assert abs(r["body.roll"][-1]) < 1e-4 and abs(r["body.pitch"][-1]) < 1e-4
    # during the bump the rear right wheel dips below the others
    i = np.searchsorted(r.time, 0.6)
    assert r["wheel.rear_right.z"][i] < r["wheel.front_left.z"][i] - 5e-3


@pytest.mark.parametrize(
    ("old", "new", "path"),
    [
        ("    end_time: 2.5 s\n", "", "scenarios.lift.end_time"),
        ("    road:\n", "    loads:\n      - {kind: roll_moment, duration: 0.01 s}\n    road:\n",
         "scenarios.lift.loads[0].value"),
        ("    road:\n", "    flows:\n      feed: {start: 0 s}\n    road:\n", "scenarios.lift.flows.feed.flow"),
    ],
)  # fmt: skip
def test_a_missing_required_key_is_an_error_not_a_crash(old, new, path):
    with pytest.raises(SchemaError) as info:
        hisnet.loads(MECHANICS.replace(old, new, 1))
    issue = {i.path: i for i in info.value.issues}[path]
    assert issue.message == "missing required key"
