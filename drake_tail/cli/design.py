"""``drake-tail design``: the momentum-device design formulas of paper IV (eqs. 12-15) for one
design, and optionally its sizing under constraints
(:func:`drake_tail.apps.design.design_report`)."""

import argparse
import math

from drake_tail.apps.design import design_report
from drake_tail.cli.common import (
    CliError,
    add_param_flags,
    finite,
    limit_value,
    params_from_args,
    print_json,
    print_table,
)

__all__ = ["evaluate", "register", "run"]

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
limits."""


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


def evaluate(args) -> dict:
    """The result of ``drake-tail design`` as a dict (what ``--json`` prints)."""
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
    m1_given = args.m1 is not None
    if appendage == "tail" and not m1_given and args.I1 not in (None, 0.0):
        raise CliError("--I1: eq. (14) sizes a point-mass tail (I1 = 0); give --m1 as well to "
                       "evaluate a tail with I1 > 0")
    inputs = {"dtheta_deg": dtheta_deg, "duration": duration,
              "q_range_deg": q_range_deg if appendage == "tail" else None,
              "m1_given": m1_given, "torque_limit": args.torque_limit,
              "speed_limit": args.speed_limit, "mass_budget": args.mass_budget,
              "max_length": args.max_length}
    result = design_report(
        params_from_args(args), dtheta=math.radians(dtheta_deg), duration=duration,
        q_range=math.radians(q_range_deg) if appendage == "tail" else None,
        size_tail_mass=not m1_given, torque_limit=args.torque_limit,
        speed_limit=args.speed_limit, mass_budget=args.mass_budget, max_length=args.max_length,
        inputs=inputs)
    if result.get("mass_source") == "given":
        result["mass_source"] = "--m1"
    return result


def run(args) -> int:
    result = evaluate(args)
    if args.json:
        print_json(result)
        return 0
    d = result["design"]
    size = f"l = {d['l']:g} m" if "l" in d else f"rho = {d['rho']:g} m"
    rows = [("torque (eq. 12)", result["torque"], "N m"),
            ("max_motor_speed (eq. 13)" if result["appendage"] == "wheel"
             else "max_motor_speed (eq. 15)", result["max_motor_speed"], "rad/s"),
            ("peak_power", result["peak_power"], "W"),
            ("hinge_sweep", result["hinge_sweep_deg"], "deg")]
    if result["appendage"] == "tail":
        rows.insert(0, ("tail_mass (eq. 14)", result["tail_mass"] if result["tail_mass"]
                        is not None else "none", "kg" if result["tail_mass"] is not None else ""))
    q = result["quintic_check"]
    if q.get("torque_ratio") is not None:
        rows.append((f"quintic at r = {q['r']:g} m / at r = 0: torque", q["torque_ratio"], ""))
        rows.append((f"quintic at r = {q['r']:g} m / at r = 0: speed", q["speed_ratio"], ""))
    print_table(rows, title=f"design: {result['appendage']}, m1 = {d['m1']:.4g} kg "
                            f"({result.get('mass_source', 'given')}), {size}, "
                            f"dtheta = {result['inputs']['dtheta_deg']:g} deg in "
                            f"{result['inputs']['duration']:g} s")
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
    for line in result["assumptions"]:
        print(f"assumes: {line}")
    for line in result["notes"]:
        print(f"note: {line}")
    return 0
