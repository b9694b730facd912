"""What a newcomer meets first: where numba's cache goes, a light ``import hisnet`` and command
line, warnings and log notes in Python, and a Result that shows itself briefly."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import hisnet
from hisnet.assembly import jitcache
from hisnet.errors import (
    CavitationWarning,
    HisnetWarning,
    InputWarning,
    PhysicsWarning,
    warning_class,
)

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ("numpy", "scipy", "networkx", "pint", "matplotlib", "numba", "yaml")


def _python(code: str, env=None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=env, timeout=600, check=True
    )


# -- numba's cache ---------------------------------------------------------------------------------
def test_cache_dir_follows_the_platform_convention(monkeypatch, tmp_path):
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert jitcache.user_cache_dir() == tmp_path / "hisnet" / "numba"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert jitcache.user_cache_dir() == Path.home() / ".cache" / "hisnet" / "numba"
    monkeypatch.setattr(sys, "platform", "darwin")
    assert jitcache.user_cache_dir() == Path.home() / "Library" / "Caches" / "hisnet" / "numba"


def test_numba_cache_dir_wins_and_an_unwritable_folder_falls_back_to_temp(tmp_path):
    code = "import json; from hisnet.assembly import jitcache; print(json.dumps(jitcache.configure()))"
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    chosen = json.loads(_python(code, {**env, "NUMBA_CACHE_DIR": str(tmp_path / "mine")}).stdout)
    assert chosen == str(tmp_path / "mine")
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")  # XDG_CACHE_HOME under a file: the folder cannot be made
    chosen = json.loads(_python(code, {**env, "XDG_CACHE_HOME": str(blocked)}).stdout)
    assert not chosen.startswith(str(blocked))
    assert Path(chosen).is_dir() and "hisnet-numba" in chosen


@pytest.mark.slow
def test_the_compiled_kernel_is_cached_in_the_user_folder_never_in_the_package(tmp_path):
    pytest.importorskip("numba")
    package = ROOT / "hisnet"
    before = set(package.rglob("*.nb[ic]"))
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    code = (
        "import logging, hisnet; from hisnet.run.solve import rhs_backend; logging.basicConfig(level=logging.INFO); "
        "s = hisnet.assemble(hisnet.load('circuits/halfcar.yaml')); assert rhs_backend(s) is not None"
    )
    first = _python(code, env)
    assert set(package.rglob("*.nb[ic]")) == before  # nothing new beside the source
    cached = list((tmp_path / "hisnet" / "numba").rglob("*.nbi"))
    assert cached, "numba wrote no index into the user cache folder"
    assert "compiling the right-hand side with numba" in first.stderr  # said once, before it compiles ...
    assert "compiled in" in first.stderr
    second = _python(code, env)
    assert "compiling" not in second.stderr  # ... and not again when the cache holds it


# -- start-up --------------------------------------------------------------------------------------
def test_import_hisnet_and_the_parser_load_no_numerical_library():
    code = (
        "import sys, json, hisnet; from hisnet.faces.cli import build_parser; build_parser(); "
        f"print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}} & set({list(HEAVY)!r}))))"
    )
    assert json.loads(_python(code).stdout) == []


def test_the_lazy_public_api_resolves_every_name():
    for name in hisnet.__all__:
        assert getattr(hisnet, name) is not None
    assert hisnet.simulate.__module__ == "hisnet.run.solve"
    with pytest.raises(AttributeError):
        hisnet.no_such_name  # noqa: B018


# -- warnings and notes ----------------------------------------------------------------------------
def test_warning_classes_by_kind():
    from hisnet.errors import Issue

    assert warning_class(Issue("cavitation", "nodes.x", "m", severity="warning"), True) is CavitationWarning
    assert warning_class(Issue("physics", "nodes.x", "m", severity="warning")) is InputWarning
    assert warning_class(Issue("other", "nodes.x", "m", severity="warning"), True) is PhysicsWarning
    assert issubclass(CavitationWarning, HisnetWarning) and issubclass(HisnetWarning, UserWarning)


def test_a_questionable_circuit_warns_at_the_users_call():
    circuit = hisnet.load(ROOT / "tests" / "input_errors" / "precharge_above_static.yaml")
    with pytest.warns(InputWarning, match="holds no oil") as caught:
        hisnet.assemble(circuit)
    mine = [w for w in caught if "holds no oil" in str(w.message)]
    assert mine[0].filename == __file__  # points at this call, not inside hisnet
    assert mine[0].message.issue.path == "nodes.acc.precharge_pressure"


def test_an_absurd_size_warns_as_a_plausibility_warning():
    """A valid unit, an absurd size (a bore of 28 furlongs, 5.6 km) reaches Python as a warning."""
    from hisnet.errors import PlausibilityWarning

    circuit = hisnet.load(ROOT / "circuits" / "halfcar.yaml", overrides={"cylinders.left.bore": "28 furlongs"})
    with pytest.warns(PlausibilityWarning) as caught:
        hisnet.assemble(circuit)
    bore = [w for w in caught if w.message.issue.path == "cylinders.left.bore"]
    assert bore and bore[0].filename == __file__


@pytest.fixture(scope="module")
def cavitating_run():
    """The half car's roll pulse: its right bottom chamber cavitates at t = 0.11 s."""
    circuit = hisnet.load(ROOT / "circuits" / "halfcar.yaml")
    scenario = circuit.scenario("roll_50kNm")
    scenario.end_time = 0.2
    system = hisnet.assemble(circuit)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = hisnet.simulate(system, scenario)
    return result, caught


def test_a_run_that_cavitates_warns_in_python(cavitating_run):
    result, caught = cavitating_run
    cav = [w for w in caught if issubclass(w.category, CavitationWarning)]
    assert len(cav) == sum(e["kind"] == "cavitation" for e in result.meta["events"]) >= 1
    assert "right_bottom" in str(cav[0].message)
    assert cav[0].filename == __file__


def test_the_command_line_prints_each_warning_once(tmp_path, capsys):
    from hisnet.faces.cli import main

    rc = main(["run", str(ROOT / "circuits" / "halfcar.yaml"), "-s", "roll_50kNm", "--end-time", "0.2", "--quiet"])
    assert rc == 0
    err = capsys.readouterr().err
    assert err.count("warning[cavitation]") == 1  # printed by the command, Python's copy silenced


def test_solver_notes_go_through_the_hisnet_logger(caplog):
    """A mass-guard fallback (an accumulator emptied: see test_cvode) is logged under ``hisnet``."""
    from hisnet.run.solve import log

    assert log.name == "hisnet"
    with caplog.at_level(logging.INFO, logger="hisnet"):
        log.info("a note")
    assert caplog.records[-1].name == "hisnet"


# -- Result's faces --------------------------------------------------------------------------------
def test_result_repr_is_one_short_line(cavitating_run):
    result, _ = cavitating_run
    text = repr(result)
    assert "\n" not in text and len(text) < 200
    assert "halfcar / roll_50kNm: success" in text and "warning" in text
    html = result._repr_html_()
    assert "<table>" in html and "body.roll" in html and "warning(s)" in html


def test_result_to_dataframe_matches_the_channels(cavitating_run):
    pytest.importorskip("pandas")
    result, _ = cavitating_run
    df = result.to_dataframe()
    assert df.index.name == "time [s]" and len(df) == len(result.time)
    assert "node.right_top.p [Pa]" in df.columns
    np.testing.assert_array_equal(df["body.roll [rad]"].to_numpy(), result["body.roll"])
    assert df.attrs["units"]["body.roll"] == "rad"


def test_result_to_xarray_keeps_units(cavitating_run, tmp_path):
    pytest.importorskip("xarray")
    result, _ = cavitating_run
    ds = result.to_xarray()
    assert ds["node.right_top.p"].attrs["units"] == "Pa"
    assert ds["time"].attrs["units"] == "s"
    np.testing.assert_array_equal(ds["body.roll"].values, result["body.roll"])
    assert ds.attrs["scenario"] == "roll_50kNm"
    assert json.loads(ds.attrs["warnings"]) == result.meta["warnings"]
