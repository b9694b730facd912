"""Mechanics alone (hydraulics disconnected): the 4-DOF natural frequencies are those of the paper's
eq. (5) M and K.

The circuit has the paper's Table 1 vehicle and no cylinders, nodes or edges, so the assembled
system is the half-car's roll-plane mechanics alone. The paper's matrices are written out below by
hand, as printed, for ``Y = (y_wl, y_wr, y_v, theta)``::

    M = diag(m_l, m_r, M, I)
    K = [[k_tl+k_sl, 0,         -k_sl,           b_l k_sl            ],
         [0,         k_tr+k_sr, -k_sr,           -b_r k_sr           ],
         [-k_sl,     -k_sr,     k_sl+k_sr,       -b_l k_sl + b_r k_sr],
         [b_l k_sl,  -b_r k_sr, -b_l k_sl + b_r k_sr, b_l^2 k_sl + b_r^2 k_sr]]

hisnet orders its degrees of freedom ``body.bounce, body.roll, wheel.left.z, wheel.right.z`` and
its roll angle is positive right-side-down, the opposite of the paper's theta, so
``Y = P q`` with ``P`` a permutation carrying a -1 on the roll angle.

The undamped natural frequencies of ``M Y'' + K Y = 0`` are the square roots of the generalized
eigenvalues of (K, M). They are compared with (a) the eigenvalues of the assembled system's
Jacobian (finite differences of ``rhs``), whose imaginary parts are the natural frequencies,
and (b) simulated free vibrations: from an initial roll velocity, and from an initial velocity
along each mode shape (which must ring at that mode's frequency alone, in that shape).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from scipy import optimize, signal

import hisnet
from hisnet.input.scenarios import Scenario

# The paper's Table 1 (roll-plane half car).
M_BODY = 700.0  # kg, sprung mass M
I_ROLL = 250.0  # kg m^2, roll inertia I
M_WHEEL = 50.0  # kg, unsprung mass m_j
B = 0.75  # m, half track b_j
K_S = 20e3  # N/m, suspension spring k_sj
K_T = 200e3  # N/m, tyre stiffness k_tj
C_T = 3000.0  # N s/m, tyre damping c_tj
C_S = 100.0  # N s/m, strut damping c_kj

CIRCUIT = """
name: table1_mechanics
description: The paper's Table 1 half car with no hydraulics.
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1400 MPa}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left:
      y: 0.75 m
      unsprung_mass: 50 kg
      tyre_stiffness: 200 kN/m
      tyre_damping: 3000 N*s/m
      spring_stiffness: 20 kN/m
      strut_damping: 100 N*s/m
    right:
      y: -0.75 m
      unsprung_mass: 50 kg
      tyre_stiffness: 200 kN/m
      tyre_damping: 3000 N*s/m
      spring_stiffness: 20 kN/m
      strut_damping: 100 N*s/m
initial: {pressure: 2 MPa}
"""

UNDAMPED = {f"vehicle.corners.{c}.{k}": 0 for c in ("left", "right") for k in ("tyre_damping", "strut_damping")}

HISNET_DOFS = ["body.bounce", "body.roll", "wheel.left.z", "wheel.right.z"]


def paper_matrices():
    """Eq. (5)'s M and K, as printed, for Y = (y_wl, y_wr, y_v, theta)."""
    m_l = m_r = M_WHEEL
    k_sl = k_sr = K_S
    k_tl = k_tr = K_T
    b_l = b_r = B
    M = np.diag([m_l, m_r, M_BODY, I_ROLL])
    K = np.array(
        [
            [k_tl + k_sl, 0.0, -k_sl, b_l * k_sl],
            [0.0, k_tr + k_sr, -k_sr, -b_r * k_sr],
            [-k_sl, -k_sr, k_sl + k_sr, -b_l * k_sl + b_r * k_sr],
            [b_l * k_sl, -b_r * k_sr, -b_l * k_sl + b_r * k_sr, b_l**2 * k_sl + b_r**2 * k_sr],
        ]
    )
    return M, K


def paper_from_hisnet(roll_sign: float = -1.0) -> np.ndarray:
    """P with Y_paper = P q_hisnet: (y_wl, y_wr, y_v, theta) = (z_wl, z_wr, z, -phi)."""
    P = np.zeros((4, 4))
    P[0, 2] = 1.0  # y_wl = wheel.left.z
    P[1, 3] = 1.0  # y_wr = wheel.right.z
    P[2, 0] = 1.0  # y_v = body.bounce
    P[3, 1] = roll_sign  # theta = -body.roll (the paper's theta lifts the right side)
    return P


def paper_modes():
    """Natural frequencies (rad/s, ascending) and M-normalised mode shapes (columns, paper coordinates)."""
    M, K = paper_matrices()
    w2, phi = scipy.linalg.eigh(K, M)
    assert np.all(w2 > 0)
    return np.sqrt(w2), phi


def system(damped: bool = False):
    circuit = hisnet.loads(CIRCUIT, overrides=None if damped else UNDAMPED)
    return hisnet.assemble(circuit)


def jacobian(s, y) -> np.ndarray:
    f_ext = np.zeros(s.mech.n)
    q_src = np.zeros(len(s.source_names))
    scale = s.layout.typical_array()
    J = np.empty((len(y), len(y)))
    for i in range(len(y)):
        h = 1e-6 * scale[i]
        yp, ym = y.copy(), y.copy()
        yp[i] += h
        ym[i] -= h
        J[:, i] = (s.rhs(0.0, yp, f_ext, q_src) - s.rhs(0.0, ym, f_ext, q_src)) / (2.0 * h)
    return J


def dominant_frequency(t: np.ndarray, x: np.ndarray, f_lo: float, f_hi: float) -> float:
    """Frequency (Hz) of the strongest spectral line of x in [f_lo, f_hi]: a coarse FFT peak,
    refined on the Kaiser-windowed DTFT."""
    w = signal.windows.kaiser(len(t), 14.0)
    xw = (x - np.average(x, weights=w)) * w
    tt = t - t[0]
    dt = t[1] - t[0]
    n_fft = 1 << int(math.ceil(math.log2(16 * len(t))))
    spec = np.abs(np.fft.rfft(xw, n_fft))
    f = np.fft.rfftfreq(n_fft, dt)
    band = (f >= f_lo) & (f <= f_hi)
    k = int(np.argmax(np.where(band, spec, 0.0)))
    df = f[1] - f[0]

    def minus_amplitude(fr):
        return -abs(np.sum(xw * np.exp(-2j * np.pi * fr * tt)))

    res = optimize.minimize_scalar(
        minus_amplitude, bounds=(f[k] - df, f[k] + df), method="bounded", options={"xatol": 1e-10}
    )
    return float(res.x)


def free_vibration(velocity_q: np.ndarray, end_time: float):
    s = system()
    y0 = s.initial_state()
    for name, v in zip(HISNET_DOFS, velocity_q):
        y0[s.index(f"{name}.dot")] = v
    scenario = Scenario("free", end_time=end_time, output_interval=1e-3)
    # Radau (order 5): an undamped ring of up to ten periods held to 1e-4 of its amplitude; BDF2's
    # numerical damping and phase lag reach 6e-4 over those periods even at rtol 1e-8
    options = hisnet.SolverOptions(method="Radau", rtol=1e-8, atol_scale=1e-8)
    r = hisnet.simulate(s, scenario, options, y0=y0)
    assert r.success, r.solver["message"]
    return r


# -- the model's matrices ---------------------------------------------------------------------------
def test_circuit_holds_table1():
    s = system(damped=True)
    assert s.layout.names[:4] == HISNET_DOFS
    assert s.n_p == 0 and s.n_states == 8  # hydraulics disconnected: mechanics only
    mech = s.mech
    assert mech.mass.tolist() == [M_BODY, I_ROLL, M_WHEEL, M_WHEEL]
    assert mech.y.tolist() == [B, -B]
    assert mech.k_s.tolist() == [K_S, K_S] and mech.k_t.tolist() == [K_T, K_T]
    assert mech.c_s.tolist() == [C_S, C_S] and mech.c_t.tolist() == [C_T, C_T]


def test_stiffness_and_mass_matrices_are_the_papers():
    """hisnet's K and M are the paper's, up to the DOF order and the sign of the roll angle."""
    mech = system().mech
    M, K = paper_matrices()
    P = paper_from_hisnet()
    np.testing.assert_allclose(mech.stiffness_matrix(), P.T @ K @ P, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(mech.mass_matrix(), P.T @ M @ P, rtol=1e-12, atol=1e-12)
    # the roll sign matters: the entries coupling roll and wheels flip with it
    P_same_sign = paper_from_hisnet(roll_sign=+1.0)
    assert not np.allclose(mech.stiffness_matrix(), P_same_sign.T @ K @ P_same_sign)


def test_jacobian_frequencies_are_the_generalized_eigenvalues():
    """The assembled system's Jacobian has eigenvalues +-i*omega_k with omega_k^2 the
    eigenvalues of (K, M)."""
    s = system()
    lam = np.linalg.eigvals(jacobian(s, s.initial_state()))
    omega, _ = paper_modes()
    print("natural frequencies (Hz):", np.round(omega / (2 * np.pi), 5))
    assert len(lam) == 8
    assert np.max(np.abs(lam.real)) < 1e-6 * omega.max()  # undamped
    jac_omega = np.sort(lam.imag[lam.imag > 0])
    np.testing.assert_allclose(jac_omega, omega, rtol=1e-7)
    np.testing.assert_allclose(np.sort(lam.imag[lam.imag < 0]), -omega[::-1], rtol=1e-7)


def test_damped_jacobian_is_mck():
    """With Table 1's damping, the Jacobian is the first-order form of M q'' + C q' + K q = 0 with
    hisnet's own C: the damping only adds a velocity term, and the eigenvalues have real parts
    below zero."""
    s = system(damped=True)
    J = jacobian(s, s.initial_state())
    mech = s.mech
    Minv = np.linalg.inv(mech.mass_matrix())
    n = mech.n
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ mech.stiffness_matrix(), -Minv @ mech.damping_matrix()]])
    np.testing.assert_allclose(J, A, rtol=1e-7, atol=1e-6)
    assert np.all(np.linalg.eigvals(J).real < 0)


# -- free vibration ---------------------------------------------------------------------------------
def test_free_roll_vibration_rings_at_the_roll_mode():
    """Released with a roll velocity, the body rolls at the paper's roll-mode frequency."""
    omega, phi = paper_modes()
    P = paper_from_hisnet()
    v_q = np.array([0.0, 0.1, 0.0, 0.0])  # 0.1 rad/s of roll
    # the mode the paper predicts to dominate body.roll: amplitude of theta in mode k
    # is phi[3, k] * (phi[:, k]^T M P v) / omega_k
    M, _ = paper_matrices()
    contribution = np.abs(phi[3, :] * (phi.T @ M @ (P @ v_q)) / omega)
    k = int(np.argmax(contribution))
    assert contribution[k] > 10 * np.sort(contribution)[-2]  # one mode clearly dominates
    r = free_vibration(v_q, end_time=6.0)  # 8.6 roll periods
    f = dominant_frequency(r.time, r["body.roll"], 0.2, 5.0)
    print(f"roll free vibration: {f:.5f} Hz, paper's mode {k}: {omega[k] / (2 * np.pi):.5f} Hz")
    assert f == pytest.approx(omega[k] / (2 * np.pi), rel=1e-4)
    # the release also excites one of the paper's two wheel-hop modes (above 5 Hz), the
    # antisymmetric one, seen in the wheels' relative motion y_wl - y_wr; the in-phase hop lies
    # only 0.035 % from it, and the check tells the two apart
    hop = np.abs((phi[0, :] - phi[1, :]) * (phi.T @ M @ (P @ v_q)) / omega)
    hop[omega < 2 * np.pi * 5.0] = 0.0
    k_hop = int(np.argmax(hop))
    assert hop[k_hop] > 10 * np.sort(hop)[-2]
    f_wheel = dominant_frequency(r.time, r["wheel.left.z"] - r["wheel.right.z"], 5.0, 50.0)
    print(f"wheel hop: {f_wheel:.5f} Hz, paper's mode {k_hop}: {omega[k_hop] / (2 * np.pi):.5f} Hz")
    assert f_wheel == pytest.approx(omega[k_hop] / (2 * np.pi), rel=5e-5)


@pytest.mark.parametrize("mode", range(4))
def test_each_mode_rings_alone_in_its_shape(mode):
    """An initial velocity along the paper's mode shape (mapped to hisnet's coordinates) gives a
    free vibration at that mode's frequency alone, keeping the shape."""
    omega, phi = paper_modes()
    P = paper_from_hisnet()
    shape_q = np.linalg.solve(P, phi[:, mode])
    v_q = 0.05 * shape_q / np.max(np.abs(shape_q))  # largest DOF velocity 0.05 m/s (or rad/s)
    r = free_vibration(v_q, end_time=max(1.0, 6.0 * 2.0 * np.pi / omega[mode]))  # six periods
    q = np.column_stack([r[name] for name in HISNET_DOFS])
    # the exact free response of the paper's model in this mode: q(t) = (v_q/omega) sin(omega t)
    expected = np.outer(np.sin(omega[mode] * r.time), v_q / omega[mode])
    amplitude = np.max(np.abs(v_q / omega[mode]))
    err = np.max(np.abs(q - expected)) / amplitude
    lead = int(np.argmax(np.abs(v_q)))
    f = dominant_frequency(r.time, q[:, lead], 0.2, 50.0)
    print(f"mode {mode}: {f:.5f} Hz (paper {omega[mode] / (2 * np.pi):.5f} Hz), shape error {err:.1e}")
    assert f == pytest.approx(omega[mode] / (2 * np.pi), rel=1e-4)
    assert err < 1e-4
