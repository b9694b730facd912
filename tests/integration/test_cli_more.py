"""Every subcommand end to end (run --plot, plot, draw, check), the result files and the exit codes.

Runs are kept short (``--end-time 0.15``: the roll pulse and the start of the response) so the file
takes a few seconds.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from image_checks import assert_not_blank

import hisnet
from hisnet.faces.cli import EXIT_INPUT, EXIT_OK, EXIT_SOLVER, Progress, main
from hisnet.results import Result

ROOT = Path(__file__).resolve().parents[2]
CIRCUITS = sorted((ROOT / "circuits").glob("*.yaml"))


def run_cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def run_dir(halfcar_path, tmp_path_factory):
    """`hisnet run --plot` of the half-car roll pulse to t = 0.15 s."""
    out = tmp_path_factory.mktemp("cli") / "roll"
    code, stdout, stderr = run_cli(
        "run", halfcar_path, "-s", "roll_50kNm", "--end-time", "0.15", "--out", out, "--plot",
        "--set", "nodes.acc1.precharge_pressure=0.6 MPa",
    )  # fmt: skip
    assert code == EXIT_OK, stderr
    return out, stdout, stderr


def test_run_writes_results_and_plots(run_dir):
    out, stdout, stderr = run_dir
    for name in ("timeseries.csv", "summary.json", "timeseries.png", "timeseries.svg"):
        assert (out / name).is_file(), name
    assert_not_blank(out / "timeseries.png")
    assert "timeseries.png" in stdout and "peak |body.roll|" in stdout
    assert "\r" not in stderr  # no progress bar when stderr is not a terminal


def test_saved_run_loads_back_with_units_and_metadata(run_dir):
    out, _, _ = run_dir
    r = Result.load(out)
    assert r.units["body.roll"] == "rad" and r.units["node.right_top.p"] == "Pa"
    assert r.units["edge.line_1b.q"] == "m^3/s" and r.units["body.roll.dot"] == "rad/s"
    assert r.time[0] == 0.0 and r.time[-1] == pytest.approx(0.15)
    m = r.meta
    assert m["circuit"].endswith("halfcar.yaml") and len(m["circuit_sha256"]) == 64
    assert m["scenario"] == "roll_50kNm" and m["hisnet_version"] == hisnet.__version__
    assert m["scenario_settings"] == {"end_time": 0.15, "output_interval": 0.001, "start": "rest"}
    assert m["solver_settings"]["method"] == "CVODE" and math.isinf(m["solver_settings"]["max_step"])
    assert m["overrides"] == {"nodes.acc1.precharge_pressure": "0.6 MPa"}
    assert m["node_types"]["acc1"] == "accumulator" and m["corners"] == ["left", "right"]
    assert r.solver["status"] == "success"
    assert r.label == "halfcar / roll_50kNm"
    assert np.max(r.get("body.roll", "deg")) == pytest.approx(np.degrees(np.max(r["body.roll"])))
    summary = json.loads((out / "summary.json").read_text())  # strict JSON: no Infinity or NaN
    json.dumps(summary, allow_nan=False)
    assert set(summary) >= {"channels", "solver", "meta"}


def test_plot_subcommand_channels_formats_and_angle_unit(run_dir, tmp_path):
    out, _, _ = run_dir
    code, stdout, _ = run_cli(
        "plot", out, "--channels", "body.roll", "node.*_top.p,edge.line_1b.q", "--angle-unit", "deg",
        "-o", tmp_path / "fig", "--format", "png", "svg",
    )  # fmt: skip
    assert code == EXIT_OK
    assert (tmp_path / "fig.png").is_file() and (tmp_path / "fig.svg").is_file()
    assert_not_blank(tmp_path / "fig.png")
    assert "fig.png" in stdout


def test_plot_compares_two_runs(run_dir, tmp_path):
    out, _, _ = run_dir
    other = tmp_path / "other"
    shutil.copytree(out, other)
    code, _, stderr = run_cli("plot", out, other, "--labels", "half car", "full car", "-o", tmp_path / "cmp.png")
    assert code == EXIT_OK, stderr
    assert_not_blank(tmp_path / "cmp.png")


def test_plot_bad_input_exits_2(run_dir, tmp_path):
    out, _, _ = run_dir
    code, _, err = run_cli("plot", tmp_path / "missing")
    assert code == EXIT_INPUT and "timeseries.csv" in err
    code, _, err = run_cli("plot", out, "--channels", "body.rol")
    assert code == EXIT_INPUT and "did you mean" in err
    code, _, err = run_cli("plot", out, out, "--labels", "one")
    assert code == EXIT_INPUT and "labels" in err
    code, _, err = run_cli("plot", out, "-o", tmp_path / "x.jpg")
    assert code == EXIT_INPUT and "unsupported format" in err


def test_draw_writes_png_and_svg(halfcar_path, tmp_path):
    code, stdout, _ = run_cli("draw", halfcar_path, "-o", tmp_path / "circuit.png")
    assert code == EXIT_OK and "circuit.png" in stdout
    assert_not_blank(tmp_path / "circuit.png")
    assert run_cli("draw", halfcar_path, "-o", tmp_path / "circuit.svg")[0] == EXIT_OK
    assert (tmp_path / "circuit.svg").stat().st_size > 10_000


def test_check_prints_the_assembled_structure(halfcar_path):
    code, out, _ = run_cli("check", halfcar_path)
    assert code == EXIT_OK
    assert "152 states, displacement 4, velocity 4, mass 24" in out
    assert "pipe segments (16 in 4 pipes)" in out
    assert "left    left      left_top (circuit 1)   left_bottom (circuit 2)" in out
    assert "fluid circuit 1: left_top, right_bottom" in out
    cyl = hisnet.load(halfcar_path).cylinders["left"]
    both = math.pi * (2 * cyl["bore"] ** 2 - cyl["rod_diameter"] ** 2) / 4  # A_p + A_a, m^2
    # (A_p + A_a) * 1 mm into circuit 1 when the right side goes down
    assert f"roll:    +{both * 1e-3 * 1e6:.3f} ml" in out
    assert "pitch, warp: not applicable" in out
    assert "no warnings" in out


def test_check_json_full_car_is_roll_stiff_and_warp_free():
    code, out, _ = run_cli("check", ROOT / "circuits" / "fullcar.yaml", "--json")
    assert code == EXIT_OK
    report = json.loads(out)
    cyl = hisnet.load(ROOT / "circuits" / "fullcar.yaml").cylinders["front_left"]
    area_p, area_rod = math.pi * cyl["bore"] ** 2 / 4, math.pi * cyl["rod_diameter"] ** 2 / 4
    area_a = area_p - area_rod
    a, b = report["circuits"]
    for c in (a, b):
        assert len(c["chambers"]) == 4 and len(c["accumulators"]) == 1
        assert c["motion"]["pitch"]["volume_change"] == pytest.approx(0.0, abs=1e-12)
        assert c["motion"]["warp"]["volume_change"] == pytest.approx(0.0, abs=1e-12)
        assert c["motion"]["bounce"]["volume_change"] == pytest.approx(-2 * area_rod * 1e-3)
        assert c["oil_volume"] > 0 and c["compliance"] > 0
    assert a["motion"]["roll"]["volume_change"] == pytest.approx(2 * (area_p + area_a) * 1e-3)
    assert b["motion"]["roll"]["volume_change"] == pytest.approx(-2 * (area_p + area_a) * 1e-3)
    assert a["motion"]["roll"]["pressure_change"] < 0 < b["motion"]["roll"]["pressure_change"]
    assert report["warnings"] == []


def test_check_warns_about_an_unused_corner_and_an_empty_accumulator(halfcar_path, tmp_path):
    text = halfcar_path.read_text().replace("precharge_pressure: 0.5 MPa  # [T2]", "precharge_pressure: 2.5 MPa")
    text = text.replace("  right:\n    corner: right", "  right:\n    corner: left")  # two cylinders on one corner
    bad = tmp_path / "odd.yaml"
    bad.write_text(text)
    code, out, _ = run_cli("check", bad)
    assert code == EXIT_OK
    assert "warning: corner 'right' has no cylinder" in out
    assert "warning[physics] nodes.acc1.precharge_pressure: precharge 2.5 MPa is not below the static pressure" in out


@pytest.mark.parametrize("path", CIRCUITS, ids=lambda p: p.name)
def test_every_shipped_circuit_checks_and_draws(path, tmp_path):
    assert run_cli("check", path)[0] == EXIT_OK
    assert run_cli("draw", path, "-o", tmp_path / "c.png", "-q") == (EXIT_OK, "", "")


def test_template_runs_its_scenario(tmp_path):
    code, out, err = run_cli("run", ROOT / "circuits" / "template.yaml", "-s", "roll_pulse", "--end-time", "0.12")
    assert code == EXIT_OK, err
    assert "template / roll_pulse: success" in out


def test_solver_failure_exits_3_and_keeps_the_results(halfcar_path, tmp_path, monkeypatch):
    original = hisnet.System.rhs

    def failing(self, t, y, *args, **kwargs):
        dy = original(self, t, y, *args, **kwargs)
        if t > 0.02:
            dy[self.pp] = np.nan
        return dy

    monkeypatch.setattr(hisnet.System, "rhs", failing)
    out = tmp_path / "failed"
    code, _, err = run_cli(
        "run", halfcar_path, "-s", "roll_50kNm", "--end-time", "0.05", "-o", out, "--backend", "numpy"
    )
    assert code == EXIT_SOLVER
    assert "error:" in err and "results up to t =" in err
    r = Result.load(out)
    assert r.solver["status"] == "failed" and 0.0 < r.time[-1] < 0.05


def test_bad_arguments_exit_2(halfcar_path, tmp_path):
    code, _, err = run_cli("run", halfcar_path, "-s", "roll_50kNm", "--end-time", "-1")
    assert code == EXIT_INPUT and "--end-time" in err
    code, _, err = run_cli("run", halfcar_path, "-s", "roll_50kNm", "--plot")
    assert code == EXIT_INPUT and "--plot needs --out" in err
    code, _, err = run_cli("run", halfcar_path, "-s", "roll_50kNm", "--set", "nodes.acc1.precharge_pressure")
    assert code == EXIT_INPUT and "PATH=VALUE" in err
    code, _, err = run_cli("run", halfcar_path, "-s", "roll_50kNm", "--set", "nodes.acc1.precharge_pressure=3")
    assert code == EXIT_INPUT and "nodes.acc1.precharge_pressure" in err
    code, _, err = run_cli("check", tmp_path / "nowhere.yaml")
    assert code == EXIT_INPUT and "cannot read circuit file" in err


def test_usage_errors_and_version_from_the_installed_command():
    proc = subprocess.run([sys.executable, "-m", "hisnet", "draw"], capture_output=True, text=True)
    assert proc.returncode == EXIT_INPUT and "usage" in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "hisnet", "--version"], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.strip() == f"hisnet {hisnet.__version__}"


class FakeClock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_progress_bar_waits_then_throttles():
    stream, clock = io.StringIO(), FakeClock()
    bar = Progress(3.0, stream, delay=2.0, interval=0.1, clock=clock)
    bar(0.5)
    assert stream.getvalue() == ""  # a short run prints nothing
    clock.now = 2.5
    bar(1.5)
    first = stream.getvalue()
    assert first.startswith("\r") and "50.0 %" in first and "/ 3.000 s" in first
    clock.now = 2.55
    bar(1.6)
    assert stream.getvalue() == first  # redrawn at most every 0.1 s
    clock.now = 2.56
    bar(3.0)
    assert "100.0 %" in stream.getvalue()  # the end is always drawn
    bar.close()
    assert stream.getvalue().endswith("\n")
    silent = Progress(3.0, io.StringIO(), clock=FakeClock())
    silent.close()
    assert silent.stream.getvalue() == ""


def test_a_traced_run_says_which_states_limited_its_steps_and_saves_them(halfcar_path, tmp_path):
    out = tmp_path / "traced"
    code, stdout, stderr = run_cli(
        "run", halfcar_path, "-s", "roll_50kNm", "--end-time", "0.3", "--out", out, "--set", "solver.trace_steps=true",
    )  # fmt: skip
    assert code == EXIT_OK, stderr
    saved = json.loads((out / "summary.json").read_text())["solver"]
    limits = saved["step_limits"]
    assert limits["traced_steps"] == saved["steps"] > 0
    state_names = hisnet.assemble(hisnet.load(halfcar_path)).layout.names
    lines = stdout[stdout.index("steps limited by") :].splitlines()
    assert f"of {saved['steps']} traced" in lines[0]
    for row, entry in zip(lines[1:], limits["states"][:5]):
        assert entry["state"] in state_names and entry["state"] in row and f"{entry['share']:.1%}" in row
    assert lines[6].strip().startswith("by kind of state:")


def test_a_traced_run_whose_inputs_change_within_its_segments_says_it_could_not_trace(halfcar_path):
    code, stdout, stderr = run_cli(
        "run", halfcar_path, "-s", "handling_step", "--end-time", "0.3", "--set", "solver.trace_steps=true",
    )  # fmt: skip
    assert code == EXIT_OK, stderr
    assert "steps limited by: not traced" in stdout and "scikit-sundae" in stdout
