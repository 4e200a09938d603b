"""Robot files: the user's robot (body, appendage, hinge stops, motor) as YAML.

The schema is :class:`drake_tail.model.robot.Robot` (its docstring lists the keys). Loading is
strict: an unknown or repeated key, a value of the wrong type or out of range gives a
:class:`~drake_tail.model.errors.DrakeTailError` whose ``field`` is the dotted key
(``motor.gear_ratio``). The package ships the paper's tail and wheel, an example geared robot and
the 12 kg robot of the design example, a 1 kg tail behind a 15:1 motor (:func:`shipped_robot`).
"""

from importlib import resources
from pathlib import Path

from drake_tail.io.yaml_typed import load_typed
from drake_tail.model.robot import Robot

__all__ = ["load_robot", "shipped_robot", "SHIPPED_ROBOTS"]

SHIPPED_ROBOTS = ("paper_tail", "paper_wheel", "geared_tail", "tail_12kg")


def load_robot(filename=None, *, data: "str | None" = None) -> Robot:
    """The validated :class:`~drake_tail.model.robot.Robot` of a robot file (or YAML text)."""
    robot = load_typed(Robot, filename=filename, data=data, what="robot file")
    return robot.validate()


def shipped_robot(name: str) -> Robot:
    """One of the robot files shipped in ``drake_tail/data/robots`` (:data:`SHIPPED_ROBOTS`)."""
    return load_robot(shipped_robot_path(name))


def shipped_robot_path(name: str) -> Path:
    """The path of a shipped robot file."""
    if name not in SHIPPED_ROBOTS:
        raise ValueError(f"unknown shipped robot {name!r}; accepted: {', '.join(SHIPPED_ROBOTS)}")
    return Path(str(resources.files("drake_tail.data").joinpath("robots", f"{name}.yaml")))
