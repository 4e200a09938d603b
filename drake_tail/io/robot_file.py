"""Robot files: the user's robot (body, appendage, hinge stops, motor) as YAML.

The schema is :class:`drake_tail.model.robot.Robot` (its docstring lists the keys). Loading is
strict: an unknown or repeated key, a value of the wrong type or out of range gives a
:class:`~drake_tail.model.errors.DrakeTailError` whose ``field`` is the dotted key
(``motor.gear_ratio``). The package ships the paper's tail and wheel, an example geared robot and
the 12 kg robot of the design example, a 1 kg tail behind a 15:1 motor (:func:`shipped_robot`).
"""

import dataclasses
from importlib import resources
from pathlib import Path

import yaml

from drake_tail.io.files import atomic_write_text
from drake_tail.io.yaml_typed import load_typed
from drake_tail.model.robot import Robot

__all__ = ["load_robot", "shipped_robot", "SHIPPED_ROBOTS", "robot_yaml", "write_robot"]

SHIPPED_ROBOTS = ("paper_tail", "paper_wheel", "geared_tail", "tail_12kg", "quadruped")


def load_robot(filename=None, *, data: "str | None" = None) -> Robot:
    """The validated :class:`~drake_tail.model.robot.Robot` of a robot file (or YAML text).

    A ``model:`` section's relative ``path`` and ``package_paths`` are made absolute against the
    robot file's folder (the current folder for YAML text); ``package://`` URLs stay as they are.
    """
    robot = load_typed(Robot, filename=filename, data=data, what="robot file")
    if robot.model is not None:
        folder = Path(filename).resolve().parent if filename is not None else Path.cwd()
        model = robot.model
        if model.path and not model.path.startswith("package://"):
            model.path = str((folder / model.path).resolve())
        model.package_paths = {name: str((folder / path).resolve())
                               for name, path in model.package_paths.items()}
    return robot.validate().check_spatial_match()


def shipped_robot(name: str) -> Robot:
    """One of the robot files shipped in ``drake_tail/data/robots`` (:data:`SHIPPED_ROBOTS`)."""
    return load_robot(shipped_robot_path(name))


def shipped_robot_path(name: str) -> Path:
    """The path of a shipped robot file."""
    if name not in SHIPPED_ROBOTS:
        raise ValueError(f"unknown shipped robot {name!r}; accepted: {', '.join(SHIPPED_ROBOTS)}")
    return Path(str(resources.files("drake_tail.data").joinpath("robots", f"{name}.yaml")))


def robot_yaml(robot: Robot, *, comment: str = "") -> str:
    """The robot file of ``robot`` (YAML text that :func:`load_robot` reads back to an equal
    record): every section it has, keys without a value left out, ``comment`` lines first."""
    robot.validate()
    data = {}
    for f in dataclasses.fields(robot):
        section = getattr(robot, f.name)
        if section is None:
            continue
        values = {key: value for key, value in dataclasses.asdict(section).items()
                  if value is not None}
        data[f.name] = {key: float(value) if isinstance(value, (int, float)) and
                        not isinstance(value, bool) else value for key, value in values.items()}
    header = "".join(f"# {line}\n" for line in comment.splitlines())
    return header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None)


def write_robot(robot: Robot, path, *, comment: str = "") -> Path:
    """Write :func:`robot_yaml` to ``path`` atomically; returns the path."""
    return atomic_write_text(path, robot_yaml(robot, comment=comment))
