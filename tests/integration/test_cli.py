"""The command line end to end on circuits/halfcar.yaml: the paper's roll transient (Figs. 6-7)."""

import csv
import json
import subprocess
import sys

import pytest

from hisnet.faces.cli import EXIT_INPUT, main

SUMMARY_CHANNEL_KEYS = {"unit", "max", "t_max", "min", "t_min", "final"}


@pytest.fixture(scope="module")
def full_run(halfcar_path, tmp_path_factory):
    """The main job, exactly as the README runs it: the whole 3 s roll transient."""
    out = tmp_path_factory.mktemp("run") / "halfcar-roll"
    proc = subprocess.run(
        [sys.executable, "-m", "hisnet", "run", str(halfcar_path), "--scenario", "roll_50kNm", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr
    return out, proc.stdout


def test_run_writes_timeseries_and_summary(full_run):
    out, stdout = full_run
    with open(out / "timeseries.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[0] == "time [s]"
    for name in (
        "body.roll [rad]",
        "body.bounce [m]",
        "wheel.left.z [m]",
        "wheel.right.z [m]",
        "node.left_top.p [Pa]",
        "node.right_top.p [Pa]",
        "node.acc1.p [Pa]",
        "node.acc2.p [Pa]",
        "node.j_acc1.p [Pa]",
        "node.line_1b[2].p [Pa]",
        "edge.line_1b.q [m^3/s]",
        "valve.v_right_top.lift [m]",
        "accumulator.acc2.gas_volume [m^3]",
    ):
        assert name in header, name
    times = [float(r[0]) for r in rows[1:]]
    assert times[0] == 0.0 and abs(times[-1] - 3.0) < 1e-9
    assert len(times) == 3001  # 1 ms output interval
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["channels"]["body.roll"]) == SUMMARY_CHANNEL_KEYS
    assert summary["solver"]["success"] is True
    for key in ("method", "nfev", "njev", "wall_s", "success"):
        assert key in summary["solver"]
    assert "peak |body.roll|" in stdout and "wall" in stdout


def test_roll_transient_is_physically_plausible(full_run):
    out, _ = full_run
    ch = json.loads((out / "summary.json").read_text())["channels"]
    roll = ch["body.roll"]
    assert 0.05 < roll["max"] < 0.15  # the paper: 0.090 rad
    assert 0.12 < roll["t_max"] < 0.30  # shortly after the 0.1 s pulse (paper: 0.185 s)
    # positive roll moment pushes the right side down: the right top chamber and acc2 see the peak
    assert ch["node.right_top.p"]["max"] > 4e6
    assert ch["node.acc2.p"]["max"] > ch["node.acc1.p"]["max"]
    assert ch["node.right_top.p"]["t_max"] < ch["node.left_top.p"]["t_max"]  # as in the paper's Fig. 7
    for node in ("left_top", "right_top", "left_bottom", "right_bottom", "acc1", "acc2"):
        assert abs(ch[f"node.{node}.p"]["final"] - 2.0e6) < 0.02e6, node  # settles back to 2.0 MPa
    assert abs(roll["final"]) < 0.05 * roll["max"]


def test_bad_scenario_name_exits_with_input_error(halfcar_path, capsys):
    code = main(["run", str(halfcar_path), "--scenario", "roll_50kNmm"])
    assert code == EXIT_INPUT
    err = capsys.readouterr().err
    assert "roll_50kNm" in err and "did you mean" in err


def test_bad_circuit_exits_with_input_error_naming_the_line(tmp_path, halfcar_path, capsys):
    text = halfcar_path.read_text().replace("spring_stiffness: 20 kN/m  # [T1]", "spring_stiffness: 20 kN  # [T1]")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    code = main(["run", str(bad), "--scenario", "roll_50kNm"])
    assert code == EXIT_INPUT
    err = capsys.readouterr().err
    line = next(i + 1 for i, s in enumerate(text.splitlines()) if "spring_stiffness: 20 kN " in s)
    assert f"bad.yaml:{line}:" in err
    assert "vehicle.corners.left.spring_stiffness" in err
    assert "expected force/length, got '20 kN'" in err


def test_check_lists_both_fluid_circuits(halfcar_path, capsys):
    assert main(["check", str(halfcar_path)]) == 0
    out = capsys.readouterr().out
    assert "fluid circuit 1: left_top, right_bottom" in out
    assert "fluid circuit 2: left_bottom, right_top" in out
