"""Road and tyre channels: the prescribed tyre-contact height and the tyre deflection it causes."""

from pathlib import Path

import numpy as np

import hisnet
from hisnet.input.scenarios import Scenario

CIRCUITS = Path(__file__).resolve().parents[2] / "circuits"


def test_warp_road_channels_follow_the_prescribed_ramp(tmp_path):
    circuit = hisnet.load(CIRCUITS / "fullcar.yaml")
    system = hisnet.assemble(circuit)
    scenario = circuit.scenario("warp")
    scenario.end_time = 0.25
    result = hisnet.simulate(system, scenario)
    assert result.success
    t = result.time
    # the raised-cosine ramp of 3 cm over 0.3 s from t = 0.1 s (circuits/fullcar.yaml)
    tau = np.clip((t - 0.1) / 0.3, 0.0, 1.0)
    expected = 0.03 * 0.5 * (1.0 - np.cos(np.pi * tau))
    np.testing.assert_allclose(result["road.front_left.z"], expected, atol=1e-12)
    np.testing.assert_allclose(result["road.front_right.z"], -expected, atol=1e-12)
    deflection = result["road.rear_right.z"] - result["wheel.rear_right.z"]
    np.testing.assert_allclose(result["tyre.rear_right.deflection"], deflection, atol=1e-15)
    assert result.units["road.front_left.z"] == "m"
    result.save(tmp_path / "warp")
    back = hisnet.Result.load(tmp_path / "warp")
    np.testing.assert_allclose(back["road.front_left.z"], result["road.front_left.z"], atol=1e-9)


def test_flat_road_has_no_road_channel_and_tyre_deflection_is_minus_the_wheel():
    system = hisnet.assemble(hisnet.load(CIRCUITS / "halfcar.yaml"))
    scenario = Scenario("still", end_time=0.01, output_interval=1e-3)
    result = hisnet.simulate(system, scenario)
    assert "road.left.z" not in result
    np.testing.assert_array_equal(result["tyre.left.deflection"], -result["wheel.left.z"])
