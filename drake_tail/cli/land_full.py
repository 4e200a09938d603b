"""``drake-tail land --plant full``: the full robot of a robot file's ``model:`` section lands
in 3D (:func:`drake_tail.apps.full_land.run_full_land`); the flags, the ``--json`` keys and the
exit codes are ``land``'s."""

import math

from drake_tail.cli.common import (
    CliError,
    output_paths,
    print_json,
    print_table,
    print_written,
)
from drake_tail.cli.inputs import Inputs, finish, record_liftoff
from drake_tail.cli.lazy import lazy
from drake_tail.model import bounds
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.hinge_start import LANDING_Q0_RULE

run_full_land = lazy("drake_tail.apps.full_land", "run_full_land")
FlightScenario = lazy("drake_tail.drake.flight_scenario", "FlightScenario")

__all__ = ["FULL_LEG_KP", "FULL_LEG_KD", "add_full_plant_flags", "check_plant_flags",
           "full_leg_gains",
           "note_q0_rule", "print_landing", "report_landing", "run_full",
           "scenario_inputs"]

#: The full plant's default leg PD gains [N m/rad], [N m s/rad] (``flight --plant full``'s).
FULL_LEG_KP = 300.0
FULL_LEG_KD = 3.0


def add_full_plant_flags(parser) -> None:
    """``--plant template|full`` and the full robot's leg gains."""
    group = parser.add_argument_group("plant (full: the robot file's own model in 3D)")
    group.add_argument("--plant", choices=("template", "full"), default="template",
                       help="land the planar quadruped (template, default) or the full robot of "
                            "the robot file's model: section in 3D (its own feet)")
    group.add_argument("--leg-kp", type=float, default=None, metavar="N_M_RAD",
                       help=f"full plant: leg PD stiffness [N m/rad] ({FULL_LEG_KP:g})")
    group.add_argument("--leg-kd", type=float, default=None, metavar="N_M_S_RAD",
                       help=f"full plant: leg PD damping [N m s/rad] ({FULL_LEG_KD:g})")


def check_plant_flags(args) -> None:
    """``--leg-kp``/``--leg-kd`` only with ``--plant full``; the full plant needs ``--robot``.

    Raises:
        CliError: naming the flag.
    """
    if args.plant == "template":
        for flag in ("leg_kp", "leg_kd"):
            if getattr(args, flag) is not None:
                raise CliError(f"--{flag.replace('_', '-')}: only with --plant full")
        return
    if args.robot is None:
        raise CliError("--plant full: needs --robot FILE.yaml with a model: section (write one "
                       "with drake-tail import-robot MODEL --out FILE.yaml)")
    if args.leg_policy not in (None, "body"):
        raise CliError(f"--leg-policy {args.leg_policy}: the full robot's legs hold the "
                       "landing pose in the body frame (body) only")
    if args.contact_model not in (None, "point"):
        raise CliError(f"--contact-model {args.contact_model}: the full robot lands with point "
                       "contact only")


def note_q0_rule(summary: dict) -> None:
    """Name the landing's rule in the ``inputs`` block's ``q0_deg`` when it is the default."""
    entry = summary.get("inputs", {}).get("q0_deg")
    if entry is not None and entry["source"] == "default":
        entry["rule"] = LANDING_Q0_RULE


def print_landing(summary: dict, *, title: str, roll: bool = False) -> None:
    """``land``'s text output of a landing's ``summary`` (``roll``: the full robot's final roll
    too): the verdict's table, the failure causes, the warnings and the files written."""
    td = summary["touchdown"]
    rows = [("success", summary["success"], ""),
            ("first contact", summary["first_contact_time"], "s"),
            ("contact order", " > ".join(summary["contact_order"]), ""),
            ("touchdown pitch", None if td["pitch"] is None else math.degrees(td["pitch"]),
             "deg"),
            ("touchdown pitch rate", td["pitch_rate"], "rad/s"),
            ("final pitch", math.degrees(summary["final_pitch"]), "deg")]
    if roll:
        rows.append(("final roll", math.degrees(summary["final_roll"]), "deg"))
    rows += [("peak foot force", summary["peak_foot_force"], "N"),
             ("peak joint torque", summary["peak_joint_torque"], "N m"),
             ("final normal force", summary["final_normal_force"], "N"),
             ("weight", summary["weight"], "N")]
    print_table(rows, title=title)
    if not summary["success"]:
        print(f"LANDING FAILED: {', '.join(summary['failure_causes'])}")
    for warning in summary["warnings"]:
        print(f"warning: {warning}")
    print_written(summary["outputs"])


def scenario_inputs(inputs, scenario, landing_given: set) -> None:
    """Add the landing scenario's settings to ``inputs`` (source flag when ``landing_given``
    names them, else default)."""
    for name, value, unit in (
            ("mu", scenario.contact.mu, "1"), ("time_step", scenario.plant.time_step, "s"),
            ("contact_model", scenario.plant.contact_model, ""),
            ("settle_time", scenario.settle_time, "s"), ("leg_policy", scenario.leg_policy, ""),
            ("stance_policy", scenario.stance_policy, "")):
        inputs.add(name, value, unit, "flag" if name in landing_given else "default")


def report_landing(args, summary: dict, inputs, scenario, landing_given: set, *, params,
                   warnings: list, full: bool = False) -> int:
    """Finish ``land``'s ``summary`` (the scenario's inputs, the contract's blocks, the q0 rule)
    and print it as JSON or text; return the exit code (0 landed, 1 failed)."""
    scenario_inputs(inputs, scenario, landing_given)
    finish("land", summary, inputs, params=params, warnings=warnings)
    note_q0_rule(summary)
    status = 0 if summary["success"] else 1
    if args.json:
        print_json(summary)
    elif full:
        print_landing(summary, title=f"drake-tail land ({summary['appendage']}, full robot "
                      "in 3D)", roll=True)
    else:
        print_landing(summary, title=f"drake-tail land ({summary['appendage']})")
    return status


def full_leg_gains(args, robot) -> tuple:
    """``(kp, kd)`` of ``--plant full``: the flags' leg gains within the bounds of
    :mod:`drake_tail.model.bounds` (default :data:`FULL_LEG_KP`, :data:`FULL_LEG_KD`), once the
    robot file is known to have a ``model:`` section.

    Raises:
        CliError: naming the flag, or the robot file without a model.
    """
    if robot.model is None:
        raise CliError(f"--plant full: the robot file {args.robot} has no model: section (write "
                       "one with drake-tail import-robot MODEL --out FILE.yaml)")
    kp, kd = FULL_LEG_KP, FULL_LEG_KD
    try:  # the bounds of model/bounds.py, named by the flag
        if args.leg_kp is not None:
            kp = bounds.check("leg_kp", args.leg_kp, name="--leg-kp")
        if args.leg_kd is not None:
            kd = bounds.check("leg_kd", args.leg_kd, name="--leg-kd")
    except DrakeTailError as err:
        raise CliError(str(err)) from None
    return kp, kd


def run_full(args, *, robot, fields: dict, sources: dict, scenario, landing_given: set) -> int:
    """``land --plant full`` after ``land``'s flags were read (``fields``: the lift-off
    fields, ``sources`` theirs; ``scenario`` the landing settings, ``landing_given`` the ones
    the flags set)."""
    kp, kd = full_leg_gains(args, robot)
    plot, html, csv = output_paths(args)
    summary = run_full_land(robot=robot, appendage=args.appendage, scenario=scenario, kp=kp,
                            kd=kd, plot=plot, html=html, csv=csv,
                            csv_dt=0.0 if args.csv_dt is None else args.csv_dt, **fields)
    inputs = Inputs(args)
    params = robot.params()
    inputs.design(params, args, robot=robot)
    if args.appendage == "none":
        inputs.add("appendage", "none", "", "flag")
    inputs.motor(robot.motor_model(), args, robot=robot)
    inputs.hinge(robot.hinge_range(), args, robot=robot, default=True)
    flight = FlightScenario.from_robot(
        robot, **{**fields, "q0": summary["full_robot"]["q0"]}).resolved()  # the one flown
    warnings = summary.pop("warnings")
    if sources.get("flight_time") is None and sources.get("vz") is None:
        sources = {**sources, "flight_time": "default"}
    warnings += record_liftoff(inputs, flight, sources)
    spec = robot.model
    for name, value, unit, given in (
            ("rate_error", flight.liftoff_rate_offset, "rad/s", args.rate_error is not None),
            ("noise", flight.noise, "rad", args.noise is not None),
            ("seed", flight.seed, "", args.seed is not None),
            ("leg_kp", kp, "N m/rad", args.leg_kp is not None),
            ("leg_kd", kd, "N m s/rad", args.leg_kd is not None)):
        inputs.add(name, value, unit, "flag" if given else "default")
    inputs.add("plant", "full", "", "flag")
    for name, value, unit in (("model", spec.path, ""), ("mount", list(spec.mount), "m"),
                              ("forward", spec.forward, ""),
                              ("flight_pose", dict(spec.flight_pose), "rad"),
                              ("landing_pose", dict(spec.landing_pose), "rad")):
        inputs.add(name, value, unit, "robot file")
    return report_landing(args, summary, inputs, scenario, landing_given, params=params,
                          warnings=warnings, full=True)
