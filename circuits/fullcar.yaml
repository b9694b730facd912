# The paper's full car (7 DOF: body bounce, roll and pitch, four wheel stations) with a two-circuit
# HIS. The paper withholds this circuit "because of commercial sensitivity"; this is the standard
# roll-stiff, warp-free layout it describes: roll pushes fluid into the accumulators, while pitch
# and warp (articulation) only move fluid between front and rear ("there is no flow to the
# accumulators" in pitch).
#
# Circuit A joins front_left_top, front_right_bottom, rear_left_top, rear_right_bottom and acc1;
# circuit B is its mirror (front_right_top, front_left_bottom, rear_right_top, rear_left_bottom,
# acc2). Each circuit is the half car's circuit at the front axle, with its accumulator near the
# front wheel whose top chamber it serves, a copy of it without the accumulator at the rear axle,
# and a pipeline along the car joining the two tees:
#
#   front_left_top - v - j_front_left_top = line_a_front = j_acc1 (v_acc1 - acc1)
#       = line_a_cross = j_front_right_bottom - v - front_right_bottom
#   j_acc1 = line_a_long = j_rear_a
#   rear_left_top - v - j_rear_left_top = line_a_rear = j_rear_a
#       = line_a_rear_cross = j_rear_right_bottom - v - rear_right_bottom
#
# Net chamber volume change of circuit A for strut compressions s (positive in bump), with the
# piston area A_p, the annulus A_a = A_p - A_rod:
#   -A_p*s_FL + A_a*s_FR - A_p*s_RL + A_a*s_RR
#   roll (s = -u, +u, -u, +u):  +2*(A_p + A_a)*u   large: the circuit's accumulator takes it
#   bounce (s = u, u, u, u):    -2*A_rod*u         small: rod volume only
#   pitch (s = u, u, -u, -u):   0                  fluid only moves between front and rear
#   warp (s = u, -u, -u, u):    0                  fluid only moves between front and rear
# (pitch and warp with the centre of gravity midway between the axles, as here).
#
# Values marked [T1]/[T2] are the paper's Tables 1 and 2; [half car] marks a value reused from
# circuits/halfcar.yaml (with the reason given there, including the calibrated ones); [cal] marks a
# value calibrated here to the paper's full-car figures (tools/calibrate_paper.py, docs/paper_comparison.md);
# every other value carries its reason.
# Pressures are absolute. Corners are named front_left, front_right, rear_left, rear_right; their
# positions are measured from the body's centre of gravity, x forward, y left (ISO 8855).
name: fullcar
description: Full-car 7-DOF HIS, two circuits (roll-stiff, warp-free), the paper's half-car values at each axle.

fluid:                           # [half car]: the paper's oil [T2] with 0.2 % free air
  density: 870 kg/m^3
  viscosity: 0.05 Pa*s
  bulk_modulus: 1578 MPa
  bulk_modulus_slope: 6
  air_fraction: 0.002
  air_polytropic_index: 1.4

templates:
  corner: &corner                # [T1] wheel station, spring and strut, at every corner
    unsprung_mass: 50 kg
    tyre_stiffness: 200 kN/m
    tyre_damping: 3000 N*s/m
    spring_stiffness: 20 kN/m
    strut_damping: 100 N*s/m
    unsprung_cg_height: 0.3 m    # the wheel centre of a 0.6 m tyre
  cylinder: &cylinder            # [half car] the same ram at every corner
    bore: 28 mm
    rod_diameter: 14 mm
    stroke: 200 mm
    dead_volume_top: 10 ml
    dead_volume_bottom: 10 ml
  accumulator: &accumulator      # [T2] [half car] but for its volume
    type: accumulator
    precharge_pressure: 0.5 MPa
    precharge_volume: 300 ml     # [cal] each serves two struts: 1.5 times T2's 200 ml brings the roll peak and
    gamma: 1.45                  # its time within 6 % of the paper's (200 ml: 13 % too little roll, 400 ml:
    oil_volume: 2 ml             # 38 % too little top-right pressure)
  # Damper valves [half car]: "forward" opens for flow from `from` to `to`; at the chambers that is
  # flow out of the chamber (its compression), at the accumulators flow into the accumulator.
  spool: &spool
    cracking_pressure: 0.5 MPa
    spool_diameter: 8 mm
    port_diameter: 8 mm
    max_lift: 1.5 mm
    spring_stiffness: 20 kN/m
    spool_mass: 5 g
    damping: 20 N*s/m
  chamber_valve: &chamber_valve
    bleed_diameter: 1.0 mm
    forward:
      <<: *spool
      cracking_pressure: 0.4 MPa
      spring_stiffness: 9 kN/m
      max_lift: 3 mm
    reverse:
      <<: *spool
      cracking_pressure: 0.5 MPa
      spring_stiffness: 9 kN/m
  accumulator_valve: &accumulator_valve
    bleed_diameter: 1.5 mm
    forward:
      <<: *spool
      cracking_pressure: 0.3 MPa
    reverse:
      <<: *spool
      cracking_pressure: 0.3 MPa
  line: &line                    # [T2] pipe section [half car] segments
    inner_diameter: 7.07 mm
    wall_thickness: 2.0 mm
    wall_modulus: 210 GPa
    segments: 4
    friction: unsteady

vehicle:
  body:
    mass: 1400 kg                # twice the half car's 700 kg [T1]: the paper's 100 kN x 0.01 s
                                 # bounce impulse gives its "about 700 mm/s" (1000 N*s / 1400 kg)
    roll_inertia: 500 kg*m^2     # twice the half car's [T1]: two half cars side by side in roll
    pitch_inertia: 2000 kg*m^2   # radius of gyration 1.2 m: dynamic index k^2/(a*b) = 0.85, within
                                 # the 0.8-1.0 of passenger cars; the paper gives none
    cg_height: 0.55 m            # lateral-load geometry (handling scenarios; the paper gives none): a mid-size
                                 # car's; roll centres 80 mm front, 120 mm rear (the roll axis rises to the rear,
                                 # 100 mm at the centre of gravity), wheel stations at the wheel centre
  # Wheelbase 2.6 m (a mid-size car with the paper's 1.5 m track; the paper gives none), with the
  # centre of gravity midway (x = +-1.3 m): the body's bounce, pitch and roll are then decoupled by
  # the springs, so any front-rear asymmetry comes from the HIS alone (the accumulators near the
  # front, which the paper discusses). Lateral positions: [T1] b_j = 0.75 m.
  corners:
    front_left: {x: 1.3 m, y: 0.75 m, roll_centre_height: 80 mm, <<: *corner}
    front_right: {x: 1.3 m, y: -0.75 m, roll_centre_height: 80 mm, <<: *corner}
    rear_left: {x: -1.3 m, y: 0.75 m, roll_centre_height: 120 mm, <<: *corner}
    rear_right: {x: -1.3 m, y: -0.75 m, roll_centre_height: 120 mm, <<: *corner}

cylinders:
  front_left: {corner: front_left, <<: *cylinder}
  front_right: {corner: front_right, <<: *cylinder}
  rear_left: {corner: rear_left, <<: *cylinder}
  rear_right: {corner: rear_right, <<: *cylinder}

nodes:
  front_left_top: {type: chamber, cylinder: front_left, side: top}
  front_left_bottom: {type: chamber, cylinder: front_left, side: bottom}
  front_right_top: {type: chamber, cylinder: front_right, side: top}
  front_right_bottom: {type: chamber, cylinder: front_right, side: bottom}
  rear_left_top: {type: chamber, cylinder: rear_left, side: top}
  rear_left_bottom: {type: chamber, cylinder: rear_left, side: bottom}
  rear_right_top: {type: chamber, cylinder: rear_right, side: top}
  rear_right_bottom: {type: chamber, cylinder: rear_right, side: bottom}
  j_front_left_top: {type: junction, volume: 2 ml}       # valve-body port volume [half car]
  j_front_left_bottom: {type: junction, volume: 2 ml}
  j_front_right_top: {type: junction, volume: 2 ml}
  j_front_right_bottom: {type: junction, volume: 2 ml}
  j_rear_left_top: {type: junction, volume: 2 ml}
  j_rear_left_bottom: {type: junction, volume: 2 ml}
  j_rear_right_top: {type: junction, volume: 2 ml}
  j_rear_right_bottom: {type: junction, volume: 2 ml}
  j_acc1: {type: junction, volume: 5 ml}                 # tee at the accumulator [half car]
  j_acc2: {type: junction, volume: 5 ml}
  j_rear_a: {type: junction, volume: 5 ml}               # the rear axle's tee: the same fitting
  j_rear_b: {type: junction, volume: 5 ml}
  acc1: {<<: *accumulator}       # circuit A, near the front-left wheel, with front_left_top
  acc2: {<<: *accumulator}       # circuit B, near the front-right wheel, with front_right_top

edges:
  # circuit A: front_left_top + front_right_bottom + rear_left_top + rear_right_bottom + acc1
  v_front_left_top: {type: damper_valve, from: front_left_top, to: j_front_left_top, <<: *chamber_valve}
  line_a_front: {type: pipe, from: j_front_left_top, to: j_acc1, length: 0.5 m, <<: *line}  # ram to tee [half car]
  v_acc1: {type: damper_valve, from: j_acc1, to: acc1, <<: *accumulator_valve}
  line_a_cross: {type: pipe, from: j_acc1, to: j_front_right_bottom, length: 1.5 m, <<: *line}  # across [half car]
  v_front_right_bottom: {type: damper_valve, from: front_right_bottom, to: j_front_right_bottom, <<: *chamber_valve}
  # along the left side, front tee to rear tee: the 2.6 m wheelbase plus 0.4 m of routing
  line_a_long: {type: pipe, from: j_acc1, to: j_rear_a, length: 3.0 m, <<: *line}
  v_rear_left_top: {type: damper_valve, from: rear_left_top, to: j_rear_left_top, <<: *chamber_valve}
  line_a_rear: {type: pipe, from: j_rear_left_top, to: j_rear_a, length: 0.5 m, <<: *line}  # the front's lengths
  line_a_rear_cross: {type: pipe, from: j_rear_a, to: j_rear_right_bottom, length: 1.5 m, <<: *line}
  v_rear_right_bottom: {type: damper_valve, from: rear_right_bottom, to: j_rear_right_bottom, <<: *chamber_valve}
  # circuit B, the mirror: front_right_top + front_left_bottom + rear_right_top + rear_left_bottom + acc2
  v_front_right_top: {type: damper_valve, from: front_right_top, to: j_front_right_top, <<: *chamber_valve}
  line_b_front: {type: pipe, from: j_front_right_top, to: j_acc2, length: 0.5 m, <<: *line}
  v_acc2: {type: damper_valve, from: j_acc2, to: acc2, <<: *accumulator_valve}
  line_b_cross: {type: pipe, from: j_acc2, to: j_front_left_bottom, length: 1.5 m, <<: *line}
  v_front_left_bottom: {type: damper_valve, from: front_left_bottom, to: j_front_left_bottom, <<: *chamber_valve}
  line_b_long: {type: pipe, from: j_acc2, to: j_rear_b, length: 3.0 m, <<: *line}  # along the right side
  v_rear_right_top: {type: damper_valve, from: rear_right_top, to: j_rear_right_top, <<: *chamber_valve}
  line_b_rear: {type: pipe, from: j_rear_right_top, to: j_rear_b, length: 0.5 m, <<: *line}
  line_b_rear_cross: {type: pipe, from: j_rear_b, to: j_rear_left_bottom, length: 1.5 m, <<: *line}
  v_rear_left_bottom: {type: damper_valve, from: rear_left_bottom, to: j_rear_left_bottom, <<: *chamber_valve}

initial:
  pressure: 2.0 MPa              # [T2] the paper's mean operating pressure

solver:                          # [half car]
  method: CVODE
  rtol: 1.0e-4
  atol_scale: 1.0e-4

# The paper's impulses (each 0.01 s from t = 0.1 s, at the centre of gravity) and a warp input.
scenarios:
  roll_100kNm:                   # the paper's Figs. 8-9; pushes the right side down, as in the half car
    end_time: 3 s
    output_interval: 1 ms
    loads:
      - {kind: roll_moment, value: 100 kN*m, start: 0.1 s, duration: 0.01 s}
  bounce_100kN:                  # the paper's Figs. 12-13. Upward: its bottom chambers overshoot first (Fig. 13),
    end_time: 3 s                # which only an extending strut gives (the paper states no sign)
    output_interval: 1 ms
    loads:
      - {kind: bounce_force, value: 100 kN, start: 0.1 s, duration: 0.01 s}
  pitch_100kNm:                  # the paper's Figs. 15-16; pushes the nose down
    end_time: 3 s
    output_interval: 1 ms
    loads:
      - {kind: pitch_moment, value: 100 kN*m, start: 0.1 s, duration: 0.01 s}
  warp:                          # articulation: diagonally opposite tyre contacts raised, the others
    end_time: 3 s                # lowered, by 3 cm each along a 0.3 s raised-cosine ramp (0.16 m/s at
    output_interval: 1 ms        # most: a slow twist, like driving onto a crossed-axle ramp)
    road:
      front_left: {kind: ramp, height: 3 cm, start: 0.1 s, duration: 0.3 s}
      rear_right: {kind: ramp, height: 3 cm, start: 0.1 s, duration: 0.3 s}
      front_right: {kind: ramp, height: -3 cm, start: 0.1 s, duration: 0.3 s}
      rear_left: {kind: ramp, height: -3 cm, start: 0.1 s, duration: 0.3 s}
  # Ride on random roads to ISO 8608 (hisnet/input/roads.py): 60 s at 20 m/s (1.2 km) on a 1.5 km road, so
  # no stretch repeats; the two wheel paths have the exponential coherence over the car's 1.5 m track.
  # 2 ms output: ISO 2631-1's weightings reach 80 Hz, below the 250 Hz Nyquist frequency. The driver's
  # seat is 0.4 m ahead of the centre of gravity and 0.35 m to its left (a left-hand-drive car).
  # The same car on springs alone (its circuits removed), as issue 18 compares it:
  #   hisnet run circuits/fullcar.yaml -s road_class_c_20ms --set cylinders=null --set nodes=null --set edges=null
  # and `hisnet ride RUN_DIR` for the comfort and road-holding figures of a run saved with --out.
  # A lighter model for long records (README, "Ride on rough roads"): `model: quasi_static` in the template
  # `spool` and `model: resistive_inertive` in the template `line`.
  road_class_b_20ms:
    end_time: 60 s
    output_interval: 2 ms
    track:
      speed: 20 m/s
      profile: {type: iso8608, road_class: B, length: 1.5 km, seed: 1}
    body_points:
      driver_seat: {x: 0.4 m, y: 0.35 m}
  road_class_c_20ms:             # the benchmark of issue 18: the same road, four times the PSD (twice the heights)
    end_time: 60 s
    output_interval: 2 ms
    track:
      speed: 20 m/s
      profile: {type: iso8608, road_class: C, length: 1.5 km, seed: 1}
    body_points:
      driver_seat: {x: 0.4 m, y: 0.35 m}
  hump_profile_8ms:              # a profile read from a CSV file (circuits/roads/hump_example.csv: a synthetic
    end_time: 12 s               # example in the measured format, its header says how it was made) at 8 m/s
    output_interval: 2 ms        # (29 km/h): the front wheels reach the 75 mm hump at 6.9 s, the rear ones 0.33 s later
    track:
      speed: 8 m/s
      start_distance: 1.5 m      # the rear wheels start on the profile (x = -1.3 m)
      profile: {type: csv, file: roads/hump_example.csv}
    body_points:
      driver_seat: {x: 0.4 m, y: 0.35 m}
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
