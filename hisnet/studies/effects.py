"""Sensitivity of a study's figures to its parameters, and its plots (``sensitivity.png``, ``tornado.png``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .study import Parameter, Study


# -- sensitivity ---------------------------------------------------------------------------------
@dataclass
class Sensitivity:
    """How the parameters move one figure (see the module docstring for the method).

    ``effects``: parameter path -> change of the figure (its SI unit) from the low to the high
    end of the parameter's swept range, by the linear least-squares fit; ``standardized``: the
    same as a standardized regression coefficient; ``r2``: the fit's coefficient of
    determination; ``n``: successful variants used."""

    figure: str
    unit: str
    effects: dict[str, float]
    standardized: dict[str, float]
    r2: float
    n: int

    def ranked(self) -> list[tuple[str, float]]:
        """(parameter, effect), largest ``|effect|`` first."""
        return sorted(self.effects.items(), key=lambda kv: -abs(kv[1]))


def read_table(study: Study, rows: list[dict[str, str]]):
    """Parameter values and figure values of the successful rows, as float arrays by column."""
    import numpy as np

    ok = [row for row in rows if row["status"] in ("success", "partial")]
    params = {p.path: np.array([_num(row[p.column]) for row in ok]) for p in study.parameters if p.numeric}
    figs = {c: np.array([_num(row[c]) for row in ok]) for c, is_value in study.figure_columns() if is_value}
    return params, figs


def _num(s: str) -> float:
    return float(s) if s != "" else float("nan")


def sensitivity(params: dict[str, Any], figures: dict[str, Any]) -> list[Sensitivity]:
    """Rank the parameters by their effect on each figure.

    ``params``: path -> values (SI) over the successful variants; ``figures``: column -> values.
    For each figure, fits ``y = b0 + sum_j b_j z_j`` by least squares, with ``z_j`` parameter
    j scaled to 0..1 over its observed span, so ``b_j`` is the change in the figure across the
    parameter's range, others held. Parameters that take one value are left out. Needs more
    successful variants than parameters; otherwise returns an empty list.

    >>> import numpy as np
    >>> x1, x2 = np.array([0.0, 1, 0, 1]), np.array([0.0, 0, 2, 2])
    >>> s = sensitivity({"a": x1, "b": x2}, {"y [m]": 3 * x1 - 0.5 * x2})[0]
    >>> [(k, round(v, 9)) for k, v in s.ranked()], round(s.r2, 9)
    ([('a', 3.0), ('b', -1.0)], 1.0)
    """
    import numpy as np

    out = []
    for col, y in figures.items():
        keep = np.isfinite(y)
        names, Z = [], []
        for name, x in params.items():
            xk = x[keep]
            span = float(np.ptp(xk)) if len(xk) else 0.0
            if span > 0:
                names.append(name)
                Z.append((xk - xk.min()) / span)
        yk = y[keep]
        if not names or len(yk) <= len(names):
            continue
        A = np.column_stack([np.ones(len(yk))] + Z)
        coef, *_ = np.linalg.lstsq(A, yk, rcond=None)
        resid = yk - A @ coef
        ss_tot = float(np.sum((yk - yk.mean()) ** 2))
        r2 = 1.0 - float(resid @ resid) / ss_tot if ss_tot > 0 else 1.0
        sy = float(np.std(yk))
        effects = {n: float(b) for n, b in zip(names, coef[1:])}
        std = {n: float(b) * float(np.std(z)) / sy if sy > 0 else 0.0 for n, b, z in zip(names, coef[1:], Z)}
        name, _, unit = col.rpartition(" [")
        out.append(Sensitivity(name, unit.rstrip("]"), effects, std, r2, len(yk)))
    return out


#: engineering units for display (SI unit -> shown unit)
_DISPLAY = {
    "N*m/rad": "kN*m/rad",
    "Pa": "MPa",
    "m": "mm",
    "m^3": "ml",
    "m^2": "mm^2",
    "m^3/s": "l/min",
    "N/m": "kN/m",
    "N*m": "kN*m",
    "N": "kN",
}


def display(unit: str) -> tuple[str, float]:
    """(shown unit, factor from SI) for a column's SI unit."""
    shown = _DISPLAY.get(unit)
    if shown is None:
        return unit, 1.0
    from hisnet.results import unit_factor

    return shown, unit_factor(unit, shown)


def format_sensitivity(results: list[Sensitivity], parameters: list[Parameter]) -> str:
    """The ranking as a text table, in engineering units."""
    also = {p.path: len(p.also) for p in parameters}
    lines = []
    for s in results:
        shown, f = display(s.unit)
        lines.append(f"  {s.figure} [{shown}]  (linear fit R^2 {s.r2:.3f}, {s.n} variants)")
        width = max(len(_label(n, also)) for n in s.effects)
        for name, effect in s.ranked():
            lines.append(
                f"    {_label(name, also):<{width}}  {effect * f:+11.4g} {shown:<6}"
                f"  standardized {s.standardized[name]:+.3f}"
            )
    return "\n".join(lines)


def _label(path: str, also: dict[str, int]) -> str:
    return f"{path} (+{also[path]} more)" if also.get(path) else path


# -- figures -------------------------------------------------------------------------------------
def plot_sensitivity(study: Study, rows: list[dict[str, str]]):
    """A Figure: each figure value (rows of panels) against each numeric parameter (columns),
    one point per successful variant, in engineering units."""
    from matplotlib.figure import Figure

    params, figs = read_table(study, rows)
    pars = [p for p in study.parameters if p.numeric]
    if not pars or not figs:
        raise ValueError("nothing to plot: no numeric parameter or no figure")
    nr, nc = len(figs), len(pars)
    fig = Figure(figsize=(2.6 * nc + 0.8, 2.1 * nr + 0.8), layout="constrained")
    axes = fig.subplots(nr, nc, squeeze=False, sharex="col", sharey="row")
    for i, (col, y) in enumerate(figs.items()):
        name, _, unit = col.rpartition(" [")
        yshown, yf = display(unit.rstrip("]"))
        for j, p in enumerate(pars):
            ax = axes[i, j]
            xshown, xf = display(p.unit)
            ax.plot(params[p.path] * xf, y * yf, "o", ms=3.5, color="C0", alpha=0.8)
            ax.grid(True, alpha=0.3)
            if i == nr - 1:
                ax.set_xlabel(f"{p.path}\n[{xshown}]", fontsize="small")
            if j == 0:
                ax.set_ylabel(f"{name}\n[{yshown}]", fontsize="small")
            ax.tick_params(labelsize="x-small")
    n = len(next(iter(figs.values())))
    fig.suptitle(f"{study.circuit_name} / {study.scenario}: {n} successful variants")
    return fig


def plot_tornado(results: list[Sensitivity], parameters: list[Parameter], title: str = ""):
    """A Figure: per figure, the parameters' effects as horizontal bars, largest at the top
    (blue: the figure rises with the parameter, red: it falls)."""
    from matplotlib.figure import Figure

    if not results:
        raise ValueError("nothing to plot: no sensitivity")
    also = {p.path: len(p.also) for p in parameters}
    n_par = max(len(s.effects) for s in results)
    fig = Figure(figsize=(8.5, (0.32 * n_par + 0.9) * len(results) + 0.5), layout="constrained")
    axes = fig.subplots(len(results), 1, squeeze=False)[:, 0]
    for ax, s in zip(axes, results):
        shown, f = display(s.unit)
        ranked = s.ranked()[::-1]
        vals = [e * f for _, e in ranked]
        ax.barh(range(len(ranked)), vals, color=["C0" if v >= 0 else "C3" for v in vals])
        ax.set_yticks(range(len(ranked)), [_label(n, also) for n, _ in ranked], fontsize="small")
        ax.axvline(0.0, color="black", lw=0.8)
        ax.set_xlabel(f"change of {s.figure} across the parameter's range [{shown}]", fontsize="small")
        ax.set_title(f"{s.figure}  (linear fit R^2 {s.r2:.2f})", loc="left", fontsize="medium")
        ax.grid(True, axis="x", alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig


def write_sensitivity(study: Study, rows: list[dict[str, str]], out: Path) -> tuple[list[Sensitivity], list[Path]]:
    """Compute the ranking and write ``sensitivity.png`` and ``tornado.png`` into ``out``."""
    params, figs = read_table(study, rows)
    results = sensitivity(params, figs)
    written = []
    if figs and params and len(next(iter(figs.values()))) > 0:
        p = out / "sensitivity.png"
        plot_sensitivity(study, rows).savefig(p, dpi=110)
        written.append(p)
    if results:
        p = out / "tornado.png"
        plot_tornado(results, study.parameters, f"{study.circuit_name} / {study.scenario}").savefig(p, dpi=110)
        written.append(p)
    return results, written
