"""The command line's shared parts (drake_tail.cli.common): the field -> flag table, the error
messages built from it, and the design flags."""

import argparse

import pytest

from drake_tail.cli import build_parser, main
from drake_tail.cli.common import FLAGS, CliError, error_message, params_from_args
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import TemplateParams, paper_wheel


def _option_strings(parser=None) -> set:
    """Every option string of the command line, sub-subcommands included."""
    parser = parser or build_parser()
    options = set()
    for action in parser._actions:
        options.update(action.option_strings)
        if isinstance(action, argparse._SubParsersAction):
            for command in action.choices.values():
                options |= _option_strings(command)
    return options


def test_every_flag_of_the_table_exists():
    """A stale entry (a renamed or removed flag) would print a flag the user cannot give."""
    options = _option_strings()
    for field, flags in FLAGS.items():
        if flags.endswith("(scenario)"):   # a scenario-file key without a flag
            continue
        for flag in flags.split("/"):
            assert flag in options, (field, flag)


@pytest.mark.parametrize("message, field, expected", [
    ("m1 = -1: accepted range > 0 kg", "m1", "--m1 = -1: accepted range > 0 kg"),
    ("torque_limit = -3: accepted range > 0 N m", "torque_limit",
     "--torque-limit = -3: accepted range > 0 N m"),
    ("I1 + mu l^2 = 0: no inertia", "I1", "--I1 + mu l^2 = 0: no inertia"),
    ("delay: a delay needs a control rate", "delay", "--delay: a delay needs a control rate"),
    # another unit than the flag's: the flag goes in front, the message keeps the field
    ("dtheta = 0.5 rad: too far", "dtheta", "--dtheta-deg: dtheta = 0.5 rad: too far"),
    ("q0: outside the range", "q0", "--q0-deg: outside the range"),
    ("eq. (14) has no tail mass", "dq", "--q-range-deg: eq. (14) has no tail mass"),
    # no flag sets the field, or no field: the message alone
    ("log_period = -1: accepted range >= 0 s", "log_period",
     "log_period = -1: accepted range >= 0 s"),
    ("something is off", None, "something is off"),
])
def test_error_message(message, field, expected):
    assert error_message(DrakeTailError(message, field=field)) == expected


def _design_args(**flags):
    values = dict(appendage=None, m0=None, I0=None, m1=None, I1=None, r=None, l=None, rho=None)
    values.update(flags)
    return argparse.Namespace(**values)


def test_params_from_args_wheel_inertia():
    """--m1 or --rho without --I1 gives the rim inertia m1 rho^2 (TemplateParams.wheel); an
    explicit --I1 is kept; no flags give the preset."""
    assert params_from_args(_design_args(appendage="wheel")) == paper_wheel()
    p = params_from_args(_design_args(appendage="wheel", m1=3.0))
    assert p == TemplateParams.wheel(m1=3.0, rho=0.25) and p.I1 == pytest.approx(3.0 * 0.25 ** 2)
    p = params_from_args(_design_args(appendage="wheel", rho=0.3, I1=0.05))
    assert p.I1 == 0.05 and p.rho == 0.3 and p.l == 0.0


@pytest.mark.parametrize("flags, message", [
    (dict(m1=-1.0), "--m1 = -1: accepted range > 0 kg"),
    (dict(rho=0.2), "--rho: only for --appendage wheel"),
    (dict(appendage="wheel", l=0.3), "--l: a wheel has its CoM on the hinge"),
    (dict(appendage="wheel", rho=0.0, m1=1.0), "--I1 + mu l^2 = 0"),
])
def test_params_from_args_errors_name_the_flag(flags, message):
    with pytest.raises(CliError, match=message.replace("+", r"\+").replace("^", r"\^")):
        params_from_args(_design_args(**flags))


def test_library_error_prints_the_flag_and_exits_2(capsys):
    """An error raised inside the command's library call (eq. 14 has no mass for so short a
    tail: ``DesignError(field="l")``), not by a flag check, is printed in flag terms."""
    code = main(["design", "--l", "0.01"])
    captured = capsys.readouterr()
    assert code == 2 and captured.out == ""
    assert captured.err.startswith("drake-tail design: error: --l: eq. (14) has no positive "
                                   "finite tail mass"), captured.err
