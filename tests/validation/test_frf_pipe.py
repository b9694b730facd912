"""A pipe's input impedance against the exact distributed-parameter laminar line.

A flow source (no volume of its own) feeds a line of length L whose far end a reservoir holds at a
fixed pressure. The exact input impedance of the line is ``Z_in = Z_c tanh(Gamma L)`` with, for
laminar flow with frequency-dependent (two-dimensional viscous) friction, the propagation operator
and characteristic impedance (D'Souza & Oldenburger, "Dynamic response of fluid lines", J. Basic
Eng. 86, 1964, 589-598; Stecki & Davis, "Fluid transmission lines - distributed parameter models",
Proc. IMechE 200(A4), 1986, 215-228)::

    Gamma = (s/c) * sqrt(-J0(k)/J2(k)),   Z_c = (rho*c/A) * sqrt(-J0(k)/J2(k)),   k = j*R*sqrt(s/nu)

which tends to the lossless line (``-J0/J2 -> 1``) at high frequency and to the diffusive line of
steady Poiseuille resistance ``8*nu/(s*R^2)`` at low frequency (both limits checked below). With
steady friction only, the series impedance per length is ``rho*s/A + 8*mu/(pi*R^4)``. The lumped
line converges with its segments to the first with unsteady friction and to the second with
steady friction; the table of the first quarter-wave peak is printed (``pytest -s``)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import jve  # J_v(z)*exp(-|Im z|): the ratio J0/J2 without overflow

import hisnet
from hisnet.analysis import frequency as fq

RHO, MU, BETA = 870.0, 0.05, 1500e6
D, WALL, E_WALL, L = 7.07e-3, 2.0e-3, 210e9, 1.5

LINE = """
name: impedance_line
fluid: {{density: 870 kg/m^3, viscosity: 0.05 Pa*s, bulk_modulus: 1500 MPa, bulk_modulus_slope: 0,
        reference_pressure: 2 MPa, air_fraction: 0}}
vehicle:
  body: {{mass: 700 kg, roll_inertia: 250 kg*m^2}}
  corners:
    left: {{y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}}
    right: {{y: -0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}}
nodes:
  tank: {{type: reservoir, pressure: 2 MPa}}
  inlet: {{type: flow_source, volume: 0 ml}}
edges:
  line: {{type: pipe, from: inlet, to: tank, length: 1.5 m, inner_diameter: 7.07 mm, wall_thickness: 2 mm,
         wall_modulus: 210 GPa, segments: {n}, friction: {friction}}}
initial: {{pressure: 2 MPa}}
"""

FREQS = np.linspace(100.0, 400.0, 1501)


def _wave_speed():
    beta_eff = 1.0 / (1.0 / BETA + D / (WALL * E_WALL))
    return np.sqrt(beta_eff / RHO)


def exact_impedance(f, unsteady=True):
    """Input impedance (Pa per m^3/s) of the line held at its far end."""
    s = 2j * np.pi * np.asarray(f)
    c, A, R, nu = _wave_speed(), np.pi * D**2 / 4, D / 2, MU / RHO
    if unsteady:
        k = 1j * R * np.sqrt(s / nu)
        factor = np.sqrt(-jve(0, k) / jve(2, k))
        gamma, zc = s / c * factor, RHO * c / A * factor
    else:
        z_series = RHO * s / A + 8 * MU / (np.pi * R**4)
        y_shunt = s * A / (RHO * c**2)
        gamma, zc = np.sqrt(z_series * y_shunt), np.sqrt(z_series / y_shunt)
    return zc * np.tanh(gamma * L)


def _peak(f, z):
    pk = fq.find_peaks(f, z)
    first = min(pk, key=lambda p: p.frequency_hz)
    return first.frequency_hz, first.magnitude


def lumped_impedance(n, friction):
    system = hisnet.assemble(hisnet.loads(LINE.format(n=n, friction=friction), "line.yaml"))
    lin = fq.linearise(system)
    H = fq.linear_response(lin, [fq.inputs(system)["source.inlet.q"]], FREQS)
    return H[:, lin.outputs.index("node.inlet.p"), 0]


def test_exact_line_has_its_limits():
    """-J0/J2 -> 1 at high frequency (the lossless line) and -> 8 nu/(s R^2) at low frequency."""
    nu, R = MU / RHO, D / 2
    for f, ref in ((1e6, 1.0), (1e-4, 8 * nu / (2j * np.pi * 1e-4 * R**2))):
        k = 1j * R * np.sqrt(2j * np.pi * f / nu)
        assert -jve(0, k) / jve(2, k) == pytest.approx(ref, rel=2e-2)


@pytest.fixture(scope="module")
def table():
    rows = {}
    for friction in ("unsteady", "steady"):
        for n in (4, 8, 16):
            rows[(friction, n)] = _peak(FREQS, lumped_impedance(n, friction))
    rows[("exact", "Bessel")] = _peak(FREQS, exact_impedance(FREQS, True))
    rows[("exact", "steady")] = _peak(FREQS, exact_impedance(FREQS, False))
    print("\nfirst peak of |Z_in| (L = 1.5 m, d = 7.07 mm, 0.05 Pa*s oil):")
    for key, (fp, zp) in rows.items():
        print(f"  {key[0]:>9} {str(key[1]):>7}: {fp:8.2f} Hz  {zp / 1e9:8.3f} GPa*s/m^3")
    return rows


def test_unsteady_friction_converges_to_the_bessel_line(table):
    f_ex, z_ex = table[("exact", "Bessel")]
    err_f = [abs(table[("unsteady", n)][0] / f_ex - 1) for n in (4, 8, 16)]
    err_z = [abs(table[("unsteady", n)][1] / z_ex - 1) for n in (4, 8, 16)]
    assert err_f[0] > err_f[1] > err_f[2]  # converges with the segments
    assert err_f[2] < 0.005
    assert err_z[2] < 0.05  # the friction's exponential fit holds the peak to a few per cent


def test_steady_friction_converges_elsewhere(table):
    f_st, z_st = table[("exact", "steady")]
    f_ex, z_ex = table[("exact", "Bessel")]
    err_f = [abs(table[("steady", n)][0] / f_st - 1) for n in (4, 8, 16)]
    assert err_f[0] > err_f[1] > err_f[2] and err_f[2] < 0.005
    assert table[("steady", 16)][1] == pytest.approx(z_st, rel=0.02)
    # steady friction leaves the line far less damped than the exact laminar line
    assert z_st > 1.3 * z_ex
    assert table[("steady", 16)][1] > 1.3 * table[("unsteady", 16)][1]
