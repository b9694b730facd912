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

per unit liquid mass, with ``ramp`` the C1 smooth ``max(x, 0)`` of :mod:`hisnet.smooth` (exact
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

from .params import Param, nonnegative, positive
from .smooth import ramp_integral

P_ATM = 101_325.0  # Pa
_P_GAS_FLOOR = 1.0e3  # Pa: below this the gas volume continues linearly (see Fluid._v_gas)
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


@dataclass(frozen=True)
class Fluid:
    """Closed-form barotropic properties of the hydraulic fluid (all SI, absolute pressure)."""

    density: float
    viscosity: float
    bulk_modulus: float
    bulk_modulus_slope: float = 0.0
    reference_pressure: float = P_ATM
    air_fraction: float = 0.0
    air_polytropic_index: float = 1.4
    vapour_pressure: float = 2.0e3

    # -- liquid ------------------------------------------------------------------------------
    def _b(self, p):
        return self.bulk_modulus + self.bulk_modulus_slope * p

    def _v_liquid(self, p):
        b1 = self.bulk_modulus_slope
        if b1 == 0.0:
            return np.exp(-(p - self.reference_pressure) / self.bulk_modulus) / self.density
        return (self._b(p) / self._b(self.reference_pressure)) ** (-1.0 / b1) / self.density

    def _h_liquid(self, p):
        b1 = self.bulk_modulus_slope
        pr = self.reference_pressure
        # each written without a difference of near-equal terms: with a near-rigid oil (1e15 Pa)
        # ``b*v - b_r/rho`` cancels to 1e-4 J/kg, and the pipes' momentum (rho times the
        # enthalpy difference) would carry a noise of 0.2 Pa
        if b1 == 0.0:
            return self.bulk_modulus / self.density * -np.expm1(-(p - pr) / self.bulk_modulus)
        br = self._b(pr)
        x = np.log1p(b1 * (p - pr) / br)  # log(b/b_r)
        if abs(b1 - 1.0) < 1e-9:
            return br / self.density * x
        return br / self.density / (b1 - 1.0) * np.expm1((1.0 - 1.0 / b1) * x)

    # -- entrained gas -----------------------------------------------------------------------
    @functools.cached_property
    def _gas_coeff(self) -> float:
        a = self.air_fraction
        return a / (1.0 - a) * float(self._v_liquid(P_ATM)) if a > 0 else 0.0

    def _v_gas_law(self, p):
        return self._gas_coeff * (P_ATM / p) ** (1.0 / self.air_polytropic_index)

    def _v_gas(self, p):
        """Gas volume per unit liquid mass: the polytropic law above ``_P_GAS_FLOOR``, continued
        below it by its tangent (C1), so that a pressure demanded below the floor meets the
        large, finite compliance of released gas instead of a singularity."""
        pf = _P_GAS_FLOOR
        vf = self._v_gas_law(pf)
        slope = -vf / (self.air_polytropic_index * pf)
        pg = np.maximum(p, pf)
        return np.where(p >= pf, self._v_gas_law(pg), vf + slope * (p - pf))

    def _dv_gas(self, p):
        pf = _P_GAS_FLOOR
        pg = np.maximum(p, pf)
        return -self._v_gas_law(pg) / (self.air_polytropic_index * pg)

    def _h_gas_law(self, p):
        n = self.air_polytropic_index
        pr = self.reference_pressure
        if n == 1.0:
            return self._gas_coeff * P_ATM * np.log(p / pr)
        return n / (n - 1.0) * (p * self._v_gas_law(p) - pr * self._v_gas_law(pr))

    def _h_gas(self, p):
        pf = _P_GAS_FLOOR
        vf = self._v_gas_law(pf)
        slope = -vf / (self.air_polytropic_index * pf)
        pg = np.maximum(p, pf)
        d = p - pf
        return np.where(p >= pf, self._h_gas_law(pg), self._h_gas_law(pf) + vf * d + 0.5 * slope * d * d)

    # -- cavities ----------------------------------------------------------------------------
    @functools.cached_property
    def _cavity_coeff(self) -> float:
        return 1.0 / (self.density * CAVITY_STIFFNESS)

    @functools.cached_property
    def _cavity_onset(self) -> float:
        return self.vapour_pressure + CAVITY_BAND

    @functools.cached_property
    def _cavity_h_ref(self) -> float:
        return float(self._cavity_coeff * ramp_integral(self.vapour_pressure - self.reference_pressure, CAVITY_BAND))

    def cavity_properties(self, p):
        """The cavity's specific volume, its pressure derivative and its enthalpy (see the module
        docstring), m^3/kg, m^3/(kg Pa), J/kg."""
        w = CAVITY_BAND
        k = self._cavity_coeff
        u = self.vapour_pressure - p
        uc = np.minimum(np.maximum(u, -w), w) + w  # np.clip, without its dispatch cost
        v = k * (uc * uc / (4.0 * w) + np.maximum(u - w, 0.0))
        dv = -k * uc / (2.0 * w)
        h = self._cavity_h_ref - k * (uc**3 / (12.0 * w) + 0.5 * (np.maximum(u, w) ** 2 - w * w))
        return v, dv, h

    def cavity_volume_fraction(self, p):
        """Cavity volume per unit liquid volume (at the reference density) at pressure ``p``."""
        return self.cavity_properties(p)[0] * self.density

    # -- public ------------------------------------------------------------------------------
    def specific_volume(self, p):
        """v(p) = 1/rho(p), m^3/kg."""
        v = self._v_liquid(p)
        if self.air_fraction > 0:
            v = v + self._v_gas(p)
        return v + self.cavity_properties(p)[0]

    def dv_dp(self, p):
        """dv/dp, m^3/(kg Pa); negative."""
        d = -self._v_liquid(p) / self._b(p)
        if self.air_fraction > 0:
            d = d + self._dv_gas(p)
        return d + self.cavity_properties(p)[1]

    def properties(self, p):
        """Specific volume v, dv/dp and enthalpy h at pressures ``p``, in one pass (the hot path)."""
        b1 = self.bulk_modulus_slope
        pr = self.reference_pressure
        if b1 == 0.0 or abs(b1 - 1.0) < 1e-9:
            v, dv, h = self._v_liquid(p), None, self._h_liquid(p)
            dv = -v / self._b(p)
        else:
            b = self.bulk_modulus + b1 * p
            br = self.bulk_modulus + b1 * pr
            v = np.exp(np.log(b / br) * (-1.0 / b1)) / self.density
            dv = -v / b
            h = br / self.density / (b1 - 1.0) * np.expm1((1.0 - 1.0 / b1) * np.log1p(b1 * (p - pr) / br))
        if self.air_fraction > 0:
            vg, dvg, hg = self._gas_properties(p)
            v = v + vg
            dv = dv + dvg
            h = h + hg
        near = p.size and p.min() < self._cavity_onset if isinstance(p, np.ndarray) else p < self._cavity_onset
        if near:
            vc, dvc, hc = self.cavity_properties(p)
            return v + vc, dv + dvc, h + hc
        return v, dv, h + self._cavity_h_ref

    def _gas_properties(self, p):
        """The entrained gas's v, dv/dp and h in one pass (same law and tangent continuation as
        ``_v_gas``, ``_dv_gas``, ``_h_gas``)."""
        n = self.air_polytropic_index
        pg = np.maximum(p, _P_GAS_FLOOR)
        law = self._gas_coeff * np.exp(np.log(P_ATM / pg) / n)
        dlaw = -law / (n * pg)
        d = np.minimum(p - _P_GAS_FLOOR, 0.0)  # below the floor only
        if n == 1.0:
            h_law = self._gas_coeff * P_ATM * np.log(pg / self.reference_pressure)
        else:
            h_law = n / (n - 1.0) * (pg * law - self._gas_h_ref)
        return law + dlaw * d, dlaw, h_law + law * d + 0.5 * dlaw * d * d

    @functools.cached_property
    def _gas_h_ref(self) -> float:
        pr = self.reference_pressure
        return float(pr * self._v_gas_law(pr))

    def rho(self, p):
        """Density rho(p), kg/m^3."""
        return 1.0 / self.specific_volume(p)

    def beta(self, p):
        """Effective isentropic bulk modulus of liquid and entrained air, -v/(dv/dp), Pa."""
        return -self.specific_volume(p) / self.dv_dp(p)

    def enthalpy(self, p):
        """Specific enthalpy h(p) = integral of v dp from the reference pressure, J/kg."""
        h = self._h_liquid(p)
        if self.air_fraction > 0:
            h = h + self._h_gas(p)
        return h + self.cavity_properties(p)[2]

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
