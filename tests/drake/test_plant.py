"""The URDF MultibodyPlant against the hand-derived reduced model (paper eqs. 1-3).

Independent truths: dynamics.py is written from the corrected eq. (2) by hand; the plant is built
by Drake from the URDF with the CoM translation as free coordinates. Eliminating the translation
(the CoM moves under gravity alone), both must give the same theta-ddot and q-ddot.
"""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Sine

from drake_tail.drake.plant import (
    ModelError,
    add_template,
    make_plant,
    resolve_package_url,
    urdf_text,
)
from drake_tail.model import dynamics
from drake_tail.model.params import paper_tail, paper_wheel
from tests.conftest import random_params


def test_package_url_resolves_to_shipped_files():
    for appendage in ("tail", "wheel"):
        name = "tail" if appendage == "tail" else "reaction_wheel"
        path = resolve_package_url(f"package://drake_tail/{name}.urdf")
        assert path.is_file()


def test_plant_matches_reduced_model_at_random_states(rng):
    """>= 20 random designs x >= 100 random states: accelerations to 1e-10 relative, Drake's
    momentum about the system CoM equals eq. (3) to 1e-12 relative (both are exact formulas
    evaluated in double precision; the margins leave room for ~1e3 ulps of rounding)."""
    n_designs, n_states = 24, 100
    kinds = set()
    for _ in range(n_designs):
        p = random_params(rng)
        kinds.add((p.appendage, p.r == 0, p.I1 == 0))
        plant, model, _ = make_plant(p, gravity=True)
        context = plant.CreateDefaultContext()
        for _ in range(n_states):
            theta, q = rng.uniform(-np.pi, np.pi, 2)
            thetadot, qdot = rng.uniform(-10, 10, 2)
            tau = rng.uniform(-50, 50)
            model.set_state(context, theta=theta, q=q, thetadot=thetadot, qdot=qdot,
                            x=rng.uniform(-1, 1), z=rng.uniform(-1, 1),
                            xdot=rng.uniform(-3, 3), zdot=rng.uniform(-3, 3))
            plant.get_actuation_input_port().FixValue(context, [tau])
            derivatives = plant.EvalTimeDerivatives(context).CopyToVector()
            vdot = derivatives[plant.num_positions():]
            thetaddot_ref, qddot_ref = dynamics.accelerations(p, q, thetadot, qdot, tau)
            scale = max(abs(thetaddot_ref), abs(qddot_ref), 1.0)
            assert abs(vdot[2] - thetaddot_ref) <= 1e-10 * scale
            assert abs(vdot[3] - qddot_ref) <= 1e-10 * scale
            h_drake = model.angular_momentum(context)
            h_ref = dynamics.angular_momentum(p, q, thetadot, qdot)
            assert abs(h_drake - h_ref) <= 1e-12 * max(abs(h_ref), p.M11(q) * abs(thetadot), 1.0)
    assert len(kinds) >= 6, kinds  # tails and wheels, r = 0 and r > 0, I1 = 0 and I1 > 0


def test_system_com_accelerates_with_gravity_only(rng):
    p = random_params(rng)
    plant, model, _ = make_plant(p)
    context = plant.CreateDefaultContext()
    model.set_state(context, theta=0.3, q=1.1, thetadot=2.0, qdot=-5.0)
    plant.get_actuation_input_port().FixValue(context, [17.0])
    # CoM acceleration = J_com vdot + Jdot v; check by finite differences of the CoM velocity.
    x0 = plant.GetPositionsAndVelocities(context).copy()
    xdot = plant.EvalTimeDerivatives(context).CopyToVector()
    h = 1e-6
    v_com = []
    for sign in (-1, 1):
        plant.SetPositionsAndVelocities(context, x0 + sign * h * xdot)
        v_com.append(model.com_velocity(context))
    a_com = (v_com[1] - v_com[0]) / (2 * h)
    assert np.allclose(a_com, [0.0, -9.81], atol=1e-5)  # central difference error O(h^2)


@pytest.mark.parametrize("appendage", ["tail", "wheel"])
def test_planar_coordinates_follow_conventions(appendage):
    p = paper_tail() if appendage == "tail" else paper_wheel()
    plant, model, _ = make_plant(p)
    context = plant.CreateDefaultContext()
    # x: forward along world +x.
    model.set_state(context, x=0.3)
    assert np.allclose(model.body.EvalPoseInWorld(context).translation(), [0.3, 0, 0])
    # z: up along world +z.
    model.set_state(context, z=0.2)
    assert np.allclose(model.body.EvalPoseInWorld(context).translation(), [0, 0, 0.2])
    # theta > 0: nose up (the body's +x axis gets a +z component).
    model.set_state(context, theta=0.25)
    nose = model.body.EvalPoseInWorld(context).rotation().matrix()[:, 0]
    assert np.allclose(nose, [np.cos(0.25), 0, np.sin(0.25)])
    assert model.body_angle(context) == pytest.approx(0.25)
    # Hinge r behind the body CoM; q = 0 straight back, q = +90 deg straight down.
    hinge_point = model.appendage_body.EvalPoseInWorld
    model.set_state(context, q=0.0)
    assert np.allclose(hinge_point(context).translation(), [-p.r, 0, 0])
    for q, direction in ((0.0, [-1, 0, 0]), (np.pi / 2, [0, 0, -1]), (-np.pi / 2, [0, 0, 1])):
        model.set_state(context, q=q)
        X = hinge_point(context)
        assert np.allclose(X.rotation().matrix() @ [-1, 0, 0], direction, atol=1e-12)
        com = plant.CalcCenterOfMassPositionInWorld(context, [model.model_instance])
        expected = p.m1 * (np.array([-p.r, 0, 0]) + p.l * np.array(direction)) / (p.m0 + p.m1)
        assert np.allclose(com, expected, atol=1e-12)
    # Rotating the whole body with the hinge fixed rotates the hinge with it (same sense).
    model.set_state(context, theta=0.4, q=0.3)
    R = hinge_point(context).rotation().matrix()
    assert np.allclose(R @ [1, 0, 0], [np.cos(0.7), 0, np.sin(0.7)])


def _simulate_sine(p, accuracy, t_final=1.0):
    builder = DiagramBuilder()
    plant, model, _ = make_plant(p, builder=builder)
    sine = builder.AddSystem(Sine(amplitude=3.0, frequency=7.0, phase=0.3, size=1))
    builder.Connect(sine.get_output_port(0), plant.get_actuation_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(accuracy)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    model.set_state_with_momentum(plant_context, theta=0.1, q=1.2, qdot=0.5, h0=0.8,
                                  com_velocity=(2.0, 3.0))
    h0 = model.angular_momentum(plant_context)
    com0 = model.com_position(plant_context)
    drift = 0.0
    t = 0.0
    while t < t_final:
        t = min(t + 0.05, t_final)
        simulator.AdvanceTo(t)
        drift = max(drift, abs(model.angular_momentum(plant_context) - h0))
    com = model.com_position(plant_context)
    expected = com0 + np.array([2.0, 3.0]) * t_final + np.array([0, -0.5 * 9.81 * t_final ** 2])
    return drift, com - expected, model.state(plant_context)


def test_momentum_conserved_and_com_parabola_tail():
    """Tail (h nonlinear in q): simulated with Drake's default RK3 at target accuracy 1e-6, the
    momentum about the system CoM drifts by < 1e-6 relative to h0 = 0.8; at 1e-10 by < 1e-9 and
    less than at 1e-6 (the drift scales with the integrator's error). The CoM follows the exact
    parabola to 1e-6 m."""
    drift_loose, _, _ = _simulate_sine(paper_tail(), 1e-6)
    drift_tight, com_err_tight, _ = _simulate_sine(paper_tail(), 1e-10)
    assert drift_loose < 1e-6 * 0.8
    assert drift_tight < 1e-9 * 0.8
    assert drift_tight < drift_loose
    assert np.abs(com_err_tight).max() < 1e-6


def test_momentum_conserved_wheel_to_roundoff():
    """Wheel (l = 0): M11 and M12 are constant, so h is a *linear* invariant of the velocities,
    which every Runge-Kutta method preserves exactly: the drift is round-off (< 1e-12) at any
    accuracy."""
    for accuracy in (1e-4, 1e-10):
        drift, com_err, _ = _simulate_sine(paper_wheel(), accuracy)
        assert drift < 1e-12
    assert np.abs(com_err).max() < 1e-6


def test_gravity_does_not_change_relative_motion():
    p = paper_tail()
    results = []
    for gravity in (True, False):
        builder = DiagramBuilder()
        plant, model, _ = make_plant(p, builder=builder, gravity=gravity)
        sine = builder.AddSystem(Sine(amplitude=3.0, frequency=7.0, phase=0.3, size=1))
        builder.Connect(sine.get_output_port(0), plant.get_actuation_input_port())
        diagram = builder.Build()
        simulator = Simulator(diagram)
        simulator.get_mutable_integrator().set_target_accuracy(1e-10)
        plant_context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
        model.set_state_with_momentum(plant_context, theta=0.1, q=1.2, qdot=0.5, h0=0.8)
        simulator.AdvanceTo(0.5)
        results.append(model.state(plant_context)[[2, 3, 6, 7]])
    assert np.allclose(results[0], results[1], atol=1e-7)


def test_torque_limit_is_written_and_clamped():
    p = paper_wheel()
    plant, model, _ = make_plant(p, torque_limit=2.5)
    assert model.applied_torque_limit() == 2.5
    context = plant.CreateDefaultContext()
    plant.get_actuation_input_port().FixValue(context, [40.0])
    assert plant.get_net_actuation_output_port().Eval(context)[0] == pytest.approx(2.5)
    with pytest.raises(ModelError, match="torque_limit"):
        urdf_text(p, torque_limit=-1.0)


def test_unreadable_urdf_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='body'>")
    with pytest.raises(ModelError, match="cannot read URDF"):
        urdf_text(paper_tail(), source=bad)
    other = tmp_path / "other.urdf"
    other.write_text("<robot name='x'><link name='body'/></robot>")
    with pytest.raises(ModelError, match="not a drake_tail model"):
        urdf_text(paper_tail(), source=other)
    with pytest.raises(ModelError, match="cannot read URDF"):
        urdf_text(paper_tail(), source=tmp_path / "missing.urdf")


def test_two_templates_in_one_plant():
    from pydrake.multibody.plant import MultibodyPlant
    plant = MultibodyPlant(0.0)
    a = add_template(plant, paper_tail(), model_name="tail")
    b = add_template(plant, paper_wheel(), model_name="wheel")
    plant.Finalize()
    context = plant.CreateDefaultContext()
    a.set_state(context, q=1.0, thetadot=1.0)
    b.set_state(context, q=-1.0, thetadot=-2.0, x=1.0)
    assert a.angular_momentum(context) == pytest.approx(paper_tail().M11(1.0))
    assert b.angular_momentum(context) == pytest.approx(-2.0 * paper_wheel().M11(-1.0))
