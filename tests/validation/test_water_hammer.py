"""Water hammer: a lumped pipe against Joukowsky's surge and the 4L/c period of a closed line.

The circuit (``water_hammer.yaml``): a constant-pressure reservoir, one steel pipe of length L, and
at its far end a flow_source node that draws a steady flow q0 until t_c, when the flow stops at
once (an instantly closing valve). The classical result for an elastic line (Joukowsky 1898;
Wylie & Streeter, *Fluid Transients in Systems*, 1993, ch. 1-3):

* the closure raises the pressure at the valve by ``rho*c*dv``, ``dv = q0/A``;
* the line then rings as a quarter-wave resonator: the pressure at the closed end alternates between
  ``p_res + rho*c*dv`` and ``p_res - rho*c*dv`` every 2L/c, a period of 4L/c;
* ``c = sqrt(beta_eff/rho)``, ``1/beta_eff = 1/beta + D/(e*E)`` (Korteweg).

A line of N lumped segments rings after the closure (its step response is not a clean square
wave), so the surge is compared through its means over half-periods, not its peak. Its discrete
modes are those of the staggered scheme of :mod:`hisnet.physics.components.pipes`: mirrored about the
closed end (where the pipe lends half a segment) the line is a chain of 2N cells with fixed
pressure at both ends, so mode n has ``omega_n = (2c/l) sin((2n-1)*pi/(4N))``, ``l = L/N``, and the
fundamental's period is ``4L/c * x/sin(x)``, ``x = pi/(4N)``: an error falling as 1/N^2.

The run starts in steady flow (``start: steady``, computed by :func:`hisnet.analysis.steady_state`):
every segment carries q0 and the pressure falls along the line by Poiseuille's laminar drop
``8*pi*mu*L*q0/A^2``, which the tests check against that closed form and against the state built
by hand here (:func:`steady_state`).

Friction is laminar, ``R/I = 8*pi*mu/(rho*A)`` per unit length for every segment, so every mode
decays as ``exp(-alpha*t)``, ``alpha = 4*pi*mu/(rho*A)``; the half-period means are compared with the
surge decayed by that factor (1-3 % here). The period is measured at the closed end from the
peak of the pressure signal's Kaiser-windowed discrete-time Fourier transform (the window's
side lobes are low enough that the odd harmonics, two and more bins away, do not bias the
fundamental's peak).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from scipy import optimize, signal

import hisnet
from hisnet.analysis import jacobian, start_state
from hisnet.assembly.system import pipe_wave_speed
from hisnet.physics.fluid import wave_speed

CIRCUIT = Path(__file__).with_name("water_hammer.yaml")
SEGMENTS = (8, 16, 32, 64)
FINE = 32  # from here on the line must meet the project's tolerances
OPTIONS = hisnet.SolverOptions(method="BDF", rtol=1e-6, atol_scale=1e-6)
#: the line as written (steel wall, steady friction), and a rigid, lossless one: no wall compliance,
#: so c is the fluid's own sqrt(beta/rho), and no friction, so nothing decays
VARIANTS = {
    "steel": {},
    "rigid_lossless": {"edges.line.wall_modulus": "rigid", "edges.line.friction": "none"},
}


@dataclass(frozen=True)
class Line:
    """The case's parameters, read from the circuit file (SI)."""

    length: float
    diameter: float
    area: float
    density: float
    viscosity: float
    wave_speed: float  # from the formula, computed here
    p_res: float
    q0: float  # drawn flow before the closure, m^3/s (positive)
    t_close: float
    friction: str = "steady"

    @property
    def dv(self) -> float:
        return self.q0 / self.area

    @property
    def joukowsky(self) -> float:
        return self.density * self.wave_speed * self.dv

    @property
    def period(self) -> float:
        return 4.0 * self.length / self.wave_speed

    @property
    def alpha(self) -> float:
        """Decay rate of every mode under laminar friction, 1/s (0 for a lossless line)."""
        return 0.0 if self.friction == "none" else 4.0 * math.pi * self.viscosity / (self.density * self.area)

    @property
    def resistance(self) -> float:
        """Laminar resistance per unit length, Pa*s/m^4 (0 for a lossless line)."""
        return 0.0 if self.friction == "none" else 8.0 * math.pi * self.viscosity / self.area**2


def load(segments: int, variant: str = "steel"):
    return hisnet.load(CIRCUIT, overrides={"edges.line.segments": segments, **VARIANTS[variant]})


def line_of(circuit) -> Line:
    e = circuit.edges["line"]
    fl = circuit.fluid
    d, wall, modulus = e["inner_diameter"], e["wall_thickness"], e["wall_modulus"]
    p_res = circuit.nodes["tank"]["pressure"]
    wall_term = 0.0 if modulus == "rigid" else d / (wall * modulus)  # Korteweg's D/(e*E)
    beta_eff = 1.0 / (1.0 / fl.bulk_modulus + wall_term)
    rho = float(fl.rho(p_res))
    flow = circuit.scenario("closure").flows["end"]
    return Line(
        length=e["length"],
        diameter=d,
        area=math.pi * d**2 / 4.0,
        density=rho,
        viscosity=fl.viscosity,
        wave_speed=math.sqrt(beta_eff / rho),
        p_res=p_res,
        q0=-flow.flow,
        t_close=flow.stop,
        friction=e["friction"],
    )


def steady_state(system, line: Line, segments: int) -> np.ndarray:
    """The closed form of the steady start, built by hand: every segment carries q0; the pressure
    falls linearly by the laminar drop R*l*q0 per segment."""
    y = system.initial_state()
    r_seg = line.resistance * (line.length / segments)
    for k in range(segments):
        y[system.index(f"edge.line[{k}].q")] = line.q0
    p = system.pressures(y)
    for k in range(1, segments):
        p[system.node_names.index(f"line[{k}]")] = line.p_res - r_seg * line.q0 * k
    p[system.node_names.index("end")] = line.p_res - r_seg * line.q0 * segments
    return system.state_at(y, p)


@functools.cache
def run(segments: int, variant: str = "steel"):
    """The closure from the file's steady start; with the closed-form end pressure before it."""
    circuit = load(segments, variant)
    system = hisnet.assemble(circuit)
    line = line_of(circuit)
    result = hisnet.simulate(system, "closure", OPTIONS)
    assert result.success, result.solver["message"]
    return result, line, system.node_pressure(steady_state(system, line, segments), "end")


def steady_start(segments: int, friction: str = "steady"):
    """The system, the line and the state the closure starts from (the file's `start: steady`)."""
    circuit = hisnet.load(CIRCUIT, overrides={"edges.line.segments": segments, "edges.line.friction": friction})
    system = hisnet.assemble(circuit)
    return system, line_of(circuit), start_state(system, circuit.scenario("closure"))


def fundamental_period(t: np.ndarray, p: np.ndarray, guess: float) -> float:
    """Period of the strongest spectral line near 1/guess: the peak of the Kaiser-windowed DTFT."""
    w = signal.windows.kaiser(len(t), 14.0)
    x = (p - np.average(p, weights=w)) * w
    tt = t - t[0]

    def minus_amplitude(f):
        return -abs(np.sum(x * np.exp(-2j * np.pi * f * tt)))

    res = optimize.minimize_scalar(
        minus_amplitude, bounds=(0.8 / guess, 1.25 / guess), method="bounded", options={"xatol": 1e-9 / guess}
    )
    return 1.0 / res.x


def closed_end(segments: int, variant: str = "steel"):
    """Time (from the closure on) and pressure above the reservoir's at the closed end."""
    result, line, _ = run(segments, variant)
    keep = result.time >= line.t_close
    return result.time[keep], result["node.end.p"][keep] - line.p_res, line


def half_period_ratios(segments: int, count: int = 4, variant: str = "steel") -> np.ndarray:
    """Mean of (p_end - p_res) over each half-period 2L/c after the closure, with the sign the
    ideal line gives it (+ then -), over Joukowsky's surge decayed by friction to mid-window."""
    t, dp, line = closed_end(segments, variant)
    half = line.period / 2.0
    out = []
    for j in range(count):
        a, b = line.t_close + j * half, line.t_close + (j + 1) * half
        assert t[-1] >= b, "the scenario must cover the half-periods compared"
        window = (t >= a) & (t < b)
        expected = line.joukowsky * math.exp(-line.alpha * (0.5 * (a + b) - line.t_close))
        out.append((-1) ** j * dp[window].mean() / expected)
    return np.array(out)


def period_error(segments: int, variant: str = "steel") -> float:
    t, dp, line = closed_end(segments, variant)
    assert t[-1] - t[0] >= 3.5 * line.period, "the period needs a record of several periods"
    return fundamental_period(t, dp, line.period) / line.period - 1.0


# -- the case itself ------------------------------------------------------------------------------
def test_wave_speed_is_kortewegs():
    """hisnet's wave speed is sqrt(beta_eff/rho) with the wall in series, for this fluid and pipe."""
    circuit = load(8)
    line = line_of(circuit)
    e = circuit.edges["line"]
    c_pkg = wave_speed(circuit.fluid, line.p_res, e["inner_diameter"], e["wall_thickness"], e["wall_modulus"])
    assert c_pkg == pytest.approx(line.wave_speed, rel=1e-12)
    assert pipe_wave_speed(hisnet.assemble(circuit), "line") == pytest.approx(line.wave_speed, rel=1e-12)
    # the wall matters here (about 8 % of the compliance), so a dropped wall term would show
    assert line.wave_speed < 0.97 * math.sqrt(circuit.fluid.bulk_modulus / line.density)


def test_case_is_a_fast_closure_of_a_low_friction_line():
    """Preconditions of the comparison: the closure is instantaneous and the friction is small."""
    circuit = load(8)
    line = line_of(circuit)
    flow = circuit.scenario("closure").flows["end"]
    assert flow.closing_time == 0.0 and flow.start == 0.0
    assert line.alpha * line.period < 0.01  # < 1 % decay per period
    steady_drop = 8.0 * math.pi * line.viscosity / line.area**2 * line.length * line.q0
    assert steady_drop < 0.01 * line.joukowsky
    assert line.p_res - line.joukowsky > 0.25 * line.p_res  # the trough stays far from cavitation


# -- the steady start -----------------------------------------------------------------------------
@pytest.mark.parametrize("friction", ["steady", "unsteady"])
@pytest.mark.parametrize("segments", [8, 64])
def test_steady_start_carries_q0_at_poiseuilles_drop(segments, friction):
    """`start: steady`: every segment carries q0 (to 1e-9), and the pressure falls from the reservoir
    to the closed end by Poiseuille's 8*pi*mu*L*q0/A^2 (to 1e-6). The pipe's momentum equation takes
    the drop as rho_ref*(h(p_a) - h(p_b)) (hisnet.physics.components.pipes), which is the pressure drop times
    rho(p)/rho_ref: lower by P/(2*beta) = 5.7e-7 of it here, to 1e-8. With unsteady friction the
    friction states are zero (they are driven by the flow's acceleration, zero in steady flow), so
    the drop is Poiseuille's too."""
    system, line, y = steady_start(segments, friction)
    q = np.array([y[system.index(f"edge.line[{k}].q")] for k in range(segments)])
    np.testing.assert_allclose(q, line.q0, rtol=1e-9)
    drop = line.p_res - system.node_pressure(y, "end")
    poiseuille = 8.0 * math.pi * line.viscosity * line.length * line.q0 / line.area**2
    beta = system.circuit.fluid.bulk_modulus
    print(
        f"N={segments} {friction}: drop {drop:.6f} Pa, Poiseuille {poiseuille:.6f} Pa, "
        f"ratio - 1 = {drop / poiseuille - 1:.3e}"
    )
    assert abs(drop / poiseuille - 1.0) < 1e-6
    assert abs(drop / poiseuille - 1.0 + poiseuille / (2.0 * beta)) < 1e-8
    friction_states = [i for i, kind in enumerate(system.layout.kinds) if kind == "friction"]
    assert len(friction_states) == (5 * segments if friction == "unsteady" else 0)
    if friction_states:
        assert np.max(np.abs(y[friction_states])) < 1e-15 * line.q0
    # what left through the reservoir and the flow source is counted from the start: none yet
    assert np.all(y[system.bnd] == 0.0)


@pytest.mark.parametrize("segments", [8, 64])
def test_steady_start_is_the_hand_made_state(segments):
    """The format's steady start and the state built by hand (:func:`steady_state`) agree: the
    flows to round-off, the pressures to 1e-9 of the reservoir's. (The hand-made line drops its
    pressure by R*l*q0 a segment, the model by that times rho(p)/rho_ref: 1.4 mPa apart at the
    closed end, where the drop is 2.5 kPa.)"""
    system, line, y = steady_start(segments)
    hand = steady_state(system, line, segments)
    flows = [system.index(f"edge.line[{k}].q") for k in range(segments)]
    np.testing.assert_allclose(y[flows], hand[flows], rtol=1e-14)
    p, p_hand = system.pressures(y), system.pressures(hand)
    print(f"N={segments}: largest pressure difference {np.max(np.abs(p - p_hand)) * 1e3:.3f} mPa")
    np.testing.assert_allclose(p, p_hand, rtol=1e-9)
    others = np.ones(len(y), dtype=bool)
    others[system.pp] = False
    others[flows] = False
    np.testing.assert_array_equal(y[others], hand[others])  # the mechanics at rest, nothing left


@pytest.mark.parametrize("segments", [8, 64])
def test_initial_state_is_steady(segments):
    """The steady start is an equilibrium of the model and the closed-form state: nothing moves
    before t_c."""
    result, line, p_end0 = run(segments)
    before = result.time < line.t_close
    assert before.sum() > 10
    assert np.max(np.abs(result["node.end.p"][before] - p_end0)) < 1e-6 * line.joukowsky
    for k in (0, segments - 1):
        q = result[f"edge.line[{k}].q"][before]
        assert np.max(np.abs(q - line.q0)) < 1e-6 * line.q0


# -- Joukowsky surge ------------------------------------------------------------------------------
@pytest.mark.parametrize("segments", SEGMENTS)
def test_joukowsky_half_period_means(segments):
    """The mean pressure rise over each half-period is Joukowsky's rho*c*dv within 6 %: for the
    first half-period at every N, for each of the first four at N >= 32. (Later half-periods of a
    coarse line fall short: its dispersion dephases the harmonics that make the square wave.)"""
    ratios = half_period_ratios(segments)
    print(f"N={segments}: half-period mean / Joukowsky = {np.round(ratios, 4)}")
    assert abs(ratios[0] - 1.0) < 0.06
    if segments >= FINE:
        assert np.all(np.abs(ratios - 1.0) < 0.06), ratios
    # and the signal is a surge of the right sign, not noise about the reservoir pressure
    assert np.all(ratios > 0.8)


def test_joukowsky_converges_with_segments():
    """The half-period means approach rho*c*dv as the line is refined."""
    deficits = [abs(half_period_ratios(n).mean() - 1.0) for n in SEGMENTS]
    first = [abs(half_period_ratios(n)[0] - 1.0) for n in SEGMENTS]
    print("mean deficit per N:", {n: f"{d:.4f}" for n, d in zip(SEGMENTS, deficits)})
    assert all(b < a for a, b in zip(deficits, deficits[1:])), deficits
    assert all(b < a for a, b in zip(first, first[1:])), first


# -- period ---------------------------------------------------------------------------------------
def test_period_converges_to_4L_over_c():
    """The closed end rings with period 4L/c: within 2 % from 32 segments on, and closer as the
    line is refined."""
    errors = {n: period_error(n) for n in SEGMENTS}
    print("period error T/(4L/c) - 1:", {n: f"{e:.3e}" for n, e in errors.items()})
    for n, err in errors.items():
        if n >= FINE:
            assert abs(err) < 0.02, (n, err)
    mags = [abs(errors[n]) for n in SEGMENTS]
    assert all(b < a for a, b in zip(mags, mags[1:])), errors


def test_period_matches_lumped_line_dispersion():
    """At every N the measured period is the discrete line's fundamental, T_inf * x/sin(x) with
    x = pi/(4N) and one limit T_inf for all N (second-order convergence), and T_inf is 4L/c.

    T_inf is allowed 1e-4 off 4L/c: hisnet compresses the fluid in the wall-expanded volume
    V0*(1 + (D/(e*E))*(p - p_atm)) while the segment inertance keeps the nominal area, which
    lowers c by about (D/(e*E))*(p - p_atm)/2 * (share of the fluid in the compliance), 3.5e-5 here.
    """
    limits = {}
    for n in SEGMENTS:
        x = math.pi / (4 * n)
        limits[n] = (1.0 + period_error(n)) / (x / math.sin(x)) - 1.0
    print("T_inf/(4L/c) - 1 per N:", {n: f"{v:.3e}" for n, v in limits.items()})
    values = np.array(list(limits.values()))
    assert np.ptp(values) < 5e-6, limits
    assert np.all(np.abs(values) < 1e-4), limits


def test_linearised_line_modes():
    """The eigenvalues of the assembled Jacobian (hydraulic block) are the discrete line's modes,
    omega_n = (2c/l) sin((2n-1)*pi/(4N)), all decaying at alpha. (c within 1e-4: see above.)"""
    n = 16
    circuit = load(n)
    system = hisnet.assemble(circuit)
    line = line_of(circuit)
    hyd = np.array([i for i, kind in enumerate(system.layout.kinds) if kind in ("mass", "flow")])
    assert len(hyd) == 2 * n
    jac = jacobian(system, states=hyd)  # at the initial state: every pressure at p_res, no flow
    lam = np.linalg.eigvals(jac)
    omega = np.sort(lam.imag[lam.imag > 0])
    l = line.length / n
    expected = 2.0 * line.wave_speed / l * np.sin((2 * np.arange(1, n + 1) - 1) * math.pi / (4 * n))
    expected = np.sqrt(expected**2 - line.alpha**2)  # damped frequencies
    ratio = omega / expected
    print("Jacobian omega_n / theory - 1:", np.round(ratio - 1.0, 8))
    np.testing.assert_allclose(ratio, 1.0, atol=1e-4)
    assert np.ptp(ratio) < 1e-7  # the dispersion relation itself is exact
    np.testing.assert_allclose(lam.real, -line.alpha, rtol=1e-4)


# -- a rigid, lossless line -----------------------------------------------------------------------
def test_rigid_lossless_line_follows_the_fluids_own_wave_speed():
    """`wall_modulus: rigid` and `friction: none`: c is the fluid's sqrt(beta/rho) at the reservoir
    pressure (1483 m/s, 4 % above the steel line's 1422 m/s), so the period is 4L/c = 26.97 ms. The
    measured period is the lumped line's, 4L/c * x/sin(x) with x = pi/(4N), within 1e-5 (without
    the wall the steel line's 3.5e-5 offset is gone), and the half-period means are Joukowsky's
    rho*c*dv undecayed, within 6 % as for the steel line."""
    n = FINE
    circuit = load(n, "rigid_lossless")
    line = line_of(circuit)
    rho = float(circuit.fluid.rho(line.p_res))
    assert line.wave_speed == pytest.approx(math.sqrt(circuit.fluid.bulk_modulus / rho), rel=1e-14)
    assert pipe_wave_speed(hisnet.assemble(circuit), "line") == pytest.approx(line.wave_speed, rel=1e-12)
    assert line.alpha == 0.0 and line_of(load(n)).wave_speed < 0.97 * line.wave_speed
    x = math.pi / (4 * n)
    err = (1.0 + period_error(n, "rigid_lossless")) / (x / math.sin(x)) - 1.0
    ratios = half_period_ratios(n, variant="rigid_lossless")
    print(
        f"rigid lossless N={n}: c = {line.wave_speed:.3f} m/s, T/(4L/c * x/sin x) - 1 = {err:.2e}, "
        f"half-period means / Joukowsky = {np.round(ratios, 4)}"
    )
    assert abs(err) < 1e-5, err
    assert np.all(np.abs(ratios - 1.0) < 0.06), ratios
