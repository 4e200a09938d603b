"""The ``drake-tail`` command line: argparse subcommands. It holds no physics.

Each subcommand lives in its own module of this package and exposes ``register(subparsers)``,
which adds its parser and sets ``func`` (called with the parsed arguments, returning an exit code).
A subcommand parses its flags, calls one library function (in :mod:`drake_tail.apps` or
:mod:`drake_tail.analysis`) and prints. A library error about an input
(:class:`~drake_tail.model.errors.DrakeTailError`) is printed in the flags' terms
(:data:`drake_tail.cli.common.FLAGS`) with exit code 2.
"""

import argparse
import os
import sys
from importlib.metadata import version

from drake_tail.analysis.parallel import TaskError
from drake_tail.cli import (
    design,
    flight,
    holonomy,
    maneuver,
    montecarlo,
    optimize,
    reproduce,
    spatial,
    sweep,
)
from drake_tail.cli.common import CliError, error_message
from drake_tail.model.errors import DrakeTailError

__all__ = ["SUBCOMMANDS", "build_parser", "main"]

# Subcommand modules, in the order they appear in --help.
SUBCOMMANDS = (holonomy, maneuver, reproduce, design, sweep, optimize, flight, montecarlo, spatial)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-tail",
        description="Attitude dynamics and control of a body with a tail or a reaction wheel "
                    "(planar two-body template on Drake).")
    parser.add_argument("--version", action="version",
                        version=f"drake-tail {version('drake-tail')}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in SUBCOMMANDS:
        module.register(subparsers)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 0
    try:
        return int(args.func(args) or 0)
    except (CliError, TaskError) as err:
        message = str(err)
    except DrakeTailError as err:
        message = error_message(err)
    except BrokenPipeError:  # stdout closed early, e.g. `drake-tail ... --json | head`
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    print(f"drake-tail {args.command}: error: {message}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
