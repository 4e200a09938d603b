"""``drake-tail landing-study``: success against the lift-off pitch-rate error for tail, wheel
and none (:func:`drake_tail.apps.landing_study.run_landing_study`)."""

import argparse

from drake_tail.analysis.landing_study import DEFAULT_RATE_ERRORS
from drake_tail.apps.land import landing_flight_fields
from drake_tail.apps.landing_study import run_landing_study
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
    robot_from_args,
)
from drake_tail.cli.land import add_landing_flags, landing_scenario
from drake_tail.drake.legged.plant import APPENDAGE_MODES
from drake_tail.io.robot_file import shipped_robot

__all__ = ["register", "run"]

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


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "landing-study", help="landing success vs lift-off rate error for tail, wheel and none",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    group = parser.add_argument_group("study")
    group.add_argument("--samples", type=int, default=4, help="landings per point (4)")
    group.add_argument("--rate-errors", type=_floats, default=DEFAULT_RATE_ERRORS,
                       metavar="A,B,...", help="lift-off pitch-rate errors [rad/s] (default "
                       + ",".join(f"{v:g}" for v in DEFAULT_RATE_ERRORS) + ")")
    group.add_argument("--appendages", type=_names, default=("tail", "wheel", "none"),
                       metavar="LIST", help="any of tail,wheel,none (all three)")
    group.add_argument("--seed", type=int, default=0, help="the study's seed (0)")
    group.add_argument("--model-error", type=float, default=0.1,
                       help="uniform relative error of the controller's m1, size, I0, r (0.1)")
    group.add_argument("--rate-jitter", type=float, default=0.1, metavar="RAD_S",
                       help="uniform lift-off rate jitter on top of each error [rad/s] (0.1)")
    group.add_argument("--noise", type=float, default=0.0,
                       help="std of the angle measurement noise [rad] (0)")
    add_liftoff_flags(parser.add_argument_group("lift-off and flight"))
    add_landing_flags(parser)
    add_robot_flags(parser, hinge_range_flags=False)
    add_execution_flags(parser, default_out="landing_study",
                        json_help="print rows and surviving ranges as JSON")
    parser.set_defaults(func=run)


def run(args) -> int:
    robot = robot_from_args(args)
    robot_given = robot is not None
    robot = robot or shipped_robot("paper_tail")
    if not 1 <= args.samples <= 100000:
        raise CliError(f"--samples = {args.samples}: accepted range 1 .. 100000")
    finite("--model-error", args.model_error, nonnegative=True)
    finite("--rate-jitter", args.rate_jitter, nonnegative=True)
    finite("--noise", args.noise, nonnegative=True)
    fields = landing_flight_fields(True, liftoff_fields(args, {}))
    scenario, given = landing_scenario(args)
    study = run_landing_study(
        args.out, robot=robot, scheduler=args.scheduler, processes=processes_from_args(args),
        progress=not args.no_progress, appendages=args.appendages,
        rate_errors=args.rate_errors, samples=args.samples, seed=args.seed,
        model_error=args.model_error, rate_jitter=args.rate_jitter, noise=args.noise,
        scenario=scenario, **fields)
    inputs = {
        "robot": {"value": args.robot or "paper_tail (shipped)", "unit": "-",
                  "source": "flag" if robot_given else "default"},
        "samples": {"value": args.samples, "unit": "1", "source": "flag"},
        "rate_errors": {"value": list(args.rate_errors), "unit": "rad/s", "source": "flag"},
        "appendages": {"value": list(args.appendages), "unit": "-", "source": "flag"},
        "seed": {"value": args.seed, "unit": "-", "source": "flag"},
        "model_error": {"value": args.model_error, "unit": "1", "source": "flag"},
        "rate_jitter": {"value": args.rate_jitter, "unit": "rad/s", "source": "flag"},
        "noise": {"value": args.noise, "unit": "rad", "source": "flag"},
        "body_rate": {"value": fields["body_rate"], "unit": "rad/s",
                      "source": "flag" if args.body_rate is not None else "default"},
        "mu": {"value": scenario.contact.mu, "unit": "1",
               "source": "flag" if "mu" in given else "default"},
        "time_step": {"value": scenario.plant.time_step, "unit": "s",
                      "source": "flag" if "time_step" in given else "default"},
    }
    summary = {**study, "inputs": inputs, "warnings": []}
    if args.json:
        print_json(summary)
        return 0
    rows = [(f"{row['appendage']} {row['rate_error']:+g} rad/s",
             f"{row['success_rate']:.2f} [{row['ci_low']:.2f}, {row['ci_high']:.2f}]", "")
            for row in study["rows"]]
    print_table(rows, title="landing success (Wilson 95 %)")
    for name, span in study["surviving_range"].items():
        print(f"surviving range {name}: "
              + ("none at >= 90 %" if span is None else f"{span[0]:g} .. {span[1]:g} rad/s"))
    for path in study["files"].values():
        print(f"wrote {path}")
    return 0
