"""Hard-physics events of a run, found in its state history: what the model did at its limits.

``scan(system, t, Y)`` looks at the output samples ``Y`` (rows: states at times ``t``) and returns
one warning (:class:`~hisnet.errors.Issue`, severity ``"warning"``) per component and kind of
event, located at the YAML key that declared the component, naming the time it first happened:

* ``cavitation``: a node's pressure fell into the cavitation floor (within ``CAVITY_BAND`` of the
  fluid's vapour pressure, where a cavity opens: :mod:`hisnet.physics.fluid`);
* ``accumulator``: an accumulator emptied (its pressure fell to its precharge: no oil left, no
  compliance) or filled (its gas compressed below ``full_gas_fraction`` of the shell);
* ``end_stop``: a cylinder's piston reached its bump or rebound stop (:mod:`hisnet.physics.vehicle`);
* ``spool``: a damper-valve spool reached its stop (fully open: the valve is a fixed orifice);
* ``wheel_lift``: a unilateral tyre's load reached zero (the wheel left the road), or a bilateral
  tyre's load went negative (the tyre pulled its wheel down: it would have lifted).

Events are seen at the output samples: one shorter than ``output_interval`` can pass unseen.
:class:`hisnet.results.Result` keeps them, formatted, in ``meta["warnings"]`` and, as data
(``kind``, ``path``, ``time``, ``message``), in ``meta["events"]``.
"""

from __future__ import annotations

import numpy as np

from hisnet.errors import Issue
from hisnet.physics.fluid import CAVITY_BAND

FloatArray = np.ndarray


def _first(mask: np.ndarray) -> int | None:
    idx = np.flatnonzero(mask)
    return int(idx[0]) if len(idx) else None


def _duration(t: FloatArray, mask: np.ndarray) -> float:
    """Time spent with ``mask`` true, counting each sample as its interval."""
    if len(t) < 2:
        return 0.0
    dt = np.diff(t, append=t[-1] + (t[-1] - t[-2]))
    return float(np.sum(dt[mask]))


class _Report:
    def __init__(self, system):
        self.circuit = system.circuit
        self.issues: list[Issue] = []
        self.times: list[float] = []

    def add(self, el, key, kind, time, message, **kw):
        line, col = el.where(key) if el is not None else (None, None)
        lines = self.circuit.source_lines
        src = lines[line - 1] if line and line <= len(lines) else None
        path = (f"{el.path}.{key}" if key else el.path) if el is not None else ""
        self.issues.append(
            Issue(
                kind,
                path,
                message,
                file=self.circuit.file,
                line=line,
                column=col,
                source_line=src,
                severity="warning",
                **kw,
            )
        )
        self.times.append(float(time))


def _node_element(system, name: str):
    """The element that declared node ``name`` (a pipe for its interior nodes ``pipe[k]``)."""
    nodes, edges = system.circuit.nodes, system.circuit.edges
    if name in nodes:
        return nodes[name]
    return edges.get(name.split("[")[0])


def _cavitation(system, t, Y, P, rep: _Report) -> None:
    fl = system.fluid
    pv = fl.vapour_pressure
    for k, name in enumerate(system.node_names[: system.n_p]):
        p = P[:, k]
        inside = p < pv + CAVITY_BAND
        i = _first(inside)
        if i is None:
            continue
        j = int(np.argmin(p))
        frac = float(np.max(fl.cavity_volume_fraction(p)))
        rep.add(
            _node_element(system, name),
            None,
            "cavitation",
            t[i],
            f"node {name} fell to the vapour pressure ({pv / 1e3:.3g} kPa) at t = {t[i]:.3f} s: a cavity opened "
            f"(lowest {p[j] / 1e3:.3g} kPa at t = {t[j]:.3f} s, cavity up to {100 * frac:.2g} % of the oil volume, "
            f"{1e3 * _duration(t, inside):.3g} ms in all)",
            expected=f"pressures above the cavitation floor ({(pv + CAVITY_BAND) / 1e3:.3g} kPa)",
            found=f"{p[j] / 1e3:.3g} kPa",
            hint="a higher static pressure or precharge, a larger bleed or refill valve into the node, or a "
            "smaller load",
        )


def _accumulators(system, t, Y, P, rep: _Report) -> None:
    for fam, idx in system.volume_terms:
        p = P[:, idx]
        vg, _ = fam.gas_volume(p)
        for j, el in enumerate(fam.elements):
            p0, v0 = el["precharge_pressure"], el["precharge_volume"]
            name = el.name
            if p0 < system.p_static:
                empty = p[:, j] <= p0
                i = _first(empty)
                if i is not None:
                    m = int(np.argmin(p[:, j]))
                    rep.add(
                        el,
                        "precharge_pressure",
                        "accumulator",
                        t[i],
                        f"accumulator {name} emptied at t = {t[i]:.3f} s: its pressure fell to the precharge "
                        f"({p0 / 1e6:.3g} MPa) and it holds no oil, so its circuit lost that compliance (lowest "
                        f"{p[m, j] / 1e6:.3g} MPa at t = {t[m]:.3f} s, {1e3 * _duration(t, empty):.3g} ms empty)",
                        expected=f"a pressure above the precharge {p0 / 1e6:.3g} MPa",
                        found=f"{p[m, j] / 1e6:.3g} MPa",
                        hint="a lower precharge_pressure or a larger precharge_volume",
                    )
            limit = el["full_gas_fraction"] * v0
            full = vg[:, j] <= limit
            i = _first(full)
            if i is not None and vg[0, j] > limit:
                m = int(np.argmin(vg[:, j]))
                rep.add(
                    el,
                    "precharge_volume",
                    "accumulator",
                    t[i],
                    f"accumulator {name} full at t = {t[i]:.3f} s: its gas was compressed to "
                    f"{100 * vg[m, j] / v0:.3g} % of the shell at {p[m, j] / 1e6:.3g} MPa (t = {t[m]:.3f} s; full "
                    f"below {100 * el['full_gas_fraction']:.3g} %)",
                    expected=f"a gas volume above {limit * 1e6:.3g} ml",
                    found=f"{vg[m, j] * 1e6:.3g} ml",
                    hint="a larger precharge_volume, or a higher precharge_pressure",
                )


def _end_stops(system, t, Y, P, rep: _Report) -> None:
    if not len(system.stop_corner):
        return
    pb, pr = system.end_stop_penetration(Y[:, system.mq])
    s = (Y[:, system.mq] @ system.mech.S.T)[:, system.stop_corner]
    for c, name in enumerate(system.stop_cylinders):
        el = system.circuit.cylinders[name]
        for pen, which, limit in ((pb[:, c], "bump", system.s_bump[c]), (pr[:, c], "rebound", system.s_rebound[c])):
            i = _first(pen > 0.0)
            if i is None:
                continue
            m = int(np.argmax(pen))
            rep.add(
                el,
                "stroke",
                "end_stop",
                t[i],
                f"cylinder {name} reached its {which} stop at t = {t[i]:.3f} s: strut compression "
                f"{1e3 * s[i, c]:+.4g} mm against a travel of {1e3 * limit:+.4g} mm (deepest "
                f"{1e3 * pen[m]:.3g} mm into the stop at t = {t[m]:.3f} s)",
                expected=f"a strut compression within [{1e3 * system.s_rebound[c]:+.4g}, "
                f"{1e3 * system.s_bump[c]:+.4g}] mm",
                found=f"{1e3 * s[m, c]:+.4g} mm",
                hint="a longer stroke, a stiffer circuit (smaller accumulator), or a smaller input",
            )


def _spools(system, t, Y, P, rep: _Report) -> None:
    p_all = None
    for f in system.edge_families:
        if not (getattr(f, "n_spools", 0) or getattr(f, "n_static", 0)):
            continue
        spools = [(f.valve[i], f.sigma[i], f.x_max[i], Y[:, f.x.start + i]) for i in range(f.n_spools)]
        if f.n_static:  # a quasi-static spool's lift is its drop's (no state)
            if p_all is None:
                p_all = system.all_pressures(P)
            X = f.static_lifts(p_all[:, f.a] - p_all[:, f.z])
            spools += [(f.qs_valve[i], f.qs_sigma[i], f.qs_x_max[i], X[:, i]) for i in range(f.n_static)]
        for valve, sigma, x_max, x in spools:
            at_stop = x >= x_max
            k = _first(at_stop)
            if k is None:
                continue
            el = f.elements[valve]
            direction = "forward" if sigma > 0 else "reverse"
            rep.add(
                el,
                f"{direction}.max_lift",
                "spool",
                t[k],
                f"valve {el.name}: the {direction} spool reached its stop (fully open, max_lift "
                f"{1e3 * x_max:.3g} mm) at t = {t[k]:.3f} s and stayed there {1e3 * _duration(t, at_stop):.3g} "
                "ms: the valve then acts as a fixed orifice",
                expected=f"a lift below max_lift {1e3 * x_max:.3g} mm",
                found=f"{1e3 * float(x.max()):.3g} mm",
                hint="a larger max_lift or port_diameter if the damping should keep rising with the flow",
            )


def _wheel_lift(system, t, channels, rep: _Report) -> None:
    """A tyre's load (channel ``tyre.<corner>.load``) at zero: within the unilateral contact's
    smoothing band (:data:`hisnet.physics.vehicle.TYRE_EPS`), or below zero for a bilateral tyre."""
    from hisnet.physics.vehicle import TYRE_EPS

    mech = system.mech
    for j, name in enumerate(mech.corner_names):
        load = channels.get(f"tyre.{name}.load")
        if load is None:
            continue
        uni = bool(mech.unilateral[j])
        off = load <= mech.k_t[j] * TYRE_EPS if uni else load < 0.0
        i = _first(off)
        if i is None:
            continue
        el = system.circuit.corners.get(name)
        m = int(np.argmin(load))
        if uni:
            message = (
                f"the wheel of corner {name} left the road at t = {t[i]:.3f} s and stayed off "
                f"{1e3 * _duration(t, off):.3g} ms (its tyre's load reached zero)"
            )
            hint = "less input, or more roll stiffness on this axle, if the wheel should stay down"
        else:
            message = (
                f"the tyre of corner {name} pulled its wheel down from t = {t[i]:.3f} s (load "
                f"{load[m]:.4g} N at t = {t[m]:.3f} s): a real wheel would have lifted"
            )
            hint = "give the corner `tyre_contact: unilateral` to let the wheel leave the road"
        rep.add(
            el,
            "tyre_contact" if uni else "tyre_stiffness",
            "wheel_lift",
            t[i],
            message,
            expected="a tyre load above zero",
            found=f"{load[m]:.4g} N",
            hint=hint,
        )


def scan(
    system, t: FloatArray, Y: FloatArray, channels: dict | None = None, P: FloatArray | None = None
) -> list[tuple[float, Issue]]:
    """Every hard-physics event of a run, as (time of first occurrence, warning), in time order.
    ``channels`` (the run's, :mod:`hisnet.results`) lets it read the tyre loads for ``wheel_lift``;
    ``P``, the node pressures of ``Y``'s rows when the caller holds them (default: recovered)."""
    t = np.asarray(t, dtype=float)
    if len(t) == 0:
        return []
    rep = _Report(system)
    if P is None:
        P = system.pressures(Y)
    for check in (_cavitation, _accumulators, _end_stops, _spools):
        check(system, t, Y, P, rep)
    if channels:
        _wheel_lift(system, t, channels, rep)
    order = np.argsort(rep.times, kind="stable")
    return [(rep.times[i], rep.issues[i]) for i in order]


__all__ = ["scan"]
