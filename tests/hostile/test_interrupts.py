"""Interrupts, races and finished work: SIGTERM ends a run as Ctrl-C does, an interrupt after the
integration never loses its results, an unfinished run never replaces a complete one, a folder
is written by one run at a time, and a sweep's workers die with their parent."""

from __future__ import annotations

import contextlib
import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import hisnet
from hisnet.errors import OutputError
from hisnet.faces import cli
from hisnet.results import Result, run_lock

from .corpus import SMALL

ROOT = Path(__file__).resolve().parents[2]


def _main(argv) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(argv)
    return rc, out.getvalue() + err.getvalue()


def test_an_interrupt_while_the_results_are_written_keeps_them_whole(tmp_path, monkeypatch):
    """Ctrl-C after the integration has finished, while the files are written: the files are
    complete (every sample to the end time) and the exit code says interrupted."""
    write = Result._write

    def interrupted_write(self, d):
        os.kill(os.getpid(), signal.SIGINT)  # arrives in the middle of writing
        write(self, d)

    monkeypatch.setattr(Result, "_write", interrupted_write)
    rc, text = _main(["run", str(SMALL), "-s", "roll", "--quiet", "--out", str(tmp_path / "out")])
    assert rc == cli.EXIT_INTERRUPT, text
    r = Result.load(tmp_path / "out")
    assert r.solver["status"] == "success"
    assert r.time[-1] == pytest.approx(0.05)
    assert len(r.time) == 51  # 1 ms samples over 0.05 s


@pytest.mark.parametrize("mishap", ["folder replaced by a file", "disk full"])
def test_a_folder_that_fails_after_the_run_loses_nothing(tmp_path, monkeypatch, mishap):
    """The output folder passed the checks before the run, then became unwritable while it ran
    (removed and replaced by a file, or its disk full): the computed run goes to a new temporary
    folder, the message says why and where, and the exit code is 2."""
    import errno
    import re
    import shutil

    from hisnet.run import solve

    out = tmp_path / "out"
    simulate = solve.simulate
    write = Result._write
    calls = []

    def simulate_then_mishap(*args, **kwargs):
        result = simulate(*args, **kwargs)
        if mishap == "folder replaced by a file":
            shutil.rmtree(out)
            out.write_text("not a folder")
        return result

    def write_once_full(self, d):
        calls.append(d)
        if len(calls) == 1:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        write(self, d)

    monkeypatch.setattr(solve, "simulate", simulate_then_mishap)
    if mishap == "disk full":
        monkeypatch.setattr(Result, "_write", write_once_full)
    rc, text = _main(["run", str(SMALL), "-s", "roll", "--quiet", "--out", str(out)])
    assert rc == cli.EXIT_INPUT, text
    assert "Traceback" not in text
    found = re.search(r"the results were written to (\S+) instead", text)
    assert found, text
    rescued = Path(found.group(1))
    try:
        r = Result.load(rescued)
        assert r.solver["status"] == "success"
        assert len(r.time) == 51 and r.time[-1] == pytest.approx(0.05)
    finally:
        shutil.rmtree(rescued, ignore_errors=True)


def test_an_unfinished_run_never_replaces_a_complete_one(tmp_path):
    system = hisnet.assemble(hisnet.load(SMALL))
    complete = hisnet.simulate(system, "roll")
    assert complete.solver["status"] == "success"
    complete.save(tmp_path / "run")
    partial = Result(
        complete.time[:10],
        {k: v[:10] for k, v in complete.channels.items()},
        complete.units,
        dict(complete.solver, status="interrupted", success=False),
        dict(complete.meta),
    )
    went = partial.save(tmp_path / "run")
    assert went == tmp_path / "run.partial"
    assert len(Result.load(tmp_path / "run").time) == len(complete.time)
    assert len(Result.load(went).time) == 10
    partial.save(tmp_path / "run", overwrite=True)  # --force replaces it
    assert len(Result.load(tmp_path / "run").time) == 10


def test_a_folder_is_written_by_one_run_at_a_time(tmp_path):
    """A live process holding the folder's lock: a run into it is refused, naming the process;
    a lock left by a process that is gone is taken over."""
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time; from hisnet.results import run_lock\n"
            "with run_lock(sys.argv[1]):\n    print('held', flush=True); time.sleep(30)",
            str(tmp_path / "out"),
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        rc, text = _main(["run", str(SMALL), "-s", "roll", "--quiet", "--out", str(tmp_path / "out")])
        assert rc == cli.EXIT_INPUT and f"process {holder.pid}" in text, text
        with pytest.raises(OutputError, match="another run"):
            with run_lock(tmp_path / "out"):
                pass
    finally:
        holder.kill()
        holder.wait()
    with run_lock(tmp_path / "out"):  # the holder is gone: its lock is stale
        assert (tmp_path / "out" / ".hisnet.lock").read_text().split()[0] == str(os.getpid())
    assert not (tmp_path / "out" / ".hisnet.lock").exists()


def test_sigterm_ends_a_run_as_ctrl_c_does(tmp_path):
    """SIGTERM during the integration: exit 130 and the results up to then are written."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "hisnet",
            "run",
            str(SMALL),
            "-s",
            "roll",
            "--end-time",
            "30",
            "--quiet",
            "--out",
            str(tmp_path / "out"),
        ],
        cwd=ROOT,
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    lock = tmp_path / "out" / ".hisnet.lock"
    deadline = time.monotonic() + 60
    while not lock.exists() and time.monotonic() < deadline:  # the lock is taken just before the run
        time.sleep(0.1)
    time.sleep(4.0)  # into the integration
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == cli.EXIT_INTERRUPT, err
    r = Result.load(tmp_path / "out")
    assert r.solver["status"] == "interrupted" and 0 < r.time[-1] < 30
    assert not lock.exists()


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(x) for x in text.split()]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie is dead
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="reads /proc")
def test_sweep_workers_die_with_their_parent(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(
        f"circuit: {SMALL}\nscenario: roll\nend_time: 60 s\n"
        "parameters:\n  nodes.acc.precharge_pressure: [0.4 MPa, 0.5 MPa]\nfigures: [{peak: body.roll}]\n"
    )
    parent = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "hisnet",
            "sweep",
            str(study),
            "--out",
            str(tmp_path / "out"),
            "--workers",
            "2",
            "--quiet",
        ],
        cwd=ROOT,
        stderr=subprocess.DEVNULL,
        env=dict(os.environ, NUMBA_NUM_THREADS="1"),
    )
    try:
        deadline = time.monotonic() + 60
        workers: list[int] = []
        while time.monotonic() < deadline:
            workers = [c for c in _children(parent.pid) if "multiprocessing" in Path(f"/proc/{c}/cmdline").read_text()]
            if len(workers) >= 1:
                break
            time.sleep(0.2)
        assert workers, "no worker started"
        time.sleep(1.0)
        parent.kill()  # SIGKILL: no handler of the parent runs
        parent.wait()
        deadline = time.monotonic() + 10
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not any(_alive(w) for w in workers)
    finally:
        parent.kill()
        for w in _children(parent.pid):
            os.kill(w, signal.SIGKILL)
