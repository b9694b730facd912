"""The hisnet error tree.

Every error hisnet raises on purpose derives from :class:`HisnetError`. Input errors carry
fields (file, line, column, YAML path, expected, found, hint) and build their message from them,
so tests assert on the fields and users read one consistent format::

    circuits/halfcar.yaml:42:15: error[unit] edges.v_left_top.bleed_diameter: expected a length, got '1.2 bar'
      >  42 |     bleed_diameter: 1.2 bar
      hint: write e.g. "1.2 mm"

An expected value or a found value that the message does not already state gets its own line
(``expected ...; found ...``). A warning (``severity="warning"``) is the same record: a circuit
that is legal but probably not what was meant, or a hard-physics event of a run.
"""

from __future__ import annotations

from dataclasses import dataclass


class HisnetError(Exception):
    """Base class of every error hisnet raises on purpose."""


@dataclass
class Issue:
    """One problem found in an input file: where it is, what was expected and what was found."""

    kind: str  # "schema", "unit", "topology", "value", "physics"
    path: str  # YAML path, e.g. "edges.v_left_top.bleed_diameter"
    message: str  # what is wrong, in one line
    file: str | None = None
    line: int | None = None  # 1-based
    column: int | None = None  # 1-based
    expected: str | None = None
    found: str | None = None
    hint: str | None = None
    source_line: str | None = None
    severity: str = "error"  # or "warning"

    def format(self) -> str:
        where = self.file or "<circuit>"
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        out = [f"{where}: {self.severity}[{self.kind}] {self.path}: {self.message}"]
        detail = []
        if self.expected and self.expected not in self.message:
            detail.append(f"expected {self.expected}")
        if self.found and self.found not in self.message:
            detail.append(f"found {self.found}")
        if detail:
            out.append("  " + "; ".join(detail))
        if self.source_line is not None and self.line is not None:
            out.append(f"  > {self.line:3d} | {self.source_line.rstrip()}")
        if self.hint:
            out.append(f"  hint: {self.hint}")
        return "\n".join(out)


class CircuitError(HisnetError):
    """One or more problems in a circuit file; ``issues`` lists them all."""

    def __init__(self, issues: list[Issue]):
        self.issues = list(issues)
        super().__init__("\n".join(i.format() for i in self.issues))

    @property
    def first(self) -> Issue:
        return self.issues[0]


class SchemaError(CircuitError):
    """A key is missing, unknown, duplicated or of the wrong type."""


class UnitError(CircuitError):
    """A quantity has the wrong dimension or cannot be parsed."""


class PhysicalError(CircuitError):
    """Values that are each legal but together physically impossible (a rod at least as wide as its
    bore, a piston resting on its end stop)."""


class TopologyError(CircuitError):
    """The hydraulic graph is inconsistent (dangling edge, unknown node, no compliance...)."""


class OutputError(HisnetError):
    """An output folder cannot be written without mixing or losing another run's files."""


class SolveError(HisnetError):
    """The integrator failed; the message names the time and, where known, the state."""

    def __init__(self, message: str, time: float | None = None, state: str | None = None):
        self.time = time
        self.state = state
        super().__init__(message)


class AnalysisError(HisnetError):
    """A transient or model that cannot give the figure asked for (too little signal, no such mode,
    no static equilibrium)."""


class InputError(Exception):
    """A bad argument or input file outside the circuit loader's checks (exit code 2)."""


#: exit codes of the command line and of a study's runs: success, bad input (a circuit file, a run
#: folder, an argument), a solver failure (results up to it are written), interrupted (Ctrl-C, SIGTERM)
EXIT_OK, EXIT_INPUT, EXIT_SOLVER, EXIT_INTERRUPT = 0, 2, 3, 130


# -- warnings ------------------------------------------------------------------------------------
class HisnetWarning(UserWarning):
    """Base class of every warning hisnet issues through :mod:`warnings`. ``issue`` is the
    :class:`Issue` it reports (file, line, YAML path), or None."""

    def __init__(self, message: str, issue: Issue | None = None):
        super().__init__(message)
        self.issue = issue


class InputWarning(HisnetWarning):
    """A circuit that is legal but probably not what was meant (a precharge above the static
    pressure, a spool that cannot open, a circuit with no compliance)."""


class PlausibilityWarning(InputWarning):
    """A value with a valid unit but a size out of proportion with the vehicle (a bore wider than
    the track, a pipe longer than many wheelbases)."""


class PhysicsWarning(HisnetWarning):
    """A run reached a limit of the model: the base of the run-event warnings below."""


class CavitationWarning(PhysicsWarning):
    """A node's pressure fell to the fluid's vapour pressure: a vapour cavity opened."""


class AccumulatorWarning(PhysicsWarning):
    """An accumulator emptied (no oil left: no compliance) or filled (its gas nearly all compressed)."""


class EndStopWarning(PhysicsWarning):
    """A cylinder's piston reached its bump or rebound stop."""


class SpoolStopWarning(PhysicsWarning):
    """A damper valve's spool reached its stop: the valve acts as a fixed orifice."""


#: Issue kind -> the warning class it is issued as (other kinds: InputWarning before a run,
#: PhysicsWarning during one)
WARNING_CLASSES: dict[str, type[HisnetWarning]] = {
    "plausibility": PlausibilityWarning,
    "cavitation": CavitationWarning,
    "accumulator": AccumulatorWarning,
    "end_stop": EndStopWarning,
    "spool": SpoolStopWarning,
}


def warning_class(issue: Issue, during_run: bool = False) -> type[HisnetWarning]:
    """The warning class an :class:`Issue` of severity ``"warning"`` is issued as."""
    return WARNING_CLASSES.get(issue.kind, PhysicsWarning if during_run else InputWarning)


def _caller_stacklevel() -> int:
    """The ``stacklevel`` that makes a warning point at the first frame outside the hisnet package
    (the user's call of ``hisnet.load``, ``assemble`` or ``simulate``)."""
    import os
    import sys

    package = os.path.dirname(os.path.abspath(__file__))
    frame = sys._getframe(1)
    level = 1
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(package + os.sep):
        frame = frame.f_back
        level += 1
    return level


def warn_issues(issues, during_run: bool = False) -> None:
    """Issue each warning :class:`Issue` of ``issues`` through :func:`warnings.warn`, with its class
    (see :data:`WARNING_CLASSES`), pointing at the user's code. The command line prints the same
    issues itself and silences these (see ``hisnet.faces.cli``)."""
    import warnings

    level = _caller_stacklevel()
    for issue in issues:
        if issue.severity != "warning":
            continue
        cls = warning_class(issue, during_run)
        warnings.warn(cls(issue.format(), issue), stacklevel=level)
