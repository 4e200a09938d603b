# An example geared robot: a 12 kg body with a 0.13 kg, 0.5 m tail behind a 15:1 gearbox on a
# small brushless motor (1 N m stall, 600 rad/s free speed at the shaft: 15 N m, 40 rad/s at the
# hinge). The reflected rotor inertia 15^2 x 1e-5 = 2.25e-3 kg m^2 is a tenth of the tail's own
# (0.13 x 0.5^2 = 0.0325 kg m^2 about the hinge).
body: {m0: 12.0, I0: 0.35}
appendage: {type: tail, m1: 0.13, l: 0.5, I1: 0.0, r: 0.3}
hinge: {q_min_deg: -100.0, q_max_deg: 100.0}
motor:
  stall_torque: 1.0
  free_speed: 600.0
  rotor_inertia: 1.0e-5
  gear_ratio: 15.0
  torque_constant: 0.1
  resistance: 0.5
  voltage: 30.0
  peak_current: 10.0
