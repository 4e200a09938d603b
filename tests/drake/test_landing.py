"""The planar quadruped's landing on Drake's discrete SAP plant, against independent truths:
statics (weight and moment balance), the closed-form static penetration of a point contact,
a flight with no ground, conservation of angular momentum in flight, the time step's
convergence, and the energy balance with the actuators' work."""

import dataclasses
import math

import numpy as np
import pytest
from pydrake.geometry import AddContactMaterial, ProximityProperties, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_tail.analysis.landing_study import robot_with
from drake_tail.drake.flight import simulate_flight
from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.drake.legged import landing as landing_module
from drake_tail.drake.legged.landing import simulate_landing
from drake_tail.drake.legged.plant import ContactSettings, add_ground, make_legged_plant
from drake_tail.drake.legged.result import LANDING_CAUSES
from drake_tail.drake.legged.scenario import LandingScenario, default_plant_config
from drake_tail.drake.legged.systems import GroundClearance, LegTargets
from drake_tail.io.robot_file import shipped_robot
from drake_tail.model.legs import LEG_JOINTS, LegPose, LegsSpec

G = 9.81
FLIGHT = dict(phase=None, body_rate=0.0, time_of_flight=0.3)


@pytest.fixture(scope="module")
def robot():
    return shipped_robot("paper_tail")


@pytest.fixture(scope="module")
def level_landing(robot):
    return simulate_landing(robot=robot, **FLIGHT)


def _point_contacts(plant, context):
    results = plant.get_contact_results_output_port().Eval(context)
    return [results.point_pair_contact_info(i) for i in range(results.num_point_pair_contacts())]


def _stand(robot, config) -> tuple:
    """``(plant, context, model)``: ``robot`` on a plant of ``config`` standing 1 s in its
    landing pose under the legs' PD, the tail straight up (clear of the ground, held by its
    own weight: the hinge locked)."""
    legs = robot.legs_model()
    builder = DiagramBuilder()
    plant, _, model = make_legged_plant(robot.params(), legs, appendage="tail",
                                        plant_config=config, contact=ContactSettings(),
                                        builder=builder)
    pose = np.array(legs.landing_pose)
    builder.Connect(builder.AddSystem(ConstantVectorSource(np.concatenate([pose, np.zeros(4)])))
                    .get_output_port(), plant.get_desired_state_input_port(model.legs_instance))
    builder.Connect(builder.AddSystem(ConstantVectorSource([0.0])).get_output_port(),
                    plant.get_actuation_input_port(model.template_instance))
    simulator = Simulator(builder.Build())
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    model.set_legs(context, pose)
    model.template.set_state(context, theta=0.0, q=-math.pi / 2,
                             z=legs.standing_height() + 0.002)
    model.template.hinge_joint.Lock(context)
    simulator.AdvanceTo(1.0)
    return plant, context, model


def test_standing_still_feet_carry_the_weight(robot):
    """Standing in the landing pose, the feet's normal forces sum to the robot's weight
    (m0 + m1 + the legs, from the robot file) within 0.5 %, and their moments about the CoM
    balance (statics, with the contact points Drake reports)."""
    legs, params = robot.legs_model(), robot.params()
    plant, context, _ = _stand(robot, default_plant_config())
    mass = params.m0 + params.m1 + 2 * (legs.m_thigh + legs.m_shank)
    assert plant.CalcTotalMass(context) == pytest.approx(mass, rel=1e-12)
    infos = _point_contacts(plant, context)
    assert len(infos) == 2  # the two feet, nothing else
    normal = sum(-info.contact_force()[2] for info in infos)
    assert normal == pytest.approx(mass * G, rel=5e-3)
    com = plant.CalcCenterOfMassPositionInWorld(context)
    moment = 0.0  # about the CoM, y component of r x F with F the force on the robot
    for info in infos:
        force, arm = -info.contact_force(), info.contact_point() - com
        moment += arm[2] * force[0] - arm[0] * force[2]
    assert abs(moment) < 5e-3 * mass * G * legs.hip_spacing


def test_standing_still_on_hydroelastic_feet_carries_the_weight(robot):
    """With the hydroelastic option (``hydroelastic_with_fallback``) the robot's geometry is
    compliant hydroelastic: standing in the landing pose, Drake reports two hydroelastic contact
    surfaces (the feet on the rigid ground) and no point contact, and their normal forces sum to
    the robot's weight within 0.5 % (statics). A point-contact plant builds no hydroelastic
    representation: its contacts are point pairs."""
    config = default_plant_config()
    config.contact_model = "hydroelastic_with_fallback"
    plant, context, model = _stand(robot, config)
    results = plant.get_contact_results_output_port().Eval(context)
    assert results.num_point_pair_contacts() == 0
    assert results.num_hydroelastic_contacts() == 2
    normal = 0.0
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        force = info.F_Ac_W().translational()[2]  # on the body of geometry M
        normal += -force if info.contact_surface().id_M() == model.ground else force
    mass = plant.CalcTotalMass(context)
    assert normal == pytest.approx(mass * G, rel=5e-3)


def test_dropped_rigid_body_rests_with_small_penetration():
    """A 45 kg sphere dropped on the ground rests with a penetration below 1 mm at the default
    step, equal to the point contact's static m g / k (closed form) within 2 %."""
    contact = ContactSettings()
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(default_plant_config(), builder)
    mass, radius = 45.0, 0.05
    ball = plant.AddRigidBody("ball", SpatialInertia.SolidSphereWithMass(mass, radius))
    props = ProximityProperties()
    AddContactMaterial(dissipation=contact.dissipation, point_stiffness=contact.point_stiffness,
                       friction=CoulombFriction(contact.mu, contact.mu), properties=props)
    plant.RegisterCollisionGeometry(ball, RigidTransform(), Sphere(radius), "ball", props)
    add_ground(plant, contact)
    plant.Finalize()
    simulator = Simulator(builder.Build())
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetFreeBodyPose(context, ball, RigidTransform([0.0, 0.0, radius + 0.05]))
    simulator.AdvanceTo(1.5)
    (info,) = _point_contacts(plant, context)
    depth = info.point_pair().depth
    # two springs in series: the ground's and the ball's stiffness (both contact.point_stiffness)
    expected = mass * G / (contact.point_stiffness / 2)
    assert depth < 1e-3
    assert depth == pytest.approx(expected, rel=0.02)


def test_level_landing_succeeds_upright_and_symmetric(level_landing):
    """Zero lift-off error, legs at the landing pose: it lands, upright, both feet down within
    2 ms of each other, and at the end the feet carry the weight (0.5 %) with balanced moments
    about the CoM."""
    r = level_landing
    s = r.summary()
    assert s["success"], s["failure_causes"]
    assert abs(s["final_pitch"]) < math.radians(1.0)
    assert abs(s["final_pitch_rate"]) < 0.05
    assert sorted(s["contact_order"]) == ["front_foot", "hind_foot"]
    touch = [r.time[np.argmax(r.contact[:, k] > 0)] for k in (0, 3)]
    assert abs(touch[0] - touch[1]) <= 2e-3 + 1e-12
    assert s["final_normal_force"] == pytest.approx(s["weight"], rel=0.03)  # still rocking
    # Newton: the feet's vertical impulse from contact to the end = M (dv_z) + M g T
    k = r.contact_index()
    dt = r.time[1] - r.time[0]
    impulse = np.sum(r.contact[k:, 1] + r.contact[k:, 4]) * dt
    v = np.diff(r.com[:, 1]) / dt  # v[k - 1]: the step into the first contact
    expected = r.robot_mass * (v[-1] - v[k - 1] + G * (r.time[-1] - r.time[k - 1]))
    assert impulse == pytest.approx(expected, rel=5e-3)
    c = r.contact[-1]
    com = r.com[-1]
    moment = 0.0
    for normal, tangential, x, z in ((c[1], c[2], c[12], c[13]), (c[4], c[5], c[14], c[15])):
        moment += (z - com[1]) * tangential - (x - com[0]) * normal
    assert abs(moment) < 5e-3 * s["weight"] * 0.64  # hip spacing of the default legs [m]
    assert set(s["failure_causes"]) <= set(LANDING_CAUSES)


def test_flight_up_to_contact_equals_the_flight_without_ground(robot):
    """Up to the first contact the landing is the flight phase: the same robot flown with no
    ground logs the same states (bitwise: the same continuous integration) up to the step before
    the contact, the CoM follows the parabola (to RK3's error at accuracy 1e-4: 1e-8 m), and
    a foot touches first, between the last flight row and the first stance row."""
    inputs = dict(FLIGHT, liftoff_rate_offset=-0.2)
    short = LandingScenario(settle_time=0.05)
    landed = simulate_landing(robot=robot, scenario=short, **inputs)
    flown = simulate_landing(robot=robot, ground=False, scenario=short, **inputs)
    assert flown.first_contact_time is None
    k = landed.contact_index()
    assert k > 100
    assert np.array_equal(landed.time[:k], flown.time[:k])
    assert np.array_equal(landed.theta[:k], flown.theta[:k])
    assert np.array_equal(landed.q[:k], flown.q[:k])
    t = landed.time[:k]
    v0 = (landed.com[1, 1] - landed.com[0, 1]) / (t[1] - t[0]) + G * t[1] / 2
    parabola = landed.com[0, 1] + v0 * t - G * t ** 2 / 2
    assert np.max(np.abs(landed.com[:k, 1] - parabola)) < 1e-8
    assert landed.contact_order()[0] in ("front_foot", "hind_foot")
    assert landed.time[k - 1] < landed.first_contact_time <= landed.time[k]


def _massless_legs(robot):
    """``robot`` on legs of 1e-6 kg per link held in their landing pose throughout (PD gains
    soft enough for such light links): the legged plant is then the template's body and
    appendage to ~1e-7."""
    pose = LegPose(-30.0, 60.0, -30.0, 60.0)
    legs = LegsSpec(m_thigh=1e-6, m_shank=1e-6, kp=1e-3, kd=1e-5, flight_pose=pose,
                    landing_pose=pose)
    return dataclasses.replace(robot, legs=legs).validate()


def test_touchdown_pitch_equals_the_flight_phase(robot):
    """The landing's pitch at the witnessed first contact equals the flight phase's
    (:func:`simulate_flight` of the template: another URDF plant, without legs, on RK5 at
    1e-10) at the same instant (its touchdown height the landing's CoM height at contact) within
    1e-6 rad, for a nose-down and a nose-up lift-off error (the tail sweeping ~60 deg, clear of
    its stops); the hinge within 1e-5 rad. The legs weigh 1e-6 kg, so the two robots differ by
    ~1e-7."""
    light = _massless_legs(robot)
    for offset in (-0.2, 0.2):
        inputs = dict(phase=None, body_rate=0.0, vz=G * 0.3 / 2, q0=0.0,
                      liftoff_rate_offset=offset)
        landed = simulate_landing(robot=light, scenario=LandingScenario(settle_time=0.02),
                                  **inputs)
        td = landed.touchdown_state
        assert td is not None and np.max(np.abs(landed.qdot)) > 2.0
        assert np.max(np.abs(landed.q[:landed.contact_index()])) < math.radians(95)
        flown = simulate_flight(FlightScenario.from_robot(
            robot, com_height=float(landed.com[0, 1]), touchdown_height=td["com_height"],
            **inputs))
        assert flown.touchdown_time == pytest.approx(td["time"], abs=1e-8)
        assert abs(flown.touchdown_state["theta"] - td["pitch"]) < 1e-6
        assert abs(flown.touchdown_state["q"] - td["hinge"]) < 1e-5


def test_flight_conserves_angular_momentum_about_the_com(robot):
    """Up to the first contact (its witnessed state included) the angular momentum about the
    CoM keeps its lift-off value within 1e-6 of the flight's momentum scale (the continuous
    flight: RK3's error at accuracy 1e-4, measured <= 1.4e-7): the tail spun past 40 rad/s (on
    Drake's discrete 1 ms step it drifted 1.4 % of it), the wheel of the same inertia, and the
    lump, each with the legs swinging to the landing pose."""
    short = LandingScenario(settle_time=0.02)
    inputs = dict(FLIGHT, liftoff_rate_offset=-0.5)
    tail = simulate_landing(robot=robot, scenario=short, **inputs)
    assert np.max(np.abs(tail.qdot[:tail.contact_index()])) > 40.0
    wheel = simulate_landing(robot=robot_with(robot, "wheel"), appendage="wheel", scenario=short,
                             **inputs)
    assert np.max(np.abs(wheel.qdot[:wheel.contact_index()])) > 10.0
    lump = simulate_landing(robot=robot, appendage="none", scenario=short, **inputs)
    for r in (tail, wheel, lump):
        assert r.touchdown_state is not None
        k = r.contact_index()
        assert np.ptp(r.leg_q[:k, 0]) > 0.2  # the hips swung
        assert r.momentum_drift_flight <= 1e-6 * r.momentum_scale
        assert abs(r.touchdown_state["momentum"] - r.momentum[0]) <= 1e-6 * r.momentum_scale


def test_nose_down_rate_error_without_appendage_is_a_body_strike(robot):
    """A large nose-down lift-off rate error (-6 rad/s over a 0.3 s flight: ~100 deg) with no
    appendage ends in a body strike."""
    r = simulate_landing(robot=robot, appendage="none", liftoff_rate_offset=-6.0, **FLIGHT)
    assert "body_strike" in r.failure_causes()
    assert not r.success()


def test_energy_never_exceeds_touchdown_value_plus_actuator_work(level_landing, robot):
    """After the first contact the mechanical energy never exceeds its value at contact plus
    the work of every actuator (legs and hinge) since: contact only takes energy away."""
    for r in (level_landing, simulate_landing(robot=robot, appendage="none",
                                              liftoff_rate_offset=-2.0, **FLIGHT)):
        k = r.contact_index()
        excess = (r.energy[k:] - r.energy[k]) - (r.actuator_work[k:] - r.actuator_work[k])
        scale = 0.5 * r.robot_mass * (G * r.flight_time / 2) ** 2  # touchdown kinetic energy
        assert np.max(excess) <= 1e-3 * scale
        assert r.energy_excess() <= 1e-3 * scale


def test_verdicts_converge_in_the_time_step(robot):
    """A seeded set of landings at the default step and at a quarter of it: the same verdicts
    and the settled pitch within 0.5 deg."""
    cases = [dict(appendage=None, liftoff_rate_offset=0.0),
             dict(appendage="none", liftoff_rate_offset=-6.0)]
    fine = default_plant_config()
    fine.time_step = default_plant_config().time_step / 4
    for case in cases:
        coarse = simulate_landing(robot=robot, **FLIGHT, **case)
        small = simulate_landing(robot=robot, scenario=LandingScenario(plant=fine), **FLIGHT,
                                 **case)
        assert coarse.failure_causes() == small.failure_causes()
        if coarse.success():
            assert abs(coarse.theta[-1] - small.theta[-1]) < math.radians(0.5)


def test_leg_torques_logged_and_limited(level_landing):
    """The applied leg torques are Drake's (net actuation after the clamp): never beyond the
    URDF effort limits."""
    r = level_landing
    assert r.leg_torque.shape[1] == len(LEG_JOINTS)
    for k in range(len(LEG_JOINTS)):
        assert np.max(np.abs(r.leg_torque[:, k])) <= r.torque_limits[k] * (1 + 1e-9)


def test_world_leg_policy_turns_the_hips_by_the_measured_pitch():
    """The ``world`` leg policy's targets are the nominal's with the hips turned by minus the
    body's pitch and rate (knees unchanged); the ``body`` policy's are the nominal itself."""
    state_size, pitch, rate = 10, 2, 7
    nominal = np.arange(1.0, 9.0)
    x = np.zeros(state_size)
    x[pitch], x[rate] = 0.3, -2.0
    for policy, hips, rates in (("world", (0.7, 2.7), (7.0, 9.0)),
                                ("body", (1.0, 3.0), (5.0, 7.0))):
        system = LegTargets(state_size=state_size, pitch_index=pitch, pitch_rate_index=rate,
                            policy=policy)
        context = system.CreateDefaultContext()
        system.nominal_input.FixValue(context, nominal)
        system.plant_state_input.FixValue(context, x)
        desired = system.desired_output.Eval(context)
        assert desired[[0, 2]] == pytest.approx(hips)
        assert desired[[1, 3]] == pytest.approx((2.0, 4.0))
        assert desired[[4, 6]] == pytest.approx(rates)


def test_stabilize_stance_policy_settles_pitch_closer_than_hold(robot):
    """The stance policy ``stabilize`` (the flight's pitch controller kept on in stance) settles
    the body pitch closer to the touchdown target (0) than ``hold`` (the hinge held at its
    first-contact angle) on the wheel after a +1 rad/s lift-off error: measured 0.32 vs 0.59 deg
    0.5 s after contact; the hold brakes the spinning wheel into the body at contact."""
    wheel = robot_with(robot, "wheel")
    final = {}
    for policy in ("hold", "stabilize"):
        r = simulate_landing(robot=wheel, appendage="wheel",
                             scenario=LandingScenario(stance_policy=policy),
                             liftoff_rate_offset=1.0, **FLIGHT)
        assert r.success(), r.failure_causes()
        assert r.summary()["stance_policy"] == policy
        final[policy] = abs(r.theta[-1])
    assert final["stabilize"] < 0.75 * final["hold"]


def test_reused_diagrams_give_the_same_landing(robot):
    """A process keeps a landing's two Diagrams for the next landing of the same structure (a
    study's): a landing flown on them after another one (another plan, controller model and
    lift-off error) equals the same landing on freshly built Diagrams, bit for bit."""
    short = LandingScenario(settle_time=0.05)

    def land(offset, scale):
        return simulate_landing(robot=robot, scenario=short, liftoff_rate_offset=offset,
                                controller_params=lambda p: p.replace(m1=p.m1 * scale),
                                **FLIGHT)

    landing_module.clear_diagram_cache()
    fresh = land(0.3, 1.1)
    land(-0.4, 0.9)
    again = land(0.3, 1.1)
    assert len(landing_module._DIAGRAMS) == 1
    for name in ("time", "theta", "q", "contact", "leg_torque", "hinge_torque"):
        assert np.array_equal(getattr(fresh, name), getattr(again, name)), name
    assert fresh.touchdown_state == again.touchdown_state


def test_ground_clearance_of_the_geometry_free_flight_plant(robot):
    """The flight plant carries no collision geometry (its derivatives never query it); its
    :class:`GroundClearance`, built from the stance plant's geometry on the flight plant's body
    poses, equals minus the deepest penetration Drake's SceneGraph reports between the stance
    plant's robot geometries and the ground (exact for spheres and boxes on a half-space) at
    seeded random states that penetrate, within 1e-9 m (rounding), and is positive where
    SceneGraph reports no penetration."""
    legs, params = robot.legs_model(), robot.params()
    flight_config = landing_module.flight_plant_config(default_plant_config())
    flight_builder, stance_builder = DiagramBuilder(), DiagramBuilder()
    flight, _, flight_model = make_legged_plant(
        params, legs, appendage="tail", plant_config=flight_config, contact=ContactSettings(),
        builder=flight_builder, ground=False, collision=False)
    stance, scene, stance_model = make_legged_plant(
        params, legs, appendage="tail", plant_config=default_plant_config(),
        contact=ContactSettings(), builder=stance_builder)
    assert flight.num_collision_geometries() == 0 and stance.num_collision_geometries() == 5
    clearance = flight_builder.AddSystem(GroundClearance(
        plant=stance, inspector=scene.model_inspector(),
        geometries=list(stance_model.geometry_roles), poses_plant=flight))
    flight_builder.Connect(flight.get_body_poses_output_port(), clearance.body_poses_input)
    flight_diagram, stance_diagram = flight_builder.Build(), stance_builder.Build()
    flight_root, stance_root = (flight_diagram.CreateDefaultContext(),
                                stance_diagram.CreateDefaultContext())
    flight_context = flight.GetMyMutableContextFromRoot(flight_root)
    stance_context = stance.GetMyMutableContextFromRoot(stance_root)
    query = stance.get_geometry_query_input_port().Eval(stance_context)
    rng = np.random.default_rng(11)
    subsystem = clearance.GetMyContextFromRoot(flight_root)
    penetrating = 0
    for _ in range(40):
        x = np.zeros(flight.num_multibody_states())
        x[:flight.num_positions()] = rng.uniform(-1.0, 1.0, flight.num_positions())
        x[1] = rng.uniform(0.0, 1.2)  # the base height
        flight.SetPositionsAndVelocities(flight_context, x)
        stance.SetPositionsAndVelocities(stance_context, x)
        query = stance.get_geometry_query_input_port().Eval(stance_context)
        depths = [pair.depth for pair in query.ComputePointPairPenetration()
                  if stance_model.ground in (pair.id_A, pair.id_B)]
        if depths:
            penetrating += 1
            assert abs(clearance.clearance(subsystem) + max(depths)) < 1e-9
        else:
            assert clearance.clearance(subsystem) > 0.0
    assert 8 <= penetrating <= 32, penetrating  # both branches are exercised
