"""The full multibody robot (the example quadruped with its tail attached at the mount).

Independent truths:
* legs welded at the flight pose and the mount on the sagittal plane of a model symmetric about
  it: the robot is exactly the two-body template, so its touchdown pitch equals the template's
  flight within 1e-6 rad (both integrate with RK5 at accuracy 1e-10; they agree to ~1e-15);
* under gravity alone (no torque, every joint passive, a 3D tumble and random joint rates) the
  angular momentum about the system CoM is conserved to the integrator's accuracy: < 1e-8
  kg m^2/s over 0.2 s against a momentum of ~0.5 kg m^2/s (measured ~1e-11);
* with the legs held by implicit PD the difference to the template is reported (nonzero, small).
"""

import math

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.systems.analysis import Simulator

from drake_tail.drake.diagrams import default_simulator_config
from drake_tail.drake.robot_model.full_flight import set_liftoff_state, simulate_full_flight
from drake_tail.drake.robot_model.full_plant import build_full_plant
from drake_tail.drake.robot_model.parse import RobotModelError
from drake_tail.drake.robot_model.template_view import template_state
from drake_tail.io.model_import import model_file, prepare_model
from drake_tail.io.robot_file import shipped_robot
from drake_tail.model.robot_design import EstimatorSpec

FLIGHT = dict(time_of_flight=0.15, body_rate=0.0, theta0=math.radians(15),
              touchdown_pitch=0.0, q0=math.radians(-30))


@pytest.fixture(scope="module")
def quadruped():
    robot = shipped_robot("quadruped")
    return robot, prepare_model(model_file(robot.model.path))


def test_welded_legs_fly_as_the_template(quadruped):
    """With a lift-off body rate (h0 != 0) and forward speed, so the momentum bookkeeping of the
    lift-off state is checked too."""
    robot, source = quadruped
    flight = simulate_full_flight(robot, source, legs="weld", **{**FLIGHT, "body_rate": 0.5,
                                                                 "vx": 2.0})
    full, template = flight.full, flight.template
    assert full.h0 == pytest.approx(template.h0, rel=1e-12) and template.h0 > 0.4
    assert abs(full.touchdown_state["theta"] - template.touchdown_state["theta"]) < 1e-6
    assert abs(full.touchdown_state["thetadot"] - template.touchdown_state["thetadot"]) < 1e-6
    assert abs(full.touchdown_state["q"] - template.touchdown_state["q"]) < 1e-6
    assert full.peak_torque == pytest.approx(template.peak_torque, rel=1e-6)
    summary = flight.summary()
    assert summary["plant"] == "full" and summary["legs"] == "weld"
    assert abs(summary["template_error"]["touchdown_pitch"]) < 1e-6
    # the template pitch is the base pitch + the mount angle
    base = summary["full_robot"]["touchdown_base_pitch"]
    assert base == pytest.approx(summary["touchdown_pitch"] - flight.robot.mount_angle)


def test_pd_legs_report_the_difference(quadruped):
    robot, source = quadruped
    flight = simulate_full_flight(robot, source, legs="pd", **FLIGHT)
    summary = flight.summary()
    error = summary["template_error"]["touchdown_pitch"]
    assert error != 0.0 and abs(error) < 0.01  # reported; the stiff legs barely move
    assert summary["full_robot"]["leg_deviation"] > 0
    assert summary["full_robot"]["peak_leg_torque"] > 0
    assert summary["full_robot"]["time_step"] == pytest.approx(1e-4)
    assert {"template", "template_error", "full_robot", "warnings", "units"} <= set(summary)


def test_momentum_is_conserved_under_gravity_alone(quadruped):
    robot, source = quadruped
    full = build_full_plant(source, robot.params(), mount=robot.model.mount,
                            pose=robot.model.flight_pose, legs="free", motor=robot.motor_model())
    plant = full.plant
    simulator = Simulator(plant)
    simulator_config = default_simulator_config()
    simulator.get_mutable_integrator().set_target_accuracy(simulator_config.accuracy)
    context = simulator.get_mutable_context()
    rng = np.random.default_rng(20261221)
    rates = {name: float(rng.uniform(-3, 3)) for name in full.pose}
    set_liftoff_state(full, context, theta0=0.2, q0=-0.5, body_rate=2.0, com_height=0.5,
                      com_velocity=(1.0, 0.0, 1.5), joint_rates=rates)
    V = plant.EvalBodySpatialVelocityInWorld(context, full.root)
    plant.SetFreeBodySpatialVelocity(context, full.root, SpatialVelocity(
        V.rotational() + np.array([0.7, 0.0, -0.4]), V.translational()))
    v = plant.GetVelocities(context)
    v[full.hinge_joint.velocity_start()] = 4.0
    plant.SetVelocities(context, v)
    for instance in (full.model, full.appendage_model):
        nu = plant.num_actuated_dofs(instance)
        if nu:
            plant.get_actuation_input_port(instance).FixValue(context, np.zeros(nu))
    instances = [full.model, full.appendage_model]

    def momentum():
        com = plant.CalcCenterOfMassPositionInWorld(context, instances)
        return plant.CalcSpatialMomentumInWorldAboutPoint(context, instances, com).rotational()

    h0 = momentum()
    q_start = plant.GetPositions(context).copy()
    simulator.AdvanceTo(0.2)
    drift = np.linalg.norm(momentum() - h0)
    assert np.linalg.norm(h0) > 0.3
    assert np.max(np.abs(plant.GetPositions(context)[7:] - q_start[7:])) > 0.1  # legs moved
    assert drift < 1e-8, drift


def test_template_view_reads_pitch_and_rates(quadruped):
    robot, source = quadruped
    full = build_full_plant(source, robot.params(), mount=robot.model.mount,
                            pose=robot.model.flight_pose, legs="weld")
    context = full.plant.CreateDefaultContext()
    set_liftoff_state(full, context, theta0=0.3, q0=0.4, body_rate=-1.5, com_height=1.0)
    x = template_state(full.plant.GetPositionsAndVelocities(context), full.template_indices(),
                       full.R_RL @ full.R_LT)
    assert x[2] == pytest.approx(0.3, abs=1e-12) and x[6] == pytest.approx(-1.5, abs=1e-12)
    assert x[3] == pytest.approx(0.4, abs=1e-12)
    R_WB = full.plant.EvalBodyPoseInWorld(context, full.base).rotation()
    # Drake's pitch (about +y) of the base is nose-down positive: base pitch = 0.3 - mount angle
    pitch = RollPitchYaw(RotationMatrix(R_WB.matrix())).pitch_angle()
    assert -pitch == pytest.approx(0.3 - full.mount_angle, abs=1e-12)


def test_a_robot_without_model_section_is_refused():
    with pytest.raises(RobotModelError, match="model: section"):
        simulate_full_flight(shipped_robot("tail_12kg"), None)


@pytest.mark.parametrize("kind", ["lowpass", "kalman"])
def test_the_estimator_drops_into_the_full_robots_loop(quadruped, kind):
    """The filter reads the full robot through the same chain as the template's: with the legs
    welded the two flights still agree (touchdown pitch within 1e-6 rad), and the filter acts
    (the flight differs from the one without it by far more than that)."""
    robot, source = quadruped
    loop = dict(FLIGHT, control_rate=500.0, noise=1e-3, seed=3)
    plain = simulate_full_flight(robot, source, legs="weld", **loop)
    flight = simulate_full_flight(robot, source, legs="weld", **loop,
                                  estimator=EstimatorSpec(type=kind, cutoff_hz=40.0))
    full, template = flight.full.touchdown_state, flight.template.touchdown_state
    assert abs(full["theta"] - template["theta"]) < 1e-6
    assert abs(full["q"] - template["q"]) < 1e-6
    assert abs(full["theta"] - plain.full.touchdown_state["theta"]) > 1e-5
