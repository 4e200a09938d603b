"""``drake-tail landing-study``: success against the lift-off pitch-rate error for tail, wheel
and none (:func:`drake_tail.apps.landing_study.run_landing_study`)."""

import argparse
import re

from drake_tail.cli.common import (
    CliError,
    add_execution_flags,
    add_liftoff_flags,
    add_robot_flags,
    finite,
    liftoff_fields,
    print_json,
    print_table,
    processes_from_args,
)
from drake_tail.cli.land import add_landing_flags, landing_robot, landing_scenario
from drake_tail.cli.lazy import lazy
from drake_tail.model.constants import APPENDAGE_MODES, DEFAULT_RATE_ERRORS

input_entry = lazy("drake_tail.apps.land", "input_entry")
landing_flight_fields = lazy("drake_tail.apps.land", "landing_flight_fields")
run_landing_study = lazy("drake_tail.apps.landing_study", "run_landing_study")

__all__ = ["STUDY_DEFAULTS", "register", "run"]

DESCRIPTION = """\
How much does the tail or the wheel widen the range of lift-off pitch-rate errors the robot
survives, landing on its feet? For each appendage (tail and wheel: the paper's pairing of equal
inertia about the hinge on the same body, legs and motor; none: the appendage's mass a lump) and
each --rate-errors value [rad/s], --samples landings on Drake's SAP contact differ by seeded draws
(the controller's model error, a rate jitter, the noise seed; the same draws for every appendage).
Output: the success rate with its Wilson 95 % interval per point, the surviving range (the errors
around 0 landed at >= 90 %), a figure and the tables, in --out. Bitwise reproducible by --seed, on
a local pool or --scheduler (Dask). Exit codes: 0 done, 2 bad input."""


def _floats(text):
    try:
        return tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give numbers separated by commas") from None


def _names(text):
    names = tuple(v.strip() for v in text.split(",") if v.strip())
    for name in names:
        if name not in APPENDAGE_MODES:
            raise argparse.ArgumentTypeError(
                f"{name!r}: accepted {', '.join(APPENDAGE_MODES)}")
    return names


#: The study flags' defaults (a flag left out takes these; its ``inputs`` source is
#: ``default``).
STUDY_DEFAULTS = {"samples": 4, "rate_errors": DEFAULT_RATE_ERRORS,
                  "appendages": ("tail", "wheel", "none"), "seed": 0, "model_error": 0.1,
                  "rate_jitter": 0.1, "noise": 0.0}

#: argparse reads a value such as ``-0.5,0,0.5`` as an unknown flag; this subcommand has no
#: flag that looks like a number, so a leading minus sign followed by a digit or a dot starts
#: a value (``--rate-errors -0.5,0,0.5`` works like ``--rate-errors=-0.5,0,0.5``).
_NEGATIVE_VALUE = re.compile(r"^-\.?\d")


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "landing-study", help="landing success vs lift-off rate error for tail, wheel and none",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser._negative_number_matcher = _NEGATIVE_VALUE  # see _NEGATIVE_VALUE
    d = STUDY_DEFAULTS
    group = parser.add_argument_group("study")
    group.add_argument("--samples", type=int, default=None,
                       help=f"landings per point ({d['samples']})")
    group.add_argument("--rate-errors", type=_floats, default=None, metavar="A,B,...",
                       help="lift-off pitch-rate errors [rad/s], e.g. -0.5,0,0.5 (default "
                       + ",".join(f"{v:g}" for v in d["rate_errors"]) + ")")
    group.add_argument("--appendages", type=_names, default=None, metavar="LIST",
                       help="any of tail,wheel,none (all three)")
    group.add_argument("--seed", type=int, default=None, help=f"the study's seed ({d['seed']})")
    group.add_argument("--model-error", type=float, default=None,
                       help="uniform relative error of the controller's m1, size, I0, r "
                            f"({d['model_error']:g})")
    group.add_argument("--rate-jitter", type=float, default=None, metavar="RAD_S",
                       help="uniform lift-off rate jitter on top of each error [rad/s] "
                            f"({d['rate_jitter']:g})")
    group.add_argument("--noise", type=float, default=None,
                       help=f"std of the angle measurement noise [rad] ({d['noise']:g})")
    add_liftoff_flags(parser.add_argument_group("lift-off and flight"))
    add_landing_flags(parser)
    add_robot_flags(parser, hinge_range_flags=False)
    add_execution_flags(parser, default_out="landing_study",
                        json_help="print rows and surviving ranges as JSON")
    parser.set_defaults(func=run)


def run(args) -> int:
    robot, robot_given = landing_robot(args)
    given = {name for name in STUDY_DEFAULTS if getattr(args, name) is not None}
    study = {name: (getattr(args, name) if name in given else value)
             for name, value in STUDY_DEFAULTS.items()}
    if not 1 <= study["samples"] <= 100000:
        raise CliError(f"--samples = {study['samples']}: accepted range 1 .. 100000")
    for name in ("model_error", "rate_jitter", "noise"):
        finite("--" + name.replace("_", "-"), study[name], nonnegative=True)
    fields = landing_flight_fields(True, liftoff_fields(args, {}))
    scenario, landing_given = landing_scenario(args)
    given |= landing_given
    given |= {field for flag, field in (("body_rate", "body_rate"),
                                        ("flight_time", "time_of_flight"), ("vz", "vz"))
              if getattr(args, flag) is not None}
    given |= {name for name in ("gear_ratio", "rotor_inertia", "motor_stall_torque",
                                "motor_free_speed") if getattr(args, name) is not None}
    result = run_landing_study(
        args.out, robot=robot, scheduler=args.scheduler, processes=processes_from_args(args),
        progress=not args.no_progress, appendages=study["appendages"],
        rate_errors=study["rate_errors"], samples=study["samples"], seed=study["seed"],
        model_error=study["model_error"], rate_jitter=study["rate_jitter"],
        noise=study["noise"], scenario=scenario, **fields)
    source = "robot file" if robot_given else "default"

    def entry(name, value, from_robot=False):
        return input_entry(name, value, given=given, robot_source=source,
                           from_robot=from_robot)

    params = robot.params()
    inputs = {"robot": {"value": args.robot or "paper_tail (shipped)", "unit": "-",
                        "source": "flag" if robot_given else "default"},
              "m0": entry("m0", params.m0, True), "I0": entry("I0", params.I0, True),
              "m1": entry("m1", params.m1, True),
              "leg_mass": entry("leg_mass", robot.legs_model().mass, robot.legs is not None)}
    for name in STUDY_DEFAULTS:
        value = study[name]
        inputs[name] = entry(name, list(value) if isinstance(value, tuple) else value)
    inputs["body_rate"] = entry("body_rate", fields["body_rate"])
    if "time_of_flight" in fields:
        inputs["time_of_flight"] = entry("time_of_flight", fields["time_of_flight"])
    if "vz" in fields:
        inputs["vz"] = entry("vz", fields["vz"])
    inputs["mu"] = entry("mu", scenario.contact.mu)
    inputs["time_step"] = entry("time_step", scenario.plant.time_step)
    inputs["contact_model"] = entry("contact_model", scenario.plant.contact_model)
    inputs["settle_time"] = entry("settle_time", scenario.settle_time)
    inputs["leg_policy"] = entry("leg_policy", scenario.leg_policy)
    if robot.motor is not None:
        inputs["gear_ratio"] = entry("gear_ratio", robot.motor.gear_ratio, True)
    warnings = []
    if robot.legs is None:
        warnings.append(f"no legs in the robot file: the default light legs "
                        f"({robot.legs_model().mass:g} kg) were added")
    broken = sum(row["failure_causes"].get("error", 0) for row in result["rows"])
    if broken:
        warnings.append(f"{broken} landing(s) could not be set up or integrated (counted as "
                        "failed; landings.csv names the error)")
    summary = {**result, "inputs": inputs, "warnings": warnings}
    if args.json:
        print_json(summary)
        return 0
    rows = [(f"{row['appendage']} {row['rate_error']:+g} rad/s",
             f"{row['success_rate']:.2f} [{row['ci_low']:.2f}, {row['ci_high']:.2f}]", "")
            for row in result["rows"]]
    print_table(rows, title="landing success (Wilson 95 %)")
    for name, span in result["surviving_range"].items():
        print(f"surviving range {name}: "
              + ("none at >= 90 %" if span is None else f"{span[0]:g} .. {span[1]:g} rad/s"))
    for path in result["files"].values():
        print(f"wrote {path}")
    return 0
