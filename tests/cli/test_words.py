"""One meaning per word in every command's ``--json``: ``hinge_rate``/``hinge_torque`` at the
joint, ``rotor_speed``/``shaft_torque`` at the motor; no key named (or containing) ``tail_sweep``
(a wheel sweeps no tail) or ``motor_speed`` (it meant the hinge rate in some commands and the
rotor speed in others). CHANGELOG.md lists the renames."""

import json

import pytest

from drake_tail.cli import main
from drake_tail.io.robot_file import shipped_robot_path

FORBIDDEN = ("tail_sweep", "motor_speed")
GEARED = str(shipped_robot_path("geared_tail"))
QUADRUPED = str(shipped_robot_path("quadruped"))

#: One short run of every command that prints --json (a geared robot where the command takes
#: one, so that the motor's keys appear too). Sized to check the keys, not the physics.
COMMANDS = {
    "holonomy": ["holonomy"],
    "maneuver-wheel": ["maneuver", "--appendage", "wheel", "--duration", "0.1"],
    "maneuver-robot": ["maneuver", "--robot", GEARED, "--q0-deg", "-30", "--duration", "0.2",
                       "--dtheta-deg", "5"],
    "design": ["design", "--appendage", "wheel"],
    "design-robot": ["design", "--robot", GEARED],
    "optimize-robot": ["optimize", "--robot", GEARED, "--dtheta-deg", "15", "--q0-deg", "-30",
                       "--knots", "11", "--refine-knots", "0"],
    "flight": ["flight", "--appendage", "wheel"],
    "montecarlo": ["montecarlo", "--samples", "2", "--appendage", "wheel", "--noise-levels", "0",
                   "--processes", "1", "--no-progress", "--out", "{tmp}/mc"],
    "codesign": ["codesign", "--robot", str(shipped_robot_path("tail_12kg")), "--flight-time",
                 "0.2", "--pitch-error-deg", "8", "--q0-deg", "-30", "--samples", "80",
                 "--target-success", "0.95", "--max-candidates", "5", "--population", "2",
                 "--processes", "1", "--no-progress", "--out", "{tmp}/cd"],
    "sweep": ["sweep", "--samples", "2", "--verify", "1", "--engine", "batch", "--processes",
              "1", "--no-progress", "--out", "{tmp}/sweep"],
    "spatial-cone": ["spatial", "cone", "--cycles", "1", "--period", "0.8"],
    "spatial-maneuver": ["spatial", "maneuver", "--robot", GEARED, "--pitch-deg", "10"],
    "spatial-reorient": ["spatial", "reorient", "--appendage", "wheels3", "--rpy-deg", "5,0,0",
                         "--duration", "0.5"],
    "import-robot": ["import-robot", "package://drake_tail/quadruped.urdf", "--mount=-0.24,0,0",
                     "--sweep-samples", "4"],
    "flight-full": ["flight", "--robot", QUADRUPED, "--plant", "full", "--legs", "weld",
                    "--flight-time", "0.05", "--body-rate", "0"],
    "land-robot": ["land", "--robot", GEARED, "--flight-time", "0.2", "--settle-time", "0.05"],
    "landing-study": ["landing-study", "--samples", "1", "--rate-errors", "0", "--appendages",
                      "none", "--flight-time", "0.2", "--settle-time", "0.05", "--processes", "1",
                      "--no-progress", "--out", "{tmp}/landing"],
}


def _bad_keys(tree, path="") -> list:
    """Every key path of ``tree`` (dicts and lists, recursively) whose key contains a forbidden
    word."""
    bad = []
    if isinstance(tree, dict):
        for key, value in tree.items():
            where = f"{path}.{key}" if path else str(key)
            if any(word in str(key) for word in FORBIDDEN):
                bad.append(where)
            bad += _bad_keys(value, where)
    elif isinstance(tree, list):
        for i, value in enumerate(tree):
            bad += _bad_keys(value, f"{path}[{i}]")
    return bad


def test_the_key_walker_finds_a_planted_key():
    tree = {"a": 1, "b": [{"c": {"peak_motor_speed": 2}}], "units": {"tail_sweep": "rad"}}
    assert _bad_keys(tree) == ["b[0].c.peak_motor_speed", "units.tail_sweep"]
    assert _bad_keys({"hinge_sweep": 1, "peak_rotor_speed": [1, {"x": 2}]}) == []


@pytest.mark.parametrize("case", sorted(COMMANDS))
def test_no_json_key_has_two_meanings(case, capsys, tmp_path):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in COMMANDS[case]] + ["--json"]
    code = main(argv)
    out = capsys.readouterr().out
    assert code in (0, 1), out
    data = json.loads(out)
    assert isinstance(data, dict) and data
    assert _bad_keys(data) == []


def test_every_json_command_is_covered():
    """A new command with --json joins COMMANDS (reproduce writes files: its own test reads
    summary.json's keys)."""
    import drake_tail.cli
    covered = {argv[0] for argv in COMMANDS.values()}
    names = {m.__name__.rsplit(".", 1)[-1].replace("_", "-")  # landing_study: landing-study
             for m in drake_tail.cli.SUBCOMMANDS}
    assert names - covered == {"reproduce"}
