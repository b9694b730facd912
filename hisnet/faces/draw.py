"""A drawing of a circuit's hydraulic network, as declared in its file.

``draw_circuit(circuit)`` returns a matplotlib Figure (Agg canvas, no display needed) of the
network seen from above, x forward (up the page), y left (left on the page):

* each cylinder is drawn at its corner, its ``top`` chamber above its ``bottom`` chamber, so the
  chambers of one corner stand together; the corner's name is written under it;
* nodes by type: chambers as the halves of their cylinder, junctions as dots, accumulators as
  upright capsules, reservoirs as open tanks, flow sources as circles with an arrow;
* edges by type: pipes as thick lines, damper valves as thin lines with a diamond, orifices as
  thin lines with a restriction mark; each labelled with its name (pipes with their length);
* every node and edge coloured by the fluid circuit it belongs to (the connected parts of the
  network between fixed-pressure boundaries), with a legend naming each circuit's chambers and
  accumulators, so one sees at once which chambers each circuit joins.

Pipe interior nodes are not drawn: a pipe is one edge. The drawing needs only a loaded circuit,
not an assembled one, so a circuit with topology errors is still drawn (its problems are returned
by :func:`circuit_graph`).

Layout. Corner positions come from the vehicle (``x``, ``y`` of each corner, scaled so corners
sit about six units apart). A junction joined to exactly one chamber is its port and sits beside
it, toward the middle of the car; every other node starts at the average of its neighbours'
positions (a harmonic layout, solved exactly), is moved into a lane of its fluid circuit (across
the car's long axis) and pushed apart from nodes it would overlap, and a node hanging on a single
edge (an accumulator on its tee) is set off from its neighbour, away from the rest of its circuit.
A pipe's label is placed along it where it overlaps no other edge label. Then every label is
placed where its rendered text overlaps no other text, nor a node's marker (:func:`place_labels`).
"""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import numpy as np

from hisnet.assembly.system import build_graph
from hisnet.input.loader import Circuit
from hisnet.physics.components import NODE_TYPES

CIRCUIT_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")
FIXED_COLOUR = "#555555"
HALF_SPAN = 3.0  # page units from the centre to the outermost corner
CHAMBER_OFFSET = 0.5  # chamber centre above/below the corner's position
PORT_OFFSET = 1.1  # port junction beside its chamber
LEAF_OFFSET = 1.3  # a node on one edge, from its neighbour
MIN_GAP = 0.9  # nodes are pushed apart to at least this distance
LANE_GAP = 1.2  # the free nodes of neighbouring fluid circuits are set this far apart


def circuit_graph(circuit: Circuit) -> tuple[nx.MultiDiGraph, list]:
    """The declared hydraulic graph and its topology issues (see :func:`hisnet.assembly.system.build_graph`)."""
    return build_graph(circuit)


def fluid_circuits(circuit: Circuit, graph: nx.MultiDiGraph) -> dict[str, int]:
    """Fluid circuit number of every node with a pressure (fixed-pressure nodes cut the network),
    from 1, in the order of each circuit's first declared node (as ``hisnet check`` numbers them)."""
    pressure_nodes = [n for n, e in circuit.nodes.items() if NODE_TYPES[e.type].has_pressure]
    ug = nx.Graph()
    ug.add_nodes_from(pressure_nodes)
    ug.add_edges_from((a, z) for a, z in graph.edges() if a in ug and z in ug)
    order = {n: i for i, n in enumerate(pressure_nodes)}
    comps = sorted(nx.connected_components(ug), key=lambda c: min(order[n] for n in c))
    return {n: cid for cid, comp in enumerate(comps, start=1) for n in comp}


def corner_positions(circuit: Circuit) -> dict[str, tuple[float, float]]:
    """Page position of each corner: page x = -y (left on the left), page y = x (front up)."""
    xs = np.array([float(c["x"]) for c in circuit.corners.values()])
    ys = np.array([float(c["y"]) for c in circuit.corners.values()])
    sx = HALF_SPAN / np.max(np.abs(xs)) if np.any(xs) else 0.0
    sy = HALF_SPAN / np.max(np.abs(ys)) if np.any(ys) else 0.0
    out = {}
    for k, name in enumerate(circuit.corners):
        px = -ys[k] * sy if sy else (k - (len(xs) - 1) / 2) * 2 * HALF_SPAN / max(len(xs) - 1, 1)
        out[name] = (float(px), float(xs[k] * sx))
    return out


def layout(circuit: Circuit, graph: nx.MultiDiGraph) -> dict[str, np.ndarray]:
    """Page positions of every declared node (see the module docstring)."""
    corners = corner_positions(circuit)
    ug = nx.Graph(graph.to_undirected())
    pos: dict[str, np.ndarray] = {}
    # chambers at their cylinder's corner, top above bottom
    cyl_slot: dict[str, tuple[float, float]] = {}
    spread: dict[str, int] = {}
    for cname, cyl in circuit.cylinders.items():
        corner = cyl["corner"]
        base = corners.get(corner, (0.0, 0.0))
        k = spread.get(corner, 0)  # two cylinders at one corner: side by side
        spread[corner] = k + 1
        cyl_slot[cname] = (base[0] + 0.9 * k * (1 if base[0] >= 0 else -1), base[1])
    for name, el in circuit.nodes.items():
        if el.type == "chamber" and el["cylinder"] in cyl_slot:
            x, y = cyl_slot[el["cylinder"]]
            pos[name] = np.array([x, y + (CHAMBER_OFFSET if el["side"] == "top" else -CHAMBER_OFFSET)])
    fixed = set(pos)
    # a chamber's port junction beside it, toward the middle
    for name in circuit.nodes:
        if name in pos or name not in ug:
            continue
        chambers = [m for m in ug.neighbors(name) if m in fixed]
        if len(chambers) == 1 and ug.degree(name) <= 2:
            cx, cy = pos[chambers[0]]
            pos[name] = np.array([cx - np.sign(cx or 1.0) * PORT_OFFSET, cy])
            fixed.add(name)
    # leaves (one neighbour) are placed last, beside their neighbour
    leaves = [n for n in circuit.nodes if n not in fixed and n in ug and ug.degree(n) == 1]
    free = [n for n in circuit.nodes if n not in fixed and n not in leaves]
    _harmonic(ug, pos, free, leaves)
    # each fluid circuit's free nodes in a lane of their own, across the car's long axis
    cid = fluid_circuits(circuit, graph)
    n_circ = max(cid.values(), default=0)
    along_x = all(float(c["x"]) == 0.0 for c in circuit.corners.values())
    lane = np.array([0.0, -1.0]) if along_x else np.array([1.0, 0.0])
    for n in free:
        if n in cid and n in pos:
            pos[n] = pos[n] + LANE_GAP * (cid[n] - 1 - (n_circ - 1) / 2) * lane
    _separate(pos, free, fixed)
    for n in leaves:
        (nb,) = list(ug.neighbors(n))
        if nb not in pos:
            pos[nb] = np.zeros(2)
        others = [pos[m] for m in ug.neighbors(nb) if m != n and m in pos]
        away = pos[nb] - (np.mean(others, axis=0) if others else np.zeros(2))
        if np.linalg.norm(away) < 1e-6:
            away = np.array([0.0, 1.0 if pos[nb][1] >= 0 else -1.0])
        pos[n] = pos[nb] + LEAF_OFFSET * away / np.linalg.norm(away)
    lone = [n for n in circuit.nodes if n not in pos]  # nodes with no edges: a row under the drawing
    for k, n in enumerate(lone):
        pos[n] = np.array([-HALF_SPAN + 1.5 * k, -HALF_SPAN - 2.5])
    _separate(pos, free + leaves, fixed)
    return pos


def _harmonic(ug: nx.Graph, pos: dict, free: list[str], leaves: list[str]) -> None:
    """Each free node at the mean of its placed or free neighbours (leaves ignored): one linear solve."""
    if not free:
        return
    idx = {n: i for i, n in enumerate(free)}
    n = len(free)
    L = np.zeros((n, n))
    rhs = np.zeros((n, 2))
    for f in free:
        i = idx[f]
        for m in ug.neighbors(f):
            if m in leaves:
                continue
            L[i, i] += 1.0
            if m in idx:
                L[i, idx[m]] -= 1.0
            elif m in pos:
                rhs[i] += pos[m]
        if L[i, i] == 0.0:  # isolated among the free: anchor at the centre
            L[i, i] = 1.0
    L += 1e-6 * np.eye(n)  # a free component without placed neighbours sits at the centre
    sol = np.linalg.solve(L, rhs)
    for f in free:
        pos[f] = sol[idx[f]]


def _separate(pos: dict, movable: list[str], fixed: set, iterations: int = 200) -> None:
    """Push overlapping nodes apart (movable nodes only), deterministically."""
    names = list(pos)
    mov = [n for n in names if n in movable and n not in fixed]
    if not mov:
        return
    rng = np.random.default_rng(0)
    for _ in range(iterations):
        moved = False
        for a in mov:
            shift = np.zeros(2)
            for b in names:
                if b == a:
                    continue
                d = pos[a] - pos[b]
                dist = float(np.linalg.norm(d))
                if dist < MIN_GAP:
                    if dist < 1e-9:
                        d = rng.normal(size=2)
                        dist = float(np.linalg.norm(d))
                        d = d * (1e-3 / dist)
                        dist = 1e-3
                    shift += d / dist * (MIN_GAP - dist) * (0.5 if b in mov else 1.0)
            if np.any(shift):
                pos[a] = pos[a] + 0.5 * shift
                moved = True
        if not moved:
            break


def _free_spot(pa: np.ndarray, pz: np.ndarray, placed: list[np.ndarray], gap: float = 1.0) -> np.ndarray:
    """The point along the edge pa-pz, nearest its middle, at least ``gap`` from placed labels."""
    best, best_d = 0.5 * (pa + pz), -1.0
    for t in (0.5, 0.35, 0.65, 0.25, 0.75):
        q = pa + t * (pz - pa)
        d = min((float(np.linalg.norm(q - o)) for o in placed), default=np.inf)
        if d >= gap:
            return q
        if d > best_d:
            best, best_d = q, d
    return best


def draw_circuit(circuit: Circuit, title: str | None = None, width: float = 11.0):
    """A Figure of the circuit's hydraulic network (see the module docstring)."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Ellipse, Patch, Rectangle

    graph, _ = circuit_graph(circuit)
    cid = fluid_circuits(circuit, graph)
    pos = layout(circuit, graph)

    def colour(node: str) -> str:
        return CIRCUIT_COLOURS[(cid[node] - 1) % len(CIRCUIT_COLOURS)] if node in cid else FIXED_COLOUR

    xs = np.array([p[0] for p in pos.values()] or [0.0])
    x0, x1 = xs.min() - 1.9, xs.max() + 1.9
    below = {"chamber": 1.45, "accumulator": 0.8}  # room under a node for its cylinder or label
    above = {"chamber": 0.65, "accumulator": 0.8}
    types = {n: el.type for n, el in circuit.nodes.items()}
    y0 = min((p[1] - below.get(types[n], 0.45) for n, p in pos.items()), default=-1.0)
    y1 = max((p[1] + above.get(types[n], 0.45) for n, p in pos.items()), default=1.0)
    height = max(3.0, width * (y1 - y0) / (x1 - x0))
    fig = Figure(figsize=(width, height + 1.5), layout="constrained")
    ax = fig.add_subplot()
    ax.set_aspect("equal")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.axis("off")

    # edges first, under the nodes; labels are collected and placed last (:func:`place_labels`)
    placed: list[np.ndarray] = []
    edge_labels: list[_Label] = []
    node_labels: list[_Label] = []
    for a, z, key, data in graph.edges(keys=True, data=True):
        el = data["element"]
        pa, pz = pos[a], pos[z]
        c = colour(a)
        mid = 0.5 * (pa + pz)
        if el.type == "pipe":
            ax.plot(*zip(pa, pz), color=c, lw=3.2, solid_capstyle="round", zorder=1)
            text = f"{key}\n{el['length']:.3g} m"
            at = _free_spot(pa, pz, placed)
        else:
            ax.plot(*zip(pa, pz), color=c, lw=1.4, zorder=1)
            marker = "D" if el.type == "damper_valve" else r"$\asymp$"
            size = 8 if el.type == "damper_valve" else 13
            ax.plot(*mid, marker=marker, ms=size, mfc="white", mec=c, mew=1.6, color=c, zorder=3)
            text = key
            at = mid
        placed.append(at)
        edge_labels.append(_Label(text, at, (0.0, 7.0) if el.type == "pipe" else (0.0, -11.0), 6.5, "#333333"))

    # cylinders: an outline around both chambers, a piston and a rod, the corner's name
    corner_texts = []
    for cname, cyl in circuit.cylinders.items():
        sides = {el["side"]: n for n, el in circuit.nodes.items() if el.type == "chamber" and el["cylinder"] == cname}
        if not sides:
            continue
        anchor = pos[next(iter(sides.values()))]
        cx = anchor[0]
        cy = anchor[1] - CHAMBER_OFFSET if "top" in sides else anchor[1] + CHAMBER_OFFSET
        w, h = 0.7, 4 * CHAMBER_OFFSET
        for side, node in sides.items():
            lo = cy if side == "top" else cy - h / 2
            ax.add_patch(Rectangle((cx - w / 2, lo), w, h / 2, fc=colour(node), ec="none", alpha=0.35, zorder=2))
        ax.add_patch(Rectangle((cx - w / 2, cy - h / 2), w, h, fc="none", ec="black", lw=1.4, zorder=2))
        ax.plot([cx - w / 2, cx + w / 2], [cy, cy], color="black", lw=3.0, zorder=2)  # piston
        ax.plot([cx, cx], [cy, cy - h / 2 - 0.45], color="black", lw=2.2, zorder=2)  # rod, to the wheel
        corner_texts.append(
            ax.text(
                cx, cy - h / 2 - 0.55, f"{cyl['corner']}", ha="center", va="top", fontsize=8, weight="bold", zorder=4
            )
        )

    # nodes
    for name, el in circuit.nodes.items():
        p = pos[name]
        c = colour(name)
        if el.type == "chamber":
            ax.plot(*p, marker="s", ms=5, color=c, zorder=3)
            node_labels.append(_Label(name, p, (-17.0 if p[0] < 0 else 17.0, 0.0), 7.0))
            continue
        if el.type == "accumulator":
            ax.add_patch(Ellipse(p, 0.5, 0.85, fc=c, ec="black", lw=1.2, zorder=3))
            ax.plot([p[0] - 0.25, p[0] + 0.25], [p[1], p[1]], color="black", lw=0.8, zorder=3)  # bladder
            nbrs = [pos[m] for m in nx.all_neighbors(graph, name)] if name in graph else []
            away = p - np.mean(nbrs, axis=0) if nbrs else np.array([0.0, 1.0])
            if abs(away[1]) >= abs(away[0]):  # label on the side away from its edges
                offset = (0.0, 28.0 if away[1] >= 0 else -28.0)
            else:
                offset = (20.0 if away[0] >= 0 else -20.0, 0.0)
            node_labels.append(_Label(name, p, offset, 7.0))
            continue
        elif el.type == "reservoir":
            ax.plot(*p, marker="s", ms=14, mfc="white", mec="black", mew=1.5, zorder=3)
            ax.plot(*p, marker="_", ms=10, color=FIXED_COLOUR, zorder=3)
        elif el.type == "flow_source":
            ax.plot(*p, marker="o", ms=14, mfc="white", mec=c, mew=1.6, zorder=3)
            ax.plot(*p, marker=">", ms=6, color=c, zorder=3)
        else:  # junction
            ax.plot(*p, marker="o", ms=7, color=c, mec="black", mew=0.6, zorder=3)
        node_labels.append(_Label(name, p, (7.0, 5.0), 7.0))

    # legends: circuits, then symbols
    members: dict[int, list[str]] = {}
    for n, el in circuit.nodes.items():
        if n in cid and el.type in ("chamber", "accumulator", "flow_source"):
            members.setdefault(cid[n], []).append(n)
    circuit_handles = [
        Patch(fc=CIRCUIT_COLOURS[(k - 1) % len(CIRCUIT_COLOURS)], label=f"circuit {k}: {', '.join(members.get(k, []))}")
        for k in sorted(set(cid.values()))
    ]
    symbol_handles = [
        Line2D([], [], marker="s", ls="none", color="grey", label="chamber (half of its cylinder)"),
        Line2D([], [], marker="o", ls="none", color="grey", mec="black", label="junction"),
        Line2D([], [], marker="o", ls="none", ms=11, mfc="grey", mec="black", label="accumulator"),
        Line2D([], [], color="grey", lw=3.2, label="pipe"),
        Line2D([], [], color="grey", lw=1.4, marker="D", mfc="white", label="damper valve"),
        Line2D([], [], color="grey", lw=1.4, marker=r"$\asymp$", ms=11, label="orifice"),
    ]
    types = {el.type for el in circuit.nodes.values()}
    if "reservoir" in types:
        symbol_handles.insert(
            3, Line2D([], [], marker="s", ls="none", ms=10, mfc="white", mec="black", label="reservoir")
        )
    if "flow_source" in types:
        symbol_handles.insert(
            3, Line2D([], [], marker="o", ls="none", ms=10, mfc="white", mec="grey", label="flow source")
        )
    ax.legend(
        handles=circuit_handles + symbol_handles,
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        ncol=2,
        fontsize=7.5,
        frameon=False,
    )
    ax.set_title(title if title is not None else f"{circuit.name}: hydraulic network (top view, front up)")
    place_labels(fig, ax, node_labels + edge_labels, fixed=corner_texts)
    return fig


class _Label:
    """A label to place: its text, the data point it names, the offset it prefers (points)."""

    def __init__(self, text: str, xy, offset: tuple[float, float], size: float, colour: str = "black"):
        self.text, self.xy, self.offset, self.size, self.colour = (
            text,
            (float(xy[0]), float(xy[1])),
            offset,
            size,
            colour,
        )


#: offsets tried around a label's point after its preferred one: 8 directions at growing distances (points)
_RADII = (9.0, 15.0, 23.0, 33.0, 45.0)
_DIRECTIONS = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, 1), (1, -1), (-1, -1))


def _alignment(dx: float, dy: float) -> tuple[str, str]:
    ha = "left" if dx > 0 else "right" if dx < 0 else "center"
    va = "bottom" if dy > 0 else "top" if dy < 0 else "center"
    return ha, va


def _overlap(box, others: np.ndarray) -> float:
    """Total area (pixels^2) that a display-space Bbox shares with the boxes ``others`` (rows
    x0, y0, x1, y1)."""
    if len(others) == 0:
        return 0.0
    w = np.minimum(box.x1, others[:, 2]) - np.maximum(box.x0, others[:, 0])
    h = np.minimum(box.y1, others[:, 3]) - np.maximum(box.y0, others[:, 1])
    return float(np.sum(np.clip(w, 0.0, None) * np.clip(h, 0.0, None)))


def _rows(boxes) -> np.ndarray:
    return np.array([[b.x0, b.y0, b.x1, b.y1] for b in boxes], dtype=float).reshape(-1, 4)


def place_labels(fig, ax, labels: list, fixed=(), pad: float = 1.5) -> None:
    """Put each label where its text overlaps no text placed before it, nor a node's marker or
    patch, nor the title or legend: its preferred offset first, then eight directions at growing
    distances; if every place collides, the one with the least overlap (display-space areas).

    The figure is laid out once first and its layout engine then switched off, so what is
    measured here is where the text stays when the figure is saved."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    canvas.draw()
    fig.set_layout_engine("none")
    renderer = canvas.get_renderer()
    taken = [t.get_window_extent(renderer).padded(pad) for t in fixed]
    taken.append(ax.title.get_window_extent(renderer))
    if ax.get_legend() is not None:
        taken.append(ax.get_legend().get_window_extent(renderer))
    marks = [ln.get_window_extent(renderer).padded(pad) for ln in ax.lines if len(ln.get_xdata()) == 1]
    marks += [pt.get_window_extent(renderer) for pt in ax.patches]  # cylinders, accumulators
    marks_xy = _rows(marks)
    taken_xy = _rows(taken)
    for lab in labels:
        text = ax.annotate(
            lab.text,
            lab.xy,
            xytext=lab.offset,
            textcoords="offset points",
            fontsize=lab.size,
            color=lab.colour,
            zorder=4,
            annotation_clip=False,
            bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.75),
        )
        candidates = [lab.offset] + [(r * dx, r * dy) for r in _RADII for dx, dy in _DIRECTIONS]
        best, best_cost = None, np.inf
        for off in candidates:
            ha, va = _alignment(*off)
            text.xyann = off
            text.set_ha(ha)
            text.set_va(va)
            box = text.get_window_extent(renderer).padded(pad)
            cost = _overlap(box, taken_xy) + 0.25 * _overlap(box, marks_xy)
            if cost < best_cost:
                best, best_cost = (off, ha, va, box), cost
            if cost == 0.0:
                break
        off, ha, va, box = best
        text.xyann = off
        text.set_ha(ha)
        text.set_va(va)
        taken_xy = np.vstack([taken_xy, _rows([box])])


def save_drawing(circuit: Circuit, path: str | Path, dpi: int = 150) -> Path:
    """Draw ``circuit`` into ``path`` (``.png`` or ``.svg``)."""
    p = Path(path)
    fmt = p.suffix.lower().lstrip(".")
    if fmt not in ("png", "svg"):
        raise ValueError(f"{p}: unsupported format {fmt or '(none)'!r} (use .png or .svg)")
    fig = draw_circuit(circuit)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=dpi, format=fmt, bbox_inches="tight", pad_inches=0.15)
    return p


__all__ = [
    "circuit_graph",
    "corner_positions",
    "draw_circuit",
    "fluid_circuits",
    "layout",
    "place_labels",
    "save_drawing",
]
