"""``drake-tail design``: the momentum-device design formulas of paper IV (eqs. 12-15) for one
design, and optionally its sizing under constraints (drake_tail.analysis.design). No physics here."""

import argparse
import math

from .common import (
    CliError,
    add_param_flags,
    finite,
    limit_value,
    params_from_args,
    print_json,
    print_table,
)

DESCRIPTION = """\
Paper IV design formulas for a tail or a reaction wheel: the bang-bang torque of eq. (12)
(tau = -4 I0 dtheta / t^2; the same for every appendage), the peak motor (hinge) speed of
eq. (13) (wheel, I1 = m1 rho^2) or eq. (15) (point-mass tail) and, for a tail, the mass of
eq. (14) that couples the body rotation to a hinge sweep of --q-range-deg. Without --m1 a tail's
mass is sized by eq. (14) and its speed uses it; with --m1 the given mass is evaluated (and the
eq. (14) mass is still reported). The formulas assume the hinge at the body CoM (r = 0), zero
angular momentum and, for the tail, I1 = 0 (ERRATA item 7); --r is used only by the quintic
check at the design's hinge offset. With any of --torque-limit, --speed-limit, --mass-budget,
--max-length the request is also sized (the lightest design that meets every limit, or the
limits that make it infeasible) and the evaluated design is checked against the limits."""

_FIELD_FLAGS = {"dtheta": "--dtheta-deg", "duration": "--duration", "q_range": "--q-range-deg",
                "max_length": "--max-length", "torque_limit": "--torque-limit",
                "speed_limit": "--speed-limit", "mass_budget": "--mass-budget", "m0": "--m0",
                "I0": "--I0", "l": "--l", "m1": "--m1", "I1": "--I1", "tau": "--duration"}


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


def _flag_error(err) -> CliError:
    message = str(err)
    name = message.split(" ", 1)[0].split("[", 1)[0].split(":", 1)[0]
    flag = _FIELD_FLAGS.get(name)
    return CliError(f"{flag}: {message}" if flag else message)


def _check_limits(args):
    for flag, value in (("--torque-limit", args.torque_limit), ("--speed-limit", args.speed_limit),
                        ("--mass-budget", args.mass_budget), ("--max-length", args.max_length)):
        if value is not None and (math.isnan(value) or value <= 0):
            raise CliError(f"{flag} = {value:g}: accepted range > 0 (or 'none')")
    if args.max_length is not None and math.isinf(args.max_length):
        raise CliError("--max-length = inf: give a finite largest size [m]")


def evaluate(args) -> dict:
    """The result of ``drake-tail design`` as a dict (what ``--json`` prints)."""
    from drake_tail.analysis import design
    from drake_tail.analysis.design import DesignError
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
    params = params_from_args(args)
    dtheta = math.radians(dtheta_deg)
    q_range = math.radians(q_range_deg)
    notes = []
    result = {"appendage": appendage}
    if appendage == "tail":
        dq = -q_range * math.copysign(1.0, dtheta)
        try:
            sized = float(design.tail_mass(dtheta, dq, params.l, params.I0, params.m0))
        except DesignError as err:
            if not m1_given:
                raise CliError(f"--l / --q-range-deg / --dtheta-deg: {err}") from None
            sized = None
            notes.append(f"no eq. (14) mass for this sweep: {err}")
        if not m1_given:
            params = params.replace(m1=sized)
        result["tail_mass"] = sized
        result["mass_source"] = "--m1" if m1_given else "eq. (14)"
    try:
        formula = design.formula_requirements(params, dtheta=dtheta, duration=duration)
    except DesignError as err:
        raise _flag_error(err) from None
    length = params.l if appendage == "tail" else params.rho
    result.update({
        "torque": formula["torque"],
        "torque_signed": formula["torque_signed"],
        "max_motor_speed": formula["speed"],
        "peak_power": formula["torque"] * formula["speed"],
        "hinge_sweep": formula["sweep"],
        "hinge_sweep_deg": math.degrees(formula["sweep"]),
        "design": {"m0": params.m0, "I0": params.I0, "m1": params.m1, "I1": params.I1,
                   ("l" if appendage == "tail" else "rho"): length, "M22": formula["M22"],
                   "r": params.r},
        "units": {"torque": "N m", "max_motor_speed": "rad/s", "tail_mass": "kg",
                  "peak_power": "W", "hinge_sweep": "rad"},
        "inputs": {"dtheta_deg": dtheta_deg, "duration": duration,
                   "q_range_deg": q_range_deg if appendage == "tail" else None,
                   "m1_given": m1_given, "torque_limit": args.torque_limit,
                   "speed_limit": args.speed_limit, "mass_budget": args.mass_budget,
                   "max_length": args.max_length},
    })
    assumptions = [
        "hinge at the body CoM (r = 0): eqs. (12)-(15) decouple the body and the hinge "
        "(ERRATA item 7); the design's r is not used by them",
        "zero initial angular momentum (h0 = 0)",
        "bang-bang torque: +tau for t/2, -tau for t/2 (eq. 12); the speed peaks at t/2",
        "torque_signed is the motor's torque on the appendage (positive +q); a nose-up rotation "
        "needs a negative one",
    ]
    if appendage == "tail":
        assumptions.append("point-mass tail, I1 = 0 (eqs. 14, 15)" if params.I1 == 0 else
                           f"tail with I1 = {params.I1:g} kg m^2: eq. (15) evaluated with "
                           "mu l^2 -> I1 + mu l^2")
        if not m1_given:
            assumptions.append(f"tail mass from eq. (14) for the full hinge sweep of "
                               f"{q_range_deg:g} deg")
    else:
        assumptions.append("rim wheel, I1 = m1 rho^2 (eq. 13), CoM on its axis (l = 0)")
    result["assumptions"] = assumptions
    result["quintic_check"] = _quintic_check(params, dtheta, duration)

    if any(v is not None for v in (args.torque_limit, args.speed_limit, args.mass_budget,
                                   args.max_length)):
        result["sizing"] = _sizing(appendage, params, dtheta, duration, q_range, args, length)
        result["design_check"] = _design_check(appendage, result, params, q_range, args, length)
    result["notes"] = notes
    return result


def _quintic_check(params, dtheta, duration) -> dict:
    """The quintic body-angle maneuver at the design's r and at r = 0 (screen_designs)."""
    from drake_tail.analysis import design
    out = {"maneuver": "quintic body-angle plan, ideal tracking (screen_designs)", "r": params.r}
    for label, r in (("at_r", params.r), ("at_r0", 0.0)):
        res = design.screen_designs(m0=params.m0, I0=params.I0, m1=params.m1, I1=params.I1,
                                    r=r, l=params.l, dtheta=dtheta, duration=duration)
        if bool(res.singular):
            out[label] = None
            out.setdefault("notes", []).append(
                f"r = {r:g} m: the maneuver needs M12(q) = 0 (body-angle singularity)")
        else:
            out[label] = {"peak_torque": float(res.peak_torque),
                          "peak_speed": float(res.peak_speed),
                          "hinge_sweep": float(res.sweep)}
    if out["at_r"] and out["at_r0"]:
        out["torque_ratio"] = out["at_r"]["peak_torque"] / out["at_r0"]["peak_torque"]
        out["speed_ratio"] = out["at_r"]["peak_speed"] / out["at_r0"]["peak_speed"]
    return out


def _sizing(appendage, params, dtheta, duration, q_range, args, length) -> dict:
    from drake_tail.analysis import design
    from drake_tail.analysis.design import DesignError
    inf = math.inf
    max_length = args.max_length if args.max_length is not None else length
    kwargs = dict(m0=params.m0, I0=params.I0, dtheta=dtheta, duration=duration,
                  max_length=max_length,
                  torque_limit=inf if args.torque_limit is None else args.torque_limit,
                  speed_limit=inf if args.speed_limit is None else args.speed_limit,
                  mass_budget=inf if args.mass_budget is None else args.mass_budget)
    if appendage == "tail":
        kwargs["q_range"] = q_range
    try:
        res = design.size_appendage(appendage, **kwargs)
    except DesignError as err:
        if "speed_limit or mass_budget" not in str(err):
            raise _flag_error(err) from None
        # a wheel without a speed limit or mass budget: any mass works, there is no lightest
        return {"feasible": True, "reasons": [], "best": None, "feasible_candidates": None,
                "torque_required": _formula_torque(params, dtheta, duration),
                "notes": ["no --speed-limit or --mass-budget: every wheel mass meets the other "
                          "limits (eq. 13 speed -> inf as m1 -> 0), so there is no lightest "
                          "wheel; give --speed-limit to size one"]}
    return {"feasible": res.feasible, "reasons": list(res.reasons),
            "best": None if res.best is None else res.best.as_dict(),
            "feasible_candidates": int(res.candidates["feasible"].sum()),
            "candidates": int(len(res.candidates["m1"])),
            "torque_required": res.torque_required, "notes": list(res.notes)}


def _formula_torque(params, dtheta, duration) -> float:
    from drake_tail.analysis.design import bang_bang_torque
    return abs(float(bang_bang_torque(params.I0, dtheta, duration)))


def _design_check(appendage, result, params, q_range, args, length) -> dict:
    """The evaluated design against the limits (eq. 12-15 values)."""
    violates = []
    if args.torque_limit is not None and result["torque"] > args.torque_limit:
        violates.append(f"torque limit: {result['torque']:.4g} N m > {args.torque_limit:g} N m")
    if args.speed_limit is not None and result["max_motor_speed"] > args.speed_limit:
        violates.append(f"speed limit: {result['max_motor_speed']:.4g} rad/s > "
                        f"{args.speed_limit:g} rad/s")
    if args.mass_budget is not None and params.m1 > args.mass_budget:
        violates.append(f"mass budget: m1 = {params.m1:.4g} kg > {args.mass_budget:g} kg")
    if args.max_length is not None and length > args.max_length:
        name = "l" if appendage == "tail" else "rho"
        violates.append(f"max length: {name} = {length:g} m > {args.max_length:g} m")
    if appendage == "tail" and result["hinge_sweep"] > q_range * (1 + 1e-12):
        violates.append(f"hinge range: sweep {result['hinge_sweep_deg']:.4g} deg > "
                        f"{math.degrees(q_range):g} deg")
    return {"feasible": not violates, "violates": violates}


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
