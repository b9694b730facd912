"""Handling: the lateral-load geometry, its located errors, and the static roll gradient against the
roll-axis model's closed forms (Gillespie 1992 ch. 6; Barton & Fieldhouse 2018 eq. 3.18), written here
from the springs', tyres' and masses' values of the shipped cars.

Closed forms used (per unit lateral acceleration, phi the body's roll, positive a_y to the left):

* springs alone, each axle i a spring pair in series with its tyre pair: ``K_s,i = k_s t_i^2/2``,
  ``K_t,i = k_t t_i^2/2``, ``K_i = 1/(1/K_s,i + 1/K_t,i)``; the body moment ``m_s h'`` and the weight
  moment ``m_s g h' phi`` pass the springs and tyres, the couple ``C_i`` of the roll centres and
  unsprung masses the tyres only (it rolls the axle by ``C_i/K_t,i``). The axle moments
  ``M_i = K_i (phi - C_i/K_t,i)`` add to the body's, so
  ``phi/a_y = (m_s h' + sum K_i C_i/K_t,i) / (sum K_i - m_s g h')``;
* any car with its roll centres and wheel stations on the ground (``C_i = 0``):
  ``phi/a_y = m_s h / (K_phi - m_s g h)``, with ``K_phi`` the car's roll stiffness on its tyres
  against a pure moment (``static_stiffness``), the issue's closed form;
* the steady overturning moment of the tyre loads: ``sum_i dF_i t_i = m a_y h + m_s g h' phi``
  (``m a_y h`` the whole car's, the second term the rolled body's weight shift).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import hisnet
from hisnet.analysis import handling, static_stiffness
from hisnet.errors import CircuitError

CIRCUITS = Path(__file__).resolve().parents[2] / "circuits"
G = 9.80665
SPRINGS_ONLY = {"cylinders": None, "nodes": None, "edges": None}  # the circuits removed


def _car(name: str, over: dict | None = None):
    path = CIRCUITS / f"{name}.yaml"
    return hisnet.assemble(hisnet.load(path, overrides=over))


def _without_cg_height(name: str, over: dict | None = None):
    """The shipped car without ``body.cg_height`` (and so without its handling scenarios)."""
    path = CIRCUITS / f"{name}.yaml"
    text = path.read_text().split("  # Handling: prescribed")[0]
    text = "\n".join(ln for ln in text.splitlines() if not ln.lstrip().startswith("cg_height:"))
    return hisnet.assemble(hisnet.loads(text, str(path), overrides=over))


def _corners(name):
    return ["left", "right"] if name == "halfcar" else ["front_left", "front_right", "rear_left", "rear_right"]


def _issues(text: str):
    with pytest.raises(CircuitError) as exc:
        hisnet.loads(text, "car.yaml")
    return exc.value.issues


# -- geometry ---------------------------------------------------------------------------------------
def test_half_car_geometry_and_lateral_loads_by_hand():
    mech = _car("halfcar").mech
    assert mech.roll_arm == pytest.approx(0.55 - 0.10)
    assert mech.tracks == pytest.approx([1.5])
    assert mech.weight_roll_coefficient == pytest.approx(700 * G * 0.45)
    gain = mech.lateral_load
    assert gain[1] == pytest.approx(700 * 0.45)  # m_s h' on the roll DOF
    couple = 700 * 0.10 + 2 * 50 * 0.3  # roll centre and both wheel stations, per unit a_y
    left, right = mech.wheel
    assert gain[left] == pytest.approx(couple / 1.5) and gain[right] == pytest.approx(-couple / 1.5)
    assert gain[0] == 0.0


def test_full_car_roll_axis_through_both_roll_centres():
    mech = _car("fullcar").mech
    # centre of gravity midway: the axis is at the mean of 80 mm and 120 mm there
    assert mech.roll_axis_height == pytest.approx(0.10)
    assert mech.axle_names == [["front_left", "front_right"], ["rear_left", "rear_right"]]
    gain = mech.lateral_load
    front = (1400 * 0.5 * 0.08 + 2 * 50 * 0.3) / 1.5
    rear = (1400 * 0.5 * 0.12 + 2 * 50 * 0.3) / 1.5
    assert gain[mech.wheel] == pytest.approx([front, -front, rear, -rear])
    assert gain[1] == pytest.approx(1400 * 0.45)


def test_declaring_the_geometry_changes_no_run_without_lateral_acceleration():
    with_geo = _car("halfcar")
    without = _without_cg_height("halfcar")
    assert with_geo.mech.roll_gravity == 0.0
    y = with_geo.initial_state()
    y[with_geo.mq.start + 1] = 0.02
    f, q = np.zeros(with_geo.mech.n), np.zeros(0)
    assert np.array_equal(with_geo.rhs(0.0, y, f, q), without.rhs(0.0, y, f, q))
    hs = handling.handling_system(with_geo)
    dv = (hs.rhs(0.0, y, f, q) - with_geo.rhs(0.0, y, f, q))[with_geo.mv]
    assert dv[1] * 250.0 == pytest.approx(700 * G * 0.45 * 0.02)  # the weight moment, N*m


def _halfcar_text(**edits) -> str:
    text = (CIRCUITS / "halfcar.yaml").read_text()
    for old, new in edits.values():
        assert old in text
        text = text.replace(old, new, 1)
    return text


def test_missing_roll_centre_is_a_located_error():
    text = _halfcar_text(rc=("      roll_centre_height: 0.1 m  # the axle's roll centre (see body.cg_height)\n", ""))
    (issue,) = [i for i in _issues(text) if "roll_centre_height" in i.path]
    assert issue.path == "vehicle.corners.left.roll_centre_height"
    assert issue.line is not None and "missing" in issue.message and "cg_height" in issue.hint


def test_one_axle_two_roll_centres_is_a_located_error():
    text = _halfcar_text(rc=("      roll_centre_height: 0.1 m\n", "      roll_centre_height: 0.2 m\n"))
    (issue,) = _issues(text)
    assert issue.path == "vehicle.corners.right.roll_centre_height"
    assert "different roll-centre heights" in issue.message and issue.line is not None


def test_lateral_acceleration_without_cg_height_is_a_located_error():
    text = _halfcar_text(cg=("    cg_height: 0.55 m\n", ""))  # the corners' keys are then unused, not wrong
    issues = _issues(text)
    paths = {i.path for i in issues}
    assert "scenarios.handling_steady_05g.lateral_acceleration" in paths
    one = next(i for i in issues if i.path == "scenarios.handling_steady_05g.lateral_acceleration")
    assert one.line is not None and "cg_height" in one.expected


def test_lateral_acceleration_takes_an_acceleration():
    text = _halfcar_text(v=("value: 0.5 g_n, start: 0.5 s, rise_time: 1 s", "value: 0.5 kN, start: 0.5 s"))
    (issue,) = _issues(text)
    assert issue.kind == "unit" and issue.path == "scenarios.handling_steady_05g.lateral_acceleration.value"


def test_shipped_traces_follow_their_definitions():
    circuit = hisnet.load(CIRCUITS / "halfcar.yaml")
    sd = circuit.scenario("handling_sine_dwell")
    a = 0.8 * G
    # FMVSS 126 shape: +A at the first quarter period of 0.7 Hz, -A through the 500 ms dwell, 0 at the end
    t_quarter = 0.5 + 0.25 / 0.7
    assert sd.lateral_acceleration(t_quarter) == pytest.approx(a, rel=1e-6)
    for t in (0.5 + 0.75 / 0.7 + 0.01, 0.5 + 0.75 / 0.7 + 0.49):
        assert sd.lateral_acceleration(t) == pytest.approx(-a, rel=1e-4)
    assert sd.lateral_acceleration(0.5 + 1.0 / 0.7 + 0.5 + 1e-3) == pytest.approx(0.0, abs=1e-3)
    ts = np.linspace(0, 4, 4001)
    ay = np.array([sd.lateral_acceleration(t) for t in ts])
    assert np.max(np.abs(np.diff(ay))) < 0.1  # continuous: no jump at the dwell's ends (m/s^2 per ms)
    fh = circuit.scenario("handling_fishhook")
    assert fh.lateral_acceleration(0.9) == pytest.approx(0.7 * G)
    assert fh.lateral_acceleration(2.0) == pytest.approx(-0.7 * G)


# -- static roll gradient against closed forms ------------------------------------------------------
def _axle_closed_form(mech, k_s, k_t, masses):
    """The springs-only closed form of the module docstring (rad per m/s^2)."""
    m_s, m_u, h, h_rc, h_u = masses
    share = mech.static_corner_loads() / (m_s * G)
    idx = {c: i for i, c in enumerate(mech.corner_names)}
    num = den = 0.0
    h_ra = 0.0
    for axle, t in zip(mech.axle_names, mech.tracks):
        w = sum(share[idx[c]] for c in axle)
        h_ra += w * h_rc[axle[0]]
        ks, kt = k_s * t * t / 2.0, k_t * t * t / 2.0
        k = 1.0 / (1.0 / ks + 1.0 / kt)
        couple = m_s * w * h_rc[axle[0]] + sum(m_u * h_u for _ in axle)
        num += k * couple / kt
        den += k
    arm = h - h_ra
    return (m_s * arm + num) / (den - m_s * G * arm)


@pytest.mark.parametrize("name,m_s", [("halfcar", 700.0), ("fullcar", 1400.0)])
def test_springs_only_static_gradient_equals_the_closed_form(name, m_s):
    system = _car(name, SPRINGS_ONLY)
    rc = {
        "halfcar": {"left": 0.1, "right": 0.1},
        "fullcar": {"front_left": 0.08, "front_right": 0.08, "rear_left": 0.12, "rear_right": 0.12},
    }[name]
    expected = _axle_closed_form(system.mech, 20e3, 200e3, (m_s, 50.0, 0.55, rc, 0.3))
    got = handling.static_roll_gradient(system)
    assert got == pytest.approx(expected, rel=1e-6)
    # the issue's closed form with K_phi of springs and tyres in series misses the tyres' share of
    # the roll-centre and unsprung transfer: it is lower, by that share
    k_phi = handling.roll_stiffness(system)
    assert handling.closed_form_gradient(system, k_phi) < got


@pytest.mark.parametrize("name", ["halfcar", "fullcar"])
def test_his_static_gradient_equals_the_closed_form_with_roll_centres_on_the_ground(name):
    over = {
        f"vehicle.corners.{c}.{k}": "0 m" for c in _corners(name) for k in ("roll_centre_height", "unsprung_cg_height")
    }
    system = _car(name, over)
    mech = system.mech
    assert mech.roll_arm == pytest.approx(0.55) and not np.any(mech.lateral_load[mech.wheel])
    k_phi = static_stiffness(_without_cg_height(name, over), "roll", tyres=True).value
    expected = mech.body_mass * 0.55 / (k_phi - mech.body_mass * G * 0.55)
    assert handling.static_roll_gradient(system) == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("name", ["halfcar", "fullcar"])
def test_his_static_gradient_equals_the_closed_form_on_rigid_tyres(name):
    over = {f"vehicle.corners.{c}.tyre_stiffness": "200 MN/m" for c in _corners(name)}
    system = _car(name, over)
    mech = system.mech
    k_phi = static_stiffness(_without_cg_height(name, over), "roll", tyres=True).value
    expected = mech.body_mass * mech.roll_arm / (k_phi - mech.weight_roll_coefficient)
    assert handling.static_roll_gradient(system) == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("name", ["halfcar", "fullcar"])
def test_steady_lateral_load_transfer_is_the_overturning_moment(name):
    system = _car(name)
    mech = system.mech
    a_y = 0.5 * G
    ss = handling.steady_state(system, a_y)
    moment = float(ss["axle_transfer"] @ mech.tracks)
    m_u = mech.mass[mech.wheel]
    m = mech.body_mass + m_u.sum()
    h = (mech.body_mass * 0.55 + m_u.sum() * 0.3) / m  # the whole car's centre of gravity
    weight_shift = mech.body_mass * G * mech.roll_arm * ss["roll"]
    assert moment == pytest.approx(m * a_y * h + weight_shift, rel=1e-6)
    assert weight_shift / (m * a_y * h) == pytest.approx(0.04, abs=0.02)  # m a_y h alone misses ~4 %
    assert np.all(ss["axle_transfer"] > 0)  # a left-hand turn loads the right tyres
    assert ss["roll"] > 0  # and rolls the body to the right


def test_handling_kernel_equals_the_numpy_right_hand_side():
    pytest.importorskip("numba")
    from hisnet.run.solve import rhs_backend

    system = handling.handling_system(_car("fullcar"))
    kernel = rhs_backend(system)
    rng = np.random.default_rng(3)
    y = system.initial_state()
    y[system.mq] += rng.normal(0.0, 0.01, system.mech.n)
    y[system.mv] += rng.normal(0.0, 0.1, system.mech.n)
    f = system.mech.lateral_load * 4.0
    q = np.zeros(len(system.source_names))
    assert kernel.rhs(0.0, y, f, q) == pytest.approx(system.rhs(0.0, y, f, q), rel=1e-12, abs=1e-9)


# -- the unilateral tyre -------------------------------------------------------------------------------
def _unilateral_mech():
    over = {f"vehicle.corners.{c}.tyre_contact": "unilateral" for c in ("left", "right")}
    return _car("halfcar", over)


def test_unilateral_tyre_is_the_linear_one_in_contact_and_zero_in_the_air():
    system = _unilateral_mech()
    mech = system.mech
    f0 = mech.tyre_static
    assert f0.sum() == pytest.approx((700 + 100) * G)  # the whole car's weight
    d = np.array([[0.01, -0.005], [-0.0195, 0.0]])  # in contact: exactly k_t d + c_t d'
    rate = np.array([[0.3, -0.2], [0.1, 0.0]])
    assert mech.tyre_force(d, rate) == pytest.approx(mech.k_t * d + mech.c_t * rate, rel=1e-12, abs=1e-9)
    off = -f0 / mech.k_t - 2 * 1e-4  # beyond the static deflection and the band: off the road
    assert mech.tyre_force(off, np.array([5.0, -5.0])) == pytest.approx(-f0)  # no force: -F_0 relative
    # rebounding fast while in contact: the damper would pull, the tyre does not
    assert mech.tyre_force(np.array([-0.015, -0.015]), np.array([-2.0, -2.0])) == pytest.approx(-f0)


def test_unilateral_tyre_energy_is_the_integral_of_its_force():
    mech = _unilateral_mech().mech
    q = np.zeros(mech.n)
    h = 1e-7
    for zw in (-0.01, 0.0195, 0.0199, 0.0205, 0.03):  # through contact, the band and the air
        q[mech.wheel] = zw
        e = [mech.energy(q + s * h * np.eye(mech.n)[mech.wheel[0]], np.zeros(mech.n))[2] for s in (1, -1)]
        force = mech.tyre_force(-q[mech.wheel], np.zeros(2))[0]
        assert (e[0] - e[1]) / (2 * h) == pytest.approx(-force, rel=1e-5, abs=1e-3)


def test_unilateral_kernel_equals_the_numpy_right_hand_side():
    pytest.importorskip("numba")
    from hisnet.run.solve import rhs_backend

    system = _unilateral_mech()
    kernel = rhs_backend(system)
    rng = np.random.default_rng(5)
    q = np.zeros(0)
    for zw in (0.0, 0.0197, 0.05):  # in contact, in the band, in the air
        y = system.initial_state()
        y[system.mq] += rng.normal(0.0, 0.002, system.mech.n)
        y[system.mv] += rng.normal(0.0, 0.1, system.mech.n)
        y[system.mq.start + system.mech.wheel] = zw
        f = np.zeros(system.mech.n)
        assert kernel.rhs(0.0, y, f, q) == pytest.approx(system.rhs(0.0, y, f, q), rel=1e-12, abs=1e-9)


def test_half_car_static_gradient_equals_the_one_axle_closed_form_with_its_tyres():
    # the shipped geometry, the HIS and real tyres: the roll-centre and unsprung couple also rolls the
    # axle on its tyres, by C a_y / (sum k_t y^2), and the body with it
    system = _car("halfcar")
    k_phi = static_stiffness(_without_cg_height("halfcar"), "roll", tyres=True).value
    mech = system.mech
    couple = 700 * 0.10 + 2 * 50 * 0.3
    k_t = 2 * 200e3 * 0.75**2
    expected = (700 * 0.45 + k_phi * couple / k_t) / (k_phi - 700 * G * 0.45)
    assert handling.closed_form_gradient_one_axle(system, k_phi) == pytest.approx(expected, rel=1e-12)
    assert handling.static_roll_gradient(system) == pytest.approx(expected, rel=2e-3)
    assert handling.closed_form_gradient_one_axle(_car("fullcar")) is None
    assert mech.axle_names == [["left", "right"]]
