"""The ``drake-tail`` command line: argparse subcommands. It holds no physics.

Each subcommand lives in its own module of this package and exposes ``register(subparsers)``,
which adds its parser and sets ``func`` (called with the parsed arguments, returning an exit code).
"""

import argparse
import importlib
import sys

from .common import CliError

# Subcommand modules, in the order they appear in --help. A module that is not importable (its
# optional dependency missing) is skipped with a note rather than breaking the whole CLI.
SUBCOMMANDS = ("holonomy", "maneuver", "reproduce", "design", "sweep", "optimize", "flight",
               "montecarlo", "spatial")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-tail",
        description="Attitude dynamics and control of a body with a tail or a reaction wheel "
                    "(planar two-body template on Drake).")
    from .. import __version__
    parser.add_argument("--version", action="version", version=f"drake-tail {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        try:
            module = importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as err:
            if err.name and err.name.startswith(f"{__name__}.{name}"):
                continue  # subcommand not built yet
            raise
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
    except CliError as err:
        print(f"drake-tail {args.command}: error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # stdout closed early, e.g. `drake-tail ... --json | head`
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
