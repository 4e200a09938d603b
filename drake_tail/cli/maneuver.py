"""``drake-tail maneuver``: simulate one closed-loop maneuver of the template (paper V-VI).

Values come, in order of precedence, from the explicit flags, then the ``--scenario`` YAML file
(a :class:`~drake_tail.io.scenarios.ManeuverScenario`), then the paper's defaults (the paper's
tail at r = 0.4 m, a 10 deg body rotation in 0.2 s from rest with the tail straight down). The
run and its files (``--plot``, ``--html``, written only after the simulation succeeded) are
:func:`drake_tail.apps.maneuver.run_maneuver`.
"""

import dataclasses
import math
from pathlib import Path

from drake_tail.apps.maneuver import run_maneuver
from drake_tail.cli.common import (
    CliError,
    add_param_flags,
    check_output_path,
    figure_suffixes,
    finite,
    limit_value,
    params_from_args,
    print_json,
    print_table,
)
from drake_tail.drake.diagrams import CONTROLLERS
from drake_tail.io.scenarios import ManeuverScenario, load_scenario
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import TemplateParams

__all__ = ["register", "resolve", "run"]

_DESIGN_FIELDS = tuple(f.name for f in dataclasses.fields(TemplateParams))


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "maneuver",
        help="simulate one closed-loop maneuver (body-angle, tail-angle or bang-bang control)",
        description="Simulate one maneuver of the body + tail/wheel template on Drake's "
                    "MultibodyPlant in closed loop and report peak torque, motor speed and power "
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
    group.add_argument("--tail-sweep-deg", type=float, default=None, metavar="DEG",
                       help="hinge sweep for --controller tail-angle [deg] (default -180)")
    group.add_argument("--torque-limit", type=limit_value, default=None, metavar="NM",
                       help="hinge effort limit [N m], Drake clamps the command to it; 'none' for "
                            "unlimited (default unlimited)")
    group.add_argument("--scenario", default=None, metavar="FILE.yaml",
                       help="a ManeuverScenario YAML file (design, controller, dtheta_deg, ...)")
    out = parser.add_argument_group("output")
    out.add_argument("--json", action="store_true", help="print the summary as JSON")
    out.add_argument("--plot", default=None, metavar="FILE.png",
                     help="write the time histories (angles, torque, motor speed) to a figure")
    out.add_argument("--html", default=None, metavar="FILE.html",
                     help="write a self-contained Meshcat replay of the maneuver")
    parser.set_defaults(func=run)


def _load_scenario(path) -> ManeuverScenario:
    if path is None:
        return ManeuverScenario()
    if not Path(path).is_file():
        raise CliError(f"--scenario {path}: no such file")
    try:
        return load_scenario(filename=str(path))
    except DrakeTailError as err:
        message = str(err)
        if err.field in _DESIGN_FIELDS:  # a design field failed validation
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

    torque_limit = pick(args.torque_limit, scenario.torque_limit)
    if torque_limit is not None and (math.isnan(torque_limit) or torque_limit <= 0):
        raise CliError(f"--torque-limit = {torque_limit:g}: accepted range > 0 N m "
                       "(or 'none' for unlimited)")
    return dataclasses.replace(
        scenario, design=params, controller=pick(args.controller, scenario.controller),
        dtheta_deg=finite("--dtheta-deg", pick(args.dtheta_deg, scenario.dtheta_deg)),
        duration=finite("--duration", pick(args.duration, scenario.duration), positive=True),
        q0_deg=finite("--q0-deg", pick(args.q0_deg, scenario.q0_deg)),
        body_rate=finite("--body-rate", pick(args.body_rate, scenario.body_rate)),
        tail_sweep_deg=finite("--tail-sweep-deg",
                              pick(args.tail_sweep_deg, scenario.tail_sweep_deg)),
        torque_limit=None if torque_limit is None or math.isinf(torque_limit) else torque_limit)


_UNITS = {
    "duration": "s", "simulated_time": "s", "initial_momentum": "kg m^2/s",
    "peak_torque": "N m", "peak_commanded_torque": "N m", "peak_motor_speed": "rad/s",
    "peak_power": "W", "tail_sweep": "rad", "body_rotation": "rad",
    "final_body_angle_error": "rad", "final_hinge_angle_error": "rad",
    "final_body_rate": "rad/s", "final_hinge_rate": "rad/s", "tracking_error": "rad",
    "momentum_drift": "kg m^2/s", "hinge_angle_min": "rad", "hinge_angle_max": "rad",
    "torque_limit": "N m",
}
_TABLE_KEYS = ("controller", "duration", "initial_momentum", "peak_torque", "peak_motor_speed",
               "peak_power", "body_rotation", "tail_sweep", "final_body_angle_error",
               "final_hinge_angle_error", "tracking_error", "momentum_drift", "torque_limit",
               "saturated", "singular")


def run(args) -> int:
    scenario = resolve(args)
    plot = None if args.plot is None else check_output_path("--plot", args.plot,
                                                            figure_suffixes())
    html = None if args.html is None else check_output_path("--html", args.html,
                                                            {"html", "htm"})
    summary = run_maneuver(scenario=scenario, plot=plot, html=html, scenario_file=args.scenario)
    if args.json:
        print_json(summary)
        return 0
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
        rows.append((key, value, _UNITS.get(key, "") if not isinstance(value, str) else ""))
    rows.append(("wall_time", summary["wall_time"], "s"))
    print_table(rows, title=title)
    for path in summary["outputs"].values():
        if path is not None:
            print(f"wrote {path}")
    return 0
