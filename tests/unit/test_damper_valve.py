"""Quasi-static characteristic of the damper valve (bleed + two one-way spools, the paper's Fig. 4).

Every pressure drop of the sweep gets its own pair of reservoirs with one damper valve between them,
all in one circuit, integrated by hisnet.simulate until the spools are at rest. The steady lift and
flow are compared with the spool force balance of eq. (9) solved by hand (closed form below), for
both spool models: ``dynamic`` (eq. 9 integrated to rest) and ``quasi_static`` (its rest point at
once), which must give the same characteristic.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import hisnet
from hisnet.errors import SchemaError
from hisnet.input.scenarios import Scenario
from hisnet.physics.components.orifices import orifice_flow
from hisnet.physics.components.valves import LIFT_EPS
from hisnet.physics.smooth import reg_root

P_MEAN = 10.0e6
DP_T = 5.0e3
BLEED_CDA = 0.7 * math.pi * (1.0e-3) ** 2 / 4  # default bleed Cd 0.7, 1 mm hole
FACE = math.pi * (8e-3) ** 2 / 4  # spool face A_s
WIDTH = math.pi * 8e-3  # port edge w
K = 20e3  # spool spring
K_F = 0.43  # default flow-force coefficient
K_C = 1.0e7  # default seat/stop stiffness
X_MAX = 1.5e-3
CD = 0.7
CRACK = {+1: 1.0e6, -1: 0.5e6}  # forward, reverse
# The seat contact and the open area are smoothed over |x| < LIFT_EPS; on a seat of stiffness k_c that
# is the last (k + k_c)*LIFT_EPS/A_s = 0.2 MPa below the cracking pressure, where a closed spool leaks
# at most w*LIFT_EPS/4 (0.8 % of the bleed area). A quasi-static spool has no seat contact: its band
# is the last (k + K_f*w*dp)*LIFT_EPS/A_s, under 1 kPa.
SEAT_BAND = {"dynamic": (K + K_C) * LIFT_EPS / FACE, "quasi_static": (K + K_F * WIDTH * 1e6) * LIFT_EPS / FACE}

SWEEP = [0.2e6, 0.4e6, 0.6e6, 0.75e6, 0.9e6, 1.1e6, 1.3e6, 1.6e6, 2.0e6, 3.0e6, 4.0e6, 6.0e6]

VALVE = """\
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1500 MPa}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    only: {y: 0 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
templates:
  valve: &valve
    bleed_diameter: 1.0 mm
    forward: &spool
      model: {model}
      cracking_pressure: 1.0 MPa
      spool_diameter: 8 mm
      port_diameter: 8 mm
      max_lift: 1.5 mm
      spring_stiffness: 20 kN/m
      spool_mass: 5 g
      damping: 5 N*s/m
    reverse: {<<: *spool, cracking_pressure: 0.5 MPa}
initial: {pressure: 10 MPa}
"""


def circuit_text(model: str = "dynamic") -> str:
    nodes, edges = [], []
    for i, dp in enumerate(SWEEP):
        for tag, sign in (("pos", 1), ("neg", -1)):
            up = P_MEAN + sign * dp / 2
            down = P_MEAN - sign * dp / 2
            nodes.append(f"  a_{tag}{i}: {{type: reservoir, pressure: {up:.1f} Pa}}")
            nodes.append(f"  b_{tag}{i}: {{type: reservoir, pressure: {down:.1f} Pa}}")
            edges.append(f"  v_{tag}{i}: {{type: damper_valve, from: a_{tag}{i}, to: b_{tag}{i}, <<: *valve}}")
    return VALVE.replace("{model}", model) + "nodes:\n" + "\n".join(nodes) + "\nedges:\n" + "\n".join(edges) + "\n"


def spool_lift(dp: float, sigma: int) -> float:
    """Static lift of the spool of direction ``sigma`` from eq. (9) with x' = x'' = 0 (open part only).

    Open, between seat and stop:  A_s*sigma*dp - F0 - k*x - K_f*w*x*|dp| = 0
    Against the stop (x > x_max): ... - k_c*(x - x_max) = 0
    Returns 0 for a closed spool (x <= 0: no open area).
    """
    push = FACE * sigma * dp - CRACK[sigma] * FACE
    if push <= 0:
        return 0.0
    x = push / (K + K_F * WIDTH * abs(dp))
    if x > X_MAX:
        x = (push + K_C * X_MAX) / (K + K_F * WIDTH * abs(dp) + K_C)
    return x


def full_lift_pressure(sigma: int) -> float:
    """Drop at which the spool reaches its stop: (F0 + k*x_max)/(A_s - K_f*w*x_max)."""
    return (CRACK[sigma] * FACE + K * X_MAX) / (FACE - K_F * WIDTH * X_MAX)


def valve_flow(dp: float, rho: float) -> float:
    cda = BLEED_CDA + CD * WIDTH * (spool_lift(dp, +1) + spool_lift(dp, -1))
    return math.sqrt(2 / rho) * reg_root(dp, DP_T) * cda


@pytest.fixture(scope="module", params=["dynamic", "quasi_static"])
def sweep(request):
    system = hisnet.assemble(hisnet.loads(circuit_text(request.param)))
    assert system.n_p == 0  # only reservoirs: the drops are imposed exactly
    # a quasi-static spool has no states: the reservoirs leave none at all
    assert system.n_states - system.mv.stop == (4 * len(SWEEP) * 2 if request.param == "dynamic" else 0)
    result = hisnet.simulate(system, Scenario("settle", end_time=0.08, output_interval=0.01))
    assert result.success, result.solver["message"]
    # flows are mass flows over the system's reference density: that is the rho of the orifice law
    rho = system.rho_ref
    assert rho == pytest.approx(870.0, rel=0.01)  # oil: within 1 % of 870 kg/m^3 up to 10 MPa
    q = {}
    lift = {}
    for i, dp in enumerate(SWEEP):
        for tag, sign in (("pos", 1), ("neg", -1)):
            q[sign * dp] = result[f"edge.v_{tag}{i}.q"]
            lift[sign * dp] = result[f"valve.v_{tag}{i}.lift"]
    return q, lift, rho, request.param


def final(series):
    return float(series[-1])


def test_steady_state_reached(sweep):
    q, lift, rho, model = sweep
    for dp in q:
        assert final(lift[dp]) == pytest.approx(float(lift[dp][-2]), abs=1e-9)
        assert final(q[dp]) == pytest.approx(float(q[dp][-2]), rel=1e-6)


def test_hand_values_of_the_characteristic():
    # cracking at the set pressure: F_p = F0 at dp = p_crack
    assert spool_lift(1.0e6, +1) == 0.0 and spool_lift(1.0e6 + 1.0, +1) > 0.0
    # full lift of the forward spool: (50.27 N + 30 N)/(50.27 - 16.21) mm^2 = 2.357 MPa
    assert full_lift_pressure(+1) == pytest.approx(2.357e6, rel=1e-3)
    assert full_lift_pressure(-1) == pytest.approx(1.619e6, rel=1e-3)


@pytest.mark.parametrize("dp", [d for d in SWEEP] + [-d for d in SWEEP])
def test_steady_lift_and_flow_match_force_balance(sweep, dp):
    q, lift, rho, model = sweep
    sigma = 1 if dp > 0 else -1
    x = spool_lift(dp, sigma)
    if x > 0:  # the lift channel is signed: forward positive, reverse negative
        assert final(lift[dp]) == pytest.approx(sigma * x, rel=1e-4)
    else:
        assert abs(final(lift[dp])) < LIFT_EPS  # on the seat (within the contact smoothing)
    if CRACK[sigma] - SEAT_BAND[model] < abs(dp) < CRACK[sigma]:  # closed, leaking through the smoothing
        assert abs(valve_flow(dp, rho)) < abs(final(q[dp])) < 1.01 * abs(valve_flow(dp, rho))
        assert np.sign(final(q[dp])) == sigma
    else:
        assert final(q[dp]) == pytest.approx(valve_flow(dp, rho), rel=1e-4)


@pytest.mark.parametrize("dp", [0.2e6, 0.4e6, 0.6e6, 0.75e6, -0.2e6])
def test_below_cracking_only_the_bleed_flows(sweep, dp):
    q, lift, rho, model = sweep
    assert abs(dp) < CRACK[1 if dp > 0 else -1] - SEAT_BAND[model]  # clear of the seat-contact smoothing
    bleed = orifice_flow(dp, BLEED_CDA, rho, DP_T)
    assert final(q[dp]) == pytest.approx(bleed, rel=1e-9)
    # and that is the orifice law Cd*A*sqrt(2*dp/rho), less the regularisation's (1 + (dp_t/dp)^2)^(-1/4)
    # (-0.016 % at 0.2 MPa)
    assert final(q[dp]) == pytest.approx(np.sign(dp) * BLEED_CDA * math.sqrt(2 * abs(dp) / rho), rel=2e-4)


def effective_area(q, dp, rho):
    return final(q[dp]) / (math.sqrt(2 / rho) * reg_root(dp, DP_T))


def test_above_cracking_the_spool_opens_and_flow_grows_faster(sweep):
    q, _, rho, model = sweep
    opening = [1.1e6, 1.3e6, 1.6e6, 2.0e6]  # forward spool between cracking and full lift
    assert all(CRACK[1] < dp < full_lift_pressure(1) for dp in opening)
    areas = [effective_area(q, dp, rho) for dp in opening]
    assert all(a > BLEED_CDA * 1.5 for a in areas)
    assert np.all(np.diff(areas) > 0)  # the open area grows with the drop
    # the slope dQ/d(dp) exceeds the bleed-only slope there, by far
    for lo, hi in zip(opening[:-1], opening[1:]):
        slope = (final(q[hi]) - final(q[lo])) / (hi - lo)
        bleed_slope = (orifice_flow(hi, BLEED_CDA, rho, DP_T) - orifice_flow(lo, BLEED_CDA, rho, DP_T)) / (hi - lo)
        assert slope > 5 * bleed_slope
    # just below the cracking pressure the slope is the bleed's
    slope = (final(q[0.75e6]) - final(q[0.6e6])) / 0.15e6
    bleed_slope = (orifice_flow(0.75e6, BLEED_CDA, rho, DP_T) - orifice_flow(0.6e6, BLEED_CDA, rho, DP_T)) / 0.15e6
    assert slope == pytest.approx(bleed_slope, rel=1e-6)


def test_beyond_full_lift_the_area_is_constant(sweep):
    q, lift, rho, model = sweep
    full = BLEED_CDA + CD * WIDTH * X_MAX
    for dp in (3.0e6, 4.0e6, 6.0e6, -2.0e6, -3.0e6, -6.0e6):
        assert abs(dp) > full_lift_pressure(1 if dp > 0 else -1)
        # the spool sits on its stop, which yields by only F/k_c (a few micrometres)
        assert abs(final(lift[dp])) == pytest.approx(X_MAX, rel=0.01)
        assert effective_area(q, dp, rho) == pytest.approx(full, rel=0.01)
    # so the flow follows sqrt(dp) again: Q(6 MPa)/Q(3 MPa) = sqrt(2) within 1 %
    assert final(q[6.0e6]) / final(q[3.0e6]) == pytest.approx(math.sqrt(2), rel=0.01)


def test_different_cracking_pressures_make_it_asymmetric(sweep):
    q, _, rho, model = sweep
    # between the two cracking pressures the reverse spool is open and the forward one is closed
    for dp in (0.6e6, 0.75e6, 0.9e6):
        assert CRACK[-1] < dp < CRACK[1]
        forward = final(q[dp])
        reverse = -final(q[-dp])
        assert forward > 0 and reverse > 0
        assert reverse > 2 * forward
        assert forward == pytest.approx(orifice_flow(dp, BLEED_CDA, rho, DP_T), rel=0.01)
    # below both cracking pressures, and beyond both full lifts, it is symmetric again
    assert -final(q[-0.2e6]) == pytest.approx(final(q[0.2e6]), rel=1e-12)
    assert -final(q[-6.0e6]) == pytest.approx(final(q[6.0e6]), rel=0.01)


def test_a_quasi_static_spool_needs_no_mass_and_a_dynamic_one_does():
    """``spool_mass`` is required unless the spool is quasi-static, and the error says so at its
    YAML path; a model outside the two is refused with the choices named."""
    text = circuit_text("quasi_static").replace("      spool_mass: 5 g\n", "")
    hisnet.loads(text)  # no mass, no complaint
    with pytest.raises(SchemaError) as info:
        hisnet.loads(circuit_text("dynamic").replace("      spool_mass: 5 g\n", ""), file="valve.yaml")
    issue = next(i for i in info.value.issues if i.path == "edges.v_pos0.forward.spool_mass")
    assert "needed unless `model: quasi_static`" in issue.message and issue.file == "valve.yaml"
    with pytest.raises(SchemaError) as info:
        hisnet.loads(circuit_text("quasistatic"))
    issue = next(i for i in info.value.issues if i.path == "edges.v_pos0.forward.model")
    assert "quasi_static" in str(issue.expected) and "quasistatic" in issue.found
    assert issue.hint == "did you mean 'quasi_static'?"


@pytest.mark.parametrize("model", ["dynamic", "quasi_static"])
def test_a_spool_on_its_stop_is_reported_whatever_its_model(model):
    """The run's events name the spools that reached their stop (the drops beyond full lift) and no
    other, for a quasi-static spool (its lift from its drop) as for a dynamic one (its state)."""
    result = hisnet.simulate(
        hisnet.assemble(hisnet.loads(circuit_text(model))), Scenario("settle", end_time=0.02, output_interval=0.01)
    )
    assert result.success
    at_stop = {e["path"] for e in result.meta["events"] if e["kind"] == "spool"}
    expected = set()
    for i, dp in enumerate(SWEEP):
        for tag, sigma in (("pos", 1), ("neg", -1)):
            if dp > full_lift_pressure(sigma) * 1.01:
                expected.add(f"edges.v_{tag}{i}.{'forward' if sigma > 0 else 'reverse'}.max_lift")
    assert len(expected) >= 6 and at_stop == expected
