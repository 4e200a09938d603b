"""The one definition of the plausibility bounds (drake_tail.model.bounds): the table in
docs/hardening.md is its output, and every bound is enforced on every input surface that sets
it - the flags, the robot file, the scenario file, the notebooks' parameters and the Python API -
each error naming the input in the surface's terms.

Each case is a value just outside a bound; every check runs before any simulation, so the whole
set takes seconds (the in-process CLI returns exit code 2 before building a Diagram).
"""

import contextlib
import io
import json
import math
from pathlib import Path

import pytest

from drake_tail.analysis.batch import simulate_batch
from drake_tail.analysis.batch_inputs import batch_from_scenarios
from drake_tail.analysis.codesign import Budget, codesign
from drake_tail.analysis.monte_carlo import monte_carlo_tasks
from drake_tail.cli import main
from drake_tail.drake.controllers import Gains, gains_for_duration
from drake_tail.drake.flight import simulate_flight
from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.drake.maneuver import plan_maneuver, run_plan, simulate
from drake_tail.drake.spatial_sim import simulate_cone, simulate_spatial_maneuver
from drake_tail.io.notebook_parameters import NotebookParameterError, notebook_parameters
from drake_tail.io.robot_file import load_robot
from drake_tail.io.scenarios import load_scenario
from drake_tail.model import bounds
from drake_tail.model.actuator import Motor
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.limits import ActuatorLimits
from drake_tail.model.params import TemplateParams
from drake_tail.model.spatial_params import SpatialParams

DOC = Path(__file__).resolve().parents[2] / "docs" / "hardening.md"
BEGIN, END = "<!-- bounds table: begin -->", "<!-- bounds table: end -->"

ROBOT = {"body": {"m0": 12.0, "I0": 0.35},
         "appendage": {"type": "tail", "m1": 1.0, "l": 0.5, "I1": 0.0, "r": 0.3},
         "motor": {"stall_torque": 1.0, "free_speed": 600.0, "gear_ratio": 15.0}}
WHEEL = {"body": {"m0": 12.0, "I0": 0.35},
         "appendage": {"type": "wheel", "m1": 1.0, "rho": 0.2, "r": 0.3}}
NB01 = {"body": {"m0": 40.0, "I0": 2.0}, "tail_design": {"m1": 0.5, "l": 0.5, "r": 0.4},
        "wheel_design": {"m1": 2.0, "rho": 0.25, "r": 0.4}, "body_rate": 0.5,
        "dtheta_deg": 10.0, "duration": 0.2}
NB07 = {"robot_file": None, "robot_overrides": {}, "dtheta_deg": -15.0, "duration": 0.25,
        "q0_deg": -30.0, "flight_time": 0.25, "body_rate": 0.0, "pitch_error_deg": 15.0,
        "control_rate": 1000.0, "mc_samples": 200, "mc_noise_levels": [0.0, 0.002],
        "mc_model_error": 0.1, "mc_rate_error": 0.1, "mc_seed": 0, "mc_verify": 2}
NB04 = {"motor": {"torque_limit": 25.0, "speed_limit": 60.0}, "r_robot": 0.15}
NB06 = {"body": {"m0": 40.0, "Ix": 0.5, "Iy": 2.0, "Iz": 2.2},
        "tail": {"m1": 0.5, "l": 0.5, "r": 0.4}, "cone_angles_deg": [30.0], "period": 1.0,
        "small_cones": [0.2], "roll_target_deg": 20.0, "duration": 1.0, "replay_cone_deg": 45.0}
ESTIMATED = {**ROBOT, "estimator": {"type": "lowpass"}}
LEGGED = {**ROBOT, "legs": {"kp": 300.0}}
CONTROLLED = {**ROBOT, "controller": {"kp": 100.0, "kv": 20.0}}
ROOT = Path(__file__).resolve().parents[2]
URDF = str(ROOT / "urdf" / "quadruped.urdf")
QUADRUPED = str(ROOT / "drake_tail" / "data" / "robots" / "quadruped.yaml")
TAIL_12KG = str(ROOT / "drake_tail" / "data" / "robots" / "tail_12kg.yaml")
MODELLED = {**ROBOT, "model": {"path": URDF, "base": "trunk", "mount": [-0.24, 0.0, 0.0]}}


def _robot_yaml(robot) -> str:
    return "".join(f"{section}: {json.dumps(entries)}\n" for section, entries in robot.items())


def _with(base, dotted, value):
    data = json.loads(json.dumps(base))
    section, _, key = dotted.partition(".")
    data[section][key] = value
    return data


# (surface, field, how) - how: flag argv, robot (dotted key, value[, base]), scenario YAML text,
# a Python callable, notebook (defaults, overrides); "name" is what the message must contain.
CASES = [
    # the design
    ("flag", "m0", dict(argv=["holonomy", "--m0", "1e6"], name="--m0")),
    ("flag", "I0", dict(argv=["holonomy", "--I0", "1e6"], name="--I0")),
    ("flag", "m1", dict(argv=["holonomy", "--m1", "1e6", "--m0", "1e5"], name="--m1")),
    ("flag", "I1", dict(argv=["holonomy", "--I1", "1e6"], name="--I1")),
    ("flag", "r", dict(argv=["holonomy", "--r", "1e3"], name="--r")),
    ("flag", "l", dict(argv=["holonomy", "--l", "1e3"], name="--l")),
    ("flag", "rho", dict(argv=["holonomy", "--appendage", "wheel", "--rho", "1e3"],
                         name="--rho")),
    ("flag", "mass_ratio", dict(argv=["holonomy", "--m1", "1e-6"], name="--m1")),
    ("flag", "inertia_ratio", dict(argv=["holonomy", "--I0", "1e5", "--l", "1e-4"],
                                   name="--l")),
    ("robot", "m0", dict(key="body.m0", value=1e300)),
    ("robot", "I0", dict(key="body.I0", value=1e6)),
    ("robot", "m1", dict(key="appendage.m1", value=1e6)),
    ("robot", "I1", dict(key="appendage.I1", value=1e6)),
    ("robot", "r", dict(key="appendage.r", value=1e3)),
    ("robot", "l", dict(key="appendage.l", value=1e3)),
    ("robot", "rho", dict(key="appendage.rho", value=1e3, base=WHEEL)),
    ("robot", "mass_ratio", dict(key="appendage.m1", value=1e-300)),
    ("robot", "inertia_ratio", dict(key="appendage.l", value=1e-6)),
    ("scenario", "m1", dict(text="design: {m1: 1.0e+6}\n", name="design.m1")),
    ("scenario", "mass_ratio", dict(text="design: {m1: 1.0e-300}\n", name="design.m1")),
    ("api", "m0", dict(call=lambda: TemplateParams.tail(m0=1e300), name="m0")),
    ("api", "mass_ratio", dict(call=lambda: simulate(params=TemplateParams.tail(m1=1e-300)),
                               name="m1")),
    ("api", "inertia_ratio", dict(call=lambda: simulate(params=TemplateParams.tail(
        l=1e-6)), name="l")),
    ("api", "Jr", dict(call=lambda: TemplateParams.tail(Jr=1e6), name="Jr")),
    ("notebook", "m1", dict(defaults=NB01, overrides={"tail_design": {"m1": 1e6}},
                            name="tail_design.m1")),
    ("notebook", "m0", dict(defaults=NB01, overrides={"body": {"m0": 1e300}}, name="body.m0")),
    ("notebook", "rho", dict(defaults=NB01, overrides={"wheel_design": {"rho": 1e3}},
                             name="wheel_design.rho")),
    # the motor
    ("flag", "stall_torque", dict(argv=["maneuver", "--motor-stall-torque", "1e300",
                                        "--motor-free-speed", "600"],
                                  name="--motor-stall-torque")),
    ("flag", "free_speed", dict(argv=["maneuver", "--motor-stall-torque", "1",
                                      "--motor-free-speed", "1e-300"],
                                name="--motor-free-speed")),
    ("flag", "gear_ratio", dict(argv=["maneuver", "--motor-stall-torque", "1",
                                      "--motor-free-speed", "600", "--gear-ratio", "1e12"],
                                name="--gear-ratio")),
    ("flag", "hinge_free_speed", dict(argv=["maneuver", "--motor-stall-torque", "1",
                                            "--motor-free-speed", "600", "--gear-ratio", "1e4"],
                                      name="--gear-ratio")),
    ("flag", "rotor_inertia", dict(argv=["maneuver", "--motor-stall-torque", "1",
                                         "--motor-free-speed", "600", "--rotor-inertia",
                                         "1e300"], name="--rotor-inertia")),
    ("flag", "torque_limit", dict(argv=["maneuver", "--torque-limit", "1e300"],
                                  name="--torque-limit")),
    ("flag", "speed_limit", dict(argv=["optimize", "--torque-limit", "5", "--speed-limit",
                                       "1e300"], name="--speed-limit")),
    ("robot", "stall_torque", dict(key="motor.stall_torque", value=1e300)),
    ("robot", "free_speed", dict(key="motor.free_speed", value=1e-300)),
    ("robot", "rotor_inertia", dict(key="motor.rotor_inertia", value=1e300)),
    ("robot", "gear_ratio", dict(key="motor.gear_ratio", value=1e300)),
    ("robot", "hinge_free_speed", dict(key="motor.gear_ratio", value=1e4)),
    ("robot", "hinge_stall_torque", dict(key="motor.stall_torque", value=9e4)),
    ("robot", "reflected_inertia", dict(key="motor.gear_ratio", value=200.0,
                                        base=_with(ROBOT, "motor.rotor_inertia", 5.0))),
    ("robot", "torque_constant", dict(key="motor.torque_constant", value=1e300)),
    ("robot", "resistance", dict(key="motor.resistance", value=1e300)),
    ("robot", "voltage", dict(key="motor.voltage", value=1e300)),
    ("robot", "peak_current", dict(key="motor.peak_current", value=1e300)),
    ("api", "gear_ratio", dict(call=lambda: Motor(gear_ratio=1e300), name="motor.gear_ratio")),
    ("api", "hinge_free_speed", dict(call=lambda: simulate(motor=Motor(gear_ratio=1e4)),
                                     name="motor.gear_ratio")),
    ("api", "speed_limit", dict(call=lambda: ActuatorLimits(speed_limit=1e300),
                                name="speed_limit")),
    ("api", "torque_limit", dict(call=lambda: simulate(torque_limit=-1), name="torque_limit")),
    ("notebook", "gear_ratio", dict(defaults=NB07, overrides={"robot_overrides": {
        "motor.gear_ratio": 1e300}}, name="robot_overrides.motor.gear_ratio")),
    ("notebook", "torque_limit", dict(defaults=NB04, overrides={"motor": {
        "torque_limit": 1e300}}, name="motor.torque_limit")),
    ("notebook", "speed_limit", dict(defaults=NB04, overrides={"motor": {
        "speed_limit": -1.0}}, name="motor.speed_limit")),
    # the maneuver
    ("flag", "duration", dict(argv=["maneuver", "--duration", "1e9"], name="--duration")),
    ("flag", "dtheta", dict(argv=["maneuver", "--dtheta-deg", "1e300"], name="--dtheta-deg")),
    ("flag", "q0", dict(argv=["maneuver", "--q0-deg", "1e300"], name="--q0-deg")),
    ("flag", "body_rate", dict(argv=["maneuver", "--body-rate", "1e12"], name="--body-rate")),
    ("scenario", "duration", dict(text="duration: 1.0e+9\n", name="duration")),
    ("scenario", "settle_time", dict(text="settle_time: 1.0e+9\n", name="settle_time")),
    ("scenario", "dtheta", dict(text="dtheta_deg: 1.0e+300\n", name="dtheta_deg")),
    ("scenario", "q0", dict(text="q0_deg: 1.0e+300\n", name="q0_deg")),
    ("scenario", "body_rate", dict(text="body_rate: 1.0e+3\n", name="body_rate")),
    ("scenario", "hinge_sweep", dict(text="hinge_sweep_deg: 1.0e+300\n", name="hinge_sweep_deg")),
    ("scenario", "torque_limit", dict(text="torque_limit: 1.0e+300\n", name="torque_limit")),
    ("api", "duration", dict(call=lambda: simulate(duration=math.nan), name="duration")),
    ("api", "settle_time", dict(call=lambda: simulate(settle_time=1e9), name="settle_time")),
    ("api", "dtheta", dict(call=lambda: simulate(dtheta=1e300), name="dtheta")),
    ("api", "theta0", dict(call=lambda: simulate(theta0=1e300), name="theta0")),
    ("api", "q0", dict(call=lambda: simulate(q0=-1e300), name="q0")),
    ("api", "hinge_sweep", dict(call=lambda: simulate(controller="tail-angle", hinge_sweep=1e300),
                               name="hinge_sweep")),
    ("api", "body_rate", dict(call=lambda: simulate(body_rate=1e3), name="body_rate")),
    ("api", "log_period", dict(call=lambda: simulate(log_period=10.0), name="log_period")),
    ("notebook", "duration", dict(defaults=NB01, overrides={"duration": 1e9},
                                  name="duration")),
    ("notebook", "dtheta", dict(defaults=NB01, overrides={"dtheta_deg": 1e300},
                                name="dtheta_deg")),
    ("notebook", "body_rate", dict(defaults=NB01, overrides={"body_rate": 1e3},
                                   name="body_rate")),
    ("notebook", "q0", dict(defaults=NB07, overrides={"q0_deg": 1e300}, name="q0_deg")),
    # the flight
    ("flag", "time_of_flight", dict(argv=["flight", "--flight-time", "1e6"],
                                    name="--flight-time")),
    ("flag", "maneuver_time", dict(argv=["flight", "--maneuver-time", "1e6"],
                                   name="--maneuver-time")),
    ("flag", "control_rate", dict(argv=["flight", "--control-rate", "1e-3"],
                                  name="--control-rate")),
    ("flag", "noise", dict(argv=["flight", "--noise", "2"], name="--noise")),
    ("flag", "vx", dict(argv=["flight", "--vx", "1e6"], name="--vx")),
    ("flag", "theta0", dict(argv=["flight", "--pitch-error-deg", "1e300"],
                            name="--pitch-error-deg")),
    ("flag", "touchdown_pitch", dict(argv=["flight", "--touchdown-pitch-deg", "1e300"],
                                     name="--touchdown-pitch-deg")),
    ("flag", "delay", dict(argv=["flight", "--control-rate", "1", "--delay", "2"],
                           name="--delay")),
    ("flag", "relative_error", dict(argv=["flight", "--model-error", "1e300"],
                                    name="--model-error")),
    ("api", "time_of_flight", dict(call=lambda: simulate_flight(time_of_flight=1e9),
                                   name="time_of_flight")),
    ("api", "control_rate", dict(call=lambda: simulate_flight(control_rate=1e-3),
                                 name="control_rate")),
    ("api", "noise", dict(call=lambda: simulate_flight(noise=2.0), name="noise")),
    ("api", "vx", dict(call=lambda: simulate_flight(vx=1e9), name="vx")),
    ("api", "com_height", dict(call=lambda: simulate_flight(com_height=1e9),
                               name="com_height")),
    ("api", "rate_noise_scale", dict(call=lambda: simulate_flight(rate_noise_scale=1e9),
                                     name="rate_noise_scale")),
    ("api", "touchdown_pitch", dict(call=lambda: simulate_flight(touchdown_pitch=1e300),
                                    name="touchdown_pitch")),
    ("api", "maneuver_time", dict(call=lambda: simulate_flight(time_of_flight=1e9,
                                                               maneuver_time=1e9),
                                  name="time_of_flight")),
    ("notebook", "time_of_flight", dict(defaults=NB07, overrides={"flight_time": 1e9},
                                        name="flight_time")),
    ("notebook", "control_rate", dict(defaults=NB07, overrides={"control_rate": 1e-3},
                                      name="control_rate")),
    ("notebook", "theta0", dict(defaults=NB07, overrides={"pitch_error_deg": 1e300},
                                name="pitch_error_deg")),
    # the studies
    ("flag", "model_error", dict(argv=["montecarlo", "--model-error", "1e300", "--out",
                                       "{tmp}/out"], name="--model-error")),
    ("flag", "rate_error", dict(argv=["montecarlo", "--rate-error", "1e300", "--out",
                                      "{tmp}/out"], name="--rate-error")),
    ("flag", "rate_error_abs", dict(argv=["montecarlo", "--rate-error-abs", "1e300", "--out",
                                          "{tmp}/out"], name="--rate-error-abs")),
    ("flag", "noise_levels", dict(argv=["montecarlo", "--noise-levels",
                                        ",".join(["0.001"] * 1000), "--out", "{tmp}/out"],
                                  name="--noise-levels")),
    ("api", "model_error", dict(call=lambda: monte_carlo_tasks(model_error=2.0),
                                name="model_error")),
    ("api", "rate_error", dict(call=lambda: monte_carlo_tasks(rate_error=1e300),
                               name="rate_error")),
    ("api", "rate_error_abs", dict(call=lambda: monte_carlo_tasks(rate_error_abs=1e300),
                                   name="rate_error_abs")),
    ("api", "noise_levels", dict(call=lambda: monte_carlo_tasks(noise_levels=[0.0] * 1000),
                                 name="noise_levels")),
    ("notebook", "model_error", dict(defaults=NB07, overrides={"mc_model_error": 5.0},
                                     name="mc_model_error")),
    ("notebook", "rate_error", dict(defaults=NB07, overrides={"mc_rate_error": 1e300},
                                    name="mc_rate_error")),
    ("notebook", "noise", dict(defaults=NB07, overrides={"mc_noise_levels": [2.0]},
                               name="mc_noise_levels[0]")),
    ("notebook", "noise_levels", dict(defaults=NB07, overrides={"mc_noise_levels": [0.0] * 21},
                                      name="mc_noise_levels")),
    # the body in 3D
    ("flag", "Ix", dict(argv=["spatial", "maneuver", "--Ix", "1e6"], name="--Ix")),
    ("flag", "Iy", dict(argv=["spatial", "maneuver", "--Iy", "1e6"], name="--Iy")),
    ("flag", "Iz", dict(argv=["spatial", "maneuver", "--Iz", "1e6"], name="--Iz")),
    ("flag", "Iw", dict(argv=["spatial", "reorient", "--Iw", "1e6"], name="--Iw")),
    ("flag", "mw", dict(argv=["spatial", "reorient", "--mw", "1e6"], name="--mw")),
    ("flag", "cone_angle", dict(argv=["spatial", "cone", "--cone-deg", "89"],
                                name="--cone-deg")),
    ("flag", "period", dict(argv=["spatial", "cone", "--period", "1e-9"], name="--period")),
    ("api", "Ix", dict(call=lambda: SpatialParams(Ix=1e6, Iy=1e6, Iz=1e6), name="Ix")),
    ("api", "cone_angle", dict(call=lambda: simulate_cone(cone_angle=math.radians(89)),
                               name="cone_angle")),
    ("api", "period", dict(call=lambda: simulate_cone(period=1e9), name="period")),
    ("api", "Iw", dict(call=lambda: SpatialParams(appendage="wheels3", Iw=1e6), name="Iw")),
    ("api", "mw", dict(call=lambda: SpatialParams(appendage="wheels3", mw=1e6), name="mw")),
    ("api", "Iy", dict(call=lambda: simulate_spatial_maneuver(
        params=SpatialParams(Iy=1e-9, Ix=1e-9, Iz=1e-9)), name="I1")),
    ("api", "Iz", dict(call=lambda: SpatialParams(Iz=1e6, Ix=1e6, Iy=1e6), name="Ix")),
    # the state estimator
    ("flag", "cutoff_hz", dict(argv=["flight", "--estimator", "lowpass",
                                     "--estimator-cutoff-hz", "1e6"],
                               name="--estimator-cutoff-hz")),
    ("flag", "process_std", dict(argv=["flight", "--estimator", "kalman",
                                       "--estimator-process-std", "1e300"],
                                 name="--estimator-process-std")),
    ("robot", "cutoff_hz", dict(key="estimator.cutoff_hz", value=1e6, base=ESTIMATED)),
    ("robot", "process_std", dict(key="estimator.process_std", value=1e300, base=ESTIMATED)),
    # the batch engine and the lower-level runs
    ("flag", "max_step", dict(argv=["codesign", "--robot", TAIL_12KG, "--flight-time", "0.25",
                                    "--max-step", "1e-300", "--out", "{tmp}/cd"],
                              name="--max-step")),
    ("api", "max_step", dict(call=lambda: simulate_batch(batch_from_scenarios(
        [FlightScenario(control_rate=1000.0)]), max_step=1e-300), name="max_step")),
    ("api", "t_final", dict(call=lambda: run_plan(TemplateParams.tail(), plan_maneuver(
        TemplateParams.tail(), controller="body-angle", dtheta=0.1, duration=0.2, q0=1.5),
        t_final=1e9), name="t_final")),
    # the landing
    ("flag", "mu", dict(argv=["land", "--mu", "6"], name="--mu")),
    ("flag", "time_step", dict(argv=["land", "--time-step", "1"], name="--time-step")),
    ("flag", "landing_settle_time", dict(argv=["land", "--settle-time", "11"],
                                         name="--settle-time")),
    ("flag", "leg_kp", dict(argv=["flight", "--robot", QUADRUPED, "--flight-time", "0.3",
                                  "--plant", "full", "--leg-kp", "1e7"], name="--leg-kp")),
    ("flag", "leg_kd", dict(argv=["flight", "--robot", QUADRUPED, "--flight-time", "0.3",
                                  "--plant", "full", "--leg-kd", "1e7"], name="--leg-kd")),
    ("robot", "leg_length", dict(key="legs.thigh", value=1e3, base=LEGGED)),
    ("robot", "leg_mass", dict(key="legs.m_thigh", value=1e6, base=LEGGED)),
    ("robot", "leg_kp", dict(key="legs.kp", value=1e7, base=LEGGED)),
    ("robot", "torque_limit", dict(key="legs.hip_torque_limit", value=1e7, base=LEGGED)),
    # the robot's own model
    ("robot", "mount", dict(key="model.mount", value=[1e3, 0.0, 0.0], base=MODELLED,
                            name="model.mount[0]")),
    ("robot", "joint_angle", dict(key="model.flight_pose", value={"fl_knee": 1e300},
                                  base=MODELLED, name="model.flight_pose.fl_knee")),
    ("flag", "mount", dict(argv=["import-robot", URDF, "--mount=1e3,0,0"], name="--mount X")),
    ("flag", "joint_angle", dict(argv=["import-robot", URDF, "--pose", "fl_knee=1e3"],
                                 name="--pose: fl_knee")),
    # the controller's gains and bandwidth, the sensor, codesign's bandwidth search
    ("flag", "kp", dict(argv=["flight", "--kp", "1e16", "--kv", "1"], name="--kp")),
    ("flag", "kv", dict(argv=["maneuver", "--kp", "1", "--kv", "1e6"], name="--kv")),
    ("flag", "bandwidth", dict(argv=["flight", "--bandwidth", "1e300"], name="--bandwidth")),
    ("flag", "bandwidth", dict(argv=["codesign", "--robot", TAIL_12KG, "--flight-time", "0.25",
                                     "--bandwidth-range", "0.01,10", "--out", "{tmp}/cd"],
                               name="--bandwidth-range")),
    ("flag", "rate_noise_scale", dict(argv=["codesign", "--robot", TAIL_12KG, "--flight-time",
                                            "0.25", "--rate-noise-scale", "1e300", "--out",
                                            "{tmp}/cd"], name="--rate-noise-scale")),
    ("robot", "kp", dict(key="controller.kp", value=1e16, base=CONTROLLED)),
    ("robot", "kv", dict(key="controller.kv", value=1e6, base=CONTROLLED)),
    ("robot", "bandwidth", dict(key="controller.bandwidth", value=1e300,
                                base={**ROBOT, "controller": {"bandwidth": 10.0}})),
    ("robot", "rate_noise_scale", dict(key="sensor.rate_noise_scale", value=1e300,
                                       base={**ROBOT, "sensor": {"rate_noise_scale": 50.0}})),
    ("api", "kp", dict(call=lambda: simulate(gains=Gains(kp=1e16, kv=1.0)), name="kp")),
    ("api", "kv", dict(call=lambda: Gains(kp=1.0, kv=math.inf), name="kv")),
    ("api", "bandwidth", dict(call=lambda: gains_for_duration(0.25, bandwidth=1e300),
                              name="bandwidth")),
    ("api", "bandwidth", dict(call=lambda: codesign(
        load_robot(TAIL_12KG), study={"samples": 1000, "noise_levels": [0.0]},
        budget=Budget(m1_max=1.0, size_max=0.5), bandwidth_range=(40.0, 2.0)),
        name="bandwidth_range")),
    ("flag", "rpy", dict(argv=["spatial", "reorient", "--rpy-deg", "6000,0,0"],
                         name="--rpy-deg")),
    ("flag", "vz", dict(argv=["land", "--vz", "1e300"], name="--vz")),
    ("api", "vz", dict(call=lambda: simulate_flight(vz=1e300), name="vz")),
    ("flag", "leg_kp", dict(argv=["land", "--plant", "full", "--robot", QUADRUPED,
                                  "--leg-kp", "1e7"], name="--leg-kp")),
    ("flag", "leg_kd", dict(argv=["land", "--plant", "full", "--robot", QUADRUPED,
                                  "--leg-kd", "nan"], name="--leg-kd")),
    ("notebook", "cone_angle", dict(defaults=NB06, overrides={"cone_angles_deg": [30.0, 89.0]},
                                    name="cone_angles_deg[1]")),
    ("notebook", "Ix", dict(defaults=NB06, overrides={"body": {"Ix": 1e6}}, name="body.Ix")),
]


def _cli(argv, tmp_path):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exit_:
            code = exit_.code
    return code, err.getvalue()


def _message(surface, how, tmp_path) -> str:
    if surface == "flag":
        code, err = _cli(how["argv"], tmp_path)
        assert code == 2, err
        assert "Traceback" not in err and err.strip().count("\n") == 0, err
        return err
    if surface == "robot":
        robot = _with(how.get("base", ROBOT), how["key"], how["value"])
        with pytest.raises(DrakeTailError) as caught:
            load_robot(data=_robot_yaml(robot))
        assert caught.value.field == how.get("name", how["key"])
        path = tmp_path / "robot.yaml"
        path.write_text(_robot_yaml(robot))
        code, err = _cli(["holonomy", "--robot", str(path)], tmp_path)
        assert code == 2 and how.get("name", how["key"]) in err, err
        return str(caught.value)
    if surface == "scenario":
        with pytest.raises(DrakeTailError) as caught:
            load_scenario(data=how["text"])
        return str(caught.value)
    if surface == "api":
        with pytest.raises(DrakeTailError) as caught:
            how["call"]()
        return str(caught.value)
    with pytest.raises(NotebookParameterError) as caught:
        notebook_parameters(how["defaults"], json.dumps(how["overrides"]), show=False)
    assert str(caught.value).startswith("DRAKE_TAIL_NOTEBOOK_PARAMETERS: ")
    return str(caught.value)


@pytest.mark.parametrize("surface, field, how", CASES,
                         ids=[f"{c[0]}-{c[1]}-{i}" for i, c in enumerate(CASES)])
def test_bound_is_enforced(surface, field, how, tmp_path):
    message = _message(surface, how, tmp_path)
    assert how.get("name", how.get("key")) in message, message


def test_every_bound_has_a_case_on_some_surface():
    covered = {field for _, field, _ in CASES}
    assert set(bounds.BOUNDS) <= covered, sorted(set(bounds.BOUNDS) - covered)


def test_every_design_and_motor_bound_on_flags_robot_file_and_api():
    by_surface = {}
    for surface, field, _ in CASES:
        by_surface.setdefault(surface, set()).add(field)
    for field in ("m0", "m1", "mass_ratio", "inertia_ratio", "gear_ratio", "hinge_free_speed"):
        assert field in by_surface["flag"] and field in by_surface["robot"], field
    for field in ("duration", "dtheta", "body_rate", "torque_limit", "control_rate", "noise",
                  "time_of_flight", "model_error", "rate_error", "noise_levels"):
        assert field in by_surface["api"] and field in by_surface["notebook"] | {
            "torque_limit"}, field


def test_the_documented_table_is_generated_from_the_bounds():
    text = DOC.read_text(encoding="utf-8")
    assert BEGIN in text and END in text
    table = text.split(BEGIN, 1)[1].split(END, 1)[0].strip()
    assert table == bounds.bounds_table(), ("docs/hardening.md's bounds table is stale; "
                                            "paste drake_tail.model.bounds.bounds_table()")


@pytest.mark.parametrize("field", sorted(bounds.BOUNDS))
def test_a_bound_accepts_its_own_ends(field):
    bound = bounds.BOUNDS[field]
    assert bound.contains(bound.high)
    assert bound.contains(bound.low) != bound.low_open
    with pytest.raises(bounds.BoundError, match=field):
        bounds.check(field, math.nan)
    with pytest.raises(bounds.BoundError, match=field):
        bounds.check(field, "ten")
    with pytest.raises(bounds.BoundError, match=field):
        bounds.check(field, bound.high * 1.001 + 1e-9)


def test_products_do_not_overflow():
    """A motor of 1e300 everything is refused by its first factor, never by an OverflowError."""
    for changes in (dict(stall_torque=1e300), dict(rotor_inertia=1e300),
                    dict(gear_ratio=1e300)):
        with pytest.raises(DrakeTailError):
            Motor(**changes)
    with pytest.raises(DrakeTailError, match="motor.free_speed"):
        bounds.check_motor(Motor(free_speed=1e-300))


def test_a_section_added_later_is_checked_by_its_keys_names():
    """The generic gate: a dataclass section whose keys are named after BOUNDS fields (or with
    ``_deg``) is checked key by key, the error naming ``section.key``."""
    import dataclasses

    @dataclasses.dataclass
    class FlightSection:
        control_rate: "float | None" = None
        maneuver_time: "float | None" = None
        q0_deg: "float | None" = None
        label: str = "x"

    bounds.check_fields(FlightSection(control_rate=100.0, q0_deg=-30.0))
    with pytest.raises(bounds.BoundError) as caught:
        bounds.check_fields(FlightSection(control_rate=1e-3), prefix="flight.")
    assert caught.value.field == "flight.control_rate"
    with pytest.raises(bounds.BoundError, match="flight.q0_deg = 1e"):
        bounds.check_fields(FlightSection(q0_deg=1e300), prefix="flight.")


def test_the_landing_bounds_are_the_landing_scenario_s_own():
    """The landing flags' bounds (mu, time_step, landing_settle_time) are the ranges the
    landing's own scenario check enforces: the ends pass it, just beyond them does not."""
    from drake_tail.drake.legged.plant import ContactSettings
    from drake_tail.drake.legged.scenario import LandingScenario, default_plant_config
    for field, make in (
            ("mu", lambda v: LandingScenario(contact=ContactSettings(mu=v))),
            ("time_step", lambda v: LandingScenario(plant=_plant(v))),
            ("landing_settle_time", lambda v: LandingScenario(settle_time=v))):
        bound = bounds.BOUNDS[field]
        make(bound.high).validate()
        with pytest.raises(DrakeTailError):
            make(bound.high * 1.01).validate()
        if not bound.low_open:
            make(bound.low).validate()
            with pytest.raises(DrakeTailError):
                make(bound.low * 0.99).validate()
    assert default_plant_config().time_step == pytest.approx(1e-3)


def _plant(time_step):
    from drake_tail.drake.legged.scenario import default_plant_config
    config = default_plant_config()
    config.time_step = time_step
    return config
