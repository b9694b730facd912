"""Handling transients: a slow ramp of lateral acceleration against the static solve, the settled
steady-cornering run against the static state and the overturning moment, and `hisnet handling`."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import hisnet
from hisnet.analysis import handling
from hisnet.faces.cli import main

CIRCUITS = Path(__file__).resolve().parents[2] / "circuits"
G = 9.80665


@pytest.fixture(scope="module", params=["halfcar", "fullcar"])
def system(request):
    return hisnet.assemble(hisnet.load(CIRCUITS / f"{request.param}.yaml"))


def test_slow_ramp_gradient_equals_the_static_one(system):
    # over the same range of a_y (0.15 to 0.3 g: the second half of the ramp), so that the gas's
    # stiffening with the level is the same in both
    ramp = handling.ramp_gradient(system, 0.3 * G, 8.0)
    static = handling.static_secant_gradient(system, 0.15 * G, 0.3 * G)
    assert ramp["slope"] == pytest.approx(static, rel=0.01)
    # and the ramp's end, held 1 s, is the static state at 0.3 g
    assert ramp["final"] * 0.3 * G == pytest.approx(handling.steady_state(system, 0.3 * G)["roll"], rel=0.01)


def test_steady_cornering_settles_on_the_static_state_and_its_overturning_moment(system):
    res = hisnet.simulate(system, "handling_steady_05g")
    assert res.success
    mech = system.mech
    ss = handling.steady_state(system, 0.5 * G)
    assert res["body.roll"][-1] == pytest.approx(ss["roll"], rel=0.01)
    from hisnet.results import static_tyre_loads

    dF = np.array([res[f"tyre.{c}.load"][-1] for c in mech.corner_names]) - static_tyre_loads(mech)
    assert dF.sum() == pytest.approx(0.0, abs=1e-3 * np.abs(dF).max())  # lateral loads carry no weight
    moment = float(handling.axle_transfer(mech, dF) @ mech.tracks)
    assert moment == pytest.approx(handling.overturning_moment(mech, 0.5 * G, res["body.roll"][-1]), rel=0.01)
    # the struts carry what the roll centres do not: the tyre load less the wheel's lateral load
    lat = mech.lateral_load[mech.wheel] * 0.5 * G
    strut = np.array([res[f"strut.{c}.force"][-1] for c in mech.corner_names])
    assert strut == pytest.approx(dF + lat, abs=2.0)


def test_handling_cli_prints_json(capsys):
    code = main(["handling", str(CIRCUITS / "halfcar.yaml"), "--scenario", "handling_step", "--no-ramp", "--json"])
    assert code == 0
    rep = json.loads(capsys.readouterr().out)
    fig = rep["manoeuvres"]["handling_step"]
    assert fig["success"] and fig["peak_roll"] > 0  # a left-hand step rolls the body to the right
    assert fig["corners"]["left"]["unloading"] > 0.2  # the inner tyre unloads, the outer one never does
    assert fig["corners"]["right"]["unloading"] < 1e-3
    # the peak of the step's transient reaches at least its steady state (4 m/s^2)
    assert (
        fig["peak_roll"]
        >= 0.99 * handling.steady_state(hisnet.assemble(hisnet.load(CIRCUITS / "halfcar.yaml")), 4.0)["roll"]
    )


def test_handling_cli_refuses_a_car_without_roll_axis(tmp_path, capsys):
    text = (CIRCUITS / "halfcar.yaml").read_text().split("  # Handling: prescribed")[0]
    text = "\n".join(ln for ln in text.splitlines() if not ln.lstrip().startswith("cg_height:"))
    path = tmp_path / "paper_car.yaml"
    path.write_text(text)
    assert main(["handling", str(path), "--no-ramp"]) == 2
    assert "cg_height" in capsys.readouterr().err
