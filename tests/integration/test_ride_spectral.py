"""The time-domain weighted RMS of a simulated ride against the spectral one from the linear
response, written here: the full car with its circuits removed (springs and dampers alone) on an
ISO 8608 class B road at 20 m/s, so that the car is linear and the agreement is a check of the
road input, the integration, the acceleration channels and the weighting together."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import hisnet
from hisnet.analysis import ride
from hisnet.input import roads

CIRCUITS = Path(__file__).resolve().parents[2] / "circuits"
V, L, SKIP = 20.0, 200.0, 3.0  # speed, road length (its period: 10 s at 20 m/s), transient left out


def _run(coherence):
    over = {"cylinders": None, "nodes": None, "edges": None}  # springs alone: the circuits removed
    for c in ("front_left", "front_right", "rear_left", "rear_right"):
        over[f"vehicle.corners.{c}.strut_damping"] = "1500 N*s/m"  # damped, so the start dies out in SKIP
    text = (
        (CIRCUITS / "fullcar.yaml").read_text()
        + f"""
  spectral_check:
    end_time: {SKIP + L / V} s
    output_interval: 2 ms
    track:
      speed: {V} m/s
      profile: {{type: iso8608, road_class: B, length: {L} m, seed: 2, coherence: {coherence}}}
    body_points:
      seat: {{x: 0.4 m, y: 0.35 m}}
"""
    )
    circuit = hisnet.loads(text, str(CIRCUITS / "fullcar.yaml"), overrides=over)
    sc = circuit.scenario("spectral_check")
    return circuit, sc, hisnet.simulate(hisnet.assemble(circuit), sc)


def _linear_seat_response(circuit, f):
    """Seat acceleration per unit road height at each corner (complex, corners in file order),
    from the 7-DOF car's equations written out here: M q'' + C q' + K q = tyre forces, with
    q = (z, phi, theta, z_w1..4) and strut compression s_j = z_wj - (z + y_j phi - x_j theta)."""
    body = circuit.body
    corners = [c.values for c in circuit.corners.values()]
    n = 3 + len(corners)
    M = np.diag([body["mass"], body["roll_inertia"], body["pitch_inertia"]] + [c["unsprung_mass"] for c in corners])
    K, C, T_k, T_c = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, 4)), np.zeros((n, 4))
    for j, c in enumerate(corners):
        d = np.zeros(n)
        d[:3] = -1.0, -c["y"], c["x"]
        d[3 + j] = 1.0
        K += c["spring_stiffness"] * np.outer(d, d)
        C += c["strut_damping"] * np.outer(d, d)
        K[3 + j, 3 + j] += c["tyre_stiffness"]
        C[3 + j, 3 + j] += c["tyre_damping"]
        T_k[3 + j, j], T_c[3 + j, j] = c["tyre_stiffness"], c["tyre_damping"]
    seat = np.zeros(n)
    seat[:3] = 1.0, 0.35, -0.4
    out = []
    for fk in f:
        w = 2 * np.pi * fk
        q = np.linalg.solve(K - w**2 * M + 1j * w * C, T_k + 1j * w * T_c)
        out.append(-(w**2) * seat @ q)
    return np.array(out)


@pytest.mark.parametrize("coherence", ["identical", "exponential"])
def test_time_domain_weighted_rms_equals_the_spectral_one(coherence):
    circuit, sc, r = _run(coherence)
    assert r.success
    keep = r.time >= SKIP - 1e-9
    a = r["body_point.seat.az"][keep][:-1]  # exactly one road period: 10 s
    fs = 1.0 / (r.time[1] - r.time[0])
    time_rms = ride.weighted_rms(a, fs, "Wk")
    # the road's harmonics: n_k = k/L with the ISO amplitudes, left path A_k, right path c_k A_k
    # in phase plus an independent part; each corner sees its path's harmonic at phase 2 pi n_k x_j
    k = np.arange(1, int(L / 0.05) // 2)
    n = k / L
    n = n[(n >= roads.ISO_BAND[0]) & (n <= roads.ISO_BAND[1])]
    A2 = 2 * roads.iso_psd(n, roads.ISO_CLASSES["B"]) / L  # A_k^2
    f = n * V
    H = _linear_seat_response(circuit, f)  # (len(f), 4)
    xs = np.array([c["x"] for c in circuit.corners.values()])
    left = np.array([c["y"] > 0 for c in circuit.corners.values()])
    phase = np.exp(2j * np.pi * np.outer(n, xs))
    c = np.sqrt(roads.coherence(n, coherence, 1.5))
    coherent = (H * phase * np.where(left, 1.0, c[:, None])).sum(axis=1)
    independent = (H * phase * np.where(left, 0.0, np.sqrt(1 - c**2)[:, None])).sum(axis=1)
    W2 = np.abs(ride.weighting_response(f, "Wk")) ** 2
    spectral = np.sqrt(np.sum(W2 * A2 / 2 * (np.abs(coherent) ** 2 + np.abs(independent) ** 2)))
    tol = 0.03 if coherence == "identical" else 0.06  # the right path's amplitudes are random (expectation)
    assert time_rms == pytest.approx(spectral, rel=tol)
    print(
        f"{coherence}: time-domain {time_rms:.5f} m/s^2, spectral {spectral:.5f} m/s^2, "
        f"difference {100 * (time_rms / spectral - 1):+.2f} %"
    )
