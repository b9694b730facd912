"""Plots and circuit drawings: they exist, have a sensible size and are not blank.

Plots are drawn from a synthetic result (no integration), so these tests take a few seconds.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from image_checks import assert_not_blank

import hisnet
from hisnet.faces.draw import draw_circuit, fluid_circuits, layout, save_drawing
from hisnet.faces.plot import default_channels, panel_of, plot_results, save_figure
from hisnet.results import Result, unit_of

ROOT = Path(__file__).resolve().parents[2]


def synthetic(label: str, scale: float = 1.0, wheels=("left", "right")) -> Result:
    """A result shaped like a half-car roll run: a decaying oscillation on every channel."""
    t = np.linspace(0.0, 1.0, 501)
    wave = scale * np.exp(-3 * t) * np.sin(2 * np.pi * 2 * t)
    ch = {"body.roll": 0.08 * wave, "body.bounce": 0.002 * wave}
    for k, w in enumerate(wheels):
        ch[f"wheel.{w}.z"] = (-1) ** k * 0.025 * wave
    for node in ("left_top", "right_top", "acc1", "j_acc1", "line_1b[2]"):
        ch[f"node.{node}.p"] = 2e6 + 3e6 * wave
    ch["edge.line_1b.q"] = 4e-4 * wave
    ch["valve.v_left_top.lift"] = 1e-3 * np.clip(wave, 0, None)
    ch["accumulator.acc1.gas_volume"] = 8e-5 * (1 - 0.1 * wave)
    types = {"left_top": "chamber", "right_top": "chamber", "acc1": "accumulator", "j_acc1": "junction"}
    meta = {"label": label, "node_types": types}
    return Result(t, ch, {k: unit_of(k) for k in ch}, {"status": "success"}, meta)


def test_default_channels_follow_the_papers_layout():
    r = synthetic("a")
    names = default_channels(r)
    assert names[:2] == ["body.roll", "body.bounce"]
    assert {"wheel.left.z", "wheel.right.z", "node.left_top.p", "node.acc1.p"} <= set(names)
    assert "node.j_acc1.p" not in names and "node.line_1b[2].p" not in names  # junctions, pipe interiors
    kinds = {panel_of(n, r.units[n]) for n in names}
    assert kinds == {"angle", "displacement", "pressure"}


def test_plot_has_labelled_axes_in_engineering_units(tmp_path):
    r = synthetic("a")
    fig = plot_results(r, ["body.roll", "wheel.*.z", "node.*_top.p", "edge.line_1b.q", "valve.*"], angle_unit="deg")
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["angle [deg]", "displacement [mm]", "pressure [MPa]", "flow [l/min]", "lift [mm]"]
    assert fig.axes[-1].get_xlabel() == "time [s]"
    roll_line = fig.axes[0].lines[0]
    assert np.max(roll_line.get_ydata()) == pytest.approx(np.degrees(np.max(r["body.roll"])))
    mm = fig.axes[1].lines[0].get_ydata()
    assert np.max(np.abs(mm)) == pytest.approx(1e3 * np.max(np.abs(r["wheel.left.z"])))
    files = save_figure(fig, tmp_path / "fig")
    assert [f.name for f in files] == ["fig.png", "fig.svg"]
    assert_not_blank(files[0])
    assert files[1].read_text().lstrip().startswith("<?xml") and files[1].stat().st_size > 10_000


def test_two_runs_share_one_figure(tmp_path):
    half, full = synthetic("half car"), synthetic("full car", 0.7, wheels=("front_left", "front_right"))
    fig = plot_results([half, full], ["body.roll", "wheel.*.z"])
    roll_ax, disp_ax = fig.axes
    assert len(roll_ax.lines) == 2  # one line per run
    assert {ln.get_linestyle() for ln in roll_ax.lines} == {"-", "--"}
    assert len(disp_ax.lines) == 4  # each run's own wheels
    run_legend = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert run_legend == ["half car", "full car"]
    out = save_figure(fig, tmp_path / "compare.png")[0]
    assert_not_blank(out)


def test_unknown_channel_names_close_matches():
    with pytest.raises(KeyError, match="did you mean"):
        plot_results(synthetic("a"), ["body.rol"])


def test_result_get_converts_units_and_select_expands_patterns():
    r = synthetic("a")
    assert np.allclose(r.get("node.left_top.p", "MPa"), r["node.left_top.p"] / 1e6)
    assert np.allclose(r.get("edge.line_1b.q", "l/min"), r["edge.line_1b.q"] * 6e4)
    assert r.select("node.*_top.p") == ["node.left_top.p", "node.right_top.p"]
    assert r.select("node.line_1b[2].p") == ["node.line_1b[2].p"]  # brackets taken literally


@pytest.mark.parametrize("name", ["halfcar", "fullcar", "template"])
def test_drawing_exists_and_is_not_blank(tmp_path, name):
    circuit = hisnet.load(ROOT / "circuits" / f"{name}.yaml")
    png = save_drawing(circuit, tmp_path / f"{name}.png")
    assert_not_blank(png, min_size=(900, 600), min_ink=0.02)


def test_drawing_groups_chambers_by_corner_and_colours_circuits():
    circuit = hisnet.load(ROOT / "circuits" / "fullcar.yaml")
    from hisnet.faces.draw import circuit_graph

    graph, issues = circuit_graph(circuit)
    assert issues == []
    pos = layout(circuit, graph)
    for cyl in circuit.cylinders:
        top, bottom = pos[f"{cyl}_top"], pos[f"{cyl}_bottom"]
        assert top[0] == bottom[0] and top[1] > bottom[1]  # one cylinder, top chamber above
        assert (top[0] < 0) == ("left" in cyl) and (top[1] > 0) == ("front" in cyl)  # top view, front up
    cid = fluid_circuits(circuit, graph)
    system = hisnet.assemble(circuit)
    for k, members in enumerate(system.circuit_members, start=1):  # the assembler's order, numbered from 1
        assert {cid[m] for m in members if m in circuit.nodes} == {k}
    fig = draw_circuit(circuit)
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(t.startswith("circuit 1: front_left_top, front_right_bottom") for t in legend)
    assert {"junction", "accumulator", "pipe", "damper valve"} <= set(legend)


def test_drawing_a_circuit_with_topology_errors_still_works(tmp_path):
    text = (
        (ROOT / "circuits" / "halfcar.yaml")
        .read_text()
        .replace("to: j_acc1, length: 0.5 m", "to: j_acc9, length: 0.5 m")
    )
    circuit = hisnet.loads(text, "broken.yaml")
    from hisnet.faces.draw import circuit_graph

    _, issues = circuit_graph(circuit)
    assert any("j_acc9" in i.message for i in issues)
    assert_not_blank(save_drawing(circuit, tmp_path / "broken.png"))


def test_drawing_rejects_unknown_format(tmp_path):
    with pytest.raises(ValueError, match="unsupported format"):
        save_drawing(hisnet.load(ROOT / "circuits" / "halfcar.yaml"), tmp_path / "x.jpg")
