"""Cone loops of the 2-DOF tail on the Drake plant against an independent integration of the
zero-momentum constraint on SO(3) (scipy), path-only dependence, momentum conservation, and the
small-loop limit net rotation -> curvature x area."""

import itertools
import math

import numpy as np
import pytest
from pydrake.polynomial import Polynomial
from pydrake.trajectories import PiecewisePolynomial
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from drake_tail.drake.spatial_sim import simulate_cone
from drake_tail.model import spatial_kinematics as sk
from drake_tail.model.params import ParameterError
from drake_tail.model.spatial_params import paper_spatial_tail
from drake_tail.model.trajectories import quintic_coefficients
from drake_tail.symbolic.connection import curvature_at, derive_connection

PARAMS = paper_spatial_tail()


def cone_shape(a, phi):
    """(psi, q) and d(psi, q)/dphi of u = (-cos a, -sin a sin phi, -sin a cos phi), written out
    from u = (-cos psi cos q, -sin psi, -cos psi sin q): sin psi = sin a sin phi,
    tan q = tan a cos phi."""
    psi = math.asin(math.sin(a) * math.sin(phi))
    q = math.atan2(math.sin(a) * math.cos(phi), math.cos(a))
    dpsi = math.sin(a) * math.cos(phi) / math.cos(psi)
    dq = -math.cos(a) * math.sin(a) * math.sin(phi) / (math.cos(a) ** 2
                                                      + (math.sin(a) * math.cos(phi)) ** 2)
    return psi, q, dpsi, dq


def independent_net_rotation(a, cycles=1.0):
    """R(2 pi n) of R' = R [omega]x, omega = -I_lock^-1 A (psi', q') (numpy formulas), R(0) = 1,
    as a rotation vector (scipy)."""
    def rhs(phi, y):
        psi, q, dpsi, dq = cone_shape(a, phi)
        omega = -np.linalg.solve(sk.locked_inertia(PARAMS, psi, q),
                                 sk.momentum_map(PARAMS, psi, q) @ [dpsi, dq])
        return (y.reshape(3, 3) @ sk.skew(omega)).ravel()

    sol = solve_ivp(rhs, (0, 2 * math.pi * cycles), np.eye(3).ravel(), method="DOP853",
                    rtol=1e-12, atol=1e-14)
    return Rotation.from_matrix(sol.y[:, -1].reshape(3, 3)).as_rotvec()


@pytest.mark.parametrize("cone_deg", [15, 30, 45, 60])
def test_cone_net_rotation_matches_independent_integration(cone_deg):
    a = math.radians(cone_deg)
    result = simulate_cone(params=PARAMS, cone_angle=a, cycles=1, period=1.0)
    summary = result.summary()
    expected = independent_net_rotation(a)
    np.testing.assert_allclose(summary["net_rotation_vector"], expected, rtol=0, atol=1e-6)
    assert summary["momentum_drift"] < 1e-8  # kg m^2/s, from exactly zero
    assert summary["final_tail_direction_error"] < 1e-8  # the tail is back where it started
    assert expected[0] > 0.05  # a real rotation, mostly roll


def test_net_rotation_depends_on_the_path_only():
    """Two loops with a 0.5 s quintic each vs a 2-segment time scaling (0 -> 1.3 rad in 0.2 s,
    then on to 4 pi in 1.45 s, each rest-to-rest): the same net rotation to 1e-8 rad (the
    geometric phase does not depend on the timing, so short loops check it as well as long
    ones)."""
    a = math.radians(40)
    first = simulate_cone(params=PARAMS, cone_angle=a, cycles=2, period=0.5)
    polys = [Polynomial(quintic_coefficients(0.0, 1.3, 0.2)),
             Polynomial(quintic_coefficients(1.3, 4 * math.pi, 1.45))]
    scaling = PiecewisePolynomial(polys, [0.0, 0.2, 1.65])
    second = simulate_cone(params=PARAMS, cone_angle=a, cycles=2, period=0.825,
                           phi_trajectory=scaling)
    diff = np.subtract(first.summary()["net_rotation_vector"],
                       second.summary()["net_rotation_vector"])
    assert np.linalg.norm(diff) < 1e-8
    # n loops = the loop's holonomy n times (same axis, n times the angle)
    one = independent_net_rotation(a)
    np.testing.assert_allclose(first.summary()["net_rotation_vector"], 2 * one, atol=1e-6)


def test_small_loops_rotate_by_curvature_times_area():
    """|net rotation| / |F(0, 0) x signed area| -> 1 as the cone shrinks (area in the (psi, q)
    plane by quadrature of (psi q' - q psi') / 2; the cone runs clockwise there, area < 0)."""
    F = curvature_at(derive_connection(PARAMS), 0.0, 0.0)
    errors = []
    for a in (0.2, 0.1, 0.05, 0.025):
        phis = np.linspace(0, 2 * math.pi, 4001)
        rows = np.array([cone_shape(a, phi) for phi in phis])
        integrand = 0.5 * (rows[:, 0] * rows[:, 3] - rows[:, 1] * rows[:, 2])
        area = np.trapezoid(integrand, phis)
        assert area < 0
        predicted = F * area
        rotation = independent_net_rotation(a)
        ratio = np.linalg.norm(rotation) / np.linalg.norm(predicted)
        errors.append(abs(ratio - 1.0))
        assert np.linalg.norm(rotation - predicted) <= 2 * a * np.linalg.norm(predicted)
    assert all(e2 < e1 for e1, e2 in itertools.pairwise(errors)), errors
    assert errors[-1] < 1e-3, errors
    # and on the Drake plant for the smallest but one
    plant = simulate_cone(params=PARAMS, cone_angle=0.05, cycles=1, period=1.0)
    rotation = np.asarray(plant.summary()["net_rotation_vector"])
    phis = np.linspace(0, 2 * math.pi, 4001)
    rows = np.array([cone_shape(0.05, phi) for phi in phis])
    area = np.trapezoid(0.5 * (rows[:, 0] * rows[:, 3] - rows[:, 1] * rows[:, 2]), phis)
    assert abs(np.linalg.norm(rotation) / np.linalg.norm(F * area) - 1) < 1e-2


@pytest.mark.parametrize("kwargs, field", [
    ({"cone_angle": math.radians(89.0)}, "cone_angle"),
    ({"cone_angle": math.radians(60.0), "tilt_yaw": math.radians(30.0)}, "tilt_yaw"),
    ({"cycles": 0.0}, "cycles"),
    ({"period": -1.0}, "period"),
])
def test_bad_cone_requests_name_the_field(kwargs, field):
    with pytest.raises(ParameterError) as info:
        simulate_cone(params=PARAMS, **kwargs)
    assert str(info.value).startswith(field)
