"""The three-axle car (circuits/triaxle.yaml): six corners, 9 DOF, the full car's two roll circuits
extended by a third axle, with the accumulators at the middle axle.

What must hold, on short runs (the pulse and 30 ms after it) at a loose tolerance:

* the mechanics take six corners: bounce, roll, pitch and six wheels, one cylinder per corner;
* the circuits are the designed ones: each holds the left tops and right bottoms (or the mirror) of
  all three axles and one accumulator;
* a roll pulse rolls the body without pitching it (front and rear are mirror images about the
  middle axle), left wheels up and right wheels down, and moves oil into one accumulator and out
  of the other; a pitch pulse pitches it without rolling it and leaves the accumulators almost alone;
* each closed circuit conserves its fluid mass.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import hisnet
from hisnet.run.solve import SolverOptions, integrate_scenario

TRIAXLE = Path(__file__).resolve().parents[2] / "circuits" / "triaxle.yaml"
AXLES = ("front", "middle", "rear")
CIRCUIT_A = {f"{a}_left_top" for a in AXLES} | {f"{a}_right_bottom" for a in AXLES} | {"acc1"}
CIRCUIT_B = {f"{a}_right_top" for a in AXLES} | {f"{a}_left_bottom" for a in AXLES} | {"acc2"}
LOOSE = SolverOptions(rtol=1e-3, atol_scale=1e-3)


@pytest.fixture(scope="module")
def system():
    return hisnet.assemble(hisnet.load(TRIAXLE))


def run(system, scenario: str, end: float = 0.14):
    sc = system.circuit.scenario(scenario)
    sc.end_time = end
    t, Y, stats = integrate_scenario(system, sc, LOOSE)
    assert stats.success, stats.message
    return t, Y


def test_six_corners_nine_dofs(system):
    mech = system.mech
    assert mech.has_pitch and len(mech.corner_names) == 6
    assert mech.dof_names[:3] == ["body.bounce", "body.roll", "body.pitch"]
    assert len(mech.dof_names) == 9
    assert set(system.circuit.cylinders) == {f"{a}_{s}" for a in AXLES for s in ("left", "right")}


def test_two_circuits_as_designed(system):
    members = [set(m) for m in system.circuit_members]
    assert len(members) == 2
    declared = [m & (CIRCUIT_A | CIRCUIT_B) for m in members]
    assert sorted(declared, key=lambda m: "acc1" not in m) == [CIRCUIT_A, CIRCUIT_B]


def test_roll_pulse_rolls_without_pitching(system):
    t, Y = run(system, "roll_150kNm")
    ix = system.index
    roll, pitch = Y[:, ix("body.roll")], Y[:, ix("body.pitch")]
    assert roll.max() > 0.03  # right side down, some 2 degrees within 30 ms of the pulse
    assert np.abs(pitch).max() < 1e-6 * roll.max()  # front and rear mirror each other
    for a in AXLES:
        assert Y[:, ix(f"wheel.{a}_right.z")].min() < 0 < Y[:, ix(f"wheel.{a}_left.z")].max()
    for side in ("left", "right"):  # front and rear wheels alike, the middle one apart (it is nearer the gas)
        front, rear = Y[:, ix(f"wheel.front_{side}.z")], Y[:, ix(f"wheel.rear_{side}.z")]
        assert np.abs(front - rear).max() < 1e-6 * np.abs(front).max()
    # right side down: circuit B's chambers (right tops, left bottoms) shrink and push oil into acc2,
    # circuit A's grow and draw it from acc1
    assert system.node_pressure(Y, "acc2").max() > system.p_static + 0.3e6
    assert system.node_pressure(Y, "acc1").min() < system.p_static - 0.3e6
    mass = np.array([system.fluid_mass(y) for y in Y])
    assert np.abs(mass / mass[0] - 1.0).max() < 1e-5


def test_pitch_pulse_pitches_without_rolling(system):
    t, Y = run(system, "pitch_100kNm")
    ix = system.index
    pitch, roll = Y[:, ix("body.pitch")], Y[:, ix("body.roll")]
    assert pitch.max() > 0.005  # nose down
    # by symmetry no roll: what is left is the integrator's error, well inside its tolerance (the
    # mass states make the left and right steps differ by round-off: 5e-6 of the pitch measured)
    assert np.abs(roll).max() < 1e-5 * pitch.max()
    front = system.node_pressure(Y, "front_left_top") - system.p_static
    acc = system.node_pressure(Y, "acc1") - system.p_static
    assert np.abs(acc).max() < 0.3 * np.abs(front).max()  # pitch moves oil between the axles
