"""The user's actuator in 3D: gearbox and rotor inertia in the spatial plants, each joint's
request clipped to the motor's envelope, and honest summaries. Independent truths: the planar
plant and controller (pure pitch), momentum conservation, the torque a rotor must add
(N^2 J_m x the planned joint acceleration), the wheels' closed form with the reflected inertia,
and the envelope's own closed form at the logged rates."""

import math

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import SimulatorConfig

from drake_tail.drake.diagrams import default_simulator_config
from drake_tail.drake.maneuver import simulate
from drake_tail.drake.spatial_plant import make_spatial_plant, spatial_urdf_text
from drake_tail.drake.spatial_result import FEASIBLE_ATTITUDE_ERROR
from drake_tail.drake.spatial_sim import (
    simulate_cone,
    simulate_reorientation,
    simulate_spatial_maneuver,
)
from drake_tail.io.robot_file import shipped_robot
from drake_tail.model import spatial_kinematics as sk
from drake_tail.model.actuator import Motor
from drake_tail.model.params import ParameterError
from drake_tail.model.robot_hardware import HingeRange
from drake_tail.model.spatial_params import (
    SpatialParams,
    paper_spatial_tail,
    paper_spatial_wheels,
    spatial_from_planar,
)
from drake_tail.model.trajectories import quintic, rest_to_rest_profile

GEARED = shipped_robot("geared_tail")
#: For the clipping checks, which hold sample by sample whatever the integration error: RK3 at
#: 1e-6 (twice as fast as the default RK5 at 1e-10; the final attitude moves by ~3e-9 rad).
CLIPPING_CONFIG = SimulatorConfig(integration_scheme="runge_kutta3", accuracy=1e-6,
                                  max_step_size=0.01, use_error_control=True)
#: 12 kg body, 0.13 kg tail; the file's motor: 15:1, 1 N m / 600 rad/s at the shaft.
GEARED_3D = spatial_from_planar(GEARED.params(), "tail2")
#: 50:1 behind a 1e-4 kg m^2 rotor: reflected inertia 0.25 kg m^2, twice the paper tail's
#: 0.125 kg m^2 about the hinge, and strong enough never to clip a 1 s cone loop.
BIG_ROTOR = Motor(stall_torque=2.0, free_speed=3000.0, rotor_inertia=1e-4, gear_ratio=50.0)


def pitch_angle(result) -> np.ndarray:
    """theta of R_WB = Ry(-theta) per sample (nose-up positive)."""
    return np.array([math.atan2(-R[0, 2], R[0, 0])
                     for R in (result.rotation(k) for k in range(len(result.time)))])


def test_spatial_from_planar_maps_a_robot_file():
    p = GEARED.params()
    assert GEARED_3D == SpatialParams(appendage="tail2", m0=p.m0, Iy=p.I0, Ix=0.25 * p.I0,
                                      Iz=1.1 * p.I0, m1=p.m1, l=p.l, I1=p.I1, r=p.r)
    # a wheel file on tail2 and a tail file on wheels3: the body only
    wheel = spatial_from_planar(shipped_robot("paper_wheel").params(), "tail2", Ix=0.7)
    assert (wheel.m1, wheel.l, wheel.r, wheel.Ix) == (0.5, 0.5, 0.4, 0.7)
    wheels = spatial_from_planar(p, "wheels3")
    assert (wheels.m0, wheels.Iy, wheels.Iw, wheels.mw) == (12.0, 0.35, 0.01, 1.0)
    with pytest.raises(ParameterError, match="appendage"):
        spatial_from_planar(p, "tail3")


@pytest.mark.parametrize("params", [paper_spatial_tail(), paper_spatial_wheels()],
                         ids=["tail2", "wheels3"])
def test_rotor_inertia_is_on_the_joint_diagonal_of_the_plant_mass_matrix(params, rng):
    """M(with motor) - M(ideal) = N^2 J_m on each actuated joint's diagonal entry and 0 elsewhere
    (1e-12 kg m^2, rounding) at seeded random states: the controllers that evaluate the plant's M
    (shape tracking, pitch/yaw) know the reflected inertia."""
    text = spatial_urdf_text(params, motor=BIG_ROTOR)
    assert text.count("drake:gear_ratio") == text.count("drake:rotor_inertia") == (
        2 if params.appendage == "tail2" else 3)
    ideal, _, _ = make_spatial_plant(params)
    geared, model, _ = make_spatial_plant(params, motor=BIG_ROTOR)
    assert model.reflected_inertia == pytest.approx(0.25, rel=1e-12)
    expected = np.zeros((ideal.num_velocities(),) * 2)
    for index in model.shape_velocity_indices():
        expected[index, index] = BIG_ROTOR.reflected_inertia
    contexts = ideal.CreateDefaultContext(), geared.CreateDefaultContext()
    for _ in range(5):
        x = rng.normal(size=ideal.num_multibody_states())
        for plant, context in zip((ideal, geared), contexts):
            plant.SetPositionsAndVelocities(context, x)
        difference = geared.CalcMassMatrix(contexts[1]) - ideal.CalcMassMatrix(contexts[0])
        np.testing.assert_allclose(difference, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("motor, clipped", [
    (GEARED.motor_model(), False),
    (GEARED.motor_model().replace(stall_torque=0.4), True),  # 6 N m at the hinge, 24 asked
], ids=["geared_tail", "weak"])
def test_pure_pitch_with_a_motor_equals_the_planar_maneuver(motor, clipped):
    """tail2 with the yaw joint held at 0 by symmetry vs the planar plant and eq. (19), same
    design (geared_tail.yaml), motor and 10 deg / 0.2 s maneuver from q0 = 90 deg, both RK5 at
    accuracy 1e-10 on different URDFs of the same physics. Bounds: pitch and hinge angle within
    1e-7 rad, requested and applied torque within 1e-6 of the hinge stall torque (measured
    <= 1.3e-10 rad and 1.4e-8 N m: where the envelope clips, the kink in the torque makes the two
    integrators choose different steps); yaw torque and angle exactly 0."""
    spatial = simulate_spatial_maneuver(params=GEARED_3D, pitch=math.radians(10), duration=0.2,
                                        q0=math.radians(90), motor=motor)
    planar = simulate(params=GEARED_3D.planar(), motor=motor, controller="body-angle",
                      dtheta=math.radians(10), duration=0.2, q0=math.radians(90),
                      log_period=1e-3, simulator_config=default_simulator_config())
    assert np.array_equal(spatial.time, planar.time)
    assert np.max(np.abs(pitch_angle(spatial) - planar.theta)) <= 1e-7
    assert np.max(np.abs(spatial.shape[:, 1] - planar.q)) <= 1e-7
    tol = 1e-6 * motor.hinge_stall_torque
    assert np.max(np.abs(spatial.torque[:, 1] - planar.applied_torque)) <= tol
    assert np.max(np.abs(spatial.commanded_torque[:, 1] - planar.commanded_torque)) <= tol
    assert np.max(np.abs(spatial.torque[:, 0])) == 0.0
    assert np.max(np.abs(spatial.shape[:, 0])) == 0.0
    s, p = spatial.summary(), planar.summary()
    assert s["motor_envelope_exceeded"] is p["motor_envelope_exceeded"] is clipped
    assert s["clipped"] is clipped and s["feasible"] is (not clipped)
    assert s["peak_torques"][1] == pytest.approx(p["peak_torque"], abs=tol)
    assert s["peak_commanded_torques"][1] == pytest.approx(p["peak_commanded_torque"], abs=tol)
    assert s["peak_rotor_speeds"][1] == pytest.approx(p["peak_rotor_speed"], rel=1e-6)
    assert s["gear_ratio"] == p["gear_ratio"] == 15.0
    assert s["reflected_inertia"] == pytest.approx(p["reflected_inertia"], rel=1e-12)
    assert s["peak_currents"][1] == pytest.approx(p["peak_current"], rel=1e-6)
    if clipped:  # the request is far beyond what the motor gives
        assert s["peak_commanded_torque"] > 3 * s["peak_torque"]
        assert s["final_attitude_error"] > FEASIBLE_ATTITUDE_ERROR


def test_rotor_inertia_conserves_momentum_and_adds_its_torque():
    """A 30 deg cone loop in 1 s with a 0.25 kg m^2 reflected inertia on both tail joints, against
    the same loop with an ideal actuator. The rotor only adds to the joints' diagonal of M (it is
    not a body of the momentum), so: the momentum about the system CoM stays at its initial zero
    (drift <= 1e-9 kg m^2/s; measured 7e-11, as without a rotor), the body turns the same
    (net rotation within 1e-9 rad), and the joint torques differ by exactly N^2 J_m x the planned
    joint accelerations (the ConeDrive plan, computed independently here; within 1e-6 of the
    difference's peak, measured 1.6e-8)."""
    a = math.radians(30)
    ideal = simulate_cone(params=paper_spatial_tail(), cone_angle=a, cycles=1, period=1.0)
    geared = simulate_cone(params=paper_spatial_tail(), cone_angle=a, cycles=1, period=1.0,
                           motor=BIG_ROTOR)
    s = geared.summary()
    assert s["momentum_drift"] <= 1e-9
    assert not s["clipped"]
    assert np.linalg.norm(np.subtract(s["net_rotation_vector"],
                                      ideal.summary()["net_rotation_vector"])) <= 1e-9
    phi = quintic(0.0, 2 * math.pi, 1.0)
    accelerations = []
    for t in geared.time:
        p, pd, pdd = (phi.value(t)[0, 0], phi.EvalDerivative(t, 1)[0, 0],
                      phi.EvalDerivative(t, 2)[0, 0])
        u, du, ddu = sk.cone_direction(a, p, order=2)
        accelerations.append(sk.shape_trajectory_from_direction(
            u, du * pd, ddu * pd ** 2 + du * pdd)[4:6])
    added = BIG_ROTOR.reflected_inertia * np.array(accelerations)  # [yaw, pitch]
    difference = geared.torque - ideal.torque
    assert np.max(np.abs(difference)) > 10.0  # N m: the rotor matters
    assert np.max(np.abs(difference - added)) <= 1e-6 * np.max(np.abs(difference))


def test_wheel_roll_closed_form_with_reflected_inertia():
    """Quintic roll by D in T, wheels at the CoM, reflected inertia Jr on each wheel joint.
    Zero momentum about x, (Ix + 2 Iw) omega_x + Iw w_x = 0, and the x joint's equation with
    Drake's rotor model, Iw (omegadot_x + wdot_x) + Jr wdot_x = tau_x, give
    tau_x = -[(Ix + Iw) + Jr (Ix + 2 Iw) / Iw] omegadot_x (without Jr the closed form of
    test_spatial_control). Bound 1e-6 of the peak (measured 1.5e-9); the SO(3) controller's
    written-out model must carry Jr for this."""
    params = paper_spatial_wheels(Ix=0.6, Iw=0.03, mw=2.0)
    motor = Motor(stall_torque=3.0, free_speed=2e4, rotor_inertia=2e-4, gear_ratio=20.0)
    D, T = math.radians(25.0), 0.4
    result = simulate_reorientation(params=params, target=(D, 0.0, 0.0), duration=T,
                                    log_period=T / 400, motor=motor)
    Jr = motor.reflected_inertia
    coefficient = (params.Ix + params.Iw) + Jr * (params.Ix + 2 * params.Iw) / params.Iw
    _, _, dds = rest_to_rest_profile(result.time / T)
    peak = coefficient * 10 * D / (math.sqrt(3) * T ** 2)
    assert np.max(np.abs(result.torque[:, 0] + coefficient * D * dds / T ** 2)) <= 1e-6 * peak
    assert np.max(np.abs(result.torque[:, 1:])) <= 1e-6 * peak
    assert coefficient > 3 * (params.Ix + params.Iw)  # the rotor dominates: a real check
    summary = result.summary()
    assert summary["final_attitude_error"] <= 1e-6
    assert summary["feasible"] and not summary["motor_envelope_exceeded"]


def _assert_inside_envelope(motor, torque, rate):
    """The envelope's closed form at every logged sample and joint: |tau| <= N tau_stall
    (1 - |N qdot| / w_free) where tau qdot > 0 (motoring), |tau| <= N tau_stall where braking;
    slack 1e-9 N tau_stall. Returns the fractions of samples on the bound (the clip at work)
    while motoring and while braking."""
    N, stall, free = motor.gear_ratio, motor.stall_torque, motor.free_speed
    tol = 1e-9 * N * stall
    motoring = torque * rate > 0
    line = N * stall * (1 - np.abs(N * rate) / free)
    bound = np.where(motoring, line, N * stall)
    assert np.all(np.abs(torque) <= bound + tol)
    on_bound = np.abs(np.abs(torque) - np.maximum(bound, 0.0)) <= tol
    return float(np.mean(on_bound & motoring)), float(np.mean(on_bound & ~motoring))


def test_weak_motor_clips_every_joint_to_its_envelope():
    """Three wheels, a random attitude in 0.5 s (up to 510 N m asked), a 5 N m / 500 rad/s (at
    the wheel) motor: the applied torque obeys the envelope's closed form at the logged rates,
    on its bound both motoring and braking, requests beyond it are reported, and the run is not
    feasible. A strong motor on the same plan: nothing reported, applied = requested."""
    rng = np.random.default_rng(3)
    target = RotationMatrix(RollPitchYaw(rng.uniform(-1.0, 1.0, 3)))
    params = paper_spatial_wheels()
    weak = Motor(stall_torque=0.5, free_speed=5000.0, gear_ratio=10.0, rotor_inertia=1e-5)
    result = simulate_reorientation(params=params, target=target, duration=0.5, motor=weak,
                                    simulator_config=CLIPPING_CONFIG)
    motoring, braking = _assert_inside_envelope(weak, result.torque, result.shape_rate)
    assert motoring > 0.1 and braking > 0.05  # measured 0.68, 0.27 of the 1503 samples
    s = result.summary()
    assert s["motor_envelope_exceeded"] and s["clipped"] and not s["feasible"]
    assert not s["saturated"]  # no torque limit was given
    assert max(s["peak_commanded_torques"]) > 10 * weak.hinge_stall_torque
    assert max(s["peak_torques"]) <= weak.hinge_stall_torque * (1 + 1e-9)
    np.testing.assert_allclose(s["peak_rotor_speeds"],
                               weak.gear_ratio * np.array(s["peak_shape_rates"]), rtol=1e-12)

    strong = Motor(stall_torque=50.0, free_speed=1e5, gear_ratio=10.0, rotor_inertia=1e-5)
    result = simulate_reorientation(params=params, target=target, duration=0.5, motor=strong,
                                    simulator_config=CLIPPING_CONFIG)
    _assert_inside_envelope(strong, result.torque, result.shape_rate)
    s = result.summary()
    assert not s["motor_envelope_exceeded"] and not s["clipped"] and s["feasible"]
    assert np.array_equal(result.torque, result.commanded_torque)
    assert s["final_attitude_error"] <= 1e-6


def test_weak_tail_motor_stays_in_its_envelope():
    """The tail's pitch joint in the weak-motor maneuver (the planar comparison's clipped case)
    obeys the envelope's closed form too."""
    weak = GEARED.motor_model().replace(stall_torque=0.4)
    result = simulate_spatial_maneuver(params=GEARED_3D, pitch=math.radians(10), duration=0.2,
                                       q0=math.radians(90), motor=weak)
    motoring, _ = _assert_inside_envelope(weak, result.torque, result.shape_rate)
    assert motoring > 0.05


def test_torque_limit_clipping_is_reported_even_when_the_attitude_ends_close():
    """A 20 deg roll with the effort limit at 98 % of the torque it needs: the feedback still ends
    within 1e-4 rad of the target (measured 1.7e-5), but the request was clamped, so
    ``saturated``/``clipped`` and not ``feasible``; the applied peak is the limit."""
    params = paper_spatial_wheels()
    target = (math.radians(20.0), 0.0, 0.0)
    free = simulate_reorientation(params=params, target=target, duration=0.5,
                                  simulator_config=CLIPPING_CONFIG).summary()
    assert free["feasible"] and not free["clipped"] and free["torque_limit"] is None
    limit = 0.98 * free["peak_torque"]
    s = simulate_reorientation(params=params, target=target, duration=0.5, torque_limit=limit,
                               simulator_config=CLIPPING_CONFIG).summary()
    assert s["final_attitude_error"] < FEASIBLE_ATTITUDE_ERROR
    assert s["saturated"] and s["clipped"] and not s["feasible"]
    assert s["motor_envelope_exceeded"]  # no motor: the effort limit is the envelope (planar)
    assert s["peak_torque"] <= limit * (1 + 1e-12) < s["peak_commanded_torque"]
    assert s["torque_limit"] == limit
    assert s["units"]["peak_commanded_torques"].startswith("N m")


@pytest.mark.parametrize("kwargs, field", [
    ({"torque_limit": -1.0}, "torque_limit"),
    ({"torque_limit": math.inf}, "torque_limit"),
    ({"motor": "15:1"}, "motor"),
])
def test_bad_actuator_arguments_name_the_field(kwargs, field):
    for run in (simulate_cone, simulate_spatial_maneuver):
        with pytest.raises(ParameterError) as info:
            run(**kwargs)
        assert info.value.field == field and str(info.value).startswith(field)


@pytest.mark.parametrize("pitch_deg", [10.0, 30.0])
def test_hinge_range_check_equals_the_planar_one(pitch_deg):
    """The robot's hinge range (geared_tail.yaml: -100 .. 100 deg) checked on tail2's pitch
    joint in pure pitch, against the planar maneuver of the same robot: the same hinge extremes
    (within 1e-7 rad, as the histories above) and the same verdict; 10 deg stays inside, 30 deg
    in 0.2 s winds the tail past its stop (and clips the motor), so neither is feasible then."""
    hinge = GEARED.hinge_range()
    spatial = simulate_spatial_maneuver(params=GEARED_3D, pitch=math.radians(pitch_deg),
                                        duration=0.2, q0=math.radians(90),
                                        motor=GEARED.motor_model(), hinge=hinge).summary()
    planar = simulate(robot=GEARED, dtheta=math.radians(pitch_deg), duration=0.2,
                      q0=math.radians(90), log_period=1e-3,
                      simulator_config=default_simulator_config()).summary()
    for key in ("hinge_angle_min", "hinge_angle_max"):
        assert spatial[key] == pytest.approx(planar[key], abs=1e-7)
    assert spatial["q_min"] == planar["q_min"] and spatial["q_max"] == planar["q_max"]
    assert spatial["hinge_range_exceeded"] is planar["hinge_range_exceeded"] is (pitch_deg > 20)
    if spatial["hinge_range_exceeded"]:
        assert spatial["feasible"] is False


@pytest.mark.parametrize("appendage, hinge, field", [
    ("wheels3", HingeRange(-1.0, 1.0), "hinge"),
    ("tail2", HingeRange(-1.0, 1.0, enforce=True), "hinge"),
    ("tail2", (-1.0, 1.0), "hinge"),
])
def test_bad_hinge_ranges_name_the_field(appendage, hinge, field):
    params = paper_spatial_tail() if appendage == "tail2" else paper_spatial_wheels()
    with pytest.raises(ParameterError) as err:
        simulate_reorientation(params=params, target=(0.1, 0.0, 0.0), duration=0.5,
                               hinge=hinge)
    assert err.value.field == field
