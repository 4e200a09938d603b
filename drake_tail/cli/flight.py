"""``drake-tail flight``: one flight phase with gravity and touchdown
(:func:`drake_tail.apps.flight.run_flight`)."""

import argparse
import math

from drake_tail.cli.common import (
    CliError,
    add_liftoff_flags,
    add_output_flags,
    add_param_flags,
    add_robot_flags,
    finite,
    liftoff_fields,
    output_paths,
    params_from_args,
    print_hinge_warning,
    print_json,
    print_table,
    print_written,
    robot_from_args,
)
from drake_tail.cli.lazy import lazy
from drake_tail.model.cheetah import PHASE_NAMES

run_flight = lazy("drake_tail.apps.flight", "run_flight")

__all__ = ["add_control_flags", "control_fields", "register", "run"]

DESCRIPTION = """\
Fly one flight phase of the cheetah's gallop (paper Table I) on the URDF plant with gravity: the
CoM leaves the ground with vz = g dt / 2 so that it comes back to its lift-off height after the
phase's dt, the body leaves at the phase's pitch rate, and the body-angle controller (eq. 19)
brings the pitch back to its lift-off value, at rest, at touchdown. With no flags: the extended
flight phase, the paper's tail, a perfect model, continuous-time control, no noise.

Measurement noise (--noise, rad) is Gaussian on the measured theta and q; the measured rates get
--noise times --rate-noise-scale (default: the loop's natural frequency sqrt(kp), 1/s). It is drawn
at the control rate (1 kHz under continuous control) from --seed. --model-error E makes the
controller's model of m1, l (tail) or rho (wheel), I0 and r all (1 + E) times the plant's.

Your robot: --robot FILE.yaml (design, motor, hinge range; the flags override it), the lift-off
state --flight-time or --vz, --body-rate and --pitch-error-deg, and --maneuver-time for a
correction shorter than the flight (the attitude is then held until touchdown). A flight succeeds
when the pitch error and the body rate at touchdown are within --tolerance-deg and
--rate-tolerance, the torque asked for never left the motor's envelope (nothing clipped) and the
hinge stayed in its range; the output names each failure cause. Exit codes: 0 done (a failed
flight is reported in success / failure_causes), 1 the hinge left its range or ran into an
enforced stop, 2 bad flags."""


def _rate(text):
    if text.strip().lower() in ("continuous", "none"):
        return None
    try:
        return float(text)
    except ValueError:
        raise CliError(f"--control-rate {text!r}: give a rate in Hz or 'continuous'") from None


def add_control_flags(parser, *, default_rate=None):
    """The control-loop flags shared by ``flight`` and ``montecarlo``."""
    group = parser.add_argument_group("flight and control loop")
    group.add_argument("--phase", choices=sorted(PHASE_NAMES), default="extended",
                       help="Table I flight phase (default extended: dt 0.08 s, omega -3.05 rad/s)")
    default = "continuous" if default_rate is None else f"{default_rate:g} Hz"
    group.add_argument("--control-rate", type=str, default=None, metavar="HZ",
                       help=f"controller rate [Hz] with a zero-order hold on the torque, or "
                            f"'continuous' (default {default})")
    group.add_argument("--delay", type=float, default=0.0,
                       help="measurement delay [s], a whole number of control periods (0)")
    group.add_argument("--torque-limit", type=float, default=None,
                       help="hinge effort limit [N m] (URDF; default unlimited)")
    group.add_argument("--q-min-deg", type=float, default=None,
                       help="hinge range lower bound [deg] (tail -100, wheel none)")
    group.add_argument("--q-max-deg", type=float, default=None,
                       help="hinge range upper bound [deg] (tail 100, wheel none)")
    group.add_argument("--rate-noise-scale", type=float, default=None,
                       help="rate-noise std / angle-noise std [1/s] (default sqrt(kp))")


def control_fields(args, *, default_rate=None) -> dict:
    """FlightScenario fields from :func:`add_control_flags`; bad values raise CliError."""
    rate = default_rate if args.control_rate is None else _rate(args.control_rate)
    finite("--control-rate", rate, positive=True)
    finite("--delay", args.delay, nonnegative=True)
    finite("--torque-limit", args.torque_limit, positive=True)
    finite("--rate-noise-scale", args.rate_noise_scale, nonnegative=True)
    fields = dict(phase=args.phase, control_rate=rate, delay=args.delay,
                  torque_limit=args.torque_limit, rate_noise_scale=args.rate_noise_scale)
    for flag, key in (("--q-min-deg", "q_min_deg"), ("--q-max-deg", "q_max_deg")):
        value = getattr(args, key)
        if value is not None:
            if math.isnan(value):
                raise CliError(f"{flag} = nan: must be a number")
            fields[key[:-4]] = math.radians(value)
    return fields


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "flight", help="one flight phase with gravity, touchdown and a sampled control loop",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_param_flags(parser)
    add_control_flags(parser)
    group = parser.add_argument_group("errors and noise")
    group.add_argument("--noise", type=float, default=0.0,
                       help="std of the angle measurement noise [rad] (0)")
    group.add_argument("--model-error", type=float, default=0.0,
                       help="relative error of the controller's m1, l or rho, I0, r (0)")
    group.add_argument("--rate-error", type=float, default=0.0,
                       help="relative error of the true lift-off pitch rate (0)")
    group.add_argument("--seed", type=int, default=0, help="noise seed (0)")
    group = parser.add_argument_group("lift-off and touchdown")
    add_liftoff_flags(group)
    group.add_argument("--touchdown-pitch-deg", type=float, default=None,
                       help="desired pitch at touchdown [deg] (default: the lift-off pitch, 0)")
    group.add_argument("--vx", type=float, default=None, help="lift-off forward speed [m/s] (5)")
    group.add_argument("--touchdown", choices=("exact", "witness"), default="exact",
                       help="touchdown from the parabola's closed form (default) or a Drake "
                            "witness function on the CoM height")
    group = parser.add_argument_group("success")
    group.add_argument("--tolerance-deg", type=float, default=1.0, metavar="DEG",
                       help="|touchdown pitch error| tolerance [deg] (1)")
    group.add_argument("--rate-tolerance", type=float, default=None, metavar="RAD_S",
                       help="|touchdown body rate| tolerance [rad/s] (1)")
    add_robot_flags(parser, hinge_range_flags=False)
    add_output_flags(parser, json_help="print the summary as JSON",
                     plot_help="write a figure of the flight",
                     html_help="write a self-contained Meshcat replay of the flight")
    parser.set_defaults(func=run)


def run(args) -> int:
    robot = robot_from_args(args)
    params = robot.params() if robot is not None else params_from_args(args)
    finite("--noise", args.noise, nonnegative=True)
    finite("--model-error", args.model_error)
    finite("--rate-error", args.rate_error)
    if args.model_error <= -1:
        raise CliError(f"--model-error = {args.model_error:g}: accepted range > -1")
    fields = control_fields(args)
    if args.touchdown_pitch_deg is not None:
        fields["touchdown_pitch"] = math.radians(finite("--touchdown-pitch-deg",
                                                        args.touchdown_pitch_deg))
    if args.vx is not None:
        fields["vx"] = finite("--vx", args.vx)
    liftoff_fields(args, fields)
    if robot is not None:
        hinge = robot.hinge_range()
        fields.setdefault("q_min", hinge.q_min)
        fields.setdefault("q_max", hinge.q_max)
        fields["hinge_enforce"] = hinge.enforce
        fields["motor"] = robot.motor_model()
    tolerance = math.radians(finite("--tolerance-deg", args.tolerance_deg, positive=True))
    rate_tolerance = finite("--rate-tolerance", args.rate_tolerance, positive=True)
    plot, html, csv = output_paths(args)
    extra = {} if rate_tolerance is None else {"rate_tolerance": rate_tolerance}
    summary = run_flight(params=params, model_error=args.model_error, noise=args.noise,
                         liftoff_rate_error=args.rate_error, seed=args.seed,
                         touchdown_detection=args.touchdown, plot=plot, html=html, csv=csv,
                         csv_dt=args.csv_dt,
                         tolerance=tolerance, **extra, **fields)
    status = 0 if summary["hinge_in_range"] and not summary["hinge_stop_hit"] else 1
    if args.json:
        print_json(summary)
        return status
    units = summary["units"]
    rows = [(key, value, "" if units.get(key) == "1" else units.get(key, ""))
            for key, value in summary.items()
            if not isinstance(value, (dict, list)) and key != "units"]
    print_table(rows, title=f"drake-tail flight ({args.phase} phase, {params.appendage})")
    if not summary["success"]:
        print(f"FLIGHT FAILED: {', '.join(summary['failure_causes'])}")
    print_hinge_warning(exceeded=not summary["hinge_in_range"], q_min=summary["hinge_min"],
                        q_max=summary["hinge_max"], stop_hit=summary["hinge_stop_hit"])
    print_written(summary["outputs"])
    return status

