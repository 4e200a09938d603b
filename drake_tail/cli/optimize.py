"""``drake-tail optimize``: the best maneuver under real actuator limits (beyond the paper).

Drake's DirectCollocation on the reduced model (:mod:`drake_tail.drake.trajopt`): minimum time for
a body rotation, or minimum ``integral tau^2 dt`` for a given duration, under a torque limit, a
hinge-speed limit, a DC-motor line and a hinge range; then the plan is tracked in closed loop on
the URDF MultibodyPlant with the torque limit active, and every limit is checked there
(:func:`drake_tail.apps.optimize.run_optimize`).

With ``--robot`` (or the actuator flags) the design, the motor and the hinge range are the
robot's: the plan's model carries the reflected inertia N^2 J_m, its limits are the motor's line
at its gear ratio (:meth:`~drake_tail.model.limits.ActuatorLimits.from_motor`, plus any
``--torque-limit``/``--speed-limit``) and the closed-loop check runs with the motor's envelope.

Without ``--q0-deg`` the start is the robot file's ``flight.q0_deg``, else the one rule of
:func:`~drake_tail.model.hinge_start.default_q0` (:data:`~drake_tail.model.hinge_start.Q0_RULE`);
without ``--body-rate`` the robot file's ``flight.body_rate``, else 0.

Exit codes: 0 a feasible plan that (unless ``--no-check``) held every limit in closed loop, 1 the
request is infeasible or the closed-loop run broke a limit (the reason is printed; ``--json``
still prints the document), 2 bad input, 130/143 interrupted.
"""

import math

from drake_tail.cli.common import (
    CliError,
    add_output_flags,
    add_param_flags,
    add_robot_flags,
    check_duration,
    finite,
    output_paths,
    params_from_args,
    print_json,
    print_table,
    print_written,
    robot_from_args,
)
from drake_tail.cli.inputs import Inputs, degrees, finish, print_robot
from drake_tail.cli.lazy import lazy
from drake_tail.model.hinge_start import Q0_RULE, default_q0, rotation_to_produce

run_optimize = lazy("drake_tail.apps.optimize", "run_optimize")
ActuatorLimits = lazy("drake_tail.model.limits", "ActuatorLimits")
HingeRange = lazy("drake_tail.model.robot_hardware", "HingeRange")

__all__ = ["register", "resolve", "run"]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "optimize",
        help="optimal maneuver under actuator limits (Drake trajectory optimization)",
        description="Minimum-time or minimum-energy body rotation under a torque limit, a "
                    "hinge-speed limit, a DC-motor line |tau| <= stall (1 - |qdot|/free) and a "
                    "hinge range, by Drake's DirectCollocation (SNOPT, else IPOPT) on the reduced "
                    "model; then tracked in closed loop on the URDF plant with the torque limit "
                    "active. Exit code 0: feasible and every limit held in closed loop, 1: "
                    "infeasible or a limit broken in closed loop (reason printed), 2: bad input.")
    add_param_flags(parser)
    group = parser.add_argument_group("maneuver")
    group.add_argument("--objective", choices=("min-time", "min-energy"), default="min-time",
                       help="min-time (needs --torque-limit or --hinge-stall-torque/"
                            "--hinge-free-speed) or min-energy (integral tau^2 dt over --duration) "
                            "(default min-time)")
    group.add_argument("--dtheta-deg", type=float, default=10.0, metavar="DEG",
                       help="body rotation [deg] (default 10)")
    group.add_argument("--duration", type=float, default=None, metavar="S",
                       help="maneuver time for min-energy [s] (default 0.2)")
    group.add_argument("--q0-deg", type=float, default=None, metavar="DEG",
                       help="initial hinge angle [deg], 0 straight back, +90 straight down "
                            f"(default: the robot file's flight.q0_deg, else {Q0_RULE})")
    group.add_argument("--body-rate", type=float, default=None, metavar="RAD_S",
                       help="initial body pitch rate [rad/s], hinge at rest; sets h0 (default: "
                            "the robot file's flight.body_rate, else 0)")
    limits = parser.add_argument_group("actuator limits (unlimited when omitted)")
    limits.add_argument("--torque-limit", type=float, default=None, metavar="NM",
                        help="hinge torque |tau| <= NM [N m]; also the URDF effort limit of "
                             "the closed-loop run")
    limits.add_argument("--speed-limit", type=float, default=None, metavar="RAD_S",
                        help="hinge rate |qdot| <= RAD_S [rad/s]")
    limits.add_argument("--hinge-stall-torque", type=float, default=None, metavar="NM",
                        help="motor line at the hinge: stall torque [N m] (with "
                             "--hinge-free-speed)")
    limits.add_argument("--hinge-free-speed", type=float, default=None, metavar="RAD_S",
                        help="motor line at the hinge: no-load hinge rate [rad/s] (with "
                             "--hinge-stall-torque)")
    limits.add_argument("--q-min-deg", type=float, default=None, metavar="DEG",
                        help="hinge range lower stop [deg]")
    limits.add_argument("--q-max-deg", type=float, default=None, metavar="DEG",
                        help="hinge range upper stop [deg]")
    add_robot_flags(parser, hinge_range_flags=False)
    solve = parser.add_argument_group("solver")
    solve.add_argument("--knots", type=int, default=41, help="knots of the first solve (41)")
    solve.add_argument("--refine-knots", type=int, default=61,
                       help="knots of the refining solve, 0 for none (61)")
    solve.add_argument("--solver", choices=("snopt", "ipopt"), default=None,
                       help="NLP solver (default SNOPT if this Drake ships it, else IPOPT)")
    solve.add_argument("--no-check", action="store_true",
                       help="skip the closed-loop simulation on the URDF plant")
    add_output_flags(parser, json_help="print the result as JSON",
                     plot_help="write the plan (and the closed-loop run) to a figure",
                     html_help="write a self-contained Meshcat replay of the closed-loop run",
                     csv_help="write the closed-loop run's time history (the plan's with "
                              "--no-check) to a CSV file, SI units")
    parser.set_defaults(func=run)


def _limits_from_args(args):
    torque = finite("--torque-limit", args.torque_limit, positive=True)
    speed = finite("--speed-limit", args.speed_limit, positive=True)
    stall = finite("--hinge-stall-torque", args.hinge_stall_torque, positive=True)
    free = finite("--hinge-free-speed", args.hinge_free_speed, positive=True)
    if (stall is None) != (free is None):
        raise CliError("--hinge-stall-torque/--hinge-free-speed: the motor line needs both")
    q_min = finite("--q-min-deg", args.q_min_deg)
    q_max = finite("--q-max-deg", args.q_max_deg)
    if q_min is not None and q_max is not None and not q_min < q_max:
        raise CliError(f"--q-min-deg = {q_min:g}, --q-max-deg = {q_max:g}: need q-min < q-max")
    return ActuatorLimits(torque_limit=torque, speed_limit=speed, hinge_stall_torque=stall,
                          hinge_free_speed=free,
                          q_min=None if q_min is None else math.radians(q_min),
                          q_max=None if q_max is None else math.radians(q_max))


def resolve(args) -> dict:
    """Check the flags and return the :func:`~drake_tail.apps.optimize.run_optimize` keywords.

    Raises:
        CliError: naming the bad flag.
    """
    robot = robot_from_args(args, hinge_flags_make_a_robot=False)
    params = robot.params() if robot is not None else params_from_args(args)
    limits = _limits_from_args(args)
    motor = hinge = None
    if robot is not None:
        motor = robot.motor_model()
        hinge = robot.hinge_range()
        q_min = limits.q_min if limits.q_min is not None else hinge.q_min
        q_max = limits.q_max if limits.q_max is not None else hinge.q_max
        if motor is not None:
            if limits.has_motor_line:
                raise CliError("--hinge-stall-torque/--hinge-free-speed: the motor line comes "
                               "from the "
                               "robot's motor (its gear ratio, stall torque and free speed); "
                               "drop them or the motor")
            limits = ActuatorLimits.from_motor(motor, q_min=q_min, q_max=q_max,
                                               torque_limit=limits.torque_limit,
                                               speed_limit=limits.speed_limit)
        else:
            limits = ActuatorLimits(
                torque_limit=limits.torque_limit, speed_limit=limits.speed_limit,
                q_min=None if not math.isfinite(q_min) else q_min,
                q_max=None if not math.isfinite(q_max) else q_max)
        hinge = HingeRange(-math.inf if limits.q_min is None else limits.q_min,
                           math.inf if limits.q_max is None else limits.q_max, hinge.enforce)
    dtheta_deg = finite("--dtheta-deg", args.dtheta_deg)
    spec = None if robot is None else robot.flight
    inputs = Inputs(args)
    body_rate = inputs.pick("body_rate", "rad/s", flag=finite("--body-rate", args.body_rate),
                            robot=None if spec is None else spec.body_rate, default=0.0)
    if args.q0_deg is not None:
        q0 = math.radians(finite("--q0-deg", args.q0_deg))
        source = "flag"
    elif robot is not None and spec is not None and spec.q0_deg is not None:
        q0, source = math.radians(spec.q0_deg), "robot file"
    else:
        rotation = rotation_to_produce(math.radians(dtheta_deg), body_rate,
                                       args.duration or 0.0)
        q0, source = default_q0(params.appendage, rotation,
                                -math.inf if limits.q_min is None else limits.q_min,
                                math.inf if limits.q_max is None else limits.q_max), "default"
    inputs.add("q0_deg", degrees(q0), "deg", source)
    duration = check_duration("--duration", args.duration)
    if args.objective == "min-time":
        if limits.torque_bound is None:
            raise CliError("--objective min-time needs --torque-limit or --hinge-stall-torque/"
                           "--hinge-free-speed: without a torque bound the maneuver is "
                           "instantaneous")
        if duration is not None:
            raise CliError("--duration: only for --objective min-energy (min-time finds it)")
    elif duration is None:
        duration = 0.2
    if args.knots < 5:
        raise CliError(f"--knots = {args.knots}: accepted integers >= 5")
    if args.refine_knots != 0 and args.refine_knots < 5:
        raise CliError(f"--refine-knots = {args.refine_knots}: accepted 0 (none) or >= 5")
    if args.no_check and args.html is not None:
        raise CliError("--html replays the closed-loop run: drop --no-check")
    if dtheta_deg == 0.0 and body_rate == 0.0:
        raise CliError("--dtheta-deg = 0 from rest: nothing to optimize")
    inputs.design(params, args, robot=robot)
    inputs.motor(motor, args, robot=robot)
    inputs.hinge(hinge, args, robot=robot)
    inputs.add("objective", args.objective, "",
               "flag" if args.objective != "min-time" else "default")
    inputs.add("dtheta_deg", dtheta_deg, "deg", "flag" if dtheta_deg != 10.0 else "default")
    inputs.add("duration", duration, "s", "flag" if args.duration is not None else "default")
    for key, unit in (("torque_limit", "N m"), ("speed_limit", "rad/s")):
        if getattr(args, key, None) is not None:
            inputs.add(key, getattr(args, key), unit, "flag")
    inputs.add("knots", args.knots, "", "flag" if args.knots != 41 else "default")
    inputs.add("refine_knots", args.refine_knots, "",
               "flag" if args.refine_knots != 61 else "default")
    return dict(params=params, objective=args.objective, dtheta=math.radians(dtheta_deg),
                duration=duration, q0=q0, body_rate=body_rate, limits=limits,
                num_knots=args.knots, refine_knots=args.refine_knots or None, solver=args.solver,
                motor=motor, hinge=hinge, inputs=inputs)


def run(args) -> int:
    kwargs = resolve(args)
    inputs = kwargs.pop("inputs")
    plot, html, csv = output_paths(args)
    summary = run_optimize(**kwargs, check=not args.no_check, plot=plot, html=html, csv=csv,
                           csv_dt=args.csv_dt)
    sim = summary["simulation"]
    status = 0 if summary["feasible"] and (sim is None or sim["limits_held"]) else 1
    p = kwargs["params"]
    if args.json:
        print_json(finish("optimize", summary, inputs, params=p))
        return status
    finish("optimize", None, inputs, params=p)
    print_robot(args)
    size = f"l = {p.l:g} m" if p.appendage == "tail" else f"rho = {p.rho:g} m"
    title = (f"optimize: {p.appendage} (m1 = {p.m1:g} kg, I1 = {p.I1:g} kg m^2, r = {p.r:g} m, "
             f"{size}), {summary['objective']}, dtheta = {args.dtheta_deg:g} deg, "
             f"q0 = {inputs.value('q0_deg'):g} deg, body rate = "
             f"{inputs.value('body_rate'):g} rad/s")
    if not summary["feasible"]:
        print(title)
        print(f"  {summary['reason']}")
        return 1
    rows = [("solver", f"{summary['solver']} ({summary['status']}, {summary['num_knots']} knots)",
             ""),
            ("duration", summary["duration"], "s"), ("peak_torque", summary["peak_torque"], "N m"),
            ("peak_hinge_rate", summary["peak_hinge_rate"], "rad/s"),
            ("peak_rotor_speed", summary["peak_rotor_speed"], "rad/s"),
            ("gear_ratio", summary["gear_ratio"], ""),
            ("energy (int tau^2 dt)", summary["energy"], "N^2 m^2 s"),
            ("positive_work", summary["positive_work"], "J"),
            ("active_limits", ", ".join(summary["active_limits"]) or "none", ""),
            ("final_hinge_rate", summary["final_hinge_rate"], "rad/s")]
    for key, unit in (("quintic_time", "s"), ("bang_bang_time", "s"),
                      ("quintic_energy", "N^2 m^2 s")):
        if summary.get(key) is not None:
            rows.append((key, summary[key], unit))
    rows.append(("solve_time", summary["solve_time"], "s"))
    if sim is not None:
        rows += [("closed loop: limits held", "yes" if sim["limits_held"] else "no", ""),
                 ("closed loop: final body-angle error", sim["final_body_angle_error"], "rad"),
                 ("closed loop: peak commanded torque", sim["commanded_torque_peak"], "N m")]
    print_table(rows, title=title)
    for warning in summary["warnings"]:
        print(f"  warning: {warning}")
    if sim is not None and not sim["limits_held"]:
        print("CLOSED LOOP: the tracked plan broke a limit (see closed loop: limits held)")
    print_written(summary["outputs"])
    return status
