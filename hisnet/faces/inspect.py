"""What ``hisnet check`` prints: the assembled structure of a circuit, as data and as text.

``inspect_system(system)`` returns a dict (JSON-ready, SI values) with the state count by kind,
the nodes and edges as declared, the pipe segments, which fluid circuit each chamber belongs to,
and for each fluid circuit the oil it holds at the static pressure, its compliance and how its
chamber volume moves under unit corner motions::

    bounce  every corner +1 mm of strut compression (bump)
    roll    right side +1 mm, left side -1 mm (positive roll: right side down)
    pitch   front +1 mm, rear -1 mm (positive pitch: nose down)
    warp    front_left and rear_right +1 mm, front_right and rear_left -1 mm

(pitch and warp only for a body that pitches and four corners off both axes). The volume change
is ``sum(B s)`` over the circuit's nodes (``B``: piston areas, ``s``: corner compressions), and the
quasi-static pressure change is ``-dV/C`` with the circuit's compliance
``C = sum(V/beta(p_s) + dV/dp)`` (fluid, pipe walls and accumulator gas), as if every valve were
open: a quick check of the cross-connections, not a dynamic result. A roll-stiff, warp-free layout
shows large volume changes in roll and none in warp.

Fluid circuits are numbered from 1, in the order of their first declared node, as everywhere a
user reads them (``hisnet check``, ``hisnet draw``, assembly's warnings, the circuit files' comments).

``format_report(report)`` renders the dict as the text ``hisnet check`` prints.
"""

from __future__ import annotations

import math

import numpy as np

from hisnet.assembly.system import System, pipe_wave_speed
from hisnet.physics.components.chambers import annulus_area, piston_area

MM = 1e-3
ML = 1e-6
MPA = 1e6


def mode_patterns(system: System) -> dict[str, np.ndarray | None]:
    """Corner compressions (m per mm of motion, one entry per corner) of each unit mode, or None
    where the mode does not apply to the vehicle."""
    mech = system.mech
    sx, sy = np.sign(mech.x), np.sign(mech.y)
    modes: dict[str, np.ndarray | None] = {"bounce": np.ones(len(sx)) * MM, "roll": -sy * MM}
    modes["pitch"] = sx * MM if mech.has_pitch and np.any(sx) else None
    four_quadrants = len(sx) >= 4 and np.all(sx != 0) and np.all(sy != 0)
    modes["warp"] = sx * sy * MM if mech.has_pitch and four_quadrants else None
    if not np.any(sy):
        modes["roll"] = None
    return modes


def _pattern_text(system: System, s: np.ndarray) -> str:
    return ", ".join(f"{c} {v / MM:+.0f}" for c, v in zip(system.mech.corner_names, s))


def _node_detail(system: System, name: str) -> dict:
    el = system.circuit.nodes[name]
    v = el.values
    if el.type == "chamber":
        cyl = system.circuit.cylinders.get(v["cylinder"])
        out = {"cylinder": v["cylinder"], "side": v["side"]}
        if cyl is not None:
            area = piston_area(cyl["bore"]) if v["side"] == "top" else annulus_area(cyl["bore"], cyl["rod_diameter"])
            out.update(corner=cyl["corner"], area=area)
        return out
    if el.type == "accumulator":
        return {"precharge_pressure": v["precharge_pressure"], "precharge_volume": v["precharge_volume"]}
    if el.type == "reservoir":
        return {"pressure": v["pressure"]}
    if el.type in ("junction", "flow_source"):
        return {"volume": v["volume"]}
    return {}


def _edge_detail(el) -> dict:
    v = el.values
    if el.type == "pipe":
        return {k: v[k] for k in ("length", "inner_diameter", "model", "segments", "max_frequency", "friction")}
    if el.type == "orifice":
        return {"diameter": v["diameter"]}
    if el.type == "damper_valve":
        out = {"bleed_diameter": v["bleed_diameter"]}
        for d in ("forward", "reverse"):
            out[f"{d}_cracking_pressure"] = v[d]["cracking_pressure"] if v.get(d) else None
        return out
    return {}


def inspect_system(system: System) -> dict:
    """The assembled structure of ``system`` as a dict of SI values (see the module docstring)."""
    circuit = system.circuit
    y0 = system.initial_state()
    V, dV = system.node_volume(y0)
    n_p = system.n_p
    p_s = system.p_static
    beta = float(system.fluid.beta(p_s))
    node_index = {n: i for i, n in enumerate(system.node_names)}
    gas = np.zeros(n_p)
    for fam, idx in system.volume_terms:
        vg, _ = fam.gas_volume(np.full(len(idx), p_s))
        gas[idx] += vg

    def circuit_of(name: str) -> int | None:
        i = node_index[name]
        return int(system.fluid_circuit[i]) + 1 if i < n_p else None

    nodes = []
    for name, el in circuit.nodes.items():
        i = node_index[name]
        nodes.append(
            {
                "name": name,
                "type": el.type,
                "circuit": circuit_of(name),
                "volume": float(V[i]) if i < n_p else None,
                **_node_detail(system, name),
            }
        )
    edges = [
        {"name": n, "type": el.type, "from": el["from"], "to": el["to"], **_edge_detail(el)}
        for n, el in circuit.edges.items()
    ]
    pipes = []
    counts = {}  # flow states of each pipe: lumped segments (auto resolved), 1 resistive-inertive, 0 resistive
    for f in system.edge_families:
        if f.type_name == "pipe":
            counts.update(zip(f.names, f.n_seg))
    for n, el in circuit.edges.items():
        if el.type != "pipe":
            continue
        c = pipe_wave_speed(system, n)
        seg = counts[n]
        pipes.append(
            {
                "name": n,
                "model": el["model"],
                "segments": seg,
                "segment_length": el["length"] / max(seg, 1),
                "interior_nodes": [f"{n}[{k}]" for k in range(1, seg)],
                "wave_speed": c,
                "travel_time": el["length"] / c,
            }
        )
    cylinders = []
    for cname, cyl in circuit.cylinders.items():
        row = {"cylinder": cname, "corner": cyl["corner"], "top": None, "bottom": None}
        for name, el in circuit.nodes.items():
            if el.type == "chamber" and el["cylinder"] == cname:
                row[el["side"]] = {"node": name, "circuit": circuit_of(name)}
        cylinders.append(row)

    modes = mode_patterns(system)
    corner_of_node = system.B  # nodes x corners: dV/ds
    circuits = []
    for cid, members in enumerate(system.circuit_members):
        idx = np.array([node_index[m] for m in members], dtype=int)
        compliance = float(np.sum(V[idx] / beta + dV[idx]))
        motion = {}
        for mode, s in modes.items():
            if s is None:
                motion[mode] = None
                continue
            dvol = float(np.sum(corner_of_node[idx] @ s))
            motion[mode] = {"volume_change": dvol, "pressure_change": -dvol / compliance if compliance > 0 else None}
        declared = [m for m in members if m in circuit.nodes]
        circuits.append(
            {
                "id": cid + 1,
                "members": declared,
                "chambers": [m for m in declared if circuit.nodes[m].type == "chamber"],
                "accumulators": [m for m in declared if circuit.nodes[m].type == "accumulator"],
                "oil_volume": float(np.sum(V[idx])),
                "gas_volume": float(np.sum(gas[idx])),
                "compliance": compliance,
                "motion": motion,
            }
        )
    return {
        "name": circuit.name,
        "file": circuit.file,
        "n_states": system.n_states,
        "states": system.layout.count_by_kind(),
        "dofs": list(system.mech.dof_names),
        "static_pressure": p_s,
        "bulk_modulus_at_static": beta,
        "modes": {k: (None if s is None else _pattern_text(system, s)) for k, s in modes.items()},
        "nodes": nodes,
        "edges": edges,
        "pipes": pipes,
        "cylinders": cylinders,
        "circuits": circuits,
        "warnings": list(system.warnings) + extra_warnings(system, cylinders, circuits),
    }


def extra_warnings(system: System, cylinders: list[dict], circuits: list[dict]) -> list[str]:
    """Plausibility checks beyond assembly's: unused corners and chambers, circuits that no strut
    moves (an accumulator empty at rest is one of assembly's own warnings)."""
    out = []
    circuit = system.circuit
    with_cyl = {c["corner"] for c in cylinders}
    for corner in circuit.corners:
        if corner not in with_cyl:
            out.append(f"corner {corner!r} has no cylinder: its strut is spring and damper only")
    for c in cylinders:
        missing = [side for side in ("top", "bottom") if c[side] is None]
        if len(missing) == 2:
            out.append(f"cylinder {c['cylinder']!r} has no chamber node: it does not act on its corner")
        elif missing:
            out.append(
                f"cylinder {c['cylinder']!r} has no {missing[0]} chamber node: that side is not part of any circuit"
            )
    for c in circuits:
        if not c["chambers"]:
            out.append(f"fluid circuit {c['id']} has no chamber: no strut moves its fluid")
    return out


# -- text ----------------------------------------------------------------------------------------
def _fmt(value, unit: str, scale: float, digits: int = 4) -> str:
    if value is None:
        return "-"
    if isinstance(value, float) and math.isinf(value):
        return "inf"
    return f"{value / scale:.{digits}g} {unit}"


def _signed(x: float, digits: int) -> str:
    """``x`` with a sign and ``digits`` decimals, without a "-0.000" for a rounding residue."""
    return f"{round(x, digits) + 0.0:+.{digits}f}"


def _table(rows: list[list[str]], indent: str = "  ") -> list[str]:
    if not rows:
        return []
    widths = [max(len(r[k]) for r in rows) for k in range(len(rows[0]))]
    return [indent + "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]


def _node_text(n: dict) -> str:
    t = n["type"]
    if t == "chamber":
        corner = f", corner {n['corner']}" if "corner" in n else ""
        area = f", area {_fmt(n.get('area'), 'mm^2', 1e-6)}" if "area" in n else ""
        return f"cylinder {n['cylinder']} {n['side']}{corner}{area}"
    if t == "accumulator":
        return (
            f"precharge {_fmt(n['precharge_pressure'], 'MPa', MPA)}, gas {_fmt(n['precharge_volume'], 'ml', ML)}"
            " at precharge"
        )
    if t == "reservoir":
        return f"fixed pressure {_fmt(n['pressure'], 'MPa', MPA)}"
    if "volume" in n and t in ("junction", "flow_source"):
        return f"rigid volume {_fmt(n['volume'], 'ml', ML)}"
    return ""


def _edge_text(e: dict) -> str:
    t = e["type"]
    if t == "pipe":
        friction = "no friction" if e["friction"] == "none" else f"{e['friction']} friction"
        model = {
            "lumped": (
                f"auto segments (modes to {e['max_frequency']:g} Hz)"
                if e["segments"] == "auto"
                else f"{e['segments']} segments"
            )
            + f", {friction}",
            "resistive_inertive": f"resistive-inertive, {friction}",
            "resistive": "resistive",
        }[e["model"]]
        return f"length {_fmt(e['length'], 'm', 1.0)}, bore {_fmt(e['inner_diameter'], 'mm', MM)}, {model}"
    if t == "orifice":
        return f"diameter {_fmt(e['diameter'], 'mm', MM)}"
    if t == "damper_valve":
        spools = [
            f"{d} cracks at {_fmt(e[f'{d}_cracking_pressure'], 'MPa', MPA)}"
            for d in ("forward", "reverse")
            if e.get(f"{d}_cracking_pressure") is not None
        ]
        return ", ".join([f"bleed {_fmt(e['bleed_diameter'], 'mm', MM)}"] + (spools or ["no spools"]))
    return ""


def format_report(r: dict) -> str:
    """The text of ``hisnet check`` for a report of :func:`inspect_system`."""
    lines = [
        f"{r['name']}"
        + (f" ({r['file']})" if r.get("file") else "")
        + f": {r['n_states']} states, "
        + ", ".join(f"{k} {v}" for k, v in r["states"].items()),
        f"  degrees of freedom: {', '.join(r['dofs'])}",
        f"  static pressure {_fmt(r['static_pressure'], 'MPa', MPA)}, "
        f"bulk modulus there {_fmt(r['bulk_modulus_at_static'], 'MPa', MPA)}",
        "",
        f"nodes ({len(r['nodes'])})",
    ]
    rows = [["name", "type", "circuit", "oil volume", "details"]]
    for n in r["nodes"]:
        circ = "fixed" if n["circuit"] is None else str(n["circuit"])
        rows.append([n["name"], n["type"], circ, _fmt(n["volume"], "ml", ML), _node_text(n)])
    lines += _table(rows)
    lines += ["", f"edges ({len(r['edges'])})"]
    rows = [["name", "type", "from -> to", "details"]]
    for e in r["edges"]:
        rows.append([e["name"], e["type"], f"{e['from']} -> {e['to']}", _edge_text(e)])
    lines += _table(rows)
    if r["pipes"]:
        n_seg = sum(p["segments"] for p in r["pipes"])
        lines += ["", f"pipe segments ({n_seg} in {len(r['pipes'])} pipes)"]
        rows = [["pipe", "segments", "segment length", "wave speed", "travel time", "interior nodes"]]
        for p in r["pipes"]:
            inner = p["interior_nodes"]
            shown = f"{inner[0]} ... {inner[-1]}" if len(inner) > 2 else ", ".join(inner) or "none"
            rows.append(
                [
                    p["name"],
                    str(p["segments"]),
                    _fmt(p["segment_length"], "m", 1.0),
                    _fmt(p["wave_speed"], "m/s", 1.0),
                    _fmt(p["travel_time"], "ms", 1e-3),
                    shown,
                ]
            )
        lines += _table(rows)
    if r["cylinders"]:
        lines += ["", "chambers by corner"]
        rows = [["corner", "cylinder", "top chamber", "bottom chamber"]]
        for c in r["cylinders"]:
            cells = []
            for side in ("top", "bottom"):
                ch = c[side]
                cells.append("-" if ch is None else f"{ch['node']} (circuit {ch['circuit']})")
            rows.append([c["corner"], c["cylinder"]] + cells)
        lines += _table(rows)
    lines += ["", "fluid circuits (volume change per mm of corner motion; quasi-static pressure change)"]
    modes = r["modes"]
    for c in r["circuits"]:
        lines.append(f"  fluid circuit {c['id']}: {', '.join(c['members'])}")
        gas = f" + {_fmt(c['gas_volume'], 'ml', ML)} of gas" if c["gas_volume"] > 0 else ""
        lines.append(
            f"    holds {_fmt(c['oil_volume'], 'ml', ML)} of oil{gas} at the static pressure; "
            f"compliance {_fmt(c['compliance'], 'ml/MPa', ML / MPA)}"
        )
        rows = []
        for mode, m in c["motion"].items():
            if m is None:
                continue
            dp = "-" if m["pressure_change"] is None else f"{_signed(m['pressure_change'] / MPA, 4)} MPa"
            rows.append([f"{mode}:", f"{_signed(m['volume_change'] / ML, 3)} ml", dp, f"({modes[mode]})"])
        lines += _table(rows, indent="    ")
    na = [m for m, p in modes.items() if p is None]
    if na:
        lines.append(f"  {', '.join(na)}: not applicable to this vehicle (needs pitch and four corners)")
    lines.append("")
    if r["warnings"]:
        lines += [w if "warning[" in w else f"warning: {w}" for w in r["warnings"]]
    else:
        lines.append("no warnings")
    return "\n".join(lines)


__all__ = ["extra_warnings", "format_report", "inspect_system", "mode_patterns"]
