"""``hisnet sweep``: the command line of a study, with its progress."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from .effects import format_sensitivity, write_sensitivity
from .runners import SchedulerError, run_study
from .study import RESULTS_CSV, Variant, load_study


# -- command line --------------------------------------------------------------------------------
class SweepProgress:
    """Progress over variants on ``stream``: on a terminal one line redrawn in place, otherwise
    one line per finished variant; with the estimated time left (from the rate so far)."""

    def __init__(self, total: int, skipped: int, stream, clock=time.monotonic):
        self.total, self.skipped = total, skipped
        self.stream = stream
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.clock = clock
        self.start = clock()
        self.ran = 0
        self.failed = 0

    def __call__(self, variant: Variant, row: dict[str, str]) -> None:
        self.ran += 1
        self.failed += row["status"] == "failed"
        wall = self.clock() - self.start
        left = self.total - self.skipped - self.ran
        eta = wall / self.ran * left
        done = self.skipped + self.ran
        text = (
            f"{done}/{self.total} variants ({self.failed} failed), elapsed {_hms(wall)}, "
            f"eta {_hms(eta) if left else '0s'}"
        )
        if self.tty:
            bar = "#" * int(round(24 * done / self.total))
            print(f"\r  [{bar:<24}] {text}   ", end="", file=self.stream, flush=True)
        else:
            status = {"failed": "FAILED", "partial": "succeeded, some figures missing,"}.get(
                row["status"], row["status"]
            )
            print(
                f"  variant {variant.index} ({variant.id}) {status} in {float(row['wall_s']):.1f} s; {text}",
                file=self.stream,
                flush=True,
            )

    def close(self) -> None:
        if self.tty and self.ran:
            print(file=self.stream)


def _hms(s: float) -> str:
    s = int(round(s))
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s // 3600}h{s % 3600 // 60:02d}m"


def add_parser(sub) -> None:
    """Add the ``sweep`` subcommand to the ``hisnet`` parser's subparsers ``sub``."""
    s = sub.add_parser(
        "sweep",
        help="run a parameter study: every variant of a study file, in parallel, into one CSV table",
        description="Run every variant of a study file (see hisnet/studies/__init__.py for the format) and write "
        "DIR/results.csv, DIR/sensitivity.png and DIR/tornado.png. Re-running into the same DIR resumes.",
    )
    s.add_argument("study", help="study YAML file")
    s.add_argument("--out", "-o", required=True, metavar="DIR", help="folder for results.csv and the figures")
    s.add_argument("--workers", "-j", type=int, metavar="N", help="local worker processes (default: all cores)")
    s.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask cluster instead")
    s.add_argument("--quiet", "-q", action="store_true", help="print nothing but warnings and errors")
    s.set_defaults(func=cmd_sweep)


def cmd_sweep(args) -> int:
    """``hisnet sweep``: see the module docstring for the exit codes."""
    from hisnet.errors import EXIT_INPUT, EXIT_INTERRUPT, EXIT_OK, EXIT_SOLVER, InputError

    if args.workers is not None and not 1 <= args.workers <= max(64, 4 * (os.cpu_count() or 1)):
        raise InputError(f"--workers must be from 1 to {max(64, 4 * (os.cpu_count() or 1))}")
    from hisnet.errors import OutputError
    from hisnet.results import check_writable

    try:
        check_writable(args.out, folder=True)
    except OutputError as exc:
        raise InputError(str(exc)) from None
    if args.workers is not None and args.scheduler:
        raise InputError("--workers is for local runs: a Dask cluster has its own workers")
    study = load_study(args.study)
    for w in study.warnings:
        print(f"warning: {w}", file=sys.stderr)
    out = Path(args.out)
    progress: SweepProgress | None = None

    def on_start(total: int, skipped: int) -> None:
        nonlocal progress
        if args.quiet:
            return
        before = f", {skipped} already in {out / RESULTS_CSV}" if skipped else ""
        print(
            f"{study.circuit_name} / {study.scenario}: {total} variants ({study.design.replace('_', ' ')}) "
            f"of {len(study.parameters)} parameters{before}",
            file=sys.stderr,
        )
        progress = SweepProgress(total, skipped, sys.stderr)

    try:
        report = run_study(
            study, out, args.workers, args.scheduler, on_start, lambda v, row: progress and progress(v, row)
        )
    except SchedulerError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    finally:
        if progress is not None:
            progress.close()
    results, written = write_sensitivity(study, report.table.rows, out)
    if not args.quiet:
        print(
            f"{study.circuit_name} / {study.scenario}: {report.ran} variants run in {report.wall_s:.1f} s on "
            f"{report.executor}, {report.skipped} done before; {report.failed} of {len(report.table.rows)} failed"
        )
        print(f"  wrote {', '.join(str(p) for p in [report.table.path, *written])}")
        if results:
            print("sensitivity: change of each figure across each parameter's range (linear least-squares fit)")
            print(format_sensitivity(results, study.parameters))
    if report.failed:
        print(
            f"warning: {report.failed} of {len(report.table.rows)} variants failed: see the failure column of "
            f"{report.table.path}",
            file=sys.stderr,
        )
    if report.partial:
        print(
            f"warning: {report.partial} variants ran but some of their figures could not be computed: see the "
            f"failure column of {report.table.path}",
            file=sys.stderr,
        )
    if report.interrupted:
        print(
            f"interrupted: {len(report.table.rows)} rows are in {report.table.path}; re-run to resume", file=sys.stderr
        )
        return EXIT_INTERRUPT
    if report.lost:
        print(
            f"error: {len(report.lost)} variants could not run ({report.lost_reason}); re-run to resume them",
            file=sys.stderr,
        )
        return EXIT_SOLVER
    if report.table.rows and report.failed == len(report.table.rows):
        print("error: no variant succeeded", file=sys.stderr)
        return EXIT_SOLVER
    return EXIT_OK
