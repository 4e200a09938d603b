"""The spatial templates against independent truths: Drake's momentum of the URDF plant (for the
numpy and symbolic connections and the curvature), the planar plant (the embedding), parameter
validation."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from drake_tail.drake.diagrams import default_simulator_config
from drake_tail.drake.maneuver import simulate
from drake_tail.drake.plant import make_plant
from drake_tail.drake.spatial_plant import make_spatial_plant
from drake_tail.drake.spatial_sim import simulate_spatial_maneuver
from drake_tail.model import spatial_kinematics as sk
from drake_tail.model.params import ParameterError
from drake_tail.model.spatial_params import SpatialParams, paper_spatial_tail
from drake_tail.symbolic.connection import (
    connection_at,
    curvature_at,
    derive_connection,
    is_nonholonomic,
)

DESIGNS = [paper_spatial_tail(),
           paper_spatial_tail(I1=0.02, link_mass=0.3, r=0.25, l=0.6, m1=1.5, Ix=0.8)]


@pytest.mark.parametrize("field, value, needle", [
    ("m0", -1.0, "m0 = -1: accepted range > 0 kg"),
    ("Ix", 5.0, "Ix = 5: a rigid body"),
    ("I1", -0.1, "I1 = -0.1: accepted range >= 0 kg m^2"),
    ("l", 0.0, "l = 0: accepted range > 0 m"),
    ("appendage", "tail", "appendage: unknown appendage"),
    ("wheel_offset", (0.0, 1.0), "wheel_offset"),
])
def test_bad_parameters_name_the_field(field, value, needle):
    with pytest.raises(ParameterError) as info:
        SpatialParams(**{field: value})
    assert needle in str(info.value)


def _plant_connection(plant, model, context, R, shape, eps=1e-3):
    """-I_lock^-1 A from central differences of Drake's momentum about the system CoM (in B)
    around a random velocity: columns for unit body rates (I_lock) and unit shape rates (A)."""
    rng = np.random.default_rng(7)
    v0 = rng.normal(size=plant.num_velocities())
    plant.SetFreeBodyPose(context, model.body, RigidTransform(R, [0.1, -0.2, 0.3]))
    for joint, angle in zip(model.shape_joints, shape):
        joint.set_angle(context, angle)

    def momentum_body(v):
        plant.SetVelocities(context, v)
        return R.matrix().T @ model.angular_momentum(context)

    def column(direction):
        return ((momentum_body(v0 + eps * direction) - momentum_body(v0 - eps * direction))
                / (2 * eps))

    nv = plant.num_velocities()
    I_lock = np.zeros((3, 3))
    for k in range(3):
        e = np.zeros(nv)
        e[:3] = R.matrix()[:, k]  # w_WB = R e_k: a unit body rate about body axis k
        I_lock[:, k] = column(e)
    A = np.zeros((3, 2))
    for k, index in enumerate(model.shape_velocity_indices()):
        e = np.zeros(nv)
        e[index] = 1.0
        A[:, k] = column(e)
    return -np.linalg.solve(I_lock, A)


@pytest.mark.parametrize("design", range(len(DESIGNS)))
def test_connection_and_curvature_match_drake_momentum(design):
    params = DESIGNS[design]
    plant, model, _ = make_spatial_plant(params)
    context = plant.CreateDefaultContext()
    derivation = derive_connection(params)
    rng = np.random.default_rng(20261215 + design)
    for _ in range(4):
        R = RotationMatrix(RollPitchYaw(rng.uniform(-math.pi, math.pi, 3)))
        shape = rng.uniform(-1.2, 1.2, 2)
        drake_conn = _plant_connection(plant, model, context, R, shape)
        np.testing.assert_allclose(connection_at(derivation, *shape), drake_conn, atol=1e-11)
        np.testing.assert_allclose(sk.connection(params, *shape), drake_conn, atol=1e-11)
        # Curvature F = dA2/dpsi - dA1/dq + A1 x A2 by central differences of Drake's connection.
        h = 1e-4
        d_psi = (_plant_connection(plant, model, context, R, shape + [h, 0])
                 - _plant_connection(plant, model, context, R, shape - [h, 0])) / (2 * h)
        d_q = (_plant_connection(plant, model, context, R, shape + [0, h])
               - _plant_connection(plant, model, context, R, shape - [0, h])) / (2 * h)
        F_drake = d_psi[:, 1] - d_q[:, 0] + np.cross(drake_conn[:, 0], drake_conn[:, 1])
        np.testing.assert_allclose(curvature_at(derivation, *shape), F_drake, atol=1e-7)


def test_curvature_is_nonzero_so_zero_momentum_is_nonholonomic():
    derivation = derive_connection(paper_spatial_tail())
    F = curvature_at(derivation, 0.0, 0.0)
    # At the straight-back tail F points along -x (mirror symmetry in y and z).
    assert F[0] < -0.1 and abs(F[1]) < 1e-12 and abs(F[2]) < 1e-12
    assert is_nonholonomic(derivation, psi=0.3, q=0.5)


def test_planar_embedding_time_derivatives(rng):
    """Yaw 0, motion in x-z: the spatial plant's accelerations equal the planar plant's."""
    spatial = paper_spatial_tail(I1=0.01)
    planar_plant, planar_model, _ = make_plant(spatial.planar(), gravity=True)
    plant, model, _ = make_spatial_plant(spatial, gravity=True)
    pctx, sctx = planar_plant.CreateDefaultContext(), plant.CreateDefaultContext()
    nq = plant.num_positions()
    yaw_v, pitch_v = model.shape_velocity_indices()
    for _ in range(10):
        theta, q, x, z = rng.uniform(-3, 3, 4)
        thetadot, qdot, xdot, zdot = rng.uniform(-5, 5, 4)
        tau = rng.uniform(-20, 20)
        planar_model.set_state(pctx, theta=theta, q=q, thetadot=thetadot, qdot=qdot, x=x, z=z,
                               xdot=xdot, zdot=zdot)
        planar_plant.get_actuation_input_port().FixValue(pctx, [tau])
        d_planar = planar_plant.EvalTimeDerivatives(pctx).CopyToVector()
        plant.SetFreeBodyPose(sctx, model.body, RigidTransform(
            RotationMatrix(sk.rot_y(-theta)), [x, 0.0, z]))
        model.shape_joints[0].set_angle(sctx, 0.0)
        model.shape_joints[1].set_angle(sctx, q)
        v = np.zeros(plant.num_velocities())
        v[:6] = [0.0, -thetadot, 0.0, xdot, 0.0, zdot]
        v[pitch_v] = qdot
        plant.SetVelocities(sctx, v)
        u = np.zeros(2)
        u[model.actuators[1].input_start()] = tau
        plant.get_actuation_input_port().FixValue(sctx, u)
        vdot = plant.EvalTimeDerivatives(sctx).CopyToVector()[nq:]
        # planar [xddot, zddot, thetaddot, qddot] vs spatial [wdot_y = -thetaddot, vdot_x, vdot_z]
        expected = d_planar[4:]
        got = np.array([vdot[3], vdot[5], -vdot[1], vdot[pitch_v]])
        assert np.max(np.abs(got - expected)) <= 1e-9 * np.max(np.abs(expected))
        out_of_plane = np.array([vdot[0], vdot[2], vdot[4], vdot[yaw_v]])
        assert np.max(np.abs(out_of_plane)) <= 1e-9 * np.max(np.abs(expected))


def test_planar_embedding_closed_loop_maneuver():
    """The paper's 10 deg / 0.2 s body-angle maneuver: spatial pitch/yaw controller on the 3D
    plant vs the planar eq. (19) controller on the planar plant, same torques to 1e-9."""
    spatial = paper_spatial_tail()
    planar = simulate(params=spatial.planar(), controller="body-angle", dtheta=math.radians(10),
                      duration=0.2, q0=math.radians(90), log_period=1e-3,
                      simulator_config=default_simulator_config())
    result = simulate_spatial_maneuver(params=spatial, pitch=math.radians(10), duration=0.2,
                                       q0=math.radians(90))
    assert np.allclose(result.time, planar.time, rtol=0, atol=1e-12)
    pitch_torque = result.torque[:, model_index(result, "tail_pitch")]
    yaw_torque = result.torque[:, model_index(result, "tail_yaw")]
    peak = np.max(np.abs(planar.applied_torque))
    assert np.max(np.abs(pitch_torque - planar.applied_torque)) <= 1e-9 * peak
    assert np.max(np.abs(yaw_torque)) <= 1e-9 * peak
    assert abs(result.summary()["peak_torque"] - planar.summary()["peak_torque"]) <= 1e-9 * peak
    assert np.max(np.abs(result.shape[:, 1] - planar.q)) <= 1e-9
    assert result.summary()["final_attitude_error"] <= 1e-6


def model_index(result, joint):
    """The actuator index of ``joint`` (actuators follow the URDF transmissions: yaw, pitch)."""
    return {"tail_yaw": 0, "tail_pitch": 1}[joint]
