"""Plausibility: values with a valid unit but a size no vehicle has, compared with the vehicle itself.

Takes a loaded :class:`~hisnet.input.loader.Circuit` and gives warnings (:class:`~hisnet.errors.Issue`,
kind ``plausibility``, severity ``warning``) that name the key and its line. Nothing here refuses a
circuit: a test rig may be odd on purpose. The yardstick is the vehicle's own span
``S = max(track, wheelbase)`` (track from the corners' ``y``, wheelbase from their ``x``), so a
scale model and a truck are judged by their own size:

* a cylinder bore above ``S/5`` (300 mm on a 1.5 m track, ten times a strut cylinder's 30 mm) or
  below 2 mm;
* a stroke above ``S/2`` (0.75 m on a 1.5 m track; a road vehicle's wheel travel is 0.1 to 0.5 m);
* a pipe longer than ``20 S`` (30 m: a line crosses the car and runs along it, a few spans at
  most) or wider than ``S/10``;
* an accumulator whose gas volume is above 100 times, or below 1/1000 of, the oil of its fluid
  circuit (chambers at rest and lines; the paper's car has 200 ml of gas to about 0.4 l of oil);
* a body lighter than its wheels together, or a tyre more than 10^4 times its spring's stiffness;
* sizes below the smallest a suspension has (:data:`SMALLEST`), and a pipe's ``max_frequency``
  above 20 kHz (``segments: auto`` would cut it into thousands of segments).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from hisnet.errors import Issue

#: ratios to the vehicle's span S beyond which a size is reported (see the module docstring)
BORE_MAX, BORE_MIN = 1 / 5, 2e-3
STROKE_MAX = 1 / 2
PIPE_LENGTH_MAX, PIPE_DIAMETER_MAX = 20.0, 1 / 10
GAS_TO_OIL_MAX, GAS_TO_OIL_MIN = 100.0, 1e-3
TYRE_TO_SPRING_MAX = 1e4
#: Hz: a pipe resolved above the audible range is resolved for nothing a vehicle does
MAX_FREQUENCY = 20e3
#: (circuit section, element types or None for all, key, smallest plausible size in m, name): a strut
#: cylinder below 2 mm bore or 5 mm stroke, a line below 0.5 mm bore or 1 cm length, a hole below 10 um
SMALLEST = (
    ("cylinders", None, "bore", BORE_MIN, "a bore"),
    ("cylinders", None, "stroke", 5e-3, "a stroke"),
    ("edges", ("pipe",), "inner_diameter", 0.5e-3, "a pipe bore"),
    ("edges", ("pipe",), "length", 1e-2, "a pipe length"),
    ("edges", ("orifice",), "diameter", 1e-5, "an orifice"),
    ("edges", ("damper_valve",), "bleed_diameter", 1e-5, "a bleed hole"),
)

Locate = Callable[..., Issue]


def vehicle_span(circuit) -> float:
    """``max(track, wheelbase)`` in m from the corners' positions (0 for a single corner)."""
    ys = [c["y"] for c in circuit.corners.values()]
    xs = [c["x"] for c in circuit.corners.values()]
    if not ys:
        return 0.0
    span = max(max(ys) - min(ys), max(xs) - min(xs))
    return span if span > 0 else 2.0 * max(abs(y) for y in ys)  # one corner: its mirror image


def check(circuit, located: Locate) -> list[Issue]:
    """The plausibility warnings of ``circuit``; ``located(element, key, message, **kw)`` makes a
    warning Issue at the key's line."""
    out: list[Issue] = []
    span = vehicle_span(circuit)

    def warn(el, key, message, expected, hint):
        out.append(located(el, key, "warning", message, expected=expected, found=_mm(el[key]), hint=hint))

    if span > 0:
        s = f"the vehicle's span of {span:.3g} m (track or wheelbase)"
        for cyl in circuit.cylinders.values():
            bore, stroke = cyl.values.get("bore"), cyl.values.get("stroke")
            if bore is not None and bore > BORE_MAX * span:
                warn(
                    cyl,
                    "bore",
                    f"a bore of {_mm(bore)} is more than 1/5 of {s}",
                    f"a bore below {_mm(BORE_MAX * span)}",
                    "check the unit (mm, not m or furlongs)",
                )
            if stroke is not None and stroke > STROKE_MAX * span:
                warn(
                    cyl,
                    "stroke",
                    f"a stroke of {_mm(stroke)} is more than half of {s}: no wheel travels that far",
                    f"a stroke below {_mm(STROKE_MAX * span)}",
                    "check the unit (mm, not m)",
                )
        for e in circuit.edges.values():
            if e.type != "pipe":
                continue
            length, d = e.values.get("length"), e.values.get("inner_diameter")
            if length is not None and length > PIPE_LENGTH_MAX * span:
                warn(
                    e,
                    "length",
                    f"a pipe of {length:.4g} m is more than 20 times {s}",
                    f"a length below {PIPE_LENGTH_MAX * span:.3g} m",
                    "check the unit (m, not km or ft)",
                )
            if d is not None and d > PIPE_DIAMETER_MAX * span:
                warn(
                    e,
                    "inner_diameter",
                    f"an inner diameter of {_mm(d)} is more than 1/10 of {s}",
                    f"a diameter below {_mm(PIPE_DIAMETER_MAX * span)}",
                    "check the unit (mm, not cm or m)",
                )
    for group, types, key, low, what in SMALLEST:
        for el in getattr(circuit, group).values():
            x = el.values.get(key) if types is None or el.type in types else None
            if isinstance(x, (int, float)) and 0 < x < low:
                warn(
                    el,
                    key,
                    f"{what} of {_mm(x)} is smaller than any in a vehicle's suspension",
                    f"at least {_mm(low)}",
                    "check the unit (mm, not um or nm)",
                )
    for e in circuit.edges.values():
        f = e.values.get("max_frequency") if e.type == "pipe" else None
        if isinstance(f, (int, float)) and f > MAX_FREQUENCY:
            warn(
                e,
                "max_frequency",
                f"a max_frequency of {f:.4g} Hz is far above anything a vehicle's hydraulics respond to",
                f"at most {MAX_FREQUENCY:g} Hz",
                "the default, 400 Hz, holds the body and wheel modes; check the unit (Hz, not kHz)",
            )
    out += _gas_to_oil(circuit, located)
    out += _masses(circuit, located)
    return out


def _masses(circuit, located: Locate) -> list[Issue]:
    out = []
    unsprung = sum(c["unsprung_mass"] for c in circuit.corners.values())
    body = circuit.body.get("mass")
    if body is not None and unsprung > 0 and body < unsprung and circuit.corners:
        first = next(iter(circuit.corners.values()))
        issue = located(
            first,
            "unsprung_mass",
            "warning",
            f"the body ({body:.4g} kg) is lighter than its wheels together ({unsprung:.4g} kg)",
            expected="a body several times heavier than its wheels",
            found=f"body {body:.4g} kg",
            hint="check vehicle.body.mass and its unit (kg, not g or ug)",
        )
        issue.path = "vehicle.body.mass"
        where = _where(circuit.raw, ("vehicle", "body"), "mass")
        if where is not None:
            issue.line, issue.column = where
            issue.source_line = (
                circuit.source_lines[issue.line - 1] if issue.line <= len(circuit.source_lines) else None
            )
        out.append(issue)
    for c in circuit.corners.values():
        kt, ks = c["tyre_stiffness"], c["spring_stiffness"]
        if ks > 0 and kt > TYRE_TO_SPRING_MAX * ks:
            out.append(
                located(
                    c,
                    "tyre_stiffness",
                    "warning",
                    f"a tyre {kt / ks:.3g} times as stiff as its spring ({kt:.4g} N/m against {ks:.4g} N/m)",
                    expected=f"a tyre stiffness below {TYRE_TO_SPRING_MAX:g} times the spring's",
                    found=f"{kt:.4g} N/m",
                    hint="a road tyre is about 10 times its spring (200 kN/m); check the unit",
                )
            )
    return out


def _gas_to_oil(circuit, located: Locate) -> list[Issue]:
    """Accumulator gas against the oil of its fluid circuit (nodes joined by edges)."""
    parent: dict[str, str] = {n: n for n in circuit.nodes}

    def root(n):
        while parent[n] != n:
            parent[n] = parent[parent[n]]
            n = parent[n]
        return n

    oil: dict[str, float] = {}
    for e in circuit.edges.values():
        a, b = e.values.get("from"), e.values.get("to")
        if a in parent and b in parent:
            parent[root(a)] = root(b)
    for e in circuit.edges.values():
        if e.type == "pipe" and e.values.get("from") in parent:
            length, d = e.values.get("length"), e.values.get("inner_diameter")
            if length and d:
                r = root(e.values["from"])
                oil[r] = oil.get(r, 0.0) + math.pi * d * d / 4 * length
    for name, n in circuit.nodes.items():
        if n.type == "chamber":
            cyl = circuit.cylinders.get(n.values.get("cylinder"))
            if cyl is None:
                continue
            v = cyl.values
            area = math.pi * v["bore"] ** 2 / 4 - (
                0.0 if n.values.get("side") == "top" else math.pi * v["rod_diameter"] ** 2 / 4
            )
            frac = v["top_fraction"] if n.values.get("side") == "top" else 1.0 - v["top_fraction"]
            dead = v["dead_volume_top"] if n.values.get("side") == "top" else v["dead_volume_bottom"]
            oil[root(name)] = oil.get(root(name), 0.0) + max(area, 0.0) * frac * v["stroke"] + dead
    out = []
    for name, n in circuit.nodes.items():
        if n.type != "accumulator" or n.values.get("precharge_volume") is None:
            continue
        gas, liquid = n.values["precharge_volume"], oil.get(root(name), 0.0)
        if liquid <= 0:
            continue
        ratio = gas / liquid
        if ratio > GAS_TO_OIL_MAX or ratio < GAS_TO_OIL_MIN:
            out.append(
                located(
                    n,
                    "precharge_volume",
                    "warning",
                    f"{gas * 1e3:.4g} l of gas is {ratio:.3g} times the {liquid * 1e3:.4g} l of oil "
                    "in its fluid circuit",
                    expected=f"between {GAS_TO_OIL_MIN:g} and {GAS_TO_OIL_MAX:g} times the circuit's oil",
                    found=f"{gas * 1e3:.4g} l",
                    hint="check the unit (ml, not l or m^3)",
                )
            )
    return out


def _where(tree, keys: tuple[str, ...], key: str) -> tuple[int, int] | None:
    node = tree
    for k in keys:
        if not isinstance(node, dict) or k not in node:
            return None
        node = node[k]
    return node.where(key) if hasattr(node, "where") and key in node else None


def _mm(x) -> str:
    """A length for a message: mm below 1 m, m above."""
    if not isinstance(x, (int, float)):
        return str(x)
    return f"{x * 1e3:.4g} mm" if abs(x) < 1 else f"{x:.4g} m"
