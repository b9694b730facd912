"""The hostile-input corpus: one case per way a user, a script or a broken disk can feed hisnet.

Each :class:`Case` builds its inputs in a fresh folder and gives the ``hisnet`` arguments; it
states what must come out: ``error`` (exit 2 with a located message), ``warning`` (exit 0 and a
warning that says so) or ``ok`` (a correct run). Whatever the case, a traceback or a hang is a
failure. ``tests/hostile/test_corpus.py`` runs every case in-process; ``tools/hostile.py`` runs
them as separate processes with a timeout and prints the counts.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
SMALL = HERE / "small.yaml"
HALFCAR = HERE.parents[1] / "circuits" / "halfcar.yaml"

#: a located error: ``file:line[:col]: error[kind]``, or argparse's ``argument --x:``, or an error line
#: that names the file or folder it is about
#: a printed warning (``warning[kind]`` of a located one, or ``warning:``), not the words "no warnings"
WARNED = re.compile(r"warning[\[:]")
LOCATED = re.compile(r"(\S+(:\d+(:\d+)?)?: error\[\w+\])|(error: argument )|(^error: .*(/|--))", re.M)


@dataclass
class Case:
    """One hostile input. ``make(folder)`` writes its files and returns the hisnet arguments."""

    name: str
    kind: str
    expect: str  # "error", "warning" or "ok"
    make: Callable[[Path], list[str]]
    needle: str = ""  # text the printed output must contain


def small(text_change: tuple[str, str] | None = None, append: str = "") -> Callable[[Path], str]:
    """A writer of the small circuit with one text replaced (the original must be there)."""

    def write(folder: Path) -> str:
        text = SMALL.read_text()
        if text_change is not None:
            old, new = text_change
            assert old in text, old
            text = text.replace(old, new, 1)
        path = folder / "c.yaml"
        path.write_text(text + append)
        return str(path)

    return write


def check_of(writer) -> Callable[[Path], list[str]]:
    return lambda d: ["check", writer(d)]


def quantity(old: str, new: str, needle: str = "", kind: str = "quantity", expect: str = "error") -> Case:
    return Case(f"{kind}: {new}", kind, expect, check_of(small((old, new))), needle)


def _bytes(name: str, data: bytes) -> Callable[[Path], list[str]]:
    def make(d: Path) -> list[str]:
        (d / name).write_bytes(data)
        return ["check", str(d / name)]

    return make


def _fifo(d: Path) -> list[str]:
    os.mkfifo(d / "fifo.yaml")
    return ["check", str(d / "fifo.yaml")]


def _study(body: str) -> Callable[[Path], list[str]]:
    def make(d: Path) -> list[str]:
        (d / "study.yaml").write_text(f"circuit: {SMALL}\nscenario: roll\n{body}")
        return ["sweep", str(d / "study.yaml"), "--out", str(d / "sweep")]

    return make


def _run_dir(summary=None, csv_text: str | None = None, raw_summary: str | None = None):
    def make(d: Path) -> list[str]:
        run = d / "run"
        run.mkdir()
        (run / "timeseries.csv").write_text(
            csv_text if csv_text is not None else "time [s],body.roll [rad]\n0,0\n1,1\n"
        )
        if raw_summary is not None:
            (run / "summary.json").write_text(raw_summary)
        elif summary is not None:
            (run / "summary.json").write_text(json.dumps(summary))
        return ["plot", str(run), "-o", str(d / "p.png")]

    return make


def _analyze_run(**kw):
    inner = _run_dir(**kw)

    def make(d: Path) -> list[str]:
        inner(d)
        return ["analyze", "--run", str(d / "run"), "--mode", "roll"]

    return make


def _run(*extra: str, out: Callable[[Path], str] | None = None) -> Callable[[Path], list[str]]:
    def make(d: Path) -> list[str]:
        args = ["run", str(SMALL), "-s", "roll", "--quiet", *extra]
        if out is not None:
            args += ["--out", out(d)]
        return args

    return make


def _afile(d: Path) -> str:
    (d / "afile").write_text("x")
    return str(d / "afile" / "sub")


def _dangling(d: Path) -> str:
    os.symlink(d / "nowhere" / "x", d / "link")
    return str(d / "link")


def _locked(d: Path) -> str:
    out = d / "locked"
    out.mkdir()
    (out / ".hisnet.lock").write_text("1\n")  # pid 1 (init) is always alive
    return str(out)


def _other_circuit_same_name(d: Path) -> list[str]:
    """A folder holding a run of another circuit file whose ``name:`` is the same."""
    out = d / "run"
    out.mkdir()
    (out / "timeseries.csv").write_text("time [s],body.roll [rad]\n0,0\n")
    meta = {"circuit_name": "small", "scenario": "roll", "circuit": str(d / "elsewhere.yaml")}
    (out / "summary.json").write_text(json.dumps({"meta": meta, "solver": {"status": "success"}}))
    return ["run", str(SMALL), "-s", "roll", "--quiet", "--out", str(out)]


def _garbage_results_row(d: Path) -> list[str]:
    """A sweep's results.csv with a garbage row, as a crash or an editor leaves it, on resume."""
    from hisnet.studies import RESULTS_CSV, STUDY_JSON, load_study
    from hisnet.studies.table import _prepare_folder

    (d / "study.yaml").write_text(
        f"circuit: {SMALL}\nscenario: roll\nparameters:\n  nodes.acc.precharge_pressure: [0.5 MPa]\n"
        "figures: [{peak: body.roll}]\n"
    )
    study = load_study(d / "study.yaml")
    _prepare_folder(study, d / "sweep")
    assert (d / "sweep" / STUDY_JSON).exists()
    with open(d / "sweep" / RESULTS_CSV, "a") as fh:
        fh.write("zz,not,a,row\n")
    return ["sweep", str(d / "study.yaml"), "--out", str(d / "sweep"), "--workers", "1"]


# -- the newer commands: frf, ride, handling, layouts, compare -------------------------------------
FULLCAR = HERE.parents[1] / "circuits" / "fullcar.yaml"
TRIAXLE = HERE.parents[1] / "circuits" / "triaxle.yaml"
#: a read-only place for everyone, root included (sysfs refuses new files): a folder that exists
#: and cannot be written, and one that cannot be created under it
READ_ONLY = Path("/sys")
#: a device that takes no bytes: every write fails with ENOSPC (a full disk), after the checks
FULL = "/dev/full"
#: the springs alone: a circuit without any hydraulics
NO_HYDRAULICS = ("--set", "cylinders=", "--set", "nodes=", "--set", "edges=")


def _frf(*extra: str, circuit: Path | str = SMALL) -> Callable[[Path], list[str]]:
    """``hisnet frf`` on the small circuit at four frequencies, then ``extra`` (a later -f wins)."""
    return lambda d: ["frf", str(circuit), "-f", "0.5:5:4", *extra]


def _frf_out(option: str, path: Callable[[Path], str]) -> Callable[[Path], list[str]]:
    return lambda d: ["frf", str(SMALL), "-f", "0.5:5:4", option, path(d)]


def _circuit_bytes(name: str, data: bytes, *args: str, command: str = "frf") -> Callable[[Path], list[str]]:
    """A circuit file of the given bytes given to ``command``."""

    def make(d: Path) -> list[str]:
        (d / name).write_bytes(data)
        return [command, str(d / name), *args]

    return make


#: a synthetic run with the ride channels: 2 s at 100 Hz
_RIDE_HEAD = (
    "time [s],body.bounce.ddot [m/s^2],body.roll.ddot [rad/s^2],tyre.left.load [N],"
    "tyre.left.dynamic_load [N],strut.left.compression [m]\n"
)


def _ride_dir(d: Path, rows: int = 200, head: str = _RIDE_HEAD) -> Path:
    import math

    run = d / "run"
    run.mkdir()
    lines = [
        f"{k / 100:.2f},{math.sin(k / 3):.6f},{math.cos(k / 5):.6f},{5000 + 100 * math.sin(k / 3):.3f},"
        f"{100 * math.sin(k / 3):.3f},{0.01 * math.sin(k / 7):.6f}"
        for k in range(rows)
    ]
    (run / "timeseries.csv").write_text(head + "\n".join(lines) + "\n")
    return run


def _ride(*extra: str, rows: int = 200, prepare: Callable[[Path], None] | None = None) -> Callable[[Path], list[str]]:
    def make(d: Path) -> list[str]:
        run = _ride_dir(d, rows)
        if prepare is not None:
            prepare(run)
        return ["ride", str(run), *extra]

    return make


def _ride_no_ddot(d: Path) -> list[str]:
    run = d / "run"
    run.mkdir()
    (run / "timeseries.csv").write_text(_TRACE + "".join(f"{k / 100},{k}\n" for k in range(100)))
    return ["ride", str(run)]


def _handling(*extra: str, circuit: Path = HALFCAR) -> Callable[[Path], list[str]]:
    return lambda d: ["handling", str(circuit), "--no-ramp", *extra]


def _layouts(*extra: str, circuit: Path = HALFCAR) -> Callable[[Path], list[str]]:
    return lambda d: ["layouts", str(circuit), *extra]


def _layouts_out(path: Callable[[Path], str]) -> Callable[[Path], list[str]]:
    return lambda d: ["layouts", str(HALFCAR), "--out", path(d)]


def _compare(*extra: str, circuits: tuple = (SMALL,)) -> Callable[[Path], list[str]]:
    return lambda d: ["compare", *map(str, circuits), "-s", "roll", "--no-stiffness", "--end-time", "0.01", *extra]


def _compare_bare(*extra: str) -> Callable[[Path], list[str]]:
    """``hisnet compare`` on the small circuit with ``extra`` alone (no scenario)."""
    return lambda d: ["compare", str(SMALL), *extra]


def _compare_out(path: Callable[[Path], str]) -> Callable[[Path], list[str]]:
    return lambda d: [*_compare()(d), "--out", path(d)]


def _a_file(d: Path, name: str = "afile") -> str:
    (d / name).write_text("x")
    return str(d / name)


def _a_folder(d: Path, name: str = "afolder") -> str:
    (d / name).mkdir()
    return str(d / name)


def _link_to_read_only(d: Path, name: str) -> str:
    """A link whose target would be a new file in the read-only place: writing through it fails."""
    os.symlink(READ_ONLY / "hisnet-corpus-nowhere", d / name)
    return str(d / name)


_GARBAGE = bytes(range(256)) * 4


def _springs_alone(d: Path) -> str:
    """The half car without cylinders, nodes or edges: a circuit file with no hydraulics."""
    import yaml

    tree = yaml.safe_load(HALFCAR.read_text())
    for key in ("cylinders", "nodes", "edges", "templates"):
        tree.pop(key, None)
    (d / "springs.yaml").write_text(yaml.safe_dump(tree))
    return str(d / "springs.yaml")


def _out_holding_folder(name: str) -> Callable[[Path], str]:
    """An output folder in which the file ``name`` the command writes is a folder already."""

    def make(d: Path) -> str:
        (d / "out" / name).mkdir(parents=True)
        return str(d / "out")

    return make


def _fed(flow: str = "0.1 l/s") -> Callable[[Path], str]:
    """A writer of the small circuit with a flow source `feed` joined to its junction and the
    roll scenario starting steady under that source's flow: no reservoir holds the circuit, so
    any flow but zero leaves it without a steady state."""

    def write(folder: Path) -> str:
        text = SMALL.read_text()
        for old, new in (
            (
                "  mid: {type: junction, volume: 2 ml}\n",
                "  mid: {type: junction, volume: 2 ml}\n  feed: {type: flow_source, volume: 1 ml}\n",
            ),
            ("edges:\n", "edges:\n  o3: {type: orifice, from: feed, to: mid, diameter: 1 mm}\n"),
            (
                "    output_interval: 1 ms\n",
                f"    output_interval: 1 ms\n    start: steady\n    flows: {{feed: {{flow: {flow}}}}}\n",
            ),
        ):
            assert old in text, old
            text = text.replace(old, new, 1)
        path = folder / "fed.yaml"
        path.write_text(text)
        return str(path)

    return write


_TRACE = "time [s],body.roll [rad]\n"
_DEEP = "[" * 100_000 + "]" * 100_000

CASES: list[Case] = [
    # -- quantities: one number, one unit, nothing left over ----------------------------------
    quantity("bore: 30 mm", "bore: 2,8 cm", "comma"),
    quantity("bore: 30 mm", "bore: 2 8 mm", "one number only"),
    quantity("bore: 30 mm", "bore: m", "must start with a number"),
    quantity("precharge_pressure: 0.5 MPa", "precharge_pressure: 0.6 MPa=1", "not a unit expression"),
    quantity("bore: 30 mm", "bore: 1.5.2 mm", "one number only"),
    quantity("bore: 30 mm", "bore: 9**9**9 m", "not a unit expression"),
    quantity("bore: 30 mm", "bore: 1e999 m", "not a finite number"),
    quantity("bore: 30 mm", "bore: " + "1" * 400 + " mm", "character"),
    quantity("bore: 30 mm", "bore: 30 mmm", "unknown unit"),
    quantity("bore: 30 mm", "bore: 30 MPa", "expected a length"),
    quantity("  bulk_modulus: 1500 MPa", "  bulk_modulus: 1500 MPa\n  air_fraction: .nan", "finite", "plain number"),
    quantity("  bulk_modulus: 1500 MPa", "  bulk_modulus: 1500 MPa\n  air_fraction: .inf", "finite", "plain number"),
    quantity(
        "  bulk_modulus: 1500 MPa",
        "  bulk_modulus: 1500 MPa\n  air_fraction: " + "9" * 400,
        "too large",
        "plain number",
    ),
    # a list where a name belongs (found by test_fuzz: it was a TypeError in the load reader)
    Case(
        "shape: a list as a load's kind",
        "shape",
        "error",
        check_of(small(("{kind: roll_moment,", "{kind: [roll_moment],"))),
        "found a list",
    ),
    # -- files: encodings, nesting, things that are not files ----------------------------------
    Case("file: Latin-1", "file", "error", _bytes("latin.yaml", "name: caf\xe9\n".encode("latin-1")), "not UTF-8"),
    Case("file: UTF-16", "file", "error", _bytes("u16.yaml", SMALL.read_text().encode("utf-16")), "UTF-16"),
    Case("file: lone surrogate", "file", "error", check_of(small(("name: small", 'name: "\\ud800"'))), "surrogate"),
    Case(
        "file: 200 nested brackets",
        "file",
        "error",
        check_of(small(("name: small", "name: " + "[" * 200 + "]" * 200))),
        "nested",
    ),
    Case("file: 100k nested brackets", "file", "error", _bytes("deep.yaml", f"name: {_DEEP}\n".encode()), "nested"),
    Case("file: FIFO", "file", "error", _fifo, "FIFO"),
    Case("file: a directory", "file", "error", lambda d: ["check", str(d)], "directory"),
    Case("file: a character device", "file", "error", lambda d: ["check", "/dev/zero"], "character device"),
    Case("file: missing", "file", "error", lambda d: ["check", str(d / "none.yaml")], "No such file"),
    Case("file: empty", "file", "error", _bytes("empty.yaml", b""), "mapping"),
    Case("file: NUL bytes", "file", "error", _bytes("nul.yaml", b"name: a\x00b\n"), "YAML"),
    Case(
        "file: python tag",
        "file",
        "error",
        check_of(small(("name: small", "name: !!python/object:os.system x"))),
        "YAML",
    ),
    Case(
        "file: billion laughs",
        "file",
        "error",
        check_of(
            small(
                (
                    "name: small",
                    "name: small\nl0: &a [x, x]\nl1: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
                    "l2: [*b, *b, *b, *b, *b, *b, *b, *b, *b]",
                )
            )
        ),
        "unknown key",
    ),
    # -- accepted, then ignored or overridden ------------------------------------------------
    Case(
        "ignored: flows for an accumulator",
        "ignored",
        "error",
        check_of(small(("    loads:", "    flows: {acc: {flow: 0.1 l/s}}\n    loads:"))),
        "flow_source",
    ),
    Case(
        "ignored: flows for a missing node",
        "ignored",
        "error",
        check_of(small(("    loads:", "    flows: {nowhere: {flow: 0.1 l/s}}\n    loads:"))),
        "no node named",
    ),
    Case(
        "ignored: also: equal to another parameter's path",
        "ignored",
        "error",
        _study(
            "parameters:\n  nodes.acc.precharge_pressure: {values: [0.3 MPa, 0.5 MPa], also: [initial.pressure]}\n"
            "  initial.pressure: [2 MPa]\nfigures: [{peak: body.roll}]\n"
        ),
        "silently override",
    ),
    Case(
        "ignored: --set templates.*",
        "ignored",
        "error",
        lambda d: ["check", str(HALFCAR), "--set", "templates.line.inner_diameter=8 mm"],
        "templates",
    ),
    Case(
        "ignored: initial pressure below vapour pressure",
        "ignored",
        "error",
        check_of(small(("pressure: 2 MPa", "pressure: 1 kPa"))),
        "vapour pressure",
    ),
    Case(
        "ignored: output interval above end_time/10",
        "ignored",
        "warning",
        check_of(small(("output_interval: 1 ms", "output_interval: 10 s"))),
        "sample",
    ),
    # -- command-line arguments, each checked like the file's value ---------------------------
    Case("argument: --end-time nan", "argument", "error", _run("--end-time", "nan"), "--end-time"),
    Case("argument: --end-time inf", "argument", "error", _run("--end-time", "inf"), "--end-time"),
    Case("argument: --end-time -1", "argument", "error", _run("--end-time", "-1"), "--end-time"),
    Case("argument: --end-time 3 furlongs", "argument", "error", _run("--end-time", "3 furlongs"), "--end-time"),
    Case("argument: --rtol -1", "argument", "error", _run("--rtol", "-1"), "--rtol"),
    Case("argument: --rtol 10", "argument", "error", _run("--rtol", "10"), "0.1"),
    Case("argument: --rtol nan", "argument", "error", _run("--rtol", "nan"), "--rtol"),
    Case("argument: --atol-scale -1", "argument", "error", _run("--atol-scale", "-1"), "--atol-scale"),
    Case("argument: --set x=[1", "argument", "error", _run("--set", "x=[1"), "not a plain YAML value"),
    Case("argument: --set &a *a", "argument", "error", _run("--set", "x=&a *a"), "not a plain YAML value"),
    Case(
        "argument: --set !!python",
        "argument",
        "error",
        _run("--set", "x=!!python/object/apply:os.system [ls]"),
        "not a plain YAML value",
    ),
    Case("argument: --set without =", "argument", "error", _run("--set", "nodes.acc"), "PATH=VALUE"),
    Case("argument: --set unknown path", "argument", "error", _run("--set", "nodes.acx.volume=1 ml"), "small.yaml:"),
    Case(
        "argument: --set list index out of range",
        "argument",
        "error",
        _run("--set", "scenarios.roll.loads[3].value=1 kN*m"),
        "no item [3]",
    ),
    Case("argument: --set malformed path", "argument", "error", _run("--set", "nodes..acc=1"), "malformed"),
    Case("argument: --set bad quantity", "argument", "error", _run("--set", "cylinders.ram.bore=2,8 cm"), "comma"),
    Case(
        "argument: --set on check, list index",
        "argument",
        "ok",
        lambda d: ["check", str(SMALL), "--set", "scenarios.roll.loads[0].value=6 kN*m"],
    ),
    Case(
        "argument: --set on modes",
        "argument",
        "ok",
        lambda d: ["modes", str(SMALL), "--set", "cylinders.ram.bore=32 mm"],
    ),
    Case(
        "argument: --set on stiffness",
        "argument",
        "ok",
        lambda d: ["stiffness", str(HALFCAR), "--set", "cylinders.left.bore=30 mm"],
    ),
    Case(
        "argument: --window nan",
        "argument",
        "error",
        lambda d: ["analyze", str(SMALL), "-s", "roll", "--window", "nan:1"],
        "--window",
    ),
    Case("argument: plot --time inf", "argument", "error", lambda d: [*_run_dir()(d), "--time", "0", "inf"], "--time"),
    Case(
        "argument: sweep --workers 0",
        "argument",
        "error",
        lambda d: ["sweep", str(d / "s.yaml"), "--out", str(d / "o"), "--workers", "0"],
        "--workers",
    ),
    Case(
        "argument: sweep --workers 1e9",
        "argument",
        "error",
        lambda d: ["sweep", str(d / "s.yaml"), "--out", str(d / "o"), "--workers", "1000000000"],
        "--workers",
    ),
    # -- sizes and degenerate values, estimated before anything is allocated or run -----------
    Case("size: output_interval 1 ns", "size", "error", _run("--set", "scenarios.roll.output_interval=1 ns"), "GiB"),
    Case("size: end_time 1e9 s", "size", "error", _run("--end-time", "1e9"), "steps"),
    Case("size: max_step 1e-12 s", "size", "error", _run("--set", "solver.max_step=1e-12 s"), "steps"),
    Case("size: steps_per_cycle 1e9", "size", "error", _run("--set", "solver.steps_per_cycle=1e9"), "steps"),
    Case(
        "size: a 1e10-variant grid",
        "size",
        "error",
        _study(
            "parameters:\n  nodes.acc.precharge_pressure: {from: 0.3 MPa, to: 0.6 MPa, steps: 100000}\n"
            "  initial.pressure: {from: 1.5 MPa, to: 2.5 MPa, steps: 100000}\nfigures: [{peak: body.roll}]\n"
        ),
        "variants",
    ),
    Case(
        "size: 1e9 Latin-hypercube samples",
        "size",
        "error",
        _study(
            "latin_hypercube: {samples: 1000000000}\nparameters:\n"
            "  nodes.acc.precharge_pressure: {from: 0.3 MPa, to: 0.6 MPa}\nfigures: [{peak: body.roll}]\n"
        ),
        "samples",
    ),
    Case(
        "size: body mass 1 ug",
        "size",
        "warning",
        lambda d: ["check", str(SMALL), "--set", "vehicle.body.mass=1 ug"],
        "time scale",
    ),
    Case(
        "size: tyre stiffness 1e15 N/m",
        "size",
        "warning",
        lambda d: ["check", str(SMALL), "--set", "vehicle.corners.left.tyre_stiffness=1e15 N/m"],
        "time scale",
    ),
    Case(
        "size: segments auto with max_frequency 1e9 Hz",
        "size",
        "warning",
        lambda d: [
            "check",
            str(SMALL),
            "--set",
            "edges.line.segments=auto",
            "--set",
            "edges.line.max_frequency=1e9 Hz",
        ],
        "max_frequency",
    ),
    Case(
        "size: check sees the memory a run needs",
        "size",
        "error",
        lambda d: ["check", str(SMALL), "--set", "scenarios.roll.output_interval=1 ns"],
        "GiB",
    ),
    # -- plausibility: a valid unit, a size no vehicle has ---------------------------------------
    Case(
        "plausibility: bore 28 furlongs",
        "plausibility",
        "warning",
        lambda d: ["check", str(HALFCAR), "--set", "cylinders.left.bore=28 furlongs"],
        "bore",
    ),
    Case(
        "plausibility: stroke 200 m",
        "plausibility",
        "warning",
        check_of(small(("stroke: 200 mm", "stroke: 200 m"))),
        "stroke",
    ),
    Case(
        "plausibility: pipe 1 km", "plausibility", "warning", check_of(small(("length: 1 m", "length: 1 km"))), "pipe"
    ),
    Case(
        "plausibility: 200 l of gas",
        "plausibility",
        "warning",
        check_of(small(("precharge_volume: 200 ml", "precharge_volume: 200 l"))),
        "gas",
    ),
    # -- output paths, locks, runs of others ------------------------------------------------
    Case("output: --out under a file", "output", "error", _run(out=_afile), "not a folder"),
    Case("output: --out a dangling link", "output", "error", _run(out=_dangling), "dangling"),
    Case("output: --out locked by another run", "output", "error", _run(out=_locked), "another run"),
    Case("output: another circuit with the same name", "output", "error", _other_circuit_same_name, "another run"),
    Case(
        "output: draw -o under a file",
        "output",
        "error",
        lambda d: ["draw", str(SMALL), "-o", _afile(d) + ".png"],
        "not a folder",
    ),
    Case(
        "output: plot -o under a file",
        "output",
        "error",
        lambda d: [*_run_dir()(d)[:2], "-o", _afile(d) + ".png"],
        "not a folder",
    ),
    Case("output: schema -o under a file", "output", "error", lambda d: ["schema", "-o", _afile(d)], "not a folder"),
    Case(
        "output: sweep --out under a file",
        "output",
        "error",
        lambda d: ["sweep", str(SMALL), "--out", _afile(d)],
        "not a folder",
    ),
    # -- corrupt run folders and results tables ---------------------------------------------
    Case("corrupt: summary.json a list", "corrupt", "error", _run_dir(summary=[1, 2]), "a list"),
    Case("corrupt: summary.json null", "corrupt", "error", _run_dir(raw_summary="null"), "null"),
    Case("corrupt: meta a list", "corrupt", "error", _run_dir(summary={"meta": [1]}), "'meta'"),
    Case("corrupt: summary.json 100k deep", "corrupt", "error", _run_dir(raw_summary=_DEEP), "summary.json"),
    Case("corrupt: summary.json truncated", "corrupt", "error", _run_dir(raw_summary='{"meta": {"ci'), "JSON"),
    Case("corrupt: header-only CSV", "corrupt", "error", _run_dir(csv_text=_TRACE), "without samples"),
    Case("corrupt: all-NaN CSV", "corrupt", "error", _run_dir(csv_text=_TRACE + "nan,nan\nnan,nan\n"), "finite"),
    Case("corrupt: ragged CSV", "corrupt", "error", _run_dir(csv_text=_TRACE + "0,0\n0.1\n"), "row 3"),
    Case("corrupt: time going back", "corrupt", "error", _run_dir(csv_text=_TRACE + "0,0\n1,0\n0.5,0\n"), "time"),
    Case("corrupt: analyze --run of a list summary", "corrupt", "error", _analyze_run(summary=[1]), "a list"),
    Case("corrupt: garbage row in a sweep's results.csv", "corrupt", "error", _garbage_results_row, "line 2"),
    # -- frf: every option, the circuit it needs, the files it writes -----------------------
    Case("frf: --frequencies 0.5:inf:4", "frf", "error", _frf("-f", "0.5:inf:4"), "--frequencies"),
    Case("frf: --frequencies nan:5:4", "frf", "error", _frf("-f", "nan:5:4"), "--frequencies"),
    Case("frf: --frequencies 0:5:4", "frf", "error", _frf("-f", "0:5:4"), "--frequencies"),
    Case("frf: --frequencies -1:5:4", "frf", "error", _frf("-f", "-1:5:4"), "--frequencies"),
    Case("frf: --frequencies 5:0.5:4", "frf", "error", _frf("-f", "5:0.5:4"), "--frequencies"),
    Case("frf: --frequencies N 1", "frf", "error", _frf("-f", "0.5:5:1"), "--frequencies"),
    Case("frf: --frequencies N 1e12", "frf", "error", _frf("-f", "0.5:5:1000000000000"), "--frequencies"),
    Case("frf: --frequencies 0.5:1e300:4", "frf", "error", _frf("-f", "0.5:1e300:4"), "--frequencies"),
    Case("frf: --frequencies two fields", "frf", "error", _frf("-f", "0.5:5"), "--frequencies"),
    Case("frf: --frequencies garbage", "frf", "error", _frf("-f", "a:b:c"), "--frequencies"),
    Case("frf: --input unknown", "frf", "error", _frf("-i", "yaw_moment"), "--input"),
    Case("frf: --input pitch on a half car", "frf", "error", _frf("-i", "pitch_moment"), "--input"),
    Case("frf: --output unknown", "frf", "error", _frf("-o", "body.yaw"), "--output"),
    Case("frf: --output a pattern matching nothing", "frf", "error", _frf("-o", "zz*"), "--output"),
    Case("frf: --amplitude 0", "frf", "error", _frf("-a", "0 N*m"), "--amplitude"),
    Case("frf: --amplitude -1 kN*m", "frf", "error", _frf("-a", "-1 kN*m"), "--amplitude"),
    Case("frf: --amplitude nan", "frf", "error", _frf("-a", ".nan N*m"), "--amplitude"),
    Case("frf: --amplitude inf", "frf", "error", _frf("-a", "1e999 N*m"), "--amplitude"),
    Case("frf: --amplitude wrong unit", "frf", "error", _frf("-a", "20 kN"), "--amplitude"),
    Case("frf: --amplitude no unit", "frf", "error", _frf("-a", "20"), "--amplitude"),
    Case("frf: --harmonics 0", "frf", "error", _frf("-a", "1 kN*m", "--harmonics", "0"), "--harmonics"),
    Case("frf: --harmonics -3", "frf", "error", _frf("-a", "1 kN*m", "--harmonics", "-3"), "--harmonics"),
    Case("frf: --harmonics 1e6", "frf", "error", _frf("-a", "1 kN*m", "--harmonics", "1000000"), "--harmonics"),
    Case("frf: --harmonics without --amplitude", "frf", "error", _frf("--harmonics", "5"), "--amplitude"),
    Case("frf: --method without --amplitude", "frf", "error", _frf("--method", "time_domain"), "--amplitude"),
    Case("frf: --method unknown", "frf", "error", _frf("-a", "1 kN*m", "--method", "shooting"), "--method"),
    Case(
        "frf: --harmonics with --method time_domain",
        "frf",
        "error",
        _frf("-a", "1 kN*m", "--method", "time_domain", "--harmonics", "5"),
        "--harmonics",
    ),
    Case("frf: circuit missing", "frf", "error", lambda d: ["frf", str(d / "none.yaml")], "No such file"),
    Case("frf: circuit a directory", "frf", "error", lambda d: ["frf", str(d)], "directory"),
    Case("frf: circuit empty", "frf", "error", _circuit_bytes("e.yaml", b""), "mapping"),
    Case("frf: circuit binary", "frf", "error", _circuit_bytes("b.yaml", _GARBAGE), "UTF-8"),
    Case("frf: --set of an unknown path", "frf", "error", _frf("--set", "nodes.nope.volume=1 ml"), "small.yaml:"),
    Case("frf: no hydraulics", "frf", "ok", _frf(*NO_HYDRAULICS)),
    Case("frf: --csv in a read-only folder", "frf", "error", _frf_out("--csv", lambda d: f"{READ_ONLY}/h.csv"), "/sys"),
    Case("frf: --csv a read-only file", "frf", "error", _frf_out("--csv", lambda d: "/proc/version"), "/proc"),
    Case("frf: --csv an existing folder", "frf", "error", _frf_out("--csv", _a_folder), "is a folder"),
    Case("frf: --csv under a file", "frf", "error", _frf_out("--csv", lambda d: _a_file(d) + "/x.csv"), "not a folder"),
    Case("frf: --csv on a full disk", "frf", "error", _frf_out("--csv", lambda d: FULL), FULL),
    Case(
        "frf: --csv through a link into a read-only place",
        "frf",
        "error",
        _frf_out("--csv", lambda d: _link_to_read_only(d, "h.csv")),
        "h.csv",
    ),
    Case("frf: --plot .xyz", "frf", "error", _frf_out("--plot", lambda d: str(d / "b.xyz")), "--plot"),
    Case("frf: --plot no suffix", "frf", "error", _frf_out("--plot", lambda d: str(d / "bode")), "--plot"),
    Case(
        "frf: --plot in a read-only folder", "frf", "error", _frf_out("--plot", lambda d: f"{READ_ONLY}/b.png"), "/sys"
    ),
    Case(
        "frf: --plot an existing folder",
        "frf",
        "error",
        _frf_out("--plot", lambda d: _a_folder(d, "bode.png")),
        "is a folder",
    ),
    Case("frf: --plot on a full disk", "frf", "error", _frf_out("--plot", lambda d: FULL), "--plot"),
    # -- ride: a saved run, its --skip, the figure it writes into the run ---------------------
    Case("ride: --skip nan", "ride", "error", _ride("--skip", "nan"), "--skip"),
    Case("ride: --skip inf", "ride", "error", _ride("--skip", "inf"), "--skip"),
    Case("ride: --skip -1", "ride", "error", _ride("--skip", "-1"), "--skip"),
    Case("ride: --skip 1e9", "ride", "error", _ride("--skip", "1e9"), "--skip"),
    Case("ride: --skip 1.9 of a 2 s run", "ride", "error", _ride("--skip", "1.95"), "--skip"),
    Case("ride: --skip furlongs", "ride", "error", _ride("--skip", "3 furlongs"), "--skip"),
    Case("ride: a run without acceleration channels", "ride", "error", _ride_no_ddot, ".ddot"),
    Case("ride: run dir missing", "ride", "error", lambda d: ["ride", str(d / "none")], "no such file"),
    Case("ride: run dir a file", "ride", "error", lambda d: ["ride", _a_file(d)], "afile"),
    Case("ride: a circuit file for the run dir", "ride", "error", lambda d: ["ride", str(SMALL)], "small.yaml"),
    Case("ride: too few samples", "ride", "error", _ride("--skip", "0", rows=10), "samples"),
    Case(
        "ride: --plot where ride_spectra.png is a folder",
        "ride",
        "error",
        _ride("--skip", "0", "--plot", prepare=lambda run: (run / "ride_spectra.png").mkdir()),
        "ride_spectra.png",
    ),
    Case(
        "ride: --plot where ride_spectra.png links into a read-only place",
        "ride",
        "error",
        _ride("--skip", "0", "--plot", prepare=lambda run: _link_to_read_only(run, "ride_spectra.png")),
        "ride_spectra.png",
    ),
    Case("ride: ok", "ride", "ok", _ride("--skip", "0.5")),
    # -- handling: the roll axis it needs, its scenarios -------------------------------------
    Case("handling: no roll axis", "handling", "error", _handling(circuit=SMALL), "cg_height"),
    Case("handling: --scenario unknown", "handling", "error", _handling("-s", "nope"), "nope"),
    Case(
        "handling: --scenario without a lateral acceleration",
        "handling",
        "error",
        _handling("-s", "roll_50kNm"),
        "lateral",
    ),
    Case(
        "handling: --set cg_height nan",
        "handling",
        "error",
        _handling("--set", "vehicle.body.cg_height=.nan m"),
        "halfcar.yaml",
    ),
    Case(
        "handling: --set cg_height -1 m",
        "handling",
        "error",
        _handling("--set", "vehicle.body.cg_height=-1 m"),
        "halfcar.yaml",
    ),
    Case(
        "handling: circuit missing", "handling", "error", lambda d: ["handling", str(d / "none.yaml")], "No such file"
    ),
    Case(
        "handling: circuit binary", "handling", "error", _circuit_bytes("b.yaml", _GARBAGE, command="handling"), "UTF-8"
    ),
    # -- layouts: the base circuit, every option, the folder it writes ------------------------
    Case("layouts: --max-circuits 0", "layouts", "error", _layouts("-k", "0"), "--max-circuits"),
    Case("layouts: --max-circuits -1", "layouts", "error", _layouts("-k", "-1"), "--max-circuits"),
    Case("layouts: --max-circuits 2.5", "layouts", "error", _layouts("-k", "2.5"), "--max-circuits"),
    Case(
        "layouts: 12 chambers in 12 circuits",
        "layouts",
        "error",
        _layouts("-k", "12", circuit=TRIAXLE),
        "--max-circuits",
    ),
    Case("layouts: --top -1", "layouts", "error", _layouts("--top", "-1"), "--top"),
    Case("layouts: --files -1", "layouts", "error", _layouts("--files", "-1", "--out", "x"), "--files"),
    Case("layouts: --files without --out", "layouts", "error", _layouts("--files", "2"), "--out"),
    Case("layouts: --rank garbage", "layouts", "error", _layouts("--rank", "roll"), "--rank"),
    Case("layouts: --rank unknown mode", "layouts", "error", _layouts("--rank", "yaw:max"), "--rank"),
    Case("layouts: --rank pitch on a half car", "layouts", "error", _layouts("--rank", "pitch:max"), "--rank"),
    Case("layouts: one cylinder", "layouts", "error", _layouts(circuit=SMALL), "small.yaml"),
    Case("layouts: no hydraulics", "layouts", "error", lambda d: ["layouts", _springs_alone(d)], "springs.yaml"),
    Case("layouts: base missing", "layouts", "error", lambda d: ["layouts", str(d / "none.yaml")], "No such file"),
    Case("layouts: base a directory", "layouts", "error", lambda d: ["layouts", str(d)], "directory"),
    Case("layouts: base empty", "layouts", "error", _circuit_bytes("e.yaml", b"", command="layouts"), "mapping"),
    Case("layouts: --out read-only", "layouts", "error", _layouts_out(lambda d: str(READ_ONLY)), "/sys"),
    Case("layouts: --out under read-only", "layouts", "error", _layouts_out(lambda d: f"{READ_ONLY}/lay"), "/sys"),
    Case("layouts: --out an existing file", "layouts", "error", _layouts_out(_a_file), "afile"),
    Case(
        "layouts: --out whose layouts.csv is a folder",
        "layouts",
        "error",
        _layouts_out(_out_holding_folder("layouts.csv")),
        "layouts.csv",
    ),
    Case("layouts: ok with --out", "layouts", "ok", _layouts_out(lambda d: str(d / "lay"))),
    # -- compare: every file, the scenario, the end time, the folder it writes ---------------
    Case("compare: --end-time nan", "compare", "error", _compare("--end-time", "nan"), "--end-time"),
    Case("compare: --end-time inf", "compare", "error", _compare("--end-time", "inf"), "--end-time"),
    Case("compare: --end-time 0", "compare", "error", _compare("--end-time", "0"), "--end-time"),
    Case("compare: --end-time -1", "compare", "error", _compare("--end-time", "-1"), "--end-time"),
    Case("compare: --end-time 1e9", "compare", "error", _compare("--end-time", "1e9"), "steps"),
    Case("compare: --end-time furlongs", "compare", "error", _compare("--end-time", "3 furlongs"), "--end-time"),
    Case("compare: --scenario unknown", "compare", "error", _compare("-s", "nope"), "nope"),
    Case(
        "compare: the second file missing",
        "compare",
        "error",
        lambda d: _compare(circuits=(SMALL, d / "none.yaml"))(d),
        "none.yaml",
    ),
    Case(
        "compare: the second file lacks the scenario",
        "compare",
        "error",
        _compare(circuits=(SMALL, HALFCAR)),
        "halfcar.yaml",
    ),
    Case(
        "compare: the second file binary",
        "compare",
        "error",
        lambda d: _compare(circuits=(SMALL, _circuit_bytes("b.yaml", _GARBAGE)(d)[1]))(d),
        "UTF-8",
    ),
    Case("compare: --out read-only", "compare", "error", _compare_out(lambda d: str(READ_ONLY)), "/sys"),
    Case("compare: --out under read-only", "compare", "error", _compare_out(lambda d: f"{READ_ONLY}/cmp"), "/sys"),
    Case("compare: --out an existing file", "compare", "error", _compare_out(_a_file), "afile"),
    Case(
        "compare: --out under a file", "compare", "error", _compare_out(lambda d: _a_file(d) + "/cmp"), "not a folder"
    ),
    Case(
        "compare: --out whose compare.csv is a folder",
        "compare",
        "error",
        _compare_out(_out_holding_folder("compare.csv")),
        "compare.csv",
    ),
    Case("compare: ok with --out", "compare", "ok", _compare_out(lambda d: str(d / "cmp"))),
    # -- compare's frequency response, ride and handling: each option, and merits no file has ----
    Case("compare: nothing to compare", "compare", "error", _compare_bare("--no-stiffness"), "nothing to compare"),
    Case("compare: --frf without a colon", "compare", "error", _compare("--frf", "roll_moment"), "--frf"),
    Case("compare: --frf with an empty output", "compare", "error", _compare("--frf", "roll_moment:"), "--frf"),
    Case("compare: --frf an unknown input", "compare", "error", _compare("--frf", "yaw_moment:body.roll"), "--frf"),
    Case("compare: --frf an unknown output", "compare", "error", _compare("--frf", "roll_moment:body.yaw"), "--frf"),
    Case(
        "compare: --frequencies without --frf", "compare", "error", _compare("--frequencies", "1:5:4"), "--frequencies"
    ),
    Case(
        "compare: --frequencies N of 1",
        "compare",
        "error",
        _compare("--frf", "roll_moment:body.roll", "-f", "1:5:1"),
        "--frequencies",
    ),
    Case(
        "compare: --frequencies backwards",
        "compare",
        "error",
        _compare("--frf", "roll_moment:body.roll", "-f", "5:1:4"),
        "--frequencies",
    ),
    Case("compare: --ride no file has", "compare", "error", _compare("--ride", "rough_road"), "--ride"),
    Case("compare: --skip without --ride", "compare", "error", _compare("--skip", "0.1"), "--skip"),
    Case("compare: --skip negative", "compare", "error", _compare("--ride", "roll", "--skip", "-1"), "--skip"),
    Case(
        "compare: --skip past the ride's end",
        "compare",
        "error",
        _compare_bare("--ride", "roll", "--skip", "1", "--no-stiffness"),
        "--skip",
    ),
    Case("compare: --handling without a roll axis", "compare", "error", _compare("--handling"), "--handling"),
    Case("compare: --end-time without a run", "compare", "error", _compare_bare("--end-time", "0.01"), "--end-time"),
    Case(
        "compare: ok with --frf",
        "compare",
        "ok",
        lambda d: [*_compare("--frf", "roll_moment:body.roll", "-f", "0.5:5:4")(d), "--out", str(d / "cmp")],
    ),
    Case(
        "compare: ok with --ride", "compare", "ok", _compare_bare("--ride", "roll", "--skip", "0.01", "--no-stiffness")
    ),
    # -- start: a steady start that has no steady state, refused at its key before any run ---
    Case(
        "start: run, a source into a circuit without reservoir",
        "start",
        "error",
        lambda d: ["run", _fed()(d), "-s", "roll"],
        "grows without bound",
    ),
    Case("start: check finds it", "start", "error", lambda d: ["check", _fed()(d)], "fed.yaml:"),
    Case("start: compare refuses it", "start", "error", lambda d: ["compare", _fed()(d), "-s", "roll"], "start: rest"),
    Case("start: analyze refuses it", "start", "error", lambda d: ["analyze", _fed()(d), "-s", "roll"], "start"),
    Case("start: --set start=moving", "start", "error", _run("--set", "scenarios.roll.start=moving"), "steady"),
    Case(
        "start: a zero source flow is steady",
        "start",
        "ok",
        lambda d: ["run", _fed("0 l/s")(d), "-s", "roll", "--quiet"],
    ),
    Case("start: --set start=steady", "start", "ok", _run("--set", "scenarios.roll.start=steady")),
    # -- correct runs ------------------------------------------------------------------------
    Case("ok: check", "ok", "ok", lambda d: ["check", str(SMALL)]),
    Case("ok: run with --out", "ok", "ok", _run(out=lambda d: str(d / "out"))),
    Case(
        "ok: run with an index override",
        "ok",
        "ok",
        _run(
            "--set",
            "scenarios.roll.loads[0].value=6 kN*m",
            "--set",
            "scenarios.roll.loads.0.start=0.02 s",
            out=lambda d: str(d / "out"),
        ),
    ),
]
