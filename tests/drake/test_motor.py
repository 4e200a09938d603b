"""The real actuator in the plant: reflected inertia, the motor's envelope, hinge stops.

Independent truths: the reflected inertia N^2 J_m written by hand into the reduced mass matrix
(the plant's translation eliminated by its Schur complement); the quintic's peak torque for a
wheel at r = 0 derived by hand from eq. (2) with the rotor term; the four-quadrant envelope
written out again here (not through model/actuator.py); the electrical power balance
u i = R i^2 + tau qdot; the hinge range as given.
"""

import math

import numpy as np
import pytest

from drake_tail.drake.diagrams import build_template_diagram
from drake_tail.drake.maneuver import simulate
from drake_tail.drake.plant import ModelError, make_plant, params_with_motor, set_design
from drake_tail.model.actuator import Motor
from drake_tail.model.params import ParameterError, TemplateParams
from drake_tail.model.robot_hardware import HINGE_RANGE_TOL, HingeRange
from tests.conftest import random_params


def _reduced_mass_matrix(plant, context):
    """The (theta, q) mass matrix with the base translation eliminated (Schur complement)."""
    M = plant.CalcMassMatrix(context)
    t, r = [0, 1], [2, 3]
    return M[np.ix_(r, r)] - M[np.ix_(r, t)] @ np.linalg.solve(M[np.ix_(t, t)], M[np.ix_(t, r)])


def test_plant_hinge_entry_includes_reflected_inertia(rng):
    """12 random designs x random motors x 20 states: the reduced hinge-hinge entry is
    I1 + mu l^2 + N^2 J_m and the others are unchanged (1e-12 relative, double-precision
    rounding of exact formulas); the same through set_design on a plant built without a rotor."""
    for _ in range(12):
        p = random_params(rng)
        motor = Motor(stall_torque=1.0, free_speed=500.0,
                      rotor_inertia=float(rng.uniform(1e-6, 1e-4)),
                      gear_ratio=float(rng.uniform(1.0, 50.0)))
        design = params_with_motor(p, motor)
        mu = p.m0 * p.m1 / (p.m0 + p.m1)
        m22 = p.I1 + mu * p.l ** 2 + motor.gear_ratio ** 2 * motor.rotor_inertia
        plant, model, _ = make_plant(design, motor=motor, gravity=False)
        other, other_model, _ = make_plant(p, motor=Motor(), gravity=False)
        context, other_context = plant.CreateDefaultContext(), other.CreateDefaultContext()
        set_design(other_model, other_context, design, motor)
        for _ in range(20):
            q = float(rng.uniform(-np.pi, np.pi))
            m12 = p.I1 + mu * (p.l ** 2 + p.r * p.l * math.cos(q))
            for mbp, ctx, mdl in ((plant, context, model), (other, other_context, other_model)):
                mdl.set_state(ctx, theta=float(rng.uniform(-1, 1)), q=q)
                M = _reduced_mass_matrix(mbp, ctx)
                assert M[1, 1] == pytest.approx(m22, rel=1e-12)
                assert M[0, 1] == pytest.approx(m12, rel=1e-12, abs=1e-14)
        assert design.M22 == pytest.approx(m22, rel=1e-14)


def test_params_jr_must_match_the_motor():
    p = TemplateParams.wheel(r=0.0)
    with pytest.raises(ModelError, match="reflected inertia"):
        make_plant(p.replace(Jr=1e-3), motor=Motor(rotor_inertia=1e-5, gear_ratio=2.0))


def test_wheel_quintic_peak_torque_with_reflected_inertia():
    """Wheel at r = 0: eq. (2) gives M11 = I0 + I1, M12 = I1, M22 = I1 + Jr, so with h = 0
    qddot = -(I0 + I1) / I1 thetaddot and tau = -(I0 + Jr (I0 + I1) / I1) thetaddot; the
    quintic's peak |thetaddot| is 10 dtheta / (sqrt 3 T^2). The motor is strong and fast enough
    not to clip. Tolerance 1e-5 relative: the logged samples (T / 2000 apart) straddle the peak
    (a quadratic maximum) and the controller tracks to ~1e-9 rad."""
    p = TemplateParams.wheel(m1=2.0, rho=0.25, r=0.0)
    motor = Motor(stall_torque=100.0, free_speed=1e5, rotor_inertia=2e-4, gear_ratio=20.0)
    T, dtheta = 0.2, math.radians(10.0)
    result = simulate(params=p, motor=motor, dtheta=dtheta, duration=T, log_period=T / 2000)
    Jr = 20.0 ** 2 * 2e-4
    I_eff = p.I0 + Jr * (p.I0 + p.I1) / p.I1
    expected = I_eff * 10.0 * dtheta / (math.sqrt(3.0) * T ** 2)
    summary = result.summary()
    assert summary["peak_torque"] == pytest.approx(expected, rel=1e-5)
    assert summary["peak_shaft_torque"] == pytest.approx(expected / 20.0, rel=1e-5)
    assert summary["reflected_inertia"] == pytest.approx(Jr, rel=1e-14)
    assert not summary["motor_envelope_exceeded"]
    assert abs(summary["final_body_angle_error"]) < 1e-7
    # Without the rotor term the same maneuver needs I0 thetaddot: the reflected inertia
    # (0.08 kg m^2 x 17) raises the torque by a factor I_eff / I0 = 1.68.
    assert I_eff / p.I0 > 1.5


def _envelope(stall, free, w, t):
    """The four-quadrant shaft envelope written out: |t| <= stall (1 - |w| / free) when t w >= 0
    (and never past the free speed), |t| <= stall when braking."""
    if t * w >= 0:
        return abs(t) <= max(stall * (1 - abs(w) / free), 0.0) * (1 + 1e-9) + 1e-12
    return abs(t) <= stall * (1 + 1e-9)


def test_applied_torque_never_leaves_the_envelope():
    """A 10 deg, 0.2 s wheel maneuver that asks for ~900 N m of a 5 N m / 6 rad/s (hinge) motor:
    the request is clipped, and every logged applied torque lies in the envelope at the logged
    hinge rate; the clipping is reported."""
    motor = Motor(stall_torque=0.5, free_speed=60.0, rotor_inertia=1e-5, gear_ratio=10.0)
    result = simulate(params=TemplateParams.wheel(m1=2.0, rho=0.25, r=0.4), motor=motor,
                      dtheta=math.radians(10.0), duration=0.2)
    shaft_torque = result.applied_torque / 10.0
    shaft_speed = 10.0 * result.qdot
    assert all(_envelope(0.5, 60.0, w, t) for w, t in zip(shaft_speed, shaft_torque))
    assert np.max(np.abs(result.commanded_torque)) > 100.0 * 5.0
    assert np.any(np.abs(result.commanded_torque - result.applied_torque) > 1.0)
    summary = result.summary()
    assert summary["motor_envelope_exceeded"]
    assert summary["peak_shaft_torque"] <= 0.5 * (1 + 1e-9)
    assert summary["peak_rotor_speed"] == pytest.approx(10.0 * np.max(np.abs(result.qdot)))


def test_electrical_power_balance_and_energy():
    """u i = R i^2 + tau_shaft w at every sample (power balance of the DC motor, 1e-9
    relative), and the energy is the integral of the positive electrical power."""
    motor = Motor(stall_torque=1.0, free_speed=600.0, rotor_inertia=1e-5, gear_ratio=15.0,
                  torque_constant=0.1, resistance=0.5, voltage=30.0, peak_current=10.0)
    p = TemplateParams.tail(m1=0.13, l=0.5, r=0.3, m0=12.0, I0=0.35)
    result = simulate(params=p, motor=motor, dtheta=math.radians(10.0), duration=0.25)
    i, power = result.motor_state[:, 4], result.motor_state[:, 6]
    assert np.allclose(i, result.applied_torque / 15.0 / 0.1, rtol=1e-12, atol=1e-12)
    balance = 0.5 * i ** 2 + result.applied_torque * result.qdot
    assert np.allclose(power, balance, rtol=1e-9, atol=1e-9)
    drawn = np.maximum(power, 0.0)
    energy = float(np.sum(0.5 * (drawn[1:] + drawn[:-1]) * np.diff(result.time)))
    assert result.summary()["energy"] == pytest.approx(energy, rel=1e-12)
    assert result.summary()["energy"] > 0


@pytest.mark.parametrize("enforce", [False, True])
def test_tail_commanded_past_its_stop(enforce):
    """A tail swept -250 deg from +90 deg through a -100 .. 100 deg range: without enforcement
    the motion leaves the range and is reported; with it (a discrete plant with joint limits)
    the hinge stays within HINGE_RANGE_TOL of the range and the stop is reported."""
    hinge = HingeRange(math.radians(-100.0), math.radians(100.0), enforce)
    p = TemplateParams.tail(m1=0.13, l=0.5, r=0.3, m0=12.0, I0=0.35)
    result = simulate(params=p, hinge=hinge, controller="tail-angle", q0=math.radians(90.0),
                      hinge_sweep=math.radians(-250.0), duration=0.3)
    summary = result.summary()
    if enforce:
        assert np.min(result.q) >= math.radians(-100.0) - HINGE_RANGE_TOL
        assert not summary["hinge_range_exceeded"]
        assert summary["hinge_stop_hit"]
        assert summary["hinge_range_enforced"]
    else:
        assert math.degrees(np.min(result.q)) == pytest.approx(-160.0, abs=1e-3)
        assert summary["hinge_range_exceeded"]
        assert not summary["hinge_stop_hit"]


def test_cached_diagram_runs_another_motor():
    """The per-process Diagram with a motor system gives the same numbers as a fresh build."""
    motor = Motor(stall_torque=0.8, free_speed=400.0, rotor_inertia=2e-5, gear_ratio=12.0)
    p = TemplateParams.tail(m1=0.13, l=0.5, r=0.3, m0=12.0, I0=0.35)
    fresh = simulate(params=p, motor=motor, duration=0.2)
    reused = simulate(params=p, motor=motor, duration=0.2, reuse=True)
    assert np.allclose(fresh.applied_torque, reused.applied_torque, rtol=1e-9, atol=1e-9)
    assert np.allclose(fresh.theta, reused.theta, rtol=1e-9, atol=1e-12)


def test_enforced_stops_need_a_discrete_plant():
    with pytest.raises(ModelError, match="time_step"):
        make_plant(TemplateParams.tail(), hinge=HingeRange(-1.0, 1.0, True), time_step=0.0)
    built = build_template_diagram(TemplateParams.tail(), controller="bang-bang",
                                   bang_bang_torque=1.0, duration=0.1,
                                   hinge=HingeRange(-1.0, 1.0, True))
    assert built.plant.time_step() > 0
    joint = built.model.hinge_joint
    assert joint.position_lower_limits()[0] == -1.0 and joint.position_upper_limits()[0] == 1.0


@pytest.mark.parametrize("value", [-1e-3, math.inf, math.nan])
def test_bad_reflected_inertia_names_the_field(value):
    with pytest.raises(ParameterError) as err:
        TemplateParams.tail(Jr=value)
    assert err.value.field == "Jr"
