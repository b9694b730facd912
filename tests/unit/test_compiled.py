"""The compiled kernel (hisnet.assembly.compiled) equals System.rhs, and its grouped Jacobian the finite differences.

Cases: the shipped circuits, and the test circuits of other test modules that use each feature of
the right-hand side (read from their source, not imported): the mixed circuit of
test_jacobian_pattern (orifices, a reservoir, a flow source, a pitching body, entrained air,
single-spool valves) with variants of its fluid (bulk-modulus slope 0 with isothermal air, slope 1
without air), of its valves (bleed only) and of its pipes (resistive, resistive-inertive, steady,
unsteady and no friction, steel and rigid walls in one family); the pipe rigs of test_pipe_models;
the water-hammer line of the validation cases (flow source, steady friction; and rigid and
lossless); the short-stroke strut of test_end_stops; the pipe-only circuit of test_fluid.

States: the static state, random perturbations of it, and states at the edges of every smooth
region: pressures about the cavitation floor and above 20 MPa, spools on their seats, in the seat's
smoothing band, mid-lift, at and beyond their stops, struts beyond and inside their end stops'
bands, accumulators about their precharge; inputs with and without road input and source flows.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("numba")

import hisnet  # noqa: E402
from hisnet.assembly import compiled  # noqa: E402
from hisnet.assembly.system import STOP_EPS, colour_columns  # noqa: E402
from hisnet.physics.components.valves import LIFT_EPS  # noqa: E402
from hisnet.physics.fluid import fluid_enthalpy  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CIRCUITS = ROOT / "circuits"
TESTS = ROOT / "tests"


def constant(path: Path, name: str) -> str:
    """The string constant ``name`` of the module at ``path``, read without importing it."""
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == name for t in node.targets):
            return ast.literal_eval(node.value)
    raise LookupError(f"no constant {name} in {path}")


MIXED = constant(TESTS / "unit" / "test_jacobian_pattern.py", "MIXED")
RIG = constant(TESTS / "unit" / "test_pipe_models.py", "RIG")
CLOSED = constant(TESTS / "unit" / "test_pipe_models.py", "CLOSED")
SHORT = constant(TESTS / "integration" / "test_end_stops.py", "SHORT")
PIPE_ONLY = constant(TESTS / "unit" / "test_fluid.py", "PIPE_ONLY")
LINE = "inner_diameter: 7 mm, wall_thickness: 2 mm, wall_modulus: 210 GPa"
RIGID = "inner_diameter: 7 mm, wall_modulus: rigid"
# pipes of every model in one family, steady segments between unsteady ones
MORE_PIPES = f"""
  line2: {{type: pipe, from: f_bot, to: j1, length: 1 m, {LINE}, model: resistive}}
  line3: {{type: pipe, from: j1, to: acc, length: 0.5 m, {LINE}, model: resistive_inertive, friction: steady}}
  line4: {{type: pipe, from: r_top, to: feed, length: 1 m, {LINE}, segments: 2, friction: steady}}
  line5: {{type: pipe, from: feed, to: j1, length: 1.5 m, {LINE}, segments: 2}}
  line6: {{type: pipe, from: feed, to: j1, length: 1 m, {RIGID}, segments: 3, friction: none}}
  line7: {{type: pipe, from: f_bot, to: acc, length: 0.5 m, {RIGID}, model: resistive_inertive, friction: none}}
initial:"""
# check valves (a two-port family with states of its own): a refill from the tank with a leak,
# and one between two chambers
CHECK_VALVES = """
  cv1: {type: check_valve, from: tank, to: j1, cracking_pressure: 50 kPa, spool_diameter: 6 mm,
        port_diameter: 6 mm, max_lift: 1 mm, spring_stiffness: 5 kN/m, spool_mass: 3 g, leakage_diameter: 0.2 mm}
  cv2: {type: check_valve, from: f_top, to: r_top, cracking_pressure: 0.4 MPa, spool_diameter: 8 mm,
        port_diameter: 8 mm, max_lift: 1.5 mm, spring_stiffness: 20 kN/m, spool_mass: 5 g}
initial:"""


def tank(p_mpa: float) -> str:
    return f"{{type: reservoir, pressure: {p_mpa} MPa}}"


def rig(a: str, b: str, pipe: str) -> str:
    return RIG.format(a=a, b=b, pipe=pipe, mu="0.05 Pa*s", length=1.5, end=0.2)


#: name -> (circuit file or text, scenario whose inputs are used, time inside its inputs)
CASES = {
    "halfcar": (CIRCUITS / "halfcar.yaml", "roll_50kNm", 0.105),
    "fullcar": (CIRCUITS / "fullcar.yaml", "roll_100kNm", 0.105),
    "triaxle": (CIRCUITS / "triaxle.yaml", "roll_150kNm", 0.105),
    "mixed": (MIXED, None, None),
    "mixed_slope0_isothermal_air": (
        MIXED.replace("bulk_modulus_slope: 6", "bulk_modulus_slope: 0").replace(
            "air_fraction: 0.002", "air_fraction: 0.01, air_polytropic_index: 1"
        ),
        None,
        None,
    ),
    "mixed_slope1_no_air": (
        MIXED.replace("bulk_modulus_slope: 6", "bulk_modulus_slope: 1").replace(
            "air_fraction: 0.002", "air_fraction: 0"
        ),
        None,
        None,
    ),
    "mixed_bleed_only": (re.sub(r",\s*(forward|reverse): \{[^}]*\}", "", MIXED), None, None),
    "mixed_one_bleed_only": (re.sub(r",\s*forward: \{[^}]*\}", "", MIXED), None, None),
    "mixed_pipe_models": (MIXED.replace("\ninitial:", MORE_PIPES), None, None),
    # both valves' spools quasi-static, v1's soft and cracking early: perturbed drops reach its seat's
    # band, mid-lift and its stop
    "mixed_quasi_static": (
        MIXED.replace("forward: {cracking_pressure: 1 MPa", "forward: {model: quasi_static, cracking_pressure: 50 kPa")
        .replace(
            "max_lift: 1.5 mm,\n                 spring_stiffness: 20 kN/m, spool_mass: 5 g}",
            "max_lift: 1.5 mm,\n                 spring_stiffness: 5 kN/m}",
        )
        .replace("reverse: {cracking_pressure", "reverse: {model: quasi_static, cracking_pressure"),
        None,
        None,
    ),
    "mixed_check_valves": (MIXED.replace("\ninitial:", CHECK_VALVES), None, None),
    "resistive_between_tanks": (rig(tank(2.1), tank(2.0), "model: resistive"), "hold", 0.1),
    "resistive_to_junction": (rig(tank(2.1), CLOSED, "model: resistive"), "hold", 0.1),
    "resistive_inertive_steady": (rig(CLOSED, tank(2.0), "model: resistive_inertive, friction: steady"), "hold", 0.1),
    "resistive_inertive_unsteady": (rig(CLOSED, tank(2.0), "model: resistive_inertive"), "hold", 0.1),
    "water_hammer": (TESTS / "validation" / "water_hammer.yaml", "closure", 0.0005),
    "water_hammer_rigid_lossless": (
        (TESTS / "validation" / "water_hammer.yaml")
        .read_text()
        .replace("    wall_thickness: 1 mm\n", "")
        .replace("wall_modulus: 200 GPa", "wall_modulus: rigid")
        .replace("friction: steady", "friction: none"),
        "closure",
        0.0005,
    ),
    "end_stops": (SHORT, "lift", 0.02),
    "pipe_only": (PIPE_ONLY % {"slope": 6}, None, None),
}


class Case:
    """A circuit, its system, its compiled kernel and the inputs of its scenario."""

    def __init__(self, name: str):
        source, scenario, t = CASES[name]
        self.name = name
        self.circuit = hisnet.load(source) if isinstance(source, Path) else hisnet.loads(source)
        self.system = s = hisnet.assemble(self.circuit)
        self.kernel = compiled.compile_system(s)
        self.typical = s.layout.typical_array()
        self.kinds = np.array(s.layout.kinds)
        self.scenario = self.circuit.scenario(scenario) if scenario else None
        self.t = t

    def scenario_inputs(self):
        s, sc = self.system, self.scenario
        if sc is None:
            return np.zeros(s.mech.n), np.zeros(len(s.source_names)), None
        return (
            sc.generalised_loads(self.t, s.mech.n),
            sc.source_flows(self.t, s.source_names),
            sc.road_input(self.t, s.mech.corner_names),
        )

    def random_inputs(self, rng, road: bool, flows: bool):
        s = self.system
        n_c = len(s.mech.corner_names)
        f_ext = rng.normal(0.0, 1e4, s.mech.n)
        q_src = rng.uniform(-1e-4, 1e-4, len(s.source_names)) if flows else np.zeros(len(s.source_names))
        z = (rng.uniform(-0.03, 0.03, n_c), rng.uniform(-0.5, 0.5, n_c)) if road else None
        return f_ext, q_src, z

    def assert_same(self, y, f_ext, q_src, road, what=""):
        """Compiled and numpy rates agree to a relative 1e-12, with an absolute floor of 1e-11 of the
        largest rate of the same kind of state (or of a typical size per millisecond, if larger). The
        floor covers rates that are small differences of large terms: numpy's vectorised exp, log and
        power round in the last bit differently from the C library's, and an enthalpy difference
        across a pipe or a pressure rate near equilibrium keeps that bit's absolute size (up to a
        about 1e-12 of its kind's largest rate is seen). The kernel's pressure recovery starts cold,
        as numpy's does (the warm start has its own test)."""
        ref = self.system.rhs(0.0, y, f_ext, q_src, road)
        self.kernel.forget()
        got = self.kernel.rhs(0.0, y, f_ext, q_src, road)
        scale = self.typical / 1e-3
        for kind in set(self.kinds):
            m = self.kinds == kind
            scale[m] = np.maximum(scale[m], np.abs(ref[m]).max())
        assert np.all(np.isfinite(ref)), what
        bad = ~(np.abs(got - ref) <= 1e-12 * np.abs(ref) + 1e-11 * scale)
        names = self.system.layout.names
        assert not bad.any(), (what, [(names[i], ref[i], got[i]) for i in np.nonzero(bad)[0][:5]])


@pytest.fixture(scope="module")
def cases():
    """Each case built once for the module (numba compiles its functions once per machine)."""
    built: dict[str, Case] = {}

    def get(name: str) -> Case:
        if name not in built:
            built[name] = Case(name)
        return built[name]

    return get


# -- states -----------------------------------------------------------------------------------------
def perturbed_state(system, rng, spread=0.3):
    """Every state moved by up to ``spread`` of its typical size; spools from a little into the seat
    to a little into the stop."""
    y = system.initial_state() + rng.uniform(-spread, spread, system.n_states) * system.layout.typical_array()
    for f in system.edge_families:
        if getattr(f, "n_spools", 0):
            y[f.x] = rng.uniform(-0.2, 1.2, f.n_spools) * f.x_max
            y[f.v] = rng.uniform(-0.1, 0.1, f.n_spools)
    return y


def edge_states(system, rng):
    """States at the edges of the smooth regions, with the other states perturbed."""
    n_p = system.n_p
    out = {}
    y = perturbed_state(system, rng)
    # below the gas floor (1 kPa), in the cavity's band (1.5-2.5 kPa), just above it
    y = system.state_at(y, rng.uniform(-1e3, 5e3, n_p))
    out["cavitation"] = y
    y = perturbed_state(system, rng)
    low = rng.random(n_p) < 0.5
    y = system.state_at(y, np.where(low, rng.uniform(0.5e3, 4e3, n_p), rng.uniform(20e6, 40e6, n_p)))
    out["cavitation_and_20_MPa"] = y
    y = perturbed_state(system, rng)
    for f in system.edge_families:
        if getattr(f, "n_spools", 0):
            rest = f.rest_lift()
            x_max = f.x_max
            choices = [
                rest,  # pressed into the seat
                0.3 * rest,
                -0.4 * LIFT_EPS,  # in the seat's smoothing band
                0.6 * LIFT_EPS,
                0.5 * x_max,  # mid-lift
                x_max - 0.3 * LIFT_EPS,  # in the stop's band
                x_max + 0.7 * LIFT_EPS,
                1.3 * x_max,  # beyond the stop
            ]
            table = np.array([np.broadcast_to(c, (f.n_spools,)) for c in choices])
            y[f.x] = table[np.arange(f.n_spools) % len(choices), np.arange(f.n_spools)]
            y[f.v] = rng.uniform(-0.2, 0.2, f.n_spools)
    out["spools"] = y
    # quasi-static spools: each drop set where its rest point is in the seat's band, mid-lift, in the
    # stop's band and beyond it (sigma*dp = (F0 + k*x)/(A_s - K_f*w*x) has free lift x)
    # (of x_max, and of LIFT_EPS beyond that)
    for j, (of_max, of_eps) in enumerate(((0, -0.4), (0, 0.6), (0.5, 0), (1, -0.3), (1, 0.7), (1.3, 0))):
        y = perturbed_state(system, rng)
        p = np.concatenate([system.pressures(y), system.p_fixed])
        set_nodes = set()
        spools = [(f, i) for f in system.edge_families for i in range(getattr(f, "n_static", 0))]
        # those at a fixed pressure first: a drop set later must not move a node an earlier one read
        spools.sort(key=lambda fi: max(fi[0].a[fi[0].qs_valve[fi[1]]], fi[0].z[fi[0].qs_valve[fi[1]]]) < n_p)
        for f, i in spools:
            x = of_max * f.qs_x_max[i] + of_eps * LIFT_EPS
            sigma = f.qs_sigma[i]
            dp = sigma * (f.qs_preload[i] + f.qs_k[i] * x) / (abs(f.qs_face_sigma[i]) - f.qs_kf_width[i] * x)
            a, z = int(f.a[f.qs_valve[i]]), int(f.z[f.qs_valve[i]])
            if a < n_p and a not in set_nodes:
                p[a] = p[z] + dp
                set_nodes.add(a)
            elif z < n_p and z not in set_nodes:
                p[z] = p[a] - dp
                set_nodes.add(z)
        if set_nodes:
            out[f"quasi_static_spools_{j}"] = system.state_at(y, p[:n_p])
    if len(system.stop_corner):
        q = system.mq
        for label, offsets in (("beyond", (2e-4, -3e-4)), ("band", (0.4 * STOP_EPS, -0.6 * STOP_EPS))):
            y = perturbed_state(system, rng)
            y[q] = 0.0  # strut compression = wheel displacement
            for k, c in enumerate(system.stop_corner):
                bump = k % 2 == 0
                s = system.s_bump[k] + offsets[0] if bump else system.s_rebound[k] + offsets[1]
                y[system.mech.wheel[c]] = s
            out[f"end_stops_{label}"] = y
    if system.volume_terms:
        y = perturbed_state(system, rng)
        p = system.pressures(y)
        for fam, idx in system.volume_terms:
            ratios = np.array([0.7, 0.99, 1.0, 1.005, 1.02, 1.3])
            p[idx] = fam.p0 * ratios[np.arange(len(idx)) % len(ratios)]
        y = system.state_at(y, p)
        out["accumulators_at_precharge"] = y
    return out


def simulated_state(case: Case):
    """The state in the middle of the scenario's first load pulse, integrated with the numpy rhs."""
    from scipy.integrate import solve_ivp

    s, sc = case.system, case.scenario
    pulse = sc.loads[0]
    f_ext = sc.generalised_loads(pulse.start, s.mech.n)
    q_src = np.zeros(len(s.source_names))
    end = pulse.start + 0.8 * pulse.duration
    r = solve_ivp(
        lambda t, y: s.rhs(t, y, f_ext, q_src, None),
        (pulse.start, end),
        s.initial_state(),
        method="Radau",
        jac_sparsity=s.jac_sparsity(),
        rtol=1e-4,
        atol=s.atol(1e-4),
    )
    assert r.status == 0, r.message
    return r.y[:, -1], f_ext, q_src


# -- the right-hand side ----------------------------------------------------------------------------
@pytest.mark.parametrize("name", CASES)
def test_rhs_equals_numpy_at_static_and_perturbed_states(cases, name):
    case = cases(name)
    s = case.system
    y0 = s.initial_state()
    case.assert_same(y0, np.zeros(s.mech.n), np.zeros(len(s.source_names)), None, "static state")
    case.assert_same(y0, *case.scenario_inputs(), "static state, scenario inputs")
    rng = np.random.default_rng(20240611)
    for k in range(4):
        y = perturbed_state(s, rng)
        road, flows = bool(k & 1), bool(k & 2)
        case.assert_same(y, *case.random_inputs(rng, road, flows), f"perturbed state {k}, road {road}, flows {flows}")


@pytest.mark.parametrize("name", CASES)
def test_rhs_equals_numpy_at_the_edges_of_the_smooth_regions(cases, name):
    case = cases(name)
    rng = np.random.default_rng(7)
    for label, y in edge_states(case.system, rng).items():
        for road in (False, True):
            case.assert_same(y, *case.random_inputs(rng, road, True), f"{label}, road {road}")


@pytest.mark.parametrize("name", ["halfcar", "mixed", "mixed_slope0_isothermal_air", "mixed_slope1_no_air"])
def test_the_recovered_enthalpy_is_the_fluids_at_the_recovered_pressure(cases, name):
    """The kernel takes each node's enthalpy from the fluid's properties at Newton's last iterate,
    carried over its last step by Taylor's formula (compiled._pressures): it is the fluid's
    enthalpy at the recovered pressure to within what a pressure 1e-14 of itself away would
    change (some 45 eps; the enthalpy at the last iterate alone is 4e-8 to 4e-7 off), at
    perturbed states, in cavities and the gas's continuation, and at 20 to 40 MPa."""
    case = cases(name)
    s, k = case.system, case.kernel
    rng = np.random.default_rng(3)
    states = [perturbed_state(s, rng) for _ in range(3)] + list(edge_states(s, rng).values())
    for y in states:
        k.rhs(0.0, y, *case.random_inputs(rng, False, True))
        p = compiled._fs(k._fp, k._ip, compiled.W_P)[: s.n_p]
        h = compiled._fs(k._fp, k._ip, compiled.W_H)[: s.n_p]
        assert np.isfinite(p).all()
        exact = fluid_enthalpy(p, s.fluid.constants)
        as_pressure = np.abs(h - exact) / s.fluid.specific_volume(p)
        assert np.all(as_pressure <= 1e-14 * np.maximum(np.abs(p), 1e5)), np.max(as_pressure / np.abs(p))


def test_the_cases_cover_every_feature(cases):
    """Every family type, liquid model, air law, pipe model, valve layout and the end stops, flow
    sources and pitch appear in at least one case."""
    seen = set()
    for name in CASES:
        s = cases(name).system
        fl = s.fluid
        seen |= {f.type_name for f in s.families}
        seen.add(f"slope {fl.bulk_modulus_slope:g}" if fl.bulk_modulus_slope in (0.0, 1.0) else "slope other")
        if fl.air_fraction > 0:
            seen.add("isothermal air" if fl.air_polytropic_index == 1.0 else "polytropic air")
        for f in s.edge_families:
            if f.type_name == "pipe":
                seen |= {e["model"] for e in f.elements} | {"friction " + e["friction"] for e in f.elements}
                seen |= {"rigid wall" for e in f.elements if e["wall_modulus"] == "rigid"}
            if f.type_name == "damper_valve":
                spools = [sum(e.values.get(d) is not None for d in ("forward", "reverse")) for e in f.elements]
                seen |= {f"valve with {k} spools" for k in spools}
                seen |= {"quasi-static spool" for _ in range(f.n_static)} | {"dynamic spool" for _ in range(f.n_spools)}
        if len(s.stop_corner):
            seen.add("end stops")
        if s.source_names:
            seen.add("flow source")
        if s.mech.has_pitch:
            seen.add("pitch")
    from hisnet.physics.components import EDGE_TYPES, NODE_TYPES

    expected = set(EDGE_TYPES) | set(NODE_TYPES)
    expected |= {"slope 0", "slope 1", "slope other", "isothermal air", "polytropic air", "end stops"}
    expected |= {"lumped", "resistive_inertive", "resistive", "friction steady", "friction unsteady", "friction none"}
    expected |= {"rigid wall"}
    expected |= {"valve with 0 spools", "valve with 1 spools", "valve with 2 spools", "flow source", "pitch"}
    expected |= {"quasi-static spool", "dynamic spool"}
    assert expected <= seen, expected - seen
    two_port = {cls.type_name for cls in compiled.two_port_families()}
    assert set(compiled.EDGE_TYPES) | two_port == set(EDGE_TYPES) and set(compiled.NODE_TYPES) == set(NODE_TYPES)


def test_rhs_reads_a_read_only_state_and_writes_into_out(cases):
    case = cases("halfcar")
    s, k = case.system, case.kernel
    rng = np.random.default_rng(1)
    y = perturbed_state(s, rng)
    f_ext, q_src, road = case.random_inputs(rng, True, False)
    ref = s.rhs(0.0, y, f_ext, q_src, road)
    frozen = y.copy()
    frozen.flags.writeable = False
    out = np.full(s.n_states, np.nan)
    assert k.rhs(0.0, frozen, f_ext, q_src, road, out) is out
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    np.testing.assert_array_equal(k.rhs(0.0, y, f_ext, q_src, road), out)  # the writable one: the same
    np.testing.assert_array_equal(frozen, y)
    column = np.repeat(y[:, None], 2, axis=1)[:, 1]  # not contiguous: copied, not compiled for
    np.testing.assert_array_equal(k.rhs(0.0, column, f_ext, list(q_src), road), out)


def test_rhs_refuses_arrays_of_the_wrong_size(cases):
    case = cases("halfcar")
    s, k = case.system, case.kernel
    y = s.initial_state()
    f = np.zeros(s.mech.n)
    with pytest.raises(ValueError, match="y has shape"):
        k.rhs(0.0, y[:-1], f, np.zeros(0))
    with pytest.raises(ValueError, match="f_ext"):
        k.rhs(0.0, y, f[:-1], np.zeros(0))
    with pytest.raises(ValueError, match="q_src"):
        k.rhs(0.0, y, f, np.zeros(1))
    with pytest.raises(ValueError, match="out"):
        k.rhs(0.0, y, f, np.zeros(0), None, np.zeros(3))
    with pytest.raises(ValueError, match="out_data"):
        k.jacobian_data(0.0, y, f, np.zeros(0), None, None, np.zeros(3))


# -- the Jacobian -------------------------------------------------------------------------------------
def central_jacobian(system, y, f_ext, q_src, road):
    """Dense d(rhs)/dy of the numpy right-hand side by central differences."""
    typical = system.layout.typical_array()
    J = np.empty((len(y), len(y)))
    for j in range(len(y)):
        h = 1e-6 * max(typical[j], abs(y[j]))
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        J[:, j] = (system.rhs(0.0, yp, f_ext, q_src, road) - system.rhs(0.0, ym, f_ext, q_src, road)) / (yp[j] - ym[j])
    return J


def forward_jacobian(kernel, typical, y, f_ext, q_src, road):
    """Dense d(rhs)/dy by forward differences of the kernel's rhs one column at a time, with the
    steps of CompiledRHS.jacobian and, as it does, each column's pressure recovery started from
    what it kept at ``y``: what its grouped differences must reproduce. ``kernel.jacobian`` is to
    be called after it, which then starts from the same memory."""
    kernel.forget()
    f0 = kernel.rhs(0.0, y, f_ext, q_src, road)
    compiled._keep_recovery(kernel._fp, kernel._ip, False)
    J = np.empty((len(y), len(y)))
    for j in range(len(y)):
        h = np.sqrt(np.finfo(float).eps) * max(abs(y[j]), typical[j]) * (1.0 if y[j] >= 0 else -1.0)
        yp = y.copy()
        yp[j] += h
        compiled._keep_recovery(kernel._fp, kernel._ip, True)
        J[:, j] = (kernel.rhs(0.0, yp, f_ext, q_src, road) - f0) / (yp[j] - y[j])
    kernel.forget()
    return J


JACOBIAN_CASES = ["halfcar", "fullcar", "mixed", "mixed_pipe_models", "mixed_quasi_static", "end_stops", "water_hammer"]


@pytest.mark.parametrize("name", JACOBIAN_CASES)
def test_jacobian_matches_finite_differences_of_the_numpy_rhs(cases, name):
    """At perturbed states (and, on the half car, mid-pulse of its roll scenario): the grouped
    differences approximate the central differences of System.rhs, which have no entry outside the
    pattern, and equal the kernel's own column-by-column forward differences. Entries are compared
    as responses to a typical change of their column, relative to the largest of their row."""
    case = cases(name)
    s, k = case.system, case.kernel
    rng = np.random.default_rng(11)
    pattern = k.jac_pattern.toarray() != 0
    if s.n_states > 50:
        assert pattern.sum() < 0.25 * pattern.size  # a dense pattern would pass trivially
    states = []
    for _ in range(2):
        states.append((perturbed_state(s, rng), *case.random_inputs(rng, True, True)))
    if name == "halfcar":
        y, f_ext, q_src = simulated_state(case)
        assert s.pressures(y).min() < 0.1e6  # a chamber near the cavitation floor, its spools open
        states.append((y, f_ext, q_src, None))
    if name == "end_stops":
        y = edge_states(s, rng)["end_stops_beyond"]
        states.append((y, *case.random_inputs(rng, False, False)))
    typ = case.typical
    k.warm_start(True)  # as in CVODE's runs: each colour from the recovery kept at y
    for y, f_ext, q_src, road in states:
        k.forget()
        J = k.jacobian(0.0, y, f_ext, q_src, road).toarray()
        ref = central_jacobian(s, y, f_ext, q_src, road)
        scaled = np.abs(ref) * typ[None, :]
        row = scaled.max(axis=1, keepdims=True)  # zero for a rate that depends on no state (a roll on y = 0)
        outside = (scaled > 1e-10 * row) & ~pattern
        names = s.layout.names
        assert not outside.any(), [(names[i], names[j]) for i, j in zip(*np.nonzero(outside))][:10]
        # 1e-4: a node's pressure is recovered from its mass, which carries its rounding (eps of the
        # mass, some eps*beta of pressure) into each forward difference of a mass column
        assert np.all(np.abs(J - ref) * typ[None, :] <= 1e-4 * row)
        fwd = forward_jacobian(k, typ, y, f_ext, q_src, road)
        # the body's rows come from the strut forces' differences (compiled.strut_resolved_rows):
        # they agree with differences of the accelerations to those differences' own round-off,
        # some eps * |terms| / step of each entry, sqrt(eps) * |terms| per typical change, |terms|
        # the sizes the acceleration sums (the strut forces through S, the load), over the mass
        slack = np.zeros((len(y), 1))
        resolved = compiled.strut_resolved_rows(s, k.jac_pattern)
        k.rhs(0.0, y, f_ext, q_src, road)
        f_strut = compiled._fs(k._fp, k._ip, compiled.W_FSTRUT)
        terms = (np.abs(np.asarray(s.mech.S)).T @ np.abs(f_strut) + np.abs(f_ext)) / s.mech.mass
        slack[list(resolved), 0] = 8.0 * np.sqrt(np.finfo(float).eps) * terms[list(resolved.values())]
        assert np.all(np.abs(J - fwd) * typ[None, :] <= 1e-12 * row + slack)
        if name in ("halfcar", "fullcar"):  # every body DOF: the colours no longer follow their rows
            assert len(resolved) == s.mech.n - len(s.mech.wheel)
            assert k.n_groups < k.jac_pattern.getnnz(axis=1).max()
    k.warm_start(False)


def test_the_warm_recovery_finds_the_cold_roots_along_a_run(cases):
    """The full car's roll pulse integrated by CVODE, its output states fed in order to the
    right-hand side with the warm start on, each call starting from the last one's roots as in a
    run (a millisecond apart, farther than CVODE's steps): every node's pressure is the cold
    recovery's (System.pressures') to the stopping rule's tolerance on the Newton step, and the
    pressures through the cavity's floor and back are among them. The kernel's cold recovery of
    the whole record, which gives a run's pressure channels, is numpy's to the same tolerance, and
    its flows (a run's flow channels) are System._eval's within what that tolerance moves."""
    from hisnet.assembly.system import NEWTON_PTOL, NEWTON_RTOL
    from hisnet.run.solve import SolverOptions, integrate_scenario

    case = cases("fullcar")
    s, k = case.system, case.kernel
    sc = case.circuit.scenario("roll_100kNm")
    sc.end_time = 0.3
    _, Y, st = integrate_scenario(s, sc, SolverOptions())
    assert st.success
    cold = s.pressures(Y)
    assert cold.min() < 0.01e6  # a chamber at the cavitation floor on the way
    f_ext, q_src, _ = case.random_inputs(np.random.default_rng(3), False, False)
    warm = np.empty_like(cold)
    k.forget()
    k.warm_start(True)
    try:
        for r, y in enumerate(Y):
            k.rhs(0.0, y, f_ext, q_src, None)
            warm[r] = compiled._fs(k._fp, k._ip, compiled.W_P)[: s.n_p]
    finally:
        k.warm_start(False)
    tol = 2.0 * (NEWTON_RTOL * np.abs(cold) + NEWTON_PTOL)
    worst = np.unravel_index(np.argmax(np.abs(warm - cold) / tol), cold.shape)
    assert np.all(np.abs(warm - cold) <= tol), (s.node_names[worst[1]], warm[worst], cold[worst])
    # and the kernel's cold recovery of a record (hisnet.results.record_pressures: a run's channels) is numpy's
    assert np.all(np.abs(k.pressures(Y) - cold) <= tol)
    # and so are its flows of the record (a run's flow channels), within what the pressures' tolerance moves
    ref = np.array([s._eval(0.0, y, p)[1].copy() for y, p in zip(Y, cold)])
    assert np.abs(k.flows(Y) - ref).max() <= 1e-10 * np.abs(ref).max()  # 1.5e-13 seen


def test_a_run_is_the_same_whatever_the_kernel_computed_before_and_radau_starts_cold(cases):
    """A run begins with the kernel's memory forgotten: the half car's roll pulse after a warm call
    at an unrelated state is the first run to the last bit. Radau, whose Newton iteration fails
    once its corrections stop shrinking however small they are, runs on the cold recovery: the
    half car at rest for 0.05 s at rtol 1e-7 takes a few steps (with the warm start on, its
    last-bit differences stalled it near 0.048 s in steps of 1e-9 s)."""
    from hisnet.run.solve import SolverOptions, integrate_scenario

    case = cases("halfcar")
    s, k = case.system, case.kernel
    sc = case.circuit.scenario("roll_50kNm")
    sc.end_time = 0.15
    t0, Y0, st0 = integrate_scenario(s, sc, SolverOptions())
    k.warm_start(True)
    k.rhs(0.0, perturbed_state(s, np.random.default_rng(5)), *case.random_inputs(np.random.default_rng(6), True, True))
    t1, Y1, st1 = integrate_scenario(s, sc, SolverOptions())
    assert st0.success and st1.success and st1.steps == st0.steps
    np.testing.assert_array_equal(Y0, Y1)
    sc.end_time = 0.05
    _, _, st = integrate_scenario(s, sc, SolverOptions(method="Radau", rtol=1e-7, atol_scale=1e-8))
    assert st.success and st.steps < 50


def test_jacobian_data_fills_in_place_with_or_without_f0(cases):
    case = cases("fullcar")
    s, k = case.system, case.kernel
    rng = np.random.default_rng(5)
    y = perturbed_state(s, rng)
    f_ext, q_src, road = case.random_inputs(rng, True, False)
    data = np.full(k.jac_pattern.nnz, np.nan)
    assert k.jacobian_data(0.0, y, f_ext, q_src, road, None, data) is data
    assert k.jacobian_calls == k.n_groups + 1  # the rates at y (and its strut forces), then a colour a call
    assert k.n_groups < s.n_states / 5  # the colouring groups many columns
    f0 = k.rhs(0.0, y, f_ext, q_src, road)
    frozen_y, frozen_f0 = y.copy(), f0.copy()
    frozen_y.flags.writeable = frozen_f0.flags.writeable = False
    again = np.empty_like(data)
    k.jacobian_data(0.0, frozen_y, f_ext, q_src, road, frozen_f0, again)
    assert k.jacobian_calls == k.calls_per_jacobian == k.n_groups + 1  # the strut forces at y still
    np.testing.assert_array_equal(again, data)
    J = k.jacobian(0.0, y, f_ext, q_src, road)
    assert J.format == "csc" and J.has_sorted_indices
    np.testing.assert_array_equal(J.indptr, k.jac_pattern.indptr)
    np.testing.assert_array_equal(J.indices, k.jac_pattern.indices)
    np.testing.assert_array_equal(J.data, data)
    np.testing.assert_array_equal(k.rhs(0.0, y, f_ext, q_src, road), f0)  # the Jacobian left no trace


def test_ordered_view_is_the_kernel_in_another_state_order(cases):
    """What CVODE's band solver calls: rates and Jacobian of the reordered states are the kernel's,
    reordered, and a non-finite rate is reported."""
    case = cases("fullcar")
    s, k = case.system, case.kernel
    rng = np.random.default_rng(11)
    perm = rng.permutation(s.n_states)
    view = k.ordered(perm)
    y = perturbed_state(s, rng)
    f_ext, q_src, road = case.random_inputs(rng, True, True)
    f = k.rhs(0.0, y, f_ext, q_src, road)
    ycv = y[perm]
    ycv.flags.writeable = False
    out = np.empty(s.n_states)
    assert view.rhs_into(0.0, ycv, out, f_ext, q_src, road) is True
    np.testing.assert_array_equal(out, f[perm])
    J = k.jacobian(0.0, y, f_ext, q_src, road, f0=f).toarray()
    M = np.zeros((s.n_states, s.n_states))
    view.jacobian_into(0.0, ycv, f[perm], M, f_ext, q_src, road)
    np.testing.assert_array_equal(M, J[np.ix_(perm, perm)])
    y_bad = y.copy()
    y_bad[s.index("node.front_left_top.m")] = np.nan
    assert view.rhs_into(0.0, y_bad[perm], out, f_ext, q_src, road) is False
    with pytest.raises(ValueError, match="permutation"):
        k.ordered(np.zeros(s.n_states, dtype=int))


def test_pattern_is_the_systems_and_the_colours_are_independent(cases):
    case = cases("halfcar")
    k = case.kernel
    P = k.jac_pattern
    assert (P != (case.system.jac_sparsity() != 0)).nnz == 0
    groups = colour_columns(P)
    assert sorted(j for g in groups for j in g) == list(range(P.shape[1]))
    for g in groups:
        rows = np.concatenate([P.indices[P.indptr[j] : P.indptr[j + 1]] for j in g])
        assert len(rows) == len(set(rows))


# -- refusals -------------------------------------------------------------------------------------------
class _FutureFamily:
    type_name = "magnetorheological_valve"
    kind = "edge"


def test_unknown_family_types_are_refused(monkeypatch):
    system = hisnet.assemble(hisnet.loads(MIXED))
    monkeypatch.setattr(system.edge_families[0], "type_name", "future_valve")
    with pytest.raises(compiled.NotCompilable, match="future_valve"):
        compiled.compile_system(system)
    monkeypatch.undo()
    compiled.compile_system(system)
    monkeypatch.setattr(system, "edge_families", system.edge_families + [_FutureFamily()])
    with pytest.raises(compiled.NotCompilable, match="magnetorheological_valve"):
        compiled.compile_system(system)
    monkeypatch.undo()
    monkeypatch.setattr(system.node_families[0], "type_name", "bellows")
    with pytest.raises(compiled.NotCompilable, match="bellows"):
        compiled.compile_system(system)


def test_subclasses_of_the_known_classes_are_refused(monkeypatch):
    """A subclass may change a law while keeping its type (or the assembler's rhs): refused too."""
    system = hisnet.assemble(hisnet.loads(MIXED))
    orifices = next(f for f in system.edge_families if f.type_name == "orifice")

    class LaminarOrifices(type(orifices)):
        def flows(self, w):
            return self.gain * (w.p_all[self.a] - w.p_all[self.z])

    monkeypatch.setattr(orifices, "__class__", LaminarOrifices)
    with pytest.raises(compiled.NotCompilable, match="'orifice' is a LaminarOrifices"):
        compiled.compile_system(system)
    monkeypatch.undo()

    class Damped(type(system)):
        def rhs(self, t, y, f_ext, q_src, road=None):
            return 0.9 * super().rhs(t, y, f_ext, q_src, road)

    monkeypatch.setattr(system, "__class__", Damped)
    with pytest.raises(compiled.NotCompilable, match="rhs is not System.rhs"):
        compiled.compile_system(system)


def test_other_volume_terms_and_fluids_are_refused(monkeypatch):
    system = hisnet.assemble(hisnet.loads(MIXED))
    fam, idx = system.volume_terms[0]
    monkeypatch.setattr(system, "volume_terms", [(fam, idx), (_FutureFamily(), idx)])
    with pytest.raises(compiled.NotCompilable, match="volume term"):
        compiled.compile_system(system)
    monkeypatch.undo()

    class Oil(type(system.fluid)):
        pass

    monkeypatch.setattr(system, "fluid", Oil(density=870.0, viscosity=0.05, bulk_modulus=1.5e9))
    with pytest.raises(compiled.NotCompilable, match="fluid model 'Oil'"):
        compiled.compile_system(system)


def test_missing_numba_is_refused(monkeypatch):
    system = hisnet.assemble(hisnet.loads(MIXED))
    monkeypatch.setattr(compiled, "available", lambda: False)
    with pytest.raises(compiled.NotCompilable, match="numba is not installed"):
        compiled.compile_system(system)
    assert issubclass(compiled.NotCompilable, Exception)
    assert not issubclass(compiled.NotCompilable, hisnet.SolveError)


def test_importing_hisnet_does_not_import_numba():
    code = "import sys, hisnet, hisnet.assembly.compiled as c; assert 'numba' not in sys.modules; print(c.available())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "True"
