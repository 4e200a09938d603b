"""Flags and helpers shared by the subcommands (no physics here)."""

import argparse
import contextlib
import json
import math
import os
import sys
from pathlib import Path

from drake_tail.io.files import json_default
from drake_tail.model.params import ParameterError, TemplateParams, paper_preset


class CliError(Exception):
    """A bad flag or input: printed as ``drake-tail CMD: error: ...`` with exit code 2."""


def add_param_flags(parser: argparse.ArgumentParser) -> None:
    """``--appendage --m0 --I0 --m1 --I1 --r --l --rho``; omitted values take the paper's design
    (tail: r = 0.4, l = 0.5, m1 = 0.5, I1 = 0; wheel: r = 0.4, rho = 0.25, m1 = 2, I1 = m1 rho^2)."""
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
    """Build validated parameters from the flags, starting from ``base`` (e.g. a YAML scenario's
    design) or the paper's preset for ``--appendage``. Bad values raise :class:`CliError`."""
    appendage = args.appendage or (base.appendage if base is not None else "tail")
    if base is None or base.appendage != appendage:
        base = paper_preset(appendage)
    values = base.as_dict()
    for key in ("m0", "I0", "m1", "I1", "r", "l", "rho"):
        value = getattr(args, key, None)
        if value is not None:
            values[key] = value
    if appendage == "tail" and getattr(args, "rho", None) is not None:
        raise CliError("--rho: only for --appendage wheel (a tail uses --l and --I1)")
    if appendage == "wheel":
        if getattr(args, "l", None) not in (None, 0.0):
            raise CliError("--l: a wheel has its CoM on the hinge; accepted value 0 "
                           "(use --appendage tail)")
        values["l"] = 0.0
        if getattr(args, "I1", None) is None and (args.m1 is not None or args.rho is not None):
            values["I1"] = values["m1"] * values["rho"] ** 2
    try:
        return TemplateParams(**values)
    except ParameterError as err:
        raise CliError(f"--{err}") from None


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


def print_table(rows, *, title: "str | None" = None) -> None:
    """Print ``[(name, value, unit), ...]`` as an aligned table."""
    if title:
        print(title)
    width = max(len(str(name)) for name, _, _ in rows)
    for name, value, unit in rows:
        if isinstance(value, float):
            value = f"{value:.6g}"
        print(f"  {str(name):<{width}}  {value} {unit}".rstrip())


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
    from matplotlib.figure import Figure
    return set(Figure().canvas.get_supported_filetypes())


def limit_value(text: str) -> float:
    """argparse type for a limit [> 0]; ``inf`` / ``none`` / ``unlimited`` means no limit."""
    if text.strip().lower() in ("none", "inf", "unlimited"):
        return math.inf
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give a number > 0 (or 'none')") from None


@contextlib.contextmanager
def study_errors(scheduler, *expected):
    """Turn a study's expected errors (``expected`` exception types and a failed task) into
    :class:`CliError`; an OSError is blamed on ``--scheduler`` when one was given."""
    from drake_tail.analysis.studies import TaskError
    try:
        yield
    except (TaskError, *expected) as err:
        raise CliError(str(err)) from None
    except OSError as err:
        if scheduler is not None:
            raise CliError(f"--scheduler {scheduler}: {err}") from None
        raise
