"""Static stiffness (hisnet.analysis.static_stiffness) against closed forms.

* Springs and tyres alone: a four-corner car with unequal springs, tyres and positions, whose
  static compliance is the inverse of its stiffness matrix, and the symmetric half car, whose
  bounce and roll stiffness are springs in series with tyres.
* A cross-connected roll circuit: each circuit joins the top chamber of one cylinder to the bottom
  chamber of the other and an accumulator. A roll ``phi`` of the body over fixed wheels compresses
  the left strut by ``b*phi`` and extends the right one: circuit A loses ``(A_p + A_a)*b*phi`` of
  volume and circuit B gains as much. With circuit compliance ``C = sum(V)/beta(p) + V_gas/(gamma*p)``
  (the oil's and the gas's, in parallel), the pressures change by ``+-(A_p + A_a)*b*phi/C``, and the
  strut forces ``A_p*dp_top - A_a*dp_bottom`` give the roll moment, so::

      k_roll = 2*k_s*b^2 + 2*b^2*(A_p + A_a)^2 / C
"""

import math

import numpy as np
import pytest

import hisnet
from hisnet.analysis import AnalysisError, static_equilibrium, static_stiffness


def corner(x, y, k_s, k_t, m=40.0):
    return {
        "x": f"{x} m",
        "y": f"{y} m",
        "unsprung_mass": f"{m} kg",
        "tyre_stiffness": f"{k_t} N/m",
        "spring_stiffness": f"{k_s} N/m",
    }


def mechanics_only(corners, pitch=True):
    body = {"mass": "1400 kg", "roll_inertia": "500 kg*m^2"}
    if pitch:
        body["pitch_inertia"] = "2000 kg*m^2"
    import yaml

    return yaml.safe_dump(
        {
            "name": "springs",
            "fluid": {"density": "870 kg/m^3", "viscosity": "0.05 Pa*s", "bulk_modulus": "1400 MPa"},
            "vehicle": {"body": body, "corners": corners},
            "initial": {"pressure": "2 MPa"},
        }
    )


def test_springs_and_tyres_of_an_asymmetric_car_give_the_inverse_of_k():
    corners = {
        "fl": corner(1.2, 0.8, 21e3, 210e3),
        "fr": corner(1.2, -0.75, 25e3, 190e3),
        "rl": corner(-1.5, 0.7, 30e3, 230e3),
        "rr": corner(-1.4, -0.8, 18e3, 200e3),
    }
    system = hisnet.assemble(hisnet.loads(mechanics_only(corners)))
    K = system.mech.stiffness_matrix()
    flex = np.linalg.inv(K)  # static compliance of q under a generalised load
    for mode, dof in (("bounce", 0), ("roll", 1), ("pitch", 2)):
        got = static_stiffness(system, mode, tyres=True).value
        assert got == pytest.approx(1.0 / flex[dof, dof], rel=1e-6), mode
        # wheels held: the body on its springs alone
        Kb = K[:3, :3]
        got = static_stiffness(system, mode, tyres=False).value
        assert got == pytest.approx(1.0 / np.linalg.inv(Kb)[dof, dof], rel=1e-6), mode


def test_symmetric_car_bounce_roll_and_warp_are_springs_in_series_with_tyres():
    k_s, k_t, b, a = 20e3, 200e3, 0.75, 1.3
    corners = {n: corner(x, y, k_s, k_t) for n, x, y in (("fl", a, b), ("fr", a, -b), ("rl", -a, b), ("rr", -a, -b))}
    system = hisnet.assemble(hisnet.loads(mechanics_only(corners)))
    series = k_s * k_t / (k_s + k_t)
    assert static_stiffness(system, "bounce").value == pytest.approx(4 * series, rel=1e-6)
    assert static_stiffness(system, "roll").value == pytest.approx(4 * series * b**2, rel=1e-6)
    assert static_stiffness(system, "pitch").value == pytest.approx(4 * series * a**2, rel=1e-6)
    assert static_stiffness(system, "bounce", tyres=False).value == pytest.approx(4 * k_s, rel=1e-6)
    # warp: the body stays level, each corner's spring and tyre carry the diagonal displacement
    assert static_stiffness(system, "warp", tyres=True).value == pytest.approx(series, rel=1e-6)
    assert static_stiffness(system, "warp", tyres=False).value == pytest.approx(k_s, rel=1e-6)


def test_half_car_has_no_pitch_or_warp():
    corners = {"left": corner(0, 0.75, 20e3, 200e3), "right": corner(0, -0.75, 20e3, 200e3)}
    system = hisnet.assemble(hisnet.loads(mechanics_only(corners, pitch=False)))
    for mode in ("pitch", "warp"):
        with pytest.raises(AnalysisError, match=mode):
            static_stiffness(system, mode)
    with pytest.raises(AnalysisError, match="unknown mode"):
        static_stiffness(system, "heave")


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
nodes:
  left_top: {type: chamber, cylinder: left, side: top}
  left_bottom: {type: chamber, cylinder: left, side: bottom}
  right_top: {type: chamber, cylinder: right, side: top}
  right_bottom: {type: chamber, cylinder: right, side: bottom}
  acc_a: {type: accumulator, precharge_pressure: 0.5 MPa, precharge_volume: 200 ml, gamma: 1.45, oil_volume: 2 ml}
  acc_b: {type: accumulator, precharge_pressure: 0.5 MPa, precharge_volume: 200 ml, gamma: 1.45, oil_volume: 2 ml}
edges:
  o1: {type: orifice, from: left_top, to: acc_a, diameter: 3 mm}
  o2: {type: orifice, from: acc_a, to: right_bottom, diameter: 3 mm}
  o3: {type: orifice, from: right_top, to: acc_b, diameter: 3 mm}
  o4: {type: orifice, from: acc_b, to: left_bottom, diameter: 3 mm}
initial: {pressure: 2 MPa}
"""


def test_cross_connected_roll_stiffness_equals_its_closed_form():
    circuit = hisnet.loads(CROSS)
    system = hisnet.assemble(circuit)
    b, k_s = 0.75, 20e3
    bore, rod, stroke = 0.040, 0.020, 0.200
    A_p = math.pi * bore**2 / 4
    A_a = A_p - math.pi * rod**2 / 4
    p = 2e6
    beta = 1400e6
    V_gas = 200e-6 * (0.5e6 / p) ** (1 / 1.45)
    V_oil = 10e-6 + A_p * stroke / 2 + 10e-6 + A_a * stroke / 2 + 2e-6 + (200e-6 - V_gas)
    C = V_oil / beta + V_gas / (1.45 * p)
    expected = 2 * k_s * b**2 + 2 * b**2 * (A_p + A_a) ** 2 / C
    got = static_stiffness(system, "roll", tyres=False)
    assert got.value == pytest.approx(expected, rel=2e-4)
    # the hydraulic part alone is most of it, so the check is not carried by the springs
    assert expected > 5 * 2 * k_s * b**2
    # bounce pushes both circuits alike: equal pressures, and the gas stiffness acts on the rod areas
    y, _ = static_equilibrium(system, np.array([-1e3, 0, 0, 0]), fixed_dofs=system.mech.wheel)
    pa, pb = system.node_pressure(y, "acc_a"), system.node_pressure(y, "acc_b")
    assert pa == pytest.approx(pb, rel=1e-9) and pa > p


def test_static_equilibrium_keeps_each_circuit_at_one_pressure_and_its_fluid_mass():
    system = hisnet.assemble(hisnet.loads(CROSS))
    y, reaction = static_equilibrium(system, np.array([0.0, 5e3, 0.0, 0.0]))
    np.testing.assert_allclose(system.fluid_mass(y), system.fluid_mass(system.initial_state()), rtol=1e-9)
    pa = [system.node_pressure(y, n) for n in ("left_top", "acc_a", "right_bottom")]
    pb = [system.node_pressure(y, n) for n in ("right_top", "acc_b", "left_bottom")]
    assert np.ptp(pa) < 1e-6 * pa[0] and np.ptp(pb) < 1e-6 * pb[0]
    # positive roll (right side down) extends the left strut: circuit A (left top, right bottom) gains volume
    assert pb[0] > 2e6 > pa[0]
    assert np.all(reaction == 0.0)


def test_full_car_at_0_3_g_converges_at_the_first_attempt_whatever_came_before(monkeypatch):
    # the pitch unknown is zero by symmetry but left at round-off (1e-14 to 1e-10) on the way;
    # MINPACK's difference step, relative to each unknown, fell to 1e-20 there: a zero column of
    # the Jacobian, a NaN step and "not making good progress" (residual 0.65, then 0.125 in the
    # continuation). The Jacobian's absolute step must not care; no continuation is allowed here
    from pathlib import Path

    from hisnet import analysis
    from hisnet.analysis import handling

    monkeypatch.setattr(analysis, "CONTINUATION_SHARES", ())
    path = Path(__file__).resolve().parents[2] / "circuits" / "fullcar.yaml"
    system = handling.handling_system(hisnet.assemble(hisnet.load(path)))
    f = system.mech.lateral_load * 0.3 * 9.80665
    alone, _ = static_equilibrium(system, f)
    static_equilibrium(system, 0.5 * f)
    after, _ = static_equilibrium(system, f)
    np.testing.assert_array_equal(after, alone)  # a pure residual: the same state to the last bit
    assert alone[system.mq][1] > 0.0
