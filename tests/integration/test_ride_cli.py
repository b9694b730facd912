"""`hisnet ride RUN_DIR`: the figures of a saved run, as text, JSON and a plot, and its refusals."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest
from image_checks import assert_not_blank

from hisnet.faces.cli import EXIT_INPUT, EXIT_OK, main
from hisnet.results import Result

CIRCUITS = Path(__file__).resolve().parents[2] / "circuits"
SPRINGS_ALONE = ("--set", "cylinders=null", "--set", "nodes=null", "--set", "edges=null")


def run_cli(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("ride") / "b"
    code, _, err = run_cli(
        "run", CIRCUITS / "fullcar.yaml", "-s", "road_class_b_20ms", "--end-time", "3", "--out", out, "--quiet",
        *SPRINGS_ALONE,
    )  # fmt: skip
    assert code == EXIT_OK, err
    return out


def test_ride_prints_comfort_road_holding_and_travel(run_dir):
    code, out, err = run_cli("ride", run_dir, "--skip", "1", "--plot")
    assert code == EXIT_OK, err
    assert "body_point.driver_seat.az" in out and "Wk" in out and "We" in out
    assert "front_left" in out and "RMS/static" in out
    assert_not_blank(run_dir / "ride_spectra.png")


def test_ride_json_agrees_with_the_saved_channels(run_dir):
    code, out, _ = run_cli("ride", run_dir, "--json")
    assert code == EXIT_OK
    figs = json.loads(out)
    r = Result.load(run_dir)
    keep = r.time >= 1.0
    dyn = r["tyre.rear_left.dynamic_load"][keep]
    t = figs["tyres"]["rear_left"]
    assert t["static_load"] == pytest.approx((1400 / 4 + 50) * 9.80665, rel=1e-6)
    assert t["dynamic_rms"] == pytest.approx(np.std(dyn), rel=1e-9)
    s = r["strut.front_right.compression"][keep]
    assert figs["suspension"]["front_right"]["max"] == pytest.approx(s.max())
    seat = figs["comfort"]["body_point.driver_seat.az"]
    assert seat["weighting"] == "Wk" and 0 < seat["weighted_rms"] < seat["rms"] * 1.1
    assert figs["comfort"]["body.roll.ddot"]["comfort_factor"] == 0.63


def test_ride_refuses_a_run_without_accelerations(tmp_path):
    code, _, err = run_cli("ride", tmp_path)
    assert code == EXIT_INPUT and "error" in err
