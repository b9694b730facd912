"""Layout enumeration, symmetry reduction and the stiffness signature (hisnet.studies.layouts).

* Counts: the number of distinct layouts from the enumeration against Burnside's lemma applied to
  a brute force over *labelled* assignments (every map of the 2N chambers to K circuit labels,
  made into a set of chamber groups), counting the groupings each symmetry leaves unchanged.
* The half car by hand: 4 chambers (Lt, Lb, Rt, Rb) in at most two circuits. One circuit: 1.
  Two circuits: {Lt,Rt | Lb,Rb} and {Lt,Rb | Rt,Lb} (each its own mirror image), a single chamber
  against the other three (4 labelled, 2 up to the mirror: a top or a bottom chamber alone), and
  {Lt,Lb | Rt,Rb} is degenerate: 1 + 2 + 2 = 5.
* Stiffness: the cross-connected half car's closed form ``k_roll = 2*k_s*b^2 + 2*b^2*(A_p + A_a)^2/C``
  (as in tests/unit/test_static_stiffness.py) and the full car's modal volumes by hand.
"""

import itertools
import math

import numpy as np
import pytest

import hisnet
from hisnet.studies import layouts as L


def chambers(n_axles):
    """Cylinders at (+-1.3, +-0.75) m (full car) or (0, +-0.75) m (half car)."""
    if n_axles == 1:
        names, xy = ["left", "right"], [(0.0, 0.75), (0.0, -0.75)]
    else:
        names = ["front_left", "front_right", "rear_left", "rear_right"]
        xy = [(1.3, 0.75), (1.3, -0.75), (-1.3, 0.75), (-1.3, -0.75)]
    A_p, A_a = math.pi * 0.028**2 / 4, math.pi * (0.028**2 - 0.014**2) / 4
    n = len(names)
    return L.Chambers(
        names, names, np.full(n, A_p), np.full(n, A_a), np.array([p[0] for p in xy]), np.array([p[1] for p in xy])
    )


def burnside_count(ch, K, front_rear=False, allow_open=False):
    """Orbits of the symmetry group on valid groupings, by Burnside's lemma over a brute force."""
    labels = range(-1 if allow_open else 0, K)
    groupings = set()
    for assign in itertools.product(labels, repeat=ch.n):
        blocks = {}
        for c, k in enumerate(assign):
            blocks.setdefault(k, set()).add(c)
        open_ = frozenset(blocks.pop(-1, ()))
        circuits = frozenset(frozenset(b) for b in blocks.values())
        if not circuits:
            continue
        if any(len(b) == 2 and len({c // 2 for c in b}) == 1 for b in circuits):
            continue  # both chambers of one cylinder only
        groupings.add((circuits, open_))
    # the symmetries, built here from the positions (not with L.symmetry_group)
    perms = [lambda j: j]
    cyl = list(zip(ch.x, ch.y))
    mirror = {j: cyl.index((x, -y)) for j, (x, y) in enumerate(cyl)}
    perms.append(lambda j: mirror[j])
    if front_rear:
        fr = {j: cyl.index((-x, y)) for j, (x, y) in enumerate(cyl)}
        perms += [lambda j: fr[j], lambda j: fr[mirror[j]]]
    fixed = 0
    for g in perms:

        def image(c, g=g):
            return 2 * g(c // 2) + c % 2

        for circuits, open_ in groupings:
            img = frozenset(frozenset(image(c) for c in b) for b in circuits)
            if img == circuits and frozenset(image(c) for c in open_) == open_:
                fixed += 1
    assert fixed % len(perms) == 0
    return fixed // len(perms)


def test_half_car_counts_by_hand_and_by_burnside():
    ch = chambers(1)
    assert len(L.enumerate_layouts(ch, 1)) == 1
    assert len(L.enumerate_layouts(ch, 2)) == 5  # the module docstring's hand count
    for K in (1, 2, 3, 4):
        assert len(L.enumerate_layouts(ch, K)) == burnside_count(ch, K), K


@pytest.mark.parametrize("K", [1, 2, 3])
@pytest.mark.parametrize("front_rear", [False, True])
def test_full_car_counts_equal_burnside(K, front_rear):
    ch = chambers(2)
    assert len(L.enumerate_layouts(ch, K, front_rear)) == burnside_count(ch, K, front_rear)


def test_counts_with_open_chambers_equal_burnside():
    for ch, K in ((chambers(1), 3), (chambers(2), 2)):
        got = L.enumerate_layouts(ch, K, allow_open=True)
        assert len(got) == burnside_count(ch, K, allow_open=True)
        assert any(lay.open for lay in got) and all(lay.circuits for lay in got)


def test_enumerated_layouts_are_valid_and_pairwise_inequivalent():
    ch = chambers(2)
    lays = L.enumerate_layouts(ch, 3)
    group = L.symmetry_group(ch)
    assert len(group) == 2
    for lay in lays:
        assert L.is_valid(lay) and 1 <= len(lay.circuits) <= 3
        assert sorted(c for g in lay.circuits for c in g) == list(range(8))
        mirror = lay.permuted(group[1])
        assert L.canonical(mirror, group) == lay  # each is its class's canonical member
    assert len(set(lays)) == len(lays)


def test_describe_and_parse_round_trip_and_errors():
    ch = chambers(2)
    lay = L.Layout.parse(L.LIBRARY["anti_roll"][0], ch)
    assert L.Layout.parse(lay.describe(ch), ch) == lay
    assert L.Layout.parse("front_left_top+FRb+RLt+RRb | FRt+FLb+RRt+RLb", ch) == lay
    with pytest.raises(L.LayoutError, match="no chamber"):
        L.Layout.parse("FLt+XXb | FRt", ch)
    with pytest.raises(L.LayoutError, match="exactly once"):
        L.Layout.parse("FLt+FRb", ch)


def test_asymmetric_car_is_refused():
    ch = chambers(2)
    ch.y[0] = 0.8
    with pytest.raises(L.LayoutError, match="not left/right-symmetric"):
        L.symmetry_group(ch)


CROSS = """
name: cross_connected
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1400 MPa, bulk_modulus_slope: 0}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
    right: {y: -0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
cylinders:
  left: &cyl {corner: left, bore: 40 mm, rod_diameter: 20 mm, stroke: 200 mm, dead_volume_top: 10 ml,
               dead_volume_bottom: 10 ml}
  right: {<<: *cyl, corner: right}
initial: {pressure: 2 MPa}
"""


def test_cross_connected_half_car_roll_stiffness_is_its_closed_form():
    circuit = hisnet.loads(CROSS)
    ch = L.Chambers.of(circuit)
    mech = hisnet.assemble(circuit).mech
    b, k_s, C = 0.75, 20e3, 3.0e-11
    A_p, A_a = math.pi * 0.04**2 / 4, math.pi * (0.04**2 - 0.02**2) / 4
    lay = L.Layout.parse("Lt+Rb | Rt+Lb", ch)
    sig = L.stiffness_signature(lay, ch, mech, [C, C])
    assert sig.static["roll"] == pytest.approx(2 * k_s * b**2 + 2 * b**2 * (A_p + A_a) ** 2 / C, rel=1e-12)
    # bounce: each circuit takes A_p from one strut's top and gives A_a to the other's bottom: A_rod per metre
    assert sig.static["bounce"] == pytest.approx(2 * k_s + 2 * (A_p - A_a) ** 2 / C, rel=1e-12)
    assert sig.modes == {"bounce": "rod", "roll": "stiff"} and sig.stiffens == "roll"
    # top to top: roll moves fluid across, bounce pushes piston area into one circuit, annulus into the other
    par = L.stiffness_signature(L.Layout.parse("Lt+Rt | Lb+Rb", ch), ch, mech, [C, C])
    assert par.static["roll"] == pytest.approx(2 * k_s * b**2, rel=1e-12)
    assert par.static["bounce"] == pytest.approx(2 * k_s + ((2 * A_p) ** 2 + (2 * A_a) ** 2) / C, rel=1e-12)
    assert par.modes == {"bounce": "stiff", "roll": "free"}


def full_car_mech():
    import yaml

    corner = {"unsprung_mass": "50 kg", "tyre_stiffness": "200 kN/m", "spring_stiffness": "20 kN/m"}
    corners = {
        n: {"x": f"{x} m", "y": f"{y} m", **corner}
        for n, x, y in (
            ("front_left", 1.3, 0.75),
            ("front_right", 1.3, -0.75),
            ("rear_left", -1.3, 0.75),
            ("rear_right", -1.3, -0.75),
        )
    }
    text = yaml.safe_dump(
        {
            "name": "springs",
            "fluid": {"density": "870 kg/m^3", "viscosity": "0.05 Pa*s", "bulk_modulus": "1400 MPa"},
            "vehicle": {
                "body": {"mass": "1400 kg", "roll_inertia": "500 kg*m^2", "pitch_inertia": "2000 kg*m^2"},
                "corners": corners,
            },
            "initial": {"pressure": "2 MPa"},
        }
    )
    return hisnet.assemble(hisnet.loads(text)).mech


def test_paper_layout_is_found_roll_stiff_and_warp_free():
    ch, mech = chambers(2), full_car_mech()
    paper = L.Layout.parse(L.LIBRARY["anti_roll"][0], ch)
    found = L.enumerate_layouts(ch, 2)
    assert paper in found
    C = 4.0e-11
    sig = L.stiffness_signature(paper, ch, mech, [C, C])
    assert sig.modes == {"bounce": "rod", "roll": "stiff", "pitch": "free", "warp": "free"}
    A_p, A_a, b, a, k_s = ch.piston_area[0], ch.annulus_area[0], 0.75, 1.3, 20e3
    # roll: each circuit takes 2*(A_p + A_a)*b per radian (the fullcar.yaml header's volume budget)
    assert sig.volumes["roll"] == pytest.approx([2 * (A_p + A_a) * b, -2 * (A_p + A_a) * b], rel=1e-12)
    assert sig.static["roll"] == pytest.approx(4 * k_s * b**2 + 2 * (2 * (A_p + A_a) * b) ** 2 / C, rel=1e-12)
    assert sig.static["pitch"] == pytest.approx(4 * k_s * a**2, rel=1e-12)
    assert sig.static["warp"] == pytest.approx(k_s, rel=1e-12)  # warp-free: the springs alone
    # the mirror of the paper's layout (circuits swapped) is the same layout
    assert L.canonical(paper.permuted(L.symmetry_group(ch)[1]), L.symmetry_group(ch)) == L.canonical(
        paper, L.symmetry_group(ch)
    )


def test_library_classes_are_what_their_comments_say():
    ch, mech = chambers(2), full_car_mech()
    want = {
        "anti_roll": "roll",
        "anti_pitch": "pitch",
        "roll_and_pitch": "roll+pitch",
        "axle_stabiliser": "bounce+pitch",
        "axle_cross_link": "roll+warp",
        "kdss_two_cylinder": "bounce+roll",  # no anti-roll bar: the cylinders act on the struts
    }
    assert set(want) == set(L.LIBRARY)
    for stem, cls in want.items():
        sub = ch
        if L.library_cylinders(stem):
            keep = [ch.cylinders.index(c) for c in L.library_cylinders(stem)]
            sub = L.Chambers(
                [ch.cylinders[j] for j in keep],
                [ch.corners[j] for j in keep],
                ch.piston_area[keep],
                ch.annulus_area[keep],
                ch.x[keep],
                ch.y[keep],
            )
        lay = L.Layout.parse(L.LIBRARY[stem][0], sub)
        sig = L.stiffness_signature(lay, sub, mech, [4e-11] * len(lay.circuits))
        assert sig.stiffens == cls, stem
        for m in L.MODES:  # a free mode has the springs' stiffness, a stiff one half as much again
            if sig.modes[m] == "free":
                assert sig.modal[m] == pytest.approx(sig.springs[m], rel=1e-12), (stem, m)
            if sig.modes[m] == "stiff":
                assert sig.modal[m] > 1.5 * sig.springs[m], (stem, m)


def test_ranking_prefers_the_targets():
    ch, mech = chambers(2), full_car_mech()
    lays = [L.Layout.parse(L.LIBRARY[s][0], ch) for s in ("anti_roll", "anti_pitch", "roll_and_pitch")]
    cm = L.ComplianceModel(4e-11, np.zeros(8))
    enum = L.Enumeration(ch, lays, [L.stiffness_signature(lay, ch, mech, cm) for lay in lays], cm, {})
    best = L.ranked(enum, L.parse_targets("roll:max,pitch:max,warp:min,bounce:min"))
    assert best[0][0] == 2  # roll_and_pitch
    assert L.ranked(enum, L.parse_targets("pitch:max,roll:min"))[0][0] == 1
    assert L.ranked(enum, L.parse_targets("roll:max,pitch:min"))[0][0] == 0
    for bad in ("roll", "roll:big", "heave:max"):
        with pytest.raises(L.LayoutError, match="--rank"):
            L.parse_targets(bad)


def test_mirror_and_front_rear_images_have_the_same_stiffness():
    # the car is symmetric about both axes (springs, tyres, cylinders, centre of gravity midway), so
    # a layout and its images must give the same static stiffness in every mode
    ch, mech = chambers(2), full_car_mech()
    group = L.symmetry_group(ch, front_rear=True)
    assert len(group) == 4
    cm = L.ComplianceModel(4e-11, np.linspace(1e-13, 2e-13, 8)[[0, 1, 0, 1, 0, 1, 0, 1]])  # top/bottom branches
    for lay in L.enumerate_layouts(ch, 3)[::7]:
        ref = L.stiffness_signature(lay, ch, mech, cm)
        for g in group[1:]:
            img = L.stiffness_signature(lay.permuted(g), ch, mech, cm)
            for m in L.MODES:
                assert img.static[m] == pytest.approx(ref.static[m], rel=1e-10), (lay.describe(ch), m)
                assert img.static_tyres[m] == pytest.approx(ref.static_tyres[m], rel=1e-10)
            assert img.modes == ref.modes
