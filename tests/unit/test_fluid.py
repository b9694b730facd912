"""The barotropic fluid (hisnet.physics.fluid.Fluid), pipe-wall compliance, and their use in the assembled model."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.integrate import quad

import hisnet
from hisnet.physics.fluid import P_ATM, Fluid, effective_bulk_modulus, wall_compliance, wave_speed

PLAIN = Fluid(density=870.0, viscosity=0.05, bulk_modulus=1400e6)
SLOPED = Fluid(density=870.0, viscosity=0.05, bulk_modulus=1578e6, bulk_modulus_slope=6.0)
UNIT_SLOPE = Fluid(density=870.0, viscosity=0.05, bulk_modulus=1500e6, bulk_modulus_slope=1.0)
AERATED = Fluid(
    density=870.0,
    viscosity=0.05,
    bulk_modulus=1578e6,
    bulk_modulus_slope=6.0,
    air_fraction=0.002,
    air_polytropic_index=1.4,
)
AERATED_ISO = Fluid(density=870.0, viscosity=0.05, bulk_modulus=1500e6, air_fraction=0.01, air_polytropic_index=1.0)
FLUIDS = {"plain": PLAIN, "sloped": SLOPED, "unit_slope": UNIT_SLOPE, "aerated": AERATED, "aerated_iso": AERATED_ISO}

PRESSURES = np.array([2e4, 0.1e6, 0.5e6, 1e6, 2e6, 5e6, 10e6, 20e6])


def central(f, p, rel=1e-5):
    h = rel * p
    return (f(p + h) - f(p - h)) / (2 * h)


@pytest.mark.parametrize("name", FLUIDS)
def test_density_rate_is_rho_over_beta(name):
    fl = FLUIDS[name]
    drho = central(fl.rho, PRESSURES)
    assert drho == pytest.approx(fl.rho(PRESSURES) / fl.beta(PRESSURES), rel=1e-6)
    assert np.all(drho > 0)


@pytest.mark.parametrize("name", FLUIDS)
def test_density_at_reference_pressure(name):
    fl = FLUIDS[name]
    if fl.air_fraction == 0:
        assert fl.rho(fl.reference_pressure) == pytest.approx(870.0, rel=1e-14)
    else:  # free air adds volume alpha/(1-alpha) of the liquid's at atmospheric pressure
        a = fl.air_fraction
        assert fl.rho(P_ATM) == pytest.approx(870.0 * (1 - a), rel=1e-12)


def test_bulk_modulus_without_air_is_linear_in_pressure():
    assert PLAIN.beta(PRESSURES) == pytest.approx(np.full_like(PRESSURES, 1400e6), rel=1e-14)
    assert SLOPED.beta(PRESSURES) == pytest.approx(1578e6 + 6.0 * PRESSURES, rel=1e-14)
    assert UNIT_SLOPE.beta(PRESSURES) == pytest.approx(1500e6 + PRESSURES, rel=1e-14)


def test_density_closed_forms_without_air():
    p, pr = PRESSURES, P_ATM
    # beta1 = 0: rho0*exp((p - p_r)/beta0)
    assert PLAIN.rho(p) == pytest.approx(870.0 * np.exp((p - pr) / 1400e6), rel=1e-14)
    # beta1 > 0: rho0*(beta(p)/beta(p_r))^(1/beta1)
    b = 1578e6 + 6.0 * p
    br = 1578e6 + 6.0 * pr
    assert SLOPED.rho(p) == pytest.approx(870.0 * (b / br) ** (1 / 6.0), rel=1e-13)
    # hand value: 2 MPa compresses the oil by about 1.9 MPa / 1.58 GPa = 0.12 %
    assert SLOPED.rho(2e6) / 870.0 - 1.0 == pytest.approx(1.9e6 / 1584e6, rel=0.01)


def test_entrained_air_softens_the_fluid_at_low_pressure():
    beta_liq = 1578e6 + 6.0 * PRESSURES
    beta = AERATED.beta(PRESSURES)
    assert np.all(beta < beta_liq)
    assert np.all(np.diff(beta) > 0)
    # mixture, hand calculation per unit liquid mass at 2 MPa:
    #   v_g/v_l = 0.002/0.998 * (0.101325/2)^(1/1.4) = 2.380e-4
    #   1/beta = (1/1590 MPa + 2.380e-4/(1.4*2 MPa)) / (1 + 2.380e-4) -> 1401 MPa
    assert AERATED.beta(2e6) == pytest.approx(1401e6, rel=2e-3)


def test_halfcar_fluid_is_1400_MPa_at_operating_pressure():
    """The file reads the paper's 1400 MPa as aerated oil at 2 MPa (see circuits/halfcar.yaml)."""
    c = hisnet.load(_halfcar())
    assert c.fluid.beta(2.0e6) == pytest.approx(1400e6, rel=2e-3)


# finite differences of h and e = h - p*v: their closed forms subtract numbers of size beta/rho, so the
# step must be large enough that rounding (~1e-16*beta/rho per value) stays far below the change
FD_PRESSURES = np.array([0.5e6, 1e6, 2e6, 5e6, 10e6, 20e6])
RANGES = [(2e4, 0.1e6), (0.1e6, 0.5e6), (0.5e6, 2e6), (2e6, 20e6)]


@pytest.mark.parametrize("name", FLUIDS)
def test_enthalpy_derivative_is_specific_volume(name):
    fl = FLUIDS[name]
    dh = central(fl.enthalpy, FD_PRESSURES, 1e-3)
    assert dh == pytest.approx(fl.specific_volume(FD_PRESSURES), rel=1e-8)
    assert fl.enthalpy(fl.reference_pressure) == pytest.approx(0.0, abs=1e-12)
    # integral form down to low pressure: h(b) - h(a) = integral of v dp
    for a, b in RANGES:
        integral = quad(fl.specific_volume, a, b, epsabs=0, epsrel=1e-12)[0]
        assert fl.enthalpy(b) - fl.enthalpy(a) == pytest.approx(integral, rel=1e-9)


@pytest.mark.parametrize("slope", [0.0, 1.0, 6.0])
def test_enthalpy_of_a_near_rigid_oil_resolves_a_pascal(slope):
    """With 1e15 Pa the enthalpy is some 2e3 J/kg and moves by v = 1.15e-3 J/kg per pascal; a form
    that subtracts near-equal terms (``b*v - b_r/rho``, ``1 - exp(-dp/beta)``) leaves a noise of
    1e-4 J/kg, a tenth of that step, which the pipes' momentum (rho times the enthalpy difference
    of its ends) reads as a pressure difference of 0.1 Pa."""
    fl = Fluid(density=870.0, viscosity=0.05, bulk_modulus=1e15, bulk_modulus_slope=slope)
    p = np.array([0.3e6, 2e6, 7e6])
    dh = fl.enthalpy(p + 1.0) - fl.enthalpy(p - 1.0)
    assert dh == pytest.approx(2.0 * fl.specific_volume(p), rel=1e-9)
    _, _, h = fl.properties(p + 1.0)
    assert h - fl.properties(p - 1.0)[2] == pytest.approx(dh, rel=1e-12)


@pytest.mark.parametrize("name", FLUIDS)
def test_internal_energy_derivative_is_p_over_rho_beta(name):
    fl = FLUIDS[name]

    def rate(p):
        return p / (fl.rho(p) * fl.beta(p))

    de = central(fl.internal_energy, FD_PRESSURES, 1e-3)
    assert de == pytest.approx(rate(FD_PRESSURES), rel=1e-5)
    for a, b in RANGES:
        integral = quad(rate, a, b, epsabs=0, epsrel=1e-12)[0]
        assert fl.internal_energy(b) - fl.internal_energy(a) == pytest.approx(integral, rel=1e-6)


@pytest.mark.parametrize("name", FLUIDS)
def test_dv_dp_matches_finite_differences(name):
    fl = FLUIDS[name]
    assert central(fl.specific_volume, PRESSURES) == pytest.approx(fl.dv_dp(PRESSURES), rel=1e-7)


def test_gas_below_floor_is_continuous():
    """Below 1 kPa the gas volume continues along its tangent: v and dv/dp continuous, still consistent.
    (The cavity of the cavitation floor is moved out of the way: vapour pressure 0, band below 500 Pa.)"""
    gas = dataclasses.replace(AERATED, vapour_pressure=0.0)
    p = np.array([600.0, 800.0, 999.0, 1001.0, 1500.0])
    assert central(gas.specific_volume, p, 1e-6) == pytest.approx(gas.dv_dp(p), rel=1e-6)
    below, above = gas.specific_volume(np.array([1e3 * (1 - 1e-10), 1e3 * (1 + 1e-10)]))
    assert below == pytest.approx(above, rel=1e-8)
    d_below, d_above = gas.dv_dp(np.array([1e3 * (1 - 1e-10), 1e3 * (1 + 1e-10)]))
    assert d_below == pytest.approx(d_above, rel=1e-8)
    integral = quad(gas.specific_volume, 600.0, 1500.0, points=[1e3], epsabs=0, epsrel=1e-12)[0]
    assert gas.enthalpy(1500.0) - gas.enthalpy(600.0) == pytest.approx(integral, rel=1e-7)
    # still a positive, finite modulus: the released gas is very compliant, not singular
    assert 0 < gas.beta(600.0) < gas.beta(1500.0)


# -- cavitation -----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", FLUIDS)
def test_cavity_volume_is_consistent_and_smooth(name):
    """v, dv/dp and h of the cavity agree with each other through and around the band, and the
    cavity is absent above p_v + w and linear in p below p_v - w (compliance 1/(rho0*P_c))."""
    from hisnet.physics.fluid import CAVITY_BAND, CAVITY_STIFFNESS

    fl = FLUIDS[name]
    pv, w = fl.vapour_pressure, CAVITY_BAND
    p = np.array([pv - 3 * w, pv - 1.5 * w, pv - 0.5 * w, pv, pv + 0.5 * w, pv + 1.5 * w, pv + 3 * w])
    assert central(fl.specific_volume, p, 1e-7) == pytest.approx(fl.dv_dp(p), rel=1e-5)
    for a, b in ((pv - 3 * w, pv + 3 * w), (pv - 3 * w, 2e6)):
        integral = quad(fl.specific_volume, a, b, points=[pv - w, pv + w], epsabs=0, epsrel=1e-12)[0]
        assert fl.enthalpy(b) - fl.enthalpy(a) == pytest.approx(integral, rel=1e-8)
    frac = fl.cavity_volume_fraction(p)
    assert frac[-2:] == pytest.approx([0.0, 0.0], abs=0)
    assert frac[0] == pytest.approx(3 * w / CAVITY_STIFFNESS, rel=1e-12)
    assert np.all(np.diff(frac) <= 0)


def test_cavity_floor_holds_a_chamber_pulled_open():
    """A closed mass of oil whose volume is doubled (a chamber pulled open with nothing flowing in)
    settles at most max(w, phi*P_c) = 500 Pa below the vapour pressure, whether or not it holds air
    (entrained air expands first and fills part of the volume: higher pressure, smaller cavity)."""
    from scipy.optimize import brentq

    from hisnet.physics.fluid import CAVITY_BAND, CAVITY_STIFFNESS

    for fl in (PLAIN, AERATED):
        v_static = float(fl.specific_volume(2e6))
        for growth in (1.01, 1.5, 2.0):
            target = growth * v_static
            p = brentq(lambda q, fl=fl, v=target: float(fl.specific_volume(q)) - v, -1e6, 2e6, xtol=1e-9)
            phi = growth - 1.0
            assert p >= fl.vapour_pressure - max(CAVITY_BAND, phi * CAVITY_STIFFNESS) - 1e-6, (fl, growth, p)
            if fl is PLAIN:  # without air only a cavity can fill the volume
                assert p < fl.vapour_pressure + CAVITY_BAND


# -- pipe walls -----------------------------------------------------------------------------------
def test_wall_compliance_table2():
    # D/(e*E) = 7.07 mm / (2 mm * 210 GPa) = 1.6833e-11 1/Pa
    assert wall_compliance(7.07e-3, 2.0e-3, 210e9) == pytest.approx(1.68333e-11, rel=1e-5)


def test_effective_bulk_modulus_table2():
    beta_eff = effective_bulk_modulus(PLAIN, 2e6, 7.07e-3, 2.0e-3, 210e9)
    assert beta_eff == pytest.approx(1.0 / (1.0 / 1400e6 + 7.07e-3 / (2.0e-3 * 210e9)), rel=1e-12)
    # about 1367 MPa: the steel wall costs about 2.3 % of the oil's stiffness
    assert beta_eff == pytest.approx(1367.8e6, rel=2e-4)
    # wave speed sqrt(beta_eff/rho): sqrt(1367.8e6/870.0) ~ 1254 m/s (rho at 2 MPa is 0.14 % higher)
    assert wave_speed(PLAIN, 2e6, 7.07e-3, 2.0e-3, 210e9) == pytest.approx(
        np.sqrt(beta_eff / PLAIN.rho(2e6)), rel=1e-12
    )
    assert wave_speed(PLAIN, 2e6, 7.07e-3, 2.0e-3, 210e9) == pytest.approx(1253, rel=2e-3)


def _halfcar():
    from pathlib import Path

    return Path(__file__).resolve().parents[2] / "circuits" / "halfcar.yaml"


PIPE_ONLY = """
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1400 MPa, bulk_modulus_slope: %(slope)s}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    c: {y: 0 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
nodes:
  a: {type: junction}
  b: {type: junction}
edges:
  line: {type: pipe, from: a, to: b, length: 2 m, inner_diameter: 7.07 mm, wall_thickness: 2 mm,
         wall_modulus: 210 GPa, segments: 4}
initial: {pressure: 2 MPa}
"""


@pytest.mark.parametrize("slope", [0, 6])
@pytest.mark.parametrize("p", [0.5e6, 2.0e6, 8.0e6])
def test_assembled_pipe_has_effective_bulk_modulus(slope, p):
    """m = V/v over every node of a pipe-only circuit; beta_eff = m/(dm/dp) = 1/(1/beta + D/(e*E))."""
    system = hisnet.assemble(hisnet.loads(PIPE_ONLY % {"slope": slope}))
    assert system.n_p == 5  # two ends and three interior nodes
    fl = system.fluid

    def mass(pressure):  # the node states are masses: the pressures are set through state_at
        y = system.state_at(system.initial_state(), pressure)
        V, _ = system.node_volume(y)
        return V / fl.specific_volume(pressure)

    h = 1e-4 * p
    m = mass(p)
    dm = (mass(p + h) - mass(p - h)) / (2 * h)
    expected = 1.0 / (1.0 / (1400e6 + slope * p) + 7.07e-3 / (2.0e-3 * 210e9))
    # the wall term is D/(e*E) of the volume at atmospheric pressure: relative O(C*(p - p_atm)) ~ 1e-4
    assert m / dm == pytest.approx(np.full(5, expected), rel=2e-4)
    assert m / dm == pytest.approx(np.full(5, effective_bulk_modulus(fl, p, 7.07e-3, 2e-3, 210e9)), rel=2e-4)
    # total volume is the pipe's bore volume at atmospheric pressure
    y = system.state_at(system.initial_state(), P_ATM)
    V, _ = system.node_volume(y)
    assert V.sum() == pytest.approx(np.pi * 7.07e-3**2 / 4 * 2.0, rel=1e-12)


def test_assembled_pressure_rate_uses_the_effective_modulus():
    """A flow Q into an end node of volume V raises its pressure at rho_ref*Q/(dm/dp) ~ beta_eff*Q/V."""
    system = hisnet.assemble(hisnet.loads(PIPE_ONLY % {"slope": 6}))
    fl = system.fluid
    y = system.initial_state()
    q = 1e-5  # first segment: 10 ml/s from node a into the pipe, the rest at rest
    y[system.index("edge.line[0].q")] = q
    dy = system.rhs(0.0, y, np.zeros(system.mech.n), np.zeros(0))
    p = 2.0e6
    V, _ = system.node_volume(y)
    a = system.node_names.index("a")
    interior = system.node_names.index("line[1]")
    beta_eff = effective_bulk_modulus(fl, p, 7.07e-3, 2e-3, 210e9)
    # mass balance: dm/dt = -rho_ref*Q at a, +rho_ref*Q at line[1]; m = V/v with v = v(p)
    dm_dp = V / fl.specific_volume(p) / beta_eff
    rho_ref = system.rho_ref  # flows are mass flows over this density
    assert dy[system.pp][a] == pytest.approx(-rho_ref * q / dm_dp[a], rel=2e-4)
    assert dy[system.pp][interior] == pytest.approx(rho_ref * q / dm_dp[interior], rel=2e-4)
    # and nearly the textbook beta_eff*Q/V (rho_ref*v(p) = 1 within 0.2 %)
    assert dy[system.pp][a] == pytest.approx(-beta_eff * q / V[a], rel=3e-3)


class _Counted:
    """A fluid whose law evaluations are counted (entries, not calls)."""

    def __init__(self, fluid):
        self.fluid, self.evaluations = fluid, 0

    def properties(self, p):
        self.evaluations += np.size(p)
        return self.fluid.properties(p)

    def __getattr__(self, name):
        return getattr(self.fluid, name)


@pytest.mark.parametrize("name", sorted(FLUIDS))
def test_the_recovery_stops_on_newtons_predicted_error_with_the_pressures_unchanged(name):
    """recover_pressure given the slope at static pressure (what System.pressures gives it) stops
    once Newton's predicted error is below round-off: the same pressures to the last bit, in fewer
    evaluations of the laws where the start is close (a quiet circuit's nodes). A rigid 1-litre node
    with wall compliance, started from the pressure linearised about 2 MPa, as the assembled model
    starts it."""
    from hisnet.assembly.system import recover_pressure

    fluid, p_s, V0, c_wall = FLUIDS[name], 2e6, 1e-3, 1e-13

    def volume(p):
        return V0 + c_wall * (p - P_ATM), np.full_like(p, c_wall)

    v_s, dv_s, _ = fluid.properties(np.array([p_s]))
    m_s = volume(p_s)[0] / v_s[0]
    cap = -(m_s * dv_s[0] - c_wall) / v_s[0]  # dm/dp at static
    # the small excursions of a quiet circuit (the start is then within a pascal), and large ones
    p_true = p_s * np.concatenate([1.0 + np.linspace(-1e-3, 1e-3, 40), np.geomspace(0.3, 3.0, 10)])
    m = volume(p_true)[0] / fluid.properties(p_true)[0]
    guess = p_s + (m - m_s) / cap
    slope = m * dv_s[0] - c_wall  # g'(p_s) at each mass
    plain, quick = _Counted(fluid), _Counted(fluid)
    before = np.array([recover_pressure(plain, m[[k]], volume, guess[[k]])[0] for k in range(len(m))])
    after = [recover_pressure(quick, m[[k]], volume, guess[[k]], (p_s, slope[[k]]))[0] for k in range(len(m))]
    np.testing.assert_array_equal(after, before)
    np.testing.assert_allclose(before, p_true, rtol=1e-11)
    assert quick.evaluations <= 0.9 * plain.evaluations, (quick.evaluations, plain.evaluations)


def test_the_recovery_starts_at_the_second_order_root():
    """System.start_pressures (recovery_start) carries the linearised pressures to second order:
    with every node of the half car moved 0.1 and 0.2 MPa either way from static, its error is
    below a tenth of the linear one's and falls some eight times when the move halves (third
    order), where the linear one's falls four times (second order)."""
    system = hisnet.assemble(hisnet.load(_halfcar()))
    y0 = system.initial_state()

    def errors(dp):
        p = np.full(system.n_p, system.p_static + dp)
        y = system.state_at(y0, p)
        return np.max(np.abs(system.linear_pressures(y) - p)), np.max(np.abs(system.start_pressures(y) - p))

    for sign in (1.0, -1.0):
        lin_big, start_big = errors(sign * 0.2e6)
        lin_small, start_small = errors(sign * 0.1e6)
        assert start_big < 0.1 * lin_big and start_small < 0.1 * lin_small
        assert 3.0 < lin_big / lin_small < 5.0
        assert start_big / start_small > 6.0
