"""The layout library and the generated circuits run, and their enumerated stiffness is hisnet's.

* Every file of circuits/layouts/ loads, assembles and runs a short roll impulse. A roll-stiff
  layout (anti_roll) pushes fluid out of one circuit into the other (their accumulator pressures
  move apart); a roll-free one (anti_pitch) only moves fluid within each circuit, so its two
  accumulators see the same pressure.
* The enumerated signature of each library layout (modal volumes over the compliance measured on
  the base's parts) equals hisnet.analysis.static_stiffness of its generated circuit, wheels held
  (suspension only) in all four modes, and on the tyres in roll.
* `hisnet layouts` writes a table and circuit files that load and give the tabled stiffness;
  `hisnet compare` writes its table and a figure per figure of merit.
"""

import csv
from pathlib import Path

import numpy as np
import pytest
import yaml

import hisnet
from hisnet.analysis import static_stiffness
from hisnet.faces.cli import main
from hisnet.studies import layouts as L

ROOT = Path(__file__).resolve().parents[2]
LIBRARY = sorted((ROOT / "circuits" / "layouts").glob("*.yaml"))
CHECK = {
    "end_time": "0.02 s",
    "loads": [{"kind": "roll_moment", "value": "100 kN*m", "start": "0.002 s", "duration": "0.01 s"}],
}


def with_check_scenario(path):
    tree = yaml.safe_load(Path(path).read_text())
    tree["scenarios"] = {"check": CHECK}
    return tree


@pytest.fixture(scope="module")
def systems():
    """Each library file assembled once, with the short roll impulse as its scenario ``check``."""
    return {p.stem: hisnet.assemble(hisnet.loads(yaml.safe_dump(with_check_scenario(p)))) for p in LIBRARY}


@pytest.fixture(scope="module")
def compliance():
    """The compliance model of each library layout's set of cylinders on the full car."""
    base = hisnet.load(ROOT / "circuits" / "fullcar.yaml")
    models = {}
    out = {}
    for stem in L.LIBRARY:
        cyls = L.library_cylinders(stem)
        if cyls not in models:
            models[cyls] = L.compliance_model(base, cyls)
        out[stem] = models[cyls]
    return out


def test_the_library_has_every_layout_of_the_issue():
    assert {p.stem for p in LIBRARY} == set(L.LIBRARY)
    for p in LIBRARY:  # each names what it stiffens and its source
        head = p.read_text().split("name:")[0]
        assert "What it stiffens:" in head and "Source:" in head


def test_library_files_are_what_the_generator_writes(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)  # the files name their base by its path from the repository root
    written = L.write_library("circuits/fullcar.yaml", str(tmp_path))
    assert sorted(Path(p).name for p in written) == [p.name for p in LIBRARY]
    for path in LIBRARY:
        assert (tmp_path / path.name).read_text() == path.read_text(), f"regenerate {path.name} with write_library()"


def test_library_files_validate_against_the_schema():
    import jsonschema

    from hisnet.input import schema

    validator = jsonschema.Draft202012Validator(schema.build())
    for path in LIBRARY:
        errors = [f"{list(e.absolute_path)}: {e.message}" for e in validator.iter_errors(hisnet.load(path).raw)]
        assert not errors, (path.name, errors)


@pytest.mark.parametrize("path", LIBRARY, ids=lambda p: p.stem)
def test_library_signature_equals_static_stiffness(path, compliance, systems):
    system = systems[path.stem]
    ch = L.Chambers.of(system.circuit)
    lay = L.Layout.parse(L.LIBRARY[path.stem][0], ch)
    sig = L.stiffness_signature(lay, ch, system.mech, compliance[path.stem])
    for mode in L.MODES:
        got = static_stiffness(system, mode, tyres=False).value
        assert got == pytest.approx(sig.static[mode], rel=3e-4), mode
    assert static_stiffness(system, "roll", tyres=True).value == pytest.approx(sig.static_tyres["roll"], rel=3e-4)


@pytest.mark.parametrize("path", LIBRARY, ids=lambda p: p.stem)
def test_library_layout_runs_a_roll_impulse(path, systems):
    system = systems[path.stem]
    result = hisnet.simulate(system, "check")
    assert result.solver["status"] == "success"
    assert result["body.roll"][-1] > 0  # a positive moment rolls the right side down
    if path.stem in ("anti_roll", "anti_pitch"):
        dp = [result[f"node.acc_c{k}.p"][-1] - system.p_static for k in (1, 2)]
        if path.stem == "anti_roll":
            assert dp[0] * dp[1] < 0
        else:
            assert abs(dp[0] - dp[1]) < 1e-3 * abs(dp[0])


def test_layouts_command_writes_a_table_and_runnable_circuits(tmp_path, capsys):
    out = tmp_path / "lay"
    code = main(
        ["layouts", str(ROOT / "circuits" / "halfcar.yaml"), "-k", "2", "--rank", "roll:max", "--out", str(out)]
    )
    assert code == 0
    text = capsys.readouterr().out
    assert text.startswith("5 distinct layouts")
    rows = list(csv.DictReader((out / "layouts.csv").open()))
    assert len(rows) == 5 and len(list((out / "circuits").glob("*.yaml"))) == 5
    top = rows[0]
    assert top["stiffens"] == "roll" and top["layout"] in ("Lt+Rb | Lb+Rt", "Lb+Rt | Lt+Rb")
    system = hisnet.assemble(hisnet.load(top["file"]))
    assert static_stiffness(system, "roll", tyres=False).value == pytest.approx(
        float(top["k_roll [N*m/rad]"]), rel=3e-4
    )
    scores = [float(r["score"]) for r in rows]
    assert scores == sorted(scores, reverse=True)
    assert main(["layouts", str(ROOT / "circuits" / "halfcar.yaml"), "--rank", "roll:up"]) == 2


def test_compare_command_writes_a_table_and_a_figure_per_merit(tmp_path, capsys):
    base = hisnet.load(ROOT / "circuits" / "halfcar.yaml")
    ch = L.Chambers.of(base)
    files = []
    for stem, spec in (("cross", "Lt+Rb | Rt+Lb"), ("parallel", "Lt+Rt | Lb+Rb")):
        tree = L.layout_circuit(base, L.Layout.parse(spec, ch), name=stem)
        tree["scenarios"] = {"check": CHECK}
        files.append(tmp_path / f"{stem}.yaml")
        files[-1].write_text(L.dump_circuit(tree))
    out = tmp_path / "cmp"
    assert main(["compare", *map(str, files), "--scenario", "check", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "compare.csv").open()))
    assert [r["layout"] for r in rows] == ["cross", "parallel"]
    assert all(r["status"] == "success" for r in rows)
    # the cross-connected layout is stiffer in roll and rolls less; the parallel one is stiffer in bounce
    assert float(rows[0]["k_roll"]) > 2 * float(rows[1]["k_roll"])
    assert float(rows[1]["k_bounce"]) > 2 * float(rows[0]["k_bounce"])
    assert float(rows[0]["peak_roll"]) < float(rows[1]["peak_roll"])
    figs = sorted(p.name for p in out.glob("compare_*.png"))
    assert "compare_peak_roll.png" in figs and "compare_k_roll.png" in figs and "compare_peak_pressure.png" in figs
    assert "compare_peak_pitch.png" not in figs  # a roll-plane car has no pitch
    assert "compare_timeseries.png" in figs
    assert np.isfinite(float(rows[0]["peak_roll"]))


def test_open_chambers_vent_to_a_reservoir_and_keep_the_enumerated_stiffness():
    base = hisnet.load(ROOT / "circuits" / "halfcar.yaml")
    ch = L.Chambers.of(base)
    lay = L.Layout.parse("Lt+Rb ; open: Lb+Rt", ch)
    assert lay in L.enumerate_layouts(ch, 1, allow_open=True)
    system = hisnet.assemble(hisnet.loads(L.dump_circuit(L.layout_circuit(base, lay))))
    sig = L.stiffness_signature(lay, ch, system.mech, L.compliance_model(base))
    # half the cross-connected pair: one circuit takes (A_p + A_a)*b per radian of roll
    assert sig.modes == {"bounce": "rod", "roll": "stiff"}
    for mode in ("bounce", "roll"):
        assert static_stiffness(system, mode, tyres=False).value == pytest.approx(sig.static[mode], rel=3e-4)


# -- compare over the frequency response, ride and handling ------------------------------------------
ROAD = {  # a short rough road: 0.8 s at 20 m/s on ISO 8608 class C, both wheel paths
    "end_time": "0.8 s",
    "output_interval": "2 ms",
    "track": {"speed": "20 m/s", "profile": {"type": "iso8608", "road_class": "C", "length": "100 m", "seed": 1}},
}


def halfcar_files(folder, scenarios):
    """The half car's cross-connected (roll-stiff) and parallel (roll-free, bounce-stiff) layouts and
    the same car on springs alone, each with ``scenarios``."""
    base = hisnet.load(ROOT / "circuits" / "halfcar.yaml")
    ch = L.Chambers.of(base)
    files = {}
    for stem, spec in (("cross", "Lt+Rb | Rt+Lb"), ("parallel", "Lt+Rt | Lb+Rb")):
        tree = L.layout_circuit(base, L.Layout.parse(spec, ch), name=stem)
        tree["scenarios"] = dict(scenarios)
        files[stem] = folder / f"{stem}.yaml"
        files[stem].write_text(L.dump_circuit(tree))
    tree = yaml.safe_load((ROOT / "circuits" / "halfcar.yaml").read_text())
    for key in ("cylinders", "nodes", "edges"):
        tree.pop(key, None)
    tree["name"], tree["scenarios"] = "springs", dict(scenarios)
    files["springs"] = folder / "springs.yaml"
    files["springs"].write_text(yaml.safe_dump(tree))
    return files


def test_compare_frf_and_handling_merits_are_those_of_frequency_and_handling(tmp_path, capsys):
    from hisnet.analysis import frequency as fq
    from hisnet.analysis import handling as H

    files = halfcar_files(tmp_path, {"check": CHECK})
    tree = yaml.safe_load(files["springs"].read_text())  # a car without a roll axis: no handling figures
    tree["name"] = "no_axis"
    tree["vehicle"]["body"].pop("cg_height")
    for corner in tree["vehicle"]["corners"].values():
        corner.pop("roll_centre_height", None)
        corner.pop("unsprung_cg_height", None)
    files["no_axis"] = tmp_path / "no_axis.yaml"
    files["no_axis"].write_text(yaml.safe_dump(tree))
    out = tmp_path / "cmp"
    args = ["compare", *map(str, files.values()), "--frf", "roll_moment:body.roll", "-f", "0.5:10:15"]
    assert main([*args, "--handling", "--no-stiffness", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "n/a in no_axis: handling: the vehicle has no roll axis" in text
    assert "n/a in cross: handling: one axle, no front share" in text
    rows = {r["layout"]: r for r in csv.DictReader((out / "compare.csv").open())}
    assert list(rows) == ["cross", "parallel", "springs", "no_axis"]
    assert rows["no_axis"]["roll_gradient"] == "" and rows["no_axis"]["frf_peak_gain"] != ""
    freqs = fq.frequency_grid(0.5, 10, 15)
    for stem in ("cross", "parallel", "springs"):
        system = hisnet.assemble(hisnet.load(files[stem]))
        # the figures of hisnet.analysis.handling and hisnet.analysis.frequency, computed directly
        assert float(rows[stem]["roll_gradient"]) == pytest.approx(H.static_roll_gradient(system), rel=1e-5)
        pk = fq.frequency_response(system, "roll_moment", ["body.roll"], freqs).peaks["body.roll"][0]
        assert float(rows[stem]["frf_peak_gain"]) == pytest.approx(pk.magnitude, rel=1e-5)
        assert float(rows[stem]["frf_peak_hz"]) == pytest.approx(pk.frequency_hz, rel=1e-5)
    g = {s: float(rows[s]["roll_gradient"]) for s in ("cross", "parallel", "springs")}
    # the cross-connection stiffens roll: it rolls less per g than the springs alone; the parallel
    # circuits only move fluid between the sides in roll, so they roll as the springs do
    assert g["cross"] < 0.6 * g["springs"]
    assert g["parallel"] == pytest.approx(g["springs"], rel=0.02)
    # and the roll-stiff layout's roll resonance is lower in gain and higher in frequency
    assert float(rows["cross"]["frf_peak_gain"]) < float(rows["springs"]["frf_peak_gain"])
    assert float(rows["cross"]["frf_peak_hz"]) > float(rows["springs"]["frf_peak_hz"])
    figs = {p.name for p in out.glob("compare_*.png")}
    assert {"compare_frf.png", "compare_roll_gradient.png", "compare_frf_peak_gain.png"} <= figs
    assert "compare_front_share.png" not in figs  # no car here has two axles


def test_compare_ride_orders_the_layouts_as_stiffness_and_damping_do(tmp_path, capsys):
    files = halfcar_files(tmp_path, {"road": ROAD})
    lacking = tmp_path / "no_road.yaml"  # a layout without the road scenario: marked in its row
    lacking.write_text(files["cross"].read_text().replace("  road:\n", "  other_road:\n", 1))
    out = tmp_path / "cmp"
    args = ["compare", *map(str, files.values()), str(lacking), "--ride", "road", "--skip", "0.3"]
    assert main([*args, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "n/a in no_road: ride: no scenario 'road'" in text
    assert "n/a in cross: ride: no body point (seat) in the scenario" in text
    rows = {r["layout"]: r for r in csv.DictReader((out / "compare.csv").open())}
    assert rows["no_road"]["ride_travel_rms"] == ""
    m = {s: {k: float(rows[s][k]) for k in ("ride_body_aw", "ride_travel_rms")} for s in files}
    for stem in ("cross", "parallel"):
        # the circuits add stiffness and valve damping to springs of little damping: the suspension
        # works less and passes more of the road's acceleration to the body (the working space /
        # comfort trade-off)
        assert m[stem]["ride_travel_rms"] < 0.8 * m["springs"]["ride_travel_rms"]
        assert m[stem]["ride_body_aw"] > 2 * m["springs"]["ride_body_aw"]
    assert "compare_ride_travel_rms.png" in {p.name for p in out.glob("compare_*.png")}
