"""The full car (circuits/fullcar.yaml): 7 DOF, four corners, the two-circuit roll-stiff, warp-free HIS.

Circuit A joins front_left_top, front_right_bottom, rear_left_top, rear_right_bottom and acc1;
circuit B is its mirror with acc2; both accumulators sit at the front axle. What must hold:

* by construction, the net chamber volume of each circuit does not change in pitch or warp, changes
  a lot in roll and a little (rod volume) in bounce; so the quasi-static warp stiffness is the
  springs' alone, far below the roll stiffness;
* bounce and pitch keep the body from rolling and the left and right wheels together (the
  left-right mirror symmetry of the circuit is exact); pitch sends almost no fluid to the
  accumulators; roll barely pitches the body. "Almost" and "barely" are the front-rear asymmetry
  of the accumulators' placement near the front: the rear chambers reach them through the long
  line, so a pressure wave reaches the front tee in pitch and the rear axle is a little stiffer in
  roll (as the paper notes). Bounce pushes the rod volume into the accumulators, so it shows the
  same small front-rear difference;
* a full car made of two identical half cars, with no front-rear coupling and a symmetric body,
  is exactly the half car (circuits/halfcar.yaml) at twice the load;
* fluid mass is conserved and the energy balance closes on the full car, with the road's work
  (a warp ramp of the tyre contacts) and a load's (a pitch pulse).

Runs are short (the first 0.1 s after the pulse, where the peaks and the asymmetries appear) and,
where the property does not need more, at a loose tolerance.
"""

from __future__ import annotations

import csv
import dataclasses
import math

import numpy as np
import pytest
import yaml

import hisnet
from hisnet.faces.cli import EXIT_OK, main
from hisnet.input.scenarios import Load, RoadProfile, Scenario
from hisnet.physics.components.chambers import annulus_area, piston_area
from hisnet.run.solve import SolverOptions, integrate_scenario

CORNERS = ["front_left", "front_right", "rear_left", "rear_right"]
CIRCUIT_A = {"front_left_top", "front_right_bottom", "rear_left_top", "rear_right_bottom", "acc1"}
CIRCUIT_B = {"front_right_top", "front_left_bottom", "rear_right_top", "rear_left_bottom", "acc2"}
# strut compressions (positive in bump) of each motion, over CORNERS
MOTIONS = {
    "bounce": np.array([1.0, 1.0, 1.0, 1.0]),
    "roll": np.array([-1.0, 1.0, -1.0, 1.0]),  # right side down
    "pitch": np.array([1.0, 1.0, -1.0, -1.0]),  # nose down
    "warp": np.array([1.0, -1.0, -1.0, 1.0]),  # front left and rear right raised
}
VALVES = [f"v_{c}_{side}" for c in CORNERS for side in ("top", "bottom")] + ["v_acc1", "v_acc2"]
NO_FLOW_FORCE = {f"edges.{v}.{d}.flow_force_coefficient": 0 for v in VALVES for d in ("forward", "reverse")}
LOOSE = SolverOptions(rtol=1e-3, atol_scale=1e-3)
P_S = 2.0e6


@pytest.fixture(scope="module")
def fullcar_path(halfcar_path):
    return halfcar_path.with_name("fullcar.yaml")


@pytest.fixture(scope="module")
def system(fullcar_path):
    return hisnet.assemble(hisnet.load(fullcar_path))


def run(system, name: str, end_time: float, options=LOOSE, output_interval=1e-3):
    sc = dataclasses.replace(system.circuit.scenario(name), end_time=end_time, output_interval=output_interval)
    r = hisnet.simulate(system, sc, options)
    assert r.success, r.solver["message"]
    return r


def wheels(r) -> np.ndarray:
    return np.column_stack([r[f"wheel.{c}.z"] for c in CORNERS])


def circuit_volume_change(system, strokes) -> np.ndarray:
    """Net chamber volume change of each fluid circuit (m^3) for strut compressions ``strokes``."""
    return np.bincount(system.fluid_circuit, system.B @ strokes)


def circuit_compliance(system) -> np.ndarray:
    """Volume each fluid circuit takes in per unit pressure rise at the static state (m^3/Pa): gas,
    fluid and walls."""
    y0 = system.initial_state()
    V, dV = system.node_volume(y0)
    fl = system.fluid
    p = system.pressures(y0)
    v = fl.specific_volume(p)
    return np.bincount(system.fluid_circuit, v * (dV / v - V * fl.dv_dp(p) / v**2))


def quasi_static_strut_stiffness(system) -> np.ndarray:
    """Linear strut stiffness matrix (N/m, corners x corners) once the fluid of each circuit has had
    time to share one pressure: the springs, plus ``B^T P B`` where ``P`` turns a circuit's volume
    change into its pressure change, 1/C_c."""
    C = circuit_compliance(system)[system.fluid_circuit]
    same = system.fluid_circuit[:, None] == system.fluid_circuit[None, :]
    P = np.where(same, 1.0 / C[:, None], 0.0)
    return np.diag(system.mech.k_s) + system.B.T @ P @ system.B


# -- structure -------------------------------------------------------------------------------------
def test_names_degrees_of_freedom_and_circuits(system):
    assert system.mech.corner_names == CORNERS
    assert system.mech.dof_names == ["body.bounce", "body.roll", "body.pitch"] + [f"wheel.{c}.z" for c in CORNERS]
    members = [set(m) for m in system.circuit_members]
    assert len(members) == 2
    assert CIRCUIT_A <= members[0] and CIRCUIT_B <= members[1]
    assert not system.warnings
    x = system.mech.x
    assert x[0] == x[1] == -x[2] == -x[3] > 0  # centre of gravity midway between the axles


def test_circuit_volume_change_is_zero_in_pitch_and_warp(system):
    """The layout's defining property, from the assembled coupling matrix: per unit of strut
    motion, roll moves 2*(A_p + A_a) into or out of each circuit, bounce the rod volume 2*A_rod,
    pitch and warp nothing."""
    cyl = system.circuit.cylinders["front_left"]
    a_p, a_a = piston_area(cyl["bore"]), annulus_area(cyl["bore"], cyl["rod_diameter"])
    dv = {k: circuit_volume_change(system, e) for k, e in MOTIONS.items()}
    assert dv["roll"] == pytest.approx([2 * (a_p + a_a), -2 * (a_p + a_a)], rel=1e-12)
    assert dv["bounce"] == pytest.approx([-2 * (a_p - a_a)] * 2, rel=1e-12)
    assert np.abs(dv["pitch"]).max() < 1e-15
    assert np.abs(dv["warp"]).max() < 1e-15
    # the same for the body's own degrees of freedom (chamber volume per unit bounce, roll, pitch)
    body = np.column_stack([np.bincount(system.fluid_circuit, system.BS[:, k]) for k in range(3)])
    assert np.abs(body[:, 2]).max() < 1e-15  # pitch
    assert np.abs(body[:, 1]).min() > 1e-3  # roll, m^3/rad


def test_quasi_static_warp_stiffness_is_the_springs_alone_far_below_roll(system):
    K = quasi_static_strut_stiffness(system)
    k_s = system.mech.k_s[0]

    def mode(e):  # stiffness per corner of a strut motion pattern, N/m
        return e @ K @ e / (e @ e)

    assert mode(MOTIONS["warp"]) == pytest.approx(k_s, rel=1e-9)
    assert mode(MOTIONS["pitch"]) == pytest.approx(k_s, rel=1e-9)
    assert mode(MOTIONS["bounce"]) < 1.2 * k_s  # the rod volume only
    assert mode(MOTIONS["roll"]) > 3 * mode(MOTIONS["warp"])
    y = system.mech.y
    roll = y @ K @ y  # N*m/rad at the struts
    assert 120e3 < roll < 400e3  # about twice the half car's (the paper's half car: 124 kN*m/rad)


# -- the paper's impulses --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def bounce(system):
    # at the default tolerance: the mirror symmetry below is checked to 1e-9, and at rtol 1e-3 the
    # solver's own left-right differences grow to that by 0.2 s (to 5e-4 of the bounce by 0.7 s,
    # measured to 1.5 s); at the default they stay below 1e-8 of it over those 1.5 s
    return run(system, "bounce_100kN", 0.2, options=SolverOptions())


@pytest.fixture(scope="module")
def pitch(system):
    return run(system, "pitch_100kNm", 0.2)


@pytest.fixture(scope="module")
def roll(system):
    return run(system, "roll_100kNm", 0.2)


def test_bounce_keeps_the_body_level_and_the_wheels_together(bounce):
    z = bounce["body.bounce"]
    zmax = np.abs(z).max()
    assert z.max() == zmax and zmax > 0.03  # pushed up, by centimetres
    assert np.abs(bounce["body.roll"]).max() < 1e-9 * zmax / 0.75  # exact mirror symmetry
    w = wheels(bounce)
    wmax = np.abs(w).max()
    assert np.abs(w[:, 0] - w[:, 1]).max() < 1e-8 * wmax  # left and right alike
    assert np.abs(w[:, 2] - w[:, 3]).max() < 1e-8 * wmax
    # front and rear alike up to the accumulators' placement (the rod volume goes to the front)
    assert np.abs(w[:, 0] - w[:, 2]).max() < 0.03 * wmax
    assert np.abs(bounce["body.pitch"]).max() * 1.3 < 0.02 * zmax


def test_pitch_sends_almost_no_fluid_to_the_accumulators(pitch):
    th = pitch["body.pitch"]
    assert th.max() > 0.02  # nose down, by degrees
    # no roll but the integrator's: the pressure recovery stops within 1e-10 of each pressure (plus
    # 1e-5 Pa), which lets mirror nodes differ by that much, and the run's error control lets the
    # difference grow to its tolerance's scale. Measured to 1.5 s: at rtol 1e-4 (the default) the
    # roll stays below 3e-9 of the pitch; at this run's rtol 1e-3, 1.1e-7 at 0.2 s and at most 9e-6
    # (at 0.4 s, then decaying), since the unsteady-friction terms are held to their own typical
    # sizes (hisnet.physics.components.pipes.friction_typical; 7e-7 before). A real asymmetry (a
    # corner's line or valve unlike its mirror's) would be some 1e-3
    assert np.abs(pitch["body.roll"]).max() < 1e-5 * th.max()
    w = wheels(pitch)
    assert np.abs(w[:, 0] - w[:, 1]).max() < 1e-5 * np.abs(w).max()
    chambers = np.column_stack([pitch[f"node.{c}_{s}.p"] for c in CORNERS for s in ("top", "bottom")])
    swing = np.abs(chambers - P_S).max()
    assert swing > 1e6  # the chambers see MPa
    for acc in ("acc1", "acc2"):
        dev = np.abs(pitch[f"node.{acc}.p"] - P_S).max()
        assert dev < 0.02 * swing and dev < 30e3, acc  # the paper: constant at 2.0 MPa


def test_roll_barely_pitches_the_body(roll):
    phi = roll["body.roll"]
    assert 0.04 < phi.max() < 0.12  # the paper: 0.083 rad at 0.185 s
    assert 0.15 < roll.time[np.argmax(phi)] < 0.2
    assert np.abs(roll["body.pitch"]).max() < 0.02 * phi.max()
    w = wheels(roll)
    front, rear = np.abs(w[:, 1]).max(), np.abs(w[:, 3]).max()
    assert abs(front - rear) < 0.1 * front  # the paper: front and rear "very similar"
    # right side down: circuit B (acc2, the right top chambers) is compressed, A expanded
    assert roll["node.acc2.p"].max() > 4e6 and roll["node.acc1.p"].min() < 1.5e6
    assert roll["node.front_right_top.p"].max() > 5e6 and roll["node.rear_right_top.p"].max() > 5e6


# -- the half car is a special case ----------------------------------------------------------------
def two_half_cars(halfcar_text: str) -> str:
    """circuits/halfcar.yaml at both axles (names prefixed front_/rear_), no front-rear coupling,
    body of twice the mass and roll inertia with the centre of gravity midway: YAML text."""
    half = yaml.safe_load(halfcar_text)
    full = {k: half[k] for k in ("fluid", "initial", "solver")}
    body = half["vehicle"]["body"]
    full["vehicle"] = {
        "body": {"mass": "1400 kg", "roll_inertia": "500 kg*m^2", "pitch_inertia": "2000 kg*m^2"},
        "corners": {},
    }
    paper_body = {k: v for k, v in body.items() if k != "cg_height"}  # the handling geometry is no part of it
    assert paper_body == {"mass": "700 kg", "roll_inertia": "250 kg*m^2"}
    full["cylinders"], full["nodes"], full["edges"] = {}, {}, {}
    for axle, x in (("front", "1.3 m"), ("rear", "-1.3 m")):

        def ren(name, axle=axle):
            return f"{axle}_{name}"

        for name, corner in half["vehicle"]["corners"].items():
            full["vehicle"]["corners"][ren(name)] = {**corner, "x": x}
        for name, cyl in half["cylinders"].items():
            full["cylinders"][ren(name)] = {**cyl, "corner": ren(cyl["corner"])}
        for name, node in half["nodes"].items():
            node = dict(node)
            if node["type"] == "chamber":
                node["cylinder"] = ren(node["cylinder"])
            full["nodes"][ren(name)] = node
        for name, edge in half["edges"].items():
            full["edges"][ren(name)] = {**edge, "from": ren(edge["from"]), "to": ren(edge["to"])}
    full["scenarios"] = {
        "roll_100kNm": {
            "end_time": "0.2 s",
            "loads": [{"kind": "roll_moment", "value": "100 kN*m", "start": "0.1 s", "duration": "0.01 s"}],
        }
    }
    return yaml.safe_dump(full, sort_keys=False)


def test_two_identical_half_cars_are_exactly_the_half_car(halfcar_path):
    # Radau: its steps and Newton iterates are those of the half car (an RMS norm over duplicated
    # states); CVODE's band LU orders the doubled system differently, so its iterates differ
    # within the tolerance (4e-5 of the pressure swing), which would hide what this test checks
    options = SolverOptions(method="Radau", rtol=1e-6, atol_scale=1e-6)
    half = hisnet.assemble(hisnet.load(halfcar_path))
    full = hisnet.assemble(hisnet.loads(two_half_cars(halfcar_path.read_text()), file="two_half_cars.yaml"))
    assert full.mech.has_pitch and len(full.circuit_members) == 4
    sc = dataclasses.replace(half.circuit.scenario("roll_50kNm"), end_time=0.2)
    rh = hisnet.simulate(half, sc, options)
    rf = hisnet.simulate(full, "roll_100kNm", options)
    assert rh.success and rf.success
    np.testing.assert_array_equal(rh.time, rf.time)
    pairs = [("body.roll", "body.roll"), ("body.bounce", "body.bounce")]
    for axle in ("front", "rear"):
        pairs += [(f"wheel.{s}.z", f"wheel.{axle}_{s}.z") for s in ("left", "right")]
        pairs += [(f"node.{n}.p", f"node.{axle}_{n}.p") for n in ("left_top", "right_top", "right_bottom", "acc2")]
        pairs += [("valve.v_right_top.lift", f"valve.{axle}_v_right_top.lift")]
    for h, f in pairs:
        scale = np.abs(rh[h] - rh[h][0]).max()
        assert scale > 0, h
        assert np.abs(rf[f] - rh[h]).max() < 1e-5 * scale, (h, f)
    # by symmetry no pitch at all: what is left is the round-off of the nodes' pressure recovery
    # (Newton to 1e-10 of the pressure, hisnet.assembly.system), some 1e-11 rad
    assert np.abs(rf["body.pitch"]).max() < 1e-10
    assert rh["body.roll"].max() > 0.05  # the run reached the roll peak's neighbourhood


# -- invariants: fluid mass and energy, with road and load work --------------------------------------
@pytest.fixture(scope="module")
def twist_then_pitch(fullcar_path):
    """A warp ramp of the tyre contacts (5 mm in 30 ms), then a 20 kNm pitch pulse; tight tolerance,
    fine output grid, no flow forces (the one non-conservative model term)."""
    system = hisnet.assemble(hisnet.load(fullcar_path, overrides=NO_FLOW_FORCE))
    road = {c: [RoadProfile("ramp", 0.005 * e, start=0.01, duration=0.03)] for c, e in zip(CORNERS, MOTIONS["warp"])}
    sc = Scenario(
        "twist_then_pitch",
        end_time=0.08,
        output_interval=2.5e-4,
        loads=[Load("pitch_moment", 20e3, start=0.05, duration=0.01)],
        road=road,
    )
    t, Y, stats = integrate_scenario(system, sc, SolverOptions(rtol=1e-4, atol_scale=1e-5))
    assert stats.success, stats.message
    return system, sc, t, Y


def energy_with_road(system, sc, t, Y):
    """Stored energy (J) with each tyre's deflection measured from its road, the power the road
    puts in through the tyres, F_t*z_r', and the dissipation with the tyre dampers working on
    z_r' - z_w' (W), at each output time. ``System.energy`` and ``System.power`` take a flat road;
    the tyre terms are replaced here."""
    mech = system.mech
    energy, road_power, dissipated = [], [], []
    for tk, y in zip(t, Y):
        zr, zr_dot = sc.road_input(tk, mech.corner_names)
        zw, vw = y[system.mq][mech.wheel], y[system.mv][mech.wheel]
        flat_tyres = 0.5 * np.sum(mech.k_t * zw**2)
        energy.append(system.energy(y)["total"] - flat_tyres + 0.5 * np.sum(mech.k_t * (zw - zr) ** 2))
        flat_dampers = np.sum(mech.c_t * vw**2)
        dissipated.append(system.power(y)["dissipated"] - flat_dampers + np.sum(mech.c_t * (zr_dot - vw) ** 2))
        tyre_force = mech.k_t * (zr - zw) + mech.c_t * (zr_dot - vw)
        road_power.append(np.sum(tyre_force * zr_dot))
    return np.array(energy), np.array(road_power), np.array(dissipated)


def test_fluid_mass_of_each_circuit_is_conserved_on_the_full_car(twist_then_pitch):
    system, _, _, Y = twist_then_pitch
    mass = np.array([system.fluid_mass(y) for y in Y])
    assert mass.shape[1] == 2
    assert np.abs(mass / mass[0] - 1.0).max() < 1e-8
    p = system.pressures(Y)
    assert p.max() - p.min() > 1e6


def test_energy_balance_closes_with_road_and_load_work(twist_then_pitch):
    system, sc, t, Y = twist_then_pitch
    energy, road_power, dissipated = energy_with_road(system, sc, t, Y)
    assert dissipated.min() >= 0.0
    load = sc.loads[0]
    inside = (t >= load.start - 1e-12) & (t <= load.start + load.duration + 1e-12)
    load_work = np.trapezoid(load.value * Y[inside, system.index("body.pitch.dot")], t[inside])
    road_work = np.trapezoid(road_power, t)
    lost = np.trapezoid(dissipated, t)
    assert road_work > 5.0 and load_work > 5.0  # some 19 J and 9 J
    balance = energy[-1] - energy[0] - (load_work + road_work - lost)
    assert abs(balance) < 2e-3 * (load_work + road_work), (energy[-1] - energy[0], load_work, road_work, lost)
    after = t >= load.start + load.duration  # every input has ended: a passive system only loses
    assert np.diff(energy[after]).max() <= 1e-6 * energy[after][0]


def accumulator_share(get) -> float:
    """Largest accumulator pressure departure over the largest chamber pressure departure;
    ``get(name)`` gives the history of node pressure ``name``."""
    acc = np.column_stack([get(f"node.{n}.p") for n in ("acc1", "acc2")])
    chambers = np.column_stack([get(f"node.{c}_{s}.p") for c in CORNERS for s in ("top", "bottom")])
    return np.abs(acc - P_S).max() / np.abs(chambers - P_S).max()


def test_warp_barely_moves_the_accumulators(twist_then_pitch, roll):
    """During the warp ramp (before the pitch pulse) the chambers swing by about a megapascal and the
    accumulators by about a percent of that; in roll they follow the chambers (the paper: acc2
    "closely resembles" the top-right cylinder)."""
    sim, sc, t, Y = twist_then_pitch
    during = t < sc.loads[0].start
    strokes = Y[during][:, sim.mq] @ sim.mech.S.T
    assert np.abs(strokes @ MOTIONS["warp"] / 4).max() > 1e-3  # the struts really warp
    assert np.abs(sim.pressures(Y[during]) - P_S).max() > 0.5e6
    assert accumulator_share(lambda name: sim.node_pressure(Y[during], name[len("node.") : -len(".p")])) < 0.05
    assert accumulator_share(roll.__getitem__) > 0.3


# -- command line ----------------------------------------------------------------------------------
@pytest.mark.parametrize("scenario", ["roll_100kNm", "bounce_100kN", "pitch_100kNm", "warp"])
def test_every_scenario_runs_from_the_command_line(fullcar_path, tmp_path, scenario):
    out = tmp_path / scenario
    code = main(["run", str(fullcar_path), "--scenario", scenario, "--end-time", "0.12", "--out", str(out), "-q"])
    assert code == EXIT_OK
    with open(out / "timeseries.csv", newline="") as fh:
        header = next(csv.reader(fh))
    for name in ["body.pitch [rad]", "node.acc1.p [Pa]", "node.acc2.p [Pa]"] + [f"wheel.{c}.z [m]" for c in CORNERS]:
        assert name in header, name
    for c in CORNERS:
        assert f"node.{c}_top.p [Pa]" in header and f"node.{c}_bottom.p [Pa]" in header


def test_full_car_scenarios_are_the_papers(system):
    sc = system.circuit.scenarios
    # beside the handling manoeuvres (hisnet.analysis.handling) and the rough roads (hisnet.analysis.ride)
    paper = {n for n in sc if not n.startswith(("handling_", "road_", "hump_"))}
    assert paper == {"roll_100kNm", "bounce_100kN", "pitch_100kNm", "warp"}
    for name, (kind, value) in {
        "roll_100kNm": ("roll_moment", 100e3),
        "bounce_100kN": ("bounce_force", 100e3),
        "pitch_100kNm": ("pitch_moment", 100e3),
    }.items():
        (ld,) = sc[name].loads
        assert (ld.kind, ld.value, ld.start, ld.duration) == (kind, pytest.approx(value), 0.1, 0.01)
        assert sc[name].end_time == 3.0
    warp = sc["warp"]
    assert warp.end_time == 3.0 and not warp.loads
    z, _ = warp.road_input(1.0, CORNERS)
    assert z == pytest.approx(0.03 * MOTIONS["warp"])
    assert math.isclose(warp.road["front_left"][0].duration, 0.3)
