"""The sweep's `handling: roll_gradient` figure: the static roll gradient of each variant, which for
the half car (one axle) follows the closed form with its tyres' share of the roll-centre transfer
(tests/unit/test_handling.py), here across accumulator precharges."""

from __future__ import annotations

from pathlib import Path

import pytest

import hisnet
from hisnet import studies as sweep
from hisnet.analysis import handling
from hisnet.studies.variant import _figure

CIRCUITS = Path(__file__).resolve().parents[2] / "circuits"
G = 9.80665
STUDY = """
circuit: ../halfcar.yaml
scenario: handling_step
parameters:
  nodes.acc1.precharge_pressure:
    values: [0.3 MPa, 0.9 MPa]
    also: [nodes.acc2.precharge_pressure]
figures:
  - handling: roll_gradient
  - peak: body.roll
"""


def test_roll_gradient_figure_follows_the_one_axle_closed_form(tmp_path):
    path = tmp_path / "studies" / "s.yaml"
    path.parent.mkdir()
    path.write_text(STUDY)
    (tmp_path / "halfcar.yaml").write_text((CIRCUITS / "halfcar.yaml").read_text())
    study = sweep.load_study(path)
    spec = study.figures[0]
    assert spec.columns() == [("handling roll_gradient [rad*s^2/m]", True)]
    grads = []
    for variant in study.variants:
        system = hisnet.assemble(
            hisnet.loads(study.circuit_text, str(tmp_path / "halfcar.yaml"), variant.overrides(study.parameters))
        )
        (value,) = _figure(spec, None, system).values()
        assert value == pytest.approx(handling.closed_form_gradient_one_axle(system), rel=3e-3)
        grads.append(value)
    # a higher precharge leaves more gas at the static 2 MPa (V = V0 p0/p): a softer circuit, more roll
    assert grads[1] > grads[0]


def test_roll_gradient_figure_needs_a_roll_axis(tmp_path):
    text = (CIRCUITS / "halfcar.yaml").read_text().split("  # Handling: prescribed")[0]
    text = "\n".join(ln for ln in text.splitlines() if not ln.lstrip().startswith("cg_height:"))
    (tmp_path / "paper.yaml").write_text(text)
    path = tmp_path / "s.yaml"
    path.write_text(STUDY.replace("../halfcar.yaml", "paper.yaml").replace("handling_step", "roll_50kNm"))
    with pytest.raises(hisnet.errors.CircuitError) as exc:
        sweep.load_study(path)
    assert any(i.path == "figures.handling" and i.line for i in exc.value.issues)
