# The example 12-joint quadruped of urdf/quadruped.urdf (13.2 kg) with a 1 kg tail (CoM 0.5 m
# beyond the hinge) hinged at the rear of its trunk, 0.24 m behind the trunk's centre. body and r
# are what `drake-tail import-robot` derives from the URDF with the legs at the flight pose
# (hips 0.5 rad forward, knees folded -1.0 rad): mass 13.2 kg, pitch inertia 0.4615 kg m^2 about
# the system CoM, hinge 0.2399 m from it; the template's pitch is the trunk's pitch - 0.1329 rad
# (the CoM sits below the hinge). The tail motor: 1 N m / 600 rad/s behind a 15:1 gearbox.
# It corrects a 15 deg lift-off pitch error in a 0.3 s flight from q0 = -30 deg:
#   drake-tail flight --robot FILE --flight-time 0.3 --body-rate 0 --pitch-error-deg 15 \
#     --q0-deg -30 [--plant full]
# Regenerate with (P = the flight pose as NAME=RAD,...)
#   drake-tail import-robot urdf/quadruped.urdf --mount=-0.24,0,0 --pose P --flight-pose P \
#     --landing-pose ... --appendage tail --m1 1 --l 0.5 --q-min-deg -100 --q-max-deg 100 \
#     --motor-stall-torque 1 --motor-free-speed 600 --rotor-inertia 1e-5 --gear-ratio 15 --out F
# and point model.path at package://drake_tail/quadruped.urdf (the installed copy).
body: {m0: 13.200000000000001, I0: 0.46154935049704626}
appendage: {type: tail, m1: 1.0, r: 0.23986531839175015, l: 0.5, I1: 0.0}
hinge: {q_min_deg: -100.0, q_max_deg: 100.0, enforce: false}
motor: {stall_torque: 1.0, free_speed: 600.0, rotor_inertia: 1.0e-05, gear_ratio: 15.0}
model:
  path: package://drake_tail/quadruped.urdf
  base: trunk
  mount: [-0.24, 0.0, 0.0]
  forward: +x
  flight_pose: {fl_hip_pitch: 0.5, fr_hip_pitch: 0.5, rl_hip_pitch: 0.5, rr_hip_pitch: 0.5,
    fl_knee: -1.0, fr_knee: -1.0, rl_knee: -1.0, rr_knee: -1.0}
  landing_pose: {fl_hip_pitch: 0.2, fr_hip_pitch: 0.2, rl_hip_pitch: 0.2, rr_hip_pitch: 0.2,
    fl_knee: -0.5, fr_knee: -0.5, rl_knee: -0.5, rr_knee: -0.5}
