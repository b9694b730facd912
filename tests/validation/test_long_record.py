"""The default settings over a whole record, not just the first peak (issue 13).

The paper's Table 1 half car with no hydraulics is linear: ``M q'' + C q' + K q = f(t)``. For the
50 kN*m roll pulse held 0.01 s (a piecewise-constant load) its exact response is the matrix
exponential of the first-order system, ``x(t) = exp(A (t - t0)) x(t0)`` between the load's jumps
and ``A^-1 (exp(A tau) - I) B f`` while it is held. The lightly damped roll mode rings for the
whole 3 s; BDF2 damps such a mode by about ``(omega h)^4`` per step, so an error that is nothing at
the first peak grows along the record. The defaults must hold body roll within 1e-3 of its peak
over all of it.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from test_mechanics_modes import CIRCUIT  # (pytest puts this folder on the path)

import hisnet
from hisnet.run.solve import SolverOptions, integrate_scenario

PULSE = """
scenarios:
  roll_50kNm:
    end_time: 3 s
    output_interval: 1 ms
    loads:
      - {kind: roll_moment, value: 50 kN*m, start: 0.1 s, duration: 0.01 s}
"""
START, HELD = 0.1, 0.01


def exact_response(mech, load, t):
    """Displacements and velocities (rows of ``t``) from rest under ``load`` held over
    [START, START + HELD]: the matrix exponential of the linear first-order system."""
    n = mech.n
    M, C, K = mech.mass_matrix(), mech.damping_matrix(), mech.stiffness_matrix()
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    b = np.concatenate([np.zeros(n), np.linalg.solve(M, load)])
    A_inv = np.linalg.inv(A)
    x_end = A_inv @ (scipy.linalg.expm(A * HELD) - np.eye(2 * n)) @ b
    out = np.zeros((len(t), 2 * n))
    for k, tk in enumerate(t):
        if START < tk <= START + HELD:
            out[k] = A_inv @ (scipy.linalg.expm(A * (tk - START)) - np.eye(2 * n)) @ b
        elif tk > START + HELD:
            out[k] = scipy.linalg.expm(A * (tk - START - HELD)) @ x_end
    return out


@pytest.fixture(scope="module")
def record():
    system = hisnet.assemble(hisnet.loads(CIRCUIT + PULSE))
    scenario = system.circuit.scenario("roll_50kNm")
    mech = system.mech
    t = np.arange(0.0, 3.0 + 5e-4, 1e-3)
    exact = exact_response(mech, scenario.generalised_loads(START + 0.5 * HELD, mech.n), t)
    return system, scenario, t, exact[:, mech.dof_names.index("body.roll")]


def roll_error(system, scenario, t_exact, exact, options) -> tuple[float, float]:
    """Largest error of body roll over the record relative to its peak, and at the first peak."""
    t, Y, st = integrate_scenario(system, scenario, options)
    assert st.success
    np.testing.assert_allclose(t, t_exact, atol=1e-12)
    roll = Y[:, system.index("body.roll")] - system.initial_state()[system.index("body.roll")]
    peak = np.abs(exact).max()
    first = int(np.argmax(np.abs(exact)))
    return float(np.abs(roll - exact).max() / peak), float(abs(roll[first] - exact[first]) / peak)


def test_the_default_holds_a_lightly_damped_mode_over_the_whole_record(record):
    whole, first = roll_error(*record, SolverOptions())
    assert whole < 1e-3
    assert first < 1e-4


def test_without_the_cycle_bound_the_record_drifts(record):
    """The check can fail: BDF2 at its own error control alone (no steps-per-cycle bound) loses the
    roll mode's amplitude along the record well beyond 1e-3, though its first peak is as good."""
    whole, first = roll_error(*record, SolverOptions(steps_per_cycle=0))
    assert whole > 2e-3
    assert first < 1e-3
