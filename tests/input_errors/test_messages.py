"""One bad-input file per message: each states the report it must produce, one test checks them all.

Each ``*.yaml`` here is a small valid circuit with one mistake, headed by comments::

    # <what is wrong>.
    # expect: <severity>[<kind>] <YAML path> at <line>:<column>     (no "at" when the file has no line)
    # message: <text the message contains>
    # hint: <text the hint contains>

The file is loaded and, if that passes, assembled, and each scenario's start state found (a
``start: steady`` that has none is an error at its ``start`` key); the expected issue must be among
the errors raised (or, for a warning, among the system's warnings). Every issue reported, expected or not,
must name file, line, column and path, and say what was expected, what was found and what to do.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import hisnet
from hisnet.analysis import start_state
from hisnet.errors import CircuitError, Issue

HERE = Path(__file__).resolve().parent
CASES = sorted(HERE.glob("*.yaml"))
EXPECT = re.compile(r"^# expect: (\w+)\[(\w+)\] (\S+)(?: at (\d+):(\d+))?$", re.M)


def report(path: Path) -> tuple[list[Issue], list[Issue]]:
    """(errors, warnings) of loading and assembling ``path`` and of its scenarios' start states."""
    try:
        system = hisnet.assemble(hisnet.load(path))
        for scenario in system.circuit.scenarios.values():
            start_state(system, scenario)
    except CircuitError as exc:
        return exc.issues, []
    return [], system.warning_issues


def complete(issue: Issue) -> list[str]:
    """The fields a message must have and this one lacks."""
    need = ("file", "line", "column", "expected", "found", "hint")
    return [f for f in need if getattr(issue, f) in (None, "")] + ([] if issue.message else ["message"])


def test_every_case_file_states_its_expectation():
    assert len(CASES) >= 30
    for path in CASES:
        assert EXPECT.search(path.read_text()), path.name


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_bad_input_reports_what_its_file_says(path):
    text = path.read_text()
    severity, kind, ypath, line, col = EXPECT.search(text).groups()
    message = re.search(r"^# message: (.*)$", text, re.M).group(1)
    hint = re.search(r"^# hint: (.*)$", text, re.M).group(1)
    errors, warnings = report(path)
    issues = errors if severity == "error" else warnings
    if severity == "warning":
        assert not errors, [e.format() for e in errors]
    ypath = "" if ypath == "<file>" else ypath
    matching = [i for i in issues if i.path == ypath and i.kind == kind and i.severity == severity]
    assert matching, [i.format() for i in errors + warnings]
    issue = matching[0]
    assert message in issue.message, issue.format()
    assert hint in (issue.hint or ""), issue.format()
    assert issue.file == str(path)
    if line is not None:
        assert (issue.line, issue.column) == (int(line), int(col)), issue.format()
    text_out = issue.format()
    assert text_out.startswith(f"{path}:{issue.line}:{issue.column}: {severity}[{kind}] {ypath}")
    assert f"hint: {issue.hint}" in text_out
    for other in errors + warnings:
        assert not complete(other), (complete(other), other.format())


def test_all_errors_of_a_file_are_reported_together():
    """Three independent mistakes in one file: one run of the loader reports all three."""
    text = (HERE / "unknown_key.yaml").read_text()
    text = text.replace("    bore: 30 mm\n", "").replace("precharge_volume: 200 ml", "precharge_volume: 200 bar")
    with pytest.raises(CircuitError) as info:
        hisnet.loads(text, file="three.yaml")
    paths = {i.path for i in info.value.issues}
    assert {"fluid.viscosty", "fluid.viscosity", "cylinders.ram.bore", "nodes.acc.precharge_volume"} <= paths
    assert str(info.value).count("three.yaml:") == len(info.value.issues) >= 4


def test_unknown_scenario_names_the_known_ones():
    circuit = hisnet.load(HERE / "unknown_key.yaml".replace("unknown_key", "isolated_node"))
    with pytest.raises(CircuitError) as info:
        circuit.scenario("rol")
    issue = info.value.first
    assert issue.path == "scenarios.rol" and issue.hint == "did you mean 'roll'?"
    assert issue.expected and issue.found == "'rol'"
