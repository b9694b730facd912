"""Figures an engineer can put in a report: the time axis spans the response, legends say what a
line is, titles and legends do not overlap, runs differing by overrides are labelled by them, and
circuit drawings place their labels without collisions (measured on the rendered text)."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

import hisnet
from hisnet.faces.draw import draw_circuit
from hisnet.faces.plot import channel_label, plot_results, response_window
from hisnet.results import Result, unit_of

ROOT = Path(__file__).resolve().parents[2]
A, W, T0, END = 5.0, 2 * math.pi * 2.0, 0.3, 3.0  # decay rate 1/s, angular frequency rad/s, input time s, run s


def pulse_response(meta: dict | None = None, scale: float = 1.0) -> Result:
    """A run at rest until T0, then a damped oscillation exp(-A tau) sin(W tau), tau = t - T0."""
    t = np.linspace(0.0, END, 3001)
    tau = np.clip(t - T0, 0.0, None)
    wave = scale * np.exp(-A * tau) * np.sin(W * tau)
    ch = {"body.roll": 0.05 * wave, "wheel.left.z": 0.01 * wave, "node.left_top.p": 2e6 + 1e6 * wave}
    ch["node.acc1.p"] = 2e6 + 0.5e6 * wave
    ch["node.j_acc1.p"] = 2e6 + 0.5e6 * wave
    m = {"circuit_name": "halfcar", "scenario": "roll", "node_types": {"left_top": "chamber", "acc1": "accumulator"}}
    m.update(meta or {})
    return Result(t, ch, {k: unit_of(k) for k in ch}, {"success": True}, m)


def settling_time() -> float:
    """Closed form: the first peak of exp(-A tau) sin(W tau) is at tan(W tau) = W/A; the envelope
    falls to 2 % of that peak at tau_s = ln(1 / (0.02 peak)) / A."""
    tau_p = math.atan(W / A) / W
    peak = math.exp(-A * tau_p) * math.sin(W * tau_p)
    return math.log(1.0 / (0.02 * peak)) / A


def test_response_window_spans_input_to_settling_and_not_the_idle_rest():
    t0, t1 = response_window([pulse_response()], ["body.roll", "wheel.left.z"])
    tau_s = settling_time()
    assert T0 - 0.1 * tau_s <= t0 <= T0  # just before the input
    # the last excursion beyond the band lies within half a period before the envelope's crossing
    assert T0 + tau_s - math.pi / W <= t1 <= T0 + 1.1 * tau_s
    assert t1 < 0.5 * END  # the idle second half is not shown


def test_default_plot_uses_the_response_window_and_all_shows_the_run():
    r = pulse_response()
    fig = plot_results(r, ["body.roll"])
    assert fig.axes[0].get_xlim() == pytest.approx(response_window([r], ["body.roll"]))
    fig = plot_results(r, ["body.roll"], time_range="all")
    assert fig.axes[0].get_xlim() == pytest.approx((0.0, END))


def test_a_run_that_never_moves_keeps_its_full_length():
    r = pulse_response(scale=0.0)
    assert response_window([r], ["body.roll"]) == (0.0, END)


def test_legends_name_what_each_line_is():
    fig = plot_results(pulse_response())
    texts = {t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()}
    assert {"body roll", "left wheel", "left top chamber", "accumulator acc1"} <= texts
    assert not any(t.startswith(("node.", "wheel.", "body.")) for t in texts)
    assert channel_label("node.front_left_bottom.p", {"front_left_bottom": "chamber"}) == "front-left bottom chamber"
    assert channel_label("node.j_acc1.p", {"j_acc1": "junction"}) == "junction j_acc1"
    assert channel_label("node.line_1a[3].p") == "pipe line_1a, point 3"
    assert channel_label("edge.v_left_top.q") == "flow in v_left_top"
    assert channel_label("accumulator.acc2.gas_volume") == "acc2 gas"
    assert channel_label("something.else") == "something.else"


def _renderer(fig):
    """Draw ``fig`` on an Agg canvas (laying it out) and return the renderer that measured it."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def _boxes_overlap(a, b) -> bool:
    return min(a.x1, b.x1) - max(a.x0, b.x0) > 0.5 and min(a.y1, b.y1) - max(a.y0, b.y0) > 0.5


def test_runs_differing_by_overrides_are_labelled_by_them_and_clear_of_the_title(tmp_path):
    base = pulse_response()
    stiff = pulse_response({"overrides": {"nodes.acc1.precharge_pressure": "0.6 MPa"}}, scale=0.7)
    # the overrides reach the plot through the saved run, as `hisnet plot a b` reads them
    runs = [Result.load(r.save(tmp_path / name)) for r, name in ((base, "a"), (stiff, "b"))]
    fig = plot_results(runs, ["body.roll", "node.*_top.p"], title="two accumulators")
    names = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert names == ["halfcar / roll: as in the file", "halfcar / roll: nodes.acc1.precharge_pressure=0.6 MPa"]
    renderer = _renderer(fig)
    boxes = [fig._suptitle.get_window_extent(renderer)] + [lg.get_window_extent(renderer) for lg in fig.legends]
    boxes += [ax.get_legend().get_window_extent(renderer) for ax in fig.axes]
    boxes += [ax.title.get_window_extent(renderer) for ax in fig.axes]
    for a, b in itertools.combinations(boxes, 2):
        assert not _boxes_overlap(a, b), (a, b)


def test_a_single_runs_title_names_its_overrides():
    r = pulse_response({"overrides": {"nodes.acc1.precharge_pressure": "0.6 MPa"}})
    fig = plot_results(r, ["body.roll"])
    assert fig._suptitle.get_text() == "halfcar / roll (nodes.acc1.precharge_pressure=0.6 MPa)"
    assert plot_results(pulse_response(), ["body.roll"])._suptitle.get_text() == "halfcar / roll"


@pytest.mark.parametrize("name", ["halfcar", "fullcar", "triaxle", "template"])
def test_circuit_drawing_labels_do_not_overlap(name):
    fig = draw_circuit(hisnet.load(ROOT / "circuits" / f"{name}.yaml"))
    renderer = _renderer(fig)
    ax = fig.axes[0]
    texts = [t for t in ax.texts if t.get_text()]
    assert len(texts) >= 20
    boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in texts]
    boxes.append(("<title>", ax.title.get_window_extent(renderer)))
    boxes.append(("<legend>", ax.get_legend().get_window_extent(renderer)))
    clashes = [(a, b) for (a, ba), (b, bb) in itertools.combinations(boxes, 2) if _boxes_overlap(ba, bb)]
    assert clashes == []
