"""Study files (hisnet.studies): variants of a grid and of a Latin hypercube, and the errors of a bad
study, each with its line and YAML path. Nothing here runs a simulation."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pytest

from hisnet import studies as sweep
from hisnet.errors import CircuitError, SolveError, UnitError
from hisnet.input.units import to_si
from hisnet.results import Result

ROOT = Path(__file__).resolve().parents[2]
HALFCAR = ROOT / "circuits" / "halfcar.yaml"

BASE = f"""\
circuit: {HALFCAR}
scenario: roll_50kNm
end_time: 0.2 s
parameters:
  nodes.acc1.precharge_pressure:
    values: [0.3 MPa, 500 kPa, 0.7 MPa]
    also: [nodes.acc2.precharge_pressure]
  cylinders.left.bore: {{from: 26 mm, to: 34 mm, steps: 3}}
figures:
  - peak: body.roll
  - max: node.right_top.p
"""


def write(tmp_path: Path, text: str, name: str = "study.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def test_grid_is_every_combination_first_parameter_slowest(tmp_path):
    study = sweep.load_study(write(tmp_path, BASE))
    assert study.design == "grid"
    assert len(study.variants) == 9
    pressures = [v.si["nodes.acc1.precharge_pressure"] for v in study.variants]
    bores = [v.si["cylinders.left.bore"] for v in study.variants]
    assert pressures == [3e5] * 3 + [5e5] * 3 + [7e5] * 3
    assert bores[:3] == pytest.approx([0.026, 0.030, 0.034], rel=1e-12)
    # the ends exactly as the loader reads "26 mm" and "34 mm"
    assert bores[0] == to_si("26 mm", "length") and bores[2] == to_si("34 mm", "length")
    # a list value goes to the loader as written, a range value in SI; `also` gets the same value
    v = study.variants[4]
    assert v.overrides(study.parameters) == {
        "nodes.acc1.precharge_pressure": "500 kPa",
        "nodes.acc2.precharge_pressure": "500 kPa",
        "cylinders.left.bore": f"{bores[4]!r} m",
    }
    assert len({v.id for v in study.variants}) == 9
    assert [v.index for v in study.variants] == list(range(9))
    assert study.columns()[:4] == ["id", "variant", "nodes.acc1.precharge_pressure [Pa]", "cylinders.left.bore [m]"]
    assert study.columns()[4:8] == [
        "peak |body.roll| [rad]",
        "peak |body.roll| time [s]",
        "max node.right_top.p [Pa]",
        "max node.right_top.p time [s]",
    ]
    assert study.columns()[-3:] == ["status", "failure", "wall_s"]


def test_variant_id_depends_on_the_si_values_only(tmp_path):
    a = sweep.load_study(write(tmp_path, BASE, "a.yaml"))
    text = BASE.replace("500 kPa", "0.5 MPa").replace("end_time", "# a comment\nend_time")
    b = sweep.load_study(write(tmp_path, text, "b.yaml"))
    assert [v.id for v in a.variants] == [v.id for v in b.variants]
    assert a.sha256 == b.sha256  # comments and spelling of a unit do not make another study
    c = sweep.load_study(write(tmp_path, BASE.replace("0.7 MPa", "0.8 MPa"), "c.yaml"))
    assert c.sha256 != a.sha256
    assert c.variants[0].id == a.variants[0].id and c.variants[-1].id != a.variants[-1].id


def test_latin_hypercube_is_stratified_seeded_and_inside_the_ranges(tmp_path):
    text = f"""\
circuit: {HALFCAR}
scenario: roll_50kNm
latin_hypercube: {{samples: 20, seed: 3}}
parameters:
  nodes.acc1.precharge_pressure: {{from: 0.3 MPa, to: 1.2 MPa}}
  edges.line_1a.segments: {{from: 2, to: 6}}
  solver.method: [Radau, BDF]
figures:
  - peak: body.roll
"""
    study = sweep.load_study(write(tmp_path, text))
    again = sweep.load_study(write(tmp_path, text, "again.yaml"))
    assert [v.values for v in study.variants] == [v.values for v in again.variants]
    assert len(study.variants) == 20
    p = np.array([v.si["nodes.acc1.precharge_pressure"] for v in study.variants])
    assert p.min() >= 3e5 and p.max() <= 1.2e6
    strata = np.floor((p - 3e5) / 9e5 * 20).astype(int)
    assert sorted(strata) == list(range(20))  # one sample in each twentieth of the range
    segments = [v.values["edges.line_1a.segments"] for v in study.variants]
    assert all(isinstance(s, int) and 2 <= s <= 6 for s in segments)  # integers stay integers
    methods = [v.values["solver.method"] for v in study.variants]
    assert methods.count("Radau") == methods.count("BDF") == 10
    assert "solver.method" in study.columns()  # a name has no unit


def test_shipped_studies_load():
    grid = sweep.load_study(ROOT / "circuits" / "studies" / "halfcar_sweep.yaml")
    assert grid.design == "grid" and len(grid.variants) >= 8
    lhs = sweep.load_study(ROOT / "circuits" / "studies" / "halfcar_lhs.yaml")
    assert lhs.design == "latin_hypercube" and len(lhs.variants) >= 50
    assert not grid.warnings and not lhs.warnings


def test_a_value_the_circuit_rejects_is_a_warning_not_an_error(tmp_path):
    study = sweep.load_study(write(tmp_path, BASE.replace("0.7 MPa", "-1 MPa")))
    assert len(study.variants) == 9
    assert len(study.warnings) == 1
    assert "nodes.acc1.precharge_pressure = '-1 MPa'" in study.warnings[0] and "will fail" in study.warnings[0]


# (replace this, with that) in BASE -> (YAML path, line holding, kind, text in message or hint)
ERRORS = {
    "unknown top key": (
        ("figures:", "figurs:"),
        ("figurs", "figurs:", "schema", "did you mean 'figures'?"),
    ),
    "path through a missing key": (
        ("nodes.acc1.precharge_pressure:", "nodes.acc9.precharge_pressure:"),
        ("parameters.nodes.acc9.precharge_pressure", "nodes.acc9", "schema", "did you mean 'acc"),
    ),
    "misspelt last key": (
        ("nodes.acc1.precharge_pressure:", "nodes.acc1.precharge_presure:"),
        ("parameters.nodes.acc1.precharge_presure.values[0]", "values:", "schema", "did you mean 'precharge_pressure'"),
    ),
    "path to a mapping": (
        ("nodes.acc1.precharge_pressure:", "nodes.acc1:"),
        ("parameters.nodes.acc1", "nodes.acc1:", "schema", "nodes.acc1 is a mapping"),
    ),
    "bad also path": (
        ("also: [nodes.acc2.precharge_pressure]", "also: [nodes.acc3.precharge_pressure]"),
        ("parameters.nodes.acc1.precharge_pressure.also", "also:", "schema", "did you mean 'acc"),
    ),
    "wrong dimension": (
        ("0.7 MPa]", "0.7 mm]"),
        ("parameters.nodes.acc1.precharge_pressure.values[2]", "values:", "unit", "expected a pressure"),
    ),
    "range ends of two dimensions": (
        ("to: 34 mm", "to: 34 ml"),
        ("parameters.cylinders.left.bore.to", "cylinders.left.bore", "unit", "expected a length like from"),
    ),
    "range without steps in a grid": (
        (", steps: 3}", "}"),
        ("parameters.cylinders.left.bore.steps", "cylinders.left.bore", "schema", "latin_hypercube"),
    ),
    "steps below 2": (
        ("steps: 3", "steps: 1"),
        ("parameters.cylinders.left.bore.steps", "cylinders.left.bore", "schema", "an integer >= 2"),
    ),
    "unknown range key": (
        ("steps: 3", "step: 3"),
        ("parameters.cylinders.left.bore.step", "cylinders.left.bore", "schema", "did you mean 'steps'?"),
    ),
    "a single value": (
        ("{from: 26 mm, to: 34 mm, steps: 3}", "26 mm"),
        ("parameters.cylinders.left.bore", "cylinders.left.bore", "schema", "for one value write [26 mm]"),
    ),
    "unknown figure kind": (
        ("- peak: body.roll", "- peek: body.roll"),
        ("figures[0].peek", "peek:", "schema", "did you mean 'peak'?"),
    ),
    "unknown channel": (
        ("- peak: body.roll", "- peak: body.rol"),
        ("figures.peak", "body.rol", "schema", "body.roll"),
    ),
    "unknown scenario": (
        ("scenario: roll_50kNm", "scenario: roll_50kN"),
        ("scenario", "scenario:", "schema", "did you mean 'roll_50kNm'?"),
    ),
    "fit window after the run": (
        ("- max: node.right_top.p", "- fit: {mode: roll, window: [1 s, 2 s]}"),
        ("figures.fit", "fit:", "value", "starts at 1 s"),
    ),
    "a mode the half car lacks": (
        ("- max: node.right_top.p", "- static_stiffness: pitch"),
        ("figures.static_stiffness", "static_stiffness", "value", "pitch"),
    ),
    "unknown mode": (
        ("- max: node.right_top.p", "- fit: {mode: rol, window: [0.1 s, 0.2 s]}"),
        ("figures[1].fit.mode", "fit:", "schema", "did you mean 'roll'?"),
    ),
    "end time without unit": (
        ("end_time: 0.2 s", "end_time: 0.2"),
        ("end_time", "end_time", "unit", "expected a time"),
    ),
    "duplicate key": (
        ("figures:", "scenario: x\nfigures:"),
        ("scenario", "scenario: x", "schema", "duplicate key"),
    ),
}


@pytest.mark.parametrize("case", list(ERRORS), ids=list(ERRORS))
def test_a_bad_study_names_line_path_and_a_fix(tmp_path, case):
    (old, new), (path, line_text, kind, words) = ERRORS[case]
    assert old in BASE
    text = BASE.replace(old, new, 1)
    study_path = write(tmp_path, text)
    with pytest.raises(CircuitError) as info:
        sweep.load_study(study_path)
    issue = next((i for i in info.value.issues if i.path == path), None)
    assert issue is not None, [(i.path, i.message) for i in info.value.issues]
    assert issue.file == str(study_path)
    assert issue.kind == kind
    assert issue.line == line_of(text, line_text), str(info.value)
    assert words in f"{issue.message} {issue.hint} {issue.expected}", str(info.value)
    assert str(study_path) in str(info.value)


def test_every_problem_of_a_file_is_reported_together(tmp_path):
    text = BASE.replace("0.7 MPa]", "0.7 mm]").replace("- peak: body.roll", "- peak: body.rol")
    with pytest.raises(CircuitError) as info:
        sweep.load_study(write(tmp_path, text))
    paths = {i.path for i in info.value.issues}
    assert {"parameters.nodes.acc1.precharge_pressure.values[2]", "figures.peak"} <= paths


def test_unit_errors_alone_raise_a_unit_error(tmp_path):
    with pytest.raises(UnitError):
        sweep.load_study(write(tmp_path, BASE.replace("0.7 MPa]", "0.7 mm]")))


def test_missing_circuit_file_is_named(tmp_path):
    text = BASE.replace(str(HALFCAR), "no_such.yaml")
    with pytest.raises(CircuitError) as info:
        sweep.load_study(write(tmp_path, text))
    issue = info.value.first
    assert issue.path == "circuit" and issue.line == 1
    assert "no_such.yaml" in issue.message and "relative to the study file" in issue.hint


# -- the results table -------------------------------------------------------------------------------
def test_results_table_drops_a_cut_last_line_and_refuses_other_columns(tmp_path):
    path = tmp_path / "results.csv"
    table = sweep.ResultsTable(path, ["id", "x", "status"])
    table.open()
    table.append({"id": "a", "x": "1.0", "status": "success"})
    table.append({"id": "b", "x": "2.0", "status": "failed"})
    with open(path, "a") as fh:
        fh.write("c,3.")  # a crash in the middle of a row
    again = sweep.ResultsTable(path, ["id", "x", "status"])
    again.open()
    assert again.done() == {"a", "b"}
    assert path.read_text() == "id,x,status\na,1.0,success\nb,2.0,failed\n"
    with pytest.raises(CircuitError, match="columns are not this study's"):
        sweep.ResultsTable(path, ["id", "y", "status"]).open()


def test_a_message_with_commas_and_quotes_stays_one_row(tmp_path):
    path = tmp_path / "results.csv"
    table = sweep.ResultsTable(path, ["id", "failure"])
    table.open()
    table.append({"id": "a", "failure": 'x, "y"; z'})
    rows = list(csv.DictReader(io.StringIO(path.read_text())))
    assert rows == [{"id": "a", "failure": 'x, "y"; z'}]


# -- figures and failures of one variant ----------------------------------------------------------
def synthetic_result(t_end: float = 3.0) -> Result:
    t = np.arange(0.0, t_end + 1e-9, 1e-3)
    wn, zeta = 2 * np.pi * 2.5, 0.1
    wd = wn * np.sqrt(1 - zeta**2)
    roll = 0.05 * np.exp(-zeta * wn * t) * np.sin(wd * t)
    p = 2e6 + 1e6 * roll / 0.05
    return Result(
        t,
        {"body.roll": roll, "node.a.p": p},
        {"body.roll": "rad", "node.a.p": "Pa"},
        {"status": "success"},
        {"mode_inertia": {"roll": 250.0}},
    )


def test_channel_figures_of_a_run():
    r = synthetic_result()
    specs = [sweep.FigureSpec(k, n) for k, n in (("peak", "body.roll"), ("max", "node.a.p"), ("min", "node.a.p"))]
    specs.append(sweep.FigureSpec("final", "body.roll"))
    out, problems = sweep.compute_figures(specs, r)
    assert problems == []
    i = int(np.argmax(np.abs(r["body.roll"])))
    assert out["peak |body.roll| [rad]"] == abs(r["body.roll"][i])
    assert out["peak |body.roll| time [s]"] == r.time[i]
    assert out["max node.a.p [Pa]"] == r["node.a.p"].max()
    assert out["min node.a.p time [s]"] == r.time[int(np.argmin(r["node.a.p"]))]
    assert out["final body.roll [rad]"] == r["body.roll"][-1]


def test_fit_figures_are_those_of_fit_transient():
    from hisnet.analysis import fit_transient

    r = synthetic_result()
    spec = sweep.FigureSpec("fit", "roll", window=(0.5, None))
    out, problems = sweep.compute_figures([spec], r)
    assert problems == []
    direct = fit_transient(r, "roll", window=(0.5, None))
    assert out["fit roll natural_frequency [Hz]"] == direct.natural_frequency_hz
    assert out["fit roll damping_ratio [1]"] == direct.damping_ratio
    assert out["fit roll effective_stiffness [N*m/rad]"] == direct.effective_stiffness
    assert out["fit roll effective_damping [N*m*s/rad]"] == direct.effective_damping
    assert out["fit roll natural_frequency [Hz]"] == pytest.approx(2.5, rel=1e-3)
    assert [c for c, rank in spec.columns() if not rank] == ["fit roll fit_r2 [1]"]


def test_a_figure_that_cannot_be_computed_leaves_the_others():
    r = synthetic_result(0.3)
    specs = [sweep.FigureSpec("peak", "body.roll"), sweep.FigureSpec("fit", "roll", window=(0.29, None))]
    out, problems = sweep.compute_figures(specs, r)
    assert "peak |body.roll| [rad]" in out and "fit roll damping_ratio [1]" not in out
    assert len(problems) == 1 and problems[0].startswith("fit roll: ")


def _task(overrides=None):
    return sweep.Task(HALFCAR.read_text(), "halfcar.yaml", "roll_50kNm", 0.2, overrides or {}, [], 0, "x")


def test_a_solver_failure_is_recorded_not_raised(monkeypatch):
    import hisnet.run.solve

    def failing(system, scenario, *a, **k):
        raise SolveError("integrator failed at t = 0.123 s: step size too small; state node.a.p = 1e9")

    monkeypatch.setattr(hisnet.run.solve, "simulate", failing)
    out = sweep.run_variant(_task())
    assert out["status"] == "failed" and "t = 0.123 s" in out["failure"] and out["figures"] == {}


def test_a_rejected_value_is_recorded_with_the_path():
    out = sweep.run_variant(_task({"nodes.acc1.precharge_pressure": "-1 MPa"}))
    assert out["status"] == "failed"
    assert out["failure"].startswith("nodes.acc1.precharge_pressure: ") and "\n" not in out["failure"]


# -- sensitivity --------------------------------------------------------------------------------------
def test_sensitivity_ranks_by_the_change_across_each_range():
    rng = np.random.default_rng(0)
    a, b, c = rng.uniform(0, 1, 40), rng.uniform(10, 30, 40), rng.uniform(-1, 1, 40)
    y = 2.0 * a - 0.2 * b + 0.0 * c + rng.normal(0, 1e-3, 40)
    y[5] = np.nan  # a figure missing in one variant
    (s,) = sweep.sensitivity({"a": a, "b": b, "c": c}, {"y [m]": y})
    ranked = s.ranked()
    assert [name for name, _ in ranked] == ["b", "a", "c"]
    keep = np.isfinite(y)
    assert s.effects["b"] == pytest.approx(-0.2 * np.ptp(b[keep]), rel=2e-3)
    assert s.effects["a"] == pytest.approx(2.0 * np.ptp(a[keep]), rel=2e-3)
    assert abs(s.effects["c"]) < 1e-2
    assert s.n == 39 and s.r2 > 0.999 and s.unit == "m" and s.figure == "y"


def test_sensitivity_needs_more_variants_than_parameters():
    x = np.array([0.0, 1.0])
    assert sweep.sensitivity({"a": x, "b": x[::-1] * 2}, {"y [m]": x}) == []


def test_progress_gives_the_time_left_from_the_rate_so_far():
    clock = iter([0.0, 10.0, 20.0])
    out = io.StringIO()
    progress = sweep.SweepProgress(total=6, skipped=2, stream=out, clock=lambda: next(clock))
    v = sweep.Variant(3, {}, {}, "abc")
    progress(v, {"status": "success", "wall_s": "9.0"})
    progress(v, {"status": "failed", "wall_s": "1.0"})
    lines = out.getvalue().splitlines()
    assert "3/6 variants (0 failed), elapsed 10s, eta 30s" in lines[0]
    assert "FAILED" in lines[1] and "4/6 variants (1 failed), elapsed 20s, eta 20s" in lines[1]
