"""The full 12-joint robot's landing in 3D (the example quadruped of urdf/quadruped.urdf with
its 1 kg tail) on Drake's discrete SAP plant, against independent truths: statics (the weight
from the URDF's own <mass> elements), the flight of ``flight --plant full`` (an independent
wiring of the same loop), the time step's convergence, and the verdict's causes."""

import dataclasses
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.drake.legged.result import LANDING_CAUSES
from drake_tail.drake.legged.scenario import LandingScenario, default_plant_config
from drake_tail.drake.legged.systems import CONTACT_COLUMNS, contact_columns
from drake_tail.drake.robot_model.full_flight import simulate_full_flight
from drake_tail.drake.robot_model.full_landing import simulate_full_landing
from drake_tail.drake.robot_model.landing_plant import build_landing_plant, stand
from drake_tail.io.model_import import model_file, prepare_model
from drake_tail.io.robot_file import shipped_robot

G = 9.81
#: A short hop (2.8 cm of CoM rise) with the tail raised 60 deg: the example robot's 25 N m
#: joints and its 15 N m hinge stay inside their limits (from 0.3 s flights they clip).
HOP = dict(phase=None, body_rate=0.0, time_of_flight=0.15, q0=math.radians(-60))


@pytest.fixture(scope="module")
def robot():
    return shipped_robot("quadruped")


@pytest.fixture(scope="module")
def source(robot):
    return prepare_model(model_file(robot.model.path),
                         package_paths=dict(robot.model.package_paths))


@pytest.fixture(scope="module")
def level(robot, source):
    return simulate_full_landing(robot=robot, source=source, **HOP)


def _urdf_mass(source) -> float:
    """The model's mass summed from its URDF <mass> elements (not Drake's)."""
    root = ET.parse(source.filename).getroot()
    return sum(float(m.get("value")) for m in root.iter("mass"))


def test_contact_columns_default_is_the_planar_layout():
    assert contact_columns() == CONTACT_COLUMNS
    cols = contact_columns(("a_foot", "b_foot", "body", "appendage"), ("a_foot", "b_foot"), "xyz")
    assert cols[-1] == "max_depth" and cols[12:15] == ("a_foot_x", "a_foot_y", "a_foot_z")


def test_standing_still_feet_carry_the_weight(robot, source):
    """Standing level on its four feet in the landing pose (legs under the plant's PD, the
    tail locked straight up): the feet's normal forces sum to the weight, the URDF's 13.2 kg
    plus the 1 kg tail, within 0.5 %; only the four feet touch."""
    s = LandingScenario()
    fs = FlightScenario.from_robot(robot, phase=None, body_rate=0.0, time_of_flight=0.15,
                                   q0=-math.pi / 2, vx=0.0).resolved()
    builder = DiagramBuilder()
    lp = build_landing_plant(robot=robot, source=source, appendage="tail", scenario=s, fs=fs,
                             builder=builder)
    full, plant = lp.full, lp.full.plant
    names = [a.joint().name() for a in full.leg_actuators]
    pose = {n: robot.model.landing_pose.get(n, full.pose[n]) for n in names}
    desired = np.concatenate([[pose[n] for n in names], np.zeros(len(names))])
    builder.Connect(builder.AddSystem(ConstantVectorSource(desired)).get_output_port(),
                    plant.get_desired_state_input_port(full.model))
    for instance in (full.model, full.appendage_model):
        zeros = np.zeros(plant.num_actuated_dofs(instance))
        builder.Connect(builder.AddSystem(ConstantVectorSource(zeros)).get_output_port(),
                        plant.get_actuation_input_port(instance))
    simulator = Simulator(builder.Build())
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    stand(lp, context, pose, -math.pi / 2)
    full.hinge_joint.Lock(context)
    simulator.AdvanceTo(2.0)  # the stance's slow rocking: 0.46 % at 0.5 s, 0.02 % at 2 s
    mass = _urdf_mass(source) + robot.params().m1
    assert mass == pytest.approx(14.2, abs=1e-9)
    results = plant.get_contact_results_output_port().Eval(context)
    infos = [results.point_pair_contact_info(i) for i in range(results.num_point_pair_contacts())]
    assert len(infos) == 4
    assert {lp.roles[i.point_pair().id_A] if i.point_pair().id_A in lp.roles
            else lp.roles[i.point_pair().id_B] for i in infos} == set(lp.feet)
    normal = sum(abs(info.contact_force()[2]) for info in infos)
    assert normal == pytest.approx(mass * G, rel=5e-3)


def test_level_landing_succeeds_upright(level):
    """Zero lift-off error: the four feet land, no strike, upright (pitch and roll well within
    1 deg), and at the end the feet carry the weight within 3 % (still rocking)."""
    r = level.result
    s = r.summary()
    assert s["success"], s["failure_causes"]
    assert sorted(s["contact_order"]) == sorted(r.feet) and len(r.feet) == 4
    assert abs(s["final_pitch"]) < math.radians(1.0)
    assert abs(s["final_roll"]) < 1e-6  # the model is symmetric about its x-z plane
    assert s["final_normal_force"] == pytest.approx(s["weight"], rel=0.03)
    assert s["weight"] == pytest.approx(14.2 * G, rel=1e-12)
    assert s["peak_joint_torque"] <= 25.0
    assert set(s["failure_causes"]) <= set(LANDING_CAUSES)


def test_stabilize_stance_policy_lands_the_hop(robot, source):
    """The planar landing's second stance policy (the flight controller kept on) on the full
    robot: the level hop lands too."""
    r = simulate_full_landing(robot=robot, source=source,
                              scenario=LandingScenario(stance_policy="stabilize",
                                                       settle_time=0.2), **HOP).result
    assert r.success(), r.failure_causes()
    assert r.summary()["stance_policy"] == "stabilize"


def test_nose_down_rate_error_without_appendage_is_a_body_strike(robot, source):
    """-6 rad/s nose-down at lift-off over a 0.3 s flight (~100 deg) with the tail's mass a
    lump on the hinge: the trunk strikes the ground."""
    r = simulate_full_landing(robot=robot, source=source, appendage="none", phase=None,
                              body_rate=0.0, time_of_flight=0.3,
                              liftoff_rate_offset=-6.0).result
    assert "body_strike" in r.failure_causes() and not r.success()


def test_up_to_contact_the_landing_is_the_full_robots_flight(robot, source):
    """Until the first contact the landing is ``flight --plant full`` (a separate wiring of the
    same plant and loop), here correcting an 8 deg pitch error and a 0.5 rad/s rate error:

    * the landing pose equal to the flight pose and the flight at the landing's 1 ms step: the
      same touchdown pitch within 1e-9 rad (measured 0: the same discrete computation) after
      the loop turned the body 0.14 rad;
    * against ``flight --plant full`` at its own 0.1 ms step: within 2e-3 rad (the discrete
      step's first-order error; measured 3.6e-4 rad);
    * with the legs moving to the landing pose: within 1e-3 rad of the flight with the legs
      held (the legs' own effect; measured 1.5e-4 rad);
    * the landing with a ground equals the one without, to the bit, before the contact."""
    still = dataclasses.replace(robot, model=dataclasses.replace(
        robot.model, landing_pose=dict(robot.model.flight_pose)))
    case = dict(HOP, theta0=math.radians(8.0), touchdown_pitch=0.0, liftoff_rate_offset=0.5)
    landing = simulate_full_landing(robot=still, source=source, ground=False, **case)
    r, m = landing.result, landing.mount_angle
    fields = dict(case, vx=0.0, com_height=r.com[0, 1], theta0=case["theta0"] + m,
                  touchdown_pitch=m)
    flight = simulate_full_flight(still, source, legs="pd", time_step=1e-3, **fields)
    t_td = flight.full.touchdown_time
    k = int(np.argmin(np.abs(r.time - t_td)))
    assert abs(r.time[k] - t_td) < 1e-9
    td = flight.full.touchdown_state["theta"]
    assert abs(landing.template_pitch[0] - landing.template_pitch[k]) > 0.1
    assert landing.template_pitch[k] == pytest.approx(td, abs=1e-9)
    default_step = simulate_full_flight(still, source, legs="pd", **fields)
    assert default_step.full.scenario.params == flight.full.scenario.params
    assert abs(landing.template_pitch[k] - default_step.full.touchdown_state["theta"]) < 2e-3
    moving = simulate_full_landing(robot=robot, source=source, ground=False, **case)
    assert abs(moving.template_pitch[k] - td) < 1e-3
    grounded = simulate_full_landing(robot=robot, source=source, **case)
    c = grounded.result.contact_index()
    assert c is not None and c > 0.9 * k
    np.testing.assert_array_equal(grounded.template_pitch[:c], moving.template_pitch[:c])


@pytest.mark.parametrize("case", [
    dict(HOP),
    dict(HOP, noise=0.002, seed=4, liftoff_rate_offset=0.5),
    dict(HOP, noise=0.002, seed=5, liftoff_rate_offset=-1.0),
    dict(phase=None, body_rate=0.0, time_of_flight=0.3, appendage="none",
         liftoff_rate_offset=-6.0)])
def test_verdicts_converge_in_the_time_step(robot, source, case):
    """Landings at the default 1 ms step and at a quarter of it (two with seeded 2 mrad angle
    noise): the same verdicts (measured: none, bounce + motor, motor, body strike + roll +
    height + joint torque), and the settled pitch within 0.5 deg (measured <= 0.041 deg)."""
    fine = default_plant_config()
    fine.time_step /= 4
    coarse = simulate_full_landing(robot=robot, source=source, **case).result
    small = simulate_full_landing(robot=robot, source=source,
                                  scenario=LandingScenario(plant=fine), **case).result
    assert coarse.failure_causes() == small.failure_causes()
    if "body_strike" not in coarse.failure_causes():
        assert abs(coarse.theta[-1] - small.theta[-1]) < math.radians(0.5)


def test_flight_conserves_angular_momentum_about_the_com_to_first_order(robot, source):
    """With no ground the angular momentum about the system CoM (Drake's, every body) is
    conserved up to the discrete step's first-order drift: within 0.5 % of the flight's
    momentum scale at 1 ms (measured 0.10 %, the tail and the legs swinging) and 3x smaller
    at a quarter of the step (measured 3.9x)."""
    case = dict(HOP, theta0=math.radians(8.0), touchdown_pitch=0.0, liftoff_rate_offset=0.5)
    fine = default_plant_config()
    fine.time_step /= 4
    coarse = simulate_full_landing(robot=robot, source=source, ground=False, **case).result
    small = simulate_full_landing(robot=robot, source=source, ground=False,
                                  scenario=LandingScenario(plant=fine), **case).result
    assert coarse.first_contact_time is None and abs(coarse.momentum[0]) > 0.4
    assert coarse.momentum_drift_flight < 5e-3 * coarse.momentum_scale
    assert small.momentum_drift_flight < coarse.momentum_drift_flight / 3


def test_energy_never_exceeds_touchdown_value_plus_actuator_work(level, robot, source):
    """After the first contact the mechanical energy (Drake's kinetic + potential) never
    exceeds its value at contact plus every actuator's work since (legs and hinge): contact
    only takes energy away."""
    other = simulate_full_landing(robot=robot, source=source, appendage="none", phase=None,
                                  body_rate=0.0, time_of_flight=0.3,
                                  liftoff_rate_offset=-2.0).result
    for r in (level.result, other):
        k = r.contact_index()
        assert k is not None
        excess = (r.energy[k:] - r.energy[k]) - (r.actuator_work[k:] - r.actuator_work[k])
        scale = 0.5 * r.robot_mass * (G * r.flight_time / 2) ** 2  # touchdown kinetic energy
        assert np.max(excess) <= 1e-3 * scale
        assert np.min(excess) < -0.1 * scale  # the landing dissipated energy
