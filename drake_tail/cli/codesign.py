"""``drake-tail codesign``: the lightest appendage, gearbox and estimator setting whose success
rate (the 95 % Wilson lower bound) meets a target over the robot's uncertainty
(:func:`drake_tail.apps.codesign.run_codesign`)."""

import argparse
import dataclasses
import math
import os

from drake_tail.cli.common import (
    CliError,
    accept_negative_values,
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
from drake_tail.cli.flight import add_control_flags, control_fields, estimator_from_args
from drake_tail.cli.inputs import (
    Inputs,
    gains_from_args,
    liftoff_from_robot,
    rate_noise_scale_from_args,
    record_liftoff,
    require_flight_time,
)
from drake_tail.cli.lazy import lazy
from drake_tail.cli.montecarlo import add_study_flags, check_study_flags
from drake_tail.model import bounds
from drake_tail.model.errors import DrakeTailError

search = lazy("drake_tail.analysis.codesign")
job = lazy("drake_tail.apps.codesign")
FlightScenario = lazy("drake_tail.drake.flight_scenario", "FlightScenario")
load_motor_catalog = lazy("drake_tail.io.motor_catalog", "load_motor_catalog")

__all__ = ["register", "run"]

DEFAULT_RATE = 1000.0
DEFAULT_SAMPLES = 1000
DEFAULT_NOISE = 0.005
MAX_FLIGHTS = 2_000_000  # samples x candidates of one search

DESCRIPTION = f"""\
Robust co-design of the robot file's appendage, gearbox and loop: scipy's differential evolution
searches the appendage mass and size (a tail's l, a wheel's rho) within the budget
(--mass-budget, --max-length; default the robot file's appendage), the gear ratio on the robot's
motor (--gear-range LOW,HIGH; default a quarter to four times the file's) or a motor and ratio of
a catalog (--catalog FILE.csv: name, stall_torque, free_speed, rotor_inertia, mass, gear_ratios),
the controller's bandwidth wn T (--bandwidth-range LOW,HIGH, default 2,40; kp = (wn T / T)^2,
kv = 2 wn T / T for the maneuver time T; --kp/--kv or --bandwidth fix the gains instead) and the
estimator's setting (the low-pass cut-off, 3 .. 300 Hz, or the Kalman filter's process std,
10 .. 1e4 rad/s^2, when the loop has one: --estimator or the robot file's) for the lightest
design whose 95 % Wilson lower bound of success over --samples flights reaches
--target-success. Every candidate flies the same
seeded draws (common random numbers) under montecarlo's uncertainty (one --noise-levels level),
on the batch engine, as the tasks of the local pool or a Dask cluster (--scheduler).

The nominal design is the paper's sizing under the same uncertainty: eq. (14)'s tail mass at the
budget's length on the robot's motor and loop (the file's controller gains or the default
bandwidth 10). OUT/best_robot.yaml is the best design as a robot file, its bandwidth in the
controller section and, when the rate noise was held at one value, that value in its sensor
section (while the bandwidth is searched the rate noise is the sensor's: --rate-noise-scale,
else the robot file's sensor.rate_noise_scale, else the nominal loop's sqrt(kp)):
`drake-tail montecarlo --robot OUT/best_robot.yaml` with the same uncertainty, loop and lift-off
flags (and --noise-levels, --samples, --seed; without the gain flags, which would override the
file's) re-flies it under the identical draws (number for
number at montecarlo's RK4 step, --max-step 0.00025; at the default 1 ms step the touchdown
pitches differ by ~1e-8 rad, so only a flight that close to a tolerance can change its verdict).
OUT/candidates.csv, OUT/pareto.csv and OUT/pareto.png show every candidate and the front of
design mass against success rate; --verify K re-flies K samples of the best on the Drake
Diagram (OUT/verification.csv). With --robot nothing comes from the paper's cheetah: give the
flight with --flight-time (or --vz); a missing --body-rate is 0.

Exit codes: 0 a design meets the target (and --verify agrees), 1 none does (or a re-flown
verdict differs on the Drake Diagram), 2 bad input, 130/143 interrupted. Control defaults to
{DEFAULT_RATE:g} Hz sampled control."""


def _pair(text):
    try:
        low, high = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give LOW,HIGH, e.g. 5,60") from None
    return low, high


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "codesign", help="the lightest appendage, gearbox and loop meeting a success target",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    accept_negative_values(parser)  # --bandwidth-range -5,10 reaches its own range check
    group = parser.add_argument_group("target and search")
    group.add_argument("--target-success", type=float, default=0.99, metavar="P",
                       help="the 95 %% Wilson lower bound of success to reach (0.99)")
    group.add_argument("--mass-budget", type=float, default=None, metavar="KG",
                       help="largest appendage mass m1 [kg] (default: the robot file's m1)")
    group.add_argument("--max-length", type=float, default=None, metavar="M",
                       help="largest tail l or wheel rho [m] (default: the robot file's)")
    group.add_argument("--gear-range", type=_pair, default=None, metavar="LOW,HIGH",
                       help="gear ratios searched on the robot's motor (default N/4,4N)")
    group.add_argument("--bandwidth-range", type=_pair, default=None, metavar="LOW,HIGH",
                       help="controller bandwidths wn T searched (default 2,40; not with "
                            "--kp/--kv or --bandwidth, which fix the gains)")
    group.add_argument("--catalog", default=None, metavar="FILE.csv",
                       help="motors and gearboxes to choose from instead (their mass counts)")
    group.add_argument("--max-candidates", type=int, default=240, metavar="N",
                       help="the most candidates evaluated (240)")
    group.add_argument("--population", type=int, default=6, metavar="K",
                       help="differential evolution's population per search variable (6)")
    group.add_argument("--optimizer-seed", type=int, default=0,
                       help="the optimizer's seed (0; the draws use --seed)")
    group.add_argument("--verify", type=int, default=0, metavar="K",
                       help="re-fly K samples of the best on the Drake Diagram (0)")
    group.add_argument("--max-step", type=float, default=1e-3, metavar="S",
                       help="the batch engine's RK4 step [s] (0.001; --verify reports the "
                            "agreement with the Diagram)")
    group = parser.add_argument_group("uncertainty (as drake-tail montecarlo)")
    add_study_flags(group, samples=DEFAULT_SAMPLES, noise_levels=(DEFAULT_NOISE,))
    group = parser.add_argument_group("lift-off and maneuver")
    add_liftoff_flags(group)
    add_robot_flags(parser, hinge_range_flags=False)
    add_control_flags(parser, default_rate=DEFAULT_RATE)
    add_execution_flags(parser, default_out="codesign",
                        json_help="print best, nominal, inputs, units and warnings as JSON")
    parser.set_defaults(func=run, _parser=parser)


def _budget(args, robot) -> tuple:
    """``(Budget, sources)``: the flags', else the robot file's budget section (when the
    schema has one), else its appendage."""
    a = robot.appendage
    size_key = "rho" if a.type == "wheel" else "l"
    section = getattr(robot, "budget", None)
    file_mass = getattr(section, "m1_max", None) if section is not None else None
    file_size = (getattr(section, f"{size_key}_max", None) if section is not None else None)
    mass, mass_source = args.mass_budget, "flag"
    if mass is None:
        mass, mass_source = (file_mass, "robot file budget") if file_mass else (a.m1, "robot file")
    size, size_source = args.max_length, "flag"
    if size is None:
        own = getattr(a, size_key)
        size, size_source = ((file_size, "robot file budget") if file_size
                             else (own, "robot file"))
    finite("--mass-budget", mass, positive=True)
    finite("--max-length", size, positive=True)
    budget = search.Budget(float(mass), float(size))
    _check_budget_corners(robot, budget, size_key, (mass_source, size_source))
    return budget, (mass_source, size_source)


def _check_budget_corners(robot, budget, size_key: str, sources) -> None:
    """The heaviest and longest design the search may try is a plausible design
    (:mod:`drake_tail.model.bounds`), else a CliError naming the budget's flag (or robot-file
    entry) and the bound it breaks. (The search's lightest candidates, 5 % of the budget, are
    the search's to keep plausible.)"""
    names = {"m1": "--mass-budget" if sources[0] == "flag" else "mass budget (robot file)",
             size_key: "--max-length" if sources[1] == "flag" else "size budget (robot file)"}
    try:
        for key, value in (("m1", budget.m1_max), (size_key, budget.size_max)):
            bounds.check(key, value, name=names[key])
    except DrakeTailError as err:
        raise CliError(str(err)) from None
    for m1, size in ((budget.m1_max, budget.size_max),):
        appendage = dataclasses.replace(robot.appendage, m1=m1, **{size_key: size})
        try:
            bounds.check_design(dataclasses.replace(robot, appendage=appendage,
                                                    motor=None).params(),
                                name=lambda f: names.get(f, f), given=("m1", size_key))
        except DrakeTailError as err:
            field = (err.field or "").rpartition(".")[2]
            message = str(err)
            if field in names and not message.startswith(names[field]):
                message = f"{names[field]}: {message}"
            raise CliError(f"{message} (the search tries {m1:g} kg, {size_key} = {size:g} m)"
                           ) from None


def _inputs(args, parser, resolved: dict) -> dict:
    """The ``inputs`` block: each resolved input with its value, unit and source."""
    block = {}
    for name, (value, unit, source) in resolved.items():
        block[name] = {"value": value, "unit": unit, "source": source}
    for dest, unit in (("samples", "flights"), ("seed", ""), ("model_error", "1"),
                       ("rate_error", "1"), ("rate_error_abs", "rad/s"), ("distribution", ""),
                       ("tolerance_deg", "deg"), ("rate_tolerance", "rad/s"),
                       ("target_success", "1"), ("max_candidates", "candidates"),
                       ("population", "per variable"), ("optimizer_seed", ""),
                       ("max_step", "s"), ("delay", "s"), ("verify", "flights")):
        value = getattr(args, dest)
        block[dest] = {"value": value, "unit": unit,
                       "source": "default" if value == parser.get_default(dest) else "flag"}
    return block


def run(args) -> int:
    parser = args._parser
    if args.robot is None:
        raise CliError("--robot: the co-design needs a robot file (body, appendage, motor)")
    args.processes = processes_from_args(args)
    check_study_flags(args)
    if len(args.noise_levels) != 1:
        raise CliError(f"--noise-levels {','.join(f'{v:g}' for v in args.noise_levels)}: the "
                       "co-design flies one noise level")
    finite("--target-success", args.target_success)
    if not 0 < args.target_success < 1:
        raise CliError(f"--target-success = {args.target_success:g}: accepted range 0 < P < 1")
    floor = search.wilson_floor_samples(args.target_success)
    if args.samples < floor:
        raise CliError(f"--samples = {args.samples}: even {args.samples}/{args.samples} "
                       f"successes give a 95 % Wilson lower bound below --target-success "
                       f"{args.target_success:g}; accepted range >= {floor}")
    for flag, value, low in (("--max-candidates", args.max_candidates, 2),
                             ("--population", args.population, 2), ("--verify", args.verify, 0)):
        if value < low:
            raise CliError(f"{flag} = {value}: accepted range >= {low}")
    if args.verify > args.samples:  # it re-flies samples of the best design on Drake
        raise CliError(f"--verify = {args.verify}: accepted range 0 .. --samples "
                       f"({args.samples})")
    if args.samples * args.max_candidates > MAX_FLIGHTS:
        raise CliError(f"--samples x --max-candidates = {args.samples * args.max_candidates} "
                       f"flights; accepted at most {MAX_FLIGHTS}")
    try:
        bounds.check("max_step", args.max_step, name="--max-step")
    except DrakeTailError as err:
        raise CliError(str(err)) from None
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise CliError(f"--out {args.out}: exists and is not a folder")
    robot = robot_from_args(args, hinge_flags_make_a_robot=False)
    fields = dict(control_fields(args, default_rate=DEFAULT_RATE), **liftoff_fields(args, {}))
    fields.pop("estimator", None)
    sources = liftoff_from_robot(args, robot, fields)  # the file's flight section; rate 0
    fields["phase"] = None  # with a robot file nothing comes from the cheetah's gallop
    fields.setdefault("body_rate", 0.0)
    require_flight_time(args, sources)
    rate_noise_source = rate_noise_scale_from_args(args, robot, fields)
    hinge = robot.hinge_range()
    fields.update(q_min=hinge.q_min, q_max=hinge.q_max)
    if hinge.enforce:
        raise CliError("--robot: enforced hinge stops are a joint limit of the Drake plant, "
                       "which the batch engine has not; set hinge.enforce: false")
    estimator = estimator_from_args(args, robot.estimator)
    pinned = args.kp is not None or args.kv is not None or args.bandwidth is not None
    if pinned and args.bandwidth_range is not None:
        raise CliError("--bandwidth-range: the gains are fixed by --kp/--kv or --bandwidth; "
                       "give one or the other")
    bandwidth_range = None if pinned else (args.bandwidth_range or search.BANDWIDTH_RANGE)
    if bandwidth_range is not None:  # both ends within the bandwidth's bound, LOW < HIGH
        low, high = bandwidth_range
        b = bounds.BOUNDS["bandwidth"]
        if not (b.contains(low) and b.contains(high) and low < high):
            raise CliError(f"--bandwidth-range {low:g},{high:g}: accepted {b.low:g} <= LOW < "
                           f"HIGH <= {b.high:g} (the controller bandwidth wn T)")
    budget, budget_sources = _budget(args, robot)
    catalog = None
    if args.catalog is not None:
        try:
            catalog = load_motor_catalog(args.catalog)
        except DrakeTailError as err:
            raise CliError(f"--catalog {args.catalog}: {err}") from None
    gear_range = None
    if catalog is None:
        if robot.motor is None:
            raise CliError("--robot: the robot file has no motor; give it one, or --catalog")
        n = float(robot.motor.gear_ratio)
        gear_range = args.gear_range or (max(n / 4.0, 1.0), min(4.0 * n, 1e4))
        if not (0 < gear_range[0] < gear_range[1] <= 1e4):
            raise CliError(f"--gear-range {gear_range[0]:g},{gear_range[1]:g}: accepted "
                           "0 < LOW < HIGH <= 1e4")
    study = dict(samples=args.samples, seed=args.seed, noise_levels=tuple(args.noise_levels),
                 model_error=args.model_error, rate_error=args.rate_error,
                 rate_error_abs=args.rate_error_abs, distribution=args.distribution,
                 tolerance=math.radians(args.tolerance_deg), rate_tolerance=args.rate_tolerance,
                 scenario=fields)
    recorded = Inputs(args)
    try:
        resolved_scenario = FlightScenario.from_robot(robot, estimator=estimator,
                                                      **fields).resolved()
    except DrakeTailError as err:
        raise CliError(str(err)) from None
    fields["gains"] = gains_from_args(args, robot, resolved_scenario.maneuver_time, recorded)
    liftoff_warnings = record_liftoff(recorded, resolved_scenario, sources)
    with scheduler_errors(args.scheduler):
        result = job.run_codesign(
            args.out, robot=robot, study=study, budget=budget, target=args.target_success,
            gear_range=gear_range, catalog=catalog, estimator=estimator,
            bandwidth_range=bandwidth_range,
            max_candidates=args.max_candidates, popsize=args.population,
            seed=args.optimizer_seed, max_step=args.max_step, verify=args.verify,
            scheduler=args.scheduler, processes=args.processes, progress=not args.no_progress)
    warnings = list(liftoff_warnings)
    if result.best is None:
        warnings.append(f"no candidate met --target-success {args.target_success:g}: the best "
                        "lower bound reached was "
                        f"{max(r['ci_low'] for r in result.candidates):.4g}")
    rate_scale = result.optimizer.get("rate_noise_scale")
    if rate_scale is None:  # each candidate's own (pinned) loop: sqrt(kp)
        rate_scale = math.sqrt(fields["gains"].kp)
    if result.nominal_note.startswith("a wheel") or "no tail within" in result.nominal_note:
        warnings.append("nominal: " + result.nominal_note)
    verification = None
    if result.verification is not None:
        verification = {k: v for k, v in result.verification.items() if k != "flights"}
        if verification["verdict_mismatches"] or verification["failed"]:
            warnings.append("verify: a re-flown verdict differs on the Drake Diagram")
    status = 0 if result.best is not None and not (
        verification and (verification["verdict_mismatches"] or verification["failed"])) else 1
    resolved = {
        "robot": (args.robot, "", "flag"),
        "mass_budget": (budget.m1_max, "kg", budget_sources[0]),
        "max_length": (budget.size_max, "m", budget_sources[1]),
        "noise": (args.noise_levels[0], "rad",
                  "flag" if args.noise_levels != parser.get_default("noise_levels")
                  else "default"),
        "control_rate": (fields["control_rate"], "Hz",
                         "flag" if args.control_rate is not None else "default"),
        "estimator": ("none" if estimator is None else estimator.type, "",
                      "flag" if args.estimator is not None else
                      ("robot file" if robot.estimator is not None else "default")),
        "gear_range": (None if gear_range is None else list(gear_range), "1",
                       "flag" if args.gear_range is not None else "default"),
        "catalog": (args.catalog, "", "flag" if args.catalog else "default"),
        "bandwidth_range": (None if bandwidth_range is None else list(bandwidth_range), "1",
                            "flag" if args.bandwidth_range is not None else "default"),
        "rate_noise_scale": (rate_scale, "1/s", rate_noise_source),
    }
    units = dict(job.SUMMARY_KEYS)
    units.update(wall_time="s", max_pitch_difference="rad", max_hinge_difference="rad",
                 max_peak_torque_difference="N m", verdict_mismatches="flights")
    if args.json:
        print_json({"best": result.best, "nominal": result.nominal,
                    "nominal_note": result.nominal_note, "target_success": result.target,
                    "optimizer": result.optimizer, "pareto_size": len(result.pareto),
                    "verification": verification, "wall_time": result.wall_time,
                    "files": {k: str(v) for k, v in result.files.items()},
                    "inputs": {**recorded.as_dict(), **_inputs(args, parser, resolved)},
                    "units": units,
                    "warnings": warnings})
        return status
    print(f"drake-tail codesign: {len(result.candidates)} candidates x {args.samples} flights "
          f"in {result.wall_time:.1f} s; results in {args.out}")
    for name, record in (("best", result.best), ("nominal (eq. 14)", result.nominal)):
        if record is None:
            continue
        print_table([(key, record[key], job.SUMMARY_KEYS.get(key, "")) for key in (
            "appendage_mass", "size", "design_mass", "gear_ratio", "bandwidth", "kp", "kv",
            "estimator_setting",
            "success_rate", "ci_low", "ci_high", "peak_shaft_torque", "peak_rotor_speed",
            "motor_envelope_exceeded")], title=f"{name}:")
    if verification is not None:
        print_table([("samples", verification["samples"], ""),
                     ("max_pitch_difference", verification["max_pitch_difference"], "rad"),
                     ("max_hinge_difference", verification["max_hinge_difference"], "rad"),
                     ("verdict_mismatches", verification["verdict_mismatches"], "flights")],
                    title="verification of the best against the Drake Diagram:")
    for warning in warnings:
        print(f"warning: {warning}")
    return status
