"""Hydraulic fluid: density, bulk modulus, enthalpy, and the compliance of pipe walls.

Pressures are absolute (Pa). The liquid's isentropic bulk modulus is linear in pressure (the
paper's eq. 7)::

    beta_l(p) = beta0 + beta1 * p

Integrating d(rho)/rho = dp/beta_l gives the liquid density in closed form,
``rho_l(p) = rho0 * (beta_l(p)/beta_l(p_ref))**(1/beta1)`` (``rho0*exp((p-p_ref)/beta0)`` when
beta1 = 0), so the density used for fluid mass is exactly consistent with beta(p).

Entrained air (optional) is a volume fraction ``alpha`` of free gas at atmospheric pressure that
follows a polytropic law ``p*v**n = const``. Per unit mass of liquid the mixture's specific volume
is ``v(p) = v_l(p) + G*(p_atm/p)**(1/n)`` with ``G = alpha/(1-alpha) * v_l(p_atm)``; the gas mass
is neglected. The effective bulk modulus of the mixture is ``beta(p) = -v/(dv/dp)``.

The specific enthalpy of this barotropic fluid, ``h(p) = integral of v dp``, also has a closed
form. Pipe momentum uses ``rho_ref*(h1 - h2)`` in place of ``p1 - p2``, with ``rho_ref`` the density
at the static system pressure: they differ by the relative ``rho_ref/rho(p) - 1 = O((p - p_s)/beta)``
(1e-3 at 1.4 MPa from static), and the enthalpy form makes the energy balance of the assembled
model exact.

Cavitation. A liquid pulled below its vapour pressure ``p_v`` does not go into tension: a cavity
of vapour (and of the air the oil releases at such pressures) opens and takes up the volume the
liquid can no longer fill. The discrete vapour cavity model of water-hammer practice (reviewed by
Bergant, Simpson & Tijsseling, "Water hammer with column separation: a historical review", J.
Fluids Struct. 22, 2006, 135-171) holds the pressure of a computing section at ``p_v`` while a
cavity exists there, the cavity volume following from continuity, and lets it collapse when that
volume returns to zero; Wylie's discrete gas cavity model (J. Fluids Eng. 106, 1984, 307-311)
replaces the fixed pressure by a small free-gas volume that grows as the pressure falls. hisnet
keeps a pressure state and writes the cavity as a barotropic volume, a regularised form of the
same constraint::

    v_cav(p) = ramp(p_v - p, w) / (rho0 * P_c),        w = CAVITY_BAND, P_c = CAVITY_STIFFNESS

per unit liquid mass, with ``ramp`` the C1 smooth ``max(x, 0)`` of :mod:`hisnet.physics.smooth` (exact
outside ``[-w, w]``). Above ``p_v + w`` the fluid is untouched; below ``p_v - w`` the cavity
compliance ``1/(rho0*P_c)`` is some 10^6 times the liquid's, so a node whose volume grows by a
fraction ``phi`` of its liquid volume beyond what its oil can fill sits at ``p_v - phi*P_c``: with
``P_c = 500 Pa``, a chamber pulled open to twice its oil volume stays 0.5 kPa below ``p_v``, and no
pressure falls below ``p_v - max(w, phi*P_c)``. The cavity's volume, its enthalpy
``integral of v_cav dp`` and so its energy are exact functions of pressure, so mass and energy
balances stay closed, and the collapse of a cavity (the pressure rising back through the band) is
as smooth as its growth: the Jacobian stays finite. The model is in equilibrium: it neither delays
the cavity's growth nor the re-absorption of released air.

Pipe walls: a thin-walled elastic pipe of inner diameter D, wall thickness e and Young's modulus E
expands by ``dV/V = (D/(e*E)) dp`` (Korteweg 1878; Wylie & Streeter, *Fluid Transients in Systems*,
1993, eq. 2.17 with c1 = 1, a pipe free to expand axially). In series with the fluid this gives
the effective bulk modulus ``1/beta_eff = 1/beta(p) + D/(e*E)`` and the wave speed
``c = sqrt(beta_eff/rho)``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from hisnet.input.params import Param, nonnegative, positive
from hisnet.physics.laws import anywhere, law
from hisnet.physics.smooth import ramp_integral

P_ATM = 101_325.0  # Pa
P_GAS_FLOOR = 1.0e3  # Pa: below this the gas volume continues linearly (see gas_properties)
#: w, Pa: width of the smooth onset of a cavity about the vapour pressure
CAVITY_BAND = 500.0
#: P_c, Pa: how far below the vapour pressure a node goes per liquid volume of cavity it holds
CAVITY_STIFFNESS = 500.0

PARAMS = (
    positive("density", "density", "liquid density at the reference pressure", example="870 kg/m^3"),
    positive("viscosity", "viscosity", "dynamic viscosity (laminar pipe friction)", example="0.05 Pa*s"),
    positive("bulk_modulus", "pressure", "beta0: liquid bulk modulus at zero pressure", example="1400 MPa"),
    nonnegative(
        "bulk_modulus_slope",
        "dimensionless",
        "beta1 = d(beta)/dp; 0 gives a constant bulk modulus",
        default=0.0,
    ),
    positive(
        "reference_pressure",
        "pressure",
        "absolute pressure at which `density` is given",
        default=P_ATM,
    ),
    Param(
        "air_fraction",
        "dimensionless",
        "volume fraction of entrained free air at atmospheric pressure",
        default=0.0,
        low=0.0,
        high=0.5,
    ),
    Param(
        "air_polytropic_index",
        "dimensionless",
        "polytropic index of entrained air (1 isothermal, 1.4 adiabatic)",
        default=1.4,
        low=1.0,
        high=1.67,
    ),
    # 2 kPa: a mineral oil's own vapour pressure is far lower, but a few kPa absolute is where its
    # dissolved air and light fractions come out fast enough to open a cavity within a transient
    nonnegative(
        "vapour_pressure",
        "pressure",
        "absolute pressure at which cavities open (vapour and released air): the cavitation floor",
        default=2.0e3,
        example="2 kPa",
    ),
)


# The fluid's constants as one float vector, the ``c`` of :func:`fluid_properties`: the model
# switches (as 0.0, 1.0, 2.0) and every coefficient the law reads, computed once per fluid.
(
    FC_LIQUID,  # 0: bulk_modulus_slope 0; 1: slope 1 (logarithmic enthalpy); 2: any other slope
    FC_AIR,  # 1: entrained air
    FC_AIR_ISO,  # 1: isothermal air (polytropic index 1)
    FC_BETA0,
    FC_B1,
    FC_P_REF,
    FC_NEG_INV_B1,
    FC_BR_RHO,
    FC_BETA0_RHO,
    FC_B1_M1,
    FC_GAS_COEFF,
    FC_GAS_H_REF,
    FC_GAS_COEFF_PATM,
    FC_AIR_N_NM1,
    FC_P_VAPOUR,
    FC_CAV_ONSET,
    FC_CAV_K,
    FC_CAV_H_REF,
    FC_INV_RHO0,
    FC_B1_BR,  # beta1/b_r: the liquid's u = b/b_r - 1 per Pa from the reference pressure
    FC_H_COEFF,  # b_r/(rho0*(beta1 - 1)): the liquid's enthalpy per (b/b_r)**(1 - 1/beta1) - 1
    FC_INV_N,
    FC_LOG_PATM_N,  # log(p_atm)/n
    FC_N,
) = range(24)


@law
def liquid_properties(p, c):
    """The liquid's specific volume, dv/dp and enthalpy at pressure ``p`` (the module docstring's
    closed forms), the three from one logarithm and one exponential. Each is written without a
    difference of near-equal terms: with a near-rigid oil (1e15 Pa) ``b*v - b_r/rho`` cancels to
    1e-4 J/kg, and the pipes' momentum (rho times the enthalpy difference) would carry a noise of
    0.2 Pa. With ``u = b/b_r - 1`` and ``e = (b/b_r)**(-1/beta1) - 1`` (log1p and expm1, exact near
    the reference pressure), ``rho0*v = 1 + e`` and the enthalpy's ``(b/b_r)**(1 - 1/beta1) - 1`` is
    ``u + e + u*e``, whose terms' sizes add up to at most ``(beta1 + 1)/|beta1 - 1|`` times its own
    (5 for a slope ``|beta1 - 1| >= 1/2``); a slope nearer 1 takes the enthalpy's own expm1."""
    liquid = c[FC_LIQUID]
    if liquid == 0.0:  # constant bulk modulus
        e = np.expm1(-(p - c[FC_P_REF]) / c[FC_BETA0])
        v = (1.0 + e) * c[FC_INV_RHO0]
        return v, -v / c[FC_BETA0], -c[FC_BETA0_RHO] * e
    b = c[FC_BETA0] + c[FC_B1] * p
    u = (p - c[FC_P_REF]) * c[FC_B1_BR]
    x = np.log1p(u)  # log(b/b_r)
    if liquid == 1.0:  # slope 1: a logarithmic enthalpy
        v = c[FC_INV_RHO0] / (1.0 + u)
        return v, -v / b, c[FC_BR_RHO] * x
    e = np.expm1(c[FC_NEG_INV_B1] * x)
    v = (1.0 + e) * c[FC_INV_RHO0]
    if abs(c[FC_B1_M1]) >= 0.5:
        h = c[FC_H_COEFF] * (u + e + u * e)
    else:
        h = c[FC_H_COEFF] * np.expm1((1.0 + c[FC_NEG_INV_B1]) * x)
    return v, -v / b, h


@law
def gas_properties(p, c):
    """The entrained gas's volume, dv/dp and enthalpy per unit liquid mass: the polytropic law
    above ``P_GAS_FLOOR``, continued below it by its tangent (C1), so that a pressure demanded
    below the floor meets the large, finite compliance of released gas instead of a singularity."""
    pg = np.maximum(p, P_GAS_FLOOR)
    gas = c[FC_GAS_COEFF] * np.exp(c[FC_LOG_PATM_N] - np.log(pg) * c[FC_INV_N])  # (p_atm/pg)**(1/n)
    dgas = -gas * c[FC_INV_N] / pg
    d = np.minimum(p - P_GAS_FLOOR, 0.0)  # below the floor only
    if c[FC_AIR_ISO] == 1.0:
        h = c[FC_GAS_COEFF_PATM] * np.log(pg / c[FC_P_REF]) + gas * d + 0.5 * dgas * d * d
    else:
        h = c[FC_AIR_N_NM1] * (pg * gas - c[FC_GAS_H_REF]) + gas * d + 0.5 * dgas * d * d
    return gas + dgas * d, dgas, h


@law
def cavity_properties(p, c):
    """The cavity's specific volume, dv/dp and enthalpy (the module docstring): exactly 0, 0 and
    its reference enthalpy above ``vapour_pressure + CAVITY_BAND``."""
    w = CAVITY_BAND
    k = c[FC_CAV_K]
    u = c[FC_P_VAPOUR] - p
    uc = np.minimum(np.maximum(u, -w), w) + w
    v = k * (uc * uc / (4.0 * w) + np.maximum(u - w, 0.0))
    dv = -k * uc / (2.0 * w)
    h = c[FC_CAV_H_REF] - k * (uc**3 / (12.0 * w) + 0.5 * (np.maximum(u, w) ** 2 - w * w))
    return v, dv, h


@law
def fluid_properties(p, c):
    """Specific volume v (m^3/kg), dv/dp and enthalpy h (J/kg) of the fluid of constants ``c``
    (:attr:`Fluid.constants`) at pressures ``p``: liquid, entrained gas and cavity."""
    v, dv, h = liquid_properties(p, c)
    if c[FC_AIR] == 1.0:
        vg, dvg, hg = gas_properties(p, c)
        v = v + vg
        dv = dv + dvg
        h = h + hg
    if anywhere(p < c[FC_CAV_ONSET]):  # the cavity is exactly nothing above its onset
        vc, dvc, hc = cavity_properties(p, c)
        v = v + vc
        dv = dv + dvc
        h = h + hc
    else:
        h = h + c[FC_CAV_H_REF]
    return v, dv, h


@law
def fluid_enthalpy(p, c):
    """The fluid's enthalpy h (J/kg) at pressures ``p``: the third of :func:`fluid_properties`."""
    return fluid_properties(p, c)[2]


@dataclass(frozen=True)
class Fluid:
    """Closed-form barotropic properties of the hydraulic fluid (all SI, absolute pressure): every
    one is :func:`fluid_properties` of :attr:`constants`."""

    density: float
    viscosity: float
    bulk_modulus: float
    bulk_modulus_slope: float = 0.0
    reference_pressure: float = P_ATM
    air_fraction: float = 0.0
    air_polytropic_index: float = 1.4
    vapour_pressure: float = 2.0e3

    @functools.cached_property
    def constants(self) -> np.ndarray:
        """The float vector :func:`fluid_properties` reads (its ``FC_*`` entries)."""
        c = np.zeros(FC_N)
        b1 = self.bulk_modulus_slope
        pr = self.reference_pressure
        br = self.bulk_modulus + b1 * pr
        c[FC_BETA0], c[FC_B1], c[FC_P_REF] = self.bulk_modulus, b1, pr
        c[FC_BETA0_RHO] = self.bulk_modulus / self.density
        c[FC_BR_RHO], c[FC_INV_RHO0] = br / self.density, 1.0 / self.density
        if b1 != 0.0:
            c[FC_LIQUID] = 1.0 if abs(b1 - 1.0) < 1e-9 else 2.0
            c[FC_NEG_INV_B1], c[FC_B1_M1], c[FC_B1_BR] = -1.0 / b1, b1 - 1.0, b1 / br
            if c[FC_LIQUID] == 2.0:
                c[FC_H_COEFF] = br / (self.density * (b1 - 1.0))
        c[FC_P_VAPOUR] = self.vapour_pressure
        c[FC_CAV_ONSET] = self.vapour_pressure + CAVITY_BAND
        c[FC_CAV_K] = 1.0 / (self.density * CAVITY_STIFFNESS)
        # the cavity's enthalpy is 0 at the reference pressure
        c[FC_CAV_H_REF] = float(c[FC_CAV_K] * ramp_integral(self.vapour_pressure - pr, CAVITY_BAND))
        a = self.air_fraction
        if a > 0:
            n = self.air_polytropic_index
            v_atm = float(liquid_properties(P_ATM, c)[0])
            c[FC_AIR], c[FC_AIR_ISO] = 1.0, 1.0 if n == 1.0 else 0.0
            c[FC_INV_N], c[FC_LOG_PATM_N] = 1.0 / n, np.log(P_ATM) / n
            c[FC_GAS_COEFF] = a / (1.0 - a) * v_atm
            c[FC_GAS_COEFF_PATM] = c[FC_GAS_COEFF] * P_ATM
            if n != 1.0:
                c[FC_AIR_N_NM1] = n / (n - 1.0)
                c[FC_GAS_H_REF] = pr * c[FC_GAS_COEFF] * (P_ATM / pr) ** (1.0 / n)  # p_r*v_gas(p_r)
        c.setflags(write=False)
        return c

    def properties(self, p):
        """Specific volume v, dv/dp and enthalpy h at pressures ``p``, in one pass (the hot path)."""
        return fluid_properties(p, self.constants)

    def cavity_properties(self, p):
        """The cavity's specific volume, its pressure derivative and its enthalpy (see the module
        docstring), m^3/kg, m^3/(kg Pa), J/kg."""
        return cavity_properties(p, self.constants)

    def cavity_volume_fraction(self, p):
        """Cavity volume per unit liquid volume (at the reference density) at pressure ``p``."""
        return self.cavity_properties(p)[0] * self.density

    def specific_volume(self, p):
        """v(p) = 1/rho(p), m^3/kg."""
        return self.properties(p)[0]

    def dv_dp(self, p):
        """dv/dp, m^3/(kg Pa); negative."""
        return self.properties(p)[1]

    def rho(self, p):
        """Density rho(p), kg/m^3."""
        return 1.0 / self.specific_volume(p)

    def beta(self, p):
        """Effective isentropic bulk modulus of liquid and entrained air, -v/(dv/dp), Pa."""
        return -self.specific_volume(p) / self.dv_dp(p)

    def enthalpy(self, p):
        """Specific enthalpy h(p) = integral of v dp from the reference pressure, J/kg."""
        return self.properties(p)[2]

    def internal_energy(self, p):
        """Specific compression energy e(p) = h(p) - p*v(p) (up to a constant), J/kg.

        de/dp = p/(rho*beta): the work done compressing a unit mass of fluid.
        """
        return self.enthalpy(p) - p * self.specific_volume(p)

    def kinematic_viscosity(self) -> float:
        return self.viscosity / self.density


#: the named value of a pipe's ``wall_modulus`` for a wall that does not stretch
RIGID = "rigid"


def wall_compliance(inner_diameter: float, wall_thickness: float | None, wall_modulus: float | str) -> float:
    """Thin-walled pipe compliance (1/V)(dV/dp) = D/(e*E), 1/Pa (Korteweg; Wylie & Streeter);
    0 for a rigid wall (``wall_modulus`` :data:`RIGID`, ``wall_thickness`` then not needed).

    >>> wall_compliance(7.07e-3, 2e-3, 210e9), wall_compliance(7.07e-3, None, RIGID)
    (1.6833333333333333e-11, 0.0)
    """
    if wall_modulus == RIGID:
        return 0.0
    return inner_diameter / (wall_thickness * wall_modulus)


def effective_bulk_modulus(
    fluid: Fluid, p: float, inner_diameter: float, wall_thickness: float | None, wall_modulus: float | str
) -> float:
    """Bulk modulus of fluid in series with the pipe wall: 1/beta_eff = 1/beta(p) + D/(e*E), Pa
    (``beta(p)`` itself for a rigid wall)."""
    return 1.0 / (1.0 / float(fluid.beta(p)) + wall_compliance(inner_diameter, wall_thickness, wall_modulus))


def wave_speed(
    fluid: Fluid, p: float, inner_diameter: float, wall_thickness: float | None, wall_modulus: float | str
) -> float:
    """Pressure-wave speed in the pipe, c = sqrt(beta_eff/rho), m/s (the fluid's own sqrt(beta/rho)
    in a rigid pipe)."""
    beta_e = effective_bulk_modulus(fluid, p, inner_diameter, wall_thickness, wall_modulus)
    return float(np.sqrt(beta_e / fluid.rho(p)))
