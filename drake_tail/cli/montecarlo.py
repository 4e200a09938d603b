"""``drake-tail montecarlo``: flight robustness against model error, lift-off rate error and
measurement noise, on a local process pool or a Dask cluster
(:func:`drake_tail.apps.montecarlo.run_monte_carlo`)."""

import argparse
import math
import os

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
    scheduler_errors,
)
from drake_tail.cli.flight import (
    add_control_flags,
    control_fields,
    estimator_from_args,
    liftoff_error,
)
from drake_tail.cli.inputs import (
    Inputs,
    finish,
    gains_from_args,
    liftoff_from_robot,
    print_robot,
    rate_noise_scale_from_args,
    record_liftoff,
    record_rate_noise_scale,
    require_flight_time,
)
from drake_tail.cli.lazy import lazy
from drake_tail.model import bounds
from drake_tail.model.constants import DEFAULT_CHUNK_SIZE, DEFAULT_RATE_TOLERANCE, ENGINES
from drake_tail.model.errors import DrakeTailError

run_monte_carlo = lazy("drake_tail.apps.montecarlo", "run_monte_carlo")
FlightScenario = lazy("drake_tail.drake.flight_scenario", "FlightScenario")
paper_preset = lazy("drake_tail.model.params", "paper_preset")

__all__ = ["add_study_flags", "check_study_flags", "register", "run"]

DEFAULT_RATE = 1000.0
MAX_FLIGHTS = bounds.COUNTS["flights"][1]  # flights of one study

DESCRIPTION = f"""\
Monte Carlo robustness of the flight phase (see `drake-tail flight`): per sample, the controller's
m1, l (tail) or rho (wheel), I0 and r are each multiplied by (1 + e), e uniform in
[-E, E] (--model-error E; or normal with std E), the true lift-off pitch rate by (1 + e_rate)
(--rate-error), and the measurements get Gaussian noise of each --noise-levels std [rad]. Every
draw is made up front from --seed and shared by the appendages and noise levels, so the results do
not depend on the scheduling. A flight succeeds when |touchdown pitch error| < --tolerance-deg and
the hinge stayed in its range, |touchdown body rate| < --rate-tolerance and the motor never
left its envelope; the statistics count each failure cause. --rate-error-abs A adds an absolute
lift-off rate error, uniform in [-A, A] rad/s (normal with std A).

Engines: --engine batch (default) flies chunks of --chunk-size flights at once on the reduced
model with the Diagram's loop (zero-order hold, pre-drawn noise, delay, motor envelope, exact
touchdown); --engine drake flies each on the Drake Diagram. --verify K re-flies K batch samples
(the worst touchdown pitch error and K - 1 seeded random ones) on the Diagram and reports the
largest differences. Chunks (or flights) are the tasks of the local pool or the Dask cluster
(--scheduler). Writes OUT/flights.csv (every input and output, one row per flight),
OUT/statistics.csv, OUT/verification.csv (with --verify), OUT/touchdown_error_histogram.png and
OUT/success_rate.png. Control defaults to {DEFAULT_RATE:g} Hz sampled control.

With --robot the lift-off comes from the file's flight: section (a missing body rate is 0; a
missing q0 follows the one rule of `drake-tail flight`), the gains from --kp/--kv, --bandwidth or
its controller: section. failed_flights counts the flights whose simulation stopped with an
error (a flight that ran and missed a check is counted by its cause).

Exit codes: 0 the study finished with a verdict for every flight, 1 some flights stopped with an
error or --verify found a verdict that differs on the Drake Diagram, 2 bad input, 130/143
interrupted."""


def _noise_levels(text):
    try:
        levels = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: give comma-separated noise stds in rad, e.g. 0,0.005,0.01") from None
    if not levels or any(not (math.isfinite(v) and 0 <= v <= 1) for v in levels):
        raise argparse.ArgumentTypeError(f"{text!r}: each noise level must be a number in "
                                         "0 .. 1 rad")
    return levels


def add_study_flags(group, *, samples: int = 20,
                    noise_levels=(0.0, 0.005, 0.01, 0.02, 0.04)) -> None:
    """The uncertainty of a flight study (``montecarlo``, ``codesign``): ``--samples --seed
    --noise-levels --model-error --rate-error --distribution --rate-error-abs --tolerance-deg
    --rate-tolerance`` (``samples`` and ``noise_levels`` set the command's defaults)."""
    group.add_argument("--samples", type=int, default=samples,
                       help=f"flights per appendage and noise level ({samples})")
    group.add_argument("--seed", type=int, default=0, help="the study's seed (0)")
    levels = ",".join(f"{v:g}" for v in noise_levels)
    group.add_argument("--noise-levels", type=_noise_levels, default=tuple(noise_levels),
                       metavar="A,B,...", help=f"angle-noise stds [rad] ({levels})")
    group.add_argument("--model-error", type=float, default=0.1,
                       help="relative model-error level of the controller's parameters (0.1)")
    group.add_argument("--rate-error", type=float, default=0.1,
                       help="relative error level of the lift-off pitch rate (0.1)")
    group.add_argument("--distribution", choices=("uniform", "normal"), default="uniform",
                       help="error distribution (uniform in [-E, E], or normal with std E)")
    group.add_argument("--rate-error-abs", type=float, default=0.0, metavar="RAD_S",
                       help="absolute error level of the lift-off pitch rate [rad/s] (0)")
    group.add_argument("--tolerance-deg", type=float, default=1.0,
                       help="success tolerance on |touchdown pitch error| [deg] (1)")
    group.add_argument("--rate-tolerance", type=float, default=DEFAULT_RATE_TOLERANCE,
                       metavar="RAD_S",
                       help="success tolerance on |touchdown body rate| [rad/s] "
                            f"({DEFAULT_RATE_TOLERANCE:g})")


def check_study_flags(args) -> None:
    """Refuse bad :func:`add_study_flags` values (CliError naming the flag)."""
    finite("--model-error", args.model_error, nonnegative=True)
    finite("--rate-error", args.rate_error, nonnegative=True)
    finite("--rate-error-abs", args.rate_error_abs, nonnegative=True)
    finite("--tolerance-deg", args.tolerance_deg, positive=True)
    finite("--rate-tolerance", args.rate_tolerance, positive=True)
    if not 0 <= args.seed < 2 ** 63:
        raise CliError(f"--seed = {args.seed}: accepted range >= 0")


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "montecarlo", help="flight robustness study (model error, noise) on a pool or Dask",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    group = parser.add_argument_group("study")
    add_study_flags(group)
    group.add_argument("--appendage", choices=("tail", "wheel", "both"), default="both",
                       help="paper tail, paper wheel or both (default both)")
    group = parser.add_argument_group("lift-off and maneuver (default: the phase's)")
    add_liftoff_flags(group)
    add_robot_flags(parser, hinge_range_flags=False)
    group = parser.add_argument_group("engine")
    group.add_argument("--engine", choices=ENGINES, default="batch",
                       help="batch: many flights at once on the reduced model (default); "
                            "drake: each flight on the Drake Diagram")
    group.add_argument("--verify", type=int, default=0, metavar="K",
                       help="re-fly K batch samples on the Drake Diagram and report the "
                            "largest differences (0)")
    group.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK_SIZE, metavar="N",
                       help=f"flights per batch task ({DEFAULT_CHUNK_SIZE})")
    add_control_flags(parser, default_rate=DEFAULT_RATE)
    add_execution_flags(parser, default_out="montecarlo", json_help="print the statistics as JSON")
    parser.set_defaults(func=run)


def _designs(args, appendages, fields) -> tuple:
    """``(appendages, designs, fields)``: the paper's presets, or the robot of ``--robot`` and
    the actuator flags (each flag overriding the file, as in ``drake-tail flight``): its design,
    motor and, from a robot file, its hinge range (the hinge flags overriding it)."""
    robots = {}
    for appendage in appendages:
        flags = argparse.Namespace(**vars(args))
        flags.appendage = None if args.robot is not None and args.appendage == "both" else (
            appendage)
        robot = robot_from_args(flags, hinge_flags_make_a_robot=False)
        if robot is None:
            return appendages, {a: paper_preset(a) for a in appendages}, fields, None
        robots[robot.appendage.type] = robot
        if args.robot is not None:
            break
    first = next(iter(robots.values()))
    fields = dict(fields, motor=first.motor_model(), hinge_enforce=first.hinge_range().enforce,
                  estimator=estimator_from_args(args, first.estimator))
    if args.robot is not None:
        hinge = first.hinge_range()
        fields.setdefault("q_min", hinge.q_min)
        fields.setdefault("q_max", hinge.q_max)
    return (tuple(robots), {a: r.params() for a, r in robots.items()}, fields,
            first if args.robot is not None else None)


#: What the statistics' counts mean (the ``units`` of ``--json``).
STATISTICS_UNITS = {
    "samples": "flights", "successes": "flights", "success_rate": "1 (fraction of samples)",
    "failed_flights": "flights whose simulation stopped with an error (no verdict; a flight "
                      "that ran and missed a check is counted by its cause instead)",
    "hinge_out_of_range": "flights", "motor_envelope_exceeded": "flights",
    "pitch_out_of_tolerance": "flights", "rate_out_of_tolerance": "flights",
    "tolerance": "rad", "rate_tolerance": "rad/s", "noise": "rad",
    "pitch_error_mean": "rad", "pitch_error_std": "rad", "pitch_error_abs_max": "rad",
    "pitch_error_abs_p95": "rad", "peak_torque_median": "N m", "wall_time": "s",
    "max_pitch_difference": "rad", "max_hinge_difference": "rad",
    "max_peak_torque_difference": "N m", "verdict_mismatches": "flights"}


def run(args) -> int:
    if args.samples < 1:
        raise CliError(f"--samples = {args.samples}: accepted range >= 1")
    flights = args.samples * len(args.noise_levels) * (2 if args.appendage == "both" else 1)
    if flights > MAX_FLIGHTS:  # every task is drawn up front: memory and time grow with them
        raise CliError(f"--samples = {args.samples}: {flights} flights (samples x noise levels x "
                       f"appendages); accepted at most {MAX_FLIGHTS}")
    args.processes = processes_from_args(args)
    check_study_flags(args)
    if args.verify < 0:
        raise CliError(f"--verify = {args.verify}: accepted range >= 0")
    if args.verify and args.engine != "batch":
        raise CliError("--verify: re-flying samples on the Drake Diagram checks the batch "
                       "engine; use it with --engine batch")
    if args.chunk_size < 1:
        raise CliError(f"--chunk-size = {args.chunk_size}: accepted range >= 1")
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise CliError(f"--out {args.out}: exists and is not a folder")
    fields = dict(control_fields(args, default_rate=DEFAULT_RATE), **liftoff_fields(args, {}))
    appendages = ("tail", "wheel") if args.appendage == "both" else (args.appendage,)
    appendages, designs, fields, robot = _designs(args, appendages, fields)
    sources = liftoff_from_robot(args, robot, fields)
    require_flight_time(args, sources)
    rate_noise_source = rate_noise_scale_from_args(args, robot, fields)
    inputs = Inputs(args)
    if args.engine == "batch" and fields.get("hinge_enforce"):
        raise CliError("--enforce-hinge-range: enforced stops are a joint limit of the Drake "
                       "plant, which the batch engine has not; use --engine drake")
    with scheduler_errors(args.scheduler):
        # Check the shared scenario once here, so a bad flag is an error and not N failed rows.
        try:
            resolved = [FlightScenario(params=designs[a], **fields).resolved()
                        for a in appendages]
        except DrakeTailError as err:
            raise CliError(liftoff_error(err, sources, args.robot)) from None
        fields["gains"] = gains_from_args(args, robot, resolved[0].maneuver_time, inputs)
        result = run_monte_carlo(
            args.out, samples=args.samples, seed=args.seed, appendages=appendages,
            designs=designs,
            noise_levels=args.noise_levels, model_error=args.model_error,
            rate_error=args.rate_error, rate_error_abs=args.rate_error_abs,
            distribution=args.distribution, tolerance=math.radians(args.tolerance_deg),
            rate_tolerance=args.rate_tolerance, engine=args.engine, verify=args.verify,
            chunk_size=args.chunk_size, scheduler=args.scheduler, processes=args.processes,
            progress=not args.no_progress, **fields)
    verification = None
    if result.verification is not None:
        verification = {key: value for key, value in result.verification.items()
                        if key != "flights"}
    if robot is not None:
        inputs.design(designs[appendages[0]], args, robot=robot)
    else:
        inputs.add("designs", {a: designs[a].as_dict() for a in appendages}, "SI (kg, m, kg m^2)",
                   "default")
    inputs.motor(fields.get("motor"), args, robot=robot)
    inputs.hinge(resolved[0].hinge, args, robot=robot, default=True)
    record_rate_noise_scale(inputs, fields["rate_noise_scale"], fields["gains"],
                            rate_noise_source)
    warnings = record_liftoff(inputs, resolved[0], sources)
    for name, value, unit, default in (
            ("samples", args.samples, "flights", 20), ("seed", args.seed, "", 0),
            ("noise_levels", list(args.noise_levels), "rad", [0.0, 0.005, 0.01, 0.02, 0.04]),
            ("model_error", args.model_error, "1", 0.1), ("rate_error", args.rate_error, "1", 0.1),
            ("rate_error_abs", args.rate_error_abs, "rad/s", 0.0),
            ("distribution", args.distribution, "", "uniform"),
            ("tolerance_deg", args.tolerance_deg, "deg", 1.0),
            ("rate_tolerance", args.rate_tolerance, "rad/s", DEFAULT_RATE_TOLERANCE),
            ("control_rate", resolved[0].control_rate, "Hz", DEFAULT_RATE),
            ("delay", args.delay, "s", 0.0), ("engine", args.engine, "", "batch")):
        inputs.add(name, value, unit, "default" if value == default else "flag")
    if (robot is not None and resolved[0].body_rate == 0.0 and args.rate_error > 0
            and args.rate_error_abs == 0):
        warnings.append("--rate-error is relative to the lift-off body rate, which is 0: it "
                        "draws no error (use --rate-error-abs for an absolute one)")
    errored = sum(group["failed_flights"] for group in result.statistics)
    mismatches = 0 if verification is None else verification["verdict_mismatches"]
    status = 1 if errored or mismatches else 0
    if args.json:
        out = {"engine": result.engine, "statistics": result.statistics,
               "wall_time": result.wall_time,
               "files": {key: str(value) for key, value in result.files.items()},
               "units": dict(STATISTICS_UNITS)}
        if verification is not None:
            out["verification"] = verification
        print_json(finish("montecarlo", out, inputs, params=list(designs.values()),
                          warnings=warnings))
        return status
    finish("montecarlo", None, inputs, params=list(designs.values()), warnings=warnings)
    print_robot(args)
    print(f"drake-tail montecarlo: {len(result.rows)} flights on the {result.engine} engine in "
          f"{result.wall_time:.1f} s; tables and plots in {args.out}")
    if verification is not None:
        print_table([
            ("samples", verification["samples"], ""),
            ("max_pitch_difference", verification["max_pitch_difference"], "rad"),
            ("max_hinge_difference", verification["max_hinge_difference"], "rad"),
            ("max_peak_torque_difference", verification["max_peak_torque_difference"], "N m"),
            ("verdict_mismatches", verification["verdict_mismatches"], "flights"),
        ], title="verification against the Drake Diagram:")
    for group in result.statistics:
        print_table([
            ("samples", group["samples"], ""),
            ("success_rate", group["success_rate"], ""),
            ("hinge_out_of_range", group["hinge_out_of_range"], "flights"),
            ("motor_envelope_exceeded", group["motor_envelope_exceeded"], "flights"),
            ("pitch_out_of_tolerance", group["pitch_out_of_tolerance"], "flights"),
            ("rate_out_of_tolerance", group["rate_out_of_tolerance"], "flights"),
            ("failed_flights (simulation errors)", group["failed_flights"], "flights"),
            ("pitch_error_mean", group["pitch_error_mean"], "rad"),
            ("pitch_error_std", group["pitch_error_std"], "rad"),
            ("pitch_error_abs_p95", group["pitch_error_abs_p95"], "rad"),
            ("peak_torque_median", group["peak_torque_median"], "N m"),
        ], title=f"{group['appendage']}, noise {group['noise']:g} rad:")
        if group.get("statistics_note"):
            print(f"  {group['statistics_note']}")
    if errored:
        print(f"{errored} flight(s) stopped with an error (see the error column of flights.csv)")
    if mismatches:
        print(f"VERIFICATION: {mismatches} flight(s) got another verdict on the Drake Diagram")
    return status
