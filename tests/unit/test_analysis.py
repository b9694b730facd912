"""Linear modes at static equilibrium (hisnet.analysis) against closed forms and the paper's claims."""

import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

import hisnet
from hisnet.analysis import jacobian, linear_modes

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
from test_mechanics_modes import CIRCUIT, UNDAMPED, paper_matrices  # noqa: E402

HALFCAR = Path(__file__).resolve().parents[2] / "circuits" / "halfcar.yaml"


def test_mechanics_only_modes_are_those_of_eq5_m_and_k():
    system = hisnet.assemble(hisnet.loads(CIRCUIT, overrides=UNDAMPED))
    modes = linear_modes(system)
    M, K = paper_matrices()
    expected = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True)) / (2 * np.pi)
    got = np.array([m.frequency_hz for m in modes])
    np.testing.assert_allclose(np.sort(got), np.sort(expected), rtol=1e-6)
    assert [m.label for m in modes] == ["bounce", "roll", "wheel hop", "wheel hop"]
    assert all(abs(m.damping_ratio) < 1e-6 for m in modes)
    assert all(m.mechanical_fraction == pytest.approx(1.0) for m in modes)


def test_jacobian_matches_the_first_order_form_of_m_c_k():
    system = hisnet.assemble(hisnet.loads(CIRCUIT))
    J = jacobian(system)
    mech = system.mech
    n = mech.n
    Minv = np.diag(1.0 / mech.mass)
    np.testing.assert_allclose(J[n:, :n], -Minv @ mech.stiffness_matrix(), rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(J[n:, n:], -Minv @ mech.damping_matrix(), rtol=1e-6, atol=1e-6)


def test_his_stiffens_roll_far_more_than_bounce():
    """The paper: the HIS adds roll stiffness without altering bounce stiffness much."""
    plain = {m.label: m for m in linear_modes(hisnet.assemble(hisnet.loads(CIRCUIT)))}
    his_modes = linear_modes(hisnet.assemble(hisnet.load(HALFCAR)))
    his = {}
    for m in his_modes:
        his.setdefault(m.label, m)
    assert his["roll"].frequency_hz > 1.5 * plain["roll"].frequency_hz
    assert his["bounce"].frequency_hz == pytest.approx(plain["bounce"].frequency_hz, rel=0.10)
    assert 0.0 < his["roll"].damping_ratio < 1.0
    assert any(m.label == "hydraulic" for m in his_modes)


def test_modes_command_lists_labelled_modes_as_json(capsys):
    import json

    from hisnet.faces.cli import main

    assert main(["modes", str(HALFCAR), "--json"]) == 0
    modes = json.loads(capsys.readouterr().out)
    assert {"label", "frequency_hz", "damping_ratio"} <= set(modes[0])
    labels = [m["label"] for m in modes]
    assert labels[:2] == ["bounce", "roll"]
    assert all(0.0 <= m["damping_ratio"] < 1.0 for m in modes)
    assert main(["modes", str(HALFCAR)]) == 0
    table = capsys.readouterr().out
    assert "roll" in table and "f_n (Hz)" in table
