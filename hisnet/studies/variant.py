"""Running one variant of a study in a worker: load, assemble, simulate, and the figures of its result."""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass
from typing import Any

from hisnet.errors import CircuitError, HisnetError

from .study import FigureSpec


# -- running one variant -------------------------------------------------------------------------
@dataclass
class Task:
    """Everything a worker needs to run one variant (picklable; the circuit travels as text)."""

    circuit_text: str
    circuit_file: str
    scenario: str
    end_time: float | None
    overrides: dict[str, Any]
    figures: list[FigureSpec]
    variant: int
    id: str


def run_variant(task: Task) -> dict:
    """Load, assemble and simulate one variant and compute its figures. Never raises for a
    failing variant: returns ``{"id", "status", "failure", "figures", "wall_s"}`` with status
    ``success``, ``partial`` (the run succeeded, some figures could not be computed: ``failure``
    says which and why), ``failed`` (no figures; the message says why) or ``interrupted`` (not to
    be recorded)."""
    from hisnet.assembly.system import assemble
    from hisnet.input.loader import loads
    from hisnet.run.solve import simulate

    t0 = time.perf_counter()
    figures: dict[str, float] = {}
    status, failure = "success", ""
    problems: list[str] = []
    try:
        circuit = loads(task.circuit_text, task.circuit_file, task.overrides)
        system = assemble(circuit)
        scenario = copy.copy(circuit.scenario(task.scenario))
        if task.end_time is not None:
            scenario.end_time = task.end_time
        result = simulate(system, scenario)
        status = result.solver["status"]
        if status == "success":
            figures, problems = compute_figures(task.figures, result, system)
            if problems:
                status, failure = "partial", "; ".join(problems)
        else:
            failure = _one_line(result.solver["message"]) or status
    except KeyboardInterrupt:
        status, failure = "interrupted", "interrupted"
    except CircuitError as exc:  # the override's line would point at the value it replaced: no lines
        status, failure = "failed", "; ".join(f"{i.path}: {i.message}" for i in exc.issues)
    except HisnetError as exc:
        status, failure = "failed", _one_line(str(exc))
    except Exception as exc:  # a variant must not stop the study: record what happened
        status, failure = "failed", _one_line(f"{type(exc).__name__}: {exc}")
    return {
        "id": task.id,
        "status": status,
        "failure": failure,
        "figures": figures,
        "wall_s": time.perf_counter() - t0,
    }


def compute_figures(specs: list[FigureSpec], result, system=None) -> tuple[dict[str, float], list[str]]:
    """The figure columns of one successful run, in SI, and the problems of the figures that
    could not be computed (``column: message``; their columns are left out). ``system`` is
    needed by static stiffness figures."""
    out: dict[str, float] = {}
    problems: list[str] = []
    for spec in specs:
        try:
            out.update(_figure(spec, result, system))
        except (HisnetError, KeyError) as exc:
            problems.append(f"{spec.kind} {spec.target}: {_one_line(str(exc).strip(chr(34) + chr(39)))}")
    return out, problems


def _figure(spec: FigureSpec, result, system) -> dict[str, float]:
    import numpy as np

    cols = [c for c, _ in spec.columns()]
    if spec.kind == "fit":
        from hisnet.analysis import fit_transient

        kw = {} if spec.window is None else {"window": spec.window}
        f = fit_transient(result, spec.target, relative_to_axle=spec.relative_to_axle, **kw)
        values = (f.natural_frequency_hz, f.damping_ratio, f.effective_stiffness, f.effective_damping, f.fit_r2)
        return {c: float(v) for c, v in zip(cols, values)}
    if spec.kind == "static_stiffness":
        from hisnet.analysis import static_stiffness

        return {cols[0]: float(static_stiffness(system, spec.target, tyres=spec.tyres).value)}
    if spec.kind == "handling":
        from hisnet.analysis.handling import static_roll_gradient

        return {cols[0]: float(static_roll_gradient(system))}
    x = result[spec.target]
    if spec.kind == "final":
        return {cols[0]: float(x[-1])}
    if spec.kind == "peak":
        i = int(np.nanargmax(np.abs(x)))
        value = abs(float(x[i]))
    elif spec.kind == "max":
        i = int(np.nanargmax(x))
        value = float(x[i])
    else:
        i = int(np.nanargmin(x))
        value = float(x[i])
    return {cols[0]: value, cols[1]: float(result.time[i])}


def _one_line(message: str) -> str:
    return "; ".join(line.strip() for line in message.splitlines() if line.strip())
