"""Handling figures: roll gradient, lateral load transfer and the standard manoeuvres.

Takes an assembled system whose body declares ``cg_height`` (the roll-axis model of
:mod:`hisnet.physics.vehicle`, "Lateral acceleration") and gives, in SI:

* :func:`steady_state` - the static equilibrium under a constant lateral acceleration ``a_y``
  (:func:`hisnet.assembly.operating.static_equilibrium` with the lateral loads; the gravity moment of the
  rolled body is in the right-hand side): roll angle, each tyre's load change and each axle's
  lateral load transfer;
* :func:`static_roll_gradient` - ``d phi / d a_y`` from two such equilibria at ``+-a_y``;
* :func:`closed_form_gradient` - the roll-axis model's ``phi/a_y = m_s h' / (K_phi - m_s g h')``
  (Gillespie 1992, ch. 6; Barton & Fieldhouse 2018, eq. 3.18), with ``K_phi`` the car's roll
  stiffness against a pure moment on the body, wheels on their tyres (:func:`roll_stiffness`), and
  ``h'`` the centre of gravity's height above the roll axis. It leaves out the tyres' deflection under
  the load transferred through the roll centres and the unsprung masses, so it is exact for rigid
  tyres or for roll centres and wheel stations at the ground (``tests/unit/test_handling.py``);
* :func:`ramp_gradient` - the slope of roll against ``a_y`` along a slow linear ramp (a transient),
  beside :func:`static_secant_gradient` over the same range (the gas of the circuits stiffens with
  the level: on the half car 3.73 deg/g at zero, 3.65 between 0.15 and 0.3 g);
* :func:`manoeuvre_figures` - of a run: peak roll angle and rate, each axle's peak lateral load
  transfer and its front share, each tyre's least load (unloading ``1 - F_min/F_static``, and
  whether it would lift off: the bilateral tyre reads a negative load) and the chamber pressures'
  extremes.

A roll gradient is reported in rad per m/s^2 here and in deg/g by the CLI (``hisnet handling``).
Positive ``a_y`` is a left-hand turn: the body rolls to the right, the right tyres are loaded.
"""

from __future__ import annotations

import numpy as np

from hisnet.analysis import AnalysisError, static_equilibrium, static_stiffness
from hisnet.physics.vehicle import G
from hisnet.run.solve import handling_system  # noqa: F401 - hisnet.analysis.handling.handling_system, as before

DEG_PER_G = 180.0 / np.pi * G  # rad per (m/s^2) -> deg per g


def _mech(system):
    mech = system.mech
    if mech.cg_height is None or mech.roll_arm is None:
        raise AnalysisError(
            "the vehicle has no roll axis: give vehicle.body.cg_height and each corner's roll_centre_height "
            "and unsprung_cg_height"
        )
    return mech


def axle_transfer(mech, dF: np.ndarray) -> np.ndarray:
    """Each axle's lateral load transfer (N, to the right tyres) from the tyre load changes ``dF`` (N,
    per corner, last axis): ``-sum_j y_j dF_j / t_i`` over the axle's corners (the axle's moment of
    tyre loads over its track; for a symmetric axle the right tyre's gain)."""
    dF = np.asarray(dF, dtype=float)
    idx = {c: i for i, c in enumerate(mech.corner_names)}
    out = []
    for axle, t in zip(mech.axle_names, mech.tracks):
        j = np.array([idx[c] for c in axle])
        out.append(-(dF[..., j] * mech.y[j]).sum(axis=-1) / t)
    return np.stack(out, axis=-1)


def steady_state(system, a_y: float) -> dict:
    """Static equilibrium under a constant lateral acceleration ``a_y`` (m/s^2): ``roll`` (rad),
    ``tyre_load_change`` (N per corner, from the static load), ``axle_transfer`` (N per axle) and the
    state ``y``."""
    mech = _mech(system)
    system = handling_system(system)
    y, _ = static_equilibrium(system, f_ext=mech.lateral_load * a_y)
    q = y[system.mq]
    dF = -mech.k_t * q[mech.wheel]  # flat road: the tyre's deflection from its static one
    return {"roll": float(q[1]), "tyre_load_change": dF, "axle_transfer": axle_transfer(mech, dF), "y": y}


def static_roll_gradient(system, a_y: float = 0.05 * G) -> float:
    """``d phi / d a_y`` (rad per m/s^2): central difference of :func:`steady_state` at ``+-a_y``."""
    return (steady_state(system, a_y)["roll"] - steady_state(system, -a_y)["roll"]) / (2.0 * a_y)


def static_secant_gradient(system, low: float, high: float) -> float:
    """``(phi(high) - phi(low)) / (high - low)`` (rad per m/s^2) from two steady states: the static
    counterpart of :func:`ramp_gradient` over the same range of ``a_y`` (the circuits' gas makes the
    gradient fall a little with the level)."""
    return (steady_state(system, high)["roll"] - steady_state(system, low)["roll"]) / (high - low)


def roll_stiffness(system, tyres: bool = True) -> float:
    """The roll stiffness of springs, circuits and tyres (``tyres=True``; the suspension alone
    otherwise) against a pure moment on the body, N*m/rad: :func:`hisnet.analysis.static_stiffness`
    outside a handling run, so without the rolled body's weight moment (``K_phi`` of the closed form)."""
    return static_stiffness(system, "roll", tyres=tyres).value + system.mech.roll_gravity


def closed_form_gradient(system, k_phi: float | None = None) -> float:
    """``phi/a_y = m_s h' / (K_phi - m_s g h')`` (rad per m/s^2) with ``K_phi`` (N*m/rad, default
    :func:`roll_stiffness` on the tyres)."""
    mech = _mech(system)
    k = roll_stiffness(system) if k_phi is None else k_phi
    return mech.body_mass * mech.roll_arm / (k - mech.weight_roll_coefficient)


def closed_form_gradient_one_axle(system, k_phi: float | None = None) -> float | None:
    """The closed form with the tyres' share of the roll-centre and unsprung transfer, for a car of
    one axle (rad per m/s^2): ``(m_s h' + K_phi C / K_t) / (K_phi - m_s g h')``, ``C`` the axle's couple
    per unit ``a_y`` and ``K_t = sum k_t y^2`` its tyres' roll stiffness (the couple rolls the axle by
    ``C a_y / K_t``, and the body with it). None for more axles (it would need each axle's share of
    ``K_phi``, which the circuits set)."""
    mech = _mech(system)
    if len(mech.axle_names) != 1:
        return None
    k = roll_stiffness(system) if k_phi is None else k_phi
    couple = float(mech.lateral_load[mech.wheel] @ mech.y)
    k_t = float(mech.k_t @ mech.y**2)
    return (mech.body_mass * mech.roll_arm + k * couple / k_t) / (k - mech.weight_roll_coefficient)


def overturning_moment(mech, a_y: float, roll: float) -> float:
    """The steady tyres' load moment (N*m) for ``a_y`` and body roll ``roll``: ``(m_s h + sum m_u h_u)
    a_y + m_s g h' phi`` (:mod:`hisnet.physics.vehicle`), i.e. ``m a_y h`` plus the rolled body's weight shift."""
    unsprung = float(mech.mass[mech.wheel] @ mech.unsprung_heights)
    return (mech.body_mass * mech.cg_height + unsprung) * a_y + mech.weight_roll_coefficient * roll


def ramp_scenario(level: float, duration: float, hold: float = 1.0, output_interval: float = 0.01):
    """A linear ramp of ``a_y`` from 0 to ``level`` (m/s^2) over ``duration`` (s) from t = 0.5 s, held
    ``hold`` s (a table signal: the integrator restarts at its corners)."""
    from hisnet.input.scenarios import Scenario
    from hisnet.input.signals import Signal

    sig = Signal("table", times=np.array([0.5, 0.5 + duration]), values=np.array([0.0, level]))
    return Scenario("slow_ramp", 0.5 + duration + hold, output_interval, lateral=[sig])


def ramp_gradient(system, level: float = 0.3 * G, duration: float = 10.0, options=None) -> dict:
    """Roll gradient from a slow linear ramp of ``a_y`` to ``level`` (m/s^2) over ``duration`` s: the
    least-squares slope of roll against ``a_y`` over the ramp's second half (rad per m/s^2), and the
    final ratio ``phi/a_y`` after the hold. Returns ``{"slope", "final", "result"}``."""
    from hisnet.run.solve import simulate

    mech = _mech(system)
    scen = ramp_scenario(level, duration)
    scen.lateral_gain = mech.lateral_load
    res = simulate(system, scen, options)
    if not res.success:
        raise AnalysisError(f"the slow ramp did not finish: {res.stats.message}")
    t = np.asarray(res.time)
    a = np.array([scen.lateral_acceleration(float(tk)) for tk in t])
    phi = res["body.roll"]
    sel = (t > 0.5 + 0.5 * duration) & (t < 0.5 + duration)
    slope = float(np.polyfit(a[sel], phi[sel], 1)[0])
    return {"slope": slope, "final": float(phi[-1] / level), "result": res}


def manoeuvre_figures(result, system) -> dict:
    """Figures of one run (SI): ``peak_roll`` (rad, largest ``|phi|``) and its ``t_peak_roll``,
    ``peak_roll_rate`` (rad/s), ``axle_transfer_peak`` (N per axle, largest ``|transfer|``),
    ``front_share`` (the first axle's share of the total transfer at the peak total), per corner
    ``min_tyre_load`` (N), ``static_tyre_load`` (N), ``unloading`` (``1 - min/static``) and
    ``lift_off`` (the load reached zero), ``chamber_pressure`` (min and max per chamber node, Pa)."""
    from hisnet.results import static_tyre_loads

    mech = system.mech
    t = np.asarray(result.time)
    phi = result["body.roll"]
    rate = result["body.roll.dot"]
    i, j = int(np.argmax(np.abs(phi))), int(np.argmax(np.abs(rate)))
    static = static_tyre_loads(mech)
    loads = np.column_stack([result[f"tyre.{c}.load"] for c in mech.corner_names])
    transfer = axle_transfer(mech, loads - static)
    k = int(np.argmax(np.abs(transfer.sum(axis=1))))
    total = transfer[k].sum()
    node_types = result.meta.get("node_types", {})
    chambers = {}
    for name, typ in node_types.items():
        if typ == "chamber" and f"node.{name}.p" in result:
            p = result[f"node.{name}.p"]
            chambers[name] = {"min": float(np.min(p)), "max": float(np.max(p))}
    mins = loads.min(axis=0)
    return {
        "peak_roll": float(phi[i]),
        "t_peak_roll": float(t[i]),
        "peak_roll_rate": float(rate[j]),
        "t_peak_roll_rate": float(t[j]),
        "axle_transfer_peak": [float(transfer[np.argmax(np.abs(transfer[:, a])), a]) for a in range(transfer.shape[1])],
        "front_share": float(transfer[k, 0] / total) if total else float("nan"),
        "corners": {
            c: {
                "min_tyre_load": float(mins[n]),
                "static_tyre_load": float(static[n]),
                "unloading": float(1.0 - mins[n] / static[n]),
                "lift_off": bool(mins[n] <= 0.0),
            }
            for n, c in enumerate(mech.corner_names)
        },
        "chamber_pressure": chambers,
    }


def handling_scenarios(circuit) -> list[str]:
    """Names of the circuit's scenarios with a lateral acceleration."""
    return [n for n, s in circuit.scenarios.items() if getattr(s, "lateral", None)]


def report(system, scenarios: list[str] | None = None, ramp: bool = True, options=None) -> dict:
    """Every handling figure of ``system`` (SI): the static (at zero and between 0.15 and 0.3 g) and
    closed-form roll gradients (and the slow ramp's over 0.15 to 0.3 g, unless ``ramp=False``), the
    steady state at 0.5 g (axle transfer, its front share, the overturning-moment check) and
    :func:`manoeuvre_figures` of each named scenario (default: all the circuit's lateral-acceleration
    scenarios)."""
    from hisnet.run.solve import simulate

    mech = _mech(system)
    k_tyres, k_susp = roll_stiffness(system, True), roll_stiffness(system, False)
    out = {
        "cg_height": mech.cg_height,
        "roll_axis_height": mech.roll_axis_height,
        "roll_arm": mech.roll_arm,
        "roll_stiffness": k_tyres,
        "roll_stiffness_suspension": k_susp,
        "static_gradient": static_roll_gradient(system),
        "closed_form_gradient": closed_form_gradient(system, k_tyres),
        "closed_form_gradient_rigid_tyres": closed_form_gradient(system, k_susp),
        "closed_form_gradient_one_axle": closed_form_gradient_one_axle(system, k_tyres),
    }
    ss = steady_state(system, 0.5 * G)
    tr = ss["axle_transfer"]
    out["steady_05g"] = {
        "roll": ss["roll"],
        "axle_transfer": [float(v) for v in tr],
        "front_share": float(tr[0] / tr.sum()),
        "tyre_moment": float(tr @ mech.tracks),
        "overturning_moment": overturning_moment(mech, 0.5 * G, ss["roll"]),
        "m_ay_h": float(mech.mass[[0, *mech.wheel]].sum() * 0.5 * G * _total_cg_height(mech)),
    }
    out["static_secant_gradient"] = static_secant_gradient(system, 0.15 * G, 0.3 * G)
    if ramp:  # over the same range: the second half of a 10 s ramp to 0.3 g
        out["ramp_gradient"] = ramp_gradient(system, 0.3 * G, 10.0, options=options)["slope"]
    names = handling_scenarios(system.circuit) if scenarios is None else scenarios
    out["manoeuvres"] = {}
    for name in names:
        res = simulate(system, name, options)
        fig = manoeuvre_figures(res, system) if res.success else {}
        fig["success"] = bool(res.success)
        out["manoeuvres"][name] = fig
    return out


def _total_cg_height(mech) -> float:
    """The whole car's centre-of-gravity height (m): sprung and unsprung masses."""
    m_u = mech.mass[mech.wheel]
    return float((mech.body_mass * mech.cg_height + m_u @ mech.unsprung_heights) / (mech.body_mass + m_u.sum()))
