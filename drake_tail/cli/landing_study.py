"""``drake-tail landing-study``: success against the lift-off pitch-rate error for tail, wheel
and none (:func:`drake_tail.apps.landing_study.run_landing_study`)."""

import argparse

from drake_tail.cli.common import (
    CliError,
    accept_negative_values,
    add_execution_flags,
    add_liftoff_flags,
    add_robot_flags,
    finite,
    print_json,
    print_table,
    processes_from_args,
)
from drake_tail.cli.inputs import Inputs, finish, record_liftoff
from drake_tail.cli.land import (
    add_landing_flags,
    landing_fields,
    landing_q0_help,
    landing_robot,
    landing_scenario,
    resolved_liftoff,
)
from drake_tail.cli.land_full import (
    add_full_plant_flags,
    check_plant_flags,
    full_leg_gains,
    note_q0_rule,
    scenario_inputs,
)
from drake_tail.cli.lazy import lazy
from drake_tail.model import bounds
from drake_tail.model.constants import APPENDAGE_MODES, DEFAULT_RATE_ERRORS
from drake_tail.model.errors import DrakeTailError

run_landing_study = lazy("drake_tail.apps.landing_study", "run_landing_study")
check_discrete_steps = lazy("drake_tail.drake.step_budget", "check_discrete_steps")
flight_time = lazy("drake_tail.model.flight_phase", "flight_time")

__all__ = ["STUDY_DEFAULTS", "register", "run"]

DESCRIPTION = """\
How much does the tail or the wheel widen the range of lift-off pitch-rate errors the robot
survives, landing on its feet? For each appendage (tail and wheel: the paper's pairing of equal
inertia about the hinge on the same body, legs and motor; none: the appendage's mass a lump) and
each --rate-errors value [rad/s], --samples landings on Drake's SAP contact differ by seeded draws
(the controller's model error, a rate jitter, the noise seed; the same draws for every appendage).
Output: the success rate with its Wilson 95 % interval per point, the surviving range (the errors
around 0 landed at >= 90 %), a figure and the tables, in --out. Bitwise reproducible by --seed, on
a local pool or --scheduler (Dask). --plant full lands the robot file's own model in 3D (its
appendage and none; the draws are the rate jitter and the noise seed). Exit codes: 0 done, 1 a
landing could not be integrated (it counts as failed; landings.csv names the error), 2 bad
input."""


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

#: Units of the study's own inputs.
STUDY_UNITS_OF_INPUTS = {"samples": "1", "rate_errors": "rad/s", "appendages": "",
                         "seed": "", "model_error": "1", "rate_jitter": "rad/s", "noise": "rad"}


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "landing-study", help="landing success vs lift-off rate error for tail, wheel and none",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    accept_negative_values(parser)  # --rate-errors -0.5,0,0.5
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
    add_full_plant_flags(parser)
    add_robot_flags(parser, hinge_range_flags=False)
    landing_q0_help(parser)
    add_execution_flags(parser, default_out="landing_study",
                        json_help="print rows and surviving ranges as JSON")
    parser.set_defaults(func=run)


def _full_plant(args, robot, defaults: dict) -> tuple:
    """``(defaults, plant options)`` of ``--plant full``: the study's defaults for the full
    robot (its own appendage and none, no model error) and the leg gains, checked by flag."""
    kp, kd = full_leg_gains(args, robot)
    own = robot.params().appendage
    if args.appendages is not None:
        for name in args.appendages:
            if name not in (own, "none"):
                raise CliError(f"--appendages: {name!r}; the full robot lands with its own "
                               f"appendage ({own}) or none")
    if args.model_error not in (None, 0.0):
        raise CliError(f"--model-error = {args.model_error:g}: with --plant full the landing "
                       "draws no controller model error (accepted: 0, or leave it out)")
    return ({**defaults, "appendages": (own, "none"), "model_error": 0.0},
            {"plant": "full", "kp": kp, "kd": kd})


def run(args) -> int:
    check_plant_flags(args)
    robot, robot_given = landing_robot(args)
    defaults, plant = STUDY_DEFAULTS, {}
    if args.plant == "full":
        defaults, plant = _full_plant(args, robot, STUDY_DEFAULTS)
    given = {name for name in defaults if getattr(args, name) is not None}
    study = {name: (getattr(args, name) if name in given else value)
             for name, value in defaults.items()}
    if not 1 <= study["samples"] <= 100000:
        raise CliError(f"--samples = {study['samples']}: accepted range 1 .. 100000")
    if not study["appendages"]:
        raise CliError("--appendages: give at least one of tail, wheel, none")
    if not 0 <= study["seed"] < 2 ** 32:
        raise CliError(f"--seed = {study['seed']}: accepted range 0 .. 2^32 - 1 (an integer)")
    landings = study["samples"] * len(study["rate_errors"]) * len(study["appendages"])
    try:
        bounds.check_count("landings", landings,
                           name="--samples x --rate-errors x --appendages")
    except DrakeTailError as err:
        raise CliError(str(err)) from None
    for name in ("model_error", "rate_jitter", "noise"):
        finite("--" + name.replace("_", "-"), study[name], nonnegative=True)
    # a study's landings leave at rest unless the flags or the robot file say otherwise
    fields, sources = landing_fields(args, robot, True)
    scenario, landing_given = landing_scenario(args)
    vz = resolved_liftoff(robot, fields).vz
    check_discrete_steps(2 * flight_time(vz, z0=0.0, z_td=0.0) + 0.25 + scenario.settle_time,
                         scenario.plant.time_step, field="time_step",
                         what="each landing's horizon (2 x flight time + 0.25 s + settle_time)")
    result = run_landing_study(
        args.out, robot=robot, scheduler=args.scheduler, processes=processes_from_args(args),
        progress=not args.no_progress, appendages=study["appendages"],
        rate_errors=study["rate_errors"], samples=study["samples"], seed=study["seed"],
        model_error=study["model_error"], rate_jitter=study["rate_jitter"],
        noise=study["noise"], scenario=scenario, **plant, **fields)
    from_file = robot if robot_given else None
    inputs = Inputs(args)
    inputs.add("robot", args.robot or "paper_tail (shipped)", "",
               "flag" if robot_given else "default")
    params = robot.params()
    inputs.design(params, args, robot=from_file)
    if plant:
        spec = robot.model
        inputs.add("plant", "full", "", "flag")
        inputs.add("leg_kp", plant["kp"], "N m/rad", "flag" if args.leg_kp is not None
                   else "default")
        inputs.add("leg_kd", plant["kd"], "N m s/rad", "flag" if args.leg_kd is not None
                   else "default")
        inputs.add("model", spec.path, "", "robot file")
    else:
        inputs.add("leg_mass", robot.legs_model().mass, "kg",
                   "robot file" if robot_given and robot.legs is not None else "default")
    inputs.motor(robot.motor_model(), args, robot=from_file)
    for name, unit in STUDY_UNITS_OF_INPUTS.items():
        value = study[name]
        inputs.add(name, list(value) if isinstance(value, tuple) else value, unit,
                   "flag" if name in given else "default")
    flight = resolved_liftoff(robot, fields)
    if sources.get("flight_time") is None and sources.get("vz") is None:
        sources = {**sources, "flight_time": "default"}
    warnings = record_liftoff(inputs, flight, sources)
    scenario_inputs(inputs, scenario, landing_given)
    if robot.legs is None and not plant:
        warnings.append(f"no legs in the robot file: the default light legs "
                        f"({robot.legs_model().mass:g} kg) were added")
    broken = sum(row["failure_causes"].get("error", 0) for row in result["rows"])
    if broken:
        warnings.append(f"{broken} landing(s) could not be set up or integrated (counted as "
                        "failed; landings.csv names the error)")
    summary = finish("landing-study", dict(result) if args.json else None, inputs,
                     params=params, warnings=warnings)
    if summary is not None:
        note_q0_rule(summary)
    status = 1 if broken else 0  # a landing that could not be integrated: a failed check
    if args.json:
        print_json(summary)
        return status
    rows = [(f"{row['appendage']} {row['rate_error']:+g} rad/s",
             f"{row['success_rate']:.2f} [{row['ci_low']:.2f}, {row['ci_high']:.2f}]", "")
            for row in result["rows"]]
    print_table(rows, title="landing success (Wilson 95 %)")
    for name, span in result["surviving_range"].items():
        print(f"surviving range {name}: "
              + ("none at >= 90 %" if span is None else f"{span[0]:g} .. {span[1]:g} rad/s"))
    for path in result["files"].values():
        print(f"wrote {path}")
    return status
