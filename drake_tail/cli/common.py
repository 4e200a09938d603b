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
import sys
from pathlib import Path

from matplotlib.figure import Figure

from drake_tail.io.files import json_default
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import TemplateParams, paper_preset

__all__ = ["FLAGS", "CliError", "add_execution_flags", "add_param_flags", "check_output_path",
           "error_message", "figure_suffixes", "finite", "json_safe", "limit_value",
           "params_from_args", "print_json", "print_table", "scheduler_errors"]

# The library's field names -> the flag that sets them. A field whose flag is its own name
# ("m1" -> "--m1") has its name in the message replaced by the flag; the others (other units,
# e.g. "dtheta" [rad] -> "--dtheta-deg") get the flag put in front of the message.
FLAGS = {
    # the design (add_param_flags)
    "appendage": "--appendage", "m0": "--m0", "I0": "--I0", "m1": "--m1", "I1": "--I1",
    "r": "--r", "l": "--l", "rho": "--rho",
    # the maneuver
    "controller": "--controller", "dtheta": "--dtheta-deg", "duration": "--duration",
    "q0": "--q0-deg", "body_rate": "--body-rate", "tail_sweep": "--tail-sweep-deg",
    "settle_time": "settle_time (scenario)", "objective": "--objective",
    # actuator limits and sizing
    "torque_limit": "--torque-limit", "speed_limit": "--speed-limit",
    "stall_torque": "--stall-torque", "free_speed": "--free-speed",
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
    # sweeps, execution and output files
    "verify": "--verify", "processes": "--processes", "scheduler": "--scheduler", "out": "--out",
    "plot": "--plot", "html": "--html", "scenario": "--scenario",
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
    """Blame an ``OSError`` of a parallel study on ``--scheduler`` when one was given."""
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


def params_from_args(args, base: "TemplateParams | None" = None) -> TemplateParams:
    """The design the flags ask for, starting from ``base`` (e.g. a YAML scenario's design) or
    the paper's preset for ``--appendage``. A wheel given ``--m1`` or ``--rho`` without ``--I1``
    gets the rim inertia of :meth:`TemplateParams.wheel`. Bad values raise :class:`CliError`."""
    appendage = args.appendage or (base.appendage if base is not None else "tail")
    if base is None or base.appendage != appendage:
        base = paper_preset(appendage)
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
            return TemplateParams.wheel(m1=design.m1, rho=design.rho, r=design.r, m0=design.m0,
                                        I0=design.I0)
        return base.replace(**changes)
    except DrakeTailError as err:
        raise CliError(error_message(err)) from None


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


def limit_value(text: str) -> float:
    """argparse type for a limit [> 0]; ``inf`` / ``none`` / ``unlimited`` means no limit."""
    if text.strip().lower() in ("none", "inf", "unlimited"):
        return math.inf
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give a number > 0 (or 'none')") from None


def add_execution_flags(parser, *, default_out: str, json_help: str) -> None:
    """``--scheduler --processes --out --json --no-progress`` of the parallel studies."""
    group = parser.add_argument_group("execution and output")
    group.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="Dask scheduler address (default: a local process pool)")
    group.add_argument("--processes", type=int, default=None,
                       help="local pool size (default: the available CPUs; 1: in process)")
    group.add_argument("--out", default=default_out, metavar="DIR",
                       help=f"output folder (default ./{default_out})")
    group.add_argument("--json", action="store_true", help=json_help)
    group.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def check_output_path(flag: str, path, suffixes) -> Path:
    """Check an output file flag before any work: not a directory, an existing writable folder,
    a known suffix (``suffixes`` without dots, or None for any). Raises :class:`CliError`."""
    path = Path(path)
    if path.is_dir():
        raise CliError(f"{flag} {path}: is a directory")
    folder = path.parent
    if not folder.is_dir():
        raise CliError(f"{flag} {path}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise CliError(f"{flag} {path}: folder {folder} is not writable")
    if suffixes is not None and path.suffix[1:].lower() not in suffixes:
        raise CliError(f"{flag} {path}: unknown file type {path.suffix!r}; accepted: "
                       + ", ".join(f".{s}" for s in sorted(suffixes)))
    return path


def figure_suffixes():
    """The file suffixes matplotlib can write."""
    return set(Figure().canvas.get_supported_filetypes())


def json_safe(value):
    """Replace non-finite floats (not valid JSON) by ``None``, recursively in dicts and lists."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def print_json(data) -> None:
    """Print ``data`` as indented JSON on stdout (numpy values converted, NaN/inf as null)."""
    json.dump(json_safe(data), sys.stdout, indent=2, sort_keys=False, default=json_default)
    sys.stdout.write("\n")


def print_table(rows, *, title: "str | None" = None) -> None:
    """Print ``[(name, value, unit), ...]`` as an aligned table."""
    if title:
        print(title)
    width = max(len(str(name)) for name, _, _ in rows)
    for name, value, unit in rows:
        if isinstance(value, float):
            value = f"{value:.6g}"
        print(f"  {str(name):<{width}}  {value} {unit}".rstrip())
