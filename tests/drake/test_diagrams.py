"""One built Diagram, many designs (drake_tail.drake.diagrams): the design and the controller's
model (a numeric parameter) live in the Context and the plan in Drake's TrajectorySource
(UpdateTrajectory), so a Diagram built once and run with other values gives the numbers of a
freshly parsed URDF; the cached Diagrams are per thread."""

import math
import threading

import numpy as np
import pytest
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_tail.drake.controllers import gains_for_duration
from drake_tail.drake.diagrams import (
    build_template_diagram,
    cached_template_diagram,
    default_simulator_config,
    set_design,
    set_initial_state,
)
from drake_tail.drake.flight import simulate_flight
from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.drake.maneuver import collect_result, plan_maneuver, run_plan
from drake_tail.drake.plant import ModelError, make_plant
from drake_tail.drake.plant import set_design as set_plant_design
from drake_tail.model.params import paper_tail, paper_wheel
from tests.conftest import random_params

SERIES = ("time", "theta", "q", "thetadot", "qdot", "x", "z", "commanded_torque",
          "applied_torque", "momentum", "com", "desired")


def _random(rng, appendage):
    """The next design of the shared seeded population with this appendage (and no body-angle
    singularity, so every maneuver below can be flown)."""
    while True:
        p = random_params(rng)
        if p.appendage == appendage and not p.has_body_angle_singularity:
            return p


def _assert_same(a, b, tol=1e-12):
    for name in SERIES:
        x, y = getattr(a, name), getattr(b, name)
        if x is None:
            assert y is None
            continue
        assert x.shape == y.shape, name
        assert np.allclose(x, y, rtol=0.0, atol=tol), (name, np.max(np.abs(x - y)))


def test_set_design_matches_a_parsed_urdf(rng):
    """Mass matrix, momentum and CoM of a plant with the design written into its Context equal
    those of the URDF parsed with that design (seeded random designs and states)."""
    for appendage in ("tail", "wheel"):
        plant, model, _ = make_plant(paper_tail() if appendage == "tail" else paper_wheel())
        for _ in range(5):
            p = _random(rng, appendage)
            fresh_plant, fresh, _ = make_plant(p)
            reused_context = plant.CreateDefaultContext()
            set_plant_design(model, reused_context, p)
            fresh_context = fresh_plant.CreateDefaultContext()
            state = rng.uniform(-2.0, 2.0, 8)
            plant.SetPositionsAndVelocities(reused_context, state)
            fresh_plant.SetPositionsAndVelocities(fresh_context, state)
            assert np.allclose(plant.CalcMassMatrix(reused_context),
                               fresh_plant.CalcMassMatrix(fresh_context), rtol=0, atol=1e-12)
            assert model.angular_momentum(reused_context) == pytest.approx(
                fresh.angular_momentum(fresh_context), abs=1e-12)
            assert np.allclose(model.com_position(reused_context),
                               fresh.com_position(fresh_context), rtol=0, atol=1e-12)
    with pytest.raises(ModelError, match="appendage"):
        set_plant_design(model, plant.CreateDefaultContext(), paper_tail())


def test_one_diagram_two_parameter_sets_equal_two_fresh_diagrams(rng):
    """Build once, run twice with other designs, controller models and plans in the Context;
    compare with two freshly built Diagrams."""
    first, second = _random(rng, "tail"), _random(rng, "tail")
    plans = [plan_maneuver(p, controller="body-angle", dtheta=math.radians(d), duration=T,
                           q0=math.radians(90.0))
             for p, d, T in ((first, 10.0, 0.2), (second, -6.0, 0.15))]
    models = [first, second.replace(I0=second.I0 * 1.1)]  # the second with a model error
    built = build_template_diagram(first, controller="body-angle", gains=plans[0].gains,
                                   trajectory=plans[0].trajectory, log_period=1e-3,
                                   gravity=False)
    for p, plan, model_params in zip((first, second), plans, models):
        root = built.diagram.CreateDefaultContext()
        set_design(built.controlled, root, params=p, model_params=model_params,
                   gains=plan.gains, trajectory=plan.trajectory)
        simulator = Simulator(built.diagram, root)
        ApplySimulatorConfig(default_simulator_config(), simulator)
        set_initial_state(built.controlled, built.plant.GetMyMutableContextFromRoot(root),
                          theta0=plan.theta0, q0=plan.q0, h0=plan.h0, params=p)
        simulator.AdvanceTo(plan.duration * 1.25)
        logged = collect_result(built.controlled, root, plan=plan, params=p, torque_limit=None)
        fresh = run_plan(p, plan, t_final=plan.duration * 1.25, model_params=model_params,
                         log_period=1e-3)
        _assert_same(logged, fresh)
        assert logged.desired[-1, 0] == pytest.approx(plan.theta_target, abs=1e-15)


@pytest.mark.parametrize("controller", ["body-angle", "tail-angle", "bang-bang"])
def test_reused_maneuver_diagram_gives_the_numbers_of_a_fresh_one(rng, controller):
    for appendage in ("tail", "wheel"):
        for _ in range(2):
            p = _random(rng, appendage)
            plan = plan_maneuver(p, controller=controller, dtheta=math.radians(5.0),
                                 duration=0.2, q0=0.3, hinge_sweep=-1.0)
            kwargs = dict(t_final=0.25, log_period=1e-3, torque_limit=50.0)
            _assert_same(run_plan(p, plan, reuse=True, **kwargs), run_plan(p, plan, **kwargs))


def test_reused_flight_diagram_gives_the_numbers_of_a_fresh_one(rng):
    """The sampled, noisy, delayed loop with model error and a witness touchdown."""
    for appendage in ("tail", "wheel"):
        for seed in (1, 2):
            p = _random(rng, appendage)
            scenario = FlightScenario(
                params=p, controller_params=p.replace(I0=p.I0 * 1.05), control_rate=500.0,
                noise=0.002, delay=0.004, seed=seed, torque_limit=200.0,
                touchdown_detection="witness", q_min=-math.inf, q_max=math.inf,
                gains=gains_for_duration(0.08))
            reused, fresh = simulate_flight(scenario, reuse=True), simulate_flight(scenario)
            assert reused.touchdown_time == fresh.touchdown_time
            for name in ("time", "theta", "q", "qdot", "com", "applied_torque",
                         "theta_desired"):
                assert np.allclose(getattr(reused, name), getattr(fresh, name), rtol=0,
                                   atol=1e-12), name
            assert reused.touchdown_state == pytest.approx(fresh.touchdown_state, abs=1e-12)


def test_cached_diagrams_are_per_thread():
    """A cached Diagram's plan is its TrajectorySource's, so two threads must never share one:
    the same options give the same Diagram on one thread and another on a second thread."""
    options = dict(controller="body-angle", gravity=False, log_period=0.0)
    here = cached_template_diagram("tail", **options)
    assert cached_template_diagram("tail", **options) is here
    other = []
    thread = threading.Thread(target=lambda: other.append(cached_template_diagram("tail",
                                                                                  **options)))
    thread.start()
    thread.join()
    assert other[0] is not here
    assert other[0].plant is not here.plant
