"""The ``drake-tail`` command line: argparse subcommands. It holds no physics.

Each subcommand lives in its own module of this package and exposes ``register(subparsers)``,
which adds its parser and sets ``func`` (called with the parsed arguments, returning an exit code).
A subcommand parses its flags, calls one library function (in :mod:`drake_tail.apps` or
:mod:`drake_tail.analysis`) and prints. A library error about an input
(:class:`~drake_tail.model.errors.DrakeTailError`) is printed in the flags' terms
(:data:`drake_tail.cli.common.FLAGS`) with exit code 2.

Interruptions end in one line, never a traceback: Ctrl-C (SIGINT) exits with 130 and SIGTERM with
143, after the running study has cancelled its tasks and ended its worker processes (SIGTERM is
raised as :class:`Terminated`, a ``KeyboardInterrupt``, so the same clean-up runs). A closed or
full stdout is an error on stderr (exit 2).
"""

import argparse
import contextlib
import os
import signal
import sys

from drake_tail.cli import (
    codesign,
    design,
    flight,
    holonomy,
    import_robot,
    land,
    landing_study,
    maneuver,
    montecarlo,
    optimize,
    reproduce,
    spatial,
    sweep,
)
from drake_tail.cli.common import CliError, error_message
from drake_tail.cli.lazy import lazy
from drake_tail.model.errors import DrakeTailError

# Read only when an error arrives (the except clauses of main).
np = lazy("numpy")
parallel = lazy("drake_tail.analysis.parallel")

__all__ = ["SUBCOMMANDS", "StdoutError", "Terminated", "build_parser", "main"]

# Subcommand modules, in the order they appear in --help.
SUBCOMMANDS = (holonomy, maneuver, reproduce, design, sweep, optimize, flight, montecarlo,
               codesign, spatial, land, landing_study, import_robot)


class _Version(argparse.Action):
    """``--version``: the installed distribution's version, read (by importlib.metadata, slow to
    import) only when asked for."""

    def __call__(self, parser, namespace, values, option_string=None):
        from importlib.metadata import version
        parser.exit(message=f"drake-tail {version('drake-tail')}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-tail",
        description="Attitude dynamics and control of a body with a tail or a reaction wheel "
                    "(planar two-body template on Drake).")
    parser.add_argument("--version", action=_Version, nargs=0,
                        help="show the program's version number and exit")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in SUBCOMMANDS:
        module.register(subparsers)
    return parser


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that the clean-up of an interruption runs."""


@contextlib.contextmanager
def _signals_as_interrupts(received: list):
    """While the command runs (main thread only), SIGTERM raises :class:`Terminated` and SIGINT
    KeyboardInterrupt, and each is recorded in ``received``: raised inside a compiled call
    (pybind11 converting arguments) the interruption can surface as another exception, which
    ``main`` then still reports as the interruption."""
    def raise_terminated(signum, frame):
        received.append(signum)
        raise Terminated

    def raise_interrupt(signum, frame):
        received.append(signum)
        raise KeyboardInterrupt

    try:
        previous = {signal.SIGTERM: signal.signal(signal.SIGTERM, raise_terminated),
                    signal.SIGINT: signal.signal(signal.SIGINT, raise_interrupt)}
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def _as_interruption(received: list) -> KeyboardInterrupt:
    return Terminated() if received[-1] == signal.SIGTERM else KeyboardInterrupt()


class StdoutError(OSError):
    """Writing to stdout failed (a full disk, a closed descriptor); not a broken pipe."""


class _CheckedStdout:
    """stdout whose write errors are :class:`StdoutError` (so that they are told apart from the
    errors of the files a command writes)."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text):
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            raise
        except OSError as err:
            raise StdoutError(err.errno, err.strerror) from None

    def flush(self):
        try:
            self._stream.flush()
        except BrokenPipeError:
            raise
        except OSError as err:
            raise StdoutError(err.errno, err.strerror) from None

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _silence_stdout() -> None:
    """Point fd 1 at /dev/null so that the interpreter's final flush cannot fail again."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


def _interrupted(command: str, err: KeyboardInterrupt) -> int:
    """One line on stderr for Ctrl-C or SIGTERM; the exit code 130 or 143."""
    name = "SIGTERM" if isinstance(err, Terminated) else "SIGINT"
    print(f"drake-tail {command}: interrupted ({name}); nothing half-written is left",
          file=sys.stderr)
    return 143 if isinstance(err, Terminated) else 130


def main(argv=None) -> int:
    if sys.stdout is None:  # started with fd 1 closed (`drake-tail ... >&-`)
        print("drake-tail: error: stdout is closed", file=sys.stderr)
        return 2
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 0
    stdout = sys.stdout
    received = []
    try:
        sys.stdout = _CheckedStdout(stdout)
        with _signals_as_interrupts(received):
            code = int(args.func(args) or 0)
            sys.stdout.flush()
            return code
    except (CliError, parallel.TaskError) as err:
        message = str(err)
    except DrakeTailError as err:
        message = error_message(err)
    except BrokenPipeError:  # stdout closed early, e.g. `drake-tail ... --json | head`
        _silence_stdout()
        return 0
    except StdoutError as err:
        _silence_stdout()
        message = f"cannot write to stdout: {err.strerror or err}"
    except (RuntimeError, ArithmeticError, np.linalg.LinAlgError) as err:
        if received:
            return _interrupted(args.command, _as_interruption(received))
        # A numerical failure the checks up front did not foresee (Drake's integrator, an
        # overflow, a singular matrix): one line naming the inputs instead of a traceback.
        given = " ".join(argv if argv is not None else sys.argv[1:]) or args.command
        detail = str(err).strip().splitlines()[0] if str(err).strip() else ""
        message = (f"the computation failed for these inputs ({given}): "
                   f"{type(err).__name__}{': ' + detail if detail else ''}")
    except KeyboardInterrupt as err:
        return _interrupted(args.command, err)
    except Exception:
        if not received:
            raise
        return _interrupted(args.command, _as_interruption(received))
    finally:
        sys.stdout = stdout
    print(f"drake-tail {args.command}: error: {message}", file=sys.stderr)
    return 2
