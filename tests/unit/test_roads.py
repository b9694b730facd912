"""Roads (hisnet/input/roads.py) and roads at a speed (hisnet/input/scenarios.py): the ISO 8608 PSD and its
closed-form variance, the two wheel paths' coherence against the model, reproducibility, the
wheelbase delay, measured profiles and the speed's distance."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy import signal

import hisnet
from hisnet.errors import CircuitError
from hisnet.input import roads
from hisnet.input.scenarios import RoadTrack, Speed

GD0 = roads.ISO_CLASSES["C"]
N1, N2 = roads.ISO_BAND


@pytest.fixture(scope="module")
def road():
    return roads.iso8608(GD0, length=2000.0, spacing=0.05, seed=3, track=1.5)


def test_iso_classes_step_by_four_from_a():
    assert roads.ISO_CLASSES["A"] == pytest.approx(16e-6)
    assert roads.ISO_CLASSES["C"] == pytest.approx(256e-6)
    assert roads.ISO_CLASSES["H"] == pytest.approx(262144e-6)


def test_psd_follows_the_iso_formula_over_its_band(road):
    """Welch PSD of the generated heights, averaged per octave, within 12 % of G_d(n)."""
    zl, zr = road.meta["samples"]
    for z in (zl, zr):
        n, p = signal.welch(z, fs=1 / 0.05, nperseg=2**13)
        for lo in N1 * 2.0 ** np.arange(1, 8):  # octaves from 0.022 to 2.8 cycles/m
            m = (n >= lo) & (n < 2 * lo) & (n <= N2)
            assert p[m].mean() / roads.iso_psd(n[m], GD0).mean() == pytest.approx(1.0, abs=0.12), lo
        # outside the band there is nothing
        m = n > 1.2 * N2
        assert p[m].max() < 1e-6 * roads.iso_psd(N2, GD0)


def test_variance_is_the_harmonic_sum_and_near_the_closed_form(road):
    zl, zr = road.meta["samples"]
    L = road.meta["length"]
    k = np.arange(1, int(L / 0.05) // 2)
    n = k / L
    inband = (n >= N1) & (n <= N2)
    parseval = np.sum(roads.iso_psd(n[inband], GD0) / L)  # sum of A_k^2/2 = G_d(n_k)*dn
    assert np.var(zl) == pytest.approx(parseval, rel=1e-9)
    closed = roads.iso_variance(GD0, 2.0, N1, N2)
    # closed form: G_d(n0) n0^2 (1/n1 - 1/n2) for w = 2
    assert closed == pytest.approx(GD0 * 0.01 * (1 / N1 - 1 / N2))
    assert np.var(zl) == pytest.approx(closed, rel=0.04)
    assert np.var(zr) == pytest.approx(closed, rel=0.05)  # the right path's amplitudes are random


def test_the_two_paths_cohere_as_the_model_says(road):
    """Estimated magnitude-squared coherence per octave against exp(-n*B) (B = 1.5 m). Welch's
    estimate is biased up by about (1 - gamma^2)^2/K for K averaged segments: added to the model."""
    zl, zr = road.meta["samples"]
    nper = 2**12
    n, coh = signal.coherence(zl, zr, fs=1 / 0.05, nperseg=nper)
    segments = 2 * len(zl) / nper - 1
    for lo in N1 * 2.0 ** np.arange(2, 8):
        m = (n >= lo) & (n < 2 * lo)
        model = roads.coherence(n[m], "exponential", 1.5)
        expected = np.mean(model + (1 - model) ** 2 / segments)
        assert coh[m].mean() == pytest.approx(expected, abs=0.06), lo
    same = roads.iso8608(GD0, length=500.0, seed=1, model="identical")
    assert np.array_equal(*same.meta["samples"])
    apart = roads.iso8608(GD0, length=2000.0, seed=1, model="independent")
    n, coh = signal.coherence(*apart.meta["samples"], fs=20, nperseg=nper)
    assert coh[(n > 0.05) & (n < 2.5)].mean() < 0.15


def test_a_seed_gives_the_same_road_and_another_seed_another():
    a = roads.iso8608(GD0, length=300.0, seed=5)
    b = roads.iso8608(GD0, length=300.0, seed=5)
    c = roads.iso8608(GD0, length=300.0, seed=6)
    assert np.array_equal(a.meta["samples"][0], b.meta["samples"][0])
    assert not np.allclose(a.meta["samples"][0], c.meta["samples"][0])


def test_the_spline_reads_the_samples_and_its_slope_is_the_derivative(road):
    zl, _ = road.meta["samples"]
    for i in (0, 17, 4000, len(zl) - 1):
        assert road(i * 0.05, "left")[0] == pytest.approx(zl[i], abs=1e-12)
    x, h = 123.456, 1e-5
    num = (road(x + h, "left")[0] - road(x - h, "left")[0]) / (2 * h)
    assert road(x, "left")[1] == pytest.approx(num, rel=1e-5)
    assert road(x + road.meta["length"], "right")[0] == pytest.approx(road(x, "right")[0])  # periodic


def test_the_rear_wheel_follows_the_front_with_the_wheelbase_delay(road):
    track = RoadTrack(road, Speed(20.0), start_distance=5.0)
    front, rear = track.wheel(1.3, "left"), track.wheel(-1.3, "left")
    delay = 2.6 / 20.0
    for t in (0.5, 1.0, 3.7):
        zf, zdf = front(t)
        zr, zdr = rear(t + delay)
        assert zr == pytest.approx(zf, abs=1e-12) and zdr == pytest.approx(zdf, rel=1e-9)
        # the rate is the slope times the speed
        assert zdf == pytest.approx(road(5.0 + 20.0 * t + 1.3, "left")[1] * 20.0)


def test_a_speed_table_integrates_to_the_distance():
    sp = Speed(None, [0.0, 10.0, 20.0], [10.0, 30.0, 30.0])  # 2 m/s^2 for 10 s, then 30 m/s
    assert sp(5.0) == pytest.approx((10 * 5 + 0.5 * 2 * 25, 20.0))
    assert sp(15.0) == pytest.approx((200.0 + 150.0, 30.0))
    assert sp(25.0)[0] == pytest.approx(200.0 + 300.0 + 150.0)
    assert sp.breakpoints() == [0.0, 10.0, 20.0]


def test_a_measured_profile_reads_its_csv_with_units(tmp_path):
    x = np.arange(0.0, 40.0, 0.25)
    left, right = 1e-3 * np.sin(x), 1e-3 * (x / 40.0) ** 3
    rows = "\n".join(f"{a * 100:.6f}, {b * 1e3:.9f}, {c * 1e3:.9f}" for a, b, c in zip(x, left, right))
    (tmp_path / "p.csv").write_text("# a comment\ndistance [cm], left [mm], right [mm]\n" + rows + "\n")
    text = CAR.replace("PROFILE", "{type: csv, file: p.csv}")
    f = tmp_path / "car.yaml"
    f.write_text(text)
    sc = hisnet.load(f).scenario("drive")
    z, _ = sc.road_input(0.5, ["left", "right"])
    d = 2.0 + 10.0 * 0.5  # start_distance + v t (corners at x = 0)
    assert z[0] == pytest.approx(1e-3 * np.sin(d), abs=2e-6)
    assert z[1] == pytest.approx(1e-3 * (d / 40.0) ** 3, rel=1e-6)  # a cubic spline reads a cubic exactly
    assert sc.breakpoints() == []  # C2: the integrator need not restart
    # a run that leaves the profile is refused, located
    f.write_text(text.replace("end_time: 1 s", "end_time: 5 s"))
    with pytest.raises(CircuitError) as info:
        hisnet.load(f)
    (issue,) = info.value.issues
    assert issue.path == "scenarios.drive.track.profile.file" and "beyond" in issue.message and issue.line


CAR = """
name: car
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1578 MPa}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
    right: {y: -0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
initial: {pressure: 2 MPa}
scenarios:
  drive:
    end_time: 1 s
    track:
      speed: 10 m/s
      start_distance: 2 m
      profile: PROFILE
"""


@pytest.mark.parametrize(
    ("profile", "path", "words"),
    [
        ("{type: iso8608}", "scenarios.drive.track.profile", "neither"),
        ("{type: iso8608, road_class: Q}", "scenarios.drive.track.profile.road_class", "expected one of"),
        ("{type: iso8608, road_class: C, length: 50 m}", "scenarios.drive.track.profile.length", "band"),
        ("{type: iso8608, road_class: C, seeds: 2}", "scenarios.drive.track.profile.seeds", "did you mean"),
        ("{type: gravel}", "scenarios.drive.track.profile.type", "expected one of"),
    ],
)
def test_bad_roads_get_located_errors(profile, path, words):
    with pytest.raises(CircuitError) as info:
        hisnet.loads(CAR.replace("PROFILE", profile))
    issues = {i.path: i for i in info.value.issues}
    assert path in issues, list(issues)
    assert words in str(issues[path])


@pytest.mark.parametrize("scenario", ["road_class_c_20ms", "hump_profile_8ms", "speed_table"])
def test_a_roads_record_is_its_inputs_time_by_time_to_the_bit(scenario):
    """Scenario.road_record (a whole record at once, as a run's channels and checks read it) equals
    road_input time by time exactly: vectorised for an ISO road at a constant speed, time by time
    for a measured profile and for a speed table."""
    overrides = {}
    if scenario == "speed_table":
        scenario = "road_class_c_20ms"
        overrides = {f"scenarios.{scenario}.track.speed": {"points": [["0 s", "10 m/s"], ["3 s", "25 m/s"]]}}
    circuit = hisnet.load(Path(__file__).resolve().parents[2] / "circuits" / "fullcar.yaml", overrides=overrides)
    sc = circuit.scenario(scenario)
    corners = ["front_left", "front_right", "rear_left", "rear_right"]
    t = np.arange(0.0, 4.0, 0.00137)
    z, zd = sc.road_record(t, corners)
    assert z.shape == (len(t), 4) and np.ptp(z) > 1e-3  # a real road, not a flat one
    for k in range(0, len(t), 7):
        want = sc.road_input(float(t[k]), corners)
        assert np.array_equal(z[k], want[0]) and np.array_equal(zd[k], want[1]), t[k]
