"""Regenerate the README's images: the half car's circuit drawing and its roll transient.

    python tools/make_readme_images.py          # writes docs/images/halfcar-circuit.png, halfcar-roll.png

The roll transient is the README's quick-start run (circuits/halfcar.yaml, scenario roll_50kNm,
3 s: the paper's Figs. 6 and 7), plotted in the paper's layout over the response (from just before
the pulse until the motion has settled).
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this checkout's hisnet, installed or not

import hisnet  # noqa: E402
from hisnet.faces.draw import save_drawing  # noqa: E402
from hisnet.faces.plot import plot_results, save_figure  # noqa: E402

IMAGES = ROOT / "docs" / "images"


def main() -> int:
    IMAGES.mkdir(parents=True, exist_ok=True)
    circuit = hisnet.load(ROOT / "circuits" / "halfcar.yaml")
    print(save_drawing(circuit, IMAGES / "halfcar-circuit.png", dpi=110))
    result = hisnet.simulate(hisnet.assemble(circuit), "roll_50kNm")
    if not result.success:
        print(f"run failed: {result.solver['message']}", file=sys.stderr)
        return 1
    fig = plot_results(result, title="halfcar / roll_50kNm: 50 kN*m for 0.01 s from t = 0.1 s", width=9.0)
    for f in save_figure(fig, IMAGES / "halfcar-roll.png", dpi=110):
        print(f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
