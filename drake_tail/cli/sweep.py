"""``drake-tail sweep``: screen many tail and wheel designs, verify some of them with closed-loop
Drake simulations on a local process pool or a Dask cluster, write tables and plots
(:func:`drake_tail.apps.sweep.design_sweep`)."""

import argparse
import math
import os

from drake_tail.cli.common import (
    CliError,
    add_execution_flags,
    finite,
    limit_value,
    print_json,
    print_table,
    processes_from_args,
    scheduler_errors,
)
from drake_tail.cli.inputs import Inputs, degrees, finish, print_robot
from drake_tail.cli.lazy import lazy
from drake_tail.model import bounds
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.hinge_start import default_q0

design_sweep = lazy("drake_tail.apps.sweep", "design_sweep")
load_robot = lazy("drake_tail.io.robot_file", "load_robot")
np = lazy("numpy")
SWEEP_RANGES = lazy("drake_tail.analysis.sweeps", "SWEEP_RANGES")

__all__ = ["MAX_DESIGNS", "register", "robot_ranges", "run"]

MAX_DESIGNS = bounds.COUNTS["designs"][1]  # designs per appendage

DESCRIPTION = """\
Design sweep of tails (point mass, size l) and reaction wheels (rim, size rho) on one body
(--m0, --I0). Designs: --samples N random per appendage (m1 in [0.1, 4] kg, l in [0.1, 1] m,
rho in [0.05, 0.4] m, r in [0, 0.6] m, maneuver time in [0.1, 0.4] s; seeded by --seed) or a grid
(--m1-values, --size-values, --r-values, --duration-values; the Cartesian product per appendage,
missing ones at the paper's values). Every design is screened (the quintic body-angle maneuver at
its hinge offset, ideal tracking, exact peaks) next to the r = 0 formulas of eqs. (12)-(15);
--verify N of them (spread over the non-singular ones) are simulated in closed loop on the Drake
diagram, in parallel (local 'spawn' pool, or --scheduler ADDRESS for Dask). Writes into --out:
screening.csv, verification.csv (every input and output), sweep_torque_speed.png (torque and speed
against mass and size, tail vs wheel, the side of --torque-limit / --speed-limit that meets them
shaded), sweep_feasible.png, sweep_verification.png and summary.json.

With --robot FILE.yaml the body (m0, I0) is the robot's, its motor gives the limits at the hinge
(torque limit N x stall torque, speed limit free speed / N: the box of the motor's line, so a
design inside it may still need more than the line allows at its peak speed; check it with
`drake-tail maneuver --robot`) and its hinge range the tails' largest sweep; the explicit flags
override the file. The random designs of a robot are scaled to its body and kept in its
budget: m1 in [0.0025, 0.1] x m0, sizes and hinge offsets scaled by k0 / 0.224 m (k0 =
sqrt(I0 / m0), the paper's body has 0.224 m), each capped by the file's budget: m1_max, l_max,
rho_max and r_max. q0 (not given) is the robot file's flight.q0_deg, else +90 deg for a nose-up
--dtheta-deg (-90 deg nose-down), the middle of the hinge range if that is outside it.

Exit codes: 0 the sweep finished (its feasible and infeasible designs are its result), 2 bad
input, 130/143 interrupted."""


def _values(text):
    """``a,b,c`` or ``start:stop:num`` (inclusive, like numpy.linspace)."""
    text = text.strip()
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
            if num < 1:
                raise ValueError
            # 12 significant digits: the grid the user wrote (0.1, not 0.09999999999999999)
            values = [float(f"{v:.12g}") for v in np.linspace(start, stop, num)]
        else:
            values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: give comma-separated numbers (0.1,0.2) or start:stop:num "
            "(0.1:1.0:10)") from None
    if not values or any(not math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"{text!r}: need one or more finite numbers")
    return values


_GRID_FLAGS = (("m1", "--m1-values", "appendage masses [kg]"),
               ("size", "--size-values", "sizes: tail l / wheel rho [m]"),
               ("r", "--r-values", "hinge offsets [m]"),
               ("duration", "--duration-values", "maneuver times [s]"))


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "sweep", help="screen many tail/wheel designs, verify some in closed loop (pool or Dask)",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    group = parser.add_argument_group("designs")
    group.add_argument("--samples", type=int, default=None,
                       help="random designs per appendage (default 100 without grid flags)")
    group.add_argument("--seed", type=int, default=0, help="seed of the random designs (0)")
    group.add_argument("--appendage", choices=("tail", "wheel", "both"), default="both",
                       help="tails, wheels or both (default both)")
    for key, flag, what in _GRID_FLAGS:
        group.add_argument(flag, type=_values, default=None, metavar="A,B,..|START:STOP:N",
                           dest=f"grid_{key}", help=f"grid of {what}")
    group.add_argument("--m0", type=float, default=None,
                       help="body mass [kg] (the robot's, else 40)")
    group.add_argument("--I0", type=float, default=None,
                       help="body pitch inertia about its CoM [kg m^2] (the robot's, else 2)")
    group.add_argument("--robot", default=None, metavar="FILE.yaml",
                       help="a robot file: its body, motor limits and hinge range")
    group.add_argument("--dtheta-deg", type=float, default=10.0, metavar="DEG",
                       help="body rotation [deg] (10)")
    group.add_argument("--q0-deg", type=float, default=None, metavar="DEG",
                       help="initial hinge angle [deg]; 0 straight back, +90 straight down "
                            "(default: the robot file's flight.q0_deg, else +90 for a nose-up "
                            "--dtheta-deg, -90 nose-down; the middle of the hinge range if that "
                            "is outside it)")
    group = parser.add_argument_group("limits (feasible region)")
    group.add_argument("--torque-limit", type=limit_value, default=None, metavar="NM",
                       help="motor torque limit [N m] (default: the robot's motor, else none)")
    group.add_argument("--speed-limit", type=limit_value, default=None, metavar="RAD_S",
                       help="motor (hinge) speed limit [rad/s] (default: the robot's motor, "
                            "else none)")
    group.add_argument("--q-range-deg", type=limit_value, default=None, metavar="DEG",
                       help="tails: largest hinge sweep [deg] (default none)")
    group = parser.add_argument_group("verification")
    group.add_argument("--verify", type=int, default=0, metavar="N",
                       help="closed-loop Drake simulations of N screened designs (default 0)")
    group.add_argument("--engine", choices=("drake", "batch"), default="drake",
                       help="closed-loop checks on the Drake Diagram (default) or, for "
                            "body-angle maneuvers, all at once on the batch engine")
    add_execution_flags(parser, default_out="sweep", json_help="print the summary as JSON")
    parser.set_defaults(func=run)


#: The paper body's pitch radius of gyration sqrt(2 / 40) [m], the scale of SWEEP_RANGES.
_PAPER_K0 = math.sqrt(2.0 / 40.0)
#: A robot's random appendage masses as fractions of its body mass (the paper's 0.1 .. 4 kg on
#: 40 kg).
_MASS_FRACTIONS = (0.0025, 0.1)


def robot_ranges(robot) -> dict:
    """The random-design ranges of a robot (``run_sweep``'s ``ranges``): the paper's ranges
    scaled to its body (masses by m0 / 40 kg as ``_MASS_FRACTIONS``, lengths by
    k0 / 0.224 m), each upper end capped by the file's ``budget`` (a lower end above the cap
    becomes a tenth of it)."""
    m0, k0 = robot.body.m0, math.sqrt(robot.body.I0 / robot.body.m0)
    scale = k0 / _PAPER_K0
    ranges = {"m1": (_MASS_FRACTIONS[0] * m0, _MASS_FRACTIONS[1] * m0)}
    for key in ("tail_length", "wheel_radius", "r"):
        low, high = SWEEP_RANGES[key]
        ranges[key] = (low * scale, high * scale)
    budget = robot.budget
    if budget is not None:
        for key, cap in (("m1", budget.m1_max), ("tail_length", budget.l_max),
                         ("wheel_radius", budget.rho_max), ("r", budget.r_max)):
            if cap is not None:
                low, high = ranges[key]
                high = min(high, float(cap))
                ranges[key] = (min(low, high / 10) if key != "r" else min(low, high), high)
    return ranges


def _apply_robot(args) -> None:
    """Fill the unset body, limit and range flags from ``--robot`` (or the defaults)."""
    robot = None
    if args.robot is not None:
        try:
            robot = load_robot(args.robot)
        except DrakeTailError as err:
            raise CliError(f"--robot {args.robot}: {err}") from None
    motor = None if robot is None else robot.motor_model()
    if args.m0 is None:
        args.m0 = 40.0 if robot is None else robot.body.m0
    if args.I0 is None:
        args.I0 = 2.0 if robot is None else robot.body.I0
    if args.torque_limit is None:
        args.torque_limit = math.inf if motor is None else motor.hinge_stall_torque
    if args.speed_limit is None:
        args.speed_limit = math.inf if motor is None else motor.hinge_free_speed
    if args.q_range_deg is None and robot is not None and args.appendage != "wheel":
        hinge = robot.hinge_range()
        if math.isfinite(hinge.q_min) and math.isfinite(hinge.q_max):
            args.q_range_deg = math.degrees(hinge.q_max - hinge.q_min)
    args.q0_source = "flag" if args.q0_deg is not None else "default"
    if args.q0_deg is None:
        if robot is not None and robot.flight is not None and robot.flight.q0_deg is not None:
            args.q0_source = "robot file"
        rotation = math.radians(args.dtheta_deg)
        args.q0_deg = (degrees(robot.default_q0(rotation)) if robot is not None
                       else degrees(default_q0("tail", rotation)))
    args.ranges = None if robot is None else robot_ranges(robot)
    args.robot_record = robot


def _options(args) -> dict:
    """design_sweep keyword arguments from the flags (CliError naming a bad flag)."""
    _apply_robot(args)
    grid = {key: getattr(args, f"grid_{key}") for key, _, _ in _GRID_FLAGS
            if getattr(args, f"grid_{key}") is not None}
    if grid and args.samples is not None:
        raise CliError("--samples: give either --samples or grid flags ("
                       + ", ".join(flag for _, flag, _ in _GRID_FLAGS) + "), not both")
    if args.samples is not None and args.samples < 1:
        raise CliError(f"--samples = {args.samples}: accepted range >= 1")
    # memory and time grow with the designs (~3 kB and ~0.3 ms each): refuse what cannot end
    if args.samples is not None and args.samples > MAX_DESIGNS:
        raise CliError(f"--samples = {args.samples}: accepted range 1 .. {MAX_DESIGNS} per "
                       "appendage (each design takes ~3 kB of memory)")
    if grid and math.prod(len(v) for v in grid.values()) > MAX_DESIGNS:
        raise CliError(f"{', '.join(flag for key, flag, _ in _GRID_FLAGS if key in grid)}: the "
                       f"grid has {math.prod(len(v) for v in grid.values())} designs per "
                       f"appendage; accepted at most {MAX_DESIGNS}")
    for key, flag, _ in _GRID_FLAGS:
        values = grid.get(key, ())
        if key == "r":
            if any(v < 0 for v in values):
                raise CliError(f"{flag}: hinge offsets must be >= 0 m")
        elif any(v <= 0 for v in values):
            raise CliError(f"{flag}: values must be > 0")
    if args.verify < 0:
        raise CliError(f"--verify = {args.verify}: accepted range >= 0")
    if args.verify == 0 and args.scheduler is not None:
        raise CliError("--scheduler: only the closed-loop verification runs on Dask; give "
                       "--verify N > 0 (or drop --scheduler)")
    args.processes = processes_from_args(args)
    if not 0 <= args.seed < 2 ** 63:
        raise CliError(f"--seed = {args.seed}: accepted range >= 0")
    finite("--m0", args.m0, positive=True)
    finite("--I0", args.I0, positive=True)
    finite("--dtheta-deg", args.dtheta_deg)
    if args.dtheta_deg == 0:
        raise CliError("--dtheta-deg = 0: accepted: a nonzero rotation [deg]")
    finite("--q0-deg", args.q0_deg)
    for flag, value in (("--torque-limit", args.torque_limit),
                        ("--speed-limit", args.speed_limit),
                        ("--q-range-deg", args.q_range_deg)):
        if value is not None and (math.isnan(value) or value <= 0):
            raise CliError(f"{flag} = {value:g}: accepted range > 0 (or 'none')")
    if args.q_range_deg is not None and args.appendage == "wheel":
        raise CliError("--q-range-deg: only for tails (a wheel turns freely)")
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise CliError(f"--out {args.out}: exists and is not a folder")
    appendages = ("tail", "wheel") if args.appendage == "both" else (args.appendage,)
    return dict(samples=args.samples, grid=grid or None, seed=args.seed, appendages=appendages,
                m0=args.m0, I0=args.I0, dtheta=math.radians(args.dtheta_deg),
                q0=math.radians(args.q0_deg), ranges=args.ranges,
                torque_limit=args.torque_limit,
                speed_limit=args.speed_limit,
                q_range=None if args.q_range_deg is None else math.radians(args.q_range_deg),
                verify=args.verify, engine=args.engine, scheduler=args.scheduler,
                processes=args.processes,
                progress=not args.no_progress, out=args.out)


def _inputs(args, options) -> Inputs:
    robot = args.robot_record
    inputs = Inputs(args)
    body = "robot file" if robot is not None else "default"
    for key, unit, default in (("m0", "kg", 40.0), ("I0", "kg m^2", 2.0)):
        value = getattr(args, key)
        source = body if robot is not None and value == getattr(robot.body, key) else (
            "default" if robot is None and value == default else "flag")
        inputs.add(key, value, unit, source)
    inputs.add("appendages", list(options["appendages"]), "",
               "flag" if args.appendage != "both" else "default")
    if options["samples"] is not None or not options["grid"]:
        inputs.add("samples", options["samples"], "designs per appendage",
                   "flag" if options["samples"] is not None else "default")
    for key, _, _ in _GRID_FLAGS:
        if key in (options["grid"] or {}):
            inputs.add(f"grid_{key}", options["grid"][key], "s" if key == "duration" else
                       ("kg" if key == "m1" else "m"), "flag")
    ranges = {**dict(SWEEP_RANGES.items()), **(options["ranges"] or {})}
    for key, unit in (("m1", "kg"), ("tail_length", "m"), ("wheel_radius", "m"), ("r", "m"),
                      ("duration", "s")):
        source = "robot file" if options["ranges"] is not None and key in options[
            "ranges"] else "default"
        inputs.add(f"range_{key}", [float(v) for v in ranges[key]], unit, source)
    inputs.add("seed", args.seed, "", "flag" if args.seed != 0 else "default")
    inputs.add("dtheta_deg", args.dtheta_deg, "deg",
               "flag" if args.dtheta_deg != 10.0 else "default")
    inputs.add("q0_deg", args.q0_deg, "deg", args.q0_source)
    for key, unit in (("torque_limit", "N m"), ("speed_limit", "rad/s")):
        value = getattr(args, key)
        source = ("flag" if getattr(args, f"{key}_given") else
                  "robot file" if robot is not None and robot.motor is not None else "default")
        inputs.add(key, value, unit, source)
    if args.q_range_deg is not None:
        inputs.add("q_range_deg", args.q_range_deg, "deg",
                   "flag" if args.q_range_given else "robot file")
    inputs.add("verify", args.verify, "designs", "flag" if args.verify else "default")
    return inputs


def run(args) -> int:
    args.torque_limit_given = args.torque_limit is not None
    args.speed_limit_given = args.speed_limit is not None
    args.q_range_given = args.q_range_deg is not None
    options = _options(args)
    inputs = _inputs(args, options)
    with scheduler_errors(args.scheduler):
        result = design_sweep(**options)
    summary = result.summary()
    if args.json:
        print_json(finish("sweep", {**summary, "units": {
            "timing": "s", "designs_per_second": "1/s",
            "worst_relative_difference": "1 (relative)"}}, inputs))
        return 0
    finish("sweep", None, inputs)
    print_robot(args)
    t = summary["timing"]
    print(f"drake-tail sweep: {summary['designs']} designs screened in {t['screening']:.2f} s, "
          f"{summary['verified']} verified in closed loop in {t['verification']:.1f} s; tables "
          f"and plots in {args.out}")
    for appendage, counts in summary["appendages"].items():
        print_table([(key, value, "") for key, value in counts.items()], title=f"{appendage}:")
    if summary["verified"]:
        worst = summary["worst_relative_difference"]
        print_table([(f"|sim / screen - 1|, {key}", value if value is not None else "n/a", "")
                     for key, value in worst.items()], title="verification (worst):")
    return 0
