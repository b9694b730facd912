# a steady start while a flow source feeds a circuit that no reservoir holds: no steady state.
# expect: error[physics] scenarios.fill.start at 44:12
# message: grows without bound
# hint: join the circuit to a reservoir
name: small
fluid:
  density: 870 kg/m^3
  viscosity: 0.05 Pa*s
  bulk_modulus: 1500 MPa
vehicle:
  body: {mass: 700 kg, roll_inertia: 250 kg*m^2}
  corners:
    left: {y: 0.75 m, unsprung_mass: 50 kg, tyre_stiffness: 200 kN/m, spring_stiffness: 20 kN/m}
cylinders:
  ram:
    corner: left
    bore: 30 mm
    rod_diameter: 15 mm
    stroke: 200 mm
    dead_volume_top: 10 ml
    dead_volume_bottom: 10 ml
nodes:
  top: {type: chamber, cylinder: ram, side: top}
  bottom: {type: chamber, cylinder: ram, side: bottom}
  mid: {type: junction, volume: 2 ml}
  acc:
    type: accumulator
    precharge_pressure: 0.5 MPa
    precharge_volume: 200 ml
  pump: {type: flow_source, volume: 1 ml}
edges:
  o1: {type: orifice, from: top, to: mid, diameter: 1 mm}
  o2: {type: orifice, from: bottom, to: mid, diameter: 1 mm}
  o3: {type: orifice, from: mid, to: acc, diameter: 1 mm}
  o4: {type: orifice, from: pump, to: mid, diameter: 1 mm}
initial:
  pressure: 2 MPa
solver:
  backend: numpy
scenarios:
  fill:
    end_time: 0.05 s
    output_interval: 1 ms
    start: steady
    flows:
      pump: {flow: 0.1 l/s}
