# The 12 kg robot of issue 13: a 12 kg body (pitch inertia 0.35 kg m^2) with the whole 1 kg / 0.5 m
# appendage budget as a tail on a hinge 0.3 m behind the CoM, driven through a 15:1 gearbox by a
# 1 N m / 600 rad/s motor (15 N m / 40 rad/s at the hinge; reflected rotor inertia
# 15^2 x 1e-5 = 2.25e-3 kg m^2, 1 % of the tail's 0.23 kg m^2 about the hinge). It corrects a
# 10-20 deg lift-off pitch error in a 0.25 s flight from q0 = -30 deg (drake-tail flight --robot
# ... --flight-time 0.25 --body-rate 0 --pitch-error-deg 15 --q0-deg -30).
body: {m0: 12.0, I0: 0.35}
appendage: {type: tail, m1: 1.0, l: 0.5, I1: 0.0, r: 0.3}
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
