# The paper's half-car (roll-plane, 4 DOF) HIS: its Figs. 1-3, Tables 1 and 2.
#
# Two fluid circuits, each joining one side's top chamber with the other side's bottom chamber
# and one accumulator. A damper valve sits at each of the four chamber ports and at each
# accumulator. Circuit 1: left_top - v_left_top - j_left_top = pipe = j_acc1 (v_acc1 - acc1)
# = pipe = j_right_bottom - v_right_bottom - right_bottom. Circuit 2 is its mirror and holds acc2,
# next to right_top (the paper: "accumulator-2 ... linked to the top-right cylinder").
#
# Values from the paper's tables are marked [T1]/[T2]; every other value is our choice (the paper
# withholds cylinder, pipeline and valve data) and carries its reason. Pressures are absolute.
name: halfcar
description: Half-car roll-plane HIS of the paper (Tables 1-2), withheld values chosen as noted.

fluid:
  density: 870 kg/m^3            # [T2]
  viscosity: 0.05 Pa*s           # [T2]
  # The paper's 1400 MPa [T2] is read as the effective bulk modulus of aerated oil at 2.0 MPa: a
  # liquid of 1590 MPa (beta0 + beta1*p) with 0.2 % free air gives 1400 MPa there. The air also
  # keeps a fast-expanding chamber from reaching absurd negative pressures.
  bulk_modulus: 1578 MPa         # beta0 of the liquid
  bulk_modulus_slope: 6          # beta1: typical of mineral oils (dbeta/dp = 5-8); the paper gives none
  air_fraction: 0.002            # free air by volume at atmospheric pressure (0.1-1 % is typical)
  air_polytropic_index: 1.4      # small bubbles compressed quickly: adiabatic

vehicle:
  body:
    mass: 700 kg                 # [T1]
    roll_inertia: 250 kg*m^2     # [T1] (printed as kg/m^2)
    # Lateral-load geometry (handling scenarios; the paper gives none): a mid-size car's centre of
    # gravity, a double-wishbone roll centre near the ground, the wheel station at the wheel centre.
    cg_height: 0.55 m
  corners:
    left:
      y: 0.75 m                  # [T1] b_j
      unsprung_mass: 50 kg       # [T1]
      tyre_stiffness: 200 kN/m   # [T1]
      tyre_damping: 3000 N*s/m   # [T1]
      spring_stiffness: 20 kN/m  # [T1]
      strut_damping: 100 N*s/m   # [T1] (printed as c_kj)
      roll_centre_height: 0.1 m  # the axle's roll centre (see body.cg_height)
      unsprung_cg_height: 0.3 m  # the wheel centre of a 0.6 m tyre
    right:
      y: -0.75 m                 # [T1]
      unsprung_mass: 50 kg
      tyre_stiffness: 200 kN/m
      tyre_damping: 3000 N*s/m
      spring_stiffness: 20 kN/m
      strut_damping: 100 N*s/m
      roll_centre_height: 0.1 m
      unsprung_cg_height: 0.3 m

cylinders:
  left:
    corner: left
    bore: 28 mm                  # [cal] first roll peak, its time and the wheel's peak with the T2 accumulator
    rod_diameter: 14 mm          # [cal] half the bore: also a common HIS ram proportion
    stroke: 200 mm               # +-100 mm of wheel travel about static
    dead_volume_top: 10 ml       # end-of-stroke clearance and porting
    dead_volume_bottom: 10 ml
  right:
    corner: right
    bore: 28 mm
    rod_diameter: 14 mm
    stroke: 200 mm
    dead_volume_top: 10 ml
    dead_volume_bottom: 10 ml

nodes:
  left_top: {type: chamber, cylinder: left, side: top}
  left_bottom: {type: chamber, cylinder: left, side: bottom}
  right_top: {type: chamber, cylinder: right, side: top}
  right_bottom: {type: chamber, cylinder: right, side: bottom}
  j_left_top: {type: junction, volume: 2 ml}       # valve-body port volume
  j_left_bottom: {type: junction, volume: 2 ml}
  j_right_top: {type: junction, volume: 2 ml}
  j_right_bottom: {type: junction, volume: 2 ml}
  j_acc1: {type: junction, volume: 5 ml}           # tee fitting at the accumulator
  j_acc2: {type: junction, volume: 5 ml}
  acc1:
    type: accumulator
    precharge_pressure: 0.5 MPa  # [T2]
    precharge_volume: 200 ml     # [T2]
    gamma: 1.45                  # [T2] nitrogen
    oil_volume: 2 ml             # oil left in the port of an empty accumulator
  acc2:
    type: accumulator
    precharge_pressure: 0.5 MPa
    precharge_volume: 200 ml
    gamma: 1.45
    oil_volume: 2 ml

# Shared settings, referenced below with YAML anchors (`templates` is ignored by the loader).
# Damper valves: "forward" opens for flow from `from` to `to`. At the chambers forward is flow out
# of the chamber (its compression), reverse flow into it; at the accumulators forward is flow in.
# Values marked [cal] were calibrated to the paper's first peaks by tools/calibrate_paper.py (see
# docs/paper_comparison.md): light valves, so the first rise stays nearly elastic as the paper's does.
templates:
  spool: &spool
    cracking_pressure: 0.5 MPa     # Fig. 4's knee: closed below, transition above
    spool_diameter: 8 mm           # with 0.5 MPa gives a 25 N preload
    port_diameter: 8 mm
    max_lift: 1.5 mm               # 38 mm^2 of port when fully open: passes 2 l/s at 1 MPa
    spring_stiffness: 20 kN/m
    spool_mass: 5 g
    damping: 20 N*s/m              # spool damping ratio 1.0 or more: lighter, the chamber spools chatter on their seats
  chamber_valve: &chamber_valve
    bleed_diameter: 1.0 mm         # bleed-only damping at low strut speed (about 20 mm/s at 1 MPa)
    forward:                       # out of the chamber (its compression)
      <<: *spool
      cracking_pressure: 0.4 MPa   # [cal]
      spring_stiffness: 9 kN/m     # [cal] soft: the valve opens wide early
      max_lift: 3 mm               # [cal] 75 mm^2 of port
    reverse:                       # into the chamber (refill)
      <<: *spool
      cracking_pressure: 0.5 MPa   # slightly stiffer than compression: asymmetric damping
      spring_stiffness: 9 kN/m     # [cal] as the compression spool
  accumulator_valve: &accumulator_valve
    bleed_diameter: 1.5 mm         # lets slow volume changes (temperature, bounce) reach the gas
    forward:                       # into the accumulator
      <<: *spool
      cracking_pressure: 0.3 MPa   # [cal]
    reverse:                       # out of the accumulator: refills the circuit readily
      <<: *spool
      cracking_pressure: 0.3 MPa
  line: &line
    inner_diameter: 7.07 mm        # [T2]
    wall_thickness: 2.0 mm         # [T2]
    wall_modulus: 210 GPa          # [T2] steel
    segments: 4                    # four lumped elements per line resolve its first water-hammer modes
    friction: unsteady             # frequency-dependent laminar friction: damps line modes as real lines do

edges:
  # circuit 1: left_top + right_bottom + acc1
  v_left_top: {type: damper_valve, from: left_top, to: j_left_top, <<: *chamber_valve}
  line_1a: {type: pipe, from: j_left_top, to: j_acc1, length: 0.5 m, <<: *line}      # ram to accumulator tee
  v_acc1: {type: damper_valve, from: j_acc1, to: acc1, <<: *accumulator_valve}
  line_1b: {type: pipe, from: j_acc1, to: j_right_bottom, length: 1.5 m, <<: *line}  # across the car
  v_right_bottom: {type: damper_valve, from: right_bottom, to: j_right_bottom, <<: *chamber_valve}
  # circuit 2: right_top + left_bottom + acc2
  v_right_top: {type: damper_valve, from: right_top, to: j_right_top, <<: *chamber_valve}
  line_2a: {type: pipe, from: j_right_top, to: j_acc2, length: 0.5 m, <<: *line}
  v_acc2: {type: damper_valve, from: j_acc2, to: acc2, <<: *accumulator_valve}
  line_2b: {type: pipe, from: j_acc2, to: j_left_bottom, length: 1.5 m, <<: *line}
  v_left_bottom: {type: damper_valve, from: left_bottom, to: j_left_bottom, <<: *chamber_valve}

initial:
  pressure: 2.0 MPa                # [T2] the paper's mean operating pressure

solver:
  method: CVODE                    # BDF held to order 2: A-stable, not held back by the lightly damped line modes (hisnet/run/solve.py)
  rtol: 1.0e-4
  atol_scale: 1.0e-4

scenarios:
  roll_50kNm:                      # the paper's Figs. 6-7; positive roll pushes the right side down
    end_time: 3 s
    output_interval: 1 ms
    loads:
      - {kind: roll_moment, value: 50 kN*m, start: 0.1 s, duration: 0.01 s}
  bounce_50kN:                     # the full car's 100 kN bounce pulse on half its mass, upward as there (Fig. 14)
    end_time: 3 s
    output_interval: 1 ms
    loads:
      - {kind: bounce_force, value: 50 kN, start: 0.1 s, duration: 0.01 s}
  # Handling: prescribed lateral-acceleration traces a_y(t) (positive: a left-hand turn, the body rolls
  # to the right). hisnet has no tyre side-force model, so a standard manoeuvre enters as the lateral
  # acceleration it produces on a typical car; `hisnet handling` reports their figures.
  handling_steady_05g:             # steady cornering at 0.5 g (ISO 4138 steady-state circular test level)
    end_time: 4 s
    output_interval: 5 ms
    lateral_acceleration: {shape: step, value: 0.5 g_n, start: 0.5 s, rise_time: 1 s}
  handling_ramp_08g:               # ISO 4138's slowly increasing speed (quasi-steady), here to 0.8 g over 8 s
    end_time: 9 s
    output_interval: 10 ms
    lateral_acceleration: {shape: ramp, value: 0.8 g_n, start: 0.5 s, duration: 8 s}
  handling_step:                   # ISO 7401 step steer: 4 m/s^2 steady state (its standard level), 0.2 s rise
    end_time: 3 s
    output_interval: 5 ms
    lateral_acceleration: {shape: step, value: 4 m/s^2, start: 0.5 s, rise_time: 0.2 s}
  handling_fishhook:               # NHTSA fishhook 1a (68 FR 59250, 2003): steer at 720 deg/s to A, 250 ms dwell,
    end_time: 4 s                  # reverse to -A at 720 deg/s and hold; a_y taken as +0.7 g, then -0.7 g (raised
    output_interval: 5 ms          # cosines of 0.35 s and 0.7 s: the reversal spans twice the amplitude)
    lateral_acceleration:
      - {shape: ramp, value: 0.7 g_n, start: 0.5 s, duration: 0.35 s}
      - {shape: ramp, value: -1.4 g_n, start: 1.1 s, duration: 0.7 s}
  handling_sine_dwell:             # FMVSS No. 126 sine with dwell (49 CFR 571.126): a 0.7 Hz sine whose
    end_time: 4 s                  # second peak is held 500 ms, then its last quarter; a_y taken as the steer
    output_interval: 5 ms          # shape scaled to 0.8 g (the first half cycle to the left)
    lateral_acceleration:
      - {shape: sine, amplitude: 0.8 g_n, frequency: 0.7 Hz, start: 0.5 s, duration: 1.0714286 s}
      - {shape: pulse, value: -0.8 g_n, start: 1.5714286 s, duration: 0.5 s}
      - {shape: sine, amplitude: 0.8 g_n, frequency: 0.7 Hz, phase: 270 deg, start: 2.0714286 s, duration: 0.3571429 s}
