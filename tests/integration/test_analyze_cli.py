"""hisnet analyze and hisnet stiffness, end to end."""

import json
import math
import sys
from pathlib import Path

import pytest

from hisnet.faces.cli import main

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
from test_mechanics_modes import CIRCUIT  # noqa: E402

HALFCAR = Path(__file__).resolve().parents[2] / "circuits" / "halfcar.yaml"
FULLCAR = Path(__file__).resolve().parents[2] / "circuits" / "fullcar.yaml"

KICK = """
scenarios:
  kick:
    end_time: 2.5 s
    loads: [{kind: roll_moment, value: 5 kN*m, start: 0.1 s, duration: 0.01 s}]
"""


@pytest.fixture()
def springs_file(tmp_path):
    path = tmp_path / "springs.yaml"
    path.write_text(CIRCUIT + KICK)
    return path


def test_analyze_fits_the_roll_mode_and_prints_json(springs_file, capsys):
    assert main(["modes", str(springs_file), "--json"]) == 0
    roll = next(m for m in json.loads(capsys.readouterr().out) if m["label"] == "roll")
    assert main(["analyze", str(springs_file), "--scenario", "kick", "--window", "0.6:", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"mode", "natural_frequency_hz", "damping_ratio", "effective_stiffness", "unit", "fit_r2", "window"} <= set(
        out
    )
    assert out["mode"] == "roll" and out["unit"] == "N*m/rad" and out["window"] == [0.6, 2.5]
    assert out["natural_frequency_hz"] == pytest.approx(roll["frequency_hz"], rel=2e-3)
    assert out["damping_ratio"] == pytest.approx(roll["damping_ratio"], rel=0.05)
    assert out["transient"]["t_peak"] > 0.1


def test_analyze_reads_a_saved_run_and_refuses_a_window_without_oscillation(springs_file, tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["run", str(springs_file), "--scenario", "kick", "--out", str(run), "--quiet"]) == 0
    assert main(["analyze", "--run", str(run), "--window", "0.2:0.25"]) == 2
    captured = capsys.readouterr()
    assert "no swing past its final value" in captured.err
    assert "roll: peak" in captured.out  # the transient figures are still printed
    assert main(["analyze", "--run", str(run), "--window", "abc"]) == 2
    assert "--window expects START:END" in capsys.readouterr().err


def test_stiffness_json_has_the_modes_of_each_car(capsys):
    assert main(["stiffness", str(HALFCAR), "--json"]) == 0
    half = json.loads(capsys.readouterr().out)
    assert set(half) == {"bounce", "roll"}
    # tyres in series can only soften: the vehicle is softer on its tyres than its suspension is
    assert 0 < half["roll"]["value"] < half["roll"]["suspension_only"]
    assert half["roll"]["unit"] == "N*m/rad" and half["bounce"]["unit"] == "N/m"
    assert main(["stiffness", str(FULLCAR), "--json"]) == 0
    full = json.loads(capsys.readouterr().out)
    assert set(full) == {"bounce", "roll", "pitch", "warp"}
    # the full car's circuits are warp-free and pitch-free: springs alone set those (4 k_s a^2, k_s)
    assert full["warp"]["suspension_only"] == pytest.approx(20e3, rel=1e-6)
    assert full["pitch"]["suspension_only"] == pytest.approx(4 * 20e3 * 1.3**2, rel=1e-6)


def test_analyze_characterises_a_first_order_decay_by_its_time_constant(springs_file, capsys):
    """With strut dampers of 20 kN*s/m the roll after the kick is a 4.1 Hz oscillation plus a slow
    real pole; from 1 s on only the slow decay is left, and ``analyze`` gives its time constant
    (exit 0), equal within 1 % to the linearisation's slowest real roll eigenvalue (``modes``: an
    independent computation). From the first peak the window holds both modes, which neither a
    damped sinusoid nor two exponentials describe: refused, saying so, not a made-up time constant."""
    damped = []
    for side in ("left", "right"):
        damped += ["--set", f"vehicle.corners.{side}.strut_damping=20 kN*s/m"]
    assert main(["modes", str(springs_file), "--json", "--all", *damped]) == 0
    real_roll = [m for m in json.loads(capsys.readouterr().out) if m["label"] == "roll" and m["damping_ratio"] >= 1]
    tau_linear = 1.0 / (2 * math.pi * min(m["frequency_hz"] for m in real_roll))
    args = ["analyze", str(springs_file), "--scenario", "kick", *damped]
    assert main([*args, "--window", "1.0:", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["overdamped"] and "natural_frequency_hz" not in out
    assert out["first_order_decay"]["time_constant"] == pytest.approx(tau_linear, rel=0.01)
    assert out["first_order_decay"]["fit_r2"] > 0.999
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "more than one mode" in err and "time constant" not in err
