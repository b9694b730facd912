"""Modes at any stiffness of the hydraulics (issue 13): with a near-rigid fluid (bulk modulus
1e15 Pa) linear_modes keeps the vehicle's modes, which tend to the rigid-fluid limit, and flags
them quasi-static. Before, every eigenvalue below 1e-6 of the largest was discarded, and with it
every mechanical mode."""

import math
from pathlib import Path

import numpy as np
import pytest

import hisnet
from hisnet.analysis import jacobian, linear_modes, pressure_jacobian

# cross-connected half car without accumulators: circuit A joins the left top and right bottom
# chambers, B the right top and left bottom. With rigid oil, -A_p s_l + A_a s_r and
# -A_p s_r + A_a s_l are both fixed, so both struts are locked (A_p != A_a): the body and wheels
# move as one on the tyres.
LOCKED = """
name: locked
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: %(beta)s, bulk_modulus_slope: 0}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
    right: {y: -0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
cylinders:
  left: &cyl {corner: left, bore: 40 mm, rod_diameter: 20 mm, stroke: 200 mm, dead_volume_top: 10 ml,
               dead_volume_bottom: 10 ml}
  right: {<<: *cyl, corner: right}
nodes:
  left_top: {type: chamber, cylinder: left, side: top}
  left_bottom: {type: chamber, cylinder: left, side: bottom}
  right_top: {type: chamber, cylinder: right, side: top}
  right_bottom: {type: chamber, cylinder: right, side: bottom}
edges:
  o1: {type: orifice, from: left_top, to: right_bottom, diameter: 3 mm}
  o2: {type: orifice, from: right_top, to: left_bottom, diameter: 3 mm}
initial: {pressure: 2 MPa}
"""


def rigid_fluid_frequencies() -> dict[str, float]:
    """Locked struts: bounce and roll of the whole vehicle on its tyres (Hz), by hand."""
    m_b, inertia, m_u, k_t, b = 700.0, 250.0, 50.0, 200e3, 0.75
    bounce = math.sqrt(2 * k_t / (m_b + 2 * m_u))
    roll = math.sqrt(2 * k_t * b**2 / (inertia + 2 * m_u * b**2))
    return {"bounce": bounce / (2 * math.pi), "roll": roll / (2 * math.pi)}


def test_near_rigid_fluid_keeps_the_vehicle_modes_at_their_rigid_fluid_limit():
    system = hisnet.assemble(hisnet.loads(LOCKED % {"beta": "1e15 Pa"}))
    modes = linear_modes(system)
    vehicle = [m for m in modes if m.mechanical_fraction >= 0.5]
    expected = rigid_fluid_frequencies()
    for label, f in expected.items():
        got = [m for m in vehicle if m.label == label]
        assert got, [(m.label, m.frequency_hz) for m in modes[:8]]
        assert got[0].frequency_hz == pytest.approx(f, rel=1e-3)
        assert got[0].quasi_static


def test_a_compliant_fluid_keeps_the_same_vehicle_modes_unflagged():
    """With oil of 1400 MPa the struts are stiff but not locked: the fluid's compliance in series
    with the tyres puts bounce and roll below the locked limit."""
    system = hisnet.assemble(hisnet.loads(LOCKED % {"beta": "1400 MPa"}))
    modes = {m.label: m for m in linear_modes(system) if m.mechanical_fraction >= 0.5}
    expected = rigid_fluid_frequencies()
    assert modes["bounce"].frequency_hz < expected["bounce"]
    assert modes["roll"].frequency_hz < expected["roll"]


HALFCAR = Path(__file__).resolve().parents[2] / "circuits" / "halfcar.yaml"


def _air_free_half_car(beta: str):
    return hisnet.assemble(hisnet.load(HALFCAR, {"fluid.bulk_modulus": beta, "fluid.air_fraction": 0}))


def test_the_pressure_coordinates_change_no_eigenvalue():
    """The Jacobian in pressure coordinates is the state Jacobian under a smooth change of
    coordinates: at equilibrium their eigenvalues are the same (here on the shipped, aerated half
    car). The state Jacobian needs small steps to agree: a stroke of 1e-6 of its typical size
    moves a pressure at fixed mass by tens of kPa, into the valves' regularised laws (4 % off the
    wheel hop); in pressure coordinates a stroke moves no pressure, and the steps do not matter."""
    system = hisnet.assemble(hisnet.load(HALFCAR))
    by_state = np.linalg.eigvals(jacobian(system, rel_step=1e-8))
    by_pressure = np.linalg.eigvals(pressure_jacobian(system))
    finer = np.linalg.eigvals(pressure_jacobian(system, rel_step=1e-8))
    slow = lambda lam: np.sort_complex(lam[(np.abs(lam) > 1.0) & (np.abs(lam) < 2 * np.pi * 50)])  # noqa: E731
    a, b = slow(by_state), slow(by_pressure)
    assert len(a) == len(b) >= 8  # bounce, roll and two wheel hops, each a conjugate pair
    np.testing.assert_allclose(b, a, rtol=1e-4)
    np.testing.assert_allclose(slow(finer), b, rtol=1e-6)


def test_the_shipped_half_car_with_rigid_oil_keeps_its_vehicle_modes():
    """Air-free oil of 1e15 Pa on the shipped half car: its accumulators' gas keeps the struts
    compliant, so the vehicle's modes are those of any stiff oil (1e12 Pa: the oil's compliance is
    some 1e-6 of the gas's), every one present and labelled, and none grows (a passive system at
    rest). The overdamped (real) modes are left out, as `hisnet modes` does. Before, the
    pressure recovery's round-off (eps*beta, ~1 Pa) swamped the difference steps and no vehicle
    mode was listed."""
    rigid = linear_modes(_air_free_half_car("1e15 Pa"))
    stiff = {m.label: m for m in linear_modes(_air_free_half_car("1e12 Pa")) if m.mechanical_fraction >= 0.5}
    vehicle = [m for m in rigid if m.mechanical_fraction >= 0.5 and m.damped_frequency_hz > 0]
    assert sorted(m.label for m in vehicle) == ["bounce", "roll", "wheel hop", "wheel hop"]
    for m in vehicle:
        if m.label != "wheel hop":
            assert m.frequency_hz == pytest.approx(stiff[m.label].frequency_hz, rel=1e-3)
            assert m.damping_ratio == pytest.approx(stiff[m.label].damping_ratio, rel=1e-2)
    assert max(m.eigenvalue.real for m in rigid) < 0.0


def test_the_linear_response_with_rigid_oil_is_that_of_any_stiff_oil():
    """The roll moment's linear response of the air-free half car at 0 (the static roll
    compliance), 0.5 and 2 Hz: with 1e15 Pa it is that of 1e12 Pa (the oil's compliance is some
    1e-6 of the accumulators' gas), and its resonance's pole is the roll mode of linear_modes.
    Before, the state Jacobian's quotients gave 4.5e-6 rad/(N*m) at 0.5 Hz instead of 1.9e-5, and
    a roll pole at 3.4 Hz even at 1e12 Pa."""
    from hisnet.analysis.frequency import frequency_response

    freqs = [0.0, 0.5, 2.0]
    rigid, stiff = _air_free_half_car("1e15 Pa"), _air_free_half_car("1e12 Pa")
    h_rigid = frequency_response(rigid, "roll_moment", ["body.roll"], freqs).H[:, 0]
    h_stiff = frequency_response(stiff, "roll_moment", ["body.roll"], freqs).H[:, 0]
    np.testing.assert_allclose(h_rigid, h_stiff, rtol=1e-4)
    fr = frequency_response(rigid, "roll_moment", ["body.roll"])
    (peak,) = fr.peaks["body.roll"]
    roll = next(m for m in linear_modes(rigid) if m.label == "roll")
    assert peak.pole_frequency_hz == pytest.approx(roll.frequency_hz, rel=1e-5)
    assert peak.pole_damping_ratio == pytest.approx(roll.damping_ratio, rel=1e-4)
