"""Benchmark hisnet's paper transients against plain scipy, and write docs/benchmarks.md.

    python tools/bench.py                      # full run: about 15 minutes (the baseline is slow)
    python tools/bench.py --quick              # smoke run: short end time, no baseline, 1 repeat
    python tools/bench.py --defaults-only      # the default and the tight rows only (about 10 minutes)

For each case (circuit, scenario) it times, as the median of ``--repeats`` runs after a warm-up:

* ``hisnet``: the default settings (CVODE's BDF held to order 2, the sparse LU of
  :mod:`hisnet.run.sparselu`, the compiled right-hand side and its grouped finite-difference
  Jacobian called from C where a segment's inputs are constant (:mod:`hisnet.run.native`), rtol 1e-4);
* the same at a tight tolerance (``--tight-rtol``, 1e-6);
* the same through scikit-sundae's Python callbacks (``callbacks: python``), what the direct calls
  buy;
* the same with CVODE's band LU of the reordered states (``linear_solver: band``), what the sparse
  LU buys;
* one remedy taken away at a time: the numpy right-hand side; scipy's Radau (the previous default)
  with the compiled and with the numpy right-hand side; scipy's BDF with the structural sparsity
  (the design card's integrator, ``--bdf-cases`` only: it takes a minute);
* ``baseline``: the same assembled (numpy) right-hand side given to ``scipy.integrate.solve_ivp``
  with method BDF and nothing else (a dense finite-difference Jacobian), what a hand-written model
  would do. It is run once (it takes minutes), with a time limit.

and reports right-hand-side and Jacobian evaluations, LU factorisations (scipy's methods; CVODE's
count is not exposed by scikit-sundae), steps, wall time, peak Python heap (tracemalloc, a separate
run; SUNDIALS' own C arrays are not traced), the ratio to the baseline, and the accuracy of each
variant's first-peak roll, wheel displacement and chamber pressures against a tight-tolerance
reference of the same physics (CVODE at rtol 1e-8 and 200 steps per period).

These studies write their own sections of docs/benchmarks.md and leave the rest of it as it is (the
full run keeps their sections too):

    python tools/bench.py --scaling            # wall time, rhs calls, steps against size (minutes)
    python tools/bench.py --pipe-models        # each pipe model on the paper's transients (~20 min)
    python tools/bench.py --ride               # the full car on a class C road for 60 s (an hour and more)
    python tools/bench.py --steps-per-cycle    # each case's steps at steps_per_cycle 20 to 80 (minutes)
    python tools/bench.py --step-limits        # which states limit the steps of each case and the ride (minutes)

``--scaling`` runs the half car's roll pulse with 4 to 64 segments per pipe, and the half car, the
full car and the three-axle car (circuits/triaxle.yaml) at their shipped 4 segments, each to
``--scaling-end-time`` (0.5 s: the pulse and the first roll peak), and plots the curves
(docs/images/scaling.png). ``--pipe-models`` runs every pipe of the half and the full car in each
model (lumped as shipped, with steady friction, with ``segments: auto`` at 400 and 100 Hz,
resistive-inertive, resistive) on their roll pulses: first-peak figures, wall time, rhs calls and
steps; then, unless ``--end-time`` is given, every paper figure of ``tools/reproduce_paper.py``
(five runs) with each model.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import platform
import statistics
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import scipy
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import hisnet  # noqa: E402
from hisnet.run.solve import (  # noqa: E402
    SolverOptions,
    band_order,
    half_bandwidths,
    integrate_scenario,
    rhs_backend,
    simulate,
)

CASES = {
    "halfcar roll_50kNm": ("circuits/halfcar.yaml", "roll_50kNm"),
    "fullcar roll_100kNm": ("circuits/fullcar.yaml", "roll_100kNm"),
    "halfcar roll_50kNm air-free": ("circuits/halfcar.yaml", "roll_50kNm"),
    "fullcar roll_100kNm air-free": ("circuits/fullcar.yaml", "roll_100kNm"),
}
#: overrides of a case: the air-free cars (``air_fraction: 0``, the format's default when the key is
#: left out) run the default and the tight tolerance against the reference, without the slow variants
CASE_OVERRIDES = {
    "halfcar roll_50kNm air-free": {"fluid.air_fraction": 0},
    "fullcar roll_100kNm air-free": {"fluid.air_fraction": 0},
}
#: the circuit sizes of --scaling: each circuit's roll pulse
SIZE_CASES = {
    "halfcar": ("circuits/halfcar.yaml", "roll_50kNm"),
    "fullcar": ("circuits/fullcar.yaml", "roll_100kNm"),
    "triaxle": ("circuits/triaxle.yaml", "roll_150kNm"),
}
#: the pipe-model variants of --pipe-models: overrides of every pipe's keys
PIPE_MODELS = {
    "lumped, 4 segments (shipped)": {},
    "lumped, 4 segments, steady friction": {"friction": "steady"},
    "lumped, segments: auto (default 400 Hz)": {"segments": "auto"},
    "lumped, segments: auto, max_frequency 100 Hz": {"segments": "auto", "max_frequency": "100 Hz"},
    "resistive_inertive": {"model": "resistive_inertive"},
    "resistive": {"model": "resistive"},
}
#: the timed cases of --pipe-models: circuit, scenario, and the two top chambers whose peaks are shown
PIPE_MODEL_CASES = {
    "halfcar roll_50kNm": ("circuits/halfcar.yaml", "roll_50kNm", ("right_top", "left_top")),
    "fullcar roll_100kNm": ("circuits/fullcar.yaml", "roll_100kNm", ("front_right_top", "front_left_top")),
}
SCALING_HEADING = "## Scaling: segments per pipe and circuit size (`--scaling`)"
PIPE_MODELS_HEADING = "## Pipe models on the paper's transients (`--pipe-models`)"


def top_pressures(system, Y) -> dict[str, np.ndarray]:
    """Each top chamber's pressure record (Pa; it follows from the mass states), recovered once."""
    P = system.pressures(Y)
    return {node: P[:, k] for k, node in enumerate(system.node_names[: system.n_p]) if node.endswith("_top")}


def figures(system, t, Y, tops=None) -> dict[str, float]:
    """First-peak figures: peak roll, largest wheel displacement, peak top-chamber pressures
    (``tops``: :func:`top_pressures` of ``Y``, when the caller has them)."""
    roll = Y[:, system.index("body.roll")]
    out = {"roll": float(np.max(roll))}
    wheels = [system.index(n) for n in system.layout.names if n.startswith("wheel.") and n.endswith(".z")]
    out["wheel"] = float(np.max(np.abs(Y[:, wheels])))
    for node, p in (top_pressures(system, Y) if tops is None else tops).items():
        out[node] = float(np.max(p))
    return out


def records(system, t, Y, tops) -> dict[str, np.ndarray]:
    """The whole records :func:`record_errors` compares: the roll and each top chamber's pressure
    change from its start (``tops``: :func:`top_pressures`), on the output grid ``t``."""
    out = {"t": np.asarray(t), "roll": Y[:, system.index("body.roll")]}
    out.update({node: p - p[0] for node, p in tops.items()})
    return out


def record_errors(rec: dict, ref: dict) -> dict[str, float] | None:
    """The largest difference over the whole record from the reference's, over the reference's
    largest value: the roll, and the worst top chamber's pressure change (None: other grids)."""
    if rec is None or ref is None or len(rec["t"]) != len(ref["t"]) or not np.allclose(rec["t"], ref["t"]):
        return None

    def err(k):
        return float(np.max(np.abs(rec[k] - ref[k])) / np.max(np.abs(ref[k])))

    return {"roll": err("roll"), "pressure": max(err(k) for k in ref if k not in ("t", "roll"))}


class counting:
    """Count every call of the right-hand side, the finite-difference Jacobian's included (scipy's
    ``nfev`` leaves those out): calls of ``system.rhs`` (numpy) and of the compiled kernel's
    ``rhs`` (scipy's methods on the numba backend). CVODE's compiled calls go straight to the
    kernel: its ``nfev`` with our Jacobian's calls (RunStats.nfev) is that count."""

    def __init__(self, system):
        self.system = system
        self.calls = 0
        self.kernel = getattr(system, "_compiled_rhs", None) or None

    def _wrap(self, obj):
        inner = obj.rhs

        def counted(*args, **kwargs):
            self.calls += 1
            return inner(*args, **kwargs)

        obj.rhs = counted

    def __enter__(self):
        self._wrap(self.system)
        if self.kernel is not None:
            self._wrap(self.kernel)
        return self

    def __exit__(self, *exc):
        del self.system.rhs  # the instance attribute shadowed the method
        if self.kernel is not None:
            del self.kernel.rhs


def run_hisnet(system, scenario, options):
    rhs_backend(system, options.backend)  # compiled (or loaded from numba's cache) before the clock starts
    with counting(system) as count:
        t, Y, st = integrate_scenario(system, scenario, options)
    if not st.success:
        raise RuntimeError(st.message)
    roll = Y[:, system.index("body.roll")]
    tops = top_pressures(system, Y)
    direct = st.method == "CVODE" and st.backend == "numba"
    return {
        "wall": st.wall_s,
        "calls": st.nfev if direct else count.calls,
        "nfev": st.nfev,
        "njev": st.njev,
        "nlu": st.nlu if st.method != "CVODE" else None,
        "steps": st.steps,
        "backend": st.backend,
        "figures": figures(system, t, Y, tops),
        "t_roll": float(t[int(np.argmax(roll))]),
        "records": records(system, t, Y, tops),
    }


def run_baseline(system, scenario, limit: float):
    """solve_ivp(BDF) with only the function: dense finite-difference Jacobian, one call per segment."""
    y = system.initial_state()
    edges = [0.0] + scenario.breakpoints() + [scenario.end_time]
    grid = np.arange(0.0, scenario.end_time + 1e-12, scenario.output_interval)
    atol = system.atol(1e-4)
    stats = {"wall": 0.0, "nfev": 0, "njev": 0, "nlu": 0, "steps": 0}
    Ys = [y[None, :]]
    with counting(system) as count:
        t0 = time.perf_counter()
        timed_out = _baseline_segments(system, scenario, y, edges, grid, atol, limit, t0, stats, Ys)
        stats["wall"] = time.perf_counter() - t0
    stats["calls"] = count.calls
    if timed_out is not None:
        stats["timed_out_at"] = timed_out
        return stats
    Y = np.vstack(Ys)
    stats["figures"] = figures(system, grid[: len(Y)], Y)
    return stats


def _baseline_segments(system, scenario, y, edges, grid, atol, limit, t0, stats, Ys):
    """Integrate segment by segment; returns the segment start where the time limit struck, or None."""
    for ta, tb in zip(edges[:-1], edges[1:]):
        f_ext = scenario.generalised_loads(0.5 * (ta + tb), system.mech.n)
        deadline = t0 + limit

        def fun(t, yy, f_ext=f_ext, deadline=deadline):
            if time.perf_counter() > deadline:
                raise TimeoutError
            return system.rhs(t, yy, f_ext, np.zeros(len(system.source_names)))

        sel = grid[(grid > ta) & (grid <= tb)]
        try:
            sol = solve_ivp(fun, (ta, tb), y, method="BDF", rtol=1e-4, atol=atol, t_eval=sel)
        except TimeoutError:
            return ta
        for k in ("nfev", "njev", "nlu"):
            stats[k] += int(getattr(sol, k))
        y = sol.y[:, -1]
        Ys.append(sol.y.T)
    return None


def peak_heap(system, scenario, options) -> float:
    tracemalloc.start()
    integrate_scenario(system, scenario, options)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 2**20


def startup_seconds(circuit: str) -> dict[str, float]:
    """In a fresh process: import, load and assembly; then the compiled kernel's load from numba's
    cache and its first call (what ``hisnet run`` adds before its first step)."""
    code = (
        "import time, json; t = time.perf_counter(); import hisnet; "
        f"s = hisnet.assemble(hisnet.load({circuit!r})); a = time.perf_counter() - t; "
        "from hisnet.run.solve import rhs_backend; t = time.perf_counter(); k = rhs_backend(s); "
        "k is None or k.rhs(0.0, s.initial_state(), [0.0] * s.mech.n, [0.0] * len(s.source_names)); "
        "print(json.dumps({'assemble': a, 'kernel': time.perf_counter() - t}))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def errors(fig: dict, ref: dict) -> dict[str, float]:
    return {k: fig[k] / ref[k] - 1.0 for k in ref if k in fig}


def bench_case(name, circuit_path, scenario_name, args):
    overrides = CASE_OVERRIDES.get(name)
    circuit = hisnet.load(ROOT / circuit_path, overrides=overrides)
    system = hisnet.assemble(circuit)
    scenario = circuit.scenario(scenario_name)
    if args.end_time:
        scenario.end_time = args.end_time
    print(f"== {name}: {system.n_states} states", flush=True)
    # CVODE held to 200 steps per period: Radau at rtol 1e-8 had not finished the half car's roll in
    # 6 minutes on mass states (it took 9.7 s on pressure states); the CVODE reference agrees with
    # Radau at rtol 1e-6 to 3e-5 in the fitted roll stiffness (tests/unit/test_cvode.py)
    ref_opts = SolverOptions(rtol=args.reference_rtol, atol_scale=args.reference_rtol / 10, steps_per_cycle=200)
    ref_label = "CVODE, 200 steps per period, numba rhs"
    ref = run_hisnet(system, scenario, ref_opts)
    ref["label"] = ref_label
    tag = f"{ref_label}, rtol {args.reference_rtol:g}"
    print(f"   reference ({tag}): {ref['steps']} steps, {ref['wall']:.2f} s", flush=True)
    rows = []
    tight = SolverOptions(rtol=args.tight_rtol, atol_scale=args.tight_rtol)
    variants = [
        ("hisnet: CVODE BDF2, sparse LU, numba rhs (default)", SolverOptions(), args.repeats),
        (f"hisnet default at rtol {args.tight_rtol:g}", tight, args.repeats),
        ("the default through scikit-sundae's Python callbacks", SolverOptions(callbacks="python"), args.repeats),
        ("the default with CVODE's band LU", SolverOptions(linear_solver="band"), args.repeats),
        ("CVODE BDF2, band LU, numpy rhs", SolverOptions(backend="numpy"), args.slow_repeats),
        ("CVODE BDF2, dense LU, numba rhs", SolverOptions(linear_solver="dense"), args.slow_repeats),
        ("scipy Radau, sparse FD Jacobian, numba rhs", SolverOptions(method="Radau"), args.slow_repeats),
        (
            "scipy Radau, sparse FD Jacobian, numpy rhs",
            SolverOptions(method="Radau", backend="numpy"),
            args.slow_repeats,
        ),
        ("scipy BDF, sparse FD Jacobian, numpy rhs", SolverOptions(method="BDF", backend="numpy"), 1),
    ]
    if args.quick:
        variants = variants[:1]
    elif overrides or args.defaults_only:
        variants = variants[:4]
    elif name not in args.bdf_cases.split(","):
        variants = variants[:-1]
    for label, opts, repeats in variants:
        if repeats > 1 or label.startswith("hisnet"):
            run_hisnet(system, scenario, opts)  # warm-up
        runs = [run_hisnet(system, scenario, opts) for _ in range(repeats)]
        best = min(runs, key=lambda r: abs(r["wall"] - statistics.median(x["wall"] for x in runs)))
        row = dict(best)
        row["wall"] = statistics.median(r["wall"] for r in runs)
        row["label"] = label
        row["repeats"] = repeats
        row["heap_mib"] = peak_heap(system, scenario, opts)
        row["errors"] = errors(row["figures"], ref["figures"])
        row["record_errors"] = record_errors(row.pop("records"), ref["records"])
        rows.append(row)
        print(f"   {label}: {row['wall']:.3f} s, {row['steps']} steps, {row['calls']} rhs", flush=True)
    ref.pop("records")  # compared; not for the json
    if not args.quick and not args.no_baseline and not args.defaults_only and not overrides:
        base = run_baseline(system, scenario, args.baseline_limit)
        base["label"] = "baseline: solve_ivp BDF, dense FD Jacobian"
        if "figures" in base:
            base["errors"] = errors(base["figures"], ref["figures"])
        rows.append(base)
        print(f"   baseline: {base['wall']:.1f} s" + (" (timed out)" if "timed_out_at" in base else ""), flush=True)
    return {
        "case": name,
        "states": system.n_states,
        "reference": ref,
        "rows": rows,
        "startup_s": startup_seconds(circuit_path),
    }


def pipe_overrides(circuit_path: str, keys: dict) -> dict:
    """Overrides that set ``keys`` (e.g. ``{"model": "resistive"}``) on every pipe of a circuit."""
    circuit = hisnet.load(ROOT / circuit_path)
    pipes = [n for n, e in circuit.edges.items() if e.type == "pipe"]
    return {f"edges.{n}.{k}": v for n in pipes for k, v in keys.items()}


def timed(circuit_path: str, scenario_name: str, overrides: dict, end_time: float | None, repeats: int) -> dict:
    """One case run ``repeats`` times at the default settings: the counts of a run (they do not change
    between runs), the median wall time, the states and the first-peak figures."""
    circuit = hisnet.load(ROOT / circuit_path, overrides=overrides or None)
    system = hisnet.assemble(circuit)
    scenario = circuit.scenario(scenario_name)
    if end_time:
        scenario.end_time = end_time
    runs = [run_hisnet(system, scenario, SolverOptions()) for _ in range(max(1, repeats))]
    row = dict(runs[0])
    row.pop("records")
    row["walls"] = [r["wall"] for r in runs]
    row["wall"] = statistics.median(row["walls"])
    row["states"] = system.n_states
    row["kinds"] = system.layout.count_by_kind()
    row["end_time"] = scenario.end_time
    return row


def segment_scaling(args, segments=(4, 8, 16, 32, 64), end_time=None, repeats=1):
    """The half car's roll pulse with ``segments`` per pipe (every pipe)."""
    out = []
    for n in segments:
        r = timed("circuits/halfcar.yaml", "roll_50kNm", pipe_overrides("circuits/halfcar.yaml", {"segments": n}),
                  end_time if end_time is not None else args.end_time, repeats)  # fmt: skip
        r.update(segments=n, nfev=r["calls"], roll=r["figures"]["roll"])
        out.append(r)
        print(f"   {n} segments/pipe: {r['states']} states, {r['wall']:.2f} s, {r['steps']} steps", flush=True)
    return out


def half_bandwidth(circuit_path: str) -> int:
    """The larger half-bandwidth of the circuit's Jacobian in CVODE's state order (band_order)."""
    system = hisnet.assemble(hisnet.load(ROOT / circuit_path))
    pattern = system.jac_sparsity().tocsc()
    return max(half_bandwidths(pattern, band_order(pattern)))


def spool_openings(circuit_path: str, scenario_name: str, end_time: float | None) -> int:
    """How often the circuit's valve spools leave their seats during the scenario (an untimed run
    sampled every 0.1 ms): each opening and closing is a fast event the solver must resolve."""
    circuit = hisnet.load(ROOT / circuit_path)
    system = hisnet.assemble(circuit)
    scenario = circuit.scenario(scenario_name)
    if end_time:
        scenario.end_time = end_time
    scenario.output_interval = 1e-4
    _, Y, _ = integrate_scenario(system, scenario, SolverOptions())
    lifts = [i for i, n in enumerate(system.layout.names) if n.endswith(".lift")]
    opened = (Y[:, lifts] > 1e-6).astype(int)
    return int((np.diff(opened, axis=0) == 1).sum())


def size_scaling(cases, end_time: float, repeats: int):
    """Each circuit of ``cases`` (keys of SIZE_CASES) at its shipped pipes, roll pulse to ``end_time``."""
    out = []
    for name in cases:
        path, scenario = SIZE_CASES[name]
        r = timed(path, scenario, {}, end_time, repeats)
        r.update(case=name, scenario=scenario, corners=r["kinds"]["displacement"])
        r["spools"] = r["kinds"].get("lift", 0)
        r["openings"] = spool_openings(path, scenario, end_time)
        r["bandwidth"] = half_bandwidth(path)
        out.append(r)
        print(f"   {name}: {r['states']} states, {r['wall']:.2f} s, {r['steps']} steps", flush=True)
    return out


def _count_cell(n) -> str:
    """A count for a table, ``-`` where the integrator does not report it (CVODE's LU count)."""
    return "-" if n is None else str(n)


def slope(x, y) -> float:
    """Exponent p of y ~ x^p, least squares on the logarithms."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def load_text(before, after) -> str:
    return (
        f"1-minute load average {before[0]:.2f} before and {after[0]:.2f} after "
        f"({os.cpu_count()} cores; other work shared the machine, so wall times are indicative and "
        "the counts, which do not depend on load, are the measure)"
    )


def plot_scaling(seg, size, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.8), dpi=110)
    for rows, label, marker in (
        (seg, "half car, 4-64 segments per pipe", "o"),
        (size, "half, full, three-axle car", "s"),
    ):
        if not rows:
            continue
        n = np.array([r["states"] for r in rows], dtype=float)
        ax1.loglog(n, [r["wall"] for r in rows], marker + "-", label=f"wall time: {label}")
        ax2.loglog(n, [r["calls"] for r in rows], marker + "-", label=f"rhs calls: {label}")
        ax2.loglog(n, [r["steps"] for r in rows], marker + "--", label=f"steps: {label}")
        for r, x in zip(rows, n):
            below = "case" not in r  # segment counts under their points, circuit names above
            tag = f"{r['segments']} segments" if below else r["case"]
            ax1.annotate(tag, (x, r["wall"]), xytext=(4, -10 if below else 5), textcoords="offset points", fontsize=7)
    ref = seg or size
    n0, w0 = ref[0]["states"], ref[0]["wall"]
    xs = np.array([min(r["states"] for r in seg + size), max(r["states"] for r in seg + size)], dtype=float)
    ax1.loglog(xs, w0 * xs / n0, "k:", lw=1, label="proportional to states")
    ticks = [t for t in (100, 200, 500, 1000, 2000, 5000) if xs[0] / 1.5 <= t <= xs[1] * 1.5]
    for ax in (ax1, ax2):
        ax.set_xticks(ticks, [str(t) for t in ticks])
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("states")
    ax1.set_ylabel("wall time (s)")
    ax2.set_ylabel("count")
    ax1.set_title("wall time", fontsize=10)
    ax2.set_title("rhs calls (all) and steps", fontsize=10)
    plain = matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}")
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, frameon=False)
        ax.yaxis.set_major_formatter(plain)
        ax.yaxis.set_minor_formatter(plain if ax is ax1 else matplotlib.ticker.NullFormatter())
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def scaling_section(seg, size, end_time, repeats, plot, out: Path, command: str, load) -> list[str]:
    """The markdown of the --scaling section."""
    rel = os.path.relpath(plot, out.parent)
    lines = [
        SCALING_HEADING,
        "",
        f"Reproduce: `{command}` (hisnet at commit {revision()}). Machine: {machine()}; {load}.",
        "",
        f"Each run is the circuit's roll pulse (the paper's shape: 0.01 s from t = 0.1 s) to t = {end_time:g} s "
        "(`--scaling-end-time`; 0.5 s holds the pulse and the first roll peak), at the default settings "
        f"(CVODE BDF2, sparse LU, numba rhs, rtol 1e-4); wall time is the median of {repeats} run(s). "
        "`wall / (step * state)` is the cost of a step per state, which stays level when the work per step "
        "grows linearly with the size.",
        "",
        f"![wall time, rhs calls and steps against states]({rel})",
        "",
    ]
    if seg:
        lines += [
            "### Segments per pipe (half car, roll_50kNm)",
            "",
            "| segments per pipe | states | wall (s) | steps | rhs calls (all) | Jacobians | LU | "
            "wall / (step * state) (us) | peak roll (rad) | peak right_top (MPa) | peak left_top (MPa) |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in seg:
            f = r["figures"]
            lines.append(
                f"| {r['segments']} | {r['states']} | {r['wall']:.2f} | {r['steps']} | {r['calls']} | {r['njev']} | "
                f"{_count_cell(r['nlu'])} | {1e6 * r['wall'] / (r['steps'] * r['states']):.2f} | {f['roll']:.5f} | "
                f"{f['right_top'] / 1e6:.4f} | {f['left_top'] / 1e6:.4f} |"
            )
        n = [r["states"] for r in seg]
        lines += [
            "",
            f"Fitted exponents against states (y ~ states^p, {len(seg)} points): wall time p = "
            f"{slope(n, [r['wall'] for r in seg]):.2f}, rhs calls p = {slope(n, [r['calls'] for r in seg]):.2f}, "
            f"steps p = {slope(n, [r['steps'] for r in seg]):.2f}, wall per step p = "
            f"{slope(n, [r['wall'] / r['steps'] for r in seg]):.2f} (an exponent below 1: the work of a step grows "
            "less than linearly with the states).",
            "",
        ]
    if size:
        lines += [
            "### Circuit size (shipped circuits, 4 segments per pipe)",
            "",
            "| circuit | scenario | DOF | states | spools | spool openings | wall (s) | steps | rhs calls (all) | "
            "Jacobians | LU | wall / (step * state) (us) |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in size:
            lines.append(
                f"| {r['case']} | {r['scenario']} | {r['corners']} | {r['states']} | {r['spools']} | {r['openings']} | "
                f"{r['wall']:.2f} | {r['steps']} | {r['calls']} | {r['njev']} | {_count_cell(r['nlu'])} | "
                f"{1e6 * r['wall'] / (r['steps'] * r['states']):.2f} |"
            )
        if len(size) > 1:
            n = [r["states"] for r in size]
            lines += [
                "",
                f"Fitted exponents against states: wall time p = {slope(n, [r['wall'] for r in size]):.2f}, "
                f"steps p = {slope(n, [r['steps'] for r in size]):.2f}, wall per step p = "
                f"{slope(n, [r['wall'] / r['steps'] for r in size]):.2f}. The steps follow the spools' openings "
                "(counted from an untimed run sampled every 0.1 ms), not the number of states: each opening and "
                "closing of a damper spool is a fast event the solver resolves. The cost of a step per state, "
                + ", ".join(f"{1e6 * r['wall'] / (r['steps'] * r['states']):.2f}" for r in size)
                + " us (the Jacobian's half-bandwidths in CVODE's band order: "
                + ", ".join(str(r.get("bandwidth", "?")) for r in size)
                + ").",
            ]
        lines.append("")
    return lines


PAPER_FIGURE_KEYS = (("roll", "peak roll (rad)"), ("t_roll", "its time (s)"), ("wheel", "peak wheel |z| (m)"))


def pipe_model_section(timings, paper, out_cmd: str, load) -> list[str]:
    """The markdown of the --pipe-models section."""
    lines = [
        PIPE_MODELS_HEADING,
        "",
        f"Reproduce: `{out_cmd}` (hisnet at commit {revision()}). Machine: {machine()}; {load}.",
        "",
        "Every pipe of the circuit in one model (`--set edges.<pipe>.model=...` on each; the shipped files keep "
        "`lumped` with 4 segments and unsteady friction; the steady-friction row is the paper's eq. (10) and shows "
        "what unsteady friction changes). `segments: auto` at the default `max_frequency` of 400 Hz gives the half "
        "car's 1.5 m lines 7 segments and its 0.5 m lines 3 (the full car's 3 m lines 13); at 100 Hz, 2 and 1. "
        "Differences are relative to the shipped lumped line; wall time is the median of the timed runs.",
        "",
    ]

    def d(v, ref):
        return "" if v == ref or ref == 0 else f" ({(v / ref - 1) * 100:+.2f} %)"

    for case, rows in timings.items():
        base = rows[0][1]
        right, left = PIPE_MODEL_CASES[case][2]
        lines += [
            f"### {case} (to t = {base['end_time']:g} s)",
            "",
            f"| pipe model | states | peak roll (rad) | its time (s) | peak wheel abs(z) (mm) | peak {right} (MPa) | "
            f"peak {left} (MPa) | wall (s) | steps | rhs calls (all) |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for label, r in rows:
            f, fb = r["figures"], base["figures"]
            lines.append(
                f"| {label} | {r['states']} | {f['roll']:.5f}{d(f['roll'], fb['roll'])} | "
                f"{r['t_roll']:.3f} | {f['wheel'] * 1e3:.2f}{d(f['wheel'], fb['wheel'])} | "
                f"{f[right] / 1e6:.3f}{d(f[right], fb[right])} | "
                f"{f[left] / 1e6:.3f}{d(f[left], fb[left])} | {r['wall']:.2f} | "
                f"{r['steps']}{d(r['steps'], base['steps'])} | {r['calls']}{d(r['calls'], base['calls'])} |"
            )
        lines.append("")
    if paper:
        labels = list(paper)
        lines += [
            "### Every paper figure (tools/reproduce_paper.py), each pipe model",
            "",
            "| figure | unit | paper | " + " | ".join(labels) + " |",
            "|---|---|---|" + "---|" * len(labels),
        ]
        ref = {r.key: r for r in paper[labels[0]]}
        for key, r0 in ref.items():
            cells = []
            for lab in labels:
                r = next((x for x in paper[lab] if x.key == key), None)
                if r is None:
                    cells.append("-")
                    continue
                diff = "" if lab == labels[0] else f" ({(r.hisnet / r0.hisnet - 1) * 100:+.1f} %)"
                cells.append(f"{r.hisnet:.4g}{diff}")
            lines.append(f"| {r0.what} | {r0.unit} | {r0.paper:.4g} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def pipe_model_timings(args) -> dict[str, list[tuple[str, dict]]]:
    """Each case of ``--pipe-model-cases`` with every pipe in each model of PIPE_MODELS."""
    out = {}
    for case in [c for c in args.pipe_model_cases.split(",") if c]:
        path, scenario, _ = PIPE_MODEL_CASES[case]
        print(f"== pipe models: {case}", flush=True)
        rows = out[case] = []
        for label, keys in PIPE_MODELS.items():
            r = timed(path, scenario, pipe_overrides(path, keys), args.end_time, args.pipe_model_repeats)
            rows.append((label, r))
            print(f"   {label}: {r['states']} states, {r['wall']:.2f} s, {r['steps']} steps", flush=True)
    return out


def paper_figures_by_model() -> dict:
    """Every figure tools/reproduce_paper.py measures, on its five runs, for each pipe model."""
    sys.path.insert(0, str(ROOT / "tools"))
    import reproduce_paper as rp

    out = {}
    for label, keys in PIPE_MODELS.items():
        res = {}
        for name, (path, _) in rp.CASES.items():
            t0 = time.perf_counter()
            res[name] = rp.run_case(name, overrides=pipe_overrides(path, keys) or None)
            print(f"   {label}: {name} {time.perf_counter() - t0:.0f} s", flush=True)
        out[label] = rp.kinematic_rows(res)
    return out


def split_sections(text: str) -> tuple[str, dict[str, str]]:
    """The text before the first ``## `` heading, and each ``## `` section's text by its heading line."""
    head, sections, current = [], {}, None
    for line in text.splitlines(keepends=True):
        if line.startswith("## "):
            current = line.rstrip("\n")
            sections[current] = line
        elif current is None:
            head.append(line)
        else:
            sections[current] += line
    return "".join(head), sections


def put_section(path: Path, heading: str, lines: list[str]) -> None:
    """Write the section ``heading`` of ``path`` (replacing it if present), keeping everything else."""
    text = path.read_text() if path.exists() else "# Benchmarks\n\n"
    head, sections = split_sections(text)
    body = "\n".join(lines).rstrip("\n") + "\n\n"
    if heading in sections:
        sections[heading] = body
    else:
        if sections:
            last = list(sections)[-1]
            sections[last] = sections[last].rstrip("\n") + "\n\n"
        elif not head.endswith("\n\n"):
            head = head.rstrip("\n") + "\n\n"
        sections[heading] = body
    path.write_text((head + "".join(sections.values())).rstrip("\n") + "\n")


#: environment variables that limit the BLAS/OpenMP threads numpy and scipy start. On a shared
#: machine they matter: the half car with 64 segments per pipe took 11 s with one thread and
#: 50-70 s with the default threads while another process held a core (oversubscription)
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def revision() -> str:
    """The commit the benchmark ran at (with ``+`` when the tree had changes), or ``unknown``."""
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                               text=True, cwd=ROOT)  # fmt: skip
    except OSError:
        return "unknown"
    return rev.stdout.strip() + ("+" if dirty.stdout.strip() else "") if rev.returncode == 0 else "unknown"


def machine() -> str:
    cpu = "unknown cpu"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (
        f"{platform.system()} {platform.machine()}, {os.cpu_count()} cores ({cpu}); Python "
        f"{platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}"
    )


def write_markdown(results, scaling, path: Path, command: str, reference_rtol: float):
    lines = [
        "# Benchmarks",
        "",
        f"Machine: {machine()}.",
        "",
        f"Reproduce: `{command}`",
        "",
        "Wall time is the median of the timed runs after a warm-up (column runs; the baseline: one run, "
        "no warm-up). Errors are "
        f"relative to a tight-tolerance run (rtol {reference_rtol:g}) of the same physics: first-peak roll, "
        "largest wheel displacement, peak pressure of each top chamber. `rhs calls (all)` counts every "
        "evaluation of the right-hand side, finite-difference Jacobian columns included; scipy's `nfev` "
        "leaves those out (CVODE's `solver nfev` here includes them: hisnet adds its own Jacobian's calls). "
        "solve_ivp does not report the baseline's steps; scikit-sundae does not report CVODE's LU "
        "factorisations (`-`). Peak heap is Python's (tracemalloc): SUNDIALS' C arrays are not in it.",
        "",
    ]
    for res in results:
        lines += [
            f"## {res['case']} ({res['states']} states)",
            "",
            f"Start-up in a fresh process: import, load and assembly {res['startup_s']['assemble']:.2f} s; the "
            f"compiled kernel loaded from numba's cache and called once {res['startup_s']['kernel']:.2f} s. Tight "
            f"reference ({res['reference'].get('label', 'Radau, numba rhs')}): "
            f"{res['reference']['steps']} steps, {res['reference']['wall']:.1f} s.",
            "",
            "| variant | runs | wall (s) | vs baseline | steps | rhs calls (all) | solver nfev | Jacobians | LU | "
            "heap (MiB) | max error: roll / wheel / pressures | whole record: roll / pressures |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        base = next((r for r in res["rows"] if r["label"].startswith("baseline")), None)
        for r in res["rows"]:
            if base is None:
                ratio = "-"
            elif "timed_out_at" in base:
                ratio = f"> {base['wall'] / r['wall']:.0f}x"
            else:
                ratio = f"{base['wall'] / r['wall']:.1f}x"
            if r is base:
                ratio = (
                    "1"
                    if "timed_out_at" not in base
                    else f"> {r['wall']:.0f} s (stopped at t = {base['timed_out_at']:.2f} s)"
                )
            err = r.get("errors")
            if err:
                pres = max(abs(v) for k, v in err.items() if k not in ("roll", "wheel"))
                e = f"{abs(err['roll']) * 100:.3f} % / {abs(err['wheel']) * 100:.3f} % / {pres * 100:.3f} %"
            else:
                e = "-"
            rec = r.get("record_errors")
            whole = f"{rec['roll']:.1e} / {rec['pressure']:.1e}" if rec else "-"
            heap = f"{r['heap_mib']:.1f}" if "heap_mib" in r else "-"
            lines.append(
                f"| {r['label']} | {r.get('repeats', 1)} | {r['wall']:.3f} | {ratio} | "
                f"{r.get('steps', '-') or '-'} | {r.get('calls', '-')} | {r['nfev']} | {r['njev']} | "
                f"{'-' if r['nlu'] is None else r['nlu']} | "
                f"{heap} | {e} | {whole} |"
            )
        lines.append("")
    if scaling:
        lines += [
            "## Scaling with segments per pipe (half car, roll_50kNm)",
            "",
            "| segments per pipe | states | wall (s) | steps | rhs calls (all) | peak roll (rad) |",
            "|---|---|---|---|---|---|",
        ]
        for s in scaling:
            lines.append(
                f"| {s['segments']} | {s['states']} | {s['wall']:.2f} | {s['steps']} | {s['nfev']} | {s['roll']:.5f} |"
            )
        lines.append("")
    kept = split_sections(path.read_text())[1] if path.exists() else {}
    for heading in (
        SCALING_HEADING,
        PIPE_MODELS_HEADING,
        RIDE_HEADING,
        SPC_HEADING,
        STARTUP_HEADING,
    ):  # run on their own: kept
        if heading in kept:
            lines += [kept[heading].rstrip("\n"), ""]
    path.write_text("\n".join(lines))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5, help="timed runs of the default variant")
    ap.add_argument("--slow-repeats", type=int, default=3, help="timed runs of the other hisnet variants")
    ap.add_argument("--tight-rtol", type=float, default=1e-6, help="tolerance of the tight-tolerance variant")
    ap.add_argument("--quick", action="store_true", help="smoke run: 1 repeat, no baseline, no scaling")
    ap.add_argument("--end-time", type=float, help="override the scenarios' end time")
    ap.add_argument("--cases", default=",".join(CASES), help="comma-separated case names")
    ap.add_argument("--bdf-cases", default="halfcar roll_50kNm", help="cases that also time the BDF variant")
    ap.add_argument("--no-baseline", action="store_true")
    ap.add_argument(
        "--defaults-only",
        action="store_true",
        help="only the default and the tight tolerance against the reference (minutes, not an hour: without "
        "numba the pressure recovery makes every numpy variant and the baseline slow)",
    )
    ap.add_argument("--baseline-limit", type=float, default=1200.0, help="seconds before the baseline is stopped")
    ap.add_argument("--no-scaling", action="store_true")
    ap.add_argument("--scaling", action="store_true", help="only the scaling study (its own section)")
    ap.add_argument("--scaling-end-time", type=float, default=0.5, help="end time of the scaling runs (s)")
    ap.add_argument("--scaling-segments", default="4,8,16,32,64", help="segments per pipe of the scaling runs")
    ap.add_argument("--scaling-cases", default=",".join(SIZE_CASES), help="circuits of the size scaling")
    ap.add_argument("--scaling-repeats", type=int, default=3, help="timed runs per scaling point")
    ap.add_argument("--plot", default=str(ROOT / "docs" / "images" / "scaling.png"), help="the scaling plot")
    ap.add_argument("--pipe-models", action="store_true", help="only the pipe-model study (its own section)")
    ap.add_argument("--pipe-model-repeats", type=int, default=3, help="timed runs per pipe model and case")
    ap.add_argument("--pipe-model-cases", default=",".join(PIPE_MODEL_CASES), help="cases timed per pipe model")
    ap.add_argument("--startup", action="store_true", help="only the command line's start-up times (own section)")
    ap.add_argument("--startup-repeats", type=int, default=7, help="timed runs per start-up command")
    ap.add_argument("--ride", action="store_true", help="only the ride benchmark (its own section)")
    ap.add_argument("--ride-end-time", type=float, default=60.0, help="simulated seconds of the ride benchmark")
    ap.add_argument("--ride-tight-rtol", type=float, default=1e-6, help="tolerance of the ride benchmark's reference")
    ap.add_argument(
        "--steps-per-cycle", action="store_true", help="only the steps against steps_per_cycle (own section)"
    )
    ap.add_argument("--steps-per-cycle-values", default="20,30,40,50,60,70,80", help="the settings it runs")
    ap.add_argument("--step-limits", action="store_true", help="only which states limit the steps (own section)")
    ap.add_argument("--step-limits-ride-end-time", type=float, default=5.0, help="simulated seconds of its ride run")
    ap.add_argument("--reference-rtol", type=float, default=1e-8, help="tolerance of the accuracy reference")
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks.md"))
    ap.add_argument("--json", help="also write the raw numbers here")
    args = ap.parse_args(argv)
    if args.quick:
        args.repeats = 1
        args.reference_rtol = max(args.reference_rtol, 1e-6)
    command = "python tools/bench.py " + " ".join(argv if argv is not None else sys.argv[1:])
    pinned = [f"{k}={os.environ[k]}" for k in THREAD_VARIABLES if k in os.environ]
    command = " ".join(pinned + [command])  # a thread limit is part of how the numbers were taken
    if args.startup:
        return startup_study(args, command.strip())
    if args.ride:
        return ride_study(args, command.strip())
    if args.steps_per_cycle:
        return steps_per_cycle_study(args, command.strip())
    if args.step_limits:
        return step_limits_study(args, command.strip())
    if args.scaling or args.pipe_models:
        return studies(args, command.strip())
    results = []
    for name in args.cases.split(","):
        circuit, scenario = CASES[name]
        if not (ROOT / circuit).exists():
            print(f"skipping {name}: {circuit} does not exist")
            continue
        results.append(bench_case(name, circuit, scenario, args))
    scaling = [] if (args.quick or args.no_scaling) else segment_scaling(args)
    write_markdown(results, scaling, Path(args.out), command.strip(), args.reference_rtol)
    if args.json:
        Path(args.json).write_text(json.dumps({"results": results, "scaling": scaling}, indent=2, default=str))
    print(f"wrote {args.out}")
    return 0


RIDE_HEADING = "## Ride on a rough road"
#: the ride benchmark of issue 18: the full car on a class C road at 20 m/s
RIDE_CASE = ("circuits/fullcar.yaml", "road_class_c_20ms")


def _timed_simulate(system, scenario, options, what: str) -> tuple[dict, object]:
    """One ``hisnet.simulate`` timed (wall, steps, rhs calls) and its Result; a failed run stops the study."""
    rhs_backend(system, options.backend)  # compiled (or loaded from numba's cache) before the clock starts
    t0 = time.perf_counter()
    result = simulate(system, scenario, options)
    wall = time.perf_counter() - t0
    st = result.solver
    if st["status"] != "success":
        raise RuntimeError(f"{what} failed: {st['message']}")
    return {"wall": wall, "steps": int(st["steps"]), "nfev": int(st["nfev"]), "rtol": options.rtol}, result


def _ride_numbers(figs: dict) -> dict[str, float]:
    """The figures the ride study compares: weighted RMS per comfort channel, dynamic tyre load
    over static per corner, suspension travel RMS per corner."""
    out = {f"{ch} weighted rms": f["weighted_rms"] for ch, f in figs["comfort"].items()}
    out.update({f"tyre {c} dynamic/static": f["dynamic_over_static"] for c, f in figs["tyres"].items()})
    out.update({f"travel {c} rms": f["rms"] for c, f in figs["suspension"].items()})
    return out


#: the ride benchmark's lighter models, each run beside the shipped one: label -> (every damper-valve
#: spool quasi-static, every pipe's model or None to keep it, solver settings changed from the
#: circuit's): the lighter lines' steps follow the absolute tolerance more than the relative one, so
#: the last is run at a looser atol_scale
RIDE_MODELS = {
    "quasi-static spools": (True, None, {}),
    "quasi-static spools, resistive_inertive pipes": (True, "resistive_inertive", {}),
    "the same at atol_scale 1e-3": (True, "resistive_inertive", {"atol_scale": 1e-3}),
}


def ride_model_overrides(circuit_path: str, quasi_static: bool, pipe_model: str | None) -> dict:
    """Overrides that make every damper-valve spool of a circuit quasi-static and give every pipe
    ``pipe_model`` (:data:`RIDE_MODELS`)."""
    circuit = hisnet.load(ROOT / circuit_path)
    out = pipe_overrides(circuit_path, {"model": pipe_model}) if pipe_model else {}
    if quasi_static:
        for n, e in circuit.edges.items():
            if e.type == "damper_valve":
                out.update({f"edges.{n}.{d}.model": "quasi_static" for d in ("forward", "reverse") if e.values.get(d)})
    return out


def ride_study(args, command: str) -> int:
    """--ride: the full car on the class C road at 20 m/s for ``--ride-end-time`` (60 s): wall time
    and steps at the circuit's solver settings, and the ride figures' (:func:`hisnet.analysis.ride.ride_figures`)
    and the accelerations' agreement with a run at ``--ride-tight-rtol``; the same for the lighter
    models of :data:`RIDE_MODELS` against that run; its own section of ``--out``."""
    from hisnet.analysis.ride import ride_figures

    out = Path(args.out)
    before = os.getloadavg()
    circuit_path, name = RIDE_CASE
    runs = {}
    plans = [("default", {}, {}), ("tight", {}, {"rtol": args.ride_tight_rtol})]
    plans += [
        (label, ride_model_overrides(circuit_path, qs, pipes), solver)
        for label, (qs, pipes, solver) in RIDE_MODELS.items()
    ]
    for label, overrides, solver in plans:
        circuit = hisnet.load(ROOT / circuit_path, overrides=overrides)
        system = hisnet.assemble(circuit)
        scenario = circuit.scenario(name)
        scenario.end_time = args.ride_end_time
        opts = SolverOptions.from_circuit(circuit, **solver)
        print(
            f"== ride: {label} (rtol {opts.rtol:g}, {system.n_states} states) to t = {scenario.end_time:g} s",
            flush=True,
        )
        stats, result = _timed_simulate(system, scenario, opts, f"the ride run ({label})")
        stats.update(figures=_ride_numbers(ride_figures(result)), states=system.n_states, atol_scale=opts.atol_scale)
        runs[label] = (stats, result)
        print(f"   {stats['wall']:.1f} s wall, {stats['steps']} steps", flush=True)
    tt, rt = runs["tight"]
    compared = [k for k in runs if k != "tight"]
    rows = []
    for key, ref in tt["figures"].items():
        cells = [
            f"{runs[k][0]['figures'][key]:.5g} ({abs(runs[k][0]['figures'][key] - ref) / abs(ref):.1e})"
            for k in compared
        ]
        rows.append(f"| {key} | {ref:.5g} | " + " | ".join(cells) + " |")
    record = []
    for k in compared:
        rd = runs[k][1]
        errs = []
        for ch in ("body.bounce.ddot", "body.roll.ddot", "body.pitch.ddot"):
            a, b = np.asarray(rd[ch]), np.asarray(rt[ch])
            errs.append(f"{ch} {float(np.max(np.abs(a - b)) / np.max(np.abs(b))):.2e}")
        record.append(f"- {k}: {', '.join(errs)}")
    load = load_text(before, os.getloadavg())
    sim = args.ride_end_time
    lines = [
        RIDE_HEADING,
        "",
        f"Reproduce: `{command}`. `{name}` of `{circuit_path}` (issue 18's benchmark) for {sim:g} s; the "
        f"circuit as shipped at its solver settings (`default`) and at rtol {args.ride_tight_rtol:g} (`tight`), and "
        "lighter models: `model: quasi_static` on every damper-valve spool, and with it every pipe `model: "
        "resistive_inertive`, at the circuit's settings and at atol_scale 1e-3; the whole `hisnet.simulate` "
        "timed, one run each; "
        f"{load}.",
        "",
        "| run | states | rtol | atol_scale | wall (s) | steps | steps per simulated second "
        "| wall per simulated second (s) |",
        "|---|---|---|---|---|---|---|---|",
        *[
            f"| {lab} | {s['states']} | {s['rtol']:g} | {s['atol_scale']:g} | {s['wall']:.1f} | {s['steps']} "
            f"| {s['steps'] / sim:.0f} | {s['wall'] / sim:.2f} |"
            for lab, (s, _) in runs.items()
        ],
        "",
        "The whole record, largest difference over the tight run's largest value:",
        "",
        *record,
        "",
        "| figure (from 1 s on) | tight | " + " | ".join(f"{k} (relative difference)" for k in compared) + " |",
        "|---|---|" + "---|" * len(compared),
        *rows,
        "",
    ]
    put_section(out, RIDE_HEADING, lines)
    if args.json:
        Path(args.json).write_text(json.dumps({k: v[0] for k, v in runs.items()}, indent=2, default=str))
    print(f"wrote {out}")
    return 0


SPC_HEADING = "## Steps against `steps_per_cycle` (`--steps-per-cycle`)"


def steps_per_cycle_study(args, command: str) -> int:
    """--steps-per-cycle: each case's steps and wall time at each ``steps_per_cycle`` of
    ``--steps-per-cycle-values``, the rest of the circuit's solver settings kept: whether the step
    count follows the bound smoothly (issue 21) or jumps with it, as chattering spools made it do."""
    out = Path(args.out)
    before = os.getloadavg()
    values = [float(v) for v in args.steps_per_cycle_values.split(",") if v]
    names = [n for n in args.cases.split(",") if n]
    table = {}
    for name in names:
        circuit_path, scenario = CASES[name]
        circuit = hisnet.load(ROOT / circuit_path, overrides=CASE_OVERRIDES.get(name))
        system = hisnet.assemble(circuit)
        for spc in values:
            opts = SolverOptions.from_circuit(circuit, steps_per_cycle=spc)
            st, _ = _timed_simulate(system, scenario, opts, f"{name} at steps_per_cycle {spc:g}")
            table[name, spc] = (st["steps"], st["wall"])
            print(f"   {name} steps_per_cycle {spc:g}: {st['steps']} steps, {st['wall']:.2f} s", flush=True)
    load = load_text(before, os.getloadavg())
    head = "| case | " + " | ".join(f"{v:g}" for v in values) + " | largest / smallest |"
    lines = [
        SPC_HEADING,
        "",
        f"Reproduce: `{command}`. Steps of each case's scenario (below them the wall time in seconds "
        "of the whole `hisnet.simulate`: ordering, integration, checks and channels) at each "
        f"`steps_per_cycle`, the circuit's other solver settings kept; one run each; {load}.",
        "",
        head,
        "|---" * (len(values) + 2) + "|",
    ]
    for name in names:
        steps = [table[name, v][0] for v in values]
        lines.append(f"| {name} | " + " | ".join(f"{s}" for s in steps) + f" | {max(steps) / min(steps):.3f} |")
        lines.append("| (wall, s) | " + " | ".join(f"{table[name, v][1]:.2f}" for v in values) + " | |")
    lines.append("")
    put_section(out, SPC_HEADING, lines)
    if args.json:
        Path(args.json).write_text(json.dumps({f"{n} {v:g}": s for (n, v), s in table.items()}, indent=2))
    print(f"wrote {out}")
    return 0


STARTUP_HEADING = "## Command-line start-up"
#: the commands timed by --startup: (label, arguments of ``hisnet``)
STARTUP_COMMANDS = (
    ("hisnet --help", ["--help"]),
    ("hisnet --version", ["--version"]),
    ("hisnet check circuits/halfcar.yaml", ["check", "circuits/halfcar.yaml"]),
    (
        "hisnet run circuits/halfcar.yaml -s roll_50kNm --end-time 0.01 --quiet (warm cache)",
        ["run", "circuits/halfcar.yaml", "-s", "roll_50kNm", "--end-time", "0.01", "--quiet"],
    ),
)


def startup_study(args, command: str) -> int:
    """--startup: wall time of whole ``hisnet`` commands in fresh processes (the installed entry
    point's ``hisnet.faces.cli:main``), median of ``--startup-repeats`` after one warm-up run (which also
    fills numba's cache)."""
    out = Path(args.out)
    before = os.getloadavg()
    code = "import sys; from hisnet.faces.cli import main; sys.exit(main(sys.argv[1:]))"
    rows = []
    for label, argv in STARTUP_COMMANDS:
        times = []
        for k in range(args.startup_repeats + 1):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", code, *argv], cwd=ROOT, capture_output=True, check=True)
            if k:  # the first run warms the file cache (and numba's)
                times.append(time.perf_counter() - t0)
        rows.append((label, float(np.median(times)), min(times)))
        print(f"   {label}: median {rows[-1][1]:.3f} s", flush=True)
    load = load_text(before, os.getloadavg())
    lines = [
        STARTUP_HEADING,
        "",
        f"Reproduce: `{command}`. Whole commands in a fresh process, median of {args.startup_repeats} runs "
        f"after a warm-up; {load}.",
        "",
        "| command | median wall (s) | fastest (s) |",
        "|---|---|---|",
        *[f"| `{label}` | {med:.3f} | {best:.3f} |" for label, med, best in rows],
        "",
    ]
    put_section(out, STARTUP_HEADING, lines)
    if args.json:
        Path(args.json).write_text(json.dumps({"startup": rows}, indent=2))
    print(f"wrote {out}")
    return 0


def studies(args, command: str) -> int:
    """--scaling and --pipe-models: each writes its own section of ``--out``."""
    out = Path(args.out)
    raw = {}
    if args.scaling:
        before = os.getloadavg()
        segs = tuple(int(n) for n in args.scaling_segments.split(",") if n)
        cases = [c for c in args.scaling_cases.split(",") if c]
        print(f"== scaling: segments {segs}, circuits {cases}, to t = {args.scaling_end_time:g} s", flush=True)
        seg = segment_scaling(args, segs, args.scaling_end_time, args.scaling_repeats)
        size = size_scaling(cases, args.scaling_end_time, args.scaling_repeats)
        load = load_text(before, os.getloadavg())
        plot_scaling(seg, size, Path(args.plot))
        lines = scaling_section(seg, size, args.scaling_end_time, args.scaling_repeats, Path(args.plot), out, command,
                                load)  # fmt: skip
        put_section(out, SCALING_HEADING, lines)
        raw["scaling"] = {"segments": seg, "sizes": size, "load": load}
    if args.pipe_models:
        before = os.getloadavg()
        timings = pipe_model_timings(args)
        paper = None if args.end_time else paper_figures_by_model()
        load = load_text(before, os.getloadavg())
        put_section(out, PIPE_MODELS_HEADING, pipe_model_section(timings, paper, command, load))
        raw["pipe_models"] = {
            "timings": timings,
            "paper": {k: [r.__dict__ for r in v] for k, v in (paper or {}).items()},
            "load": load,
        }
    if args.json:
        Path(args.json).write_text(json.dumps(raw, indent=2, default=str))
    print(f"wrote {out}")
    return 0


STEP_LIMITS_HEADING = "## Which states limit the steps (`--step-limits`)"
#: output interval of the runs that count a spool's openings (a 1 kHz chatter: 50 samples a period)
OPENINGS_INTERVAL = 20e-6
#: the longest stretch of a record whose openings are counted (s), from where the spool began to limit
OPENINGS_SPAN = 0.5


def spool_openings_in(system, scenario, lift: str, t0: float, t1: float, rtol: float) -> int:
    """How often the spool whose lift state is ``lift`` left its seat (its lift rising through
    zero) between ``t0`` and ``t1``, with outputs every :data:`OPENINGS_INTERVAL`, at ``rtol``."""
    sc = copy.deepcopy(scenario)
    sc.end_time, sc.output_interval = t1, OPENINGS_INTERVAL
    opts = SolverOptions.from_circuit(system.circuit, rtol=rtol, atol_scale=min(rtol, 1e-4))
    t, Y, st = integrate_scenario(system, sc, opts)
    if not st.success:
        raise RuntimeError(f"counting the openings of {lift} failed: {st.message}")
    x = Y[t >= t0, system.index(lift)]
    return int(np.sum((x[:-1] <= 0.0) & (x[1:] > 0.0)))


#: the share of a run's steps its top spool must limit for --step-limits to refine the lines under it
SWEEP_SHARE = 0.2
#: segments per pipe of the --step-limits sweep (and `auto`, the lines resolved to 400 Hz): whether a
#: spool's chatter survives finer lines
CHATTER_SEGMENTS = (4, 6, 8, 12, 16, "auto")


def chatter_against_segments(path: str, scen: str, overrides, lift: str, t0: float, t1: float, end_time) -> list[dict]:
    """The spool whose lift state is ``lift`` with every pipe of the circuit at ``path`` cut into
    each of :data:`CHATTER_SEGMENTS`: the run's states and steps (traced), the share of its steps
    that spool's rate limited and how often it left its seat between ``t0`` and ``t1`` (at the
    circuit's tolerance). A chatter of the continuous circuit stays as the lines are refined; one
    of their lumping changes with it and leaves."""
    rows = []
    for n in CHATTER_SEGMENTS:
        circuit = hisnet.load(ROOT / path, overrides={**(overrides or {}), **pipe_overrides(path, {"segments": n})})
        system = hisnet.assemble(circuit)
        scenario = circuit.scenario(scen)
        if end_time is not None:
            scenario.end_time = end_time
        _, _, st = integrate_scenario(system, scenario, SolverOptions.from_circuit(circuit, trace_steps=True))
        if not st.success:
            raise RuntimeError(f"{path} with {n} segments per pipe failed: {st.message}")
        share = sum(e["share"] for e in st.step_limits["states"] if e["state"] == lift + ".dot")
        opts = SolverOptions.from_circuit(circuit)
        count = spool_openings_in(system, scenario, lift, t0, t1, opts.rtol)
        rows.append({"segments": n, "states": system.n_states, "steps": st.steps, "share": share, "openings": count})
        print(f"   {n} segments: {st.steps} steps, {lift} {share:.1%} of them, {count} openings", flush=True)
    return rows


def step_limits_study(args, command: str) -> int:
    """--step-limits: each default case and the ride (``--step-limits-ride-end-time`` of it) traced
    (``trace_steps``, :func:`hisnet.run.solve.step_limits`): the share of its steps each kind of
    state and its top states limited, and, where a spool limited the most, how often that spool
    left its seat over the stretch it limited, at the circuit's tolerance and at rtol 1e-6 (counts
    that agree show a chatter of the model's, not the integrator's), and, where it limited
    :data:`SWEEP_SHARE` of them or more, the same with the lines cut finer
    (:func:`chatter_against_segments`: a chatter of the lines' lumping, not of the circuit)."""
    out = Path(args.out)
    before = os.getloadavg()
    cases = {name: CASES[name] for name in args.cases.split(",") if name}
    cases["fullcar road_class_c_20ms"] = RIDE_CASE
    body, chatter, sweep = [], [], []
    for name, (path, scen) in cases.items():
        circuit = hisnet.load(ROOT / path, overrides=CASE_OVERRIDES.get(name))
        system = hisnet.assemble(circuit)
        scenario = circuit.scenario(scen)
        if name == "fullcar road_class_c_20ms":
            scenario.end_time = args.step_limits_ride_end_time
        print(f"== step limits: {name} to t = {scenario.end_time:g} s", flush=True)
        opts = SolverOptions.from_circuit(circuit, trace_steps=True)
        _, _, st = integrate_scenario(system, scenario, opts)
        if not st.success:
            raise RuntimeError(f"{name} failed: {st.message}")
        lim = st.step_limits
        kinds = ", ".join(f"{k} {v:.1%}" for k, v in lim["kinds"].items() if v >= 0.0005)
        body += [
            f"**{name}** (to t = {scenario.end_time:g} s): {st.steps} steps, {lim['at_max_step']:.1%} of them "
            f"at the largest step; the error limited the others, by kind of state: {kinds}.",
            "",
            "| state | share of the steps | median step (us) | where (5th to 95th percentile of their times, s) |",
            "|---|---|---|---|",
            *[
                f"| `{e['state']}` | {e['share']:.1%} | {e['median_step'] * 1e6:.3g} "
                f"| {e['from']:.4g} to {e['to']:.4g} |"
                for e in lim["states"][:5]
            ],
            "",
        ]
        top = lim["states"][0] if lim["states"] else None
        if top and top["state"].endswith(".lift.dot"):
            lift = top["state"][: -len(".dot")]
            t0, t1 = top["from"], min(top["to"], top["from"] + OPENINGS_SPAN)
            counts = [spool_openings_in(system, scenario, lift, t0, t1, r) for r in (opts.rtol, 1e-6)]
            chatter.append(
                f"| {name} | `{lift}` | {t0:.4g} to {t1:.4g} | {counts[0]} | {counts[1]} | "
                f"{counts[0] / (t1 - t0):.0f} |"
            )
            print(f"   {lift}: {counts} openings in {t0:.4g}..{t1:.4g} s", flush=True)
            if top["share"] >= SWEEP_SHARE:
                end = scenario.end_time if name == "fullcar road_class_c_20ms" else None
                for r in chatter_against_segments(path, scen, CASE_OVERRIDES.get(name), lift, t0, t1, end):
                    sweep.append(
                        f"| {name} | `{lift}` | {r['segments']} | {r['states']} | {r['steps']} | "
                        f"{r['share']:.1%} | {r['openings']} |"
                    )
    load = load_text(before, os.getloadavg())
    lines = [
        STEP_LIMITS_HEADING,
        "",
        f"Reproduce: `{command}`. Each run traced (`solver.trace_steps`, `hisnet.run.solve.step_limits`): after "
        "each of CVODE's steps, the state whose estimated local error, weighted as CVODE's error test weighs "
        "it, is the largest; a step as long as the run's bound (`steps_per_cycle`) counts as the bound's; "
        f"one run each; {load}.",
        "",
        *body,
    ]
    if chatter:
        lines += [
            "Where a spool limited the most steps: how often it left its seat over the stretch where it "
            f"limited them (at most {OPENINGS_SPAN:g} s of it), outputs every {OPENINGS_INTERVAL * 1e6:g} us, at "
            "the circuit's tolerance and at rtol 1e-6:",
            "",
            "| case | spool | stretch (s) | openings, default | openings, rtol 1e-6 | openings per second |",
            "|---|---|---|---|---|---|",
            *chatter,
            "",
        ]
    if sweep:
        lines += [
            f"Where that spool limited {SWEEP_SHARE:.0%} or more of the steps, the same case with every pipe cut into "
            "more segments (the lines' lumping refined; the run traced as above, the openings counted over the "
            "same stretch at the circuit's tolerance):",
            "",
            "| case | spool | segments per pipe | states | steps | the spool's share of the steps | openings |",
            "|---|---|---|---|---|---|---|",
            *sweep,
            "",
        ]
    put_section(out, STEP_LIMITS_HEADING, lines)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
