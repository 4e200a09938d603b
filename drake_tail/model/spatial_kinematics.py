"""Spatial kinematics and the zero-momentum closed forms of the 3D templates (numpy only).

Shape s = (psi, q) of the 2-DOF tail (joints in series: ``tail_pitch`` q about the body's -y
axis, as the planar hinge, then ``tail_yaw`` psi about the pitch link's z axis): the tail's
rotation relative to the body is R_BT = Ry(-q) Rz(psi), and its direction (hinge -> tail CoM) in
the body frame is

    u(psi, q) = R_BT (-1, 0, 0) = (-cos psi cos q, -sin psi, -cos psi sin q),

singular (the two joint axes aligned with the tail) only at psi = +-90 deg (tail sideways).

With the body frame B at the body's CoM, the points of the system have positions x_i(s) in B
(body CoM 0, pitch link at the hinge p_H = (-r, 0, 0), tail CoM p_H + l u(s)); the system CoM is
c = sum m_i x_i / M. The angular momentum about the system CoM, in B, is

    H_B = I_lock(s) omega_B + A(s) sdot,
    I_lock = J0 + J1 + sum m_i ([x_i]^T [x_i]) - M [c]^T [c]   (the locked inertia about c),
    A(s)   = J1 W(s) + sum m_i [x_i] dx_i/ds - M [c] dc/ds,

with [x] the cross-product matrix, J0 = diag(Ix, Iy, Iz), J1 = I1 * identity and W(s) the map
from sdot to the tail's angular velocity relative to the body (columns e_z and -Rz(psi) e_y).
At zero momentum omega_B = -I_lock^-1 A sdot = A_conn(s) sdot: the mechanical connection
(Marsden, Montgomery & Ratiu; Kane & Scher 1969 for the falling cat).

For ``wheels3`` the shape is the three wheel angles, I_lock is constant and A = Iw * identity.
"""

import math

import numpy as np

from drake_tail.model.spatial_params import SpatialParams

__all__ = [
    "body_rate_zero_momentum",
    "cone_direction",
    "connection",
    "locked_inertia",
    "momentum_map",
    "quintic_peak_acceleration_factor",
    "relative_rate_map",
    "rot_x",
    "rot_y",
    "rot_z",
    "shape_from_direction",
    "shape_trajectory_from_direction",
    "skew",
    "tail_direction",
    "tail_direction_jacobian",
    "tail_points",
    "tail_rotation",
    "wheel_roll_peak_torque",
    "wheels_locked_inertia",
]


def skew(v) -> np.ndarray:
    """[v]x, the matrix with [v]x w = v x w."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rot_x(a) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def tail_rotation(psi: float, q: float) -> np.ndarray:
    """R_BT = Ry(-q) Rz(psi): pitch q about the body's -y axis, then yaw psi about the pitch
    link's z axis."""
    return rot_y(-q) @ rot_z(psi)


def tail_direction(psi: float, q: float) -> np.ndarray:
    """u = (-cos psi cos q, -sin psi, -cos psi sin q): the unit vector hinge -> tail CoM in B."""
    cp = math.cos(psi)
    return np.array([-cp * math.cos(q), -math.sin(psi), -cp * math.sin(q)])


def tail_direction_jacobian(psi: float, q: float) -> np.ndarray:
    """du/ds, columns d/dpsi and d/dq (3 x 2)."""
    cq, sq, cp, sp = math.cos(q), math.sin(q), math.cos(psi), math.sin(psi)
    return np.array([[sp * cq, cp * sq], [-cp, 0.0], [sp * sq, -cp * cq]])


def relative_rate_map(psi: float, q: float) -> np.ndarray:
    """W(s): the tail's angular velocity relative to the body, in B, is W sdot (3 x 2):
    psidot about the pitch link's z axis Ry(-q) e_z = (-sin q, 0, cos q) plus qdot about -e_y."""
    return np.array([[-math.sin(q), 0.0], [0.0, -1.0], [math.cos(q), 0.0]])


def tail_points(params: SpatialParams, psi: float, q: float):
    """``[(mass, x, dx/ds), ...]`` of the body CoM, the pitch link (at the hinge) and the tail CoM,
    positions in B [m], dx/ds 3 x 2 [m/rad]."""
    hinge = np.array([-params.r, 0.0, 0.0])
    zero = np.zeros((3, 2))
    return [(params.m0, np.zeros(3), zero),
            (params.link_mass, hinge, zero),
            (params.m1, hinge + params.l * tail_direction(psi, q),
             params.l * tail_direction_jacobian(psi, q))]


def _com_terms(points):
    total = sum(m for m, _, _ in points)
    c = sum(m * x for m, x, _ in points) / total
    dc = sum(m * dx for m, _, dx in points) / total
    return total, c, dc


def locked_inertia(params: SpatialParams, psi: float, q: float) -> np.ndarray:
    """I_lock(s): the inertia of the whole system frozen in shape s, about the system CoM, in B
    [kg m^2] (3 x 3)."""
    if params.appendage != "tail2":
        return wheels_locked_inertia(params)
    points = tail_points(params, psi, q)
    total, c, _ = _com_terms(points)
    inertia = np.diag(params.body_inertia) + params.I1 * np.eye(3)
    for m, x, _ in points:
        inertia += m * (x @ x * np.eye(3) - np.outer(x, x))
    return inertia - total * (c @ c * np.eye(3) - np.outer(c, c))


def momentum_map(params: SpatialParams, psi: float, q: float) -> np.ndarray:
    """A(s): angular momentum about the system CoM (in B) per unit shape rate at omega_B = 0
    [kg m^2] (3 x 2)."""
    points = tail_points(params, psi, q)
    total, c, dc = _com_terms(points)
    A = params.I1 * relative_rate_map(psi, q)
    for m, x, dx in points:
        A += m * skew(x) @ dx
    return A - total * skew(c) @ dc


def connection(params: SpatialParams, psi: float, q: float) -> np.ndarray:
    """The mechanical connection at zero momentum, omega_B = A_conn(s) sdot with
    A_conn = -I_lock^-1 A (3 x 2, [rad / rad])."""
    return -np.linalg.solve(locked_inertia(params, psi, q), momentum_map(params, psi, q))


def body_rate_zero_momentum(params: SpatialParams, psi, q, psidot, qdot) -> np.ndarray:
    """omega_B [rad/s] at zero angular momentum for the tail moving at (psidot, qdot)."""
    return connection(params, psi, q) @ np.array([psidot, qdot])


def wheels_locked_inertia(params: SpatialParams) -> np.ndarray:
    """I_lock of body + three wheels (thin discs: Iw about the spin axis, Iw / 2 transverse, mass
    mw each, centres at ``wheel_offset``) about the system CoM, in B [kg m^2]. Constant: the
    wheels spin about fixed axes through fixed points."""
    d = np.asarray(params.wheel_offset, dtype=float)
    wheels = 3 * np.diag([params.Iw / 2.0] * 3) + np.diag([params.Iw / 2.0] * 3)
    masses = 3 * params.mw
    total = params.m0 + masses
    c = masses * d / total
    inertia = np.diag(params.body_inertia) + wheels
    inertia += masses * (d @ d * np.eye(3) - np.outer(d, d))
    return inertia - total * (c @ c * np.eye(3) - np.outer(c, c))


# ------------------------------------------------------------------------- paths in shape space
def shape_from_direction(u) -> tuple:
    """(psi, q) with tail_direction(psi, q) = u/|u| and |psi| < 90 deg, for u off the gimbal
    singularity (u not along +-y)."""
    u = np.asarray(u, dtype=float)
    u = u / np.linalg.norm(u)
    psi = math.asin(max(-1.0, min(1.0, -u[1])))
    q = math.atan2(-u[2], -u[0])
    return psi, q


def shape_trajectory_from_direction(u, du, ddu) -> np.ndarray:
    """[psi, q, psidot, qdot, psiddot, qddot] from a unit direction u(t) and its first two time
    derivatives (inverting u = (-cos psi cos q, -sin psi, -cos psi sin q) for cos psi > 0)."""
    u, du, ddu = (np.asarray(v, dtype=float) for v in (u, du, ddu))
    psi, q = shape_from_direction(u)
    cp, sp = math.cos(psi), math.sin(psi)
    psidot = -du[1] / cp
    psiddot = (-ddu[1] + sp * psidot ** 2) / cp
    a, b = -u[0], -u[2]
    da, db = -du[0], -du[2]
    dda, ddb = -ddu[0], -ddu[2]
    den = a * a + b * b
    num = a * db - b * da
    qdot = num / den
    qddot = ((a * ddb - b * dda) * den - num * 2.0 * (a * da + b * db)) / den ** 2
    return np.array([psi, q, psidot, qdot, psiddot, qddot])


def cone_direction(cone_angle: float, phi: float, *, tilt_pitch: float = 0.0,
                   tilt_yaw: float = 0.0, order: int = 0):
    """The cone u(phi) = R (-cos a, -sin a sin phi, -sin a cos phi) about the tilted axis
    R (-1, 0, 0), R = Rz(tilt_yaw) Ry(-tilt_pitch) (tilt_pitch > 0 lowers the axis, like q).

    With ``order`` = 0 returns u; 1: (u, du/dphi); 2: (u, du/dphi, d2u/dphi2).
    """
    ca, sa, cp, sp = math.cos(cone_angle), math.sin(cone_angle), math.cos(phi), math.sin(phi)
    R = rot_z(tilt_yaw) @ rot_y(-tilt_pitch)
    u = R @ np.array([-ca, -sa * sp, -sa * cp])
    if order == 0:
        return u
    du = R @ np.array([0.0, -sa * cp, sa * sp])
    if order == 1:
        return u, du
    return u, du, R @ np.array([0.0, sa * sp, sa * cp])


# ------------------------------------------------------------------------- closed forms
def quintic_peak_acceleration_factor() -> float:
    """max |s''(u)| of s(u) = 10u^3 - 15u^4 + 6u^5 on [0, 1]: 10 / sqrt(3), at
    u = (3 -+ sqrt 3) / 6 (so a quintic of amplitude D in T peaks at 10 D / (sqrt 3 T^2))."""
    return 10.0 / math.sqrt(3.0)


def wheel_roll_peak_torque(params: SpatialParams, angle: float, duration: float) -> float:
    """Peak |tau_x| [N m] of a rest-to-rest quintic roll by ``angle`` [rad] in ``duration`` [s]
    with the wheels at the body CoM and the y, z wheels at rest.

    Zero momentum about x: (Ix + 2 Iw) omega_x + Iw w_x = 0 (body + its three wheels locked, plus
    the x wheel's relative spin); the x wheel's spin equation Iw (omegadot_x + wdot_x) = tau_x
    then gives tau_x = -(Ix + 2 Iw - Iw) omegadot_x = -(Ix + Iw) omegadot_x: the x wheel's own
    spin inertia does not count, the two transverse wheels' Iw / 2 each do."""
    return (params.Ix + params.Iw) * quintic_peak_acceleration_factor() * abs(angle) / duration ** 2
