"""``drake-tail holonomy``: is the momentum constraint holonomic for this design and h0?
(paper III.C-E; the result is :func:`drake_tail.analysis.holonomy_report.holonomy_report`)."""

import math

from drake_tail.cli.common import (
    CliError,
    add_param_flags,
    add_robot_flags,
    finite,
    params_from_args,
    print_json,
    print_table,
    robot_from_args,
)
from drake_tail.cli.inputs import Inputs, finish, print_robot
from drake_tail.cli.lazy import lazy

holonomy_report = lazy("drake_tail.analysis.holonomy_report", "holonomy_report")

__all__ = ["UNITS", "register", "run"]

#: Units of the report's numbers.
UNITS = {"parameters": "SI (kg, m, kg m^2, kg m^2/s)", "condition_value": "kg m^2/s (a function "
         "of q [rad])", "q_from": "rad", "q_to": "rad", "q_from_deg": "deg", "q_to_deg": "deg",
         "body_rotation": "rad", "body_rotation_deg": "deg", "q_min": "rad", "q_max": "rad"}


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "holonomy",
        help="classify the momentum constraint (holonomic / rheonomic / nonholonomic)",
        description="Evaluate the integrability condition of eq. (6), 2 mu h0 r l sin q "
                    "(docs/errata.md item 6), for a design and an initial angular momentum h0, "
                    "classify the constraint (paper III.C-E) and, with --q-from-deg/--q-to-deg, "
                    "give the body rotation of the hinge sweep from the closed form eq. (8) where "
                    "it exists. With --robot FILE.yaml the design and the hinge stops come from "
                    "the robot file; a sweep past a stop is reported (the robot cannot make "
                    "it). Exit codes: 0 done, 1 the sweep leaves the robot's hinge range, 2 bad "
                    "input, 130/143 interrupted.")
    add_param_flags(parser)
    add_robot_flags(parser)
    parser.add_argument("--h0", type=float, default=0.0,
                        help="initial angular momentum about the system CoM [kg m^2/s] (0)")
    parser.add_argument("--q-from-deg", type=float, default=None,
                        help="hinge angle at the start of a sweep [deg] (with --q-to-deg)")
    parser.add_argument("--q-to-deg", type=float, default=None,
                        help="hinge angle at the end of a sweep [deg] (unwrapped: 720 = 2 turns)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.set_defaults(func=run)


def run(args) -> int:
    robot = robot_from_args(args)
    params = robot.params() if robot is not None else params_from_args(args)
    hinge = robot.hinge_range() if robot is not None else None
    h0 = finite("--h0", args.h0)
    finite("--q-from-deg", args.q_from_deg)
    finite("--q-to-deg", args.q_to_deg)
    if (args.q_from_deg is None) != (args.q_to_deg is None):
        given = "--q-from-deg" if args.q_from_deg is not None else "--q-to-deg"
        raise CliError(f"{given}: a sweep needs both --q-from-deg and --q-to-deg")
    sweep = args.q_from_deg is not None
    report = holonomy_report(params, h0, q_from=math.radians(args.q_from_deg) if sweep else None,
                             q_to=math.radians(args.q_to_deg) if sweep else None, hinge=hinge)
    if sweep:
        report["q_from_deg"] = float(args.q_from_deg)
        report["q_to_deg"] = float(args.q_to_deg)
        if report["body_rotation"] is not None:
            report["body_rotation_deg"] = math.degrees(report["body_rotation"])
    inputs = Inputs(args)
    inputs.design(params, args, robot=robot)
    inputs.hinge(hinge, args, robot=robot)
    inputs.add("h0", h0, "kg m^2/s", "flag" if h0 != 0.0 else "default")
    if sweep:
        inputs.add("q_from_deg", float(args.q_from_deg), "deg", "flag")
        inputs.add("q_to_deg", float(args.q_to_deg), "deg", "flag")
    status = 1 if report.get("hinge_range_exceeded") else 0
    if args.json:
        print_json(finish("holonomy", report, inputs, params=params, units=UNITS))
        return status
    finish("holonomy", None, inputs, params=params)
    print_robot(args)
    p = report["parameters"]
    print(f"{p['appendage']}: m0 = {p['m0']:g} kg, I0 = {p['I0']:g} kg m^2, m1 = {p['m1']:g} kg, "
          f"I1 = {p['I1']:g} kg m^2, r = {p['r']:g} m, l = {p['l']:g} m, h0 = {p['h0']:g} kg m^2/s")
    print(f"integrability condition (6): {report['condition']} = {report['condition_value']}")
    print(f"constraint: {report['constraint']}"
          + (f", closed form {report['closed_form']}" if report["closed_form"] else ""))
    print(f"reason: {report['reason']}")
    if sweep:
        title = f"hinge sweep {args.q_from_deg:g} deg -> {args.q_to_deg:g} deg:"
        if report["body_rotation"] is not None:
            print_table([("body rotation", report["body_rotation"], "rad"),
                         ("", report["body_rotation_deg"], "deg")], title=title)
        else:
            print(title)
            print("  body rotation: not determined by the end points; "
                  + report["body_rotation_note"])
        if report.get("hinge_range_exceeded"):
            print(f"HINGE RANGE EXCEEDED: the sweep leaves the hinge range "
                  f"{math.degrees(report['q_min']):.4g} .. {math.degrees(report['q_max']):.4g} "
                  "deg; the robot cannot make it")
    return status
