"""Frequency response (hisnet.analysis.frequency) against physics: the static stiffness at zero frequency,
a hand-built impedance model of a cross-connected roll circuit, and the steady state of
sine-driven integrations at small and large amplitude."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import hisnet
from hisnet.analysis import frequency as fq
from hisnet.analysis import static_stiffness

# A roll-plane car with two diagonal circuits (left top + right bottom + accumulator, and its mirror),
# each joined through turbulent orifices: constant bulk modulus and no air, so that an impedance model
# written here by hand is exact for the linearisation.
RIG = """
name: roll_rig
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1500 MPa, bulk_modulus_slope: 0, air_fraction: 0}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, tyre_damping: 3000 N*s/m,
           spring_stiffness: 20 kN/m, strut_damping: 100 N*s/m}
    right: {y: -0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, tyre_damping: 3000 N*s/m,
            spring_stiffness: 20 kN/m, strut_damping: 100 N*s/m}
cylinders:
  left: {corner: left, bore: 28 mm, rod_diameter: 14 mm, stroke: 200 mm, dead_volume_top: 10 ml,
         dead_volume_bottom: 10 ml}
  right: {corner: right, bore: 28 mm, rod_diameter: 14 mm, stroke: 200 mm, dead_volume_top: 10 ml,
          dead_volume_bottom: 10 ml}
nodes:
  left_top: {type: chamber, cylinder: left, side: top}
  left_bottom: {type: chamber, cylinder: left, side: bottom}
  right_top: {type: chamber, cylinder: right, side: top}
  right_bottom: {type: chamber, cylinder: right, side: bottom}
  j1: {type: junction, volume: 20 ml}
  j2: {type: junction, volume: 20 ml}
  acc1: {type: accumulator, precharge_pressure: 1 MPa, precharge_volume: 200 ml, gamma: 1.4, oil_volume: 2 ml}
  acc2: {type: accumulator, precharge_pressure: 1 MPa, precharge_volume: 200 ml, gamma: 1.4, oil_volume: 2 ml}
edges:
  o_lt: {type: orifice, from: left_top, to: j1, diameter: 2 mm}
  o_rb: {type: orifice, from: right_bottom, to: j1, diameter: 2 mm}
  o_a1: {type: orifice, from: j1, to: acc1, diameter: 1.5 mm}
  o_rt: {type: orifice, from: right_top, to: j2, diameter: 2 mm}
  o_lb: {type: orifice, from: left_bottom, to: j2, diameter: 2 mm}
  o_a2: {type: orifice, from: j2, to: acc2, diameter: 1.5 mm}
initial: {pressure: 2 MPa}
"""


@pytest.fixture(scope="module")
def rig():
    return hisnet.assemble(hisnet.loads(RIG, "roll_rig.yaml"))


@pytest.fixture(scope="module")
def lin(rig):
    return fq.linearise(rig)


def test_inputs_and_outputs_are_named(rig):
    names = fq.inputs(rig)
    assert {"bounce_force", "roll_moment", "road.left.z", "road.bounce", "road.roll"} <= set(names)
    assert "pitch_moment" not in names  # a roll-plane car has no pitch
    outs = fq.output_names(rig)
    for ch in ("body.roll", "body.roll.ddot", "strut.left.force", "tyre.left.force", "node.acc1.p", "edge.o_lt.q"):
        assert ch in outs
    assert outs["body.roll.ddot"] == "rad/s^2" and outs["tyre.left.force"] == "N"
    with pytest.raises(KeyError, match="did you mean"):
        fq.select_outputs(rig, ["body.rol"])


@pytest.mark.parametrize(
    "mode,inp,out", [("bounce", "bounce_force", "body.bounce"), ("roll", "roll_moment", "body.roll")]
)
def test_zero_frequency_is_the_static_stiffness(rig, lin, mode, inp, out):
    """At zero frequency the closed circuits keep their fluid mass: 1/H(0) is the static stiffness."""
    H0 = fq.linear_response(lin, [fq.inputs(rig)[inp]], [0.0])[0, lin.outputs.index(out), 0]
    k = static_stiffness(rig, mode).value
    assert abs(H0.imag) < 1e-9 * abs(H0)
    assert 1.0 / H0.real == pytest.approx(k, rel=1e-4)
    # and the sweep approaches it from above zero
    Hlow = fq.linear_response(lin, [fq.inputs(rig)[inp]], [1e-3])[0, lin.outputs.index(out), 0]
    assert abs(Hlow) == pytest.approx(abs(H0), rel=1e-3)


def test_modal_sweep_equals_the_sparse_lu_sweep(rig, lin):
    inps = list(fq.inputs(rig).values())
    f = fq.frequency_grid(0.1, 50.0, 40)
    Hm = fq.linear_response(lin, inps, f, method="modal")
    Hl = fq.linear_response(lin, inps, f, method="lu")
    scale = np.max(np.abs(Hl), axis=(0, 2), keepdims=True) + 1e-300  # per output, over inputs
    assert np.max(np.abs(Hm - Hl) / scale) < 1e-7


def test_accelerations_and_forces_follow_the_motion(rig, lin):
    """Acceleration = (j w)^2 displacement; the tyre force is k_t*(z_r - z_w) + c_t*(z_r' - z_w')."""
    f = np.array([0.7, 3.0, 12.0])
    jw = 2j * np.pi * f
    inp = fq.inputs(rig)["road.left.z"]
    H = fq.linear_response(lin, [inp], f)[:, :, 0]
    o = lin.outputs.index
    np.testing.assert_allclose(H[:, o("body.roll.ddot")], jw**2 * H[:, o("body.roll")], rtol=1e-6)
    np.testing.assert_allclose(H[:, o("wheel.left.z.ddot")], jw**2 * H[:, o("wheel.left.z")], rtol=1e-6)
    tyre = 200e3 * (1 - H[:, o("wheel.left.z")]) + 3000 * jw * (1 - H[:, o("wheel.left.z")])
    np.testing.assert_allclose(H[:, o("tyre.left.force")], tyre, rtol=1e-6)
    # the wheel's own balance: m_w a_w = tyre force - strut force
    np.testing.assert_allclose(
        H[:, o("strut.left.force")], H[:, o("tyre.left.force")] - 50 * H[:, o("wheel.left.z.ddot")], rtol=1e-6
    )


def _impedance_roll(f_hz):
    """Roll angle per unit roll moment from an impedance (admittance-network) model written from the
    circuit's values: M s^2 + C s + K + S^T B^T (s C_h + L_g)^-1 s B S, independent of hisnet's System."""
    beta, p_s = 1500e6, 2e6
    rho = 870.0 * np.exp((p_s - 101325.0) / beta)  # the density at the static pressure (870 at 1 atm)
    Ap, Aa = np.pi * 0.028**2 / 4, np.pi * (0.028**2 - 0.014**2) / 4
    y = np.array([0.75, -0.75])
    M = np.diag([700.0, 250.0, 50.0, 50.0])
    S = np.array([[-1.0, -y[0], 1.0, 0.0], [-1.0, -y[1], 0.0, 1.0]])  # strut compression per DOF
    K = S.T @ np.diag([20e3, 20e3]) @ S + np.diag([0, 0, 200e3, 200e3])
    C = S.T @ np.diag([100.0, 100.0]) @ S + np.diag([0, 0, 3000.0, 3000.0])
    # nodes: lt, lb, rt, rb, j1, j2, acc1, acc2; B = -A_p at a top chamber, +A_a at a bottom one
    B = np.zeros((8, 2))
    B[0, 0], B[1, 0], B[2, 1], B[3, 1] = -Ap, Aa, -Ap, Aa
    v_top, v_bot = 10e-6 + Ap * 0.1, 10e-6 + Aa * 0.1
    v_gas = 200e-6 * (1e6 / p_s) ** (1 / 1.4)
    v_acc_oil = 2e-6 + 200e-6 - v_gas
    cap = np.array([v_top, v_bot, v_top, v_bot, 20e-6, 20e-6, v_acc_oil, v_acc_oil]) / beta
    cap[6:] += v_gas / (1.4 * p_s)
    g_of = lambda d: 0.7 * np.pi * d**2 / 4 * np.sqrt(2 / rho) / np.sqrt(5e3)  # noqa: E731  orifice slope at zero drop
    Lg = np.zeros((8, 8))
    for a, b, d in ((0, 4, 2e-3), (3, 4, 2e-3), (4, 6, 1.5e-3), (2, 5, 2e-3), (1, 5, 2e-3), (5, 7, 1.5e-3)):
        g = g_of(d)
        Lg[a, a] += g
        Lg[b, b] += g
        Lg[a, b] -= g
        Lg[b, a] -= g
    out = []
    for f in f_hz:
        s = 2j * np.pi * f
        Zh = np.linalg.solve(s * np.diag(cap) + Lg, s * B @ S)  # pressures per unit DOF motion
        D = M * s**2 + C * s + K + S.T @ B.T @ Zh
        out.append(np.linalg.solve(D, np.array([0, 1.0, 0, 0]))[1])
    return np.array(out)


def test_roll_response_equals_an_independent_impedance_model(rig, lin):
    f = fq.frequency_grid(0.2, 40.0, 30)
    H = fq.linear_response(lin, [fq.inputs(rig)["roll_moment"]], f)[:, lin.outputs.index("body.roll"), 0]
    ref = _impedance_roll(f)
    np.testing.assert_allclose(H, ref, rtol=1e-5)


def test_small_sine_transient_equals_the_linear_response(rig, lin):
    """A 0.5 N*m sine keeps every orifice far inside its laminar band: the steady state of the
    integration is the linear response."""
    f = 2.0
    out = ["body.roll", "node.left_top.p"]
    tr = fq.sine_response(rig, "roll_moment", 0.5, f, out, settle_time=3.0)
    H = fq.linear_response(lin, [fq.inputs(rig)["roll_moment"]], [f])[0, :, 0]
    for k, name in enumerate(out):
        ref = H[lin.outputs.index(name)]
        assert abs(tr[k] - ref) < 2e-3 * abs(ref), name


def test_harmonic_balance_equals_the_sine_transient_at_large_amplitude(rig, lin):
    """At 1 kN*m the orifices are turbulent (drops of some 0.3 MPa, sixty times their laminar band):
    the response is far from the linear one, and the harmonic balance gives the integration's
    steady fundamental, closer with three harmonics than with one."""
    f, U = 2.0, 1e3
    tr = fq.sine_response(rig, "roll_moment", U, f, ["body.roll"], settle_time=3.0)[0]
    H_lin = fq.linear_response(lin, [fq.inputs(rig)["roll_moment"]], [f])[0, lin.outputs.index("body.roll"), 0]
    assert abs(tr - H_lin) > 0.3 * abs(H_lin)  # the amplitude matters here
    err = {}
    for harmonics in (1, 3):
        fr = fq.frequency_response(rig, "roll_moment", ["body.roll"], [f], U, harmonics, lin=lin)
        assert fr.converged.all()
        err[harmonics] = abs(fr.H[0, 0] - tr) / abs(tr)
    assert err[1] < 0.03
    assert err[3] < 0.005


def test_harmonic_balance_converges_where_the_chambers_cavitate(rig, lin):
    """At 5 kN*m the expanding chambers are drawn down towards vacuum (the pressure's second
    harmonic is some 40 % of its fundamental) and plain Newton from the linear response stalls; the
    line-searched Newton with continuation in the amplitude converges, far from the linear response.
    Three harmonics are 3 % off the steady fundamental of the sine-driven integration and five
    0.3 % (1 degree in phase): the truncation check sees three change by more than 2 % at five, five agree with seven,
    and the answer is the five-harmonic one."""
    f, U = 2.0, 5e3
    tr = fq.sine_response(rig, "roll_moment", U, f, ["body.roll"], settle_time=3.0)[0]
    H_lin = fq.linear_response(lin, [fq.inputs(rig)["roll_moment"]], [f])[0, lin.outputs.index("body.roll"), 0]
    assert abs(tr - H_lin) > 0.1 * abs(H_lin)
    fr = fq.frequency_response(rig, "roll_moment", ["body.roll"], [f], U, 3, lin=lin)
    assert fr.converged.all() and fr.iterations[0] > 0
    assert fr.harmonics[0] == 5 and fr.truncation_error[0] < fq.TRUNCATION_TOL and fr.failure[0] == ""
    h = fr.H[0, 0]
    assert abs(abs(h) - abs(tr)) < 0.01 * abs(tr) and abs(h - tr) < 0.02 * abs(tr)
    assert abs(np.degrees(np.angle(h / tr))) < 2.0


def test_truncation_check_refuses_an_answer_that_changes_with_the_harmonics(rig, lin, monkeypatch):
    """At 7 kN*m three harmonics converge to an answer 15 % off the sine-driven integration; the
    truncation check sees it change by 6 % at five harmonics and does not report it. (With the
    check's ceiling lowered to five to keep the test short: up to nine, measured, the orders still
    change by 6 %, 6 % and 4 %, and the point is refused as well.)"""
    f, U = 2.0, 7e3
    w = 2 * np.pi * f
    inp = fq.inputs(rig)["roll_moment"]
    hb = fq.HarmonicBalance(lin, inp, 3)
    st3, ok3, _ = hb.solve_continued(U, w)
    assert ok3  # the truncated problem is solved ...
    tr = fq.sine_response(rig, "roll_moment", U, f, ["body.roll"], settle_time=3.0)[0]
    h3 = hb.outputs(st3, U, w, ["body.roll"])[0]
    assert abs(h3 - tr) > 0.1 * abs(tr)  # ... and its answer is wrong
    monkeypatch.setattr(fq, "TRUNCATION_MAX_HARMONICS", 5)
    fr = fq.frequency_response(rig, "roll_moment", ["body.roll"], [f], U, 3, lin=lin, method="harmonic_balance")
    assert not fr.converged[0] and np.isnan(fr.H[0, 0])
    assert fr.failure[0] == "truncation" and fr.harmonics[0] == 0
    assert fr.truncation_error[0] > 3 * fq.TRUNCATION_TOL
    d = fr.as_dict()
    assert d["converged"] == [False] and d["failure"] == ["truncation"]
    assert d["outputs"]["body.roll"]["magnitude"] == [None]


def test_truncation_check_accepts_three_harmonics_at_small_amplitude_for_one_more_solve(rig, lin, tmp_path):
    """At 1 kN*m three and five harmonics agree at once: no escalation, one more (warm-started)
    solve, the three-harmonic answer reported with its estimated truncation error."""
    f, U = 2.0, 1e3
    w = 2 * np.pi * f
    hb = fq.HarmonicBalance(lin, fq.inputs(rig)["roll_moment"], 3)
    st, out, chk = hb.solve_checked(U, w, ["body.roll", "node.left_top.p"])
    assert chk.orders == [3, 5] and chk.accepted == 3 and chk.failure == ""
    assert chk.iterations[1] <= chk.iterations[0]  # the warm start: fewer iterations than the first solve
    assert 0 < chk.error < fq.TRUNCATION_TOL
    st3, ok3, _ = hb.solve_continued(U, w)
    np.testing.assert_allclose(out, hb.outputs(st3, U, w, ["body.roll", "node.left_top.p"]), rtol=1e-9)
    fr = fq.frequency_response(rig, "roll_moment", ["body.roll", "node.left_top.p"], [f], U, 3, lin=lin)
    assert fr.converged[0] and fr.harmonics[0] == 3 and fr.failure[0] == ""
    assert fr.truncation_error[0] == pytest.approx(chk.error, rel=1e-6, abs=1e-9)
    d = json.loads(fr.to_json())
    assert d["harmonics"] == [3] and d["truncation_error"][0] < fq.TRUNCATION_TOL
    fr.to_csv(tmp_path / "h.csv")
    head, row = (tmp_path / "h.csv").read_text().splitlines()[:2]
    assert head.endswith("harmonics,truncation error [-],failure,method,periods")
    assert row.split(",")[-5] == "3" and row.split(",")[-2:] == ["harmonic_balance", "0"]


def test_newton_is_line_searched_and_the_continuation_adapts_its_step(rig, lin):
    """Each accepted Newton iteration lowers the squared residual norm (the merit the line search
    holds), and a continuation step that fails is halved rather than ending the continuation."""
    hb = fq.HarmonicBalance(lin, fq.inputs(rig)["roll_moment"], 1)
    w = 2 * np.pi * 2.0
    st, ok, it = hb.solve(1e3, w)
    assert ok and all(b < a for a, b in zip(hb.trace, hb.trace[1:]))
    calls = []
    real = hb.solve

    def flaky(U, w, start=None, tol=1e-5, max_iter=40):
        calls.append(U)
        if len(calls) in (1, 3):  # the direct attempt, and the second continuation step
            return start if start is not None else hb.linear_start(U, w), False, 1
        return real(U, w, start, tol, max_iter)

    hb.solve = flaky
    st2, ok2, _ = hb.solve_continued(1e3, w, steps=2)
    assert ok2
    assert calls[3] - calls[1] == pytest.approx((calls[2] - calls[1]) / 2)  # the failed step, halved
    assert calls[-1] == 1e3
    np.testing.assert_allclose(st2.harm, st.harm, rtol=1e-4, atol=1e-8 * np.max(np.abs(st.harm)))


def test_response_files_carry_units(rig, lin, tmp_path):
    fr = fq.frequency_response(rig, "roll_moment", ["body.roll", "node.j1.p"], fq.frequency_grid(0.5, 10, 30), lin=lin)
    fr.to_csv(tmp_path / "h.csv")
    head = (tmp_path / "h.csv").read_text().splitlines()[0]
    assert "|body.roll| [rad/(N*m)]" in head and "phase(node.j1.p) [deg]" in head
    d = json.loads(fr.to_json())
    assert d["outputs"]["node.j1.p"]["unit"] == "Pa/(N*m)"
    assert "linearisation at static equilibrium" in d["basis"]
    pk = fr.peaks["body.roll"][0]
    assert pk.pole_frequency_hz is not None and 0 < pk.pole_damping_ratio < 1


def test_frf_command_prints_peaks_and_refuses_bad_arguments(tmp_path, capsys):
    from hisnet.faces.cli import main

    path = tmp_path / "roll_rig.yaml"
    path.write_text(RIG)
    assert main(["frf", str(path), "-o", "body.roll", "-f", "0.5:8:60", "--csv", str(tmp_path / "h.csv")]) == 0
    out = capsys.readouterr().out
    assert "linearisation at static equilibrium" in out and "peak" in out and "pole" in out
    assert (tmp_path / "h.csv").is_file()
    assert main(["frf", str(path), "-o", "body.roll", "-f", "0.5:8:5", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["input"] == "roll_moment" and len(d["outputs"]["body.roll"]["magnitude"]) == 5
    assert main(["frf", str(path), "--input", "pitch_moment"]) == 2
    assert "no input 'pitch_moment'" in capsys.readouterr().err
    assert main(["frf", str(path), "--amplitude", "3 m"]) == 2
    assert "expected a moment" in capsys.readouterr().err
    assert main(["frf", str(path), "-f", "5:1:10"]) == 2
    # the truncation check solves each point with two more harmonics than asked, up to the most
    assert fq.MAX_HARMONICS - fq.TRUNCATION_STEP == 48
    for h in ("0", "49"):
        assert main(["frf", str(path), "--amplitude", "1 kN*m", "--harmonics", h, "-f", "1:2:2"]) == 2
        assert "expected 1 to 48" in capsys.readouterr().err


def test_peaks_of_a_one_dof_oscillator():
    """|H| of x'' + 2 zeta wn x' + wn^2 x peaks at wn*sqrt(1 - 2 zeta^2) with height 1/(2 zeta
    sqrt(1 - zeta^2))/wn^2; the half-power bandwidth gives zeta for light damping. A gap (a
    frequency without an answer) leaves the peak alone."""
    fn, zeta = 5.0, 0.02
    f = np.linspace(3.0, 7.0, 4001)
    wn, w = 2 * np.pi * fn, 2 * np.pi * f
    H = 1.0 / (wn**2 - w**2 + 2j * zeta * wn * w)
    pk = fq.find_peaks(f, H)[0]
    assert pk.frequency_hz == pytest.approx(fn * np.sqrt(1 - 2 * zeta**2), rel=1e-6)
    assert pk.magnitude == pytest.approx(1 / (2 * zeta * np.sqrt(1 - zeta**2)) / wn**2, rel=1e-6)
    assert pk.half_power_damping_ratio == pytest.approx(zeta, rel=1e-2)
    H[100] = np.nan
    assert fq.find_peaks(f, H)[0].frequency_hz == pytest.approx(pk.frequency_hz, rel=1e-9)


def _balance_only(tmp_path, frequencies: str, amplitude: str) -> int:
    """``hisnet frf`` on the rig at ``amplitude``, one harmonic, the harmonic balance alone."""
    from hisnet.faces.cli import main

    path = tmp_path / "roll_rig.yaml"
    path.write_text(RIG)
    args = ["-o", "body.roll", "-f", frequencies, "--amplitude", amplitude, "--harmonics", "1"]
    return main(["frf", str(path), *args, "--method", "harmonic_balance"])


def test_a_harmonic_balance_that_converges_nowhere_fails_and_says_so(tmp_path, capsys, monkeypatch):
    """A residual without a finite value (no periodic answer to find) is a frequency without an
    answer, not a traceback, even after the continuation in the amplitude; a response with no
    frequency answered is a failure (exit 3) that says what to try, not a table of NaN reported as
    success. (A singular Newton matrix is not a failure by itself: a least-squares step takes its
    place.)"""
    from hisnet.faces.cli import EXIT_SOLVER

    real = fq.HarmonicBalance.residual

    def nowhere(self, *args, **kwargs):
        R0, Rh, mass, smp = real(self, *args, **kwargs)
        return R0 * np.nan, Rh, mass, smp

    monkeypatch.setattr(fq.HarmonicBalance, "residual", nowhere)
    rc = _balance_only(tmp_path, "1:3:3", "2 kN*m")
    captured = capsys.readouterr()
    assert rc == EXIT_SOLVER, captured
    assert "the harmonic balance found no periodic answer at 3 of 3 frequencies" in captured.out
    assert "no periodic answer at any frequency" in captured.err and "Traceback" not in captured.err


def test_frf_command_says_where_the_truncation_check_refused_the_answer(tmp_path, capsys, monkeypatch):
    """With a tolerance no two orders can meet, every frequency is refused for its truncation: the
    command says so and fails (exit 3) rather than printing a response."""
    from hisnet.faces.cli import EXIT_SOLVER

    monkeypatch.setattr(fq, "TRUNCATION_TOL", 0.0)
    monkeypatch.setattr(fq, "TRUNCATION_MAX_HARMONICS", 3)
    rc = _balance_only(tmp_path, "2:2.2:2", "1 kN*m")
    captured = capsys.readouterr()
    assert rc == EXIT_SOLVER, captured
    assert "the harmonic balance found no periodic answer at 2 of 2 frequencies" in captured.out
    assert "at 2 of them (2 to 2.2 Hz) the answer changed by more than 0% with more harmonics" in captured.out
    assert "harmonics used" not in captured.out


def test_where_the_harmonic_balance_refuses_the_integration_answers_like_the_sine_transient(rig, lin):
    """At 7 kN*m the truncation check refuses every harmonic-balance answer (above); ``auto``
    then finds the periodic steady state by hisnet's own run (CVODE on the compiled right-hand
    side, rtol 1e-6) and reports it, flagged, within 0.5 % of the independent sine-driven
    integration (its own CVODE, dense Jacobian, rtol 1e-8) in magnitude and 0.5 degree in phase."""
    f, U = 2.0, 7e3
    tr = fq.sine_response(rig, "roll_moment", U, f, ["body.roll"], settle_time=3.0)[0]
    hb_only = fq.frequency_response(rig, "roll_moment", ["body.roll"], [f], U, 3, lin=lin, method="time_domain")
    assert hb_only.method == ["time_domain"] and hb_only.converged[0] and hb_only.iterations[0] == 0
    h = hb_only.H[0, 0]
    assert abs(abs(h) - abs(tr)) < 5e-3 * abs(tr)
    assert abs(np.degrees(np.angle(h / tr))) < 0.5
    assert fq.PERIODIC_SETTLE <= hb_only.periods[0] < fq.PERIODIC_MAX_PERIODS
    assert 0 < hb_only.periodic_change[0] < 10 * fq.PERIODIC_TOL
    assert "time domain" in hb_only.basis


def test_auto_falls_back_to_the_integration_and_says_which_method_answered(rig, lin, monkeypatch):
    """``auto`` answers a refused harmonic-balance point by integration and keeps the balance's
    reason; the JSON says per frequency which method answered. At 1 kN*m, where the balance's
    three and five harmonics agree, the two methods agree within the truncation tolerance."""
    hb = fq.frequency_response(rig, "roll_moment", ["body.roll"], [2.0], 1e3, 3, lin=lin)
    assert hb.method == ["harmonic_balance"] and hb.periods[0] == 0
    tol = fq.TRUNCATION_TOL
    monkeypatch.setattr(fq, "TRUNCATION_TOL", 0.0)  # no two orders agree: the balance refuses
    monkeypatch.setattr(fq, "TRUNCATION_MAX_HARMONICS", 3)
    fr = fq.frequency_response(rig, "roll_moment", ["body.roll"], [2.0], 1e3, 1, lin=lin)
    assert fr.converged[0] and fr.method == ["time_domain"] and fr.failure[0] == "truncation"
    assert abs(fr.H[0, 0] - hb.H[0, 0]) < tol * abs(hb.H[0, 0])
    d = json.loads(fr.to_json())
    assert d["method"] == ["time_domain"] and d["periods"][0] >= fq.PERIODIC_SETTLE


def test_a_response_that_does_not_settle_is_not_reported(rig, monkeypatch):
    """A run whose fundamental keeps changing from period to period (here: a tolerance no run
    meets, within a few periods) has no periodic answer: NaN, not periodic, and the reason."""
    monkeypatch.setattr(fq, "PERIODIC_TOL", 0.0)
    monkeypatch.setattr(fq, "PERIODIC_MAX_PERIODS", fq.PERIODIC_SETTLE + 2)
    ans = fq.periodic_response(rig, fq.inputs(rig)["roll_moment"], 1e3, 2.0, ["body.roll"])
    assert not ans.periodic and np.isnan(ans.H).all() and ans.periods == fq.PERIODIC_SETTLE + 2
    assert "not periodic after 8 periods" in ans.failure and ans.change > 0


def test_frf_command_answers_by_integration_and_refuses_mixed_options(tmp_path, capsys):
    from hisnet.faces.cli import main

    path = tmp_path / "roll_rig.yaml"
    path.write_text(RIG)
    rc = main(
        ["frf", str(path), "-o", "body.roll", "-f", "1.5:2.5:2", "--amplitude", "1 kN*m", "--method", "time_domain"]
    )
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "at 2 of 2 frequencies (1.5 to 2.5 Hz) the response is the periodic steady state of an integration" in out
    assert "time domain at an input amplitude of 1000 N*m" in out
    assert main(["frf", str(path), "-f", "1:2:2", "--method", "time_domain"]) == 2
    assert "give --amplitude too" in capsys.readouterr().err
    bad = ["--amplitude", "1 kN*m", "--method", "time_domain", "--harmonics", "3"]
    assert main(["frf", str(path), "-f", "1:2:2", *bad]) == 2
    assert "does not use" in capsys.readouterr().err


def test_the_free_motion_left_is_the_tail_of_its_geometric_decay():
    """A fundamental ``H_k = H + A*r**k`` (a free motion decaying by ``r`` a period) changes by
    ``|A|*r**(k-1)*(1 - r)`` a period; from two changes the estimate of what is left equals
    ``|H_k - H|`` exactly, where the change alone (0.2 % at r = 0.9) is nine times too small."""
    H, A, r = 1.0, 0.05, 0.9
    seq = [H + A * r**k for k in range(40)]
    for k in range(2, 40):
        d_prev, d = abs(seq[k - 1] - seq[k - 2]), abs(seq[k] - seq[k - 1])
        assert fq._transient_left(d_prev, d) == pytest.approx(abs(seq[k] - H), rel=1e-9)
    assert fq._transient_left(1e-3, 1e-3) == math.inf  # not shrinking: no estimate
    assert fq._transient_left(math.inf, 1e-3) == math.inf  # the first change: no ratio yet
    assert fq._transient_left(1e-3, 1e-12) == 1e-12  # round-off: nothing left
