"""LeafSystems of the spatial templates: cone-loop drive, shape tracking, SO(3) attitude control
with three wheels, the tail's pitch/yaw body-angle control, and a momentum monitor.

State conventions (:mod:`drake_tail.drake.spatial_plant`): the plant's state is
``[qw, qx, qy, qz, x, y, z, shape..., w_WB (in W), v_WB (in W), shape rates...]``; omega_B =
R_WB^T w_WB. Model-based systems evaluate the plant's mass matrix M and bias c (Coriolis minus
gravity) in a scratch plant Context that is overwritten from the ``plant_state`` input at every
evaluation (it carries nothing from one evaluation to the next); gains and plan geometry live in
the system's Context as numeric parameters.

Geared motors: Drake's ``CalcMassMatrix`` includes each actuator's reflected inertia N^2 J_m
(``drake:rotor_inertia`` x ``drake:gear_ratio``^2, on the joint's diagonal), so
:class:`ShapeTrackingController` and :class:`PitchYawController`, which evaluate the plant's M,
know it with nothing more to do; :class:`So3WheelController`'s written-out model takes it as
``reflected_inertia``. The motor's envelope is :class:`drake_tail.drake.motor.MotorSystem`
between these controllers and the plant.
"""

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis, Quaternion
from pydrake.math import RotationMatrix
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_tail.model import spatial_kinematics as sk

__all__ = [
    "ConeDrive",
    "PitchYawController",
    "ShapeTrackingController",
    "So3WheelController",
    "SpatialMomentumMonitor",
    "desired_pitch_yaw",
    "rotation_from_state",
]


def rotation_from_state(x) -> np.ndarray:
    """R_WB from the plant state's leading quaternion [qw, qx, qy, qz] (normalized)."""
    quaternion = np.asarray(x[:4], dtype=float)
    return RotationMatrix(Quaternion(quaternion / np.linalg.norm(quaternion))).matrix()


def _vee_log(R) -> np.ndarray:
    """The rotation vector (axis x angle) of a rotation matrix (Drake's AngleAxis)."""
    angle_axis = RotationMatrix(R).ToAngleAxis()
    return angle_axis.angle() * np.asarray(angle_axis.axis())


class ConeDrive(LeafSystem):
    """The tail direction on a (tilted) cone, u(phi) = R (-cos a, -sin a sin phi, -sin a cos phi),
    R = Rz(tilt_yaw) Ry(-tilt_pitch), converted to the joint angles (psi, q) and their first two
    time derivatives (:func:`~drake_tail.model.spatial_kinematics.shape_trajectory_from_direction`).

    Ports: ``phi`` (in: [phi, phidot, phiddot], e.g. a TrajectorySource of a quintic time
    scaling), ``desired_shape`` (out: [psi, q, psidot, qdot, psiddot, qddot]).
    Numeric parameter 0: [cone_angle a, tilt_pitch, tilt_yaw] [rad].
    """

    def __init__(self, cone_angle: float, *, tilt_pitch: float = 0.0, tilt_yaw: float = 0.0):
        super().__init__()
        self.set_name("cone_drive")
        self.geometry_index = self.DeclareNumericParameter(
            BasicVector([cone_angle, tilt_pitch, tilt_yaw]))
        self.phi_input = self.DeclareVectorInputPort("phi", 3)
        self.desired_shape_output = self.DeclareVectorOutputPort(
            "desired_shape", 6, self.CalcDesiredShape)

    def CalcDesiredShape(self, context, output):
        a, tilt_pitch, tilt_yaw = context.get_numeric_parameter(self.geometry_index).value()
        phi, phidot, phiddot = self.phi_input.Eval(context)
        u, du, ddu = sk.cone_direction(a, phi, tilt_pitch=tilt_pitch, tilt_yaw=tilt_yaw, order=2)
        output.SetFromVector(sk.shape_trajectory_from_direction(
            u, du * phidot, ddu * phidot ** 2 + du * phiddot))


class _PlantDynamics(LeafSystem):
    """Shared: ``plant_state`` input and M, c, B of the plant at that state."""

    def __init__(self, plant):
        super().__init__()
        self._plant = plant
        self._scratch = plant.CreateDefaultContext()
        self._B = plant.MakeActuationMatrix()
        self.plant_state_input = self.DeclareVectorInputPort(
            "plant_state", plant.num_multibody_states())

    def _dynamics(self, x):
        plant, ctx = self._plant, self._scratch
        plant.SetPositionsAndVelocities(ctx, x)
        M = plant.CalcMassMatrix(ctx)
        c = plant.CalcBiasTerm(ctx) - plant.CalcGravityGeneralizedForces(ctx)
        return M, c


class ShapeTrackingController(_PlantDynamics):
    """Computed-torque tracking of the appendage's joint angles (the planar eq. 17 generalized):
    with M vdot + c = B tau partitioned into base (b, unactuated) and shape (s) rows,

        vdot_b = -M_bb^-1 (M_bs a_s + c_b),  tau = M_sb vdot_b + M_ss a_s + c_s,
        a_s = sddot_d + kv (sdot_d - sdot) + kp (s_d - s),

    so the shape follows its plan exactly from a matching initial state, whatever the body does.

    Ports: ``plant_state``, ``desired_shape`` (in: [s_d, sdot_d, sddot_d]), ``shape_torque`` (out).
    Numeric parameter 0: [kp [1/s^2], kv [1/s]].
    """

    def __init__(self, plant, shape_position_indices, shape_velocity_indices, *, kp: float,
                 kv: float):
        super().__init__(plant)
        self.set_name("shape_tracking_controller")
        self._vs = np.asarray(shape_velocity_indices, dtype=int)
        self._qs = np.asarray(shape_position_indices, dtype=int)
        n = len(self._vs)
        self._vb = np.array([k for k in range(plant.num_velocities()) if k not in set(self._vs)])
        # Index grids and the (constant) actuation-to-joint map, built once: the Calc callback
        # runs at every derivative evaluation.
        self._bb, self._bs = np.ix_(self._vb, self._vb), np.ix_(self._vb, self._vs)
        self._sb, self._ss = np.ix_(self._vs, self._vb), np.ix_(self._vs, self._vs)
        self._joint_to_actuation = np.linalg.inv(self._B[self._vs, :])
        self.gains_index = self.DeclareNumericParameter(BasicVector([kp, kv]))
        self.desired_shape_input = self.DeclareVectorInputPort("desired_shape", 3 * n)
        self.torque_output = self.DeclareVectorOutputPort("shape_torque", n, self.CalcTorque)

    def CalcTorque(self, context, output):
        x = self.plant_state_input.Eval(context)
        n = len(self._vs)
        desired = self.desired_shape_input.Eval(context)
        kp, kv = context.get_numeric_parameter(self.gains_index).value()
        nq = self._plant.num_positions()
        s, sdot = x[self._qs], x[nq + self._vs]
        a_s = desired[2 * n:] + kv * (desired[n:2 * n] - sdot) + kp * (desired[:n] - s)
        M, c = self._dynamics(x)
        vdot_b = -np.linalg.solve(M[self._bb], M[self._bs] @ a_s + c[self._vb])
        tau_gen = M[self._sb] @ vdot_b + M[self._ss] @ a_s + c[self._vs]
        output.SetFromVector(self._joint_to_actuation @ tau_gen)


class So3WheelController(LeafSystem):
    """Full attitude control on SO(3) with three reaction wheels (geometric tracking controller,
    Lee, Leok & McClamroch 2010, with feedback linearization of the body + wheels dynamics).

    Plan: R_d(t) = Exp(theta(t) k) R_0 (rotation by theta about the fixed world axis k), so
    omega_d = R_0^T k thetadot and alphadot_d = R_0^T k thetaddot in the desired body frame.
    Errors e_R = vee(R_d^T R - R^T R_d) / 2, e_w = omega - R^T R_d omega_d; commanded body
    acceleration omegadot = -kR e_R - kw e_w - [omega]x R^T R_d omega_d + R^T R_d alpha_d.
    Body + wheels (zero or any momentum H_B = I_lock omega + Iw w, w the wheel rates):
    I_lock omegadot + Iw wdot + omega x H_B = 0 and, with a geared motor's reflected inertia
    Jr = N^2 J_m on each wheel joint (Drake's rotor model: Jr on the joint's diagonal of M only),
    Iw (omegadot + wdot) + Jr wdot = tau give

        tau = -(I_lock - Iw 1) omegadot - omega x H_B - (Jr / Iw) (I_lock omegadot + omega x H_B)

    (Jr = 0: the ideal actuator). This model is written out, not the plant's mass matrix, so it
    must be given Jr (``reflected_inertia``); the rotor adds nothing to H_B.

    Ports: ``plant_state``, ``plan`` (in: [theta, thetadot, thetaddot], e.g. a TrajectorySource of
    :func:`drake_tail.model.trajectories.quintic`), ``wheel_torque`` (out, [N m], wheels x, y, z).
    Numeric parameters: 0 [kR, kw]; 1 the axis k (unit, world); 2 R_0 as [qw, qx, qy, qz];
    3 the model [I_lock (row-major 9), Iw, Jr].
    """

    def __init__(self, *, state_size: int, wheel_velocity_indices, num_positions: int,
                 locked_inertia, Iw: float, axis, R0=None, kR: float, kw: float,
                 reflected_inertia: float = 0.0):
        super().__init__()
        self.set_name("so3_wheel_controller")
        self._wv = num_positions + np.asarray(wheel_velocity_indices, dtype=int)
        self._nq = num_positions
        R0 = RotationMatrix() if R0 is None else RotationMatrix(R0)
        q0 = R0.ToQuaternion()
        axis = np.asarray(axis, dtype=float)
        norm = np.linalg.norm(axis)
        self.gains_index = self.DeclareNumericParameter(BasicVector([kR, kw]))
        self.axis_index = self.DeclareNumericParameter(
            BasicVector(axis / norm if norm > 0 else np.array([1.0, 0.0, 0.0])))
        self.start_index = self.DeclareNumericParameter(
            BasicVector([q0.w(), q0.x(), q0.y(), q0.z()]))
        self.model_index = self.DeclareNumericParameter(
            BasicVector(np.concatenate([np.asarray(locked_inertia, float).ravel(),
                                        [Iw, reflected_inertia]])))
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", state_size)
        self.plan_input = self.DeclareVectorInputPort("plan", 3)
        self.torque_output = self.DeclareVectorOutputPort("wheel_torque", 3, self.CalcTorque)
        self.attitude_error_output = self.DeclareVectorOutputPort(
            "attitude_error", 3, self.CalcAttitudeError)

    def _desired(self, context):
        k = context.get_numeric_parameter(self.axis_index).value()
        qw, qx, qy, qz = context.get_numeric_parameter(self.start_index).value()
        R0 = RotationMatrix(Quaternion(np.array([qw, qx, qy, qz]))).matrix()
        theta, thetadot, thetaddot = self.plan_input.Eval(context)
        Rd = RotationMatrix(AngleAxis(theta, k)).matrix() @ R0
        kb = R0.T @ k
        return Rd, kb * thetadot, kb * thetaddot

    def CalcAttitudeError(self, context, output):
        """Rotation vector of R_d^T R (body frame) [rad]."""
        x = self.plant_state_input.Eval(context)
        Rd, _, _ = self._desired(context)
        output.SetFromVector(_vee_log(Rd.T @ rotation_from_state(x)))

    def CalcTorque(self, context, output):
        x = self.plant_state_input.Eval(context)
        R = rotation_from_state(x)
        omega = R.T @ x[self._nq:self._nq + 3]
        w = x[self._wv]
        kR, kw = context.get_numeric_parameter(self.gains_index).value()
        model = context.get_numeric_parameter(self.model_index).value()
        I_lock, Iw, Jr = model[:9].reshape(3, 3), model[9], model[10]
        Rd, omega_d, alpha_d = self._desired(context)
        E = Rd.T @ R
        e_R = 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
        Rt_Rd = R.T @ Rd
        omega_d_body = Rt_Rd @ omega_d
        e_w = omega - omega_d_body
        omegadot = (-kR * e_R - kw * e_w - np.cross(omega, omega_d_body) + Rt_Rd @ alpha_d)
        H = I_lock @ omega + Iw * w
        body = I_lock @ omegadot + np.cross(omega, H)  # = -Iw wdot
        output.SetFromVector(Iw * omegadot - (1.0 + Jr / Iw) * body)


def desired_pitch_yaw(pitch, pitchdot, pitchddot, yaw, yawdot, yawddot):
    """R_d = Rz(yaw) Ry(-pitch) (pitch > 0 nose-up) and its body-frame angular velocity and
    acceleration: omega_d = Ry(pitch) e_z yawdot - e_y pitchdot,
    alpha_d = Ry(pitch) (e_z yawddot + e_x yawdot pitchdot) - e_y pitchddot."""
    Ry = sk.rot_y(pitch)
    Rd = sk.rot_z(yaw) @ sk.rot_y(-pitch)
    ex, ey, ez = np.eye(3)
    omega_d = Ry @ ez * yawdot - ey * pitchdot
    alpha_d = Ry @ (ez * yawddot + ex * yawdot * pitchdot) - ey * pitchddot
    return Rd, omega_d, alpha_d


class PitchYawController(_PlantDynamics):
    """Body pitch and yaw by the 2-DOF tail: the planar body-angle controller (eq. 19)
    generalized by task-space feedback linearization on the plant's dynamics.

    Desired attitude R_d = Rz(yaw_d) Ry(-pitch_d) (no roll command); e = log(R_d^T R) (rotation
    vector, body frame), e_w = omega - R^T R_d omega_d; the commanded body acceleration
    omegadot* = -kp e - kv e_w - [omega]x R^T R_d omega_d + R^T R_d alpha_d is imposed on its body
    y and z components: with vdot = M^-1 (B tau - c) and omegadot_B = R^T wdot_W,

        S M^-1 B tau = omegadot*_{y,z} - S (-M^-1 c),   S = rows y, z of R^T (angular rows),

    a 2 x 2 solve. In the x-z plane (yaw 0, no roll) this is exactly eq. (19): e_y = theta_d -
    theta, the y-row torque is D* thetaddot_cmd + C* and the yaw torque is 0 by symmetry.

    Ports: ``plant_state``, ``pitch_plan`` and ``yaw_plan`` (in: [angle, rate, acceleration],
    e.g. TrajectorySources of quintics),
    ``tail_torque`` (out, [N m]: tail_yaw, tail_pitch). Numeric parameter 0: [kp, kv].
    """

    def __init__(self, plant, *, kp: float, kv: float):
        super().__init__(plant)
        self.set_name("pitch_yaw_controller")
        self.gains_index = self.DeclareNumericParameter(BasicVector([kp, kv]))
        self.pitch_plan_input = self.DeclareVectorInputPort("pitch_plan", 3)
        self.yaw_plan_input = self.DeclareVectorInputPort("yaw_plan", 3)
        self.torque_output = self.DeclareVectorOutputPort("tail_torque", 2, self.CalcTorque)

    def CalcTorque(self, context, output):
        x = self.plant_state_input.Eval(context)
        kp, kv = context.get_numeric_parameter(self.gains_index).value()
        nq = self._plant.num_positions()
        R = rotation_from_state(x)
        omega = R.T @ x[nq:nq + 3]
        Rd, omega_d, alpha_d = desired_pitch_yaw(*self.pitch_plan_input.Eval(context),
                                                 *self.yaw_plan_input.Eval(context))
        Rt_Rd = R.T @ Rd
        e = _vee_log(Rd.T @ R)
        omega_d_body = Rt_Rd @ omega_d
        e_w = omega - omega_d_body
        command = -kp * e - kv * e_w - np.cross(omega, omega_d_body) + Rt_Rd @ alpha_d
        M, c = self._dynamics(x)
        S = R.T[1:3, :]
        Minv_B = np.linalg.solve(M, self._B)[:3]
        Minv_c = np.linalg.solve(M, c)[:3]
        output.SetFromVector(np.linalg.solve(S @ Minv_B, command[1:3] + S @ Minv_c))


class SpatialMomentumMonitor(LeafSystem):
    """Drake's read-outs of one spatial template: input ``plant_state``; output ``momentum`` =
    [angular momentum about the system CoM in W (3) [kg m^2/s], system CoM in W (3) [m]]."""

    def __init__(self, model):
        super().__init__()
        self.set_name("spatial_momentum_monitor")
        self._model = model
        self._scratch = model.plant.CreateDefaultContext()
        self.plant_state_input = self.DeclareVectorInputPort(
            "plant_state", model.plant.num_multibody_states())
        self.momentum_output = self.DeclareVectorOutputPort("momentum", 6, self.CalcMomentum)

    def CalcMomentum(self, context, output):
        self._model.plant.SetPositionsAndVelocities(self._scratch,
                                                    self.plant_state_input.Eval(context))
        output.SetFromVector(np.concatenate([self._model.angular_momentum(self._scratch),
                                             self._model.com_position(self._scratch)]))
