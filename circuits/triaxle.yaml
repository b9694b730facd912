# A three-axle vehicle (six corners: body bounce, roll and pitch, six wheel stations; 9 DOF) with a
# two-circuit HIS: the full car's roll-stiff, warp-free layout (circuits/fullcar.yaml) extended by a
# third axle. The paper has no such vehicle; this circuit exists to exercise hisnet at a larger size
# (tools/bench.py --scaling) and to show that the format takes any number of corners. Think of a
# light six-wheeler (a 6x6 utility vehicle or a small three-axle truck) built from three of the
# paper's half-car axles under one body: every axle carries the half car's wheel station,
# cylinders, valves and lines, so its roll behaves as the half car's.
#
# Circuit A joins the left top and right bottom chambers of every axle and acc1; circuit B is its
# mirror (right tops, left bottoms, acc2). Each axle is the half car's circuit, with its ram line
# to an axle tee and its cross line from the tee to the far bottom chamber; the accumulators sit at
# the middle axle's tees, and lines along the body join the front and rear tees to the middle:
#
#   front_left_top - v - j_front_left_top = line_a_front = j_front_a
#       = line_a_front_cross = j_front_right_bottom - v - front_right_bottom
#   middle_left_top - v - j_middle_left_top = line_a_middle = j_acc1 (v_acc1 - acc1)
#       = line_a_middle_cross = j_middle_right_bottom - v - middle_right_bottom
#   rear_left_top - v - j_rear_left_top = line_a_rear = j_rear_a
#       = line_a_rear_cross = j_rear_right_bottom - v - rear_right_bottom
#   j_front_a = line_a_fore = j_acc1 = line_a_aft = j_rear_a
#
# Net chamber volume change of circuit A for strut compressions s (positive in bump), piston area
# A_p, annulus A_a: sum over the axles of (-A_p*s_left + A_a*s_right). Roll (s = -u on the left, +u
# on the right) grows it by 3*(A_p + A_a)*u, drawn from acc1 (and circuit B pushes as much into
# acc2); bounce changes it by the rod volume only; pitch (s = u, 0, -u front to rear, the centre
# of gravity at the middle axle) and the warps move fluid only between the axles.
#
# Values marked [T1]/[T2] are the paper's Tables 1 and 2; [half car] marks a value reused from
# circuits/halfcar.yaml (with the reason given there), [full car] one from circuits/fullcar.yaml;
# every other value carries its reason. Pressures are absolute. Positions are measured from the
# body's centre of gravity, x forward, y left (ISO 8855).
name: triaxle
description: Three-axle (six-corner, 9-DOF) HIS, two roll-stiff circuits, the paper's half-car values at each axle.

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
  cylinder: &cylinder            # [half car] the same ram at every corner
    bore: 30 mm
    rod_diameter: 15 mm
    stroke: 200 mm
    dead_volume_top: 10 ml
    dead_volume_bottom: 10 ml
  accumulator: &accumulator      # [T2] [half car] charge, with three axles' gas
    type: accumulator
    precharge_pressure: 0.5 MPa
    precharge_volume: 600 ml     # three half cars' 200 ml: each circuit takes three axles' roll volume,
                                 # so its pressure, and the body's roll, follow the half car's
    gamma: 1.45
    oil_volume: 2 ml
  chamber_valve: &chamber_valve  # [half car] "forward" is flow out of the chamber
    bleed_diameter: 1.0 mm
    forward: &compression_spool
      cracking_pressure: 1.0 MPa
      spool_diameter: 8 mm
      port_diameter: 8 mm
      max_lift: 1.5 mm
      spring_stiffness: 20 kN/m
      spool_mass: 5 g
      damping: 20 N*s/m
    reverse:
      <<: *compression_spool
      cracking_pressure: 0.5 MPa
  accumulator_valve: &accumulator_valve  # [half car] "forward" is flow into the accumulator
    bleed_diameter: 1.5 mm
    forward:
      <<: *compression_spool
      cracking_pressure: 0.8 MPa
    reverse:
      <<: *compression_spool
      cracking_pressure: 0.3 MPa
  line: &line                    # [T2] pipe section, [half car] segments and friction
    inner_diameter: 7.07 mm
    wall_thickness: 2.0 mm
    wall_modulus: 210 GPa
    segments: 4
    friction: unsteady

vehicle:
  body:
    mass: 2100 kg                # three half cars' 700 kg [T1]
    roll_inertia: 750 kg*m^2     # three half cars' 250 kg*m^2 [T1] side by side in roll
    pitch_inertia: 3500 kg*m^2   # radius of gyration 1.3 m: about 0.3 of a 4.5 m body, as for the full car
  # Axles 1.5 m apart (a short three-axle chassis; 3 m from the first to the last), the centre of
  # gravity at the middle axle, so bounce, pitch and roll are decoupled by the springs and the
  # accumulators' middle placement keeps the front and rear alike. Track [T1] b_j = 0.75 m.
  corners:
    front_left: {x: 1.5 m, y: 0.75 m, <<: *corner}
    front_right: {x: 1.5 m, y: -0.75 m, <<: *corner}
    middle_left: {x: 0 m, y: 0.75 m, <<: *corner}
    middle_right: {x: 0 m, y: -0.75 m, <<: *corner}
    rear_left: {x: -1.5 m, y: 0.75 m, <<: *corner}
    rear_right: {x: -1.5 m, y: -0.75 m, <<: *corner}

cylinders:
  front_left: {corner: front_left, <<: *cylinder}
  front_right: {corner: front_right, <<: *cylinder}
  middle_left: {corner: middle_left, <<: *cylinder}
  middle_right: {corner: middle_right, <<: *cylinder}
  rear_left: {corner: rear_left, <<: *cylinder}
  rear_right: {corner: rear_right, <<: *cylinder}

nodes:
  front_left_top: {type: chamber, cylinder: front_left, side: top}
  front_left_bottom: {type: chamber, cylinder: front_left, side: bottom}
  front_right_top: {type: chamber, cylinder: front_right, side: top}
  front_right_bottom: {type: chamber, cylinder: front_right, side: bottom}
  middle_left_top: {type: chamber, cylinder: middle_left, side: top}
  middle_left_bottom: {type: chamber, cylinder: middle_left, side: bottom}
  middle_right_top: {type: chamber, cylinder: middle_right, side: top}
  middle_right_bottom: {type: chamber, cylinder: middle_right, side: bottom}
  rear_left_top: {type: chamber, cylinder: rear_left, side: top}
  rear_left_bottom: {type: chamber, cylinder: rear_left, side: bottom}
  rear_right_top: {type: chamber, cylinder: rear_right, side: top}
  rear_right_bottom: {type: chamber, cylinder: rear_right, side: bottom}
  j_front_left_top: {type: junction, volume: 2 ml}       # valve-body port volume [half car]
  j_front_left_bottom: {type: junction, volume: 2 ml}
  j_front_right_top: {type: junction, volume: 2 ml}
  j_front_right_bottom: {type: junction, volume: 2 ml}
  j_middle_left_top: {type: junction, volume: 2 ml}
  j_middle_left_bottom: {type: junction, volume: 2 ml}
  j_middle_right_top: {type: junction, volume: 2 ml}
  j_middle_right_bottom: {type: junction, volume: 2 ml}
  j_rear_left_top: {type: junction, volume: 2 ml}
  j_rear_left_bottom: {type: junction, volume: 2 ml}
  j_rear_right_top: {type: junction, volume: 2 ml}
  j_rear_right_bottom: {type: junction, volume: 2 ml}
  j_front_a: {type: junction, volume: 5 ml}              # axle tees: the half car's tee fitting
  j_front_b: {type: junction, volume: 5 ml}
  j_acc1: {type: junction, volume: 5 ml}                 # the middle axle's tees, at the accumulators
  j_acc2: {type: junction, volume: 5 ml}
  j_rear_a: {type: junction, volume: 5 ml}
  j_rear_b: {type: junction, volume: 5 ml}
  acc1: {<<: *accumulator}       # circuit A, at the middle axle, with middle_left_top
  acc2: {<<: *accumulator}       # circuit B, at the middle axle, with middle_right_top

edges:
  # circuit A: the left top and right bottom chambers of every axle, and acc1
  v_front_left_top: {type: damper_valve, from: front_left_top, to: j_front_left_top, <<: *chamber_valve}
  line_a_front: {type: pipe, from: j_front_left_top, to: j_front_a, length: 0.5 m, <<: *line}  # ram to tee [half car]
  line_a_front_cross: {type: pipe, from: j_front_a, to: j_front_right_bottom, length: 1.5 m, <<: *line}  # across
  v_front_right_bottom: {type: damper_valve, from: front_right_bottom, to: j_front_right_bottom, <<: *chamber_valve}
  v_middle_left_top: {type: damper_valve, from: middle_left_top, to: j_middle_left_top, <<: *chamber_valve}
  line_a_middle: {type: pipe, from: j_middle_left_top, to: j_acc1, length: 0.5 m, <<: *line}
  v_acc1: {type: damper_valve, from: j_acc1, to: acc1, <<: *accumulator_valve}
  line_a_middle_cross: {type: pipe, from: j_acc1, to: j_middle_right_bottom, length: 1.5 m, <<: *line}
  v_middle_right_bottom: {type: damper_valve, from: middle_right_bottom, to: j_middle_right_bottom, <<: *chamber_valve}
  v_rear_left_top: {type: damper_valve, from: rear_left_top, to: j_rear_left_top, <<: *chamber_valve}
  line_a_rear: {type: pipe, from: j_rear_left_top, to: j_rear_a, length: 0.5 m, <<: *line}
  line_a_rear_cross: {type: pipe, from: j_rear_a, to: j_rear_right_bottom, length: 1.5 m, <<: *line}
  v_rear_right_bottom: {type: damper_valve, from: rear_right_bottom, to: j_rear_right_bottom, <<: *chamber_valve}
  # along the left side: the 1.5 m axle spacing plus 0.3 m of routing, each way from the middle tee
  line_a_fore: {type: pipe, from: j_front_a, to: j_acc1, length: 1.8 m, <<: *line}
  line_a_aft: {type: pipe, from: j_acc1, to: j_rear_a, length: 1.8 m, <<: *line}
  # circuit B, the mirror: the right top and left bottom chambers of every axle, and acc2
  v_front_right_top: {type: damper_valve, from: front_right_top, to: j_front_right_top, <<: *chamber_valve}
  line_b_front: {type: pipe, from: j_front_right_top, to: j_front_b, length: 0.5 m, <<: *line}
  line_b_front_cross: {type: pipe, from: j_front_b, to: j_front_left_bottom, length: 1.5 m, <<: *line}
  v_front_left_bottom: {type: damper_valve, from: front_left_bottom, to: j_front_left_bottom, <<: *chamber_valve}
  v_middle_right_top: {type: damper_valve, from: middle_right_top, to: j_middle_right_top, <<: *chamber_valve}
  line_b_middle: {type: pipe, from: j_middle_right_top, to: j_acc2, length: 0.5 m, <<: *line}
  v_acc2: {type: damper_valve, from: j_acc2, to: acc2, <<: *accumulator_valve}
  line_b_middle_cross: {type: pipe, from: j_acc2, to: j_middle_left_bottom, length: 1.5 m, <<: *line}
  v_middle_left_bottom: {type: damper_valve, from: middle_left_bottom, to: j_middle_left_bottom, <<: *chamber_valve}
  v_rear_right_top: {type: damper_valve, from: rear_right_top, to: j_rear_right_top, <<: *chamber_valve}
  line_b_rear: {type: pipe, from: j_rear_right_top, to: j_rear_b, length: 0.5 m, <<: *line}
  line_b_rear_cross: {type: pipe, from: j_rear_b, to: j_rear_left_bottom, length: 1.5 m, <<: *line}
  v_rear_left_bottom: {type: damper_valve, from: rear_left_bottom, to: j_rear_left_bottom, <<: *chamber_valve}
  line_b_fore: {type: pipe, from: j_front_b, to: j_acc2, length: 1.8 m, <<: *line}  # along the right side
  line_b_aft: {type: pipe, from: j_acc2, to: j_rear_b, length: 1.8 m, <<: *line}

initial:
  pressure: 2.0 MPa              # [T2] the paper's mean operating pressure

solver:                          # [half car]
  method: CVODE
  rtol: 1.0e-4
  atol_scale: 1.0e-4

# The paper's impulse shape (0.01 s from t = 0.1 s, at the centre of gravity), three half cars' size.
scenarios:
  roll_150kNm:                   # three times the half car's 50 kNm on three times its roll inertia
    end_time: 3 s
    output_interval: 1 ms
    loads:
      - {kind: roll_moment, value: 150 kN*m, start: 0.1 s, duration: 0.01 s}
  pitch_100kNm:                  # the full car's pitch pulse; pushes the nose down
    end_time: 3 s
    output_interval: 1 ms
    loads:
      - {kind: pitch_moment, value: 100 kN*m, start: 0.1 s, duration: 0.01 s}
