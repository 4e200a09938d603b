"""``drake-tail maneuver``: simulate one closed-loop maneuver of the template (paper V-VI).

Values come, in order of precedence, from the explicit flags, then the ``--scenario`` YAML file
(a :class:`~drake_tail.io.scenarios.ManeuverScenario`), then the paper's defaults (the paper's
tail at r = 0.4 m, a 10 deg body rotation in 0.2 s from rest with the tail straight down). With
``--robot`` the design, the motor and the hinge range come from the robot file (the design and
actuator flags override it). The run and its files (``--plot``, ``--html``, ``--csv``, written
only after the simulation succeeded) are :func:`drake_tail.apps.maneuver.run_maneuver`.

With ``--robot`` the initial body rate is the file's ``flight.body_rate`` (else 0) and q0 its
``flight.q0_deg``, else the one rule of :func:`~drake_tail.model.hinge_start.default_q0` (the
same without a robot file); the gains are ``--kp/--kv`` or ``--bandwidth``, else the file's
``controller:``.

Exit codes: 0 the maneuver finished and passed every check, 1 it finished but a check failed
(the hinge left its range or ran into an enforced stop, the motor's envelope or the torque limit
clipped a request, the controller met its singularity; said in the output), 2 bad input,
130/143 interrupted.
"""

import dataclasses
import math
import os

from drake_tail.cli.common import (
    CliError,
    add_output_flags,
    add_param_flags,
    add_robot_flags,
    check_duration,
    finite,
    limit_value,
    output_paths,
    params_from_args,
    print_hinge_warning,
    print_json,
    print_table,
    print_written,
    robot_from_args,
)
from drake_tail.cli.inputs import (
    Inputs,
    add_gain_flags,
    degrees,
    finish,
    gains_from_args,
    print_robot,
)
from drake_tail.cli.lazy import lazy
from drake_tail.model.constants import CONTROLLERS
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.hinge_start import Q0_RULE, default_q0, rotation_to_produce

yaml = lazy("yaml")
run_maneuver = lazy("drake_tail.apps.maneuver", "run_maneuver")
SUMMARY_UNITS = lazy("drake_tail.drake.maneuver_result", "SUMMARY_UNITS")
ManeuverScenario = lazy("drake_tail.io.scenarios", "ManeuverScenario")
load_scenario = lazy("drake_tail.io.scenarios", "load_scenario")
TemplateParams = lazy("drake_tail.model.params", "TemplateParams")

__all__ = ["FAILED_CHECKS", "register", "resolve", "run"]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "maneuver",
        help="simulate one closed-loop maneuver (body-angle, tail-angle or bang-bang control)",
        description="Simulate one maneuver of the body + tail/wheel template on Drake's "
                    "MultibodyPlant in closed loop and report peak torque, hinge rate and power "
                    "(paper VI). Explicit flags override --scenario, which overrides the paper's "
                    "defaults.")
    add_param_flags(parser)
    group = parser.add_argument_group("maneuver (paper defaults when omitted)")
    group.add_argument("--controller", choices=CONTROLLERS, default=None,
                       help="body-angle (eq. 19), tail-angle (eq. 17) or open-loop bang-bang "
                            "(eq. 12) (default body-angle)")
    group.add_argument("--dtheta-deg", type=float, default=None, metavar="DEG",
                       help="body rotation theta_target - theta0 [deg] (default 10)")
    group.add_argument("--duration", type=float, default=None, metavar="S",
                       help="maneuver time T [s] (default 0.2)")
    group.add_argument("--q0-deg", type=float, default=None, metavar="DEG",
                       help="initial hinge angle [deg]; 0 straight back, +90 straight down "
                            "(default: the scenario's, the robot file's flight.q0_deg, else "
                            f"{Q0_RULE})")
    group.add_argument("--body-rate", type=float, default=None, metavar="RAD_S",
                       help="initial body pitch rate [rad/s], hinge at rest; sets h0 "
                            "(default: the scenario's, the robot file's flight.body_rate, "
                            "else 0)")
    group.add_argument("--hinge-sweep-deg", type=float, default=None, metavar="DEG",
                       help="hinge sweep for --controller tail-angle [deg] (default -180)")
    group.add_argument("--torque-limit", type=limit_value, default=None, metavar="NM",
                       help="hinge effort limit [N m], Drake clamps the command to it; 'none' for "
                            "unlimited (default unlimited)")
    group.add_argument("--scenario", default=None, metavar="FILE.yaml",
                       help="a ManeuverScenario YAML file (design, controller, dtheta_deg, ...)")
    add_gain_flags(group)
    add_robot_flags(parser)
    add_output_flags(parser, json_help="print the summary as JSON",
                     plot_help="write the time histories (angles, torque, rotor speed) to a "
                               "figure",
                     html_help="write a self-contained Meshcat replay of the maneuver")
    parser.set_defaults(func=run)


def _load_scenario(path) -> ManeuverScenario:
    if path is None:
        return ManeuverScenario()
    if not os.path.lexists(path):
        raise CliError(f"--scenario {path}: no such file")
    try:
        return load_scenario(filename=str(path))
    except DrakeTailError as err:
        message = str(err)
        design_fields = {f.name for f in dataclasses.fields(TemplateParams)}
        if err.field in design_fields:  # a design field failed validation
            message = f"design.{message}"
        raise CliError(f"--scenario {path}: {message}") from None


def resolve(args) -> ManeuverScenario:
    """The maneuver the flags ask for: the ``--scenario`` (or default) scenario with the given
    flags replacing its values.

    Raises:
        CliError: naming the bad flag or scenario field.
    """
    scenario = _load_scenario(args.scenario)
    params = params_from_args(args, base=scenario.design if args.scenario else None)

    def pick(flag_value, scenario_value):
        return scenario_value if flag_value is None else flag_value

    def name(flag, key, flag_value):  # blame the flag only if it was given
        return flag if flag_value is not None or args.scenario is None else \
            f"{key} (--scenario {args.scenario})"

    torque_limit = pick(args.torque_limit, scenario.torque_limit)
    if torque_limit is not None and (math.isnan(torque_limit) or torque_limit <= 0):
        raise CliError(f"{name('--torque-limit', 'torque_limit', args.torque_limit)} = "
                       f"{torque_limit:g}: accepted range > 0 N m "
                       "(or 'none' for unlimited)")
    return dataclasses.replace(
        scenario, design=params, controller=pick(args.controller, scenario.controller),
        dtheta_deg=finite(name("--dtheta-deg", "dtheta_deg", args.dtheta_deg),
                          pick(args.dtheta_deg, scenario.dtheta_deg)),
        duration=check_duration(name("--duration", "duration", args.duration),
                                pick(args.duration, scenario.duration)),
        q0_deg=finite(name("--q0-deg", "q0_deg", args.q0_deg),
                      pick(args.q0_deg, scenario.q0_deg)),
        body_rate=finite(name("--body-rate", "body_rate", args.body_rate),
                         pick(args.body_rate, scenario.body_rate)),
        hinge_sweep_deg=finite(name("--hinge-sweep-deg", "hinge_sweep_deg", args.hinge_sweep_deg),
                               pick(args.hinge_sweep_deg, scenario.hinge_sweep_deg)),
        torque_limit=None if torque_limit is None or math.isinf(torque_limit) else torque_limit)


_UNITS = SUMMARY_UNITS
_TABLE_KEYS = ("controller", "duration", "initial_momentum", "peak_torque", "peak_shaft_torque",
               "peak_hinge_rate", "peak_rotor_speed", "peak_power",
               "body_rotation",
               "hinge_sweep", "final_body_angle_error", "final_hinge_angle_error",
               "tracking_error", "momentum_drift", "torque_limit", "saturated", "gear_ratio",
               "reflected_inertia", "motor_envelope_exceeded", "peak_current", "energy",
               "hinge_angle_min", "hinge_angle_max", "hinge_range_exceeded", "hinge_stop_hit",
               "singular")


def _scenario_keys(path) -> set:
    """The top-level keys the ``--scenario`` file gives (empty without one)."""
    if path is None:
        return set()
    with open(path, encoding="utf-8") as file:
        data = yaml.safe_load(file)
    return set(data) if isinstance(data, dict) else set()


#: (scenario field, flag attribute, unit) of the maneuver's own inputs
_MANEUVER_INPUTS = (("controller", "controller", ""), ("dtheta_deg", "dtheta_deg", "deg"),
                    ("duration", "duration", "s"), ("hinge_sweep_deg", "hinge_sweep_deg", "deg"),
                    ("torque_limit", "torque_limit", "N m"), ("settle_time", None, "s"))

#: The checks whose failure makes the exit code 1 (summary keys).
FAILED_CHECKS = ("hinge_range_exceeded", "hinge_stop_hit", "motor_envelope_exceeded",
                 "saturated", "singular")


def run(args) -> int:
    scenario = resolve(args)
    robot = robot_from_args(args)
    given = _scenario_keys(args.scenario)
    motor = hinge = None
    inputs = Inputs(args)
    sources = {"body_rate": "flag" if args.body_rate is not None else
               "scenario" if "body_rate" in given else "default",
               "q0_deg": "flag" if args.q0_deg is not None else
               "scenario" if "q0_deg" in given else "default"}
    if robot is not None:
        scenario = dataclasses.replace(scenario, design=robot.params())
        motor, hinge = robot.motor_model(), robot.hinge_range()
        spec = robot.flight
        if sources["body_rate"] == "default" and spec is not None and spec.body_rate is not None:
            scenario = dataclasses.replace(scenario, body_rate=float(spec.body_rate))
            sources["body_rate"] = "robot file"
        if sources["q0_deg"] == "default" and spec is not None and spec.q0_deg is not None:
            sources["q0_deg"] = "robot file"
    if sources["q0_deg"] in ("default", "robot file"):
        rotation = rotation_to_produce(math.radians(scenario.dtheta_deg), scenario.body_rate,
                                       scenario.duration)
        if robot is not None:
            q0 = robot.default_q0(rotation)
        else:
            q0 = default_q0(scenario.design.appendage, rotation)
        scenario = dataclasses.replace(scenario, q0_deg=degrees(q0))
    gains = gains_from_args(args, robot, scenario.duration, inputs)
    plot, html, csv = output_paths(args)
    summary = run_maneuver(scenario=scenario, plot=plot, html=html, csv=csv, csv_dt=args.csv_dt,
                           motor=motor,
                           hinge=hinge, scenario_file=args.scenario, robot_file=args.robot,
                           gains=gains)
    inputs.design(scenario.design, args, robot=robot, scenario=args.scenario is not None)
    inputs.motor(motor, args, robot=robot)
    inputs.hinge(hinge, args, robot=robot)
    for name, flag, unit in _MANEUVER_INPUTS:
        value = summary["inputs"][name]
        source = ("flag" if flag is not None and getattr(args, flag) is not None else
                  "scenario" if name in given else "default")
        inputs.add(name, value, unit, source)
    inputs.add("q0_deg", scenario.q0_deg, "deg", sources["q0_deg"])
    inputs.add("body_rate", scenario.body_rate, "rad/s", sources["body_rate"])
    if args.scenario is not None:
        inputs.add("scenario", args.scenario, "", "flag")
    if args.robot is not None:
        inputs.add("robot", args.robot, "", "flag")
    failed = [key for key in FAILED_CHECKS if summary.get(key)]
    status = 1 if failed else 0
    if args.json:
        print_json(finish("maneuver", summary, inputs, params=scenario.design))
        return status
    finish("maneuver", None, inputs, params=scenario.design)
    print_robot(args)
    p = scenario.design
    size = f"l = {p.l:g} m" if p.appendage == "tail" else f"rho = {p.rho:g} m"
    title = (f"maneuver: {p.appendage} (m0 = {p.m0:g} kg, I0 = {p.I0:g} kg m^2, m1 = {p.m1:g} kg, "
             f"I1 = {p.I1:g} kg m^2, r = {p.r:g} m, {size}), {scenario.controller}, "
             f"dtheta = {scenario.dtheta_deg:g} deg, q0 = {scenario.q0_deg:g} deg")
    rows = []
    for key in _TABLE_KEYS:
        value = summary.get(key)
        if value is None and key != "torque_limit":
            continue
        if key == "torque_limit" and value is None:
            value = "unlimited"
        if isinstance(value, bool):
            value = "yes" if value else "no"
        unit = _UNITS.get(key, "") if not isinstance(value, str) else ""
        rows.append((key, value, "" if unit == "1" else unit))
    rows.append(("wall_time", summary["wall_time"], "s"))
    print_table(rows, title=title)
    print_hinge_warning(exceeded=summary["hinge_range_exceeded"],
                        q_min=summary["hinge_angle_min"], q_max=summary["hinge_angle_max"],
                        stop_hit=summary["hinge_stop_hit"])
    if summary["motor_envelope_exceeded"]:
        print("MOTOR ENVELOPE EXCEEDED: the torque asked for was clipped to the motor's line")
    if summary["saturated"]:
        print("TORQUE LIMIT HIT: the torque asked for was clamped to the torque limit")
    if summary.get("singular"):
        print("SINGULARITY: the controller met its singular configuration and clamped its "
              "torque")
    print_written(summary["outputs"])
    return status
