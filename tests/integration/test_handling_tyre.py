"""The unilateral tyre (``tyre_contact: unilateral``): a road that drops away faster than gravity can
follow throws the half car into the air; while both wheels are off the road the whole car falls
freely (the momentum balance sum(m_i z_i'') = -M g holds exactly, every internal force cancelling),
the tyres never pull, and each lift is reported as a located event. The bilateral tyre instead pulls
its wheels down, and the run says so."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import hisnet
from hisnet.physics.vehicle import TYRE_EPS

CIRCUITS = Path(__file__).resolve().parents[2] / "circuits"
G = 9.80665
DROP = """
  drop:                            # the road falls 10 cm in 20 ms under both wheels (up to 120 g)
    end_time: 0.4 s
    output_interval: 1 ms
    road:
      left: {kind: ramp, height: -10 cm, start: 0.05 s, duration: 0.02 s}
      right: {kind: ramp, height: -10 cm, start: 0.05 s, duration: 0.02 s}
"""
UNILATERAL = {f"vehicle.corners.{c}.tyre_contact": "unilateral" for c in ("left", "right")}


def _drop(over):
    path = CIRCUITS / "halfcar.yaml"
    system = hisnet.assemble(hisnet.loads(path.read_text() + DROP, str(path), overrides=over))
    res = hisnet.simulate(system, "drop")
    assert res.success
    return system, res


@pytest.fixture(scope="module")
def unilateral():
    return _drop(UNILATERAL)


def test_airborne_car_falls_freely(unilateral):
    system, res = unilateral
    mech = system.mech
    d = np.column_stack([res[f"tyre.{c}.deflection"] for c in mech.corner_names])
    airborne = np.all(mech.tyre_static + mech.k_t * d < -mech.k_t * TYRE_EPS, axis=1)
    assert airborne.sum() > 20  # tens of milliseconds in the air
    vertical = [n for n in mech.dof_names if n != "body.roll"]  # roll carries no vertical momentum
    momentum_rate = sum(mech.mass[mech.dof_names.index(n)] * res[f"{n}.ddot"] for n in vertical)
    total = mech.body_mass + mech.mass[mech.wheel].sum()
    assert momentum_rate[airborne] == pytest.approx(-total * G, rel=1e-9)


def test_unilateral_tyre_never_pulls_and_lift_is_an_event(unilateral):
    system, res = unilateral
    for c in system.mech.corner_names:
        assert res[f"tyre.{c}.load"].min() >= 0.0
    lifts = [e for e in res.meta["events"] if e["kind"] == "wheel_lift"]
    assert {e["path"] for e in lifts} == {"vehicle.corners.left.tyre_contact", "vehicle.corners.right.tyre_contact"}
    assert all(0.05 < e["time"] < 0.07 for e in lifts)  # while the road falls away
    assert any("left the road" in w for w in res.meta["warnings"])


def test_bilateral_tyre_pulls_its_wheel_down_and_the_run_says_so():
    system, res = _drop(None)
    assert res["tyre.left.load"].min() < -1e3  # the linear tyre holds the wheel to the falling road
    (warn,) = [e for e in res.meta["events"] if e["kind"] == "wheel_lift" and "left" in e["path"]]
    assert warn["path"] == "vehicle.corners.left.tyre_stiffness" and "would have lifted" in warn["message"]
