"""The CLI run in-process for the command-line tests."""

from drake_tail.cli import main

__all__ = ["run"]


def run(capsys, *argv):
    """``drake-tail ARGV`` in-process: ``(exit code, stdout, stderr)`` (argparse's own exit,
    e.g. ``--help`` or a bad choice, included)."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exit_:
        code = exit_.code
    out, err = capsys.readouterr()
    return code, out, err
