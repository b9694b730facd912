"""One mode, four answers: the linear modes, the linear frequency response, the response at two
input amplitudes and the transient fit, side by side for the shipped half and full car.

    python tools/frf_table.py                     # every row (about an hour on 2 cores)
    python tools/frf_table.py --cars halfcar --modes roll --json table.json
    python tools/frf_table.py --rig               # the roll rig against sine-driven integrations

For each car and mode (roll: ``roll_moment`` to ``body.roll``; bounce: ``bounce_force`` to
``body.bounce``) it reports

* ``modes``: the linear mode of that label at static equilibrium (``hisnet modes``);
* the linear frequency response (400 frequencies, 0.1 to 30 Hz): its peak, half-power damping
  ratio and dominant pole, and its zero-frequency gain against ``hisnet stiffness``;
* the response at each of two input amplitudes (``frequency_response(..., amplitude, method)``,
  on a grid around the resonance; ``--large-method`` for the larger one, ``auto`` by default): its
  peak and which method answered at how many frequencies;
* ``analyze``: the damped-sinusoid (or overdamped) fit of the paper scenario's transient, with the
  default window (from the first peak after the inputs end).

Peaks are the local maxima of ``|H|`` refined by a parabola (:func:`hisnet.analysis.frequency.find_peaks`);
a response that falls monotonically over the grid has none (an overdamped one), which the table
says. The figures are the code's own at the time of the run: nothing is stored.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import hisnet  # noqa: E402
from hisnet.analysis import (  # noqa: E402
    AnalysisError,
    FirstOrderDecay,
    auto_window,
    fit_transient,
    linear_modes,
    static_stiffness,
)
from hisnet.analysis import frequency as fq  # noqa: E402

#: per mode: the input, the output, the paper scenario per car, the two amplitudes (SI) and the grid
MODES = {
    "roll": {
        "input": "roll_moment",
        "output": "body.roll",
        "scenario": {"halfcar": "roll_50kNm", "fullcar": "roll_100kNm"},
        "amplitudes": (1e3, 20e3),
        "unit": "N*m",
        "grid": (1.0, 5.0, 13),
    },
    "bounce": {
        "input": "bounce_force",
        "output": "body.bounce",
        "scenario": {"halfcar": "bounce_50kN", "fullcar": "bounce_100kN"},
        "amplitudes": (1e3, 5e3),
        "unit": "N",
        "grid": (0.4, 2.4, 11),
    },
}


def _peak(fr, out) -> dict:
    pk = fr.peaks[out]
    row = {"peak": None}
    if pk:
        p = max(pk, key=lambda q: q.magnitude)
        row["peak"] = {"frequency_hz": p.frequency_hz, "magnitude": p.magnitude, "zeta": p.half_power_damping_ratio}
        if p.pole_frequency_hz is not None:
            row["pole"] = {"frequency_hz": p.pole_frequency_hz, "zeta": p.pole_damping_ratio}
    mag = fr.magnitude(out)
    row["magnitude_range"] = [float(np.nanmin(mag)), float(np.nanmax(mag))]
    if fr.method is not None:
        row["methods"] = {m or "none": fr.method.count(m) for m in set(fr.method)}
    return row


def table_rows(car: str, mode: str, large_method: str = "auto", grid=None) -> dict:
    spec = MODES[mode]
    circuit = hisnet.load(ROOT / "circuits" / f"{car}.yaml")
    system = hisnet.assemble(circuit)
    out = spec["output"]
    row: dict = {"car": car, "mode": mode}
    modes = [m for m in linear_modes(system) if m.label == mode]
    row["modes"] = [{"frequency_hz": m.frequency_hz, "zeta": m.damping_ratio} for m in modes]
    lin = fq.linearise(system)
    H0 = fq.linear_response(lin, [fq.inputs(system)[spec["input"]]], [0.0])[0, lin.outputs.index(out), 0]
    k = static_stiffness(system, mode).value
    row["zero_frequency"] = {"inverse_gain": float(1.0 / H0.real), "stiffness": k}
    t0 = time.perf_counter()
    row["linear"] = _peak(fq.frequency_response(system, spec["input"], [out], lin=lin), out)
    row["linear"]["seconds"] = time.perf_counter() - t0
    a, b, n = grid or spec["grid"]
    for k_amp, amp in enumerate(spec["amplitudes"]):
        method = large_method if k_amp == 1 else "auto"
        t0 = time.perf_counter()
        fr = fq.frequency_response(system, spec["input"], [out], fq.frequency_grid(a, b, n), amp, method=method)
        entry = _peak(fr, out)
        entry.update(amplitude=amp, method_asked=method, seconds=time.perf_counter() - t0)
        row[f"amplitude_{k_amp + 1}"] = entry
    scenario = circuit.scenario(spec["scenario"][car])
    result = hisnet.simulate(system, scenario)
    try:
        window = auto_window(result, mode, False, max(scenario.breakpoints(), default=0.0))
        fit = fit_transient(result, mode, window).fit
        row["analyze"] = {
            "scenario": scenario.name,
            "frequency_hz": fit.natural_frequency_hz,
            "zeta": fit.damping_ratio,
            "overdamped": fit.overdamped,
        }
    except FirstOrderDecay as exc:
        row["analyze"] = {"scenario": scenario.name, "time_constant": exc.time_constant, "overdamped": True}
    except AnalysisError as exc:
        row["analyze"] = {"scenario": scenario.name, "refused": str(exc)}
    return row


def _fmt_peak(entry) -> str:
    pk = entry.get("peak")
    if pk is None:
        lo, hi = entry["magnitude_range"]
        return f"no peak on the grid (|H| {hi:.3g} to {lo:.3g})"
    z = "" if pk["zeta"] is None else f", zeta {pk['zeta']:.3f}"
    return f"{pk['frequency_hz']:.3f} Hz, |H| {pk['magnitude']:.3g}{z}"


def markdown(rows: list[dict]) -> str:
    lines = [
        "| car | mode | `modes` | linear FRF peak (dominant pole) | amplitude 1 | amplitude 2 | `analyze` |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        unit = MODES[r["mode"]]["unit"]
        modes = "; ".join(f"{m['frequency_hz']:.3f} Hz, zeta {m['zeta']:.3f}" for m in r["modes"])
        lin = _fmt_peak(r["linear"])
        if "pole" in r["linear"]:
            p = r["linear"]["pole"]
            lin += f" (pole {p['frequency_hz']:.3f} Hz, zeta {p['zeta']:.3f})"
        amps = []
        for key in ("amplitude_1", "amplitude_2"):
            e = r[key]
            how = ", ".join(f"{k} {v}" for k, v in sorted(e.get("methods", {}).items()))
            amps.append(f"{e['amplitude']:g} {unit}: {_fmt_peak(e)} [{how}]")
        an = r["analyze"]
        if "refused" in an:
            ana = f"{an['scenario']}: refused ({an['refused']})"
        elif "time_constant" in an:
            ana = f"{an['scenario']}: one decaying exponential, time constant {an['time_constant']:.3g} s (overdamped)"
        else:
            ana = f"{an['scenario']}: {an['frequency_hz']:.3f} Hz, zeta {an['zeta']:.3f}"
        lines.append(f"| {r['car']} | {r['mode']} | {modes} | {lin} | {amps[0]} | {amps[1]} | {ana} |")
    lines.append("")
    lines.append("| car | mode | 1/H(0) | `hisnet stiffness` | relative difference |")
    lines.append("|---|---|---|---|---|")
    for r in rows:
        z = r["zero_frequency"]
        d = abs(z["inverse_gain"] - z["stiffness"]) / z["stiffness"]
        lines.append(f"| {r['car']} | {r['mode']} | {z['inverse_gain']:.6g} | {z['stiffness']:.6g} | {d:.2e} |")
    return "\n".join(lines)


def rig_check(settle: float, amplitudes=(1e3, 3e3, 5e3, 10e3), frequencies=(1.0, 2.0, 3.4, 5.0)) -> list[dict]:
    """The amplitude-dependent response (``auto``: the harmonic balance, else the integration) of the
    roll rig of ``tests/unit/test_frequency.py`` against the independent sine-driven integration
    (:func:`hisnet.analysis.frequency.sine_response`: its own CVODE, dense Jacobian, rtol 1e-8)
    settled for ``settle`` seconds: magnitude and phase differences per amplitude and frequency."""
    sys.path.insert(0, str(ROOT / "tests" / "unit"))
    from test_frequency import RIG

    system = hisnet.assemble(hisnet.loads(RIG, "roll_rig.yaml"))
    lin = fq.linearise(system)
    rows = []
    for amp in amplitudes:
        for f in frequencies:
            fr = fq.frequency_response(system, "roll_moment", ["body.roll"], [f], amp, 3, lin=lin)
            ref = fq.sine_response(system, "roll_moment", amp, f, ["body.roll"], settle_time=settle)[0]
            h = fr.H[0, 0]
            rows.append(
                {
                    "amplitude": amp,
                    "frequency_hz": f,
                    "method": fr.method[0],
                    "harmonics": int(fr.harmonics[0]),
                    "periods": int(fr.periods[0]),
                    "magnitude_error": float(abs(h) / abs(ref) - 1.0),
                    "phase_error_deg": float(np.degrees(np.angle(h / ref))),
                }
            )
            r = rows[-1]
            print(
                f"  {amp / 1e3:g} kN*m, {f:g} Hz: {r['method']} (harmonics {r['harmonics']}, periods {r['periods']}): "
                f"magnitude {r['magnitude_error']:+.2%}, phase {r['phase_error_deg']:+.2f} deg",
                flush=True,
            )
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cars", nargs="+", default=["halfcar", "fullcar"], choices=["halfcar", "fullcar"])
    ap.add_argument("--modes", nargs="+", default=list(MODES), choices=list(MODES))
    ap.add_argument(
        "--large-method", default="auto", choices=fq.AMPLITUDE_METHODS, help="method at the larger amplitude"
    )
    ap.add_argument("--grid", help="START:STOP:N in Hz for the amplitudes' responses (default: per mode)")
    ap.add_argument("--json", help="also write the rows to this JSON file")
    ap.add_argument("--rig", action="store_true", help="only the rig's check against sine-driven integrations")
    ap.add_argument("--settle", type=float, default=12.0, help="--rig: settling time of the sine-driven reference (s)")
    args = ap.parse_args(argv)
    if args.rig:
        rows = rig_check(args.settle)
        if args.json:
            Path(args.json).write_text(json.dumps(rows, indent=2))
        return 0
    rows = []
    for car in args.cars:
        for mode in args.modes:
            grid = None
            if args.grid:
                a, b, n = args.grid.split(":")
                grid = (float(a), float(b), int(n))
            rows.append(table_rows(car, mode, args.large_method, grid))
            print(json.dumps(rows[-1]), flush=True)
    print(markdown(rows))
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
