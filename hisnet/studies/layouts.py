"""HIS layouts: which chambers join which fluid circuit, their enumeration, stiffness and ranking.

A *layout* of N double-acting cylinders groups their 2N chambers (a top chamber of piston area
``A_p`` and a bottom chamber of annulus area ``A_a = A_p - A_rod`` per cylinder) into fluid
circuits, each with its own accumulator. It takes a base circuit (its vehicle, cylinders, fluid,
accumulator, damper valves and pipes) and gives:

* :func:`enumerate_layouts`: every distinct layout of at most K circuits, up to the vehicle's
  symmetries (left/right mirror, and front/rear when asked);
* :func:`stiffness_signature`: each layout's static bounce, roll, pitch and warp stiffness from
  the volume each mode pushes into each circuit, and its class (which modes it stiffens);
* :func:`rank`: an order against targets such as ``roll:max,warp:min``;
* :func:`layout_circuit`: a runnable circuit file of a layout (for ``hisnet run``/``sweep``).

Rules of the enumeration (each a choice; the alternatives are noted):

* Every circuit holds at least one chamber and has one accumulator.
* Degenerate circuits are excluded: one holding exactly the two chambers of one cylinder (fluid
  only passes from one side of the piston to the other: a rod-area gas spring at one corner that
  interconnects nothing). A circuit that holds both chambers of a cylinder *and* others is kept.
* By default every chamber is in a circuit. With ``allow_open=True`` a chamber may instead be left
  *open*: vented through its damper valve to a reservoir at the static pressure, so the cylinder
  is a plain damper on that side and adds no stiffness through it. A blocked chamber (closed,
  with no circuit) is never generated: it would lock the strut hydraulically.
* Two layouts are the same when a symmetry of the vehicle maps the chamber groups of one onto
  those of the other (circuits are unlabelled). The mirror maps each cylinder to the one at
  ``(x, -y)``, front/rear to the one at ``(-x, y)``; chambers keep their side (top stays top).

Stiffness. A strut compression ``s_i`` (positive in bump) changes the volume of circuit ``k`` by
``dV_k = sum_i a_ki s_i`` with ``a_ki = -A_p`` for a top chamber and ``+A_a`` for a bottom chamber
of corner ``i`` in circuit ``k`` (summed over its chambers there). The circuit's pressure rises by
``-dV_k/C_k``, with ``C_k`` its compliance (oil and pipe walls in series with the accumulator gas,
``V_gas/(gamma*p)`` in parallel with ``V_oil/beta``), and the struts feel ``F_i = sum_k a_ki dV_k/C_k``.
So the struts' stiffness matrix is::

    K_s = diag(k_s) + A^T diag(1/C) A

(the linearisation of the paper's eqs. for the chamber flows and strut forces about the static
state). In a mode with strut pattern ``phi`` (per unit of the mode coordinate, wheels held: bounce
``-1``, roll ``-y_i``, pitch ``x_i``, warp ``sign(x_i*y_i)``), circuit ``k`` takes ``v_k = sum_i
a_ki phi_i`` and the *modal* stiffness is ``sum_i k_s phi_i^2 + sum_k v_k^2/C_k`` (warp: a quarter
of that, the force per corner). The *static* stiffness lets the other body coordinates settle, as
:func:`hisnet.analysis.static_stiffness` does: the inverse of the diagonal entry of ``K^-1``, with
``K = S^T K_s S`` over the body (``tyres=False``: the suspension alone, wheels held) or over body and
wheels with the tyres added (``tyres=True``); warp is the warp force per corner under the diagonal
contact (or wheel) pattern. The two agree when the layout does not couple the modes.

Class. A mode is *stiff* in a layout when some circuit takes piston or annulus area from it, *rod*
when every circuit takes at most rod area (``v_k`` a multiple of ``A_rod``: as many top as bottom
chambers moved alike), and *free* when no circuit takes any. With the sign pattern of the mode at
each corner, a circuit's top chambers give ``P = sum sign(phi_i)`` and its bottom chambers ``Q``:
``P = Q = 0`` free, ``P = Q`` rod, else stiff (exact for equal cylinders and a car symmetric about
its axes; otherwise it classifies by the sign pattern alone). This is the qualitative scaling of
bounce-, roll-, pitch- and warp-mode stiffness by which Cao, Rakheja and Su compare interconnected
configurations ("Roll- and pitch-plane coupled hydro-pneumatic suspension. Part 1: Feasibility
analysis and suspension properties", Vehicle System Dynamics 48, 2010); the systematic search over
topologies follows the idea of "a systematic design approach for HIS systems" (Proc. IMechE Part D,
2025, doi:10.1177/09544070251395345), here for the chamber groupings alone.

Compliance of a generated circuit. Each chamber reaches its circuit's tee through its own valve,
port junction and pipe (routed from its corner to a tee on the car's centre line:
``|x| + |y| + 0.5 m``), so a circuit's compliance is the tee's and accumulator's plus one branch
per chamber. Those parts are measured once on the base (:func:`compliance_model`): a probe layout
with each chamber in a circuit of its own, and one with chambers in pairs, both assembled by
hisnet and their fluid mass differentiated in pressure (``C = (dm/dp)/rho``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from hisnet.errors import HisnetError

MODES = ("bounce", "roll", "pitch", "warp")
SIDES = ("top", "bottom")
OPEN = -1  # the circuit label of an open (vented) chamber
BRANCH_ROUTING = 0.5  # m of pipe added to the |x| + |y| run from a corner to the centre-line tee


class LayoutError(HisnetError):
    """A base circuit or request the layout tools cannot serve (no cylinders, an asymmetric car)."""


# -- the chambers of a base circuit -------------------------------------------------------------
@dataclass
class Chambers:
    """The cylinders of a base circuit and their 2N chambers: chamber ``2*j`` is cylinder ``j``'s
    top, ``2*j + 1`` its bottom. Areas in m^2, positions in m."""

    cylinders: list[str]
    corners: list[str]  # corner of each cylinder
    piston_area: np.ndarray
    annulus_area: np.ndarray
    x: np.ndarray  # position of each cylinder's corner
    y: np.ndarray

    @property
    def n(self) -> int:
        return 2 * len(self.cylinders)

    def name(self, c: int) -> str:
        return f"{self.cylinders[c // 2]}_{SIDES[c % 2]}"

    def short(self, c: int) -> str:
        """``FLt`` for front_left's top chamber: the initials of the cylinder name and t/b."""
        cyl = self.cylinders[c // 2]
        return "".join(w[0].upper() for w in cyl.split("_") if w) + SIDES[c % 2][0]

    @classmethod
    def of(cls, circuit, cylinders=None) -> Chambers:
        """The chambers of ``circuit``'s cylinders, or of the named subset ``cylinders``."""
        from hisnet.physics.components.chambers import annulus_area, piston_area

        cyls = list(circuit.cylinders) if cylinders is None else list(cylinders)
        missing = [c for c in cyls if c not in circuit.cylinders]
        if missing:
            raise LayoutError(f"{circuit.file or circuit.name}: no cylinder {', '.join(missing)}")
        if not cyls:
            raise LayoutError(f"{circuit.file or circuit.name}: the base circuit has no cylinders to interconnect")
        corners = [circuit.cylinders[c]["corner"] for c in cyls]
        v = [circuit.cylinders[c].values for c in cyls]
        return cls(
            cylinders=cyls,
            corners=corners,
            piston_area=np.array([piston_area(d["bore"]) for d in v]),
            annulus_area=np.array([annulus_area(d["bore"], d["rod_diameter"]) for d in v]),
            x=np.array([float(circuit.corners[k]["x"]) for k in corners]),
            y=np.array([float(circuit.corners[k]["y"]) for k in corners]),
        )


# -- layouts and their symmetries ---------------------------------------------------------------
@dataclass(frozen=True)
class Layout:
    """A grouping of chambers into circuits: ``circuits`` is a sorted tuple of sorted tuples of
    chamber indices; ``open`` the chambers vented to a reservoir (none by default)."""

    circuits: tuple[tuple[int, ...], ...]
    open: tuple[int, ...] = ()

    @classmethod
    def from_labels(cls, labels) -> Layout:
        groups: dict[int, list[int]] = {}
        for c, k in enumerate(labels):
            groups.setdefault(int(k), []).append(c)
        op = tuple(groups.pop(OPEN, ()))
        return cls(tuple(sorted(tuple(g) for g in groups.values())), op)

    def permuted(self, perm) -> Layout:
        """The layout with chamber ``c`` renamed ``perm[c]``."""
        return Layout(
            tuple(sorted(tuple(sorted(perm[c] for c in g)) for g in self.circuits)),
            tuple(sorted(perm[c] for c in self.open)),
        )

    def describe(self, ch: Chambers) -> str:
        """``FLt+FRb | FRt+FLb`` (and ``open: RLt`` for vented chambers)."""
        text = " | ".join("+".join(ch.short(c) for c in g) for g in self.circuits)
        if self.open:
            text += " ; open: " + "+".join(ch.short(c) for c in self.open)
        return text

    @classmethod
    def parse(cls, text: str, ch: Chambers) -> Layout:
        """The inverse of :meth:`describe`, also accepting full chamber names (``front_left_top``)."""
        names = {ch.short(c): c for c in range(ch.n)} | {ch.name(c): c for c in range(ch.n)}
        body, _, op = text.partition(";")
        op = op.strip().removeprefix("open:")

        def chambers(part):
            out = []
            for tok in part.split("+"):
                tok = tok.strip()
                if tok not in names:
                    raise LayoutError(f"layout {text!r}: no chamber {tok!r} (known: {', '.join(sorted(names))})")
                out.append(names[tok])
            return tuple(sorted(out))

        circuits = tuple(sorted(chambers(g) for g in body.split("|") if g.strip()))
        lay = cls(circuits, chambers(op) if op.strip() else ())
        used = [c for g in lay.circuits for c in g] + list(lay.open)
        if sorted(used) != list(range(ch.n)):
            raise LayoutError(f"layout {text!r}: every chamber must be named exactly once")
        return lay


def symmetry_group(ch: Chambers, front_rear: bool = False, tol: float = 1e-9) -> list[tuple[int, ...]]:
    """Chamber permutations of the vehicle's symmetries: the identity, the left/right mirror and,
    with ``front_rear``, the front/rear swap and their product. Refuses a car that is not
    symmetric (no cylinder at the mirrored position)."""

    def cyl_perm(sx, sy, what):
        out = []
        for j in range(len(ch.cylinders)):
            hit = np.nonzero((np.abs(ch.x - sx * ch.x[j]) < tol) & (np.abs(ch.y - sy * ch.y[j]) < tol))[0]
            if len(hit) != 1:
                raise LayoutError(
                    f"the car is not {what}-symmetric: cylinder {ch.cylinders[j]} at ({ch.x[j]:g}, {ch.y[j]:g}) m "
                    f"has {'no' if len(hit) == 0 else 'more than one'} counterpart at ({sx * ch.x[j]:g}, "
                    f"{sy * ch.y[j]:g}) m"
                )
            out.append(int(hit[0]))
        return [2 * out[c // 2] + c % 2 for c in range(ch.n)]

    group = [tuple(range(ch.n)), tuple(cyl_perm(1, -1, "left/right"))]
    if front_rear:
        fr = cyl_perm(-1, 1, "front/rear")
        group += [tuple(fr), tuple(fr[m] for m in group[1])]
    return list(dict.fromkeys(group))  # a car on its centre line maps some elements onto others


def canonical(layout: Layout, group) -> Layout:
    """The smallest image of ``layout`` under ``group``: equal for equivalent layouts."""
    return min((layout.permuted(g) for g in group), key=lambda lay: (lay.circuits, lay.open))


def is_valid(layout: Layout) -> bool:
    """No empty circuit and no circuit of exactly the two chambers of one cylinder."""
    for g in layout.circuits:
        if not g or (len(g) == 2 and g[0] // 2 == g[1] // 2):
            return False
    return True


def set_partitions(n: int, max_blocks: int, allow_open: bool = False):
    """Every labelling of ``n`` items into at most ``max_blocks`` unlabelled blocks, as restricted
    growth strings (block labels in order of first use), with ``OPEN`` allowed when asked."""
    labels = [0] * n

    def rec(i, used):
        if i == n:
            yield tuple(labels)
            return
        choices = ([OPEN] if allow_open else []) + list(range(min(used + 1, max_blocks)))
        for k in choices:
            labels[i] = k
            yield from rec(i + 1, max(used, k + 1))

    yield from rec(0, 0)


#: the most labellings :func:`enumerate_layouts` goes through (about 40 s on the three-axle car)
MAX_LABELLINGS = 100_000


def count_labellings(n: int, max_blocks: int, allow_open: bool = False) -> int:
    """How many labellings :func:`set_partitions` yields, counted without making them."""
    from functools import cache

    @cache
    def rec(i, used):
        if i == n:
            return 1
        total = rec(i + 1, used) if allow_open else 0
        for k in range(min(used + 1, max_blocks)):
            total += rec(i + 1, max(used, k + 1))
        return total

    return rec(0, 0)


def enumerate_layouts(ch: Chambers, max_circuits: int, front_rear: bool = False, allow_open: bool = False):
    """The distinct valid layouts of at most ``max_circuits`` circuits (at least one), up to the
    symmetries of :func:`symmetry_group`, each the canonical member of its class, sorted by the
    number of circuits and then the chambers. The half car's five in at most two circuits::

        >>> ch = Chambers(["left", "right"], ["left", "right"], np.full(2, 6e-4), np.full(2, 4.5e-4),
        ...               np.zeros(2), np.array([0.75, -0.75]))
        >>> for lay in enumerate_layouts(ch, 2):
        ...     print(lay.describe(ch))
        Lt+Lb+Rt+Rb
        Lt | Lb+Rt+Rb
        Lt+Lb+Rt | Rb
        Lt+Rt | Lb+Rb
        Lt+Rb | Lb+Rt

    (``Lt+Lb | Rt+Rb`` is degenerate; ``Rt | Lt+Lb+Rb`` is the mirror image of the second.)
    """
    if max_circuits < 1:
        raise LayoutError(f"the number of circuits must be at least 1, got {max_circuits}")
    count = count_labellings(ch.n, max_circuits, allow_open)
    if count > MAX_LABELLINGS:
        raise LayoutError(
            f"--max-circuits {max_circuits}: {count:.3g} labellings of {ch.n} chambers to enumerate "
            f"(at most {MAX_LABELLINGS}); allow fewer circuits"
        )
    group = symmetry_group(ch, front_rear)
    seen = set()
    for labels in set_partitions(ch.n, max_circuits, allow_open):
        lay = Layout.from_labels(labels)
        if not lay.circuits or not is_valid(lay):
            continue
        seen.add(canonical(lay, group))
    return sorted(seen, key=lambda lay: (len(lay.circuits), len(lay.open), lay.circuits, lay.open))


# -- compliance ---------------------------------------------------------------------------------
@dataclass
class ComplianceModel:
    """Compliance of a generated circuit, m^3/Pa: ``hub`` (tee, accumulator valve and accumulator)
    plus ``branch[c]`` for each chamber ``c`` it holds (chamber, valve, port junction, pipe)."""

    hub: float
    branch: np.ndarray

    def circuit(self, chambers) -> float:
        return self.hub + float(sum(self.branch[c] for c in chambers))


def circuit_compliances(system, prefix: str = "acc_") -> dict[str, float]:
    """Compliance ``(dm/dp)/rho`` (m^3/Pa) at the static pressure of every closed fluid circuit of
    an assembled ``system`` that holds an accumulator named ``<prefix><circuit>``, keyed by
    ``<circuit>``: the fluid mass of the circuit is differentiated with all its nodes' pressures
    moved together (central difference, +-1 kPa)."""
    ids, _, _ = system.fluid_circuits()
    y0 = system.initial_state()
    p0 = system.pressures(y0)  # the node states are masses: pressures are set through state_at
    out = {}
    rho = 1.0 / float(system.fluid.specific_volume(system.p_static))
    dp = 1e3
    for j, node in enumerate(system.node_names[: system.n_p]):
        if not node.startswith(prefix):
            continue
        k = ids[j]
        sel = ids == k
        m = []
        for sign in (1.0, -1.0):
            y = system.state_at(y0, np.where(sel, p0 + sign * dp, p0))
            m.append(system.fluid_mass(y)[k])
        out[node[len(prefix) :]] = (m[0] - m[1]) / (2 * dp) / rho
    return out


def compliance_model(base, cylinders=None) -> ComplianceModel:
    """Measure the hub and branch compliances of generated circuits on ``base`` (a loaded
    Circuit): one probe layout with every chamber alone (``hub + branch[c]``) and one with the top
    chambers in pairs and the bottom chambers in pairs (``hub + branch[a] + branch[b]``)."""
    from hisnet.assembly.system import assemble
    from hisnet.input.loader import loads

    ch = Chambers.of(base, cylinders)
    singles = Layout(tuple((c,) for c in range(ch.n)))
    cs = circuit_compliances(assemble(loads(dump_circuit(layout_circuit(base, singles, cylinders=cylinders)))))
    single = np.array([cs[f"c{k + 1}"] for k in range(ch.n)])
    n_cyl = len(ch.cylinders)
    if n_cyl < 2:
        raise LayoutError("interconnection needs at least two cylinders")
    pairs = []
    for side in (0, 1):
        idx = [2 * j + side for j in range(n_cyl)]
        pairs += [tuple(idx[i : i + 2]) for i in range(0, n_cyl - 1, 2)]
    rest = sorted(set(range(ch.n)) - {c for g in pairs for c in g})
    paired = Layout(tuple(sorted(pairs + [(c,) for c in rest])))
    cp = circuit_compliances(assemble(loads(dump_circuit(layout_circuit(base, paired, cylinders=cylinders)))))
    hubs = []
    for k, g in enumerate(paired.circuits):
        if len(g) == 2:
            hubs.append(single[g[0]] + single[g[1]] - cp[f"c{k + 1}"])
    hub = float(np.mean(hubs))
    return ComplianceModel(hub, single - hub)


# -- stiffness ----------------------------------------------------------------------------------
@dataclass
class Signature:
    """Static stiffness of a layout in bounce (N/m), roll and pitch (N*m/rad), warp (N/m per
    corner): ``static`` (other body coordinates free, wheels held), ``static_tyres`` (on the
    tyres), ``modal`` (the mode shape imposed), ``springs`` (the springs alone, modal), and the
    class of each mode: "stiff", "rod" or "free"."""

    static: dict[str, float]
    static_tyres: dict[str, float]
    modal: dict[str, float]
    springs: dict[str, float]
    modes: dict[str, str]
    volumes: dict[str, list[float]] = field(default_factory=dict)  # m^3 per unit mode, per circuit
    springs_static: dict[str, float] = field(default_factory=dict)  # the springs alone, as ``static``
    springs_static_tyres: dict[str, float] = field(default_factory=dict)  # and as ``static_tyres``

    @property
    def stiffens(self) -> str:
        """The class: the modes stiffened, e.g. ``roll+pitch``, or ``none``."""
        return "+".join(m for m in MODES if self.modes.get(m) == "stiff") or "none"


def mode_patterns(mech) -> dict[str, np.ndarray]:
    """Strut compression per corner per unit of each mode the model has (wheels held)."""
    out = {"bounce": -np.ones(len(mech.corner_names)), "roll": -mech.y}
    if mech.has_pitch:
        out["pitch"] = mech.x.copy()
    w = mech.warp_pattern()
    if w is not None:
        out["warp"] = w.astype(float)
    return out


def area_matrix(layout: Layout, ch: Chambers, mech) -> np.ndarray:
    """``a_ki``: the volume change of circuit ``k`` per unit compression of corner ``i``'s strut."""
    col = {j: mech.corner_names.index(k) for j, k in enumerate(ch.corners)}
    A = np.zeros((len(layout.circuits), len(mech.corner_names)))
    for k, g in enumerate(layout.circuits):
        for c in g:
            j = c // 2
            A[k, col[j]] += -ch.piston_area[j] if c % 2 == 0 else ch.annulus_area[j]
    return A


def stiffness_signature(layout: Layout, ch: Chambers, mech, compliance) -> Signature:
    """The stiffness signature of ``layout`` on the vehicle ``mech`` (:class:`hisnet.physics.vehicle.Mechanics`)
    with circuit compliances from ``compliance`` (a :class:`ComplianceModel`, or a list of
    m^3/Pa in the order of ``layout.circuits``). See the module docstring for the formulas."""
    A = area_matrix(layout, ch, mech)
    if isinstance(compliance, ComplianceModel):
        C = np.array([compliance.circuit(g) for g in layout.circuits])
    else:
        C = np.asarray(compliance, dtype=float)
    Ks = np.diag(mech.k_s) + A.T @ (A / C[:, None])
    static, tyres = static_of_struts(Ks, mech)
    springs_static, springs_tyres = static_of_struts(np.diag(mech.k_s), mech)
    modal, springs, modes, volumes = {}, {}, {}, {}
    for m, phi in mode_patterns(mech).items():
        scale = 0.25 if m == "warp" else 1.0  # warp: the force per corner
        modal[m] = scale * float(phi @ Ks @ phi)
        springs[m] = scale * float(mech.k_s @ phi**2)
        volumes[m] = [float(x) for x in A @ phi]
        modes[m] = _mode_class(layout, ch, mech, np.sign(phi))
    return Signature(static, tyres, modal, springs, modes, volumes, springs_static, springs_tyres)


def static_of_struts(Ks: np.ndarray, mech) -> tuple[dict[str, float], dict[str, float]]:
    """Static stiffness of each mode for the strut stiffness matrix ``Ks`` (N/m, corner by corner),
    wheels held and on the tyres, as :func:`hisnet.analysis.static_stiffness` defines them: the
    inverse of the mode's diagonal entry of the compliance ``K^-1``; warp, the force per corner
    under the diagonal wheel (or tyre contact) pattern with the body free."""
    S, nb, wheel = mech.S, mech.n_body, mech.wheel
    Sb = S[:, :nb]
    Kb = Sb.T @ Ks @ Sb
    K = S.T @ Ks @ S
    K[wheel, wheel] += mech.k_t
    dof = {"bounce": 0, "roll": 1, "pitch": mech.pitch_index}
    held, tyres = {}, {}
    for m, phi in mode_patterns(mech).items():
        if m != "warp":
            d = dof[m]
            held[m] = 1.0 / float(np.linalg.inv(Kb)[d, d])
            tyres[m] = 1.0 / float(np.linalg.inv(K)[d, d])
            continue
        qb = -np.linalg.solve(Kb, Sb.T @ Ks @ phi)
        held[m] = 0.25 * float(phi @ Ks @ (Sb @ qb + phi))
        rhs = np.zeros(mech.n)
        rhs[wheel] = mech.k_t * phi
        q = np.linalg.solve(K, rhs)
        tyres[m] = 0.25 * float(phi @ (mech.k_t * (phi - q[wheel])))
    return held, tyres


def _mode_class(layout: Layout, ch: Chambers, mech, sign) -> str:
    col = {j: mech.corner_names.index(k) for j, k in enumerate(ch.corners)}
    out = "free"
    for g in layout.circuits:
        P = sum(sign[col[c // 2]] for c in g if c % 2 == 0)
        Q = sum(sign[col[c // 2]] for c in g if c % 2 == 1)
        if P != Q:
            return "stiff"
        if P != 0:
            out = "rod"
    return out


# -- ranking ------------------------------------------------------------------------------------
def parse_targets(text: str) -> dict[str, str]:
    """``roll:max,warp:min`` -> {"roll": "max", "warp": "min"}."""
    out = {}
    for item in text.split(","):
        if not item.strip():
            continue
        mode, sep, goal = item.partition(":")
        mode, goal = mode.strip(), goal.strip()
        if not sep or mode not in MODES or goal not in ("max", "min"):
            raise LayoutError(
                f"--rank expects MODE:max or MODE:min, comma-separated (modes: {', '.join(MODES)}), got {item!r}"
            )
        out[mode] = goal
    return out


def score(sig: Signature, targets: dict[str, str], tyres: bool = False) -> float:
    """Sum over the targets of ``+-log10(k / k_springs)``: each decade of stiffening counts +1 for
    a mode to maximise and -1 for one to minimise (``k`` the static stiffness, wheels held or, with
    ``tyres``, on the tyres; ``k_springs`` the same figure of the springs alone)."""
    total = 0.0
    for m, goal in targets.items():
        if m not in sig.static:
            raise LayoutError(f"--rank: this vehicle has no {m} mode")
        k = (sig.static_tyres if tyres else sig.static)[m]
        ref = sig.springs_static_tyres[m] if tyres else sig.springs_static[m]
        r = math.log10(k / ref)
        total += r if goal == "max" else -r
    return total


@dataclass
class Enumeration:
    """The layouts of a base circuit with their signatures and the time each stage took (s)."""

    chambers: Chambers
    layouts: list[Layout]
    signatures: list[Signature]
    compliance: ComplianceModel
    seconds: dict[str, float]


def run_enumeration(
    base, max_circuits: int, front_rear: bool = False, allow_open: bool = False, compliance=None
) -> Enumeration:
    """Enumerate the layouts of ``base`` (a loaded Circuit) and compute their signatures."""
    from hisnet.assembly.system import assemble

    ch = Chambers.of(base)
    t0 = time.perf_counter()
    layouts = enumerate_layouts(ch, max_circuits, front_rear, allow_open)
    t1 = time.perf_counter()
    mech = assemble(_mechanics_only(base)).mech
    cm = compliance or compliance_model(base)
    t2 = time.perf_counter()
    sigs = [stiffness_signature(lay, ch, mech, cm) for lay in layouts]
    t3 = time.perf_counter()
    return Enumeration(ch, layouts, sigs, cm, {"enumerate": t1 - t0, "compliance": t2 - t1, "stiffness": t3 - t2})


def _mechanics_only(base):
    """The base circuit's vehicle alone, loaded (for its Mechanics)."""
    from hisnet.input.loader import loads

    raw = plain(base.raw)
    keep = {k: raw[k] for k in ("name", "fluid", "vehicle", "initial") if k in raw}
    return loads(dump_circuit(keep))


# -- circuit files ------------------------------------------------------------------------------
def plain(x):
    """A loader tree (MarkedMap/MarkedList) as plain dicts and lists."""
    if isinstance(x, dict):
        return {str(k): plain(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [plain(v) for v in x]
    return x


def _base_parts(raw: dict) -> dict:
    """The base's accumulator, chamber valve, accumulator valve, pipe section and junction
    volumes, taken from its first element of each kind (each with defaults when absent)."""
    nodes, edges = raw.get("nodes", {}) or {}, raw.get("edges", {}) or {}
    chambers = {n for n, v in nodes.items() if v.get("type") == "chamber"}
    accs = [n for n, v in nodes.items() if v.get("type") == "accumulator"]
    parts = {
        "accumulator": {
            "type": "accumulator",
            "precharge_pressure": "0.5 MPa",
            "precharge_volume": "200 ml",
            "gamma": 1.4,
            "oil_volume": "2 ml",
        },
        "chamber_valve": {"type": "orifice", "diameter": "3 mm"},
        "accumulator_valve": None,
        "pipe": {
            "type": "pipe",
            "inner_diameter": "7 mm",
            "wall_thickness": "2 mm",
            "wall_modulus": "210 GPa",
            "segments": 2,
        },
        "port": "2 ml",
        "tee": "5 ml",
    }
    if accs:
        parts["accumulator"] = dict(nodes[accs[0]])
    for e in edges.values():
        if e.get("type") == "pipe" and "pipe_done" not in parts:
            parts["pipe"] = {k: v for k, v in e.items() if k not in ("from", "to", "length")}
            parts["pipe_done"] = True
    for e in edges.values():
        if e.get("from") in chambers and e.get("type") != "pipe":
            parts["chamber_valve"] = {k: v for k, v in e.items() if k not in ("from", "to")}
            j = nodes.get(e.get("to"), {})
            if j.get("type") == "junction" and "volume" in j:
                parts["port"] = j["volume"]
            break
    for e in edges.values():
        if e.get("to") in accs and e.get("type") != "pipe":
            parts["accumulator_valve"] = {k: v for k, v in e.items() if k not in ("from", "to")}
            j = nodes.get(e.get("from"), {})
            if j.get("type") == "junction" and "volume" in j:
                parts["tee"] = j["volume"]
            break
    parts.pop("pipe_done", None)
    return parts


def layout_circuit(
    base, layout: Layout, name: str | None = None, description: str | None = None, cylinders=None
) -> dict:
    """A circuit (as a YAML tree) of ``layout`` on ``base``: its fluid, vehicle, cylinders,
    initial state, solver and scenarios, with new nodes and edges. Circuit ``k`` (1-based, in
    the order of ``layout.circuits``) has the tee ``j_c<k>`` and the accumulator ``acc_c<k>``;
    each chamber reaches its tee through its damper valve ``v_<chamber>``, port junction
    ``j_<chamber>`` and pipe ``line_<chamber>`` (``|x| + |y| + 0.5 m`` long: from its corner to
    the centre line). An open chamber's valve vents to the reservoir ``tank`` at the static
    pressure. ``cylinders`` keeps only those of the base (the other corners keep their springs).
    """
    raw = plain(base.raw)
    ch = Chambers.of(base, cylinders)
    parts = _base_parts(raw)
    out = {"name": name or f"{raw.get('name', 'layout')}_layout", "description": description or layout.describe(ch)}
    for key in ("fluid", "vehicle"):
        out[key] = raw[key]
    out["cylinders"] = {c: raw["cylinders"][c] for c in ch.cylinders}
    nodes: dict = {}
    edges: dict = {}
    for c in range(ch.n):
        cyl, side = ch.cylinders[c // 2], SIDES[c % 2]
        nodes[ch.name(c)] = {"type": "chamber", "cylinder": cyl, "side": side}
    for k, g in enumerate(layout.circuits, start=1):
        tee, acc = f"j_c{k}", f"acc_c{k}"
        nodes[tee] = {"type": "junction", "volume": parts["tee"]}
        nodes[acc] = dict(parts["accumulator"])
        if parts["accumulator_valve"] is None:
            nodes.pop(tee)
            tee = acc
        else:
            edges[f"v_{acc}"] = {"from": tee, "to": acc, **parts["accumulator_valve"]}
        for c in g:
            cn = ch.name(c)
            j = c // 2
            nodes[f"j_{cn}"] = {"type": "junction", "volume": parts["port"]}
            edges[f"v_{cn}"] = {"from": cn, "to": f"j_{cn}", **parts["chamber_valve"]}
            length = abs(ch.x[j]) + abs(ch.y[j]) + BRANCH_ROUTING
            edges[f"line_{cn}"] = {"from": f"j_{cn}", "to": tee, "length": f"{length:.4g} m", **parts["pipe"]}
    if layout.open:
        p = raw.get("initial", {}).get("pressure", "2 MPa")
        nodes["tank"] = {"type": "reservoir", "pressure": p}
        for c in layout.open:
            cn = ch.name(c)
            edges[f"v_{cn}"] = {"from": cn, "to": "tank", **parts["chamber_valve"]}
    out["nodes"] = nodes
    out["edges"] = {k: _ordered(e) for k, e in edges.items()}
    for key in ("initial", "solver"):
        if key in raw:
            out[key] = raw[key]
    # the base's scenarios, but for roads read from a profile file: its name is relative to the
    # base circuit's folder, which a generated layout does not share (a generated ISO 8608 road is kept)
    scenarios = {k: v for k, v in (raw.get("scenarios") or {}).items() if not _reads_a_profile_file(v)}
    if scenarios:
        out["scenarios"] = scenarios
    return out


def _reads_a_profile_file(scenario) -> bool:
    """Whether a scenario's road is driven along a profile read from a file (``track.profile.file``)."""
    track = scenario.get("track") if isinstance(scenario, dict) else None
    profile = track.get("profile") if isinstance(track, dict) else None
    return isinstance(profile, dict) and "file" in profile


def _ordered(edge: dict) -> dict:
    """An edge with its type, from and to first, as hand-written circuits have them."""
    head = {k: edge[k] for k in ("type", "from", "to") if k in edge}
    return head | {k: v for k, v in edge.items() if k not in head}


def dump_circuit(tree: dict, header: str = "") -> str:
    """YAML text of a circuit tree, with ``header`` as leading comment lines."""
    import yaml

    lines = "".join(f"# {ln}".rstrip() + "\n" for ln in header.splitlines()) if header else ""
    return lines + yaml.safe_dump(tree, sort_keys=False, default_flow_style=None, width=4096)


def signature_header(layout: Layout, ch: Chambers, sig: Signature) -> str:
    """Comment lines naming a layout's circuits, class and stiffness figures."""
    units = {"bounce": "kN/m", "roll": "kN*m/rad", "pitch": "kN*m/rad", "warp": "kN/m"}
    rows = [
        f"layout: {layout.describe(ch)}",
        f"stiffens: {sig.stiffens} (" + ", ".join(f"{m} {sig.modes[m]}" for m in sig.modes) + ")",
    ]
    rows.append("static stiffness, wheels held (springs alone):")
    for m in sig.static:
        rows.append(f"  {m:<7} {sig.static[m] / 1e3:10.2f} {units[m]:<9} ({sig.springs_static[m] / 1e3:.2f})")
    return "\n".join(rows)


# -- the library ----------------------------------------------------------------------------------
#: Established layouts for a four-corner car with cylinders front_left, front_right, rear_left,
#: rear_right: file stem -> (layout in the short chamber names, what it stiffens, its source[, the
#: cylinders it keeps]).
LIBRARY = {
    "anti_roll": (
        "FLt+FRb+RLt+RRb | FRt+FLb+RRt+RLb",
        "Roll-stiff, warp-free: the paper's two-circuit full car (as circuits/fullcar.yaml). Each circuit joins one "
        "side's top chambers to the other side's bottom chambers, front and rear, so roll pushes fluid into the "
        "accumulators while pitch and warp only move it between the axles (bounce: rod volume only).",
        "Transient Characteristics of a Hydraulically Interconnected Suspension System (the reference paper, "
        "/work/shared/seeds); Smith, Zhang, Hu, 'Hydraulically interconnected vehicle suspension: handling "
        "performance', Vehicle System Dynamics 49, 2011.",
    ),
    "anti_pitch": (
        "FLt+FRt+RLb+RRb | RLt+RRt+FLb+FRb",
        "Pitch-stiff, roll- and warp-free: each circuit joins the front top chambers to the rear bottom chambers, so "
        "pitch pushes fluid into the accumulators while roll and warp only move it across the car (bounce: rod "
        "volume only).",
        "'Pitch-resistant hydraulically interconnected suspension systems for two-axle vehicles in the pitch "
        "plane', Journal of Vibration and Control, doi:10.1177/1077546314520829 (front rod-up, rear rod-down "
        "installation); Ding, Zhang et al., tri-axle pitch-resistant HIS, J. Vibration and Control.",
    ),
    "roll_and_pitch": (
        "FLt+RRb | FRt+RLb | RLt+FRb | RRt+FLb",
        "Roll- and pitch-stiff, warp- and bounce-soft (rod volume only): four diagonal circuits, each joining one "
        "corner's top chamber to the diagonally opposite corner's bottom chamber (an X-coupled configuration).",
        "Cao, Rakheja, Su, 'Roll- and pitch-plane coupled hydro-pneumatic suspension. Part 1: Feasibility "
        "analysis and suspension properties', Vehicle System Dynamics 48, 2010 (X-coupled configurations).",
    ),
    "axle_stabiliser": (
        "FLt+FRt | FLb+FRb | RLt+RRt | RLb+RRb",
        "A two-cylinder system at each axle with upper-to-upper and lower-to-lower lines: bounce- and pitch-stiff, "
        "roll- and warp-free (roll and warp only move fluid from one side to the other). This is the plumbing of "
        "the Kinetic/Toyota KDSS (front and rear upper chambers joined, lower chambers joined), whose cylinders "
        "sit on the anti-roll bars; hisnet has no anti-roll bar, so here the pairs act on the struts directly.",
        "Toyota/Lexus KDSS service description (Lexus GX 470: front and rear stabilizer cylinders, upper chambers "
        "connected, lower chambers connected); 'in-phase' (parallel) circuits of a roll-plane HIS.",
    ),
    "kdss_two_cylinder": (
        "FLt+RLt | FLb+RLb",
        "A two-cylinder stabiliser system, one cylinder per axle (on the front_left and rear_left struts; the right "
        "struts keep their springs alone), with an upper-to-upper and a lower-to-lower line, each with its "
        "accumulator. Roll-stiff and warp-free as the KDSS is meant to be (in roll both pistons stroke alike and "
        "push fluid into the accumulators; in warp they stroke oppositely and fluid only passes between them), but "
        "also bounce-stiff, since hisnet has no anti-roll bar to carry the cylinders: here they act on the struts.",
        "Toyota/Lexus KDSS service description (Lexus GX 470: 'a cylinder is installed to each of the front and "
        "rear stabilizer bars; the front and rear cylinder upper chambers and the front and rear lower chambers "
        "are each connected by a pipe').",
        ("front_left", "rear_left"),
    ),
    "axle_cross_link": (
        "FLt+FRb | FRt+FLb | RLt+RRb | RRt+RLb",
        "A left/right link at each axle: the paper's half-car circuits at the front and again at the rear, with no "
        "line between the axles. Roll-stiff like the full car's layout, but also warp-stiff (like anti-roll bars), "
        "since each axle resists its own roll.",
        "The reference paper's half car (its Fig. 3) at each axle; Ding, Zhang, Liu, Han, 'Dynamics analysis and "
        "design methodology of roll-resistant hydraulically interconnected suspensions for tri-axle straight "
        "trucks', J. Franklin Institute 353, 2016 (a roll-resistant pair of circuits per axle).",
    ),
}


def library_header(stem: str, base_file: str) -> str:
    layout, stiffens, source = LIBRARY[stem][0], LIBRARY[stem][1], LIBRARY[stem][2]
    import textwrap

    text = [f"Layout library: {stem} ({layout})", ""]
    text += textwrap.wrap("What it stiffens: " + stiffens, 100)
    text += textwrap.wrap("Source: " + source, 100)
    text += [""]
    text += textwrap.wrap(
        f"Generated by hisnet.studies.layouts.write_library from {base_file} (its vehicle, cylinders, fluid, "
        "accumulator, damper valves, pipe section and scenarios); each chamber reaches its circuit's tee on the car's "
        "centre line through its valve, port junction and a pipe |x| + |y| + 0.5 m long. Regenerate with "
        "`python -c 'import hisnet.studies.layouts as l; l.write_library()'` rather than editing by hand.",
        100,
    )
    return "\n".join(text)


def library_cylinders(stem: str):
    """The cylinders a library layout keeps (None: all of the base's)."""
    entry = LIBRARY[stem]
    return entry[3] if len(entry) > 3 else None


def write_library(base_file: str = "circuits/fullcar.yaml", out_dir: str = "circuits/layouts") -> list[str]:
    """Write the :data:`LIBRARY` layouts as circuit files on ``base_file``'s car; their paths."""
    from pathlib import Path

    from hisnet.input.loader import load

    base = load(base_file)
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    written = []
    for stem, (spec, *_rest) in LIBRARY.items():
        cyls = library_cylinders(stem)
        lay = Layout.parse(spec, Chambers.of(base, cyls))
        what = LIBRARY[stem][1].split(":")[0].split(",")[0]
        tree = layout_circuit(base, lay, name=stem, description=f"{what}: {spec}", cylinders=cyls)
        path = Path(out_dir) / f"{stem}.yaml"
        path.write_text(dump_circuit(tree, library_header(stem, base_file)))
        written.append(str(path))
    return written


# -- tables ---------------------------------------------------------------------------------------
def layout_ids(n: int) -> list[str]:
    """``L0001``, ``L0002``, ... for ``n`` layouts in enumeration order."""
    width = max(4, len(str(n)))
    return [f"L{i + 1:0{width}d}" for i in range(n)]


def ranked(enum: Enumeration, targets: dict[str, str] | None, tyres: bool = False) -> list[tuple[int, float | None]]:
    """Indices of ``enum.layouts`` with their scores, best first (enumeration order without
    targets; ties broken by fewer circuits, then enumeration order)."""
    if not targets:
        return [(i, None) for i in range(len(enum.layouts))]
    scored = [(i, score(s, targets, tyres)) for i, s in enumerate(enum.signatures)]
    return sorted(scored, key=lambda t: (-round(t[1], 12), len(enum.layouts[t[0]].circuits), t[0]))


def table_rows(enum: Enumeration, order, files: dict[int, str] | None = None) -> list[dict]:
    """One row per layout in ``order`` (pairs of index and score): its id, circuits, class, mode
    classes and static stiffnesses (SI), wheels held and on the tyres."""
    ids = layout_ids(len(enum.layouts))
    rows = []
    for rank_, (i, sc) in enumerate(order, start=1):
        lay, sig = enum.layouts[i], enum.signatures[i]
        row = {
            "rank": rank_,
            "id": ids[i],
            "circuits": len(lay.circuits),
            "open": len(lay.open),
            "layout": lay.describe(enum.chambers),
            "stiffens": sig.stiffens,
        }
        for m in sig.static:
            row[f"{m}_class"] = sig.modes[m]
        for m in sig.static:
            row[f"k_{m} [{_unit(m)}]"] = sig.static[m]
        for m in sig.static:
            row[f"k_{m}_tyres [{_unit(m)}]"] = sig.static_tyres[m]
        for m in sig.static:  # the stiffening over the springs alone, wheels held
            row[f"gain_{m}"] = sig.static[m] / sig.springs_static[m]
        row["score"] = "" if sc is None else sc
        row["file"] = (files or {}).get(i, "")
        rows.append(row)
    return rows


def _unit(mode: str) -> str:
    return "N*m/rad" if mode in ("roll", "pitch") else "N/m"


def write_csv(rows: list[dict], path) -> None:
    """The rows as a CSV table, written whole or not at all (:func:`hisnet.results.replaced`)."""
    import csv

    from hisnet.results import replaced

    fields = list(dict.fromkeys(k for r in rows for k in r)) or ["id"]  # rows may differ in their merits
    with replaced(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def write_layout_files(base, enum: Enumeration, indices, out_dir, written: dict | None = None) -> dict[int, str]:
    """A circuit file per layout index, named by its id, with its signature as a header; each
    file written is added to ``written`` as it is (so a failure part way keeps the list of the
    files written before it)."""
    from pathlib import Path

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ids = layout_ids(len(enum.layouts))
    written = {} if written is None else written
    for i in indices:
        lay, sig = enum.layouts[i], enum.signatures[i]
        tree = layout_circuit(base, lay, name=ids[i], description=f"{sig.stiffens}: {lay.describe(enum.chambers)}")
        header = f"Generated by `hisnet layouts` from {base.file}\n" + signature_header(lay, enum.chambers, sig)
        path = out / f"{ids[i]}.yaml"
        path.write_text(dump_circuit(tree, header))
        written[i] = str(path)
    return written


# -- comparison of layouts ---------------------------------------------------------------------------
# `hisnet compare` gathers figures of merit per circuit file into one row each, in groups: a
# transient scenario (run_figures), the static stiffness, the frequency response (frf_figures),
# ride on a road scenario (ride_merits) and handling (handling_merits). Every group is computed by
# the module that owns its physics; here they are only gathered, tabled and drawn. A group a file
# cannot give (a scenario it lacks, no roll axis) leaves its cells out and says why in the row's
# ``notes``; the table prints n/a there.

#: Figures of merit of a run: (column, unit of the table, SI-to-table scale)
MERITS = (
    ("peak_roll", "mrad", 1e3),
    ("peak_pitch", "mrad", 1e3),
    ("peak_bounce", "mm", 1e3),
    ("peak_warp", "mm", 1e3),
    ("peak_pressure", "MPa", 1e-6),
    ("min_pressure", "MPa", 1e-6),
)
#: of the frequency response of ``--frf INPUT:OUTPUT`` (the gain's unit is the response's, SI)
FRF_MERITS = (("frf_peak_gain", None, 1.0), ("frf_peak_hz", "Hz", 1.0))
#: of a ride run (:func:`hisnet.analysis.ride.ride_figures`): ISO 2631-1 weighted RMS accelerations (the seat
#: is the largest of the scenario's body points, travel and tyre load the largest over the corners)
RIDE_MERITS = (
    ("ride_seat_aw", "m/s^2", 1.0),
    ("ride_body_aw", "m/s^2", 1.0),
    ("ride_roll_aw", "rad/s^2", 1.0),
    ("ride_travel_rms", "mm", 1e3),
    ("ride_tyre_load_rms", "N", 1.0),
)
#: of handling (:mod:`hisnet.analysis.handling`): static roll gradient at 0 g, the front axle's share of the
#: lateral load transfer in steady cornering at 0.5 g
HANDLING_MERITS = (("roll_gradient", "deg/g", None), ("front_share", "%", 100.0))
#: what each group's figures come from, for the figures' titles
_GROUP_OF = (
    {k: "scenario" for k, _, _ in MERITS}
    | {k: "frf" for k, _, _ in FRF_MERITS}
    | {k: "ride" for k, _, _ in RIDE_MERITS}
    | {k: "handling" for k, _, _ in HANDLING_MERITS}
)


def run_figures(result) -> dict[str, float]:
    """Peak |body.roll|, |body.pitch|, |body.bounce| (SI), the peak |warp| of the wheels, and the
    highest and lowest pressure of any chamber or accumulator over a run."""
    from hisnet.analysis import mode_coordinate

    out = {}
    for m in ("roll", "pitch", "bounce"):
        name = f"body.{m}"
        out[f"peak_{m}"] = float(np.max(np.abs(result[name]))) if name in result else float("nan")
    try:
        out["peak_warp"] = float(np.max(np.abs(mode_coordinate(result, "warp"))))
    except HisnetError:
        out["peak_warp"] = float("nan")
    ps = [
        np.asarray(result[n])
        for n in result.channels
        if n.startswith("node.") and n.endswith(".p") and "[" not in n and not n.startswith("node.j_")
    ]
    out["peak_pressure"] = float(max(np.max(p) for p in ps)) if ps else float("nan")
    out["min_pressure"] = float(min(np.min(p) for p in ps)) if ps else float("nan")
    return out


def frf_figures(fr, output: str) -> dict[str, float]:
    """The highest resonance of ``output`` in the response ``fr`` (:func:`hisnet.analysis.frequency.find_peaks`):
    its gain (SI, per unit input) and frequency (Hz); with no peak inside the grid, the largest gain
    on it and where."""
    peaks = fr.peaks.get(output) or []
    if peaks:
        return {"frf_peak_gain": peaks[0].magnitude, "frf_peak_hz": peaks[0].frequency_hz}
    mag = fr.magnitude(output)
    i = int(np.nanargmax(mag))
    return {"frf_peak_gain": float(mag[i]), "frf_peak_hz": float(fr.frequencies_hz[i])}


def ride_merits(figs: dict) -> tuple[dict[str, float], list[str]]:
    """The ride merits of :func:`hisnet.analysis.ride.ride_figures`' ``figs``, and what is missing."""
    out, missing = {}, []
    comfort = figs["comfort"]
    seats = [f["weighted_rms"] for n, f in comfort.items() if n.startswith("body_point.")]
    if seats:
        out["ride_seat_aw"] = max(seats)
    else:
        missing.append("no body point (seat) in the scenario")
    for key, name in (("ride_body_aw", "body.bounce.ddot"), ("ride_roll_aw", "body.roll.ddot")):
        if name in comfort:
            out[key] = comfort[name]["weighted_rms"]
    if figs["suspension"]:
        out["ride_travel_rms"] = max(f["rms"] for f in figs["suspension"].values())
    if figs["tyres"]:
        out["ride_tyre_load_rms"] = max(f["dynamic_rms"] for f in figs["tyres"].values())
    return out, missing


def handling_merits(system) -> tuple[dict[str, float], list[str]]:
    """Roll gradient (:func:`hisnet.analysis.handling.static_roll_gradient`, rad per m/s^2) and the front
    axle's share of the steady lateral load transfer at 0.5 g (:func:`hisnet.analysis.handling.steady_state`),
    and what is missing (a car of one axle has no front share)."""
    from hisnet.analysis.handling import static_roll_gradient, steady_state
    from hisnet.physics.vehicle import G

    out = {"roll_gradient": static_roll_gradient(system)}
    if len(system.mech.axle_names) < 2:
        return out, ["one axle, no front share"]
    tr = steady_state(system, 0.5 * G)["axle_transfer"]
    out["front_share"] = float(tr[0] / tr.sum())
    return out, []


@dataclass
class Comparison:
    """What :func:`compare_layouts` gathered: a row per file (its merits, SI, and ``notes`` on the
    merits it could not give), the transient runs and the frequency responses (None where a file
    gave none), and the unit of the FRF gain."""

    rows: list[dict]
    results: list = field(default_factory=list)
    responses: list = field(default_factory=list)
    frf: tuple[str, str] | None = None
    frf_unit: str | None = None

    @property
    def labels(self) -> list[str]:
        return [r["layout"] for r in self.rows]

    def columns(self) -> list[tuple[str, str, float]]:
        """The merits any row has, in order: (key, unit, SI-to-unit scale)."""
        from hisnet.analysis.handling import DEG_PER_G

        cols = []
        for group in (MERITS, FRF_MERITS, RIDE_MERITS, HANDLING_MERITS):
            for k, u, s in group:
                if any(k in r for r in self.rows):
                    cols.append((k, u or self.frf_unit or "", DEG_PER_G if s is None else s))
        cols += [
            (f"k_{m}", "kN*m/rad" if m in ("roll", "pitch") else "kN/m", 1e-3)
            for m in MODES
            if any(f"k_{m}" in r for r in self.rows)
        ]
        return cols

    @property
    def failed(self) -> list[str]:
        """The files whose transient or ride run did not finish."""
        return [
            r["layout"] for r in self.rows if any(r.get(k, "success") != "success" for k in ("status", "ride_status"))
        ]


def compare_layouts(
    paths,
    scenario: str | None = None,
    end_time: float | None = None,
    stiffness: bool = True,
    frf: tuple[str, str] | None = None,
    frequencies=None,
    ride: str | None = None,
    skip: float = 1.0,
    handling: bool = False,
    progress=None,
    systems: dict | None = None,
) -> Comparison:
    """The figures of merit of each circuit file of ``paths``, a row per file (``systems``: the
    files' assembled systems by path, when the caller has them already):

    * ``scenario``: run it (``end_time`` overrides its end) and take :func:`run_figures`; the run's
      solver status is in ``status`` (a failed run keeps its figures up to the failure);
    * ``stiffness``: the static stiffness per mode, wheels held (:func:`hisnet.analysis.static_stiffness`);
    * ``frf = (input, output)``: the linear response at ``frequencies`` (Hz,
      :func:`hisnet.analysis.frequency.frequency_response`) and :func:`frf_figures`;
    * ``ride``: run that road scenario (``end_time`` too) and take :func:`ride_merits` of
      :func:`hisnet.analysis.ride.ride_figures` from ``skip`` s on;
    * ``handling``: :func:`handling_merits`.

    A file that cannot give a group (it lacks the input, the output or the ride scenario, or has no
    roll axis) leaves those merits out and says why in ``notes``.
    """
    from pathlib import Path

    from hisnet.analysis import AnalysisError, static_stiffness
    from hisnet.assembly.system import assemble
    from hisnet.input.loader import load
    from hisnet.run.solve import simulate

    cmp = Comparison([], frf=frf)
    for path in paths:
        system = systems[path] if systems and path in systems else assemble(load(path))
        circuit = system.circuit
        row: dict = {"layout": Path(path).stem, "file": str(path)}
        notes: list[str] = []
        result = fr = None
        if scenario is not None:
            sc = circuit.scenario(scenario)
            if end_time is not None:
                sc.end_time = end_time
            t0 = time.perf_counter()
            result = simulate(system, sc)
            row["status"] = result.solver["status"]
            row["wall_s"] = time.perf_counter() - t0
            row.update(run_figures(result))
        if stiffness:
            for m in system.mech.mode_inertias():
                row[f"k_{m}"] = static_stiffness(system, m, tyres=False).value
        if frf is not None:
            from hisnet.analysis import frequency as fq

            inp, out = frf
            if inp not in fq.inputs(system):
                notes.append(f"frf: no input {inp!r}")
            else:
                try:
                    fr = fq.frequency_response(system, inp, [out], frequencies)
                except KeyError as exc:
                    notes.append(f"frf: {exc.args[0]}")
                else:
                    row.update(frf_figures(fr, fr.outputs[0]))
                    cmp.frf_unit = cmp.frf_unit or fr.unit_of(fr.outputs[0])
        if ride is not None:
            _ride_row(circuit, system, ride, end_time, skip, row, notes)
        if handling:
            try:
                merits, missing = handling_merits(system)
            except AnalysisError as exc:
                notes.append(f"handling: {exc}")
            else:
                row.update(merits)
                notes += [f"handling: {m}" for m in missing]
        row["notes"] = "; ".join(notes)
        cmp.rows.append(row)
        cmp.results.append(result)
        cmp.responses.append(fr)
        if progress is not None:
            progress(row)
    for row in cmp.rows:  # a mode others have and this car has not (a roll-plane car has no pitch)
        lacks = [m for m in MODES if f"k_{m}" not in row and any(f"k_{m}" in r for r in cmp.rows)]
        if lacks:
            row["notes"] = "; ".join(filter(None, [row["notes"], f"stiffness: no {' or '.join(lacks)} mode"]))
    return cmp


def _ride_row(circuit, system, name, end_time, skip, row, notes) -> None:
    """The ride merits of the run of scenario ``name`` into ``row``, or why not into ``notes``."""
    from hisnet.analysis.ride import ride_figures
    from hisnet.run.solve import simulate

    if name not in circuit.scenarios:
        notes.append(f"ride: no scenario {name!r}")
        return
    sc = circuit.scenario(name)
    if end_time is not None:
        sc.end_time = end_time
    result = simulate(system, sc)
    row["ride_status"] = result.solver["status"]
    if result.solver["status"] != "success":
        notes.append(f"ride: the run did not finish ({result.solver['status']})")
        return
    try:
        figs = ride_figures(result, skip=skip)
    except ValueError as exc:
        notes.append(f"ride: {exc}")
        return
    merits, missing = ride_merits(figs)
    row.update(merits)
    notes += [f"ride: {m}" for m in missing]


def plot_histories(results, labels, out_dir) -> list[str]:
    """The body's roll, pitch and bounce of every run on shared axes (``compare_timeseries.png``)."""
    from pathlib import Path

    from hisnet.faces.plot import plot_results, save_figure

    channels = [c for c in ("body.roll", "body.pitch", "body.bounce") if all(c in r for r in results)]
    fig = plot_results(results, channels, labels=labels)
    return [str(p) for p in save_figure(fig, Path(out_dir) / "compare_timeseries", ["png"])]


def plot_responses(cmp: Comparison, out_dir) -> list[str]:
    """The gain and phase of every file's frequency response overlaid (``compare_frf.png``,
    :func:`hisnet.analysis.frequency.bode_figure`)."""
    from pathlib import Path

    import matplotlib.pyplot as plt

    from hisnet.analysis.frequency import bode_figure

    got = [(lab, fr) for lab, fr in zip(cmp.labels, cmp.responses) if fr is not None]
    if not got:
        return []
    inp, out = cmp.frf
    fig = bode_figure([fr for _, fr in got], got[0][1].outputs[0], [lab for lab, _ in got], f"{out} per unit {inp}")
    path = Path(out_dir) / "compare_frf.png"
    try:
        fig.savefig(path, dpi=100)
    finally:
        plt.close(fig)
    return [str(path)]


def plot_comparison(cmp: Comparison, out_dir, scenario: str | None = None, ride: str | None = None) -> list[str]:
    """A bar chart per figure of merit (and per static stiffness) across the files of ``cmp``, each
    ``compare_<merit>.png`` in ``out_dir`` (a file without the merit is marked n/a); their paths."""
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = cmp.rows
    names = cmp.labels
    whats = {
        "scenario": scenario,
        "frf": cmp.frf and f"{cmp.frf[1]} per unit {cmp.frf[0]}",
        "ride": ride and f"ride, {ride}",
        "handling": "handling",
    }
    written = []
    for key, unit, scale in cmp.columns():
        vals = [r.get(key, np.nan) * scale for r in rows]
        if not any(np.isfinite(vals)):
            continue
        fig, ax = plt.subplots(figsize=(max(4.0, 1.1 * len(rows) + 1.5), 3.2))
        ax.bar(range(len(rows)), vals, color="tab:blue")
        for i, v in enumerate(vals):
            if not np.isfinite(v):
                ax.text(
                    i,
                    0.02,
                    "n/a",
                    ha="center",
                    va="bottom",
                    fontsize=8,
                    color="tab:red",
                    transform=ax.get_xaxis_transform(),
                )
        ax.set_xticks(range(len(rows)), names, rotation=30, ha="right")
        what = "static stiffness, wheels held" if key.startswith("k_") else whats[_GROUP_OF[key]]
        ax.set_ylabel(f"{key} [{unit}]")
        ax.set_title(f"{key} ({what})", fontsize=10)
        fig.subplots_adjust(left=0.18, right=0.97, top=0.88, bottom=0.32)  # room for the rotated names
        path = Path(out_dir) / f"compare_{key}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        written.append(str(path))
    return written
