"""Turbulent orifice flow regularised near zero drop: hisnet.physics.smooth.reg_root and orifice_flow."""

from __future__ import annotations

import math

import numpy as np
import pytest

import hisnet
from hisnet.physics.components.orifices import orifice_flow
from hisnet.physics.smooth import reg_root, reg_root_derivative

RHO = 870.0
CD = 0.7
AREA = math.pi * (1.0e-3) ** 2 / 4.0  # 1 mm hole
DP_T = 5.0e3


def turbulent(dp):
    """The sharp-edged orifice law Q = Cd*A*sqrt(2*dp/rho), signed."""
    return np.sign(dp) * CD * AREA * np.sqrt(2.0 * np.abs(dp) / RHO)


@pytest.mark.parametrize(
    ("ratio", "documented", "tol"),
    [
        # relative error of reg_root against sqrt: (1 + (delta/x)^2)^(-1/4) - 1
        (1.0, -0.159, 0.0005),
        (10.0, -0.0025, 0.00002),
        (100.0, -0.000025, 0.0000002),
    ],
)
def test_flow_error_against_turbulent_law_is_as_documented(ratio, documented, tol):
    dp = ratio * DP_T
    q = orifice_flow(dp, CD * AREA, RHO, DP_T)
    err = q / turbulent(dp) - 1.0
    assert err == pytest.approx(documented, abs=tol)
    assert err == pytest.approx((1.0 + ratio**-2) ** -0.25 - 1.0, rel=1e-9)
    assert err < 0.0  # always below the turbulent law


def test_far_above_transition_equals_turbulent_law():
    dp = np.array([0.5e6, 1e6, 2e6, 5e6])  # 100x-1000x the transition
    q = orifice_flow(dp, CD * AREA, RHO, DP_T)
    assert q == pytest.approx(turbulent(dp), rel=2.5e-5)
    # hand value: 1 mm hole, Cd 0.7, 1 MPa, 870 kg/m^3 -> 0.7 * 7.854e-7 * 47.95 = 2.636e-5 m^3/s
    assert q[1] == pytest.approx(2.636e-5, rel=1e-3)


def test_error_decreases_monotonically_with_drop():
    ratio = np.geomspace(0.1, 1000.0, 60)
    err = orifice_flow(ratio * DP_T, CD * AREA, RHO, DP_T) / turbulent(ratio * DP_T) - 1.0
    assert np.all(np.diff(np.abs(err)) < 0)


def test_flow_is_odd_in_dp():
    dp = np.concatenate([np.geomspace(1.0, 1e7, 40), [0.3 * DP_T, DP_T, 3 * DP_T]])
    q_pos = orifice_flow(dp, CD * AREA, RHO, DP_T)
    q_neg = orifice_flow(-dp, CD * AREA, RHO, DP_T)
    assert np.all(q_pos > 0)
    assert q_neg == pytest.approx(-q_pos, rel=1e-15, abs=0)
    assert orifice_flow(0.0, CD * AREA, RHO, DP_T) == 0.0
    assert np.all(reg_root(-dp, DP_T) == -reg_root(dp, DP_T))


@pytest.mark.parametrize("delta", [1.0, 5.0e3, 1.0e5])
def test_derivative_matches_finite_differences(delta):
    x = delta * np.array([-300.0, -10.0, -1.3, -0.5, -0.01, 0.0, 0.01, 0.2, 1.0, 2.5, 10.0, 300.0])
    h = 1e-5 * delta
    fd = (reg_root(x + h, delta) - reg_root(x - h, delta)) / (2 * h)
    assert reg_root_derivative(x, delta) == pytest.approx(fd, rel=1e-7)
    # second check against the closed form: d/dx x*s^(-1/4) = s^(-1/4) - x^2/2 * s^(-5/4)
    s = x * x + delta * delta
    assert reg_root_derivative(x, delta) == pytest.approx(s**-0.25 - 0.5 * x * x * s**-1.25, rel=1e-12)


def test_derivative_is_finite_at_zero():
    for delta in (1.0, 5.0e3, 1.0e5):
        d0 = reg_root_derivative(0.0, delta)
        assert math.isfinite(d0)
        assert d0 == pytest.approx(1.0 / math.sqrt(delta), rel=1e-14)
    # the true square root's slope diverges at zero; the regularised one is bounded by its value at 0
    x = np.linspace(-50 * DP_T, 50 * DP_T, 2001)
    assert np.max(reg_root_derivative(x, DP_T)) == pytest.approx(1.0 / math.sqrt(DP_T), rel=1e-12)
    # far from zero the slope tends to that of sqrt: 1/(2*sqrt(x))
    big = 1e4 * DP_T
    assert reg_root_derivative(big, DP_T) == pytest.approx(0.5 / math.sqrt(big), rel=1e-6)


def test_orifice_conductance_at_zero_drop():
    # documented: Cd*A0*sqrt(2/rho)/sqrt(dp_t)
    h = 1e-3
    g0 = (orifice_flow(h, CD * AREA, RHO, DP_T) - orifice_flow(-h, CD * AREA, RHO, DP_T)) / (2 * h)
    assert g0 == pytest.approx(CD * AREA * math.sqrt(2.0 / RHO) / math.sqrt(DP_T), rel=1e-9)


def test_assembled_orifice_between_reservoirs():
    """The assembled orifice edge gives the turbulent law with its declared Cd and diameter."""
    text = """
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1500 MPa}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    c: {y: 0 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
nodes:
  hi: {type: reservoir, pressure: 3 MPa}
  lo: {type: reservoir, pressure: 1 MPa}
edges:
  forward: {type: orifice, from: hi, to: lo, diameter: 1 mm, discharge_coefficient: 0.7}
  backward: {type: orifice, from: lo, to: hi, diameter: 2 mm, discharge_coefficient: 0.6}
initial: {pressure: 2 MPa}
"""
    system = hisnet.assemble(hisnet.loads(text))
    _, flows = system._eval(0.0, system.initial_state())
    q = dict(zip(system.flow_names, flows))
    dp = 2.0e6
    # flows are mass flows over the system's reference density; the orifice law uses that density
    rho = system.rho_ref
    assert rho == pytest.approx(RHO, rel=0.005)
    assert q["edge.forward.q"] == pytest.approx(0.7 * AREA * math.sqrt(2 * dp / rho), rel=1e-5)
    assert q["edge.backward.q"] == pytest.approx(-0.6 * 4 * AREA * math.sqrt(2 * dp / rho), rel=1e-5)
    # the mass flow is the orifice law's with that density: rho*Cd*A*sqrt(2*dp/rho) = Cd*A*sqrt(2*rho*dp)
    assert rho * q["edge.forward.q"] == pytest.approx(0.7 * AREA * math.sqrt(2 * dp * rho), rel=1e-5)
