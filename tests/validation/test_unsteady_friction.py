"""Unsteady pipe friction against the exact laminar theory it approximates.

The exact friction impedance of oscillating laminar flow in a round pipe (Womersley 1955;
the Laplace transform of Zielke's 1968 weighting-function model) is, with the dimensionless
frequency s = s*R^2/nu and k = i*sqrt(s), relative to the steady resistance::

    z(s) = (s/8) / (1 - 2*J1(k)/(k*J0(k)))   (inertia + friction),   z_f = z - s/8

hisnet's lumped segments realise z_f(s) = 1 + (s/2)*sum(m_i/(s + n_i)). The tests check the fit
over the band, then the decay and frequency of water-hammer modes of a whole line: the lumped
model's eigenvalues against the roots of the exact distributed line with reservoir and closed
ends, cosh(Gamma*L) = 0 with Gamma^2 = Z(s)*Y(s), Z = (8*pi*mu/A^2)*z(s*R^2/nu), Y = s*A/(rho*c^2).
"""

import numpy as np
import pytest
from scipy import optimize, special

import hisnet
from hisnet.analysis import jacobian
from hisnet.physics.components.pipes import UNSTEADY_M, UNSTEADY_N
from hisnet.physics.fluid import effective_bulk_modulus

LINE = """
fluid: {density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1400 MPa, reference_pressure: 2 MPa}
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
nodes:
  tank: {type: reservoir, pressure: 2 MPa}
  end: {type: junction, volume: 0 ml}
edges:
  line: {type: pipe, from: tank, to: end, length: 1.5 m, inner_diameter: 7.07 mm, wall_thickness: 2 mm,
         wall_modulus: 210 GPa, segments: 48, friction: unsteady}
initial: {pressure: 2 MPa}
"""


def exact_z(s_hat):
    k = 1j * np.sqrt(s_hat)
    ratio = special.jve(1, k) / special.jve(0, k)
    return (s_hat / 8.0) / (1.0 - 2.0 * ratio / k)


@pytest.mark.parametrize("w", np.geomspace(1.0, 1e4, 33))
def test_fitted_weighting_function_matches_the_exact_friction_impedance(w):
    s = 1j * w
    exact = exact_z(s) - s / 8.0
    model = 1.0 + (s / 2.0) * np.sum(UNSTEADY_M / (s + UNSTEADY_N))
    assert abs(model / exact - 1.0) < 0.03


def test_weights_are_positive_so_the_friction_is_passive():
    assert np.all(UNSTEADY_M > 0) and np.all(UNSTEADY_N > 0)


def lumped_modes(friction: str):
    circuit = hisnet.loads(LINE, overrides={"edges.line.friction": friction})
    system = hisnet.assemble(circuit)
    J = jacobian(system, states=np.arange(system.pp.start, system.n_states))
    ev = np.linalg.eigvals(J)
    ev = ev[ev.imag > 1.0]
    return ev[np.argsort(ev.imag)], circuit


def exact_modes(circuit, count: int):
    fl = circuit.fluid
    e = circuit.edges["line"].values
    rho, mu = float(fl.rho(2e6)), fl.viscosity
    R = e["inner_diameter"] / 2
    area = np.pi * R**2
    c2 = effective_bulk_modulus(fl, 2e6, e["inner_diameter"], e["wall_thickness"], e["wall_modulus"]) / rho
    nu = mu / rho
    L = e["length"]
    out = []
    for n in range(1, count + 1):
        target = -(((2 * n - 1) * np.pi / (2 * L)) ** 2)

        def residual(v, target=target):
            s = v[0] + 1j * v[1]
            Z = 8 * np.pi * mu / area**2 * exact_z(s * R**2 / nu)
            Y = s * area / (rho * c2)
            r = Z * Y / target - 1.0
            return [r.real, r.imag]

        guess = [-50.0, (2 * n - 1) * np.pi * np.sqrt(c2) / (2 * L)]
        sol = optimize.fsolve(residual, guess, xtol=1e-12)
        out.append(sol[0] + 1j * sol[1])
    return np.array(out)


def test_water_hammer_decay_matches_the_exact_distributed_line():
    lumped, circuit = lumped_modes("unsteady")
    exact = exact_modes(circuit, 3)
    for k in range(3):
        # frequency: the lumped line's own dispersion (48 segments) is below 0.1 % for these modes
        assert lumped[k].imag == pytest.approx(exact[k].imag, rel=2e-3)
        # decay rate: the fit's 3 % on the impedance, and the discretisation
        assert lumped[k].real == pytest.approx(exact[k].real, rel=0.04), (lumped[k], exact[k])


def test_steady_friction_underestimates_the_decay_many_times():
    steady, circuit = lumped_modes("steady")
    exact = exact_modes(circuit, 3)
    for k in range(3):
        assert -steady[k].real < 0.5 * -exact[k].real
