"""Generate the documentation site's pages, command outputs and numbers (run by docs/conf.py).

    python tools/make_docs.py --out docs/_generated     # what every docs build runs
    python tools/make_docs.py --images                  # also redraw docs/gallery/*.png

Writes, into OUT (not committed: every build makes it anew, so nothing on the site goes stale):

* ``gallery.md``: every shipped circuit (``circuits/*.yaml``) with the fluid circuits ``hisnet
  check`` prints and its figures, ``docs/gallery/<circuit>-circuit.png`` (its drawing) and
  ``docs/gallery/<circuit>-<scenario>.png`` (the time histories of its first scenario). Those
  images are committed, since running every circuit would take most of a build's minute: with
  ``--images`` they are drawn and run anew, and tests/test_docs.py checks that every shipped
  circuit has them;
* ``tutorial/``: the tutorial's circuit, made from ``circuits/template.yaml`` by the edits listed in
  :data:`TUTORIAL_EDITS` (each must match the template exactly once, so a changed template fails
  the build instead of leaving the tutorial behind), the outputs of ``hisnet check``,
  ``stiffness``, ``modes`` and ``analyze`` on it, its drawing and its roll transient;
* ``cli.md``: ``hisnet --help`` and every subcommand's help;
* ``figures.json``: the numbers the pages quote (MyST substitutions such as ``{{ roll_frequency }}``).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import shutil
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MPLBACKEND", "Agg")

import hisnet  # noqa: E402
from hisnet.analysis import fit_transient, linear_modes, static_stiffness  # noqa: E402
from hisnet.faces import cli  # noqa: E402
from hisnet.faces.draw import save_drawing  # noqa: E402
from hisnet.faces.plot import plot_results, save_figure  # noqa: E402

DPI = 80

#: (what the tutorial changes, the template's text, the tutorial's text, how often it occurs there):
#: the template's two-corner car made a hatchback's rear axle, with wider cylinders
TUTORIAL_EDITS = (
    ("name", "name: template ", "name: hatchback", 1),
    ("body mass", "    mass: 700 kg ", "    mass: 900 kg ", 1),
    ("roll inertia", "    roll_inertia: 250 kg*m^2 ", "    roll_inertia: 320 kg*m^2 ", 1),
    ("left corner", "      y: 0.75 m ", "      y: 0.72 m ", 1),
    ("right corner", "      y: -0.75 m", "      y: -0.72 m", 1),
    ("both cylinders", "    bore: 30 mm\n    rod_diameter: 15 mm", "    bore: 32 mm\n    rod_diameter: 16 mm", 2),
    ("roll pulse", "  roll_pulse:\n    end_time: 1 s", "  roll_pulse:\n    end_time: 3 s", 1),
)


def capture(*argv: str) -> tuple[int, str]:
    """Run ``hisnet ARGV`` in this process; its exit code and what it printed (stdout, then stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main([str(a) for a in argv])
    return code, out.getvalue() + err.getvalue()


def rel(path: Path) -> str:
    """``path`` as the repository-relative text a reader types."""
    try:
        return str(Path(path).resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def tutorial_circuit() -> str:
    """The template with :data:`TUTORIAL_EDITS` applied; a ValueError if one does not match once."""
    text = (ROOT / "circuits" / "template.yaml").read_text()
    for what, old, new, expected in TUTORIAL_EDITS:
        count = text.count(old)
        if count != expected:
            raise ValueError(
                f"tutorial edit {what!r}: {old!r} occurs {count} times in circuits/template.yaml, not {expected}"
            )
        text = text.replace(old, new)
    return text


def _first_scenario(circuit) -> str:
    return next(iter(circuit.scenarios))


GALLERY = ROOT / "docs" / "gallery"


def gallery_images(path: Path) -> tuple[Path, Path]:
    """The gallery's drawing and time-history image of the circuit file ``path``."""
    scenario = _first_scenario(hisnet.load(path))
    return GALLERY / f"{path.stem}-circuit.png", GALLERY / f"{path.stem}-{scenario}.png"


def draw_gallery_images(path: Path) -> None:
    """Draw ``path``'s circuit and run its first scenario into :func:`gallery_images`."""
    circuit = hisnet.load(path)
    drawing, history = gallery_images(path)
    GALLERY.mkdir(parents=True, exist_ok=True)
    save_drawing(circuit, drawing, dpi=DPI)
    scenario = _first_scenario(circuit)
    result = hisnet.simulate(hisnet.assemble(circuit), scenario)
    if not result.success:
        raise RuntimeError(f"{rel(path)} / {scenario}: {result.solver.get('message')}")
    save_figure(plot_results(result), history, dpi=DPI)
    print(f"make_docs: {rel(drawing)}, {rel(history)}")


def make_gallery(out: Path, images: bool = False) -> list[str]:
    """The gallery page (and with ``images`` its figures); returns the circuit names."""
    lines = [
        "# Gallery of the shipped circuits",
        "",
        "Every circuit file in `circuits/`, drawn by `hisnet draw`, with the fluid circuits `hisnet check`",
        "finds in it and the time histories of its first scenario (`hisnet run ... --plot`). Redraw the",
        "images with `python tools/make_docs.py --images`.",
        "",
    ]
    names = []
    for path in sorted((ROOT / "circuits").glob("*.yaml")):
        circuit = hisnet.load(path)
        names.append(circuit.name)
        if images:
            draw_gallery_images(path)
        drawing, history = gallery_images(path)
        scenario = _first_scenario(circuit)
        _, check = capture("check", path)
        fluid = check[check.index("fluid circuits") :].strip() if "fluid circuits" in check else check
        lines += [
            f"## {circuit.name}",
            "",
            f"`{rel(path)}`: {circuit.description or ''}".rstrip(),
            "",
            f"Scenarios: {', '.join(f'`{s}`' for s in circuit.scenarios)}.",
            "",
            f"![{circuit.name}: hydraulic network](../gallery/{drawing.name})",
            "",
            f"`hisnet check {rel(path)}`, its fluid circuits:",
            "",
            "```text",
            fluid,
            "```",
            "",
            f"`hisnet run {rel(path)} --scenario {scenario} --plot`:",
            "",
            f"![{circuit.name} / {scenario}](../gallery/{history.name})",
            "",
        ]
    (out / "gallery.md").write_text("\n".join(lines))
    return names


def make_tutorial(out: Path) -> dict:
    """The tutorial's circuit, command outputs and figures; returns its numbers."""
    tut = out / "tutorial"
    tut.mkdir(parents=True, exist_ok=True)
    path = tut / "hatchback.yaml"
    path.write_text(tutorial_circuit())
    rows = ["| what | template | hatchback |", "|---|---|---|"]
    for what, old, new, _ in TUTORIAL_EDITS:
        a, b = (" ".join(s.split()) for s in (old, new))
        rows.append(f"| {what} | `{a}` | `{b}` |")
    (tut / "edits.md").write_text("\n".join(rows) + "\n")

    commands = {
        "check": ("check", path),
        "stiffness": ("stiffness", path),
        "modes": ("modes", path),
    }
    for key, argv in commands.items():
        code, text = capture(*argv)
        if code != 0:
            raise RuntimeError(f"hisnet {' '.join(map(str, argv))} exited {code}:\n{text}")
        if key == "modes":  # the mechanical modes and the first hydraulic ones
            text = "\n".join(text.splitlines()[:7]) + "\n..."
        (tut / f"{key}.txt").write_text(text.replace(str(tut) + "/", ""))
    run_dir = tut / "run"
    if run_dir.exists():
        shutil.rmtree(run_dir)
    code, text = capture("run", path, "--scenario", "roll_pulse", "--out", run_dir, "--quiet")
    if code != 0:
        raise RuntimeError(f"hisnet run exited {code}:\n{text}")
    code, text = capture("analyze", "--run", run_dir)
    if code != 0:
        raise RuntimeError(f"hisnet analyze exited {code}:\n{text}")
    (tut / "analyze.txt").write_text(text)

    circuit = hisnet.load(path)
    save_drawing(circuit, tut / "hatchback-circuit.png", dpi=DPI)
    result = hisnet.Result.load(run_dir)
    save_figure(plot_results(result), tut / "hatchback-roll.png", dpi=DPI)

    system = hisnet.assemble(circuit)
    roll = static_stiffness(system, "roll", tyres=True).value
    roll_susp = static_stiffness(system, "roll", tyres=False).value
    modes = {m.label: m for m in reversed(linear_modes(system))}  # the lowest of each label
    fit = fit_transient(result, "roll", (1.0, None))
    template = hisnet.assemble(hisnet.load(ROOT / "circuits" / "template.yaml"))
    return {
        "roll_stiffness": f"{roll / 1e3:.1f} kN*m/rad",
        "roll_stiffness_suspension": f"{roll_susp / 1e3:.1f} kN*m/rad",
        "template_roll_stiffness": f"{static_stiffness(template, 'roll', tyres=True).value / 1e3:.1f} kN*m/rad",
        "roll_frequency": f"{modes['roll'].frequency_hz:.2f} Hz",
        "roll_damping": f"{modes['roll'].damping_ratio:.2f}",
        "bounce_frequency": f"{modes['bounce'].frequency_hz:.2f} Hz",
        "fit_roll_frequency": f"{fit.fit.natural_frequency_hz:.2f} Hz",
        "fit_roll_damping": f"{fit.fit.damping_ratio:.2f}",
        "fit_roll_stiffness": f"{fit.effective_stiffness / 1e3:.1f} kN*m/rad",
    }


def make_cli(out: Path) -> None:
    parser = cli.build_parser()
    lines = ["# Command line", "", "Every subcommand's `--help`, as `hisnet` prints it.", ""]
    lines += ["```text", parser.format_help().rstrip(), "```", ""]
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        lines += [f"## hisnet {name}", "", "```text", p.format_help().rstrip(), "```", ""]
    (out / "cli.md").write_text("\n".join(lines))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "_generated")
    ap.add_argument("--images", action="store_true", help="also redraw the gallery's images in docs/gallery/")
    args = ap.parse_args(argv)
    start = time.monotonic()
    args.out.mkdir(parents=True, exist_ok=True)
    os.environ["COLUMNS"] = "100"  # argparse wraps help at the terminal's width: the same on every machine
    make_cli(args.out)
    figures = make_tutorial(args.out)
    figures["circuits"] = ", ".join(make_gallery(args.out, args.images))
    figures["version"] = hisnet.__version__
    (args.out / "figures.json").write_text(json.dumps(figures, indent=2) + "\n")
    print(f"make_docs: wrote {rel(args.out)} in {time.monotonic() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
