"""Failures lose nothing: a diverging run stops with the state, time and YAML line and keeps its
samples; an interrupted run keeps and says so; an output folder never mixes two runs."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

import hisnet
from hisnet.assembly import compiled
from hisnet.errors import OutputError
from hisnet.faces.cli import EXIT_INPUT, EXIT_INTERRUPT, EXIT_OK, EXIT_SOLVER, main
from hisnet.results import Result
from hisnet.run.solve import SolverOptions

END = "0.04"


def run_cli(*argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def system(halfcar_path):
    return hisnet.assemble(hisnet.load(halfcar_path))


def _patch_rates(monkeypatch, hook):
    """Pass every right-hand side through ``hook(index, t, dy)`` (``index(name)``: where a state
    lives in ``dy``) on both backends: the numpy ``System.rhs`` and the compiled kernel, as scipy's
    methods call it and in CVODE's state order."""
    original = hisnet.System.rhs

    def rhs(self, t, y, *args, **kwargs):
        return hook(self.index, t, original(self, t, y, *args, **kwargs))

    monkeypatch.setattr(hisnet.System, "rhs", rhs)
    if not compiled.available():
        return
    kernel_rhs = compiled.CompiledRHS.rhs
    ordered_rhs = compiled.OrderedRHS.rhs_into

    def rhs_compiled(self, t, y, *args, **kwargs):
        return hook(self.index_of, t, kernel_rhs(self, t, y, *args, **kwargs))

    def rhs_ordered(self, t, ycv, out, *args, **kwargs):
        ordered_rhs(self, t, ycv, out, *args, **kwargs)
        where = np.argsort(self.perm)
        hook(lambda name: where[self.base.index_of(name)], t, out)
        return bool(np.isfinite(out).all())

    monkeypatch.setattr(compiled.CompiledRHS, "rhs", rhs_compiled)
    monkeypatch.setattr(compiled.OrderedRHS, "rhs_into", rhs_ordered)


def _poison(monkeypatch, after: float, node: str = "node.right_bottom.m", value=np.nan):
    """Make the rate of one pressure state non-finite from time ``after`` on."""

    def hook(index, t, dy):
        if t > after:
            dy[index(node)] = value
        return dy

    _patch_rates(monkeypatch, hook)


BACKENDS = ["numpy", pytest.param("numba", marks=pytest.mark.skipif(not compiled.available(), reason="no numba"))]
#: the rates are patched in Python, so CVODE calls them through scikit-sundae's Python callbacks
#: (its direct C callbacks, hisnet.run.native, have their own failure tests in tests/unit/test_native.py)
PY = {"callbacks": "python"}


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("method", ["CVODE", "Radau"])
def test_a_diverging_state_stops_the_run_with_its_name_time_and_line(system, monkeypatch, method, backend):
    _poison(monkeypatch, 0.02)
    sc = system.circuit.scenario("roll_50kNm")
    sc.end_time = float(END)
    r = hisnet.simulate(system, sc, SolverOptions(method=method, backend=backend, **PY))
    assert r.solver["status"] == "failed" and not r.success
    msg = r.solver["message"]
    assert "node.right_bottom.m" in msg
    t_fail = float(msg.split(" at t = ")[1].split(" s")[0])
    assert 0.02 <= t_fail < 0.021
    assert "nodes.right_bottom, " in msg and "halfcar.yaml:" in msg  # where the node is declared
    # the samples up to the failure are kept, and every one is finite
    assert 0.015 < r.time[-1] <= t_fail
    for name in r.channels:
        assert np.all(np.isfinite(r[name])), name


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_non_finite_start_is_refused_before_the_first_step(system, monkeypatch, backend):
    _poison(monkeypatch, -1.0, "node.acc1.m", np.inf)
    r = hisnet.simulate(system, system.circuit.scenario("roll_50kNm"), SolverOptions(backend=backend, **PY))
    assert r.solver["status"] == "failed"
    assert r.solver["message"].startswith("the initial state is not finite: the rate of state node.acc1.m became inf")
    assert len(r.time) == 1 and r.solver["t_reached"] == 0.0


#: where the rates fail: (after which time, the run's end time, the earliest last sample: a step
#: that fails may have started well before the time)
FAILURES = {
    "inside a step": (0.01, float(END), 0.0),
    # the first evaluation past the pulse's start: scipy's Radau makes it in its constructor (the
    # initial step's trial), outside any step; the segment before ends there
    "as a segment starts": (0.1, 0.2, 0.1),
}


@pytest.mark.parametrize("where", FAILURES)
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("method", ["CVODE", "Radau"])
def test_an_exception_in_the_rates_is_a_failure_not_a_crash(system, monkeypatch, method, backend, where):
    t_fail, end, earliest = FAILURES[where]

    def hook(index, t, dy):
        if t > t_fail:
            raise FloatingPointError("overflow in a family")
        return dy

    _patch_rates(monkeypatch, hook)
    sc = system.circuit.scenario("roll_50kNm")
    sc.end_time = end
    r = hisnet.simulate(system, sc, SolverOptions(method=method, backend=backend, **PY))
    assert r.solver["status"] == "failed", r.solver
    assert "FloatingPointError: overflow in a family" in r.solver["message"]
    assert earliest - 1e-9 <= r.time[-1] <= t_fail + 1e-4 and r.solver["t_reached"] == r.time[-1]


def test_cli_failure_writes_the_results_up_to_the_failure(halfcar_path, tmp_path, monkeypatch):
    _poison(monkeypatch, 0.02)
    out = tmp_path / "failed"
    code, _, err = run_cli(
        "run", halfcar_path, "-s", "roll_50kNm", "--end-time", END, "-o", out, "-q", "--set", "solver.callbacks=python"
    )
    assert code == EXIT_SOLVER
    assert "error: the rate of state node.right_bottom.m became nan (state 2e+06) at t = 0.02" in err
    assert "results up to t = " in err and str(out) in err
    back = Result.load(out)
    assert back.solver["status"] == "failed" and back.time[-1] < 0.021
    assert not list(out.glob(".*.tmp"))  # no temporary file is left behind


def test_cli_interrupt_writes_what_it_computed_and_says_so(halfcar_path, tmp_path, monkeypatch):
    def hook(index, t, dy):
        if t > 0.015:
            raise KeyboardInterrupt
        return dy

    _patch_rates(monkeypatch, hook)
    out = tmp_path / "stopped"
    code, _, err = run_cli(
        "run", halfcar_path, "-s", "roll_50kNm", "--end-time", END, "-o", out, "-q", "--set", "solver.callbacks=python"
    )
    assert code == EXIT_INTERRUPT
    assert "interrupted: interrupted by the user at t = 0.01" in err and f"results up to then are in {out}" in err
    back = Result.load(out)
    assert back.solver["status"] == "interrupted" and 0.01 < back.time[-1] <= 0.0151


def test_output_folder_never_mixes_two_runs(halfcar_path, tmp_path):
    out = tmp_path / "runs"
    assert run_cli("run", halfcar_path, "-s", "roll_50kNm", "--end-time", "0.01", "-o", out, "--plot", "-q")[0] == 0
    first = json.loads((out / "summary.json").read_text())["meta"]["run_id"]
    assert (out / "timeseries.png").exists()
    # the same circuit and scenario again: a re-run replaces the earlier one whole, its plots too
    code, _, err = run_cli("run", halfcar_path, "-s", "roll_50kNm", "--end-time", "0.005", "-o", out, "-q")
    assert code == EXIT_OK, err
    second = json.loads((out / "summary.json").read_text())["meta"]
    assert second["run_id"] != first and second["end_time_override"] == 0.005
    assert not (out / "timeseries.png").exists()
    # another circuit into the same folder: refused before it runs, nothing touched
    other = tmp_path / "other.yaml"
    other.write_text(halfcar_path.read_text().replace("name: halfcar", "name: halfcar_b"))
    code, _, err = run_cli("run", other, "-s", "roll_50kNm", "--end-time", "0.005", "-o", out, "-q")
    assert code == EXIT_INPUT
    assert f"error: {out} already holds another run (halfcar / roll_50kNm" in err and "--force" in err
    assert json.loads((out / "summary.json").read_text())["meta"]["run_id"] == second["run_id"]
    code, _, err = run_cli("run", other, "-s", "roll_50kNm", "--end-time", "0.005", "-o", out, "-q", "--force")
    assert code == EXIT_OK, err
    assert json.loads((out / "summary.json").read_text())["meta"]["circuit_name"] == "halfcar_b"


def test_result_save_refuses_another_run(system, tmp_path):
    sc = system.circuit.scenario("roll_50kNm")
    sc.end_time = 0.002
    r = hisnet.simulate(system, sc)
    r.save(tmp_path)
    r.meta["scenario"] = "something_else"
    with pytest.raises(OutputError, match="already holds another run"):
        r.save(tmp_path)
    r.save(tmp_path, overwrite=True)
    assert Result.load(tmp_path).meta["scenario"] == "something_else"
