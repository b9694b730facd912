# Water hammer in a single line: the classic reservoir-pipe-valve case (Wylie & Streeter,
# *Fluid Transients in Systems*, 1993, ch. 1-3).
#
# A constant-pressure reservoir feeds a straight steel pipe; at its far end the flow_source node
# `end` draws a steady flow q0 (negative flow = drawn out of the circuit) that stops at once at
# t_c, as a valve closing instantly. The closure raises the pressure at the valve by Joukowsky's
# rho*c*dv, with dv = q0/A, and the line then rings as a quarter-wave resonator of period 4L/c:
# +rho*c*dv for 2L/c, -rho*c*dv for 2L/c, relative to the reservoir pressure.
#
# Choices, and why:
# * water-like liquid of constant bulk modulus and no air (bulk_modulus_slope 0, air_fraction 0),
#   so that c = sqrt(beta_eff/rho), 1/beta_eff = 1/beta + D/(e*E), holds exactly and does not
#   depend on the pressure swing;
# * reference_pressure equal to the reservoir pressure, so rho(p) = density at the mean pressure
#   about which the line rings (otherwise c would be off by O((p - p_ref)/beta) = 0.05 %);
# * low viscosity (1 mPa*s): laminar friction decays every mode at 16*nu/D^2 = 0.25 1/s (0.7 % per
#   period; the test accounts for it), lowers the steady pressure at the valve by 0.35 % of the
#   surge, and shifts the period by less than 1e-6;
# * q0 = 1.5 l/min through D = 8 mm gives v0 = 0.497 m/s and a Joukowsky surge of about 0.7 MPa,
#   well below the 2 MPa reservoir pressure (the pressure never falls near zero);
# * L = 10 m and c = 1422 m/s give 4L/c = 28.1 ms; the valve closes at t_c = 1 ms, and four periods
#   follow (the period is measured from the spectrum of the closed-end pressure).
# * `start: steady`: the run starts in the steady flow of the inputs at t = 0+ (every segment
#   carrying q0, the pressure falling by Poiseuille's drop), which the format computes; the test
#   checks it against that closed form.
# The test sets `segments` per case (an override of edges.line.segments).
name: water_hammer
description: Reservoir - pipe - instantly closing valve (flow source); Joukowsky surge and 4L/c period.

fluid:
  density: 1000 kg/m^3
  viscosity: 1.0 mPa*s
  bulk_modulus: 2.2 GPa
  bulk_modulus_slope: 0
  reference_pressure: 2.0 MPa
  air_fraction: 0

vehicle:                           # required by the format; no cylinder couples it to the line
  body:
    mass: 700 kg
    roll_inertia: 250 kg*m^2
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
    right: {y: -0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}

nodes:
  tank: {type: reservoir, pressure: 2.0 MPa}
  end: {type: flow_source, volume: 0 ml}       # the pipe lends it half a segment's volume

edges:
  line:
    type: pipe
    from: tank
    to: end
    length: 10 m
    inner_diameter: 8 mm
    wall_thickness: 1 mm
    wall_modulus: 200 GPa
    segments: 32
    friction: steady      # the Joukowsky check accounts for steady Poiseuille decay only

initial:
  pressure: 2.0 MPa

solver:
  method: BDF
  rtol: 1.0e-6
  atol_scale: 1.0e-6

scenarios:
  closure:
    end_time: 115 ms               # t_c plus four periods 4L/c (28.1 ms each)
    output_interval: 0.01 ms
    start: steady                  # the line draws q0 in steady flow from t = 0
    flows:
      end: {flow: -1.5 l/min, stop: 1 ms}
