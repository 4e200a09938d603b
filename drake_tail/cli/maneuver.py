"""``drake-tail maneuver``: simulate one closed-loop maneuver of the template (paper V-VI).

Values come, in order of precedence, from the explicit flags, then the ``--scenario`` YAML file
(a :class:`~drake_tail.io.scenarios.ManeuverScenario`), then the paper's defaults (the paper's
tail at r = 0.4 m, a 10 deg body rotation in 0.2 s from rest with the tail straight down). With
``--robot`` the design, the motor and the hinge range come from the robot file (the design and
actuator flags override it). The run and its files (``--plot``, ``--html``, ``--csv``, written
only after the simulation succeeded) are :func:`drake_tail.apps.maneuver.run_maneuver`.

Exit codes: 0 done, 1 the motion left the hinge range or ran into an enforced stop (said in the
output), 2 bad flags.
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
from drake_tail.cli.lazy import lazy
from drake_tail.model.constants import CONTROLLERS
from drake_tail.model.errors import DrakeTailError

run_maneuver = lazy("drake_tail.apps.maneuver", "run_maneuver")
SUMMARY_UNITS = lazy("drake_tail.drake.maneuver_result", "SUMMARY_UNITS")
ManeuverScenario = lazy("drake_tail.io.scenarios", "ManeuverScenario")
load_scenario = lazy("drake_tail.io.scenarios", "load_scenario")
TemplateParams = lazy("drake_tail.model.params", "TemplateParams")

__all__ = ["register", "resolve", "run"]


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
                            "(default 90)")
    group.add_argument("--body-rate", type=float, default=None, metavar="RAD_S",
                       help="initial body pitch rate [rad/s], hinge at rest; sets h0 "
                            "(default 0)")
    group.add_argument("--hinge-sweep-deg", type=float, default=None, metavar="DEG",
                       help="hinge sweep for --controller tail-angle [deg] (default -180)")
    group.add_argument("--torque-limit", type=limit_value, default=None, metavar="NM",
                       help="hinge effort limit [N m], Drake clamps the command to it; 'none' for "
                            "unlimited (default unlimited)")
    group.add_argument("--scenario", default=None, metavar="FILE.yaml",
                       help="a ManeuverScenario YAML file (design, controller, dtheta_deg, ...)")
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


def run(args) -> int:
    scenario = resolve(args)
    robot = robot_from_args(args)
    motor = hinge = None
    if robot is not None:
        scenario = dataclasses.replace(scenario, design=robot.params())
        motor, hinge = robot.motor_model(), robot.hinge_range()
    plot, html, csv = output_paths(args)
    summary = run_maneuver(scenario=scenario, plot=plot, html=html, csv=csv, csv_dt=args.csv_dt,
                           motor=motor,
                           hinge=hinge, scenario_file=args.scenario, robot_file=args.robot)
    status = 1 if summary["hinge_range_exceeded"] or summary["hinge_stop_hit"] else 0
    if args.json:
        print_json(summary)
        return status
    p, inputs = scenario.design, summary["inputs"]
    title = (f"maneuver: {p.appendage} (m0 = {p.m0:g} kg, I0 = {p.I0:g} kg m^2, m1 = {p.m1:g} kg, "
             f"I1 = {p.I1:g} kg m^2, r = {p.r:g} m, l = {p.l:g} m), {inputs['controller']}, "
             f"dtheta = {inputs['dtheta_deg']:g} deg, q0 = {inputs['q0_deg']:g} deg")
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
    print_written(summary["outputs"])
    return status
