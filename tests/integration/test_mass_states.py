"""Fluid mass through cavitation, open and closed (issue 13).

The node states are fluid masses (hisnet.assembly.system), so each circuit's mass, counting what left
through its reservoirs and flow sources, is a linear invariant of the equations that BDF keeps to
round-off whatever the step; each node's mass state must also equal ``V(p)/v(p)`` at its recovered
pressure. Before, with pressure states, a cavitating open line lost 129-212 % of its fluid and the
half car without air 24 %, both reported as success.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import hisnet
from hisnet.physics.fluid import CAVITY_BAND
from hisnet.run.solve import SolverOptions, integrate_scenario

HALFCAR = Path(__file__).resolve().parents[2] / "circuits" / "halfcar.yaml"
RHO, BETA, D, L, P_RES, V0 = 870.0, 1.4e9, 7.07e-3, 5.0, 1.0e6, 1.0
AREA = math.pi * D**2 / 4
C = math.sqrt(BETA / RHO)  # the wall is near-rigid (1e9 GPa)
PERIOD = 4 * L / C

LINE = f"""
name: cavitating_line
fluid: {{density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1400 MPa, bulk_modulus_slope: 0,
         reference_pressure: 1 MPa, air_fraction: 0}}
vehicle:
  body: {{mass: 700 kg, roll_inertia: 250 kg*m^2}}
  corners:
    left: {{y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}}
    right: {{y: -0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}}
nodes:
  tank: {{type: reservoir, pressure: 1 MPa}}
  end: {{type: flow_source, volume: 0 ml}}
edges:
  line: {{type: pipe, from: tank, to: end, length: 5 m, inner_diameter: 7.07 mm, wall_thickness: 1 mm,
          wall_modulus: 1e9 GPa, segments: 10, friction: steady}}
initial: {{pressure: 1 MPa}}
scenarios:
  stop:
    end_time: {1.5 * PERIOD * 1e3:.6f} ms
    output_interval: 0.02 ms
    flows:
      end: {{flow: {-V0 * AREA * 6e4:.8f} l/min, stop: 0 s}}
"""


@pytest.fixture(scope="module")
def line_run():
    """The line in steady flow at 1 m/s into the flow source, which stops at once: the closure's
    Joukowsky rise rho*c*v0 = 1.1 MPa, and the reflected fall then pulls the closed end below the
    vapour pressure (the reservoir holds only 1 MPa)."""
    system = hisnet.assemble(hisnet.loads(LINE))
    n = 10
    q0 = V0 * AREA
    r_seg = 8 * math.pi * 0.05 / AREA**2 * (L / n)  # laminar drop per segment
    y = system.initial_state()
    p = system.pressures(y)
    for k in range(n):
        y[system.index(f"edge.line[{k}].q")] = q0
        p[system.node_names.index("end" if k == n - 1 else f"line[{k + 1}]")] = P_RES - r_seg * q0 * (k + 1)
    y0 = system.state_at(y, p)
    t, Y, stats = integrate_scenario(system, system.circuit.scenario("stop"), SolverOptions(), y0=y0)
    return system, t, Y, stats


def test_the_cavitating_open_line_keeps_its_mass_in_every_node(line_run):
    system, t, Y, stats = line_run
    assert stats.success, stats.message
    P = system.pressures(Y)
    assert P.min() < system.fluid.vapour_pressure + CAVITY_BAND  # a cavity opened
    balance = system.mass_balance(Y)
    assert balance["circuit"].max() < 1e-10  # nodes plus what crossed the reservoir and the source
    assert balance["node"].max() < 1e-10  # each node's mass against its pressure's
    # the boundary states hold the flows' integrals: the source drew q0 until it stopped at t = 0
    src = system.index("boundary.end.m")
    assert np.abs(Y[:, src]).max() == 0.0
    assert stats.invariants["mass_error"] < 1e-10
    M, c = system.mass_map()  # the run's guard: the same totals as one product
    held = np.array([system.fluid_mass(y) + system.boundary_mass(y) for y in Y[::50]])
    np.testing.assert_allclose(Y[::50] @ M.T + c, held, rtol=1e-14)
    assert np.abs(Y[:, system.index("boundary.tank.line[0].m")]).max() > 0.0  # the reservoir's term is tested


def test_the_cavity_collapse_gives_the_physical_spike(line_run):
    """The collapse of the vapour cavity at the closed end sends a pressure pulse of the order of
    the Joukowsky rise: the discrete vapour cavity model and experiments give peaks of up to about
    twice rho*c*v0 above the reservoir (Bergant, Simpson & Tijsseling, J. Fluids Struct. 22, 2006,
    sections 4-5), and a numerical spike would lie far beyond."""
    system, t, Y, _ = line_run
    P = system.pressures(Y)
    pe = P[:, system.node_names.index("end")]
    cavity = np.nonzero(pe < system.fluid.vapour_pressure + CAVITY_BAND)[0]
    after = pe[cavity[-1] :]
    joukowsky = RHO * C * V0
    assert after.max() - P_RES > 0.5 * joukowsky
    assert P.max() - P_RES < 2.2 * joukowsky


def test_the_half_car_without_air_keeps_each_circuits_mass_through_cavitation():
    """The shipped half car with air_fraction 0 and the default solver on its roll pulse: it lost
    24 % of a circuit's fluid with pressure states."""
    system = hisnet.assemble(hisnet.load(HALFCAR, overrides={"fluid.air_fraction": 0}))
    sc = dataclasses.replace(system.circuit.scenario("roll_50kNm"), end_time=0.15)
    t, Y, stats = integrate_scenario(system, sc, SolverOptions(rtol=0.1, atol_scale=0.1))
    assert system.pressures(Y).min() < system.fluid.vapour_pressure + CAVITY_BAND  # cavitation
    balance = system.mass_balance(Y)
    assert balance["circuit"].max() < 1e-10 and balance["node"].max() < 1e-10
    assert stats.invariants["mass_error"] < 1e-10
