"""Reproduce the reference paper's results section and write docs/paper_comparison.md.

    python tools/reproduce_paper.py                 # all five runs (about 3 minutes), report and plots
    python tools/reproduce_paper.py --runs DIR      # keep the runs in DIR and reuse them when unchanged

It runs every paper scenario on the shipped circuits (half car: roll 50 kNm, bounce 50 kN; full
car: roll 100 kNm, bounce 100 kN, pitch 100 kNm), measures each figure of
``tools/paper_figures.yaml`` that hisnet can measure, and writes a table of paper value, hisnet
value, relative difference and the target tolerance (the issue's: first-peak kinematics 10 %,
full-car bounce and pitch peaks 25 %, peak chamber pressures 35 %), the paper's qualitative
claims each checked, the effective stiffness and damping of every transient by both definitions
(total, and relative to the axle) and two fit windows, the figures that no parameter choice can
reach with their one-line bounds, and PNG plots laid out as the paper's Figs. 6 to 16.

Times: the paper's times are absolute (each pulse starts at t = 0.1 s); a time is compared as
its time after the start of the pulse, the measure the kinematics target names.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import hisnet  # noqa: E402
from hisnet.analysis import AnalysisError, fit_transient, static_stiffness, transient_figures  # noqa: E402
from hisnet.input.units import to_si  # noqa: E402
from hisnet.results import Result  # noqa: E402

PAPER = yaml.safe_load((ROOT / "tools" / "paper_figures.yaml").read_text())
PULSE_START = 0.1  # s, every paper impulse

CASES = {
    "half_roll": ("circuits/halfcar.yaml", "roll_50kNm"),
    "half_bounce": ("circuits/halfcar.yaml", "bounce_50kN"),
    "full_roll": ("circuits/fullcar.yaml", "roll_100kNm"),
    "full_bounce": ("circuits/fullcar.yaml", "bounce_100kN"),
    "full_pitch": ("circuits/fullcar.yaml", "pitch_100kNm"),
}
KINEMATICS, PEAKS, PRESSURES = 0.10, 0.25, 0.35  # the target tolerances


def paper(path: str) -> dict:
    node = PAPER
    for k in path.split("."):
        node = node[k]
    return node


def _seconds(text: str) -> float:
    return float(str(text).split()[0])


# -- runs ----------------------------------------------------------------------------------------
def run_case(name: str, overrides: dict | None = None, end_time: float | None = None, cache: Path | None = None):
    """Run one paper case; with ``cache``, reuse a saved run of the same circuit text, overrides
    and end time."""
    path, scenario = CASES[name]
    circuit = hisnet.load(ROOT / path, overrides=overrides)
    key = hashlib.sha256(
        json.dumps(["\n".join(circuit.source_lines), overrides or {}, end_time, hisnet.__version__]).encode()
    ).hexdigest()[:16]
    if cache is not None:
        d = cache / f"{name}-{key}"
        if (d / "summary.json").exists():
            return Result.load(d)
    sc = circuit.scenario(scenario)
    if end_time is not None:
        sc.end_time = end_time
    result = hisnet.simulate(hisnet.assemble(circuit), sc)
    if result.solver["status"] != "success":
        raise RuntimeError(f"{name}: {result.solver['status']}: {result.solver['message']}")
    if cache is not None:
        result.save(cache / f"{name}-{key}")
    return result


# -- measurements --------------------------------------------------------------------------------
@dataclass
class Row:
    """One compared figure: the paper's value, hisnet's, and the target tolerance (None: reported only)."""

    key: str
    what: str
    paper: float
    hisnet: float
    unit: str
    tolerance: float | None = None
    note: str = ""

    @property
    def difference(self) -> float:
        return (self.hisnet - self.paper) / self.paper

    @property
    def status(self) -> str:
        if self.tolerance is None:
            return "reported"
        return "within" if abs(self.difference) <= self.tolerance else "outside"


def _peak_abs(result, name):
    x = result[name]
    i = int(np.argmax(np.abs(x)))
    return float(abs(x[i])), float(result.time[i])


def kinematic_rows(res: dict) -> list[Row]:
    """First-peak kinematics and peak pressures of every case beside the paper."""
    rows = []
    hr = res.get("half_roll")
    if hr is not None:
        p = paper("half_car.roll_impulse_50kNm")
        roll = transient_figures(hr, "roll")
        rows += [
            Row("half.roll.max", "half car: peak roll", p["max_roll"]["value"], roll["peak"], "rad", KINEMATICS),
            Row(
                "half.roll.t_max",
                "half car: time of peak roll after the pulse",
                _seconds(p["max_roll"]["at"]) - PULSE_START,
                roll["t_peak"] - PULSE_START,
                "s",
                KINEMATICS,
            ),
            Row(
                "half.roll.rate",
                "half car: initial (largest) roll rate",
                p["initial_max_roll_rate"]["value"],
                math.degrees(abs(roll["peak_rate"])),
                "deg/s",
                KINEMATICS,
            ),
        ]
        w, tw = max(_peak_abs(hr, f"wheel.{c}.z") for c in ("left", "right"))
        rows += [
            Row(
                "half.wheel.max",
                "half car: peak wheel displacement",
                p["max_wheel_displacement"]["value"],
                w * 1e3,
                "mm",
                KINEMATICS,
            ),
            Row(
                "half.wheel.t_max",
                "half car: time of peak wheel displacement after the pulse",
                _seconds(p["max_wheel_displacement"]["at"]) - PULSE_START,
                tw - PULSE_START,
                "s",
                None,
            ),
        ]
        tr, ttr = hr.peak("node.right_top.p")
        tl, ttl = hr.peak("node.left_top.p")
        rows += [
            Row(
                "half.p_tr.max",
                "half car: peak top-right chamber pressure",
                p["max_pressure_top_right_cylinder"]["value"],
                tr / 1e6,
                "MPa",
                PRESSURES,
            ),
            Row(
                "half.p_tr.t_max",
                "half car: time of the top-right peak after the pulse",
                _seconds(p["max_pressure_top_right_cylinder"]["at"]) - PULSE_START,
                ttr - PULSE_START,
                "s",
                None,
            ),
            Row(
                "half.p_tl.max",
                "half car: peak top-left chamber pressure",
                p["max_pressure_top_left_cylinder"]["value"],
                tl / 1e6,
                "MPa",
                PRESSURES,
            ),
            Row(
                "half.p_tl.t_max",
                "half car: time of the top-left peak after the pulse",
                _seconds(p["max_pressure_top_left_cylinder"]["at"]) - PULSE_START,
                ttl - PULSE_START,
                "s",
                None,
            ),
            Row(
                "half.p_mean",
                "half car: mean (final) pressure",
                p["mean_pressure"]["value"],
                float(hr["node.right_top.p"][-1]) / 1e6,
                "MPa",
                0.01,
            ),
        ]
    fr = res.get("full_roll")
    if fr is not None:
        p = paper("full_car.roll_impulse_100kNm")
        roll = transient_figures(fr, "roll")
        tr, _ = fr.peak("node.front_right_top.p")
        tl, _ = fr.peak("node.front_left_top.p")
        rows += [
            Row("full.roll.max", "full car: peak roll", p["max_roll"]["value"], roll["peak"], "rad", KINEMATICS),
            Row(
                "full.roll.t_max",
                "full car: time of peak roll after the pulse",
                _seconds(p["max_roll"]["at"]) - PULSE_START,
                roll["t_peak"] - PULSE_START,
                "s",
                KINEMATICS,
            ),
            Row(
                "full.p_tr.max",
                "full car: peak top-right (front) chamber pressure",
                p["max_pressure_top_right_cylinder"]["value"],
                tr / 1e6,
                "MPa",
                PRESSURES,
            ),
            Row(
                "full.p_tl.max",
                "full car: peak top-left (front) chamber pressure",
                p["max_pressure_top_left_cylinder"]["value"],
                tl / 1e6,
                "MPa",
                PRESSURES,
            ),
        ]
    fb = res.get("full_bounce")
    if fb is not None:
        p = paper("full_car.bounce_impulse_100kN")
        b = transient_figures(fb, "bounce")
        bottom = max(fb.peak(f"node.{c}_bottom.p")[0] for c in ("front_left", "front_right"))
        acc = max(fb.peak(f"node.{a}.p")[0] for a in ("acc1", "acc2"))
        rows += [
            Row(
                "full.bounce.max", "full car: peak bounce", p["max_bounce"]["value"], abs(b["peak"]) * 1e3, "mm", PEAKS
            ),
            Row(
                "full.bounce.t_max",
                "full car: time of peak bounce after the pulse",
                _seconds(p["max_bounce"]["at"]) - PULSE_START,
                b["t_peak"] - PULSE_START,
                "s",
                PEAKS,
            ),
            Row(
                "full.bounce.rate",
                "full car: initial bounce rate",
                p["initial_bounce_rate"]["value"],
                abs(b["peak_rate"]) * 1e3,
                "mm/s",
                None,
            ),
            Row(
                "full.p_bottom.max",
                "full car bounce: peak bottom (front) chamber pressure",
                p["bottom_cylinder_pressure_overshoot"]["value"],
                bottom / 1e6,
                "MPa",
                PRESSURES,
            ),
            Row(
                "full.p_acc_bounce.max",
                "full car bounce: peak accumulator pressure",
                p["max_accumulator_pressure"]["value"],
                acc / 1e6,
                "MPa",
                PRESSURES,
            ),
        ]
    fp = res.get("full_pitch")
    if fp is not None:
        p = paper("full_car.pitch_impulse_100kNm")
        pt = transient_figures(fp, "pitch")
        rows += [
            Row("full.pitch.max", "full car: peak pitch", p["max_pitch"]["value"], abs(pt["peak"]), "rad", PEAKS),
            Row(
                "full.pitch.t_max",
                "full car: time of peak pitch after the pulse",
                _seconds(p["max_pitch"]["at"]) - PULSE_START,
                pt["t_peak"] - PULSE_START,
                "s",
                PEAKS,
            ),
        ]
    return rows


def effective_rows(res: dict) -> list[dict]:
    """Effective stiffness and damping ratio of each transient: both definitions, both windows."""
    specs = [
        (
            "half_roll",
            "roll",
            paper("half_car.roll_impulse_50kNm.effective_roll_stiffness")["value"] * 1e3,
            paper("half_car.roll_impulse_50kNm.roll_damping_ratio")["value"],
        ),
        (
            "full_roll",
            "roll",
            paper("full_car.roll_impulse_100kNm.effective_roll_stiffness")["value"] * 1e3,
            paper("full_car.roll_impulse_100kNm.roll_damping_ratio")["value"],
        ),
        (
            "full_bounce",
            "bounce",
            paper("full_car.bounce_impulse_100kN.effective_bounce_stiffness")["value"] * 1e3,
            paper("full_car.bounce_impulse_100kN.bounce_damping_ratio")["value"],
        ),
        ("half_bounce", "bounce", None, None),
        (
            "full_pitch",
            "pitch",
            paper("full_car.pitch_impulse_100kNm.initial_pitch_stiffness")["value"] * 1e3,
            paper("full_car.pitch_impulse_100kNm.pitch_damping_ratio")["value"],
        ),
    ]
    out = []
    for case, mode, k_paper, z_paper in specs:
        r = res.get(case)
        if r is None:
            continue
        t_peak = transient_figures(r, mode)["t_peak"]
        for relative in (False, True):
            for wname, window in (("after 1.0 s", (1.0, None)), ("from the first peak", (t_peak, None))):
                row = {
                    "case": case,
                    "mode": mode,
                    "relative_to_axle": relative,
                    "window": wname,
                    "paper_stiffness": k_paper,
                    "paper_damping_ratio": z_paper,
                }
                try:
                    fit = fit_transient(r, mode, window, relative_to_axle=relative)
                    row.update(
                        stiffness=fit.effective_stiffness,
                        unit=fit.unit,
                        damping_ratio=fit.damping_ratio,
                        frequency_hz=fit.natural_frequency_hz,
                        r2=fit.fit_r2,
                    )
                except AnalysisError as exc:
                    row["refused"] = str(exc)
                out.append(row)
    return out


def implied_first_peak(k: float, zeta: float, inertia: float, impulse: float, duration: float = 0.01):
    """First peak and its time after the pulse start of a linear one-DOF oscillator of stiffness
    ``k``, damping ratio ``zeta`` and inertia ``inertia`` under a rectangular pulse of
    ``impulse`` (N*s or N*m*s) lasting ``duration``: what an effective (k, zeta) pair says the
    first peak should be."""
    from scipy.integrate import solve_ivp

    c = 2 * zeta * math.sqrt(k * inertia)
    f = impulse / duration

    def rhs(t, y):
        return [y[1], ((f if t < duration else 0.0) - c * y[1] - k * y[0]) / inertia]

    sol = solve_ivp(rhs, (0, 1.0), [0.0, 0.0], max_step=1e-4, rtol=1e-9, atol=1e-12)
    i = int(np.argmax(sol.y[0]))
    return float(sol.y[0][i]), float(sol.t[i])


def linear_roll_plane(I, m_u, b, k_t, c_t, moment, k_strut, c_strut, duration=0.01):
    """Peak roll (rad), its time after the pulse and peak wheel displacement (m) of the linear
    antisymmetric roll-plane car (body roll, wheels moving oppositely) with a linear strut of
    stiffness ``k_strut`` and damping ``c_strut`` under a roll-moment pulse."""
    from scipy.integrate import solve_ivp

    def rhs(t, y):
        phi, w, dphi, dw = y
        m = moment if t < duration else 0.0
        f = k_strut * (b * phi - w) + c_strut * (b * dphi - dw)
        return [dphi, dw, (m - 2 * b * f) / I, (f - k_t * w - c_t * dw) / m_u]

    sol = solve_ivp(rhs, (0, 0.5), [0.0] * 4, max_step=2e-4, rtol=1e-8, atol=1e-10)
    i = int(np.argmax(sol.y[0]))
    return float(sol.y[0][i]), float(sol.t[i]), float(np.max(sol.y[1]))


def first_rise_strut(mech, roll_peak: float, wheel_peak: float):
    """The linear strut (k, c) whose roll-plane car reaches the paper's first roll and wheel
    peaks, and the roll damping ratio it implies (suspension roll stiffness and damping
    ``2 b^2 k`` and ``2 b^2 c`` on the roll inertia)."""
    from scipy.optimize import least_squares

    I, m_u, b = float(mech.mass[1]), float(mech.mass[mech.wheel][0]), float(abs(mech.y[0]))
    k_t, c_t = float(mech.k_t[0]), float(mech.c_t[0])
    moment = 50e3

    def resid(u):
        phi, _, w = linear_roll_plane(I, m_u, b, k_t, c_t, moment, math.exp(u[0]), math.exp(u[1]))
        return [math.log(phi / roll_peak), math.log(w / wheel_peak)]

    sol = least_squares(resid, [math.log(1.4e5), math.log(700.0)], x_scale=1.0)
    k, c = (math.exp(v) for v in sol.x)
    zeta = 2 * b**2 * c / (2 * math.sqrt(2 * b**2 * k * I))
    return k, c, zeta


def bounds(res: dict, systems: dict) -> list[dict]:
    """The paper's figures that cannot hold together, each with its one-line bound."""
    out = []
    half = systems["half"]
    mech = half.mech
    # the Table 2 accumulator at the paper's mean pressure: gas volume by the adiabatic law
    t2 = paper("parameters_given.table_2_hydraulic")
    p_s = paper("half_car.roll_impulse_50kNm.mean_pressure")["value"] * 1e6
    p_0, v_0 = to_si(t2["P_p"], "pressure"), to_si(t2["V_p"], "volume")
    gamma = float(t2["gamma"])
    v_gas = v_0 * (p_0 / p_s) ** (1 / gamma)
    b = float(abs(mech.y[0]))
    k_t = float(mech.k_t[0])
    m_u = float(mech.mass[mech.wheel][0])
    I = float(mech.mass[1])
    k_tyre = 2 * k_t * b**2
    k_rigid_mode = I * k_tyre / (I + 2 * m_u * b**2)
    out.append(
        {
            "figure": "half car: effective roll stiffness 240 kN*m/rad (total roll)",
            "bound": f"total body roll rides on the tyres: a rigid suspension gives 2*k_t*b^2 = {k_tyre / 1e3:.0f} "
            f"kN*m/rad statically and a body-roll mode of I*omega^2 = {k_rigid_mode / 1e3:.0f} kN*m/rad "
            "(wheels rolling with the body); 240 is reachable only as roll relative to the axle",
        }
    )
    # effective (k, zeta) pairs against the first peaks they imply
    cases = [
        (
            "half car roll",
            "half_car.roll_impulse_50kNm",
            "effective_roll_stiffness",
            "roll_damping_ratio",
            "max_roll",
            250.0,
            50e3 * 0.01,
            1e3,
        ),
        (
            "full car roll",
            "full_car.roll_impulse_100kNm",
            "effective_roll_stiffness",
            "roll_damping_ratio",
            "max_roll",
            None,
            100e3 * 0.01,
            1e3,
        ),
        (
            "full car bounce",
            "full_car.bounce_impulse_100kN",
            "effective_bounce_stiffness",
            "bounce_damping_ratio",
            "max_bounce",
            None,
            100e3 * 0.01,
            1e3,
        ),
        (
            "full car pitch",
            "full_car.pitch_impulse_100kNm",
            "initial_pitch_stiffness",
            "pitch_damping_ratio",
            "max_pitch",
            None,
            100e3 * 0.01,
            1e3,
        ),
    ]
    full_mech = systems["full"].mech
    inertias = {
        "full car roll": float(full_mech.mass[1]),
        "full car bounce": float(full_mech.mass[0]),
        "full car pitch": float(full_mech.mass[2]),
    }
    for label, base, kk, zk, pk, inertia, impulse, kscale in cases:
        p = paper(base)
        inertia = inertia or inertias[label]
        k, z = p[kk]["value"] * kscale, p[zk]["value"]
        peak, tp = implied_first_peak(k, z, inertia, impulse)
        rep = p[pk]
        scale = 1e3 if rep["unit"] == "mm" else 1.0
        out.append(
            {
                "figure": f"{label}: k = {p[kk]['value']} {p[kk]['unit']} with zeta = {z} beside a first peak of "
                f"{rep['value']} {rep['unit']} at {rep['at']}",
                "bound": f"a linear oscillator of that k and zeta (inertia {inertia:g}) under the same pulse peaks at "
                f"{peak * scale:.3g} {rep['unit']}, {tp:.3f} s after the pulse starts (paper: "
                f"{_seconds(rep['at']) - PULSE_START:.3f} s): the pair describes a more heavily damped, "
                "stiffer motion than the first rise",
            }
        )
    # the top-right pressure of 13 MPa beside the 29 mm wheel and a lightly damped first rise
    hp = paper("half_car.roll_impulse_50kNm")
    force = k_t * hp["max_wheel_displacement"]["value"] * 1e-3  # strut force at the wheel's peak, N
    p_tr = hp["max_pressure_top_right_cylinder"]["value"] * 1e6
    ratio = 0.75  # annulus over piston area with the rod at half the bore
    # strut force >= A_p*(p_top - p_s) + A_a*p_s (the other circuit at worst at vacuum): the largest A_p
    a_p = force / (p_tr - p_s + ratio * p_s)
    stroke = b * hp["max_roll"]["value"] - hp["max_wheel_displacement"]["value"] * 1e-3
    v_left = v_gas - (1 + ratio) * a_p * stroke
    p_gas = p_s * (v_gas / v_left) ** gamma
    f_gas = a_p * (p_gas - p_s) + ratio * a_p * p_s + float(mech.k_s[0]) * stroke
    k_lin, c_lin, zeta_lin = first_rise_strut(
        mech, hp["max_roll"]["value"], hp["max_wheel_displacement"]["value"] * 1e-3
    )
    out.append(
        {
            "figure": "half car: 13 MPa in the top-right chamber with a 29 mm wheel and a 0.090 rad first peak",
            "bound": f"the wheel's 29 mm needs a strut force of k_t*29 mm = {force / 1e3:.1f} kN; carried at 13 MPa "
            f"that allows a piston of at most {a_p * 1e6:.0f} mm^2 (bore {math.sqrt(4 * a_p / math.pi) * 1e3:.1f} mm), "
            f"whose gas, compressed by the {stroke * 1e3:.1f} mm strut stroke of the first peak, supplies "
            f"{p_gas / 1e6:.1f} MPa and {f_gas / 1e3:.1f} kN with the spring: the rest must be valve pressure drop, "
            "which dissipates energy that the first rise keeps: a linear strut reaching both 0.090 rad and 29 mm "
            f"has k = {k_lin / 1e3:.0f} kN/m and c = {c_lin:.0f} N*s/m, a roll damping ratio of {zeta_lin:.2f}; "
            "and accumulator 2 cannot 'closely follow' 13 MPa",
        }
    )
    # static roll stiffness 124 kN*m/rad with the Table 2 accumulator
    compliance = v_gas / (gamma * p_s)
    k_springs = 2 * float(mech.k_s[0]) * b**2
    k_needed = paper("half_car.static.roll_stiffness")["value"] * 1e3 - k_springs
    area = math.sqrt(k_needed * compliance / (2 * b**2))
    displaced = area * b * paper("half_car.roll_impulse_50kNm.max_roll")["value"]
    out.append(
        {
            "figure": "half car: static roll stiffness 124 kN*m/rad",
            "bound": f"with the Table 2 accumulator ({t2['V_p']} at {t2['P_p']}: {v_gas * 1e6:.0f} ml of gas at 2 MPa, "
            f"compliance V/(gamma p) = {compliance:.3g} m^3/Pa) the hydraulic share of {k_needed / 1e3:.0f} "
            f"kN*m/rad (beyond the springs' 2 k_s b^2, rigid tyres) needs A_p + A_a = {area * 1e6:.0f} mm^2 "
            f"per circuit, which at the reported 0.090 rad pushes {displaced * 1e6:.0f} ml into an accumulator "
            f"holding {v_gas * 1e6:.0f} ml of gas",
        }
    )
    return out


def claims(res: dict, systems: dict) -> list[dict]:
    """The paper's qualitative claims, each measured."""
    out = []
    fp = res.get("full_pitch")
    if fp is not None:
        dev = max(float(np.max(np.abs(fp[f"node.{a}.p"] - fp[f"node.{a}.p"][0]))) for a in ("acc1", "acc2"))
        flow = max(float(np.max(np.abs(fp[f"edge.v_{a}.q"]))) for a in ("acc1", "acc2"))
        out.append(
            {
                "claim": "pitch sends no flow to the accumulators",
                "measured": f"largest accumulator pressure change {dev / 1e3:.3g} kPa, largest accumulator-valve "
                f"flow {flow * 6e4:.3g} l/min",
                "holds": dev < 0.05e6,
            }
        )
    full = systems["full"]
    mech = full.mech
    series = float(np.sum(mech.k_s * mech.k_t / (mech.k_s + mech.k_t)))
    kb = static_stiffness(full, "bounce", tyres=True).value
    out.append(
        {
            "claim": "bounce stiffness is close to the springs in series with the tyres",
            "measured": f"static bounce stiffness {kb / 1e3:.1f} kN/m on the tyres; springs in series with tyres "
            f"{series / 1e3:.1f} kN/m ({(kb - series) / series:+.1%})",
            "holds": abs(kb - series) / series < 0.10,
        }
    )
    hr, fr = res.get("half_roll"), res.get("full_roll")
    if hr is not None and fr is not None:
        h, f = float(np.max(hr["body.roll"])), float(np.max(fr["body.roll"]))
        out.append(
            {
                "claim": "the half car rolls more than the full car (paper: 8 % more)",
                "measured": f"peak roll {h:.4f} rad (half) against {f:.4f} rad (full): {h / f - 1:+.1%}",
                "holds": h > f,
            }
        )
    hb, fb = res.get("half_bounce"), res.get("full_bounce")
    if hb is not None and fb is not None:
        h, f = _peak_abs(hb, "body.bounce")[0], _peak_abs(fb, "body.bounce")[0]
        out.append(
            {
                "claim": "half and full car agree in bounce within a few percent",
                "measured": f"peak bounce {h * 1e3:.2f} mm (half) against {f * 1e3:.2f} mm (full): {h / f - 1:+.1%}",
                "holds": abs(h / f - 1) < 0.05,
            }
        )
    return out


# -- plots ---------------------------------------------------------------------------------------
FIGURES = {
    "fig06_half_roll_displacements": (
        "Fig. 6: half car, 50 kN*m roll pulse",
        [
            ("half_roll", "wheel.left.z", "left wheel"),
            ("half_roll", "wheel.right.z", "right wheel"),
            ("half_roll", "body.roll", "roll"),
        ],
    ),
    "fig07_half_roll_pressures": (
        "Fig. 7: half car, 50 kN*m roll pulse",
        [
            ("half_roll", "node.left_top.p", "top left"),
            ("half_roll", "node.right_top.p", "top right"),
            ("half_roll", "node.acc2.p", "accumulator 2"),
        ],
    ),
    "fig08_full_roll_displacements": (
        "Fig. 8: full car, 100 kN*m roll pulse",
        [
            ("full_roll", "wheel.front_left.z", "front left wheel"),
            ("full_roll", "wheel.front_right.z", "front right wheel"),
            ("full_roll", "body.roll", "roll"),
        ],
    ),
    "fig09_full_roll_pressures": (
        "Fig. 9: full car, 100 kN*m roll pulse",
        [
            ("full_roll", "node.front_left_top.p", "top left"),
            ("full_roll", "node.front_right_top.p", "top right"),
            ("full_roll", "node.acc2.p", "accumulator 2"),
        ],
    ),
    "fig10_roll_half_vs_full": (
        "Fig. 10: roll, half car against full car",
        [("half_roll", "body.roll", "half car"), ("full_roll", "body.roll", "full car")],
    ),
    "fig11_pressure_half_vs_full": (
        "Fig. 11: top-right pressure, half car against full car",
        [("half_roll", "node.right_top.p", "half car"), ("full_roll", "node.front_right_top.p", "full car")],
    ),
    "fig12_full_bounce_displacements": (
        "Fig. 12: full car, 100 kN bounce pulse",
        [("full_bounce", "wheel.front_left.z", "wheel"), ("full_bounce", "body.bounce", "bounce")],
    ),
    "fig13_full_bounce_pressures": (
        "Fig. 13: full car, 100 kN bounce pulse",
        [
            ("full_bounce", "node.front_left_bottom.p", "bottom"),
            ("full_bounce", "node.front_left_top.p", "top"),
            ("full_bounce", "node.acc1.p", "accumulator 1"),
        ],
    ),
    "fig14_bounce_half_vs_full": (
        "Fig. 14: bounce, half car against full car",
        [
            ("half_bounce", "body.bounce", "half car bounce"),
            ("full_bounce", "body.bounce", "full car bounce"),
            ("half_bounce", "wheel.left.z", "half car wheel"),
            ("full_bounce", "wheel.front_left.z", "full car wheel"),
        ],
    ),
    "fig15_full_pitch_displacements": (
        "Fig. 15: full car, 100 kN*m pitch pulse",
        [
            ("full_pitch", "wheel.rear_left.z", "back wheel"),
            ("full_pitch", "wheel.front_left.z", "front wheel"),
            ("full_pitch", "body.pitch", "pitch"),
        ],
    ),
    "fig16_full_pitch_pressures": (
        "Fig. 16: full car, 100 kN*m pitch pulse",
        [
            ("full_pitch", "node.front_left_bottom.p", "bottom"),
            ("full_pitch", "node.front_left_top.p", "top"),
            ("full_pitch", "node.acc1.p", "accumulator 1"),
        ],
    ),
}


def plot_figures(res: dict, out_dir: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    for stem, (title, lines) in FIGURES.items():
        if any(case not in res for case, _, _ in lines):
            continue
        fig, ax = plt.subplots(figsize=(7.0, 3.6), dpi=110)
        twin = None
        for case, ch, label in lines:
            r = res[case]
            x = r[ch]
            if ch.endswith(".p"):
                ax.plot(r.time, x / 1e6, label=label)
                ax.set_ylabel("pressure (MPa)")
            elif ch in ("body.roll", "body.pitch") and any(c.endswith(".z") for _, c, _ in lines):
                twin = twin or ax.twinx()
                twin.plot(r.time, x, "k", lw=2.0, label=label)
                twin.set_ylabel("angle (rad)")
            elif ch in ("body.roll", "body.pitch"):
                ax.plot(r.time, x, label=label)
                ax.set_ylabel("angle (rad)")
            else:
                ax.plot(r.time, x * 1e3, ":" if "wheel" in ch else "-", label=label)
                ax.set_ylabel("displacement (mm)")
        if twin is not None:  # both axes symmetric about zero, so their zeros line up
            for a in (ax, twin):
                lim = max(abs(v) for v in a.get_ylim())
                a.set_ylim(-lim, lim)
        ax.set_xlabel("time (s)")
        ax.set_xlim(0, 1.5)
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
        handles, labels = ax.get_legend_handles_labels()
        if twin is not None:
            h2, l2 = twin.get_legend_handles_labels()
            handles, labels = handles + h2, labels + l2
        ax.legend(handles, labels, fontsize=8, loc="upper right")
        fig.tight_layout()
        path = out_dir / f"{stem}.png"
        fig.savefig(path)
        plt.close(fig)
        written.append(path)
    return written


# -- report --------------------------------------------------------------------------------------
def _fmt(v: float) -> str:
    return f"{v:.4g}"


def write_report(res, rows, eff, bnds, clms, static, path: Path, command: str, wall: float) -> None:
    lines = [
        "# hisnet against the reference paper",
        "",
        "Written by `tools/reproduce_paper.py` (do not edit by hand); regenerate with",
        "",
        f"    {command}",
        "",
        f"({wall:.0f} s of wall time when this page was written, with numba's compiled kernel already in its cache;",
        "the first run on a machine compiles it first, 15 to 20 s, and a machine busy with other work takes longer.)",
        "The paper's figures are those of `tools/paper_figures.yaml`,",
        "transcribed from *Transient Characteristics of a Hydraulically Interconnected Suspension System*; hisnet's",
        "come from the shipped `circuits/halfcar.yaml` and `circuits/fullcar.yaml`. Times are compared as times after",
        "the pulse starts (t = 0.1 s). Difference = (hisnet - paper) / paper.",
        "",
        "The withheld parameters (cylinder bore and rod, chamber-valve cracking pressure, spring and lift,",
        "accumulator-valve cracking pressure; for the full car its accumulator volume) were calibrated to the",
        "targeted figures below with `tools/calibrate_paper.py` (Nelder-Mead on the log-parameters for the half car,",
        "a scan of the accumulator volume for the full car, which keeps the half car's hardware; cost the sum of",
        "(ln(hisnet/paper)/tolerance)^2); the values chosen are in the circuit files, marked [cal], with reasons.",
        "",
        "## First peaks and peak pressures",
        "",
        "| figure | paper | hisnet | unit | difference | target | |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        tol = "" if r.tolerance is None else f"{r.tolerance:.0%}"
        lines.append(
            f"| {r.what} | {_fmt(r.paper)} | {_fmt(r.hisnet)} | {r.unit} | {r.difference:+.1%} | {tol} | {r.status} |"
        )
    n_in = sum(r.status == "within" for r in rows)
    n_t = sum(r.tolerance is not None for r in rows)
    lines += ["", f"{n_in} of {n_t} targeted figures lie within their target.", ""]
    lines += [
        "## Static stiffness",
        "",
        "| mode | car | with tyres | suspension only | unit | paper |",
        "|---|---|---|---|---|---|",
    ]
    for car, d in static.items():
        for mode, v in d.items():
            scale, unit = 1e-3, ("kN/m" if v["unit"] == "N/m" else "kN*m/rad")
            pap = "124 (tyres not stated)" if (car, mode) == ("half", "roll") else ""
            lines.append(
                f"| {mode} | {car} | {v['value'] * scale:.1f} | {v['suspension_only'] * scale:.1f} | {unit} | {pap} |"
            )
    lines += [
        "",
        "## Effective stiffness and damping from the transients",
        "",
        "A damped sinusoid fitted by least squares to the mode coordinate (`hisnet analyze`), for the total",
        "motion and for the body's motion relative to its wheel plane, over the paper's window (after 1.0 s)",
        "and from the first peak to the end. A window with no swing past its final value (an overdamped decay) is",
        "refused: it has no frequency or damping ratio to give. No window and neither definition reaches the paper's",
        "effective stiffness and damping pairs together with its first peaks; the bounds below say why.",
        "",
        "| case | coordinate | window | stiffness | paper | damping ratio | paper | R^2 |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for e in eff:
        coord = "relative to axle" if e["relative_to_axle"] else "total"
        ps = "" if e["paper_stiffness"] is None else f"{e['paper_stiffness'] / 1e3:.4g}"
        pz = "" if e["paper_damping_ratio"] is None else f"{e['paper_damping_ratio']:.2f}"
        if "refused" in e:
            lines.append(f"| {e['case']} | {coord} | {e['window']} | refused: no overshoot to fit | {ps} | | {pz} | |")
        else:
            unit = "kN/m" if e["unit"] == "N/m" else "kN*m/rad"
            lines.append(
                f"| {e['case']} | {coord} | {e['window']} | {e['stiffness'] / 1e3:.4g} {unit} | {ps} | "
                f"{e['damping_ratio']:.3f} | {pz} | {e['r2']:.3f} |"
            )
    lines += ["", "## The paper's claims", "", "| claim | measured | holds |", "|---|---|---|"]
    for c in clms:
        lines.append(f"| {c['claim']} | {c['measured']} | {'yes' if c['holds'] else 'no'} |")
    lines += ["", "## Figures that cannot all hold at once", ""]
    for b in bnds:
        lines.append(f"- **{b['figure']}**: {b['bound']}.")
    lines += ["", "## Plots (the paper's Figs. 6 to 16)", ""]
    for stem, (title, _) in FIGURES.items():
        lines.append(f"![{title}](paper/{stem}.png)")
        lines.append("")
    path.write_text("\n".join(lines) + "\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=Path, help="directory to keep the runs in and reuse them from")
    ap.add_argument("--out", type=Path, default=ROOT / "docs", help="where paper_comparison.md and paper/ go")
    ap.add_argument("--cases", nargs="+", choices=tuple(CASES), default=list(CASES))
    ap.add_argument(
        "--json", type=Path, help="where the compared figures go as JSON (default: OUT/paper_comparison.json)"
    )
    args = ap.parse_args(argv)
    start = time.monotonic()
    res = {}
    for name in args.cases:
        t0 = time.monotonic()
        res[name] = run_case(name, cache=args.runs)
        print(f"{name}: {time.monotonic() - t0:.1f} s", file=sys.stderr)
    systems = {
        "half": hisnet.assemble(hisnet.load(ROOT / CASES["half_roll"][0])),
        "full": hisnet.assemble(hisnet.load(ROOT / CASES["full_roll"][0])),
    }
    static = {}
    for car, system in systems.items():
        static[car] = {}
        for mode in system.mech.mode_inertias():
            w = static_stiffness(system, mode, tyres=True)
            wo = static_stiffness(system, mode, tyres=False)
            static[car][mode] = {"value": w.value, "suspension_only": wo.value, "unit": w.unit}
    rows = kinematic_rows(res)
    eff = effective_rows(res)
    bnds = bounds(res, systems)
    clms = claims(res, systems)
    plots_dir = args.out / "paper"
    plots_dir.mkdir(parents=True, exist_ok=True)
    plot_figures(res, plots_dir)
    command = "python tools/reproduce_paper.py" + (f" --runs {args.runs}" if args.runs else "")
    write_report(
        res, rows, eff, bnds, clms, static, args.out / "paper_comparison.md", command, time.monotonic() - start
    )
    json_path = args.json or args.out / "paper_comparison.json"
    if json_path:
        json_path.write_text(
            json.dumps(
                {
                    "rows": [r.__dict__ | {"difference": r.difference, "status": r.status} for r in rows],
                    "effective": eff,
                    "claims": clms,
                    "static": static,
                },
                indent=2,
                default=float,
            )
        )
    for r in rows:
        print(
            f"{r.what:<60} paper {_fmt(r.paper):>8} hisnet {_fmt(r.hisnet):>8} {r.unit:<6} "
            f"{r.difference:+7.1%} {r.status}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
