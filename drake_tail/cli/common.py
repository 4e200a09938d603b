"""Flags, the field -> flag table and the printing helpers shared by the subcommands.

The library names a bad input by its field (:class:`~drake_tail.model.errors.DrakeTailError`
``field``: ``"m1"``, ``"torque_limit"``, ...); :data:`FLAGS` is the one table that turns a field
into the flag that sets it, so ``ParameterError("m1 = -1: accepted range > 0 kg", field="m1")``
prints as ``drake-tail maneuver: error: --m1 = -1: accepted range > 0 kg`` (exit code 2).
"""

import argparse
import contextlib
import json
import math
import os
import re
import sys
import tempfile
from pathlib import Path

from drake_tail.cli.lazy import lazy
from drake_tail.model import bounds
from drake_tail.model.bounds import DURATION_RANGE, GEAR_RATIO_MAX, INERTIA_RATIO, MASS_RATIO
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.hinge_start import Q0_RULE

Figure = lazy("matplotlib.figure", "Figure")
check_processes = lazy("drake_tail.analysis.parallel", "check_processes")
check_scheduler_address = lazy("drake_tail.analysis.parallel", "check_scheduler_address")
load_robot = lazy("drake_tail.io.robot_file", "load_robot")
json_default = lazy("drake_tail.io.files", "json_default")
finite_json = lazy("drake_tail.io.files", "finite_json")
flight_time = lazy("drake_tail.model.flight_phase", "flight_time")
TemplateParams = lazy("drake_tail.model.params", "TemplateParams")
paper_preset = lazy("drake_tail.model.params", "paper_preset")
Robot = lazy("drake_tail.model.robot", "Robot")

__all__ = ["FLAGS", "ROBOT_FLAGS", "DURATION_RANGE", "GEAR_RATIO_MAX", "add_robot_flags",
           "robot_from_args", "INERTIA_RATIO", "check_duration", "processes_from_args",
           "MASS_RATIO", "CSV_HELP", "CliError", "add_execution_flags", "add_output_flags",
           "add_param_flags", "check_output_path", "check_plausible",
           "error_message", "figure_suffixes", "finite", "json_safe", "limit_value",
           "output_paths", "params_from_args", "print_hinge_warning", "print_json",
           "print_table", "print_written",
           "scheduler_errors", "accept_negative_values"]


#: argparse reads a value such as ``-0.5,0,0.5`` as an unknown flag (its own rule takes plain
#: numbers only); in a subcommand with no flag that looks like a number, a leading minus sign
#: followed by a digit or a dot starts a value.
_NEGATIVE_VALUE = re.compile(r"^-\.?\d")


def accept_negative_values(parser) -> None:
    """Let ``parser`` (a subcommand without number-like flags) take ``--flag -0.5,0,0.5`` as
    ``--flag=-0.5,0,0.5``, so that a negative list is checked by the flag's own range rather
    than refused by argparse as an unknown option."""
    parser._negative_number_matcher = _NEGATIVE_VALUE

# The library's field names -> the flag that sets them. A field whose flag is its own name
# ("m1" -> "--m1") has its name in the message replaced by the flag; the others (other units,
# e.g. "dtheta" [rad] -> "--dtheta-deg") get the flag put in front of the message.
FLAGS = {
    # the design (add_param_flags)
    "appendage": "--appendage", "m0": "--m0", "I0": "--I0", "m1": "--m1", "I1": "--I1",
    "r": "--r", "l": "--l", "rho": "--rho",
    # the maneuver
    "controller": "--controller", "dtheta": "--dtheta-deg", "duration": "--duration",
    "q0": "--q0-deg", "body_rate": "--body-rate", "hinge_sweep": "--hinge-sweep-deg",
    "settle_time": "settle_time (scenario)", "objective": "--objective",
    # actuator limits and sizing
    "torque_limit": "--torque-limit", "speed_limit": "--speed-limit",
    "hinge_stall_torque": "--hinge-stall-torque", "hinge_free_speed": "--hinge-free-speed",
    "q_min": "--q-min-deg", "q_max": "--q-max-deg", "hinge_range": "--q-min-deg/--q-max-deg",
    "mass_budget": "--mass-budget", "max_length": "--max-length", "q_range": "--q-range-deg",
    "dq": "--q-range-deg",
    # trajectory optimization
    "num_knots": "--knots", "refine_knots": "--refine-knots", "solver": "--solver",
    # holonomy
    "h0": "--h0", "q_from": "--q-from-deg", "q_to": "--q-to-deg",
    # the body in 3D (spatial)
    "Ix": "--Ix", "Iy": "--Iy", "Iz": "--Iz", "Iw": "--Iw", "mw": "--mw",
    "cone_angle": "--cone-deg", "cycles": "--cycles", "period": "--period",
    "pitch": "--pitch-deg", "target": "--rpy-deg",
    # flight and Monte Carlo
    "phase": "--phase", "control_rate": "--control-rate", "delay": "--delay", "seed": "--seed",
    "noise": "--noise", "rate_noise_scale": "--rate-noise-scale", "vx": "--vx",
    "touchdown_detection": "--touchdown",
    "touchdown_pitch": "--touchdown-pitch-deg", "model_error": "--model-error",
    "rate_error": "--rate-error", "liftoff_rate_error": "--rate-error",
    "samples": "--samples", "noise_levels": "--noise-levels", "tolerance": "--tolerance-deg",
    "distribution": "--distribution", "appendages": "--appendage",
    "rate_error_abs": "--rate-error-abs", "liftoff_rate_offset": "--rate-error-abs",
    "rate_tolerance": "--rate-tolerance", "engine": "--engine", "chunk_size": "--chunk-size",
    "kp": "--kp", "kv": "--kv", "bandwidth": "--bandwidth",
    "estimator": "--estimator", "estimator.type": "--estimator",
    "estimator.cutoff_hz": "--estimator-cutoff-hz",
    "estimator.process_std": "--estimator-process-std",
    # sweeps, execution and output files
    "verify": "--verify", "processes": "--processes", "scheduler": "--scheduler", "out": "--out",
    "plot": "--plot", "html": "--html", "scenario": "--scenario",
    # the user's robot and its actuator (issue 13)
    "robot": "--robot", "gear_ratio": "--gear-ratio", "rotor_inertia": "--rotor-inertia",
    "Jr": "--rotor-inertia", "hinge_enforce": "--enforce-hinge-range", "csv": "--csv",
    "time_of_flight": "--flight-time", "vz": "--vz", "maneuver_time": "--maneuver-time",
    # the robot's own model (import-robot, --plant full)
    "plant": "--plant", "legs": "--legs", "leg_gains": "--leg-kp/--leg-kd", "mount": "--mount",
    "base": "--base", "pose": "--pose", "forward": "--forward", "package_path": "--package-path",
    "flight_pose": "--flight-pose", "landing_pose": "--landing-pose",
    "theta0": "--pitch-error-deg", "gear_ratios": "--gear-ratios", "gear_plot": "--gear-plot",
    "csv_dt": "--csv-dt",
    # the landing (land, landing-study)
    "time_step": "--time-step", "contact.mu": "--mu", "plant.time_step": "--time-step",
    "rate_errors": "--rate-errors", "rate_jitter": "--rate-jitter",
}


class CliError(Exception):
    """A bad flag or input: printed as ``drake-tail CMD: error: ...`` with exit code 2."""


def error_message(err: DrakeTailError) -> str:
    """A library error in the command line's terms: its field replaced by (or prefixed with)
    the flag of :data:`FLAGS`; the message alone when no flag sets the field."""
    message, field = str(err), getattr(err, "field", None)
    flag = FLAGS.get(field)
    if flag is None:
        return message
    own_name = flag == "--" + field.replace("_", "-")
    if own_name and message.startswith(field) and message[len(field):][:1] in (" ", ":", "["):
        return flag + message[len(field):]
    if message.startswith(f"{field}: "):
        message = message[len(field) + 2:]
    return f"{flag}: {message}"


@contextlib.contextmanager
def scheduler_errors(scheduler):
    """Check the form of ``--scheduler`` on entry (before any work) and blame an ``OSError`` of
    a parallel study on it when one was given."""
    if scheduler is not None:
        try:
            check_scheduler_address(scheduler)
        except DrakeTailError as err:
            raise CliError(error_message(err)) from None
    try:
        yield
    except OSError as err:
        if scheduler is not None:
            raise CliError(f"--scheduler {scheduler}: {err}") from None
        raise


def add_param_flags(parser: argparse.ArgumentParser) -> None:
    """``--appendage --m0 --I0 --m1 --I1 --r --l --rho``; omitted values take the paper's design
    (tail: r = 0.4, l = 0.5, m1 = 0.5, I1 = 0; wheel: r = 0.4, rho = 0.25, m1 = 2,
    I1 = m1 rho^2)."""
    group = parser.add_argument_group("design (paper values when omitted)")
    group.add_argument("--appendage", choices=("tail", "wheel"), default=None,
                       help="appendage type (default tail)")
    group.add_argument("--m0", type=float, help="body mass [kg] (40)")
    group.add_argument("--I0", type=float, help="body pitch inertia about its CoM [kg m^2] (2)")
    group.add_argument("--m1", type=float, help="appendage mass [kg] (tail 0.5, wheel 2)")
    group.add_argument("--I1", type=float,
                       help="appendage inertia about its CoM [kg m^2] (tail 0, wheel m1 rho^2)")
    group.add_argument("--r", type=float, help="hinge offset behind the body CoM [m] (0.4)")
    group.add_argument("--l", type=float, help="tail CoM distance beyond the hinge [m] (0.5)")
    group.add_argument("--rho", type=float, help="wheel radius [m] (0.25)")


def check_plausible(params: TemplateParams, given=()) -> TemplateParams:
    """Refuse a design outside the plausibility bounds of :mod:`drake_tail.model.bounds`
    (e.g. a 1e-9 kg wheel, whose speed would need ~1e10 rad/s): raise :class:`CliError` naming
    the flag (one of ``given`` when a ratio is out of range) and the accepted range."""
    try:
        return bounds.check_design(params, given=given)
    except DrakeTailError as err:
        raise CliError(error_message(err)) from None


def params_from_args(args, base: "TemplateParams | None" = None) -> TemplateParams:
    """The design the flags ask for, starting from ``base`` (e.g. a YAML scenario's design) or
    the paper's preset for ``--appendage``. With a ``base`` of the other appendage type, the body
    (m0, I0, r) stays the base's and the appendage is the paper's. A wheel given ``--m1`` or
    ``--rho`` without ``--I1`` gets the rim inertia of :meth:`TemplateParams.wheel`. Bad or
    implausible values (:func:`check_plausible`) raise :class:`CliError`."""
    appendage = args.appendage or (base.appendage if base is not None else "tail")
    if base is None:
        base = paper_preset(appendage)
    elif base.appendage != appendage:
        base = paper_preset(appendage).replace(m0=base.m0, I0=base.I0, r=base.r)
    given = {key: getattr(args, key, None) for key in ("m0", "I0", "m1", "I1", "r", "l", "rho")}
    if appendage == "tail" and given["rho"] is not None:
        raise CliError("--rho: only for --appendage wheel (a tail uses --l and --I1)")
    if appendage == "wheel" and given["l"] not in (None, 0.0):
        raise CliError("--l: a wheel has its CoM on the hinge; accepted value 0 "
                       "(use --appendage tail)")
    changes = {key: value for key, value in given.items() if value is not None}
    try:
        if appendage == "wheel" and given["I1"] is None and ("m1" in changes or "rho" in changes):
            design = base.replace(**changes)
            design = TemplateParams.wheel(m1=design.m1, rho=design.rho, r=design.r,
                                          m0=design.m0, I0=design.I0)
        else:
            design = base.replace(**changes)
    except DrakeTailError as err:
        raise CliError(error_message(err)) from None
    return check_plausible(design, given=changes)


def finite(name: str, value, *, positive=False, nonnegative=False):
    """Check a numeric flag; raise CliError naming ``name`` and the accepted range."""
    if value is None:
        return None
    if not math.isfinite(value):
        raise CliError(f"{name} = {value}: must be a finite number")
    if positive and value <= 0:
        raise CliError(f"{name} = {value:g}: accepted range > 0")
    if nonnegative and value < 0:
        raise CliError(f"{name} = {value:g}: accepted range >= 0")
    return value


def check_duration(name: str, value):
    """Check a duration flag [s] against the ``duration`` bound of
    :data:`~drake_tail.model.bounds.BOUNDS`; raise CliError naming ``name`` and the accepted
    range (``None`` passes through)."""
    if value is None:
        return None
    try:
        return bounds.check("duration", value, name=name)
    except DrakeTailError as err:
        raise CliError(str(err)) from None


def add_liftoff_flags(group) -> None:
    """The lift-off state and maneuver window of a flight (``flight`` and ``montecarlo``):
    ``--q0-deg --flight-time --vz --body-rate --pitch-error-deg --maneuver-time``."""
    group.add_argument("--q0-deg", type=float, default=None, metavar="DEG",
                       help="lift-off hinge angle [deg] (default: the robot file's "
                            f"flight.q0_deg, else {Q0_RULE})"),
    group.add_argument("--flight-time", type=float, default=None, metavar="S",
                       help="flight time [s], 0.001 .. 100: sets the lift-off vz (default: the "
                            "phase's)")
    group.add_argument("--vz", type=float, default=None, metavar="M_S",
                       help="lift-off vertical CoM speed [m/s] (instead of --flight-time)")
    group.add_argument("--body-rate", type=float, default=None, metavar="RAD_S",
                       help="planned lift-off pitch rate [rad/s] (default: with --robot the "
                            "file's flight.body_rate, else 0; without --robot the phase's "
                            "omega)")
    group.add_argument("--pitch-error-deg", type=float, default=None, metavar="DEG",
                       help="lift-off pitch error [deg] to correct: the body leaves at this "
                            "pitch and must land at the touchdown pitch (default 0)")
    group.add_argument("--maneuver-time", type=float, default=None, metavar="S",
                       help="the correction's duration [s], at most the flight time; the body "
                            "then holds its attitude until touchdown (default: the whole flight)")


def liftoff_fields(args, fields: dict) -> dict:
    """Add the ``FlightScenario`` fields of :func:`add_liftoff_flags` to ``fields`` (a given
    ``touchdown_pitch`` is kept); a bad value is a CliError naming its flag."""
    if args.q0_deg is not None:
        fields["q0"] = math.radians(finite("--q0-deg", args.q0_deg))
    for flag, key, field in (("--flight-time", "flight_time", "time_of_flight"),
                             ("--maneuver-time", "maneuver_time", "maneuver_time")):
        if getattr(args, key) is not None:
            fields[field] = check_duration(flag, getattr(args, key))
    for flag, key in (("--vz", "vz"), ("--body-rate", "body_rate")):
        if getattr(args, key) is not None:
            fields[key] = finite(flag, getattr(args, key))
    if args.vz is not None:
        try:
            bounds.check("vz", args.vz, name="--vz")
        except DrakeTailError as err:
            raise CliError(str(err)) from None
    if args.vz is not None and args.vz > 0 and flight_time(args.vz) > DURATION_RANGE[1]:
        raise CliError(f"--vz = {args.vz:g}: the flight would last 2 vz / g = "
                       f"{flight_time(args.vz):g} s; accepted flight times "
                       f"{DURATION_RANGE[0]:g} .. {DURATION_RANGE[1]:g} s")
    if args.pitch_error_deg is not None:
        fields["theta0"] = math.radians(finite("--pitch-error-deg", args.pitch_error_deg))
        fields.setdefault("touchdown_pitch", 0.0)
    return fields


def limit_value(text: str) -> float:
    """argparse type for a limit [> 0]; ``inf`` / ``none`` / ``unlimited`` means no limit."""
    if text.strip().lower() in ("none", "inf", "unlimited"):
        return math.inf
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give a number > 0 (or 'none')") from None


def processes_from_args(args) -> "int | None":
    """``--processes`` checked: ``None`` (the default pool) or 1 .. 4 x the CPUs available.

    Raises:
        CliError: naming ``--processes`` and the accepted range (exit code 2).
    """
    if args.processes is None:
        return None
    try:
        check_processes(args.processes)
    except ValueError as err:
        raise CliError("--processes" + str(err)[len("processes"):]) from None
    return args.processes


def add_execution_flags(parser, *, default_out: str, json_help: str) -> None:
    """``--scheduler --processes --out --json --no-progress`` of the parallel studies."""
    group = parser.add_argument_group("execution and output")
    group.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="Dask scheduler address (default: a local process pool)")
    group.add_argument("--processes", type=int, default=None,
                       help="local pool size, 1 .. 4 x the CPUs (default: the available CPUs; "
                            "1: in process)")
    group.add_argument("--out", default=default_out, metavar="DIR",
                       help=f"output folder (default ./{default_out})")
    group.add_argument("--json", action="store_true", help=json_help)
    group.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


CSV_HELP = ("write the time history (time, theta, q, rates, torque asked and applied, rotor "
            "speed, current) to a CSV file, SI units, on a uniform time grid (--csv-dt)")


def add_output_flags(parser, *, json_help: str, plot_help: str, html_help: str,
                     csv_help: str = CSV_HELP) -> None:
    """The ``output`` group of a simulating command: ``--json --plot --html --csv`` (the files
    checked by :func:`output_paths`)."""
    group = parser.add_argument_group("output")
    group.add_argument("--json", action="store_true", help=json_help)
    group.add_argument("--plot", default=None, metavar="FILE.png", help=plot_help)
    group.add_argument("--html", default=None, metavar="FILE.html", help=html_help)
    group.add_argument("--csv", default=None, metavar="FILE.csv", help=csv_help)
    group.add_argument("--csv-dt", type=float, default=None, metavar="S",
                       help="the CSV's time step [s]: every signal linearly interpolated "
                            "between the logged samples onto t0, t0 + S, ... (default: the "
                            "logs' median sample spacing; 0: the logged samples as they are)")


def check_output_path(flag: str, path, suffixes) -> Path:
    """Check an output file flag before any work: not a directory, an existing writable folder,
    a known suffix (``suffixes`` without dots, or None for any). Raises :class:`CliError`."""
    path = Path(path)
    if path.is_dir():
        raise CliError(f"{flag} {path}: is a directory")
    folder = path.parent
    if folder.exists() and not folder.is_dir():
        raise CliError(f"{flag} {path}: {folder} is a file, not a folder")
    if not folder.is_dir():
        raise CliError(f"{flag} {path}: folder {folder} does not exist")
    try:  # a probe, not os.access: also right for root and on read-only file systems
        fd, probe = tempfile.mkstemp(prefix=".drake-tail-probe-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise CliError(f"{flag} {path}: cannot write in {folder}: {err.strerror or err}") from None
    if suffixes is not None and path.suffix[1:].lower() not in suffixes:
        raise CliError(f"{flag} {path}: unknown file type {path.suffix!r}; accepted: "
                       + ", ".join(f".{s}" for s in sorted(suffixes)))
    return path


def figure_suffixes():
    """The file suffixes matplotlib can write."""
    return set(Figure().canvas.get_supported_filetypes())


def output_paths(args) -> tuple:
    """``(plot, html, csv)``: the ``--plot``, ``--html`` and ``--csv`` files checked by
    :func:`check_output_path` before any work (None where a flag is not given)."""
    plot = None if args.plot is None else check_output_path("--plot", args.plot,
                                                            figure_suffixes())
    html = None if args.html is None else check_output_path("--html", args.html,
                                                            {"html", "htm"})
    csv = None if args.csv is None else check_output_path("--csv", args.csv, {"csv"})
    finite("--csv-dt", getattr(args, "csv_dt", None), nonnegative=True)
    return plot, html, csv


def json_safe(value):
    """Replace non-finite floats (not valid JSON) by ``None``, recursively in dicts and lists
    (numpy arrays too): :func:`drake_tail.io.files.finite_json`."""
    return finite_json(value)


def print_json(data) -> None:
    """Print ``data`` as indented JSON on stdout (numpy values converted, NaN/inf as null)."""
    json.dump(json_safe(data), sys.stdout, indent=2, sort_keys=False, allow_nan=False,
              default=json_default)
    sys.stdout.write("\n")


def print_table(rows, *, title: "str | None" = None) -> None:
    """Print ``[(name, value, unit), ...]`` as an aligned table."""
    if title:
        print(title)
    width = max(len(str(name)) for name, _, _ in rows)
    for name, value, unit in rows:
        if value is None or (isinstance(value, float) and not math.isfinite(value)):
            value, unit = "-", ""  # not computed (never a nan on the screen)
        elif isinstance(value, float):
            value = f"{value:.6g}"
        print(f"  {str(name):<{width}}  {value} {unit}".rstrip())


def print_hinge_warning(*, exceeded: bool, q_min: float, q_max: float, stop_hit: bool) -> None:
    """Say that the hinge left its range (it went ``q_min`` .. ``q_max`` [rad], printed in deg)
    or, within it, ran into an enforced stop."""
    if exceeded:
        print(f"HINGE RANGE EXCEEDED: q went {math.degrees(q_min):.4g} .. "
              f"{math.degrees(q_max):.4g} deg")
    elif stop_hit:
        print("HINGE STOP HIT: the motion asked for goes past an enforced stop")


def print_written(outputs: dict) -> None:
    """Print ``wrote PATH`` for every file of a result's ``outputs`` that was written."""
    for path in outputs.values():
        if path is not None:
            print(f"wrote {path}")


# ---------------------------------------------------------------- the user's robot
#: Robot-file keys -> the flags that override them (:func:`robot_from_args`).
ROBOT_FLAGS = {
    "appendage.type": "--appendage", "body.m0": "--m0", "body.I0": "--I0",
    "appendage.m1": "--m1", "appendage.I1": "--I1", "appendage.r": "--r",
    "appendage.l": "--l", "appendage.rho": "--rho",
    "motor.stall_torque": "--motor-stall-torque", "motor.free_speed": "--motor-free-speed",
    "motor.gear_ratio": "--gear-ratio", "motor.rotor_inertia": "--rotor-inertia",
    "hinge.q_min_deg": "--q-min-deg", "hinge.q_max_deg": "--q-max-deg",
    "hinge.enforce": "--enforce-hinge-range",
}


def add_robot_flags(parser, *, hinge_range_flags: bool = True, enforce_flag: bool = True) -> None:
    """``--robot FILE.yaml`` and the actuator flags that override it: ``--gear-ratio
    --rotor-inertia --motor-stall-torque --motor-free-speed`` (at the motor shaft),
    (``enforce_flag``) ``--enforce-hinge-range`` and (``hinge_range_flags``) ``--q-min-deg
    --q-max-deg``: a command lists only the flags it accepts."""
    group = parser.add_argument_group(
        "robot file and actuator (each flag, like the design flags, overrides the file)")
    group.add_argument("--robot", default=None, metavar="FILE.yaml",
                       help="a robot file: body, appendage, hinge stops, motor (see "
                            "drake_tail/data/robots/*.yaml)")
    group.add_argument("--gear-ratio", type=float, default=None, metavar="N",
                       help="gearbox ratio N: hinge torque = N x shaft torque, hinge rate = "
                            "rotor speed / N (> 0)")
    group.add_argument("--rotor-inertia", type=float, default=None, metavar="KG_M2",
                       help="motor rotor inertia at the shaft [kg m^2] (>= 0); the hinge feels "
                            "N^2 x it")
    group.add_argument("--motor-stall-torque", type=float, default=None, metavar="NM",
                       help="motor stall torque at the shaft [N m] (> 0)")
    group.add_argument("--motor-free-speed", type=float, default=None, metavar="RAD_S",
                       help="motor no-load speed at the shaft [rad/s] (> 0)")
    if hinge_range_flags:
        group.add_argument("--q-min-deg", type=float, default=None, metavar="DEG",
                           help="hinge range lower stop [deg]")
        group.add_argument("--q-max-deg", type=float, default=None, metavar="DEG",
                           help="hinge range upper stop [deg]")
    if not enforce_flag:
        return
    group.add_argument("--enforce-hinge-range", action="store_true", default=None,
                       help="make the hinge range a joint limit of the plant (a discrete-time "
                            "plant, 0.1 ms step); it is always checked and reported")


def _robot_changes(args) -> dict:
    """The robot-file keys the given flags set (``None`` where a flag is not given)."""
    values = {"appendage.type": getattr(args, "appendage", None)}
    for key, flag in ROBOT_FLAGS.items():
        if key == "appendage.type":
            continue
        values[key] = getattr(args, flag[2:].replace("-", "_"), None)
    for key, value in values.items():
        if isinstance(value, float) and not math.isfinite(value):
            raise CliError(f"{ROBOT_FLAGS[key]} = {value}: must be a finite number")
    return values


def robot_from_args(args, *, hinge_flags_make_a_robot: bool = True) -> "Robot | None":
    """The robot the flags describe: ``--robot`` (or the design flags' design) with every given
    design, actuator and hinge flag overriding the file's entry; ``None`` when neither a robot
    file nor an actuator or hinge flag is given (the paper's ideal actuator). With
    ``hinge_flags_make_a_robot=False`` the hinge-range flags alone (``--q-min-deg``,
    ``--q-max-deg``) do not make a robot (the command reads them itself).

    Raises:
        CliError: an unreadable or bad robot file (the message names the dotted key), or a bad
            flag (naming it); exit code 2.
    """
    changes = _robot_changes(args)
    actuator_keys = [k for k in changes if k.startswith(("motor.", "hinge."))
                     and (hinge_flags_make_a_robot or k in ("hinge.enforce",)
                          or k.startswith("motor."))]
    if args.robot is None and all(changes[k] is None for k in actuator_keys):
        return None
    if args.robot is not None:
        try:
            robot = load_robot(args.robot)
        except DrakeTailError as err:
            raise CliError(f"--robot {args.robot}: {err}") from None
    else:
        robot = Robot.from_params(params_from_args(args))
        changes = {k: v for k, v in changes.items() if not k.startswith(("body.", "appendage."))}
    try:
        robot = robot.override(changes)
    except DrakeTailError as err:
        flag = ROBOT_FLAGS.get(err.field or "")
        message = str(err)
        if flag is not None and (changes.get(err.field) is not None or args.robot is None):
            if message.startswith(err.field):
                raise CliError(flag + message[len(err.field):]) from None
            raise CliError(f"{flag}: {message}") from None
        where = f"--robot {args.robot}: " if args.robot is not None else ""
        raise CliError(f"{where}{message}") from None
    return robot
