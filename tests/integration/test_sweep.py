"""hisnet sweep end to end on the half car's roll transient (cut at 0.2 s, past the first roll peak):
the figures of each variant are those of the variant run alone, a failing variant is recorded and
the others complete, a re-run resumes, another study is refused, and a Dask cluster gives the same
table as local processes."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hisnet
from hisnet import studies as sweep
from hisnet.analysis import static_stiffness
from hisnet.faces.cli import main

ROOT = Path(__file__).resolve().parents[2]
HALFCAR = ROOT / "circuits" / "halfcar.yaml"

STUDY = f"""\
circuit: {HALFCAR}
scenario: roll_50kNm
end_time: 0.2 s                    # past the first roll peak (0.18 s)
parameters:
  nodes.acc1.precharge_pressure:
    values: [0.4 MPa, 0.8 MPa, -1 MPa]   # the last is rejected by the circuit: that variant fails
    also: [nodes.acc2.precharge_pressure]
figures:
  - peak: body.roll
  - max: node.right_top.p
  - min: node.left_top.p
  - final: wheel.right.z
  - static_stiffness: roll
"""


def sweep_cli(*args, timeout=600):
    return subprocess.run(
        [sys.executable, "-m", "hisnet", "sweep", *map(str, args)], capture_output=True, text=True, timeout=timeout
    )


def read_rows(out: Path) -> list[dict[str, str]]:
    with open(out / "results.csv", newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def study_file(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("study") / "small.yaml"
    p.write_text(STUDY)
    return p


@pytest.fixture(scope="module")
def swept(study_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "out"
    proc = sweep_cli(study_file, "--out", out, "--workers", 2)
    return out, proc


def test_a_failing_variant_is_recorded_and_the_others_complete(swept):
    out, proc = swept
    assert proc.returncode == 0, proc.stderr  # a study with a failed variant is still complete
    rows = read_rows(out)
    assert sorted(int(r["variant"]) for r in rows) == [0, 1, 2]
    by_variant = {int(r["variant"]): r for r in rows}
    assert [by_variant[k]["status"] for k in range(3)] == ["success", "success", "failed"]
    bad = by_variant[2]
    assert bad["failure"].startswith("nodes.acc1.precharge_pressure: ") and "-1 MPa" in bad["failure"]
    assert bad["peak |body.roll| [rad]"] == "" and bad["nodes.acc1.precharge_pressure [Pa]"] == "-1000000.0"
    assert all(r["failure"] == "" for r in rows if r["status"] == "success")
    assert "warning: nodes.acc1.precharge_pressure = '-1 MPa'" in proc.stderr  # announced before the runs
    assert "warning: 1 of 3 variants failed" in proc.stderr
    assert "3/3 variants (1 failed)" in proc.stderr and "eta" in proc.stderr
    assert (out / "sensitivity.png").stat().st_size > 0 and (out / "tornado.png").stat().st_size > 0
    assert "nodes.acc1.precharge_pressure (+1 more)" in proc.stdout and "peak |body.roll| [rad]" in proc.stdout


def test_each_variant_has_the_figures_of_its_own_run(swept, study_file):
    out, _ = swept
    study = sweep.load_study(study_file)
    rows = {r["id"]: r for r in read_rows(out)}
    for variant in study.variants[:2]:
        row = rows[variant.id]
        circuit = hisnet.load(HALFCAR, overrides=variant.overrides(study.parameters))
        system = hisnet.assemble(circuit)
        scenario = circuit.scenario("roll_50kNm")
        scenario.end_time = 0.2
        result = hisnet.simulate(system, scenario)
        roll = result["body.roll"]
        i = int(np.argmax(np.abs(roll)))
        expected = {
            "peak |body.roll| [rad]": abs(roll[i]),
            "peak |body.roll| time [s]": result.time[i],
            "max node.right_top.p [Pa]": result.peak("node.right_top.p")[0],
            "min node.left_top.p [Pa]": result["node.left_top.p"].min(),
            "final wheel.right.z [m]": result["wheel.right.z"][-1],
            "static_stiffness roll [N*m/rad]": static_stiffness(system, "roll").value,
        }
        for column, value in expected.items():
            assert float(row[column]) == pytest.approx(value, rel=1e-9, abs=1e-15), column
        assert float(row["nodes.acc1.precharge_pressure [Pa]"]) == variant.si["nodes.acc1.precharge_pressure"]


def test_more_precharge_softens_the_roll(swept):
    """More gas at the static pressure (a higher precharge) is a softer gas spring: a larger first
    roll peak, a lower peak chamber pressure and a lower static roll stiffness."""
    out, _ = swept
    low, high = sorted(
        (r for r in read_rows(out) if r["status"] == "success"),
        key=lambda r: float(r["nodes.acc1.precharge_pressure [Pa]"]),
    )
    assert float(high["peak |body.roll| [rad]"]) > float(low["peak |body.roll| [rad]"])
    assert float(high["max node.right_top.p [Pa]"]) < float(low["max node.right_top.p [Pa]"])
    assert float(high["static_stiffness roll [N*m/rad]"]) < float(low["static_stiffness roll [N*m/rad]"])


def test_a_rerun_skips_what_is_done_and_resumes_what_is_not(swept, study_file, tmp_path):
    out, _ = swept
    again = tmp_path / "resumed"
    again.mkdir()
    lines = (out / "results.csv").read_text().splitlines(keepends=True)
    (again / "study.json").write_text((out / "study.json").read_text())
    kept = lines[:-1]  # the header and all but the last finished variant ...
    cut = lines[-1][: len(lines[-1]) // 2]  # ... which a crash cut in the middle of its row
    (again / "results.csv").write_text("".join(kept) + cut)
    proc = sweep_cli(study_file, "--out", again, "--workers", 2)
    assert proc.returncode == 0, proc.stderr
    assert "1 variants run" in proc.stdout and "2 done before" in proc.stdout
    rows = read_rows(again)
    assert sorted(r["id"] for r in rows) == sorted(r["id"] for r in read_rows(out))
    assert rows[:2] == read_rows(out)[:2]  # the rows written before are kept as they were
    before = (again / "results.csv").read_text()
    proc = sweep_cli(study_file, "--out", again)
    assert proc.returncode == 0, proc.stderr
    assert "0 variants run" in proc.stdout and "3 done before" in proc.stdout
    assert (again / "results.csv").read_text() == before


def test_another_study_into_the_same_folder_is_refused(swept, tmp_path):
    out, _ = swept
    other = tmp_path / "other.yaml"
    other.write_text(STUDY.replace("0.8 MPa", "0.9 MPa"))
    before = (out / "results.csv").read_text()
    proc = sweep_cli(other, "--out", out)
    assert proc.returncode == 2
    assert "holds the results of another study" in proc.stderr and "parameters differ" in proc.stderr
    assert "study.json" in proc.stderr
    assert (out / "results.csv").read_text() == before


def test_bad_study_and_bad_arguments_exit_2(tmp_path, study_file):
    bad = tmp_path / "bad.yaml"
    bad.write_text(STUDY.replace("- peak: body.roll", "- peak: body.rol"))
    proc = sweep_cli(bad, "--out", tmp_path / "out")
    assert proc.returncode == 2 and f"{bad}:" in proc.stderr and "did you mean body.roll" in proc.stderr
    assert not (tmp_path / "out").exists()  # nothing is written before the study is valid
    assert main(["sweep", str(study_file), "--out", str(tmp_path / "o"), "--workers", "0"]) == 2


def test_a_dask_cluster_gives_the_table_of_local_processes(swept, study_file, tmp_path):
    from distributed import LocalCluster

    out, _ = swept
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://")
        rc = main(["sweep", str(study_file), "--out", str(tmp_path / "dask"), "--scheduler", address, "--quiet"])
    assert rc == 0
    local = {r["id"]: r for r in read_rows(out)}
    remote = {r["id"]: r for r in read_rows(tmp_path / "dask")}
    assert set(remote) == set(local)
    for vid, row in remote.items():
        for column, value in row.items():
            if column != "wall_s":
                assert value == local[vid][column], column


def test_an_unreachable_scheduler_is_bad_input(study_file, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sweep.runners, "SCHEDULER_TIMEOUT", "1s")
    rc = main(["sweep", str(study_file), "--out", str(tmp_path / "x"), "--scheduler", "tcp://127.0.0.1:9"])
    assert rc == 2
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in capsys.readouterr().err
