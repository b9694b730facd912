"""Hard physics during a run, each reported with its component, its time and its YAML line:
cavitation (with the pressure floor holding), accumulators emptied and full, spools on their
stops. One short half-car roll run with three values changed to provoke them all."""

from __future__ import annotations

import contextlib
import io
import json
import re

import numpy as np
import pytest

from hisnet.faces.cli import EXIT_OK, main
from hisnet.physics.fluid import CAVITY_BAND
from hisnet.results import Result

SETS = {
    "nodes.acc1.precharge_pressure": "1.6 MPa",  # holds little oil: the roll pulse empties it
    "nodes.acc2.full_gas_fraction": "0.3",  # the roll pulse compresses its gas to a fifth of the shell
    "edges.v_acc2.forward.max_lift": "0.5 mm",  # the roll pulse lifts this spool ~1 mm: it hits its stop
}


@pytest.fixture(scope="module")
def run(halfcar_path, tmp_path_factory):
    out = tmp_path_factory.mktemp("hard") / "roll"
    argv = ["run", str(halfcar_path), "-s", "roll_50kNm", "--end-time", "0.2", "-o", str(out), "-q"]
    for k, v in SETS.items():
        argv += ["--set", f"{k}={v}"]
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(argv)
    assert code == EXIT_OK, err.getvalue()
    return Result.load(out), err.getvalue(), out


def events(result, kind):
    return {e["path"]: e for e in result.meta["events"] if e["kind"] == kind}


def test_cavitation_is_reported_with_node_and_time(run, halfcar_path):
    result, err, _ = run
    cav = events(result, "cavitation")
    e = cav["nodes.right_bottom"]
    head = r"node right_bottom fell to the vapour pressure \(2 kPa\) at t = 0\.1[01]\d s: a cavity opened "
    assert re.match(head, e["message"])
    assert 0.105 < e["time"] < 0.12  # the pulse (0.1-0.11 s) pulls the right rod side open
    # the first sample inside the floor is the time reported
    p = result["node.right_bottom.p"]
    assert result.time[np.argmax(p < 2e3 + CAVITY_BAND)] == pytest.approx(e["time"])
    assert "warning[cavitation] nodes.right_bottom: node right_bottom fell to the vapour pressure" in err
    lines = halfcar_path.read_text().splitlines()
    declared = next(k for k, line in enumerate(lines, 1) if line.startswith("  right_bottom:"))
    where = err.split(" warning[cavitation] nodes.right_bottom")[0].splitlines()[-1]
    assert where.startswith(f"{halfcar_path}:{declared}:3:")  # the YAML line that declares the node


def test_the_cavitation_floor_holds_every_node_above_zero(run):
    result, _, _ = run
    lows = {n: result[n].min() for n in result.channels if n.startswith("node.")}
    # a cavity of phi oil volumes sits phi*500 Pa below the 2 kPa vapour pressure; here phi < 1
    assert min(lows.values()) > 2e3 - 1e3
    assert sum(1 for v in lows.values() if v < 2e3 + CAVITY_BAND) >= 2  # several nodes did cavitate


def test_accumulator_emptied_and_full_are_reported(run):
    result, err, _ = run
    acc = events(result, "accumulator")
    empty = acc["nodes.acc1.precharge_pressure"]["message"]
    assert re.match(
        r"accumulator acc1 emptied at t = 0\.1\d\d s: its pressure fell to the precharge \(1\.6 MPa\)",
        empty,
    )
    full = acc["nodes.acc2.precharge_volume"]["message"]
    assert re.match(
        r"accumulator acc2 full at t = 0\.1\d\d s: its gas was compressed to 1\d(\.\d)? % of the shell", full
    )
    # the gas volume channel agrees: below 30 % of 200 ml when reported
    t = acc["nodes.acc2.precharge_volume"]["time"]
    assert result["accumulator.acc2.gas_volume"][np.searchsorted(result.time, t)] <= 0.3 * 200e-6
    assert "warning[accumulator] nodes.acc1.precharge_pressure" in err


def test_spool_at_its_stop_is_reported(run):
    result, _, _ = run
    spool = events(result, "spool")["edges.v_acc2.forward.max_lift"]
    assert spool["message"].startswith("valve v_acc2: the forward spool reached its stop (fully open, max_lift 0.5 mm)")
    lift = result["valve.v_acc2.forward.lift"]
    assert lift.max() == pytest.approx(0.5e-3, rel=0.05)  # the stop holds it at its max_lift
    assert result.time[np.argmax(lift >= 0.5e-3)] == pytest.approx(spool["time"])


def test_warnings_are_saved_with_the_run(run):
    result, _, out = run
    meta = json.loads((out / "summary.json").read_text())["meta"]
    assert meta["warnings"] == result.meta["warnings"]
    assert any("warning[cavitation]" in w for w in meta["warnings"])
    assert [e["time"] for e in meta["events"]] == sorted(e["time"] for e in meta["events"])
