"""``drake-tail design``: the momentum-device design formulas of paper IV (eqs. 12-15) for one
design, optionally its sizing under constraints (a robot file's motor gives them) and the gear
ratio that minimizes the maneuver time (``--select-gear``)
(:func:`drake_tail.apps.design.design_report`)."""

import argparse
import math

from drake_tail.cli.common import (
    CliError,
    add_param_flags,
    add_robot_flags,
    check_output_path,
    figure_suffixes,
    finite,
    limit_value,
    params_from_args,
    print_json,
    print_table,
    robot_from_args,
)
from drake_tail.cli.inputs import Inputs, degrees, finish, print_robot
from drake_tail.cli.lazy import lazy
from drake_tail.model.constants import DEFAULT_GEAR_MARGIN as DEFAULT_MARGIN
from drake_tail.model.hinge_start import Q0_RULE

design_report = lazy("drake_tail.apps.design", "design_report")

__all__ = ["evaluate", "failed_checks", "register", "run"]

DESCRIPTION = """\
Paper IV design formulas for a tail or a reaction wheel: the bang-bang torque of eq. (12)
(tau = -4 I0 dtheta / t^2; the same for every appendage), the peak motor (hinge) speed of
eq. (13) (wheel, I1 = m1 rho^2) or eq. (15) (point-mass tail) and, for a tail, the mass of
eq. (14) that couples the body rotation to a hinge sweep of --q-range-deg. Without --m1 a tail's
mass is sized by eq. (14) and its speed uses it; with --m1 the given mass is evaluated (and the
eq. (14) mass is still reported). The formulas assume the hinge at the body CoM (r = 0), zero
angular momentum and, for the tail, I1 = 0 (docs/errata.md item 7); --r is used only by the
quintic check at the design's hinge offset. With any of --torque-limit, --speed-limit,
--mass-budget, --max-length the request is also sized (the lightest design that meets every
limit, or the limits that make it infeasible) and the evaluated design is checked against the
limits.

With --robot FILE.yaml the design, the motor and the hinge range come from the robot file (the
design and actuator flags override it); a motor sizes the request with its limits at the hinge
(N x stall torque; its line at the required torque as the speed limit). --select-gear finds the
gear ratio that minimizes the maneuver time under the motor's line with the reflected rotor
inertia N^2 J_m (trajectory optimization at the design's hinge offset), the lowest ratio whose
minimum time meets --duration with --gear-margin to spare (default 10 %: at most 0.9 x the
duration), and prints the time against the gear ratio (--gear-plot draws it). A robot file's
budget: section gives the unset --mass-budget (m1_max) and --max-length (l_max or rho_max).
Without --q0-deg the quintic check and the gear study start at the robot file's flight.q0_deg,
else a tail at +90 deg for a nose-up --dtheta-deg, -90 deg for a nose-down one (a wheel 0), the
middle of the hinge range if that is outside it.

Exit codes: 0 done and every check passed, 1 a check failed (the evaluated design violates the
limits; without --m1 or --robot, no design meets them; or no gear ratio meets --duration with
the margin), 2 bad input, 130/143 interrupted."""


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "design", help="size a tail or a reaction wheel with the paper's formulas (eqs. 12-15)",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_param_flags(parser)
    group = parser.add_argument_group("maneuver")
    group.add_argument("--dtheta-deg", type=float, default=10.0, metavar="DEG",
                       help="body rotation [deg] (> 0 nose-up; default 10)")
    group.add_argument("--duration", type=float, default=0.2, metavar="S",
                       help="maneuver time t [s] (default 0.2)")
    group.add_argument("--q-range-deg", type=float, default=None, metavar="DEG",
                       help="tail only: allowed hinge sweep magnitude [deg] (default 180)")
    group.add_argument("--q0-deg", type=float, default=None, metavar="DEG",
                       help="initial hinge angle [deg] of the quintic check and the gear study "
                            f"(default: the robot file's flight.q0_deg, else {Q0_RULE})")
    group = parser.add_argument_group("constraints (sizing when any is given)")
    group.add_argument("--torque-limit", type=limit_value, default=None, metavar="NM",
                       help="motor torque limit [N m]")
    group.add_argument("--speed-limit", type=limit_value, default=None, metavar="RAD_S",
                       help="motor (hinge) speed limit [rad/s]")
    group.add_argument("--mass-budget", type=limit_value, default=None, metavar="KG",
                       help="largest appendage mass [kg]")
    group.add_argument("--max-length", type=limit_value, default=None, metavar="M",
                       help="largest tail length l or wheel radius rho [m] (default: the "
                            "design's l or rho)")
    add_robot_flags(parser, hinge_range_flags=False)
    group = parser.add_argument_group("gear ratio (needs a motor: --robot or the motor flags)")
    group.add_argument("--select-gear", action="store_true",
                       help="find the gear ratio of the fastest maneuver under the motor's line")
    group.add_argument("--gear-ratios", type=str, default=None, metavar="N1,N2,...",
                       help="the ratios to try (default 17 around the inertia match "
                            "sqrt(I_load / J_m), then refined)")
    group.add_argument("--gear-plot", default=None, metavar="FILE.png",
                       help="write the maneuver time against the gear ratio to a figure")
    group.add_argument("--gear-margin", type=float, default=DEFAULT_MARGIN, metavar="FRACTION",
                       help="the lowest sufficient ratio's time is at most (1 - FRACTION) x "
                            f"--duration, 0 <= FRACTION < 1 (default {DEFAULT_MARGIN:g})")
    out = parser.add_argument_group("output")
    out.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.set_defaults(func=run)


def _check_limits(args):
    for flag, value in (("--torque-limit", args.torque_limit), ("--speed-limit", args.speed_limit),
                        ("--mass-budget", args.mass_budget), ("--max-length", args.max_length)):
        if value is not None and (math.isnan(value) or value <= 0):
            raise CliError(f"{flag} = {value:g}: accepted range > 0 (or 'none')")
    if args.max_length is not None and math.isinf(args.max_length):
        raise CliError("--max-length = inf: give a finite largest size [m]")


def _gear_ratios(text):
    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise CliError(f"--gear-ratios {text!r}: give numbers > 0 separated by commas") from None
    if not values or any(not (math.isfinite(v) and v > 0) for v in values):
        raise CliError(f"--gear-ratios {text!r}: accepted finite numbers > 0")
    return values


def evaluate(args) -> dict:
    """The result of ``drake-tail design`` as a dict (what ``--json`` prints)."""
    robot = robot_from_args(args)
    motor = hinge = None
    sources = {key: "flag" for key in ("q_range_deg", "mass_budget", "max_length", "q0_deg")
               if getattr(args, key) is not None}
    appendage_given = args.appendage is not None
    if robot is not None:
        motor, hinge = robot.motor_model(), robot.hinge_range()
        if args.appendage is None:
            args.appendage = robot.appendage.type
        if args.q_range_deg is None and robot.appendage.type == "tail" and hinge.limited:
            args.q_range_deg = math.degrees(hinge.q_max - hinge.q_min)
            sources["q_range_deg"] = "robot file"
        budget = robot.budget
        if budget is not None:
            size = budget.l_max if robot.appendage.type == "tail" else budget.rho_max
            for key, value in (("mass_budget", budget.m1_max), ("max_length", size)):
                if getattr(args, key) is None and value is not None:
                    setattr(args, key, float(value))
                    sources[key] = "robot file"
        if args.q0_deg is None and robot.flight is not None and robot.flight.q0_deg is not None:
            args.q0_deg = float(robot.flight.q0_deg)
            sources["q0_deg"] = "robot file"
    margin = finite("--gear-margin", args.gear_margin)
    if not 0 <= margin < 1:
        raise CliError(f"--gear-margin = {margin:g}: accepted range 0 <= FRACTION < 1")
    if args.select_gear and motor is None:
        raise CliError("--select-gear: needs a motor (a robot file with a motor entry, or "
                       "--motor-stall-torque and --motor-free-speed)")
    gear_ratios = _gear_ratios(args.gear_ratios)
    q0 = None if args.q0_deg is None else math.radians(finite("--q0-deg", args.q0_deg))
    gear_plot = None if args.gear_plot is None else check_output_path(
        "--gear-plot", args.gear_plot, figure_suffixes())
    if not args.select_gear and (gear_ratios is not None or gear_plot is not None):
        raise CliError("--gear-ratios/--gear-plot: only with --select-gear")
    appendage = args.appendage or "tail"
    dtheta_deg = finite("--dtheta-deg", args.dtheta_deg)
    if dtheta_deg == 0:
        raise CliError("--dtheta-deg = 0: accepted: a nonzero rotation [deg]")
    duration = finite("--duration", args.duration, positive=True)
    _check_limits(args)
    if appendage == "wheel" and args.q_range_deg is not None:
        raise CliError("--q-range-deg: only for --appendage tail (a wheel turns freely)")
    q_range_deg = 180.0 if args.q_range_deg is None else args.q_range_deg
    if appendage == "tail":
        finite("--q-range-deg", q_range_deg, positive=True)
    m1_given = args.m1 is not None or robot is not None
    if appendage == "tail" and not m1_given and args.I1 not in (None, 0.0):
        raise CliError("--I1: eq. (14) sizes a point-mass tail (I1 = 0); give --m1 as well to "
                       "evaluate a tail with I1 > 0")
    inputs = {"dtheta_deg": dtheta_deg, "duration": duration,
              "q_range_deg": q_range_deg if appendage == "tail" else None,
              "m1_given": m1_given, "torque_limit": args.torque_limit,
              "speed_limit": args.speed_limit, "mass_budget": args.mass_budget,
              "max_length": args.max_length}
    params = robot.params() if robot is not None else params_from_args(args)
    result = design_report(
        params, dtheta=math.radians(dtheta_deg), duration=duration,
        q_range=math.radians(q_range_deg) if appendage == "tail" else None,
        size_tail_mass=not m1_given, torque_limit=args.torque_limit,
        speed_limit=args.speed_limit, mass_budget=args.mass_budget, max_length=args.max_length,
        inputs={**inputs, "robot": args.robot}, motor=motor, hinge=hinge,
        select_gear=args.select_gear, gear_ratios=gear_ratios, q0=q0, gear_plot=gear_plot,
        gear_margin=margin)
    if result.get("mass_source") == "given":
        result["mass_source"] = "--m1"
    result["sources"] = _sources(args, result, robot is not None)
    result["verdict"] = _verdict(result)
    record = Inputs(args)
    record.design(params, args, robot=robot)
    if not appendage_given:
        record.add("appendage", params.appendage, "", "robot file" if robot else "default")
    record.motor(motor, args, robot=robot)
    record.hinge(hinge, args, robot=robot)
    record.add("dtheta_deg", dtheta_deg, "deg", "flag" if dtheta_deg != 10.0 else "default")
    record.add("duration", duration, "s", "flag" if duration != 0.2 else "default")
    if appendage == "tail":
        record.add("q_range_deg", q_range_deg, "deg", sources.get("q_range_deg", "default"))
    record.add("q0_deg", degrees(result["quintic_check"]["q0"]), "deg",
               sources.get("q0_deg", "default"))
    for key, unit in (("torque_limit", "N m"), ("speed_limit", "rad/s"),
                      ("mass_budget", "kg"), ("max_length", "m")):
        value = getattr(args, key)
        if value is not None:
            record.add(key, value, unit, sources.get(key, "flag"))
    if args.select_gear:
        record.add("gear_margin", margin, "1 (fraction of --duration)",
                   "flag" if margin != DEFAULT_MARGIN else "default")
    result["request"] = result.pop("inputs")
    finish("design", result, record, params=params)
    return result


def failed_checks(result) -> list:
    """The checks of a design result that failed (the exit code is 1 when any did)."""
    failed = []
    evaluated = result["request"].get("m1_given")  # a given design is judged by its own check
    if "sizing" in result and not result["sizing"]["feasible"] and not evaluated:
        failed.append("no design meets the limits")
    if "design_check" in result and not result["design_check"]["feasible"]:
        failed.append("the evaluated design violates the limits")
    requirement = result.get("gear_selection", {}).get("requirement") or {}
    if requirement and not requirement.get("met"):
        failed.append(f"no gear ratio meets the duration with the {requirement['margin']:g} "
                      "margin")
    return failed


_UNIT = {"m0": "kg", "I0": "kg m^2", "m1": "kg", "I1": "kg m^2", "r": "m", "l": "m", "rho": "m"}


def _sources(args, result, from_robot) -> dict:
    """Where each design number came from: ``"--m1"`` (a flag), ``"robot file"``, ``"eq. (14)"``
    (a tail's sized mass), ``"m1 rho^2"`` (a rim wheel's inertia) or ``"paper default"``."""
    names = ("m0", "I0", "m1", "I1", "r", "l" if result["appendage"] == "tail" else "rho")
    sources = {}
    for name in names:
        if getattr(args, name, None) is not None:
            sources[name] = f"--{name}"
        elif from_robot:
            sources[name] = "robot file"
        else:
            sources[name] = "paper default"
    if result.get("mass_source") == "eq. (14)":
        sources["m1"] = "eq. (14)"
    if result["appendage"] == "wheel" and getattr(args, "I1", None) is None and not from_robot:
        sources["I1"] = "m1 rho^2"
    return sources


def _verdict(result) -> str:
    """One line: whether the request can be met (with limits) or what was evaluated."""
    kind = result["appendage"]
    if "sizing" not in result:
        return (f"no limits given, nothing sized: the eq. (12)-(15) requirements of the {kind} "
                "below (give --torque-limit, --speed-limit, --mass-budget or --max-length to "
                "size one)")
    s, check = result["sizing"], result["design_check"]
    this = ("the evaluated design meets them" if check["feasible"] else
            "the evaluated design does not (" + "; ".join(check["violates"]) + ")")
    if not s["feasible"]:
        return (f"INFEASIBLE: no {kind} meets the limits: " + "; ".join(s["reasons"])
                + ("; the evaluated design (its own eq. 12-15 sweep) meets them"
                   if check["feasible"] else ""))
    if s["best"]:
        b = s["best"]
        name = "l" if kind == "tail" else "rho"
        return (f"feasible: the lightest {kind} that meets the limits has {name} = "
                f"{b['length']:.4g} m, m1 = {b['m1']:.4g} kg; {this}")
    return f"feasible: every {kind} of the sizing meets the limits; {this}"


def run(args) -> int:
    result = evaluate(args)
    status = 1 if failed_checks(result) else 0
    if args.json:
        print_json(result)
        return status
    print(f"verdict: {result['verdict']}")
    print_robot(args)
    sources = result["sources"]
    groups = {"given": [], "robot file": [], "paper defaults (not given)": [], "sized": [],
              "derived": []}
    for name, origin in sources.items():
        value = f"{name} = {result['design'].get(name, 0.0):.4g} {_UNIT[name]}"
        group = {"robot file": "robot file", "paper default": "paper defaults (not given)",
                 "eq. (14)": "sized", "m1 rho^2": "derived"}.get(origin, "given")
        groups[group].append(value if group in ("robot file", "paper defaults (not given)")
                             else f"{value} ({origin})")
    for group, values in groups.items():
        if values:
            print(f"{group}: {', '.join(values)}")
    d = result["design"]
    size = f"l = {d['l']:g} m" if "l" in d else f"rho = {d['rho']:g} m"
    rows = [("torque (eq. 12)", result["torque"], "N m"),
            ("max_hinge_rate (eq. 13)" if result["appendage"] == "wheel"
             else "max_hinge_rate (eq. 15)", result["max_hinge_rate"], "rad/s"),
            ("peak_power", result["peak_power"], "W"),
            ("hinge_sweep", result["hinge_sweep_deg"], "deg")]
    if result["appendage"] == "tail":
        rows.insert(0, ("tail_mass (eq. 14)", result["tail_mass"] if result["tail_mass"]
                        is not None else "none", "kg" if result["tail_mass"] is not None else ""))
    q = result["quintic_check"]
    if q.get("torque_ratio") is not None:
        start = f"from q0 = {math.degrees(q['q0']):g} deg"
        rows.append((f"quintic at r = {q['r']:g} m / at r = 0 {start}: torque",
                     q["torque_ratio"], ""))
        rows.append((f"quintic at r = {q['r']:g} m / at r = 0 {start}: speed",
                     q["speed_ratio"], ""))
    print_table(rows, title=f"design: {result['appendage']}, m1 = {d['m1']:.4g} kg "
                            f"({sources['m1']}), {size}, "
                            f"dtheta = {result['request']['dtheta_deg']:g} deg in "
                            f"{result['request']['duration']:g} s")
    if "sizing" in result:
        s = result["sizing"]
        print(f"sizing: {'feasible' if s['feasible'] else 'INFEASIBLE'}")
        for reason in s["reasons"]:
            print(f"  - {reason}")
        if s["best"]:
            b = s["best"]
            print(f"  lightest: length {b['length']:.4g} m, m1 = {b['m1']:.4g} kg, torque "
                  f"{b['torque']:.4g} N m, speed {b['speed']:.4g} rad/s")
        c = result["design_check"]
        print(f"this design: {'meets the limits' if c['feasible'] else 'violates:'}")
        for v in c["violates"]:
            print(f"  - {v}")
    if "best_gear_ratio" in result:
        print(f"gear ratio: best N = {result['best_gear_ratio']:.4g} (maneuver time "
              f"{result['best_time']:.4g} s; inertia match N* = "
              f"{result['gear_selection']['inertia_match_ratio']:.4g})")
        req = result["gear_selection"]["requirement"]
        if req["met"]:
            print(f"gear ratio: lowest N = {req['lowest_gear_ratio']:.4g} meets "
                  f"{req['required_time']:g} s with a {100 * req['margin']:g} % margin "
                  f"(maneuver time {req['lowest_time']:.4g} s <= {req['time_target']:.4g} s)")
        else:
            print(f"GEAR RATIO: no ratio tried meets {req['required_time']:g} s with a "
                  f"{100 * req['margin']:g} % margin (time <= {req['time_target']:.4g} s)")
        rows = [(f"N = {row['gear_ratio']:.4g}",
                 "infeasible" if not row["feasible"] else row["min_time"],
                 "" if not row["feasible"] else "s") for row in result["gear_table"]]
        print_table(rows, title="  minimum maneuver time vs gear ratio")
        if result["outputs"]["gear_plot"] is not None:
            print(f"wrote {result['outputs']['gear_plot']}")
    for line in result["assumptions"]:
        print(f"assumes: {line}")
    for line in result["notes"]:
        print(f"note: {line}")
    return status
