"""``drake-tail flight``: one flight phase with gravity and touchdown
(:func:`drake_tail.apps.flight.run_flight`)."""

import argparse
import dataclasses
import math

from drake_tail.cli.common import (
    CliError,
    add_liftoff_flags,
    add_output_flags,
    add_param_flags,
    add_robot_flags,
    error_message,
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
from drake_tail.cli.inputs import (
    Inputs,
    add_gain_flags,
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
from drake_tail.model.cheetah import PHASE_NAMES
from drake_tail.model.constants import ESTIMATOR_TYPES
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.hinge_start import Q0_RULE

run_flight = lazy("drake_tail.apps.flight", "run_flight")
run_full_flight = lazy("drake_tail.apps.full_flight", "run_full_flight")
FlightScenario = lazy("drake_tail.drake.flight_scenario", "FlightScenario")
robot_schema = lazy("drake_tail.model.robot")

__all__ = ["add_control_flags", "add_plant_flags", "control_fields", "estimator_from_args",
           "liftoff_error", "plant_fields", "register", "run"]

DESCRIPTION = """\
Fly one flight phase of the cheetah's gallop (paper Table I) on the URDF plant with gravity: the
CoM leaves the ground with vz = g dt / 2 so that it comes back to its lift-off height after the
phase's dt, the body leaves at the phase's pitch rate, and the body-angle controller (eq. 19)
brings the pitch back to its lift-off value, at rest, at touchdown. With no flags: the extended
flight phase, the paper's tail, a perfect model, continuous-time control, no noise.

Measurement noise (--noise, rad) is Gaussian on the measured theta and q; the measured rates get
--noise times --rate-noise-scale (default: the robot file's sensor.rate_noise_scale, else the
loop's natural frequency sqrt(kp), 1/s). It is drawn
at the control rate (1 kHz under continuous control) from --seed. --model-error E makes the
controller's model of m1, l (tail) or rho (wheel), I0 and r all (1 + E) times the plant's.

Your robot: --robot FILE.yaml (design, motor, hinge range; the flags override it), the lift-off
state --flight-time or --vz, --body-rate and --pitch-error-deg, and --maneuver-time for a
correction shorter than the flight (the attitude is then held until touchdown). A flight succeeds
when the pitch error and the body rate at touchdown are within --tolerance-deg and
--rate-tolerance, the torque asked for never left the motor's envelope (nothing clipped) and the
hinge stayed in its range; the output names each failure cause. With --robot nothing comes from
the cheetah (the flight time is --flight-time, --vz or the file's flight.flight_time; without
one the command refuses to guess, exit 2): the lift-off body
rate is the file's flight.body_rate or 0, and q0 the file's flight.q0_deg or the one rule (a
tail +90 deg if the hinge must turn the body nose-up, i.e. touchdown pitch - lift-off pitch -
body rate x flight time >= 0, else -90 deg; a wheel 0; the middle of the hinge range when that
is outside it). The gains: --kp/--kv or --bandwidth, else the file's controller:.

Exit codes: 0 the flight succeeded, 1 it finished but failed (a cause in failure_causes: touchdown
pitch or rate out of tolerance, the motor's envelope clipped a request, the hinge left its range
or ran into an enforced stop), 2 bad input, 130/143 interrupted."""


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
                       help="rate-noise std / angle-noise std [1/s] (default: the robot file's "
                            "sensor.rate_noise_scale, else sqrt(kp))")
    add_gain_flags(group)
    group.add_argument("--estimator", choices=ESTIMATOR_TYPES, default=None,
                       help="the filter between the sensors and the controller: a first-order "
                            "low-pass or a steady-state Kalman filter (sampled control) "
                            "(default: the robot file's estimator section, else none)")
    group.add_argument("--estimator-cutoff-hz", type=float, default=None, metavar="HZ",
                       help="the low-pass filter's cut-off [Hz] (the robot file's, else 50)")
    group.add_argument("--estimator-process-std", type=float, default=None, metavar="RAD_S2",
                       help="the Kalman filter's acceleration-noise std [rad/s^2] (the robot "
                            "file's, else 200)")


def control_fields(args, *, default_rate=None) -> dict:
    """FlightScenario fields from :func:`add_control_flags`; bad values raise CliError."""
    rate = default_rate if args.control_rate is None else _rate(args.control_rate)
    finite("--control-rate", rate, positive=True)
    finite("--delay", args.delay, nonnegative=True)
    finite("--torque-limit", args.torque_limit, positive=True)
    finite("--rate-noise-scale", args.rate_noise_scale, nonnegative=True)
    fields = dict(phase=args.phase, control_rate=rate, delay=args.delay,
                  torque_limit=args.torque_limit, rate_noise_scale=args.rate_noise_scale)
    spec = estimator_from_args(args, None)
    if spec is not None:
        fields["estimator"] = spec
    for flag, key in (("--q-min-deg", "q_min_deg"), ("--q-max-deg", "q_max_deg")):
        value = getattr(args, key)
        if value is not None:
            if math.isnan(value):
                raise CliError(f"{flag} = nan: must be a number")
            fields[key[:-4]] = math.radians(value)
    return fields


def estimator_from_args(args, base):
    """The :class:`~drake_tail.model.robot_design.EstimatorSpec` of the flags
    (:func:`add_control_flags`), each overriding ``base`` (the robot file's section, or
    ``None``); ``None`` when neither gives one."""
    given = {"type": args.estimator, "cutoff_hz": args.estimator_cutoff_hz,
             "process_std": args.estimator_process_std}
    given = {key: value for key, value in given.items() if value is not None}
    if not given:
        return base
    spec = robot_schema.EstimatorSpec(
        **{**dataclasses.asdict(base or robot_schema.EstimatorSpec()), **given})
    if base is None and "type" not in given:
        raise CliError("--estimator-cutoff-hz/--estimator-process-std: give --estimator "
                       "lowpass or kalman (or a robot file with an estimator section)")
    try:
        return spec.validate()
    except robot_schema.RobotError as err:
        flag = {"estimator.cutoff_hz": "--estimator-cutoff-hz",
                "estimator.process_std": "--estimator-process-std"}.get(err.field, "--estimator")
        raise CliError(f"{flag}: {err}") from None


def add_plant_flags(parser) -> None:
    """``--plant template|full`` and the full robot's leg flags."""
    group = parser.add_argument_group(
        "the plant (full: the robot file's own model with the appendage attached)")
    group.add_argument("--plant", choices=("template", "full"), default="template",
                       help="fly the two-body template (default) or the full multibody robot of "
                            "the robot file's model: section beside the template's prediction")
    group.add_argument("--legs", choices=("pd", "weld"), default="pd",
                       help="full plant: the legs held at the flight pose by Drake's implicit "
                            "PD (a discrete plant, 0.1 ms) or welded there (pd)")
    group.add_argument("--leg-kp", type=float, default=None, metavar="NM_RAD",
                       help="full plant: leg PD stiffness [N m/rad] (300)")
    group.add_argument("--leg-kd", type=float, default=None, metavar="NMS_RAD",
                       help="full plant: leg PD damping [N m s/rad] (3)")


def plant_fields(args, robot) -> "dict | None":
    """The full plant's arguments (``None`` for the template).

    Raises:
        CliError: ``--plant full`` without a robot file naming a model, or a bad gain.
    """
    if args.plant == "template":
        for flag in ("leg_kp", "leg_kd"):
            if getattr(args, flag) is not None:
                raise CliError(f"--{flag.replace('_', '-')}: only with --plant full")
        return None
    if robot is None or robot.model is None:
        raise CliError("--plant full: needs --robot FILE.yaml with a model: section (write one "
                       "with drake-tail import-robot MODEL ... --out FILE.yaml)")
    if args.touchdown != "exact":
        raise CliError("--touchdown witness: the full plant lands at the parabola's time "
                       "(--touchdown exact)")
    out = {"legs": args.legs}
    for flag, key in (("leg_kp", "kp"), ("leg_kd", "kd")):
        value = getattr(args, flag)
        if value is not None:
            try:
                out[key] = bounds.check(flag, value, name=f"--{flag.replace('_', '-')}")
            except DrakeTailError as err:
                raise CliError(str(err)) from None
    return out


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
    add_plant_flags(parser)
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
        fields["estimator"] = estimator_from_args(args, robot.estimator)
    sources = liftoff_from_robot(args, robot, fields)
    require_flight_time(args, sources)
    rate_noise_source = rate_noise_scale_from_args(args, robot, fields)
    tolerance = math.radians(finite("--tolerance-deg", args.tolerance_deg, positive=True))
    rate_tolerance = finite("--rate-tolerance", args.rate_tolerance, positive=True)
    inputs = Inputs(args)
    try:
        resolved = FlightScenario(params=params, **fields).resolved()
    except DrakeTailError as err:
        raise CliError(liftoff_error(err, sources, args.robot)) from None
    fields["gains"] = gains_from_args(args, robot, resolved.maneuver_time, inputs)
    plot, html, csv = output_paths(args)
    extra = {} if rate_tolerance is None else {"rate_tolerance": rate_tolerance}
    full = plant_fields(args, robot)
    if full is not None:
        flown = {k: v for k, v in fields.items()
                 if k not in ("motor", "q_min", "q_max", "hinge_enforce")}  # the robot's own
        summary = run_full_flight(robot=robot, model_error=args.model_error, noise=args.noise,
                                  liftoff_rate_error=args.rate_error, seed=args.seed,
                                  touchdown_detection=args.touchdown, plot=plot, html=html,
                                  csv=csv, csv_dt=args.csv_dt, tolerance=tolerance, **extra,
                                  **full, **flown)
        for name, entry in summary.get("inputs", {}).items():
            inputs.add(name, entry["value"], entry["unit"], entry["source"])
    else:
        summary = run_flight(params=params, model_error=args.model_error, noise=args.noise,
                             liftoff_rate_error=args.rate_error, seed=args.seed,
                             touchdown_detection=args.touchdown, plot=plot, html=html,
                             csv=csv, csv_dt=args.csv_dt, tolerance=tolerance, **extra,
                             **fields)
    inputs.design(params, args, robot=robot)
    inputs.motor(resolved.motor, args, robot=robot)
    inputs.hinge(resolved.hinge, args, robot=robot, default=True)
    record_rate_noise_scale(inputs, fields["rate_noise_scale"], fields["gains"],
                            rate_noise_source)
    inputs.add("estimator", "none" if resolved.estimator is None else resolved.estimator.type, "",
               "flag" if args.estimator is not None else
               "robot file" if robot is not None and robot.estimator is not None else "default")
    warnings = record_liftoff(inputs, resolved, sources)
    inputs.add("phase", args.phase, "", "flag" if args.phase != "extended" else "default")
    for name, value, unit, default in (
            ("control_rate", resolved.control_rate, "Hz", None),
            ("delay", args.delay, "s", 0.0), ("torque_limit", args.torque_limit, "N m", None),
            ("noise", args.noise, "rad", 0.0), ("model_error", args.model_error, "1", 0.0),
            ("rate_error", args.rate_error, "1", 0.0), ("seed", args.seed, "", 0),
            ("touchdown_pitch_deg", math.degrees(resolved.touchdown_pitch), "deg", None),
            ("vx", resolved.vx, "m/s", None),
            ("tolerance_deg", args.tolerance_deg, "deg", 1.0),
            ("rate_tolerance", summary.get("rate_tolerance", rate_tolerance), "rad/s", None)):
        given = {"control_rate": args.control_rate, "torque_limit": args.torque_limit,
                 "touchdown_pitch_deg": args.touchdown_pitch_deg, "vx": args.vx,
                 "rate_tolerance": args.rate_tolerance}
        flag = given[name] is not None if name in given else value != default
        inputs.add(name, value, unit, "flag" if flag else "default")
    passed = (summary["success"] and summary["hinge_in_range"]
              and not summary["hinge_stop_hit"])
    status = 0 if passed else 1
    if args.json:
        print_json(finish("flight", summary, inputs, params=params, warnings=warnings))
        return status
    finish("flight", None, inputs, params=params, warnings=warnings)
    units = summary["units"]
    rows = [(key, value, "" if units.get(key) == "1" else units.get(key, ""))
            for key, value in summary.items()
            if not isinstance(value, (dict, list)) and key != "units" and value is not None]
    print_robot(args)
    phase = (f"{args.phase} phase" if robot is None else
             f"flight time {resolved.flight_time:.4g} s")
    plant = " on the full robot" if summary.get("plant") == "full" else ""
    print_table(rows, title=f"drake-tail flight ({phase}, {params.appendage}{plant})")
    if "template_error" in summary:
        print_table([(key, f"{summary['template'][key]:.6g} -> {summary[key]:.6g} "
                      f"(error {value:+.3g})", summary["units"].get(key, ""))
                     for key, value in summary["template_error"].items()],
                    title="the template's prediction -> the full robot")
        for warning in summary["warnings"]:
            print(f"warning: {warning}")
    if not summary["success"]:
        print(f"FLIGHT FAILED: {', '.join(summary['failure_causes'])}")
    print_hinge_warning(exceeded=not summary["hinge_in_range"], q_min=summary["hinge_min"],
                        q_max=summary["hinge_max"], stop_hit=summary["hinge_stop_hit"])
    print_written(summary["outputs"])
    return status


def liftoff_error(err: DrakeTailError, sources: dict, robot_file) -> str:
    """A bad resolved lift-off in the terms of its origin: the flag when given, the robot
    file's ``flight.`` key when it came from there, else the default's rule."""
    names = {"q0": "q0_deg", "time_of_flight": "flight_time", "maneuver_time": "maneuver_time",
             "body_rate": "body_rate", "vz": "vz", "theta0": "pitch_error_deg"}
    key = names.get(err.field or "")
    source = sources.get(key) if key is not None else None
    if source == "robot file":
        return f"--robot {robot_file}: flight.{key}: {err}"
    if source is None and err.field == "q0":
        return f"q0 (not given: {Q0_RULE}) = {err}; give --q0-deg inside the hinge range"
    return error_message(err)
