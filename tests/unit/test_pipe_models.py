"""Pipe models (hisnet.physics.components.pipes): resistive, resistive-inertive, lumped, and `segments: auto`.

Closed forms: a resistive pipe between two fixed pressures carries the Hagen-Poiseuille flow; a
resistive-inertive pipe's flow follows a pressure step as 1 - exp(-t/tau), tau = (rho*L/A)/R; a
lumped line's modes approach the half-wave n*c/(2L) (both ends closed) and the quarter-wave
(2n-1)*c/(4L) (one end held at a fixed pressure) frequencies as sin(x)/x, x = pi*f*L/(N*c), and
`segments: auto` holds every mode below `max_frequency` within its 1 %. Then the assembled system:
the declared Jacobian pattern covers each model, and each model conserves fluid mass and closes the
energy balance on the half car.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from test_jacobian_pattern import check_pattern  # noqa: E402  (tests/unit is on sys.path)

import hisnet
from hisnet.analysis import jacobian
from hisnet.assembly.system import pipe_wave_speed
from hisnet.physics.components.pipes import AUTO_TOLERANCE, mode_frequency_ratio, segments_for
from hisnet.run.solve import SolverOptions, integrate_scenario

HALFCAR = Path(__file__).resolve().parents[2] / "circuits" / "halfcar.yaml"
LINES = ("line_1a", "line_1b", "line_2a", "line_2b")

# One pipe between two ends; water-like fluid of constant bulk modulus and no air, so that the wave
# speed is sqrt(beta_eff/rho) exactly and the pressure swing does not change it.
RIG = """
fluid: {{density: 870 kg/m^3, viscosity: {mu}, bulk_modulus: 1400 MPa, bulk_modulus_slope: 0, air_fraction: 0,
        reference_pressure: 2 MPa}}
vehicle:
  body: {{mass: 700 kg, roll_inertia: 250 kg*m^2}}
  corners:
    left: {{y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}}
nodes:
  a: {a}
  b: {b}
edges:
  line: {{type: pipe, from: a, to: b, length: {length} m, inner_diameter: 7.07 mm, wall_thickness: 2 mm,
         wall_modulus: 210 GPa, {pipe}}}
initial: {{pressure: 2 MPa}}
scenarios:
  hold: {{end_time: {end} s, output_interval: 0.5 ms}}
"""
CLOSED = "{type: junction, volume: 0 ml}"  # the pipe lends it half a segment's volume


def tank(p_mpa: float) -> str:
    return f"{{type: reservoir, pressure: {p_mpa} MPa}}"


def rig(a: str, b: str, pipe: str, mu="0.05 Pa*s", length=1.5, end=0.2):
    return hisnet.assemble(hisnet.loads(RIG.format(a=a, b=b, pipe=pipe, mu=mu, length=length, end=end)))


def poiseuille(system, length=1.5, d=7.07e-3) -> float:
    """Laminar resistance 128*mu*L/(pi*d^4), Pa*s/m^3."""
    return 128.0 * system.fluid.viscosity * length / (math.pi * d**4)


def exact_drop(system, p_a: float, p_b: float) -> float:
    """rho_ref*(h(p_a) - h(p_b)): the drop the models drive the flow with (p_a - p_b to O(dp/beta))."""
    h = system.fluid.enthalpy(np.array([p_a, p_b]))
    return system.rho_ref * float(h[0] - h[1])


# -- closed forms --------------------------------------------------------------------------------
def test_resistive_pipe_carries_the_hagen_poiseuille_flow():
    """Two reservoirs 0.1 MPa apart, a stateless pipe between: Q = pi*d^4*dp/(128*mu*L)."""
    system = rig(tank(2.1), tank(2.0), "model: resistive")
    assert system.n_states == system.mech.n * 2  # no flow state, no pressure state
    result = hisnet.simulate(system, "hold")
    q = result["edge.line.q"]
    R = poiseuille(system)
    assert np.allclose(q, exact_drop(system, 2.1e6, 2.0e6) / R, rtol=1e-12)
    assert q[-1] == pytest.approx(0.1e6 / R, rel=1e-4)  # Hagen-Poiseuille on p_a - p_b itself
    assert q[-1] == pytest.approx(8.176e-5, rel=1e-3)  # by hand: pi*(7.07 mm)^4*0.1 MPa/(128*0.05*1.5 m)


def test_resistive_pipes_in_series_split_the_drop_by_their_resistances():
    """Reservoir - 1.5 m pipe - junction - 0.5 m pipe - reservoir: the junction settles where the
    two laminar flows are equal, p_j = p_a - (p_a - p_b)*R1/(R1 + R2)."""
    text = RIG.format(a=tank(2.1), b=CLOSED, mu="0.05 Pa*s", length=1.5, end=0.05, pipe="model: resistive")
    text = text.replace(
        "initial:",
        "  line2: {type: pipe, from: b, to: c, length: 0.5 m, inner_diameter: 7.07 mm, "
        "wall_thickness: 2 mm, wall_modulus: 210 GPa, model: resistive}\ninitial:",
    )
    text = text.replace("edges:", "  c: {type: reservoir, pressure: 2 MPa}\nedges:")
    system = hisnet.assemble(hisnet.loads(text))
    assert system.n_p == 1  # the junction, which holds half of each pipe's volume
    area = math.pi * 7.07e-3**2 / 4
    assert system.v_rigid[0] == pytest.approx(area * (1.5 + 0.5) / 2)
    result = hisnet.simulate(system, "hold")
    r1, r2 = poiseuille(system, 1.5), poiseuille(system, 0.5)
    p_j = result["node.b.p"][-1]
    assert p_j == pytest.approx(2.1e6 - 0.1e6 * r1 / (r1 + r2), rel=1e-6)
    assert result["edge.line.q"][-1] == pytest.approx(result["edge.line2.q"][-1], rel=1e-6)


@pytest.mark.parametrize("friction", ["steady", "unsteady"])
def test_resistive_inertive_step_response(friction):
    """A pressure step across one resistive-inertive pipe: Q(t) = (dp/R)*(1 - exp(-t/tau)) with
    tau = L/R = (rho*l/A)/(128*mu*l/(pi*d^4)) = d^2/(32*nu), 27 ms here. Unsteady friction adds its
    five weighting states; it resists the early, fast rise more and reaches the same final flow."""
    system = rig(tank(2.1), tank(2.0), f"model: resistive_inertive, friction: {friction}", end=0.25)
    kinds = system.layout.count_by_kind()
    assert kinds["flow"] == 1 and kinds.get("friction", 0) == (5 if friction == "unsteady" else 0)
    # BDF2's global error is a few times its local tolerance: 1e-9 keeps it below the 1e-6 bound
    result = hisnet.simulate(system, "hold", hisnet.SolverOptions(rtol=1e-9, atol_scale=1e-9))
    t, q = result.time, result["edge.line.q"]
    R = poiseuille(system)
    inertance = system.rho_ref * 1.5 / (math.pi * 7.07e-3**2 / 4)
    tau = inertance / R
    assert tau == pytest.approx((7.07e-3) ** 2 / (32 * system.fluid.viscosity / system.rho_ref), rel=1e-12)
    assert tau == pytest.approx(0.0272, rel=2e-3)
    q_inf = exact_drop(system, 2.1e6, 2.0e6) / R
    closed = q_inf * (1.0 - np.exp(-t / tau))
    if friction == "steady":
        assert np.max(np.abs(q - closed)) < 1e-6 * q_inf
    else:
        assert np.all(q <= closed + 1e-9 * q_inf)  # more friction while the flow accelerates
        assert q[np.searchsorted(t, tau)] < 0.95 * closed[np.searchsorted(t, tau)]
        assert q[-1] == pytest.approx(q_inf, rel=0.02)  # 9 time constants later: nearly steady


def test_resistive_inertive_is_the_one_segment_lumped_line():
    a = rig(CLOSED, tank(2.0), "model: resistive_inertive")
    b = rig(CLOSED, tank(2.0), "model: lumped, segments: 1")
    assert a.layout.names == b.layout.names
    rng = np.random.default_rng(7)
    y = a.initial_state() + rng.uniform(-0.3, 0.3, a.n_states) * a.layout.typical_array()
    f, q = np.zeros(a.mech.n), np.zeros(0)
    assert np.array_equal(a.rhs(0.0, y, f, q), b.rhs(0.0, y, f, q))


# -- lumped line modes and the N rule -------------------------------------------------------------
def line_modes(a: str, b: str, pipe: str):
    """Natural frequencies (Hz, |lambda|/2pi: friction shifts only the damped ones) of the line's
    hydraulic states at rest, and the wave speed. Water-like viscosity: nearly lossless."""
    system = rig(a, b, pipe, mu="1 mPa*s")
    hyd = np.arange(system.pp.start, system.n_states)
    lam = np.linalg.eigvals(jacobian(system, states=hyd))
    return np.sort(np.abs(lam[lam.imag > 1.0])) / (2 * math.pi), pipe_wave_speed(system, "line")


END_CASES = {
    "half-wave": (CLOSED, CLOSED, lambda n, c, L: n * c / (2 * L)),  # both ends closed
    "quarter-wave": (tank(2.0), CLOSED, lambda n, c, L: (2 * n - 1) * c / (4 * L)),  # one end held
}


@pytest.mark.parametrize("case", END_CASES)
def test_lumped_line_modes_approach_the_exact_line(case):
    """The first mode converges to c/(2L) or c/(4L) as 1/N^2, and every mode is the exact one times
    sin(x)/x, x = pi*f*L/(N*c) (within 5e-5: hisnet compresses the wall-expanded volume while the
    inertance keeps the nominal area, which lowers c by some 2e-5)."""
    a, b, exact = END_CASES[case]
    errors = []
    for n in (2, 4, 8, 16, 32, 64):
        f, c = line_modes(a, b, f"segments: {n}, friction: steady")
        assert len(f) == n
        fe = exact(np.arange(1, n + 1), c, 1.5)
        predicted = np.array([mode_frequency_ratio(x, 1.5, c, n) for x in fe])
        np.testing.assert_allclose(f / fe, predicted, atol=5e-5)
        errors.append(abs(f[0] / fe[0] - 1.0))
    print(case, "first-mode error per N:", np.round(errors, 6))
    assert errors[-1] < 2e-4  # 64 segments: within 0.02 % of c/(2L) or c/(4L)
    # second order while the discretisation dominates the 2e-5 offset of c (N from 2 to 16)
    ratios = np.array(errors[:3]) / np.array(errors[1:4])
    assert np.all((ratios > 3.5) & (ratios < 4.2)), ratios


@pytest.mark.parametrize("case", END_CASES)
@pytest.mark.parametrize("mode", [1, 2, 3])
def test_auto_segments_hold_every_mode_below_max_frequency(case, mode):
    """`segments: auto` with max_frequency at the exact frequency of mode 1, 2 or 3: every mode up to
    it lies within 1 %; one segment fewer would put the top one outside (the rule is the fewest)."""
    a, b, exact = END_CASES[case]
    _, c = line_modes(a, b, "segments: 1")
    f_max = exact(mode, c, 1.5)
    f, _ = line_modes(a, b, f"segments: auto, max_frequency: {f_max:.6f} Hz, friction: steady")
    n = len(f)
    assert n == segments_for(1.5, c, f_max)
    fe = exact(np.arange(1, n + 1), c, 1.5)
    below = fe <= f_max * (1 + 1e-9)
    assert below.sum() == mode
    err = np.abs(f[below] / fe[below] - 1.0)
    assert np.all(err <= AUTO_TOLERANCE), err
    if n > 1:
        fewer, _ = line_modes(a, b, f"segments: {n - 1}, friction: steady")
        assert abs(fewer[mode - 1] / fe[mode - 1] - 1.0) > AUTO_TOLERANCE


def test_auto_segments_with_finite_end_volumes():
    """Between a 20 ml and a 5 ml junction the modes are not the ideal ones; against a 256-segment
    line, `segments: auto` still holds the modes below max_frequency within 1 %."""
    a, b = "{type: junction, volume: 20 ml}", "{type: junction, volume: 5 ml}"
    ref, c = line_modes(a, b, "segments: 256, friction: steady")
    for f_max in (1000.0, 2000.0):
        f, _ = line_modes(a, b, f"segments: auto, max_frequency: {f_max} Hz, friction: steady")
        below = ref < f_max
        assert below.sum() >= 2
        err = np.abs(f[: below.sum()] / ref[below] - 1.0)
        assert np.all(err <= AUTO_TOLERANCE), (f_max, err)


def test_auto_rule_in_numbers():
    """N = ceil(pi*f*L/(x*c)) with sin(x)/x = 0.99: about 12.8*f*L/c."""
    assert segments_for(1.5, 1254.0, 100.0) == 2
    assert segments_for(0.5, 1254.0, 100.0) == 1
    assert segments_for(1.5, 1254.0, 400.0) == 7
    assert segments_for(1.5, 1254.0, 1000.0) == math.ceil(12.8 * 1000 * 1.5 / 1254)
    assert 1.0 - mode_frequency_ratio(1000.0, 1.5, 1254.0, segments_for(1.5, 1254.0, 1000.0)) <= 0.01
    assert segments_for(1.5, 1254.0, 1000.0, tolerance=0.001) > 3 * segments_for(1.5, 1254.0, 1000.0)
    with pytest.raises(ValueError):
        segments_for(1.5, 1254.0, 100.0, tolerance=0.5)


def test_halfcar_auto_segments_at_the_default_max_frequency():
    """The default max_frequency (400 Hz) on the half car's lines: 7 segments for 1.5 m, 3 for 0.5 m;
    `hisnet check` reports the resolved counts."""
    overrides = {f"edges.{n}.segments": "auto" for n in LINES}
    system = hisnet.assemble(hisnet.load(HALFCAR, overrides=overrides))
    pipes = next(f for f in system.edge_families if f.type_name == "pipe")
    assert dict(zip(pipes.names, pipes.n_seg)) == {"line_1a": 3, "line_1b": 7, "line_2a": 3, "line_2b": 7}
    assert system.layout.count_by_kind()["flow"] == 20
    c = pipe_wave_speed(system, "line_1b")
    assert segments_for(1.5, c, 400.0) == 7 and 1.0 - mode_frequency_ratio(400.0, 1.5, c, 7) <= AUTO_TOLERANCE
    # the damper spools' natural frequency, sqrt(k/m)/(2 pi), lies below the default
    assert math.sqrt(20e3 / 5e-3) / (2 * math.pi) < 400.0
    from hisnet.faces.inspect import inspect_system

    report = inspect_system(system)
    assert {p["name"]: p["segments"] for p in report["pipes"]} == dict(zip(pipes.names, pipes.n_seg))


@pytest.mark.parametrize(
    ("value", "ok"), [("auto", True), (8, True), ("autp", False), (0, False), (2.5, False), ("8", False)]
)
def test_segments_accepts_an_integer_or_auto(value, ok):
    overrides = {"edges.line_1a.segments": value}
    if ok:
        hisnet.load(HALFCAR, overrides=overrides)
    else:
        with pytest.raises(hisnet.CircuitError) as info:
            hisnet.load(HALFCAR, overrides=overrides)
        assert "edges.line_1a.segments" in str(info.value)


# -- the assembled system with each model -------------------------------------------------------------
MIXED = {
    "edges.line_1a.model": "resistive",
    "edges.line_1b.model": "resistive_inertive",
    "edges.line_2a.segments": "auto",
    "edges.line_2b.model": "resistive",
}


@pytest.mark.parametrize(
    "overrides",
    [
        MIXED,
        {f"edges.{n}.model": "resistive" for n in LINES},
        {f"edges.{n}.model": "resistive_inertive" for n in LINES},
    ],
    ids=["mixed", "all_resistive", "all_resistive_inertive"],
)
def test_jacobian_pattern_covers_every_model(overrides):
    system = hisnet.assemble(hisnet.load(HALFCAR, overrides=overrides))
    pattern, covered = check_pattern(system, seed=11, n_states=2)
    assert covered.sum() >= 0.95 * pattern.sum()


def test_resistive_flow_couples_its_end_pressures_in_the_pattern():
    system = hisnet.assemble(hisnet.load(HALFCAR, overrides=MIXED))
    P = system.jac_sparsity().toarray() != 0
    ix = system.index
    assert P[ix("node.j_left_top.m"), ix("node.j_acc1.m")]  # line_1a is resistive: no state between
    assert P[ix("node.j_acc1.m"), ix("node.j_left_top.m")]
    assert not P[ix("node.j_left_top.m"), ix("node.j_right_bottom.m")]


NO_FLOW_FORCE = {
    f"edges.{v}.{d}.flow_force_coefficient": 0
    for v in ("v_left_top", "v_right_top", "v_left_bottom", "v_right_bottom", "v_acc1", "v_acc2")
    for d in ("forward", "reverse")
}


@pytest.mark.parametrize("model", ["resistive", "resistive_inertive", "auto"])
def test_fluid_mass_and_energy_with_each_model(halfcar_path, model):
    """Closed circuits with every line in one model: each circuit's fluid mass is conserved and the
    energy balance (stored energy change = load work - dissipation) closes, as for the lumped line
    (tests/integration/test_conservation.py)."""
    overrides = dict(NO_FLOW_FORCE)
    for n in LINES:
        overrides[f"edges.{n}.{'segments' if model == 'auto' else 'model'}"] = model
    circuit = hisnet.load(halfcar_path, overrides=overrides)
    system = hisnet.assemble(circuit)
    scenario = circuit.scenario("roll_50kNm")
    scenario.end_time = 0.16
    scenario.output_interval = 2.5e-4
    t, Y, stats = integrate_scenario(system, scenario, SolverOptions(rtol=1e-7, atol_scale=1e-8))
    assert stats.success
    mass = np.array([system.fluid_mass(y) for y in Y])
    assert mass.shape[1] == 2
    assert np.abs(mass / mass[0] - 1.0).max() < 1e-6
    p = system.pressures(Y)
    assert p.max() - p.min() > 3e6  # the fluid really was compressed
    energy = np.array([system.energy(y)["total"] for y in Y])
    n = system.mech.n
    dissipated = np.array([system.power(y, scenario.generalised_loads(tk, n))["dissipated"] for tk, y in zip(t, Y)])
    assert dissipated.min() >= -1e-12 * dissipated.max()
    load = scenario.loads[0]
    inside = (t >= load.start - 1e-12) & (t <= load.start + load.duration + 1e-12)
    work = np.trapezoid(load.value * Y[:, system.index("body.roll.dot")][inside], t[inside])
    lost = np.trapezoid(dissipated, t)
    assert work > 100.0
    assert abs(energy[-1] - energy[0] - (work - lost)) < 2e-3 * work


# -- lossless lines (friction: none) and rigid walls (wall_modulus: rigid) ------------------------------
WALL = "wall_thickness: 2 mm,\n         wall_modulus: 210 GPa"


def rigid_rig(a: str, b: str, pipe: str, end=0.2, output_interval="0.5 ms"):
    """The rig with a rigid wall (no wall_thickness) and the given output interval."""
    text = RIG.format(a=a, b=b, pipe=pipe, mu="0.05 Pa*s", length=1.5, end=end)
    assert WALL in text
    text = text.replace(WALL, "wall_modulus: rigid").replace(
        "output_interval: 0.5 ms", f"output_interval: {output_interval}"
    )
    return hisnet.loads(text)


def test_rigid_wall_wave_speed_is_the_fluids():
    """A rigid line has no wall compliance, and its wave speed is the fluid's own sqrt(beta/rho) at
    the static pressure: sqrt(1400 MPa / 870 kg/m^3) = 1268.5 m/s here (1253.9 m/s in the steel
    wall of the other tests); `segments: auto` resolves with it."""
    circuit = rigid_rig(CLOSED, CLOSED, "segments: auto, max_frequency: 2 kHz")
    assert circuit.edges["line"]["wall_modulus"] == "rigid" and circuit.edges["line"]["wall_thickness"] is None
    system = hisnet.assemble(circuit)
    assert np.all(system.c_wall == 0.0)
    c = pipe_wave_speed(system, "line")
    closed = math.sqrt(1400e6 / 870.0)
    assert c == pytest.approx(closed, rel=1e-12)
    assert c == pytest.approx(math.sqrt(float(system.fluid.beta(system.p_static)) / system.rho_ref), rel=1e-12)
    pipes = next(f for f in system.edge_families if f.type_name == "pipe")
    assert pipes.n_seg == [segments_for(1.5, closed, 2000.0)]
    steel = rig(CLOSED, CLOSED, "segments: 4")
    assert pipe_wave_speed(steel, "line") < 0.99 * closed


@pytest.mark.parametrize("wall", ["rigid", "steel"])
@pytest.mark.parametrize("model", ["lumped", "resistive_inertive"])
def test_lossless_line_modes_are_the_chains(model, wall):
    """A lossless line (friction: none) between two closed ends: no resistance, no friction state, and
    its modes are the chain's of N inertances rho*l/A between the compliances A*l/beta_eff with half
    of one at each end. Mirrored about each closed end the half-volume end node is an interior node
    of a periodic chain, so the pressures are cos(j*k*pi/N) and

        omega_k = (2c/l) sin(k*pi/(2N)),  k = 1..N,  l = L/N

    (the exact line's k*pi*c/L times sin(x)/x, x = k*pi/(2N)), undamped. With a rigid wall the
    agreement is to the Jacobian's finite differences (2e-8); a steel wall lowers c by 1.6e-5 (the
    wall-expanded volume, see test_lumped_line_modes_approach_the_exact_line)."""
    for n in (1, 2, 4, 8, 16) if model == "lumped" else (1,):
        pipe = f"model: {model}, friction: none" + (f", segments: {n}" if model == "lumped" else "")
        system = hisnet.assemble(rigid_rig(CLOSED, CLOSED, pipe)) if wall == "rigid" else rig(CLOSED, CLOSED, pipe)
        kinds = system.layout.count_by_kind()
        assert kinds["flow"] == n and "friction" not in kinds
        pipes = next(f for f in system.edge_families if f.type_name == "pipe")
        assert np.all(pipes.resistance == 0.0) and pipes.n_uf == 0
        hyd = np.arange(system.pp.start, system.n_states)
        lam = np.linalg.eigvals(jacobian(system, states=hyd))
        omega = np.sort(lam.imag[lam.imag > 1.0])
        c = pipe_wave_speed(system, "line")
        expected = 2.0 * c / (1.5 / n) * np.sin(np.arange(1, n + 1) * math.pi / (2 * n))
        assert len(omega) == n
        np.testing.assert_allclose(omega / expected, 1.0, atol=1e-7 if wall == "rigid" else 2e-5)
        assert np.max(np.abs(lam.real)) < 1e-9 * omega.max()  # undamped


def _peak_frequency(t, x, guess: float) -> float:
    """The frequency near ``guess`` of the highest peak of the Kaiser-windowed DTFT of ``x(t)``."""
    from scipy import optimize, signal

    w = signal.windows.kaiser(len(t), 14.0)
    xw = (x - np.average(x, weights=w)) * w
    tt = t - t[0]
    res = optimize.minimize_scalar(
        lambda f: -abs(np.sum(xw * np.exp(-2j * np.pi * f * tt))),
        bounds=(0.8 * guess, 1.25 * guess),
        method="bounded",
        options={"xatol": 1e-9 * guess},
    )
    return float(res.x)


def _impulse_run(friction: str, rtol: float, segments: int = 4):
    """A closed rigid line, at rest at 2 MPa but for a flow of 1e-5 m^3/s in its first segment (a
    surge of rho*c*Q/A = 0.28 MPa), for 20 ms: times, states, the system, the stored energy."""
    pipe = f"segments: {segments}, friction: {friction}"
    circuit = rigid_rig(CLOSED, CLOSED, pipe, end=0.02, output_interval="0.05 ms")
    system = hisnet.assemble(circuit)
    y0 = system.initial_state()
    y0[system.index("edge.line[0].q")] = 1e-5
    options = SolverOptions(rtol=rtol, atol_scale=rtol)
    t, Y, stats = integrate_scenario(system, circuit.scenario("hold"), options, y0=y0)
    assert stats.success
    return t, Y, system, np.array([system.energy(y)["total"] for y in Y])


def test_lossless_line_conserves_energy_and_rings_at_the_chains_frequency():
    """After a flow impulse the lossless line's stored energy (fluid kinetic and compression) stays
    what the impulse gave it, (1/2)(rho*l/A)*Q^2, to the solver's tolerance (BDF's own damping of
    the line modes: the drift falls with rtol), while steady friction dissipates most of it in the
    same 20 ms, exactly what the dissipated power integrates to. The pressure at a closed end rings
    at the lowest mode of the chain, omega_1 = (2c/l) sin(pi/(2N))."""
    drifts = {}
    for rtol in (1e-8, 1e-9):
        t, Y, system, energy = _impulse_run("none", rtol)
        kick = 0.5 * system.rho_ref * (1.5 / 4) / (math.pi * 7.07e-3**2 / 4) * 1e-5**2
        assert energy[0] == pytest.approx(kick, rel=1e-9)
        drifts[rtol] = np.max(np.abs(energy / energy[0] - 1.0))
        assert max(system.power(y)["dissipated"] for y in Y) == 0.0
    print("lossless line, relative energy drift per rtol:", drifts)
    assert drifts[1e-9] < 1e-5 and drifts[1e-9] < 0.3 * drifts[1e-8]
    c = pipe_wave_speed(system, "line")
    f1 = 2.0 * c / (1.5 / 4) * math.sin(math.pi / 8) / (2.0 * math.pi)
    measured = _peak_frequency(t, system.pressures(Y)[:, system.node_names.index("a")], f1)
    print(f"lowest mode {measured:.4f} Hz, closed form {f1:.4f} Hz: {measured / f1 - 1:.2e}")
    assert measured == pytest.approx(f1, rel=3e-5)

    t, Y, system, energy = _impulse_run("steady", 1e-8)
    dissipated = np.array([system.power(y)["dissipated"] for y in Y])
    lost = np.concatenate([[0.0], np.cumsum(0.5 * (dissipated[1:] + dissipated[:-1]) * np.diff(t))])
    print(f"steady friction: {1 - energy[-1] / energy[0]:.3f} of the energy lost")
    assert energy[-1] < 0.5 * energy[0]  # steady friction takes most of it
    assert np.max(np.abs(energy + lost - energy[0])) < 1e-3 * energy[0]  # and the balance closes
