"""The ``hisnet`` command line.

    hisnet run CIRCUIT --scenario NAME [--out DIR] [--plot] [--end-time T] [--method CVODE|Radau|BDF|LSODA]
               [--backend auto|numba|numpy] [--rtol R] [--atol-scale A] [--set PATH=VALUE ...] [--quiet] [--force]
    hisnet schema [-o FILE]
    hisnet plot RUN_DIR [RUN_DIR ...] [--channels NAME_OR_PATTERN ...] [-o FILE] [--format png svg]
               [--angle-unit rad|deg] [--labels NAME ...] [--time START END] [--title TEXT]
    hisnet draw CIRCUIT [-o FILE.png|FILE.svg] [--set PATH=VALUE ...]
    hisnet check CIRCUIT [--json] [--set PATH=VALUE ...]
    hisnet modes CIRCUIT [--json] [--all] [--set PATH=VALUE ...]
    hisnet analyze CIRCUIT --scenario NAME [--mode roll] [--window 1.0:3.0] [--relative-to-axle] [--json]
               [--set PATH=VALUE ...]
    hisnet analyze --run RUN_DIR [--mode ...] [--window ...] [--json]
    hisnet stiffness CIRCUIT [--json] [--set PATH=VALUE ...]
    hisnet frf CIRCUIT [--input NAME] [--output NAME ...] [--amplitude VALUE] [--frequencies START:STOP:N]
               [--harmonics H] [--json] [--csv FILE] [--plot FILE]
    hisnet ride RUN_DIR [--skip S] [--json] [--plot]
    hisnet sweep STUDY --out DIR [--workers N] [--scheduler tcp://HOST:PORT] [--quiet]
    hisnet layouts BASE [--max-circuits K] [--front-rear] [--allow-open] [--rank roll:max,warp:min] [--tyres]
               [--top N] [--out DIR] [--files N]
    hisnet compare CIRCUIT [CIRCUIT ...] [--scenario NAME] [--end-time T] [--frf INPUT:OUTPUT]
               [--frequencies START:STOP:N] [--ride SCENARIO] [--skip S] [--handling] [--out DIR]
               [--no-stiffness]

Exit codes: 0 success, 2 bad input (circuit file, run directory or arguments), 3 solver failure
(results up to the failure are still written), 130 interrupted by Ctrl-C or SIGTERM (results up to
then are written; an interrupt while finished results are written waits until they are complete).

``--set PATH=VALUE`` reaches list items as ``scenarios.roll.loads[0].value`` (or ``loads.0.value``).
Every argument is checked as the file's value would be, before anything runs (exit 2); so are the
output paths, the memory and the number of steps a run needs (:mod:`hisnet.run.budget`). An output
folder that fails only after the run (removed, replaced by a file, its disk full) loses nothing:
``run`` writes the results to a new temporary folder, says where, and exits with 2.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

from hisnet.errors import EXIT_INPUT, EXIT_INTERRUPT, EXIT_OK, EXIT_SOLVER, InputError


# -- progress ------------------------------------------------------------------------------------
class Progress:
    """A one-line progress bar over simulated time, written to ``stream`` (a terminal).

    It appears only once the run has taken ``delay`` seconds of wall time (short runs print
    nothing) and redraws at most every ``interval`` seconds. ``clock`` is injectable for tests.
    """

    def __init__(self, end_time: float, stream, delay: float = 2.0, interval: float = 0.1, clock=time.monotonic):
        self.end = end_time
        self.stream = stream
        self.delay = delay
        self.interval = interval
        self.clock = clock
        self.start = clock()
        self.last_draw: float | None = None
        self.shown = False

    def __call__(self, t: float) -> None:
        now = self.clock()
        if now - self.start < self.delay:
            return
        if self.last_draw is not None and now - self.last_draw < self.interval and t < self.end:
            return
        self.last_draw = now
        self.shown = True
        frac = min(max(t / self.end, 0.0), 1.0) if self.end > 0 else 1.0
        bar = "#" * int(round(30 * frac))
        wall = now - self.start
        eta = wall * (1.0 - frac) / frac if frac > 0 else float("nan")
        print(
            f"\r  t = {t:8.4f} / {self.end:.3f} s [{bar:<30}] {100 * frac:5.1f} %"
            f"  wall {wall:6.1f} s  eta {eta:6.1f} s",
            end="",
            file=self.stream,
            flush=True,
        )

    def close(self) -> None:
        if self.shown:
            print(file=self.stream)


# -- run -----------------------------------------------------------------------------------------
def _fmt_time(t: float) -> str:
    return f"{t:.3f} s"


def _print_run_summary(result, out) -> None:
    s = result.solver
    print(
        f"{result.meta['circuit_name']} / {result.meta['scenario']}: {s['status']} to t = {s['t_reached']:.3f} s",
        file=out,
    )
    rows = []
    for name in ("body.bounce", "body.roll", "body.pitch"):
        if name in result:
            x = result[name]
            i = int(abs(x).argmax())
            unit = "mm" if name == "body.bounce" else "rad"
            scale = 1e3 if name == "body.bounce" else 1.0
            rows.append((f"peak |{name}|", f"{x[i] * scale:+.4f} {unit}", _fmt_time(result.time[i])))
    for name in result.channels:
        if name.startswith("wheel.") and name.endswith(".z"):
            x = result[name]
            i = int(abs(x).argmax())
            rows.append((f"peak |{name}|", f"{x[i] * 1e3:+.2f} mm", _fmt_time(result.time[i])))
    for name in result.channels:
        if name.startswith("node.") and "[" not in name and not name.startswith("node.j_"):
            v, t = result.peak(name)
            rows.append((f"peak {name}", f"{v / 1e6:.3f} MPa", _fmt_time(t)))
    width = max(len(r[0]) for r in rows) if rows else 0
    for a, b, c in rows:
        print(f"  {a:<{width}}  {b:>14}  at {c}", file=out)
    print(
        f"  solver: {s['method']} ({s.get('backend', 'numpy')}), {s['steps']} steps, {s['nfev']} rhs evaluations, "
        f"{s['njev']} Jacobians, "
        + (f"{s['nlu']} LU, " if s["method"] != "CVODE" else "")
        + f"wall {s['wall_s']:.2f} s",
        file=out,
    )
    limits = s.get("step_limits") or {}
    if limits.get("traced_steps"):
        print(_step_limits_text(limits), file=out)
    elif limits.get("untraced_steps"):
        print(
            "  steps limited by: not traced: every segment of this run ran through scikit-sundae's Python "
            "callbacks (inputs that change within a segment), which do not expose CVODE's local errors",
            file=out,
        )
    inv = s.get("invariants") or {}
    if "mass_error" in inv:
        energy = inv.get("energy_residual")
        print(
            f"  invariants: fluid mass error {inv['mass_error']:.2g} (nodes {inv['node_mass_error']:.2g}), lowest "
            f"pressure {inv['p_min'] / 1e3:.4g} kPa ({inv['p_min_node']} at {inv['p_min_time']:.4g} s), energy "
            + ("residual n/a (boundaries)" if energy is None else f"rise above work {energy:.2g}"),
            file=out,
        )
    if s.get("fallbacks"):
        times = ", ".join(f"{t:g}" for t in s.get("fallback_times", []))
        print(
            f"  note: a fluid circuit lost mass in CVODE's steps; Radau redid {s['fallbacks']} segment(s) "
            f"from t = {times} s (hisnet/run/solve.py, _MassGuard)",
            file=out,
        )


def _step_limits_text(limits: dict, top: int = 5) -> str:
    """The summary's lines on which states limited the steps (``solver.trace_steps``,
    :func:`hisnet.run.solve.step_limits`)."""
    n = limits["traced_steps"]
    head = f"  steps limited by (of {n} traced"
    head += f", {limits['untraced_steps']} not traced" if limits.get("untraced_steps") else ""
    head += f"; {limits['at_max_step']:.1%} at the largest step):"
    rows = [
        f"    {st['share']:6.1%}  {st['state']}  (median step {st['median_step'] * 1e6:.3g} us, "
        f"t = {st['from']:.4g} to {st['to']:.4g} s)"
        for st in limits["states"][:top]
    ]
    kinds = ", ".join(f"{k} {v:.1%}" for k, v in limits.get("kinds", {}).items())
    return "\n".join([head, *rows, f"    by kind of state: {kinds}"])


def _parse_overrides(items: list[str] | None) -> dict:
    """``PATH=VALUE`` pairs; each value is read as safe YAML ("0.6 MPa", 8, 0.7, {flow: 1 l/s}).
    A malformed pair, invalid YAML, a tag (``!!python/...``) or text that cannot be encoded is an
    InputError naming the argument."""
    import yaml

    out = {}
    for item in items or ():
        path, sep, value = item.partition("=")
        if not sep or not path.strip():
            raise InputError(
                f"--set expects PATH=VALUE (e.g. nodes.acc1.precharge_pressure='0.6 MPa'), got {_shown(item)}"
            )
        try:
            item.encode("utf-8")
        except UnicodeEncodeError:
            raise InputError(f"--set {_shown(item)}: not valid text (bytes that are not UTF-8)") from None
        if len(value) > 10_000:
            raise InputError(f"--set {path.strip()}: a value of {len(value)} characters (at most 10000)")
        try:
            out[path.strip()] = yaml.safe_load(value)
        except yaml.YAMLError as exc:
            problem = str(getattr(exc, "problem", None) or exc).splitlines()[0]
            raise InputError(
                f"--set {path.strip()}: the value {_shown(value)} is not a plain YAML value ({problem}); "
                "quote text, e.g. --set 'nodes.acc1.precharge_pressure=0.6 MPa'; tags such as !!python are refused"
            ) from None
        except RecursionError:
            raise InputError(f"--set {path.strip()}: the value is nested too deeply") from None
    return out


def _shown(text: str, limit: int = 60) -> str:
    """``text`` for a message: quoted, escapes for what cannot be printed, cut at ``limit``."""
    shown = repr(text.encode("utf-8", "backslashreplace").decode("utf-8"))
    return shown if len(shown) <= limit else shown[: limit - 4] + "...'"


def _load_circuit(args):
    """The circuit file of ``args.circuit`` with the ``--set`` overrides of ``args.set``."""
    from hisnet import load

    return load(args.circuit, overrides=_parse_overrides(getattr(args, "set", None)))


def _check_budget(system, scenario, opts) -> None:
    """Refuse a run that cannot fit in this machine or end in any reasonable time; print the
    warnings of one that will be slow (:mod:`hisnet.run.budget`)."""
    from hisnet.errors import CircuitError
    from hisnet.run.budget import estimate

    b = estimate(system, scenario, opts)
    for w in b.warnings:
        print(w.format(), file=sys.stderr)
    if b.errors:
        raise CircuitError(b.errors)


def _check_output(path, folder: bool) -> None:
    """An output path that cannot be written is refused before anything is computed."""
    from hisnet.errors import OutputError
    from hisnet.results import check_writable

    try:
        check_writable(path, folder)
    except OutputError as exc:
        raise InputError(str(exc)) from None


def _write_or_note(path, write, failures: list[str]) -> bool:
    """Call ``write()``, which writes ``path``; an OSError (a full disk, a folder that vanished or
    turned read-only after the checks) is noted in ``failures`` naming the file, so that what was
    computed is still printed and the command ends with exit 2 (:func:`_failed_writes`)."""
    try:
        write()
        return True
    except OSError as exc:
        failures.append(f"cannot write {path}: {exc.strerror or exc}")
        return False


def _failed_writes(failures: list[str]) -> int:
    for f in failures:
        print(f"error: {f}", file=sys.stderr)
    return EXIT_INPUT if failures else EXIT_OK


def _figure_file(option: str, path: str) -> None:
    """A figure's file name must end in .png or .svg (checked before anything is computed)."""
    from hisnet.faces.plot import FORMATS

    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise InputError(f"{option} {_shown(path)}: expected a file name ending in .png or .svg")
    _check_output(path, folder=False)


def _save_figure_whole(fig, path) -> None:
    """``fig`` into ``path`` (.png or .svg) whole or not at all."""
    from hisnet.results import replaced

    with replaced(path) as tmp:
        fig.savefig(tmp, dpi=120, format=Path(path).suffix.lower().lstrip("."))


class _Deferred:
    """Ctrl-C and SIGTERM held back while finished results are written, then acted on: exit 130
    after the files are complete, never a half-written or lost run."""

    def __enter__(self):
        import signal

        self.caught: list[int] = []
        self.saved = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self.saved[sig] = signal.signal(sig, lambda signum, frame: self.caught.append(signum))
            except (ValueError, OSError):  # not the main thread
                pass
        return self

    def __exit__(self, *exc):
        import signal

        for sig, handler in self.saved.items():
            signal.signal(sig, handler)
        return False


def _sigterm_as_interrupt() -> None:
    """SIGTERM (``kill``, a batch system's time limit) ends a run as Ctrl-C does: results so far are
    written and the exit code is 130."""
    import signal

    def handler(signum, frame):
        raise KeyboardInterrupt

    try:
        signal.signal(signal.SIGTERM, handler)
    except (ValueError, OSError):  # not the main thread
        pass


# -- argument types: each value checked like the file's own, exit 2 ---------------------------------
def _seconds(text: str) -> float:
    """A positive finite time: a plain number of seconds or a quantity ("500 ms")."""
    from hisnet.input import units

    try:
        value = float(text)
    except ValueError:
        try:
            value = units.to_si(text, "time")
        except units.QuantityError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive finite time in s, got {text!r}")
    return value


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _solver_value(name: str):
    """An argument type for the ``solver.<name>`` key: a finite number within the file's limits."""

    def parse(text: str) -> float:
        from hisnet.input.loader import SOLVER_PARAMS

        p = next(q for q in SOLVER_PARAMS if q.name == name)
        value = _finite(text)
        if (p.low is not None and value < p.low) or (p.high is not None and value > p.high):
            raise argparse.ArgumentTypeError(
                f"{value:g} is outside the circuit format's limits for solver.{name}: {p.low:g} to {p.high:g}"
            )
        return value

    parse.__name__ = name
    return parse


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    cap = max(64, 4 * (os.cpu_count() or 1))
    if not 1 <= value <= cap:
        raise argparse.ArgumentTypeError(f"expected 1 to {cap} worker processes, got {value}")
    return value


def _whole(low: int, high: int | None = None, what: str = "a whole number"):
    """An argument type: a whole number from ``low`` (to ``high``)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if value < low or (high is not None and value > high):
            span = f"{low} to {high}" if high is not None else f"at least {low}"
            raise argparse.ArgumentTypeError(f"expected {span}, got {value}")
        return value

    parse.__name__ = what
    return parse


def _skip_seconds(text: str) -> float:
    """A time of zero or more: a plain number of seconds or a quantity ("500 ms")."""
    try:
        return _seconds(text)
    except argparse.ArgumentTypeError:
        try:
            if float(text) == 0:
                return 0.0
        except ValueError:
            pass
        raise argparse.ArgumentTypeError(f"expected a finite time of 0 s or more, got {text!r}") from None


def _add_set(parser) -> None:
    parser.add_argument(
        "--set",
        action="append",
        metavar="PATH=VALUE",
        help="override a value of the circuit file, e.g. --set nodes.acc1.precharge_pressure='0.6 MPa' or "
        "--set scenarios.roll_50kNm.loads[0].value='60 kN*m' (repeatable)",
    )


def cmd_run(args) -> int:
    from hisnet import assemble
    from hisnet.run.solve import SolverOptions

    if args.plot and not args.out:
        raise InputError("--plot needs --out DIR: the figures are written next to the results")
    if args.out:
        _check_output(args.out, folder=True)
    overrides = _parse_overrides(args.set)
    circuit = _load_circuit(args)
    scenario = circuit.scenario(args.scenario)
    if args.end_time is not None:
        scenario.end_time = args.end_time
    system = assemble(circuit)
    for w in system.warnings:
        print(_warning_text(w), file=sys.stderr)
    out_dir = Path(args.out) if args.out else None
    if out_dir is not None:  # before the run, not after it: a folder holding another run is refused
        from hisnet.errors import OutputError
        from hisnet.results import check_output_dir

        try:
            import hashlib

            sha = hashlib.sha256("\n".join(circuit.source_lines).encode()).hexdigest()
            check_output_dir(
                out_dir,
                circuit.name,
                scenario.name,
                overwrite=args.force,
                circuit_file=circuit.file,
                circuit_sha256=sha,
            )
        except OutputError as exc:
            raise InputError(str(exc)) from None
    opts = SolverOptions.from_circuit(
        circuit, method=args.method, rtol=args.rtol, atol_scale=args.atol_scale, backend=args.backend
    )
    _check_budget(system, scenario, opts)
    if out_dir is not None:
        from hisnet.errors import OutputError
        from hisnet.results import run_lock

        try:
            with run_lock(out_dir):  # held from the run to the last file written
                return _run_and_write(args, system, scenario, opts, overrides, out_dir)
        except OutputError as exc:
            raise InputError(str(exc)) from None
    return _run_and_write(args, system, scenario, opts, overrides, None)


def _run_and_write(args, system, scenario, opts, overrides, out_dir) -> int:
    from hisnet.run.solve import simulate

    progress = Progress(scenario.end_time, sys.stderr) if sys.stderr.isatty() and not args.quiet else None
    try:
        result = simulate(system, scenario, opts, progress=progress)
    finally:
        if progress is not None:
            progress.close()
    with _Deferred() as deferred:  # what was computed is written, whatever arrives now
        return _report_run(args, system, result, overrides, out_dir, deferred)


def _report_run(args, system, result, overrides, out_dir, deferred) -> int:
    if overrides:
        result.meta["overrides"] = overrides
    if args.end_time is not None:
        result.meta["end_time_override"] = args.end_time
    for w in result.meta["warnings"][len(system.warnings) :]:  # the run's hard-physics events
        print(_warning_text(w), file=sys.stderr)
    written = []
    lost = None  # why the results could not go where they were asked to
    if out_dir is not None:
        saved, lost = _save_or_rescue(result, out_dir, args.force)
        if lost is not None:
            print(f"error: {lost}; the results were written to {saved} instead", file=sys.stderr)
            out_dir = saved
        elif saved != out_dir:
            print(
                f"note: {out_dir} holds a complete run; this unfinished one went to {saved} (--force replaces it)",
                file=sys.stderr,
            )
            out_dir = saved
        written += [out_dir / "timeseries.csv", out_dir / "summary.json"]
        if args.plot and not deferred.caught:
            from hisnet.faces.plot import plot_results, save_figure

            written += save_figure(plot_results([result]), out_dir / "timeseries")
    if not args.quiet:
        _print_run_summary(result, sys.stdout)
        if written:
            print(f"  wrote {', '.join(str(p) for p in written)}")
    status = result.solver["status"]
    if lost is not None:
        return EXIT_INPUT
    if deferred.caught and status == "success":
        print(f"interrupted after the run: its results are complete in {out_dir or '(no --out)'}", file=sys.stderr)
        return EXIT_INTERRUPT
    if status == "failed":
        print(f"error: {result.solver['message']}", file=sys.stderr)
        if out_dir is not None:
            print(f"  results up to t = {result.solver['t_reached']:.6g} s are in {out_dir}", file=sys.stderr)
        return EXIT_SOLVER
    if status == "interrupted":
        kept = f"results up to then are in {out_dir}" if out_dir is not None else "no --out: nothing was written"
        print(f"interrupted: {result.solver['message']}; {kept}", file=sys.stderr)
        return EXIT_INTERRUPT
    return EXIT_OK


def _save_or_rescue(result, out_dir: Path, force: bool) -> tuple[Path, str | None]:
    """``result.save(out_dir)``; when the folder was checked before the run but cannot be written
    now (removed and replaced by a file, made read-only, its disk full), the results go to a new
    temporary folder instead, and the reason is returned with it: a computed run is never lost."""
    import tempfile

    from hisnet.errors import OutputError

    try:
        return result.save(out_dir, overwrite=force), None
    except (OutputError, OSError) as exc:
        reason = str(exc) if isinstance(exc, OutputError) else f"cannot write to {out_dir}: {exc.strerror or exc}"
        rescue = Path(tempfile.mkdtemp(prefix=f"hisnet-{result.meta.get('scenario') or 'run'}-"))
        return result.save(rescue, overwrite=True), reason


def _warning_text(w: str) -> str:
    """A warning as printed: located warnings already say ``warning[kind]``."""
    return w if "warning[" in w else f"warning: {w}"


def cmd_schema(args) -> int:
    from hisnet.input.schema import render

    if args.output:
        _check_output(args.output, folder=False)
    text = render()
    if args.output:
        Path(args.output).write_text(text)
        if not args.quiet:
            print(f"wrote {args.output}")
    else:
        sys.stdout.write(text)
    return EXIT_OK


# -- plot ----------------------------------------------------------------------------------------
def _split_list(values: list[str] | None) -> list[str] | None:
    """Values given as separate words or comma-separated: ``a b,c`` -> [a, b, c]."""
    if not values:
        return None
    return [v.strip() for item in values for v in item.split(",") if v.strip()]


def cmd_plot(args) -> int:
    from hisnet.faces.plot import plot_results, save_figure
    from hisnet.results import Result

    if args.output:
        _check_output(args.output, folder=False)
    if args.time and not args.time[0] < args.time[1]:
        raise InputError(f"--time START END needs START < END, got {args.time[0]:g} {args.time[1]:g}")
    results = []
    for d in args.run_dirs:
        try:
            results.append(Result.load(d))
        except (OSError, ValueError) as exc:
            raise InputError(str(exc)) from None
    channels = _split_list(args.channels)
    try:
        fig = plot_results(
            results,
            channels,
            labels=args.labels,
            angle_unit=args.angle_unit,
            time_range=tuple(args.time) if args.time else None,
            title=args.title,
        )
    except KeyError as exc:
        raise InputError(f"--channels: {exc.args[0]}") from None
    except ValueError as exc:
        raise InputError(str(exc)) from None
    if args.output:
        target = Path(args.output)
    elif len(results) == 1:
        target = Path(args.run_dirs[0]) / "timeseries"
    else:
        target = Path("comparison")
    try:
        files = save_figure(fig, target, args.format)
    except ValueError as exc:
        raise InputError(str(exc)) from None
    if not args.quiet:
        print(f"wrote {', '.join(str(f) for f in files)}")
    return EXIT_OK


# -- draw and check ------------------------------------------------------------------------------
def cmd_draw(args) -> int:
    from hisnet.faces.draw import circuit_graph, save_drawing

    target = Path(args.output) if args.output else Path(f"{Path(args.circuit).stem}-circuit.png")
    _check_output(target, folder=False)
    circuit = _load_circuit(args)
    _, issues = circuit_graph(circuit)
    for issue in issues:  # draw what was declared anyway: a picture helps find the problem
        print(f"warning: {issue.format()}", file=sys.stderr)
    try:
        save_drawing(circuit, target)
    except ValueError as exc:
        raise InputError(str(exc)) from None
    if not args.quiet:
        print(f"wrote {target}")
    return EXIT_OK


def cmd_check(args) -> int:
    from hisnet import assemble
    from hisnet.analysis import start_state
    from hisnet.faces.inspect import format_report, inspect_system
    from hisnet.run.solve import SolverOptions

    system = assemble(_load_circuit(args))
    opts = SolverOptions.from_circuit(system.circuit)
    for scenario in system.circuit.scenarios.values():  # what each scenario's run will need, before it
        _check_budget(system, scenario, opts)
        start_state(system, scenario)  # a steady start that cannot be found: its located error now
    report = inspect_system(system)
    if args.json:
        print(json.dumps(report, indent=2, default=str))
    else:
        print(format_report(report))
    return EXIT_OK


def cmd_modes(args) -> int:
    from hisnet import assemble
    from hisnet.analysis import linear_modes

    modes = linear_modes(assemble(_load_circuit(args)))
    if not args.all:
        modes = [m for m in modes if m.damping_ratio < 1.0 - 1e-9]  # oscillatory modes
    if args.json:
        print(json.dumps([m.as_dict() for m in modes], indent=2))
        return EXIT_OK
    print("linear modes: the linearisation at static equilibrium (small amplitude; `hisnet frf --amplitude` for more)")
    print(f"{'mode':<12} {'f_n (Hz)':>10} {'f_d (Hz)':>10} {'zeta':>8} {'mechanical':>11}")
    for m in modes:
        print(
            f"{m.label:<12} {m.frequency_hz:10.3f} {m.damped_frequency_hz:10.3f} {m.damping_ratio:8.3f} "
            f"{m.mechanical_fraction * 100:10.0f}%" + ("  quasi-static (rigid-fluid limit)" if m.quasi_static else "")
        )
    return EXIT_OK


def _parse_window(text: str | None) -> tuple[float, float | None] | None:
    """``START:END`` in seconds; END may be empty (the end of the run); None: from the data."""
    if text is None:
        return None
    a, sep, b = text.partition(":")
    try:
        start = float(a)
        end = float(b) if b.strip() else None
    except ValueError:
        raise InputError(f"--window expects START:END in seconds (e.g. 1.0:3.0 or 1.0:), got {text!r}") from None
    if not sep:
        raise InputError(f"--window expects START:END in seconds (e.g. 1.0:3.0 or 1.0:), got {text!r}")
    if not math.isfinite(start) or start < 0 or (end is not None and (not math.isfinite(end) or end <= start)):
        raise InputError(f"--window needs finite times 0 <= START < END, got {text!r}")
    return start, end


def cmd_ride(args) -> int:
    """ISO 2631-1 comfort, dynamic tyre loads and suspension travel of a saved run (hisnet.analysis.ride)."""
    from hisnet.analysis.ride import plot_spectra, ride_figures
    from hisnet.results import Result

    try:
        result = Result.load(args.run_dir)
    except (OSError, ValueError) as exc:
        raise InputError(str(exc)) from None
    if not any(n.endswith(".ddot") for n in result.channels):
        raise InputError(f"{args.run_dir} has no acceleration channels (.ddot): run it again with this hisnet")
    path = Path(args.run_dir) / "ride_spectra.png"
    if args.plot:  # before anything is computed
        _check_output(path, folder=False)
    try:
        figs = ride_figures(result, skip=args.skip)
    except ValueError as exc:
        raise InputError(f"{args.run_dir}: --skip {args.skip:g}: {exc}") from None
    failures: list[str] = []
    if args.plot:
        from hisnet.results import replaced

        def plot():
            with replaced(path) as tmp:
                plot_spectra(result, tmp, skip=args.skip, format="png")

        if _write_or_note(path, plot, failures):
            figs["plot"] = str(path)
    if args.json:
        print(json.dumps(figs, indent=2))
        return _failed_writes(failures)
    print(f"{result.label}: {figs['duration']:.3g} s from t = {args.skip:g} s, {figs['fs']:.4g} Hz")
    print("comfort (ISO 2631-1)              weighting  a_w        VDV          crest")
    for name, f in figs["comfort"].items():
        unit = "rad/s^2" if f["weighting"] == "We" else "m/s^2"
        k = f" (x{f['comfort_factor']:g} for comfort)" if "comfort_factor" in f else ""
        print(
            f"  {name:32s} {f['weighting']:9s}  {f['weighted_rms']:.4g} {unit}  {f['vdv']:.4g} {unit[:-2]}^1.75"
            f"  {f['crest_factor']:.3g}{k}"
        )
    print("road holding                     static load   RMS dynamic   RMS/static   least load")
    for c, f in figs["tyres"].items():
        print(
            f"  {c:30s} {f['static_load']:9.1f} N  {f['dynamic_rms']:9.1f} N  {f['dynamic_over_static']:9.4f}"
            f"  {f['min_load']:9.1f} N"
        )
    print("suspension travel (compression)  RMS          least        greatest")
    for c, f in figs["suspension"].items():
        print(f"  {c:30s} {1e3 * f['rms']:7.2f} mm   {1e3 * f['min']:7.2f} mm   {1e3 * f['max']:7.2f} mm")
    if "plot" in figs:
        print(f"wrote {figs['plot']}")
    return _failed_writes(failures)


def cmd_analyze(args) -> int:
    from hisnet import assemble, load
    from hisnet.analysis import (
        AnalysisError,
        FirstOrderDecay,
        auto_window,
        fit_transient,
        scenario_mode,
        transient_figures,
    )
    from hisnet.results import Result
    from hisnet.run.solve import simulate

    window = _parse_window(args.window)
    if args.run:
        try:
            result = Result.load(args.run)
        except (OSError, ValueError) as exc:
            raise InputError(str(exc)) from None
        source = result.meta.get("circuit")
        if source is not None and not isinstance(source, str):
            raise InputError(
                f"{args.run}/summary.json: meta.circuit must be a file name, found {type(source).__name__}"
            )
        if args.set:
            raise InputError("--set changes a circuit before a run: it has no meaning with --run")
        circuit = load(source) if source else None
        name = result.meta.get("scenario")
        scenario = circuit.scenario(name) if circuit is not None and isinstance(name, str) else None
    else:
        if not args.circuit or not args.scenario:
            raise InputError("analyze needs CIRCUIT and --scenario NAME, or --run RUN_DIR")
        from hisnet.run.solve import SolverOptions

        circuit = _load_circuit(args)
        scenario = circuit.scenario(args.scenario)
        system = assemble(circuit)
        _check_budget(system, scenario, SolverOptions.from_circuit(circuit))
        result = simulate(system, scenario)
        if result.solver["status"] != "success":
            raise InputError(f"the run did not finish ({result.solver['status']}: {result.solver['message']})")
    mode = args.mode or (scenario_mode(scenario) if scenario is not None else None)
    if mode is None:
        raise InputError("the scenario has no load or road input to name its mode: give --mode")
    figures = transient_figures(result, mode, args.relative_to_axle)
    inputs_end = max(scenario.breakpoints(), default=0.0) if scenario is not None else 0.0
    try:
        if window is None:
            window = auto_window(result, mode, args.relative_to_axle, inputs_end)
        fit = fit_transient(result, mode, window, relative_to_axle=args.relative_to_axle)
        report, failure, decay = fit.as_dict(), None, None
    except FirstOrderDecay as exc:  # overdamped with one time constant: characterised, not refused
        fit, failure, decay = None, None, exc
        report = {
            "mode": mode,
            "window": None if window is None else list(window),
            "first_order_decay": {"time_constant": exc.time_constant, "fit_r2": exc.fit_r2},
            "overdamped": True,
        }
    except AnalysisError as exc:
        decay = None
        fit, report, failure = None, {"mode": mode, "window": None if window is None else list(window)}, str(exc)
    report["transient"] = figures
    if failure:
        report["error"] = failure
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        _print_run_summary(result, sys.stdout)
        coord = f"{mode} relative to the axle" if args.relative_to_axle else mode
        u = figures["unit"]
        print(
            f"  {coord}: peak {figures['peak']:+.5g} {u} at {figures['t_peak']:.3f} s, "
            f"peak rate {figures['peak_rate']:+.4g} {u}/s at {figures['t_peak_rate']:.3f} s"
        )
        end = "end" if window is None or window[1] is None else f"{window[1]:g} s"
        if decay is not None:
            print(
                f"  fit of {coord} over {window[0]:g} s to {end}: one decaying exponential (R^2 = {decay.fit_r2:.4f}), "
                f"time constant {decay.time_constant:.4g} s: overdamped (a damping ratio of 1 or more), with no "
                "second pole in the data to give a natural frequency; this holds at this run's amplitude"
            )
        if fit is not None:
            f = fit.fit
            shape = "two decaying exponentials: overdamped" if f.overdamped else "damped sinusoid"
            print(
                f"  fit of {coord} over {window[0]:g} s to {end} ({shape}, R^2 = {f.fit_r2:.4f}); these figures hold "
                "at this run's amplitude (`hisnet modes`: the linearisation at rest; `hisnet frf --amplitude`):"
            )
            print(f"    natural frequency {f.natural_frequency_hz:.3f} Hz (damped {f.damped_frequency_hz:.3f} Hz)")
            if f.overdamped:
                t1, t2 = f.time_constants
                print(f"    time constants    {t1:.4g} s and {t2:.4g} s")
            ld = (
                ""
                if f.log_decrement_damping_ratio is None
                else (f" (log decrement: {f.log_decrement_damping_ratio:.3f})")
            )
            print(f"    damping ratio     {f.damping_ratio:.3f}{ld}")
            print(
                f"    effective stiffness {fit.effective_stiffness:.5g} {fit.unit}, "
                f"damping {fit.effective_damping:.5g} {fit.damping_unit} (inertia {fit.inertia:g})"
            )
    if failure:
        print(f"error: {failure}", file=sys.stderr)
        return EXIT_INPUT
    return EXIT_OK


def cmd_stiffness(args) -> int:
    from hisnet import assemble
    from hisnet.analysis import MODES, static_stiffness

    system = assemble(_load_circuit(args))
    inertias = system.mech.mode_inertias()
    out = {}
    for mode in MODES:
        if mode not in inertias:
            continue
        with_t = static_stiffness(system, mode, tyres=True)
        without = static_stiffness(system, mode, tyres=False)
        out[mode] = {"value": with_t.value, "unit": with_t.unit, "suspension_only": without.value}
    if args.json:
        print(json.dumps(out, indent=2))
        return EXIT_OK
    print(f"{'mode':<8} {'with tyres':>14} {'suspension only':>16}  unit")
    for mode, d in out.items():
        scale, unit = (1e-3, "kN/m") if d["unit"] == "N/m" else (1e-3, "kN*m/rad")
        print(f"{mode:<8} {d['value'] * scale:14.2f} {d['suspension_only'] * scale:16.2f}  {unit}")
    print(
        "(static equilibria under +-100 N or N*m on the body; warp: +-0.1 mm at the tyre contacts, or at the "
        "wheels for the suspension alone)"
    )
    return EXIT_OK


# -- layouts -------------------------------------------------------------------------------------
def cmd_layouts(args) -> int:
    from hisnet import load
    from hisnet.studies import layouts as L

    if args.files is not None and not args.out:
        raise InputError("--files sets how many circuit files --out DIR gets: give --out too")
    if args.out:  # before anything is computed
        _check_output(args.out, folder=True)
    base = load(args.base)
    try:
        targets = L.parse_targets(args.rank) if args.rank else None
        enum = L.run_enumeration(base, args.max_circuits, args.front_rear, args.allow_open)
        order = L.ranked(enum, targets, args.tyres)
    except L.LayoutError as exc:
        msg = str(exc)
        raise InputError(msg if msg.startswith(str(args.base)) else f"{args.base}: {msg}") from None
    files: dict[int, str] = {}
    failures: list[str] = []
    if args.out:
        out = Path(args.out)
        picks = [i for i, _ in order][: args.files] if args.files is not None else [i for i, _ in order]
        _write_or_note(
            out / "circuits", lambda: L.write_layout_files(base, enum, picks, out / "circuits", files), failures
        )
    rows = L.table_rows(enum, order, files)
    if args.out:
        _write_or_note(
            Path(args.out) / "layouts.csv", lambda: L.write_csv(rows, Path(args.out) / "layouts.csv"), failures
        )
    sym = "left/right" + (" and front/rear" if args.front_rear else "")
    t = enum.seconds
    print(
        f"{len(enum.layouts)} distinct layouts of {len(enum.chambers.cylinders)} cylinders in at most "
        f"{args.max_circuits} circuit(s), up to the {sym} symmetry"
        + (", chambers may be left open" if args.allow_open else "")
    )
    print(
        f"  enumeration {t['enumerate']:.3f} s, compliance of the base's parts {t['compliance']:.2f} s, "
        f"stiffness {t['stiffness']:.3f} s"
    )
    modes = list(enum.signatures[0].static) if enum.signatures else []
    print(
        f"  {'rank':>4} {'id':<6} {'stiffens':<20} "
        + " ".join(f"{'k_' + m:>10}" for m in modes)
        + f" {'score':>7}  layout"
    )
    suffix = "_tyres" if args.tyres else ""
    for r in rows[: args.top]:
        ks = " ".join(f"{r[f'k_{m}{suffix} [{L._unit(m)}]'] / 1e3:10.1f}" for m in modes)
        sc = f"{r['score']:7.3f}" if r["score"] != "" else f"{'':>7}"
        print(f"  {r['rank']:>4} {r['id']:<6} {r['stiffens']:<20} {ks} {sc}  {r['layout']}")
    if enum.signatures:
        ref = enum.signatures[0].springs_static_tyres if args.tyres else enum.signatures[0].springs_static
        print(f"  {'':>4} {'':<6} {'(springs alone)':<20} " + " ".join(f"{ref[m] / 1e3:10.1f}" for m in modes))
    tw = "on the tyres" if args.tyres else "wheels held"
    print(
        f"  (static stiffness {tw} in kN/m or kN*m/rad"
        + (f"; score: sum of +-log10(k/k_springs) over {args.rank}" if targets else "")
        + ")"
    )
    if args.out and not failures:
        out = Path(args.out)
        print(f"  wrote {out / 'layouts.csv'} and {len(files)} circuit files in {out / 'circuits'}")
    return _failed_writes(failures)


def _parse_frequencies(option: str, text: str):
    """``START:STOP:N`` in Hz, log-spaced (:func:`hisnet.analysis.frequency.frequency_grid`)."""
    from hisnet.analysis import frequency as fq

    try:
        a, b, c = text.split(":")
        return fq.frequency_grid(float(a), float(b), int(c))
    except ValueError as exc:
        detail = str(exc) if str(exc).startswith(("frequencies", "N ")) else "three fields, N a whole number"
        raise InputError(f"{option} expects START:STOP:N in Hz ({detail}), got {_shown(text)}") from None


def _parse_frf_pair(text: str) -> tuple[str, str]:
    inp, sep, out = text.partition(":")
    if not sep or not inp.strip() or not out.strip() or ":" in out:
        raise InputError(
            f"--frf expects INPUT:OUTPUT, e.g. roll_moment:body.roll or road.bounce:body.bounce.ddot, "
            f"got {_shown(text)}"
        )
    return inp.strip(), out.strip()


def _check_compare(args):
    """Every option of ``compare`` and every file against them, before the first run: a located
    error for a bad option, or for a merit that none of the files can give (one that only some
    cannot give is noted in their rows instead)."""
    from hisnet import assemble, load
    from hisnet.analysis import frequency as fq
    from hisnet.analysis import start_state
    from hisnet.run.solve import SolverOptions

    if args.frequencies is not None and args.frf is None:
        raise InputError("--frequencies sets the grid of --frf: give --frf INPUT:OUTPUT too")
    if args.skip is not None and args.ride is None:
        raise InputError("--skip sets the start of the ride figures: give --ride SCENARIO too")
    if args.end_time is not None and args.scenario is None and args.ride is None:
        raise InputError("--end-time overrides the end of the runs of --scenario and --ride: give one of them")
    if args.scenario is None and args.frf is None and args.ride is None and not args.handling and args.no_stiffness:
        raise InputError(
            "nothing to compare: give --scenario NAME, --frf INPUT:OUTPUT, --ride SCENARIO or --handling "
            "(or leave out --no-stiffness)"
        )
    frf = _parse_frf_pair(args.frf) if args.frf is not None else None
    freqs = _parse_frequencies("--frequencies", args.frequencies or "0.1:30:400") if frf else None
    skip = 1.0 if args.skip is None else args.skip
    if args.out:  # before anything is computed
        _check_output(args.out, folder=True)
    has = {"frf": [], "ride": [], "handling": []}
    known_inputs: list[str] = []
    systems = {}
    for path in args.circuits:  # every file, its scenarios and the runs' size, before the first run
        circuit = load(path)
        system = systems[path] = assemble(circuit)
        opts = SolverOptions.from_circuit(circuit)
        for name in (args.scenario, args.ride):
            if name is None or (name == args.ride and name not in circuit.scenarios):
                continue
            scenario = circuit.scenario(name)  # --scenario: a located error for a file without it
            if args.end_time is not None:
                scenario.end_time = args.end_time
            if name == args.ride:
                has["ride"].append(path)
                if skip >= scenario.end_time:
                    raise InputError(
                        f"{path}: --skip {skip:g} s: the ride scenario {args.ride} ends at {scenario.end_time:g} s"
                    )
            _check_budget(system, scenario, opts)
            start_state(system, scenario)  # a steady start without a steady state: refused before any run
        if frf is not None:
            inputs = fq.inputs(system)
            known_inputs = known_inputs or list(inputs)
            if frf[0] in inputs and frf[1] in fq.output_names(system):
                has["frf"].append(path)
        if args.handling and system.mech.roll_arm is not None:
            has["handling"].append(path)
    files = f"{len(args.circuits)} file(s)"
    if frf is not None and not has["frf"]:
        raise InputError(
            f"--frf {args.frf}: none of the {files} has both the input and the output (`hisnet frf --help`; the "
            f"first file's inputs: {', '.join(known_inputs)})"
        )
    if args.ride is not None and not has["ride"]:
        raise InputError(f"--ride {args.ride}: none of the {files} has the scenario {args.ride!r}")
    if args.handling and not has["handling"]:
        raise InputError(
            f"--handling: none of the {files} has a roll axis (vehicle.body.cg_height and each corner's "
            "roll_centre_height and unsprung_cg_height)"
        )
    return frf, freqs, skip, systems


def cmd_compare(args) -> int:
    from hisnet.studies import layouts as L

    frf, freqs, skip, systems = _check_compare(args)
    cmp = L.compare_layouts(
        args.circuits,
        args.scenario,
        args.end_time,
        stiffness=not args.no_stiffness,
        frf=frf,
        frequencies=freqs,
        ride=args.ride,
        skip=skip,
        handling=args.handling,
        systems=systems,
    )
    rows, cols = cmp.rows, cmp.columns()
    width = max(len(r["layout"]) for r in rows)
    heads = [f"{k} [{u}]" for k, u, _ in cols]
    widths = [max(12, len(h)) for h in heads]
    status = args.scenario is not None
    print(
        f"{'layout':<{width}} "
        + (f"{'status':<8} " if status else "")
        + " ".join(f"{h:>{w}}" for h, w in zip(heads, widths))
    )
    for r in rows:
        cells = [f"{r[k] * s:{w}.4g}" if k in r else f"{'n/a':>{w}}" for (k, _, s), w in zip(cols, widths)]
        print(f"{r['layout']:<{width}} " + (f"{r['status']:<8} " if status else "") + " ".join(cells))
    for r in rows:
        if r["notes"]:
            print(f"  n/a in {r['layout']}: {r['notes']}")
    failures: list[str] = []
    if args.out:
        out = Path(args.out)
        figs: list[str] = []

        def write():
            out.mkdir(parents=True, exist_ok=True)
            L.write_csv(rows, out / "compare.csv")
            figs.extend(L.plot_comparison(cmp, out, args.scenario, args.ride))
            if args.scenario is not None:
                figs.extend(L.plot_histories(cmp.results, cmp.labels, out))
            figs.extend(L.plot_responses(cmp, out))

        if _write_or_note(out / "compare.csv", write, failures):
            print(f"wrote {out / 'compare.csv'} and {len(figs)} figures (compare_*.png) in {out}")
    if cmp.failed:
        _failed_writes(failures)
        print(f"error: the run did not finish for {', '.join(cmp.failed)}", file=sys.stderr)
        return EXIT_SOLVER
    return _failed_writes(failures)


def cmd_frf(args) -> int:
    """Frequency response from one input to outputs: linear at rest, or at an input amplitude."""
    from hisnet import assemble
    from hisnet.analysis import frequency as fq
    from hisnet.input.units import QuantityError, to_si

    if args.harmonics is not None and args.amplitude is None:
        raise InputError("--harmonics sets the harmonic balance of --amplitude: give --amplitude too")
    if args.method is not None and args.amplitude is None:
        raise InputError("--method chooses how the response at --amplitude is found: give --amplitude too")
    if args.method is None:
        args.method = "auto"
    if args.harmonics is not None and args.method == "time_domain":
        raise InputError("--harmonics sets the harmonic balance, which --method time_domain does not use")
    if args.frequencies is None:  # the harmonic balance costs some Newton iterations per frequency
        args.frequencies = "0.1:30:400" if args.amplitude is None else "0.3:20:40"
    freqs = _parse_frequencies("--frequencies", args.frequencies)
    if args.csv:  # before anything is computed
        _check_output(args.csv, folder=False)
    if args.plot:
        _figure_file("--plot", args.plot)
    system = assemble(_load_circuit(args))
    catalogue = fq.inputs(system)
    if args.input not in catalogue:
        raise InputError(f"--input: no input {args.input!r}; inputs of this circuit: {', '.join(catalogue)}")
    inp = catalogue[args.input]
    amplitude = None
    if args.amplitude is not None:
        dim = {"N": "force", "N*m": "moment", "m": "length", "rad": "angle", "m^3/s": "flow"}[inp.unit]
        try:
            amplitude = to_si(args.amplitude, dim)
        except QuantityError as exc:
            raise InputError(f"--amplitude: {exc} (the input {inp.name} is in {inp.unit})") from None
        if not (amplitude > 0 and math.isfinite(amplitude)):
            raise InputError(f"--amplitude: expected a positive amplitude of {inp.name}, got {args.amplitude!r}")
    try:
        fr = fq.frequency_response(
            system, inp.name, args.output, freqs, amplitude, args.harmonics or 3, method=args.method
        )
    except KeyError as exc:
        raise InputError(f"--output: {exc.args[0]}") from None
    failures: list[str] = []
    if args.csv:
        _write_or_note(args.csv, lambda: fr.to_csv(args.csv), failures)
    if args.plot:
        _write_or_note(args.plot, lambda: _save_figure_whole(fq.bode_figure([fr]), args.plot), failures)
    if args.json:
        print(fr.to_json())
        return _failed_writes(failures)
    print(f"{fr.circuit}: {fr.input} [{fr.input_unit}] -> {len(fr.outputs)} outputs, {fr.basis}")
    if fr.method is not None:
        by_td = fr.frequencies_hz[[m == "time_domain" for m in fr.method]]
        if len(by_td):
            most = int(max(p for p, m in zip(fr.periods, fr.method) if m == "time_domain"))
            lead = "the harmonic balance had no answer there, so " if args.method == "auto" else ""
            print(
                f"  at {len(by_td)} of {len(freqs)} frequencies ({by_td.min():.3g} to {by_td.max():.3g} Hz) "
                f"{lead}the response is the periodic steady state of an integration (at most {most} periods)"
            )
    if fr.converged is not None and not fr.converged.all():
        bad = fr.frequencies_hz[~fr.converged]
        what = {"auto": "neither the harmonic balance nor the integration", "time_domain": "the integration"}
        print(
            f"  warning: {what.get(args.method, 'the harmonic balance')} found no periodic answer at "
            f"{len(bad)} of {len(freqs)} frequencies ({bad.min():.3g} to {bad.max():.3g} Hz)"
        )
        trunc = fr.frequencies_hz[[r == "truncation" for r in fr.failure]]
        if len(trunc):
            print(
                f"    at {len(trunc)} of them ({trunc.min():.3g} to {trunc.max():.3g} Hz) the answer changed by more "
                f"than {fq.TRUNCATION_TOL:.0%} with more harmonics, up to {fq.TRUNCATION_MAX_HARMONICS}: no response"
            )
    by_hb = [m == "harmonic_balance" for m in fr.method or []]
    if fr.harmonics is not None and any(by_hb):
        used, err = fr.harmonics[by_hb], fr.truncation_error[by_hb]
        span = f"{used.min()}" if used.min() == used.max() else f"{used.min()} to {used.max()}"
        print(f"  harmonics used {span}; estimated truncation error at most {float(err.max()):.2%}")
    for name in fr.outputs:
        mag = fr.magnitude(name)
        print(f"  {name} [{fr.unit_of(name)}]: |H| at {freqs[0]:g} Hz {mag[0]:.4g}")
        for pk in fr.peaks[name][:3]:
            z = "n/a" if pk.half_power_damping_ratio is None else f"{pk.half_power_damping_ratio:.3f}"
            pole = ""
            if pk.pole_frequency_hz is not None:
                pole = f"; pole {pk.pole_frequency_hz:.3f} Hz, zeta {pk.pole_damping_ratio:.3f}"
            print(f"    peak {pk.frequency_hz:.3f} Hz, |H| {pk.magnitude:.4g}, half-power zeta {z}{pole}")
    if fr.converged is not None and not fr.converged.any() and not failures:
        print(
            "error: no periodic answer at any frequency, so there is no response to report; try a smaller "
            "--amplitude, more --harmonics or --method auto, or the linear response (no --amplitude)",
            file=sys.stderr,
        )
        return EXIT_SOLVER
    return _failed_writes(failures)


def cmd_handling(args) -> int:
    """Roll gradients, lateral load transfer and the manoeuvre figures of a circuit (hisnet.analysis.handling)."""
    import math

    from hisnet import assemble
    from hisnet.analysis.handling import DEG_PER_G, report

    system = assemble(_load_circuit(args))
    if system.mech.roll_arm is None:
        print(
            f"error: {args.circuit}: the vehicle has no roll axis; give vehicle.body.cg_height and each corner's "
            "roll_centre_height and unsprung_cg_height",
            file=sys.stderr,
        )
        return EXIT_INPUT
    from hisnet.analysis.handling import handling_scenarios

    lateral = handling_scenarios(system.circuit)
    for name in args.scenario or ():  # each named one before any is run
        system.circuit.scenario(name)  # a located error for a name the file does not have
        if name not in lateral:
            raise InputError(
                f"{args.circuit}: --scenario {name}: the scenario has no lateral_acceleration, so it is no "
                f"handling manoeuvre (the file's: {', '.join(lateral) or 'none'})"
            )
    rep = report(system, scenarios=args.scenario, ramp=not args.no_ramp)
    if args.json:
        print(json.dumps(rep, indent=2))
        return EXIT_OK
    deg = 180.0 / math.pi
    print(
        f"centre of gravity at {rep['cg_height']:.3f} m, the roll axis under it at {rep['roll_axis_height']:.3f} m: "
        f"h' = {rep['roll_arm']:.3f} m"
    )
    print(
        f"roll stiffness without the weight moment: {rep['roll_stiffness'] * 1e-3:.2f} kN*m/rad on the tyres, "
        f"{rep['roll_stiffness_suspension'] * 1e-3:.2f} suspension only"
    )
    ramp = f", slow ramp {rep['ramp_gradient'] * DEG_PER_G:.3f}" if "ramp_gradient" in rep else ""
    print(f"roll gradient (deg/g) between 0.15 and 0.3 g: static {rep['static_secant_gradient'] * DEG_PER_G:.3f}{ramp}")
    print(
        f"roll gradient (deg/g) at 0 g: static {rep['static_gradient'] * DEG_PER_G:.3f}; closed form "
        f"m_s g h'/(K_phi - m_s g h') {rep['closed_form_gradient'] * DEG_PER_G:.3f} (K_phi on the tyres), "
        f"{rep['closed_form_gradient_rigid_tyres'] * DEG_PER_G:.3f} (suspension only)"
        + (
            f", {rep['closed_form_gradient_one_axle'] * DEG_PER_G:.3f} (with the tyres' share of the roll-centre "
            "transfer)"
            if rep["closed_form_gradient_one_axle"] is not None
            else ""
        )
    )
    ss = rep["steady_05g"]
    axles = ", ".join(f"{v * 1e-3:.3f} kN" for v in ss["axle_transfer"])
    print(
        f"steady 0.5 g: roll {ss['roll'] * deg:.3f} deg; load transfer per axle (front first) {axles}, front share "
        f"{100 * ss['front_share']:.1f} %; tyre moment {ss['tyre_moment'] * 1e-3:.3f} kN*m = m a_y h "
        f"{ss['m_ay_h'] * 1e-3:.3f} + weight shift {(ss['overturning_moment'] - ss['m_ay_h']) * 1e-3:.3f}"
    )
    if rep["manoeuvres"]:
        print(
            f"{'manoeuvre':<22} {'roll deg':>9} {'rate deg/s':>11} {'transfer kN':>12} {'front %':>8} "
            f"{'unloading':>10} {'corner':<12} {'lift':>4} {'chamber MPa':>14}"
        )
    for name, f in rep["manoeuvres"].items():
        if not f.get("success"):
            print(f"{name:<22} (the run failed)")
            continue
        worst = max(f["corners"], key=lambda c: f["corners"][c]["unloading"])
        lift = "yes" if any(v["lift_off"] for v in f["corners"].values()) else "no"
        ps = f["chamber_pressure"].values()
        pr = f"{min(p['min'] for p in ps) * 1e-6:.2f}-{max(p['max'] for p in ps) * 1e-6:.2f}" if ps else "-"
        transfer = max(f["axle_transfer_peak"], key=abs)
        print(
            f"{name:<22} {f['peak_roll'] * deg:9.3f} {f['peak_roll_rate'] * deg:11.2f} {transfer * 1e-3:12.3f} "
            f"{100 * f['front_share']:8.1f} {100 * f['corners'][worst]['unloading']:9.1f}% {worst:<12} {lift:>4} "
            f"{pr:>14}"
        )
    return EXIT_OK


# -- parser --------------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    from hisnet import __version__

    p = argparse.ArgumentParser(
        prog="hisnet",
        description="Hydraulically interconnected suspension simulator.",
        epilog="Exit codes: 0 success, 2 bad input, 3 solver failure, 130 interrupted.",
    )
    p.add_argument("--version", action="version", version=f"hisnet {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a scenario of a circuit file")
    r.add_argument("circuit", help="circuit YAML file")
    r.add_argument("--scenario", "-s", required=True, help="scenario name in the circuit file")
    r.add_argument("--out", "-o", help="directory for timeseries.csv and summary.json")
    r.add_argument("--plot", action="store_true", help="also write timeseries.png and timeseries.svg to --out")
    r.add_argument("--end-time", type=_seconds, help="override the scenario's end time, s (or e.g. '500 ms')")
    r.add_argument(
        "--method", choices=("CVODE", "Radau", "BDF", "LSODA"), help="integrator (default: the circuit's, else CVODE)"
    )
    r.add_argument(
        "--backend",
        choices=("auto", "numba", "numpy"),
        help="right-hand side: compiled (numba) or numpy (default: auto)",
    )
    r.add_argument("--rtol", type=_solver_value("rtol"), help="relative tolerance (1e-12 to 0.1)")
    r.add_argument(
        "--atol-scale",
        type=_solver_value("atol_scale"),
        help="absolute tolerance as a fraction of typical state sizes (1e-14 to 1)",
    )
    _add_set(r)
    r.add_argument("--quiet", "-q", action="store_true", help="print nothing but errors (and no progress bar)")
    r.add_argument(
        "--force",
        action="store_true",
        help="replace a run of another circuit or scenario already in --out (refused otherwise)",
    )
    r.set_defaults(func=cmd_run)

    sc = sub.add_parser("schema", help="print the JSON Schema of circuit files (for editors' YAML language servers)")
    sc.add_argument("--output", "-o", help="write it to this file, e.g. circuit.schema.json")
    sc.add_argument("--quiet", "-q", action="store_true", help="print nothing but errors")
    sc.set_defaults(func=cmd_schema)

    pl = sub.add_parser("plot", help="plot the time histories of one run, or compare several")
    pl.add_argument("run_dirs", nargs="+", metavar="RUN_DIR", help="directories written by `hisnet run --out`")
    pl.add_argument(
        "--channels",
        "-c",
        nargs="+",
        metavar="NAME",
        help="channel names or shell patterns, e.g. body.roll 'node.*_top.p' (default: the paper's layout)",
    )
    pl.add_argument(
        "--output",
        "-o",
        help="file (.png or .svg) or stem (both formats); default RUN_DIR/timeseries, or ./comparison for several runs",
    )
    pl.add_argument("--format", nargs="+", choices=("png", "svg"), help="formats for a stem (default: png svg)")
    pl.add_argument("--angle-unit", choices=("rad", "deg"), default="rad", help="unit of angles (default rad)")
    pl.add_argument(
        "--labels",
        nargs="+",
        metavar="NAME",
        help="legend name of each run (default: circuit / scenario, and the --set overrides where runs share those)",
    )
    pl.add_argument(
        "--time",
        nargs=2,
        type=_finite,
        metavar=("START", "END"),
        help="time range to show, s (default: the response, from just before the first input until it has settled)",
    )
    pl.add_argument("--title", help="figure title")
    pl.add_argument("--quiet", "-q", action="store_true", help="print nothing but errors")
    pl.set_defaults(func=cmd_plot)

    d = sub.add_parser("draw", help="draw a circuit's hydraulic network")
    d.add_argument("circuit", help="circuit YAML file")
    d.add_argument("--output", "-o", help="image file, .png or .svg (default: CIRCUIT-circuit.png here)")
    d.add_argument("--quiet", "-q", action="store_true", help="print nothing but errors")
    _add_set(d)
    d.set_defaults(func=cmd_draw)

    c = sub.add_parser("check", help="check a circuit file and print its assembled structure")
    c.add_argument("circuit", help="circuit YAML file")
    c.add_argument("--json", action="store_true", help="print the structure as JSON (SI units)")
    _add_set(c)
    c.set_defaults(func=cmd_check)

    mo = sub.add_parser("modes", help="linear modes at static equilibrium: frequency, damping ratio, label")
    mo.add_argument("circuit", help="circuit YAML file")
    mo.add_argument("--json", action="store_true", help="a JSON list of {label, frequency_hz, damping_ratio, ...}")
    mo.add_argument("--all", action="store_true", help="also the overdamped (real) modes")
    _add_set(mo)
    mo.set_defaults(func=cmd_modes)

    an = sub.add_parser("analyze", help="run a scenario (or read a run) and fit its effective stiffness and damping")
    an.add_argument("circuit", nargs="?", help="circuit YAML file (not needed with --run)")
    an.add_argument("--scenario", "-s", help="scenario name in the circuit file")
    an.add_argument("--run", metavar="RUN_DIR", help="analyse a run saved by `hisnet run --out` instead of running")
    an.add_argument("--mode", choices=("bounce", "roll", "pitch", "warp"), help="default: the scenario's load")
    an.add_argument(
        "--window",
        metavar="START:END",
        help="fit window in s (default: from the first peak after the inputs end, to the end; the paper: 1.0:)",
    )
    an.add_argument(
        "--relative-to-axle", action="store_true", help="fit the body's motion relative to its wheels, not the total"
    )
    an.add_argument("--json", action="store_true", help="print {mode, natural_frequency_hz, damping_ratio, ...}")
    _add_set(an)
    an.set_defaults(func=cmd_analyze)

    st = sub.add_parser("stiffness", help="static bounce, roll, pitch and warp stiffness, with and without tyres")
    st.add_argument("circuit", help="circuit YAML file")
    st.add_argument("--json", action="store_true", help='print {"roll": {"value", "unit", "suspension_only"}, ...}')
    _add_set(st)
    st.set_defaults(func=cmd_stiffness)
    la = sub.add_parser("layouts", help="enumerate, classify and rank the HIS layouts of a base circuit's cylinders")
    la.add_argument("base", help="circuit file whose vehicle, cylinders, accumulator, valves and pipes are used")
    la.add_argument(
        "--max-circuits", "-k", type=_whole(1), default=2, help="at most this many fluid circuits (default 2)"
    )
    la.add_argument("--front-rear", action="store_true", help="also count front/rear mirror images as the same")
    la.add_argument("--allow-open", action="store_true", help="let chambers vent to a reservoir (plain dampers)")
    la.add_argument("--rank", metavar="MODE:max|min,...", help="order by targets, e.g. roll:max,pitch:max,warp:min")
    la.add_argument("--tyres", action="store_true", help="rank on the stiffness on the tyres, not wheels held")
    la.add_argument("--top", type=_whole(0), default=10, help="rows to print (default 10)")
    la.add_argument("--out", "-o", help="directory for layouts.csv and circuits/<id>.yaml")
    la.add_argument(
        "--files", type=_whole(0), help="write circuit files for the first N rows only (default all; needs --out)"
    )
    la.set_defaults(func=cmd_layouts)

    cp = sub.add_parser(
        "compare",
        help="compare circuit files side by side: a transient scenario, the frequency response, ride and handling",
    )
    cp.add_argument("circuits", nargs="+", metavar="CIRCUIT", help="circuit files, e.g. circuits/layouts/*.yaml")
    cp.add_argument("--scenario", "-s", help="a transient scenario to run, present in every file (peaks of the run)")
    cp.add_argument(
        "--end-time", type=_seconds, help="override the end time of --scenario and --ride, s (or e.g. '500 ms')"
    )
    cp.add_argument(
        "--frf",
        metavar="INPUT:OUTPUT",
        help="the linear frequency response, e.g. roll_moment:body.roll (`hisnet frf`): peak gain and its frequency",
    )
    cp.add_argument("--frequencies", "-f", help="START:STOP:N in Hz, log-spaced, for --frf (default 0.1:30:400)")
    cp.add_argument(
        "--ride",
        metavar="SCENARIO",
        help="a road scenario to run (`hisnet ride`): ISO 2631-1 weighted RMS seat, bounce and roll acceleration, "
        "RMS suspension travel and dynamic tyre load (the largest corner); a file without it is marked n/a",
    )
    cp.add_argument("--skip", type=_skip_seconds, help="seconds of the --ride run left out at the start (default 1)")
    cp.add_argument(
        "--handling",
        action="store_true",
        help="static roll gradient (deg/g) and the front share of the lateral load transfer at 0.5 g "
        "(`hisnet handling`)",
    )
    cp.add_argument("--out", "-o", help="directory for compare.csv and compare_<merit>.png (and compare_frf.png)")
    cp.add_argument("--no-stiffness", action="store_true", help="skip the static stiffnesses")
    cp.set_defaults(func=cmd_compare)

    fr = sub.add_parser("frf", help="frequency response from an input to outputs, linear or at an input amplitude")
    fr.add_argument("circuit", help="circuit YAML file")
    fr.add_argument("--input", "-i", default="roll_moment", help="input name (default roll_moment); see docs")
    fr.add_argument("--output", "-o", nargs="+", help="output channels or patterns (default: the body's motion)")
    fr.add_argument("--amplitude", "-a", help="input amplitude with its unit, e.g. '20 kN*m' (default: linear)")
    fr.add_argument(
        "--frequencies", "-f", help="START:STOP:N in Hz, log-spaced (default 0.1:30:400; 0.3:20:40 with --amplitude)"
    )
    fr.add_argument(
        "--harmonics",
        type=_whole(1, 48),  # frequency.MAX_HARMONICS less the TRUNCATION_STEP its check adds
        help="harmonics of the harmonic balance of --amplitude (1 to 48, default 3)",
    )
    fr.add_argument(
        "--method",
        choices=("auto", "harmonic_balance", "time_domain"),
        help="how the response at --amplitude is found: the harmonic balance, the periodic steady state of an "
        "integration (slower, exact to its tolerance), or auto (the default): the balance, and the integration "
        "where the balance has no answer",
    )
    fr.add_argument("--json", action="store_true", help="print the response as JSON (magnitude, phase in deg)")
    fr.add_argument("--csv", help="write frequency, |H| and phase per output to this CSV file")
    fr.add_argument("--plot", help="write a Bode plot to this file (.png or .svg)")
    _add_set(fr)
    fr.set_defaults(func=cmd_frf)
    rd = sub.add_parser("ride", help="ISO 2631-1 comfort, dynamic tyre loads and suspension travel of a saved run")
    rd.add_argument("run_dir", help="a run saved by `hisnet run --out`")
    rd.add_argument(
        "--skip", type=_skip_seconds, default=1.0, help="seconds left out at the start (the transient), default 1"
    )
    rd.add_argument("--json", action="store_true", help="print the figures as JSON (SI units)")
    rd.add_argument("--plot", action="store_true", help="write ride_spectra.png (PSDs and weighted spectra)")
    rd.set_defaults(func=cmd_ride)
    hd = sub.add_parser("handling", help="roll gradient, lateral load transfer and manoeuvre peaks of a circuit")
    hd.add_argument("circuit", help="circuit YAML file (its body declares cg_height)")
    hd.add_argument("--scenario", "-s", action="append", help="a lateral-acceleration scenario (default: all)")
    hd.add_argument("--no-ramp", action="store_true", help="leave out the slow ramp's roll gradient (a 10 s run)")
    hd.add_argument(
        "--set",
        action="append",
        metavar="PATH=VALUE",
        help="override a value of the circuit file (repeatable); springs alone: --set cylinders= --set nodes= "
        "--set edges=",
    )
    hd.add_argument("--json", action="store_true", help="print the figures as JSON (SI units)")
    hd.set_defaults(func=cmd_handling)
    from hisnet.studies import add_parser as _add_sweep

    _add_sweep(sub)
    return p


class _NoteHandler:
    """Prints the ``hisnet`` logger's records to stderr as ``note: ...`` (the solver's and the
    compiler's notes); installed for one command."""

    def __init__(self, quiet: bool):
        import logging

        class Handler(logging.Handler):
            def emit(self, record):
                try:
                    print(f"note: {record.getMessage()}", file=sys.stderr)
                except Exception:  # pragma: no cover - never let a note break a run
                    self.handleError(record)

        self.logger = logging.getLogger("hisnet")
        self.handler = Handler(logging.WARNING if quiet else logging.INFO)
        self.level = self.logger.level

    def __enter__(self):
        self.logger.addHandler(self.handler)
        self.propagate, self.logger.propagate = self.logger.propagate, False  # printed here, once
        self.logger.setLevel(self.handler.level)
        return self

    def __exit__(self, *exc):
        self.logger.removeHandler(self.handler)
        self.logger.setLevel(self.level)
        self.logger.propagate = self.propagate
        return False


def main(argv: list[str] | None = None) -> int:
    import warnings

    from hisnet.errors import CircuitError, HisnetError, HisnetWarning

    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # argparse refused an argument (2), or printed --help/--version (0)
        return exc.code if isinstance(exc.code, int) else EXIT_INPUT
    _sigterm_as_interrupt()
    try:
        with warnings.catch_warnings(), _NoteHandler(bool(getattr(args, "quiet", False))):
            # the commands print hisnet's warnings themselves, located and once: Python's copies are silenced
            warnings.simplefilter("ignore", HisnetWarning)
            return args.func(args)
    except CircuitError as exc:
        print(str(exc), file=sys.stderr)
        return EXIT_INPUT
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except HisnetError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_SOLVER
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPT
    except BrokenPipeError:  # output piped into a reader that stopped (e.g. `| head`)
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
