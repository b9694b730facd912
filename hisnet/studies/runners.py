"""Running a study's variants: on local processes or on a Dask cluster, resumable, interruptible."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from hisnet.errors import HisnetError

from .study import Study, Variant
from .table import ResultsTable, _prepare_folder, table_row
from .variant import Task, _one_line, run_variant

SCHEDULER_TIMEOUT = "10s"  # to connect to a Dask scheduler


# -- execution -----------------------------------------------------------------------------------
@dataclass
class SweepReport:
    """What :func:`run_study` did."""

    total: int
    skipped: int  # already in results.csv
    ran: int  # finished now (success or failed)
    failed: int  # of all rows, now and before
    partial: int  # rows whose run succeeded but some figure could not be computed
    lost: list[str]  # variant ids that could not run (a worker died): no row, re-run to resume
    lost_reason: str
    interrupted: bool
    wall_s: float
    executor: str
    table: ResultsTable

    @property
    def complete(self) -> bool:
        return not self.lost and not self.interrupted and len(self.table.rows) >= self.total


def run_study(
    study: Study,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    on_start: Callable[[int, int], None] | None = None,
    on_finish: Callable[[Variant, dict], None] | None = None,
) -> SweepReport:
    """Run every variant of ``study`` not yet in ``out/results.csv``, appending rows as they
    finish. ``workers``: local processes (default ``os.cpu_count()``); ``scheduler``: the
    address of a Dask scheduler instead (raises :class:`SchedulerError` if it cannot be used).
    ``on_start(total, skipped)`` is called once the folder is read, ``on_finish(variant, row)``
    after each row is written (progress). A Ctrl-C stops the workers and returns with
    ``interrupted`` set."""
    client = _dask_client(scheduler) if scheduler else None
    try:
        table = _prepare_folder(study, Path(out))
        done = table.done()
        pending = [v for v in study.variants if v.id not in done]
        if on_start is not None:
            on_start(len(study.variants), len(study.variants) - len(pending))
        tasks = [
            Task(
                study.circuit_text,
                study.circuit_file,
                study.scenario,
                study.end_time,
                v.overrides(study.parameters),
                study.figures,
                v.index,
                v.id,
            )
            for v in pending
        ]
        by_id = {v.id: v for v in pending}
        if client is not None:
            executor = f"the Dask cluster at {scheduler}"
            outcomes = _run_dask(tasks, client)
        else:
            n = max(1, min(workers or os.cpu_count() or 1, len(tasks) or 1))
            executor = f"{n} local worker process{'es' if n > 1 else ''}"
            outcomes = _run_local(tasks, n)
        t0 = time.perf_counter()
        lost: list[str] = []
        lost_reason = ""
        ran = 0
        interrupted = False
        try:
            for task, outcome in outcomes:
                if isinstance(outcome, BaseException):
                    lost.append(task.id)
                    lost_reason = lost_reason or _one_line(f"{type(outcome).__name__}: {outcome}")
                    continue
                if outcome["status"] == "interrupted":
                    interrupted = True
                    continue
                row = table_row(study, by_id[task.id], outcome)
                table.append(row)
                ran += 1
                if on_finish is not None:
                    on_finish(by_id[task.id], row)
        except KeyboardInterrupt:
            interrupted = True
        finally:
            outcomes.close()  # stops the workers if the loop ended early
    finally:
        if client is not None:
            client.close()
    failed = sum(1 for row in table.rows if row["status"] == "failed")
    partial = sum(1 for row in table.rows if row["status"] == "partial")
    return SweepReport(
        len(study.variants),
        len(study.variants) - len(pending),
        ran,
        failed,
        partial,
        lost,
        lost_reason,
        interrupted,
        time.perf_counter() - t0,
        executor,
        table,
    )


def _run_local(tasks: list[Task], workers: int) -> Iterator[tuple[Task, dict | BaseException]]:
    """Run ``tasks`` on ``workers`` spawned processes; yields (task, outcome) as each finishes.
    On Ctrl-C (the workers ignore it) the worker processes are terminated."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    if not tasks:
        return
    pool = ProcessPoolExecutor(
        workers, mp_context=multiprocessing.get_context("spawn"), initializer=_ignore_sigint, initargs=(os.getpid(),)
    )
    try:
        futures = {pool.submit(run_variant, t): t for t in tasks}
        for fut in as_completed(futures):
            try:
                yield futures[fut], fut.result()
            except Exception as exc:  # the worker process died (BrokenProcessPool)
                yield futures[fut], exc
    except BaseException:
        for proc in list(getattr(pool, "_processes", {}).values()):  # our own workers, by handle
            proc.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _ignore_sigint(parent: int | None = None) -> None:
    """Workers leave Ctrl-C to the parent, which stops them, and die with their parent (process id
    ``parent``, given by the parent itself: a worker still importing when its parent is killed
    would otherwise take its new parent, init, for its own): a watcher thread ends the worker
    within a second of its parent id changing, so a SIGKILLed sweep leaves no worker running.
    (Linux's PR_SET_PDEATHSIG is not used: it follows the parent *thread* that started the worker.)"""
    import os
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent is None:
        parent = os.getppid()
    if os.getppid() != parent:
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="hisnet-parent-watch", daemon=True).start()


class SchedulerError(HisnetError):
    """The Dask scheduler cannot be used (dask.distributed missing, or the address unreachable)."""


def _dask_client(address: str):
    try:
        from distributed import Client
    except ImportError:
        raise SchedulerError("--scheduler needs dask.distributed: pip install 'hisnet[distributed]'") from None
    try:
        return Client(address, timeout=SCHEDULER_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as exc:
        raise SchedulerError(f"cannot reach the Dask scheduler at {address}: {exc}") from None


def _run_dask(tasks: list[Task], client) -> Iterator[tuple[Task, dict | BaseException]]:
    """Run ``tasks`` on a Dask cluster; yields (task, outcome) as each finishes."""
    from distributed import as_completed

    if not tasks:
        return
    futures = {}
    for t in tasks:
        fut = client.submit(run_variant, t, key=f"hisnet-variant-{t.id}", pure=False)
        futures[fut.key] = (fut, t)
    try:
        for fut in as_completed([f for f, _ in futures.values()]):
            task = futures[fut.key][1]
            try:
                yield task, fut.result()
            except Exception as exc:  # a worker died (KilledWorker) or the cluster went away
                yield task, exc
    except BaseException:
        client.cancel([f for f, _ in futures.values()])
        raise
