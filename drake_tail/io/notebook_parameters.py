"""The notebooks' parameters: ``DRAKE_TAIL_NOTEBOOK_PARAMETERS``, a JSON object of overrides of a
notebook's parameters cell, read and checked in one place (every notebook calls
:func:`notebook_parameters`).

An override must be a parameter the cell defines, of the kind of its default (a number for a
number, a mapping with the same keys for a mapping, a list for a list, ``true``/``false`` for a
flag; anything for a default of ``None``), and every number within the plausibility bound of
:data:`drake_tail.model.bounds.BOUNDS` its name maps to (``m1``, ``duration``, ``dtheta_deg`` in
degrees, ``flight_time``, ...). A bad value raises :class:`NotebookParameterError`, which a
notebook shows as one line naming the variable and the parameter (no traceback) and which stops
the notebook there.
"""

import json
import math
import os

from drake_tail.io.robot_file import load_robot
from drake_tail.model import bounds
from drake_tail.model.errors import DrakeTailError

__all__ = ["ALIASES", "NotebookParameterError", "VARIABLE", "notebook_parameters",
           "robot_from_parameters"]

VARIABLE = "DRAKE_TAIL_NOTEBOOK_PARAMETERS"

#: A notebook parameter's name (without ``mc_`` and ``_deg``) -> the bound that holds it, where
#: it is not the field's own name.
ALIASES = {"T": "duration", "flight_time": "time_of_flight", "pitch_error": "theta0",
           "r_robot": "r", "tail_max_length": "l", "wheel_max_length": "rho",
           "wheel_mass_budget": "m1", "tail_q_range": "hinge_sweep", "tail_hinge_limit": "q0",
           "drift_horizon": "duration", "noise_levels": "noise", "cone_angles": "cone_angle",
           "small_cones": "cone_angle", "replay_cone": "cone_angle", "roll_target": "dtheta"}

#: Whole-number parameters: name -> (smallest, largest).
COUNTS = {"samples": (1, 100_000), "verify": (0, 1000), "seed": (0, 2 ** 63 - 1)}


class NotebookParameterError(DrakeTailError):
    """A bad ``DRAKE_TAIL_NOTEBOOK_PARAMETERS`` value; shown by IPython as its one-line message
    (``DrakeTailError._render_traceback_``, IPython's hook), the notebook stopping at the cell."""


def _bound_of(name: str):
    """``(field, degrees)`` of a parameter or key name, or ``(None, False)``."""
    base = name[3:] if name.startswith("mc_") else name
    degrees = base.endswith("_deg")
    base = base[:-4] if degrees else base
    base = ALIASES.get(base, base)
    return (base, degrees) if base in bounds.BOUNDS else (None, False)


def _fail(where: str, message: str):
    raise NotebookParameterError(f"{VARIABLE}: {where}: {message}", field=where.split(".")[0])


def _check(where: str, value, default):
    """``value`` checked against the kind of ``default`` and its bound (``where`` names it)."""
    leaf = where.rsplit(".", 1)[-1]
    if default is None:
        return value
    if isinstance(default, bool):
        if not isinstance(value, bool):
            _fail(where, f"{json.dumps(value)} is not true or false")
        return value
    if isinstance(default, int):
        base = leaf[3:] if leaf.startswith("mc_") else leaf
        low, high = COUNTS.get(base, (0, 2 ** 63 - 1))
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            _fail(where, f"{json.dumps(value)}: accepted a whole number {low} .. {high}")
        return value
    if isinstance(default, float):
        if value is None and leaf == "control_rate":  # documented: None for continuous control
            return None
        return _check_number(where, leaf, value)
    if isinstance(default, str):
        if not isinstance(value, str):
            _fail(where, f"{json.dumps(value)} is not a string")
        return value
    if isinstance(default, dict):
        if not isinstance(value, dict):
            _fail(where, f"{json.dumps(value)} is not a JSON object like {json.dumps(default)}")
        if not default:  # a free mapping (dotted robot keys): numbers by their last part
            return {key: _check_number(f"{where}.{key}", str(key).rsplit(".", 1)[-1], item)
                    if isinstance(item, (int, float)) and not isinstance(item, bool) else item
                    for key, item in value.items()}
        unknown = sorted(set(value) - set(default))
        if unknown:
            _fail(where, f"unknown key(s) {', '.join(unknown)}; accepted: "
                  f"{', '.join(default)}")
        return {key: _check(f"{where}.{key}", item, default[key]) for key, item in value.items()}
    if isinstance(default, (list, tuple)):
        if not isinstance(value, list):
            _fail(where, f"{json.dumps(value)} is not a JSON list")
        if leaf.endswith("noise_levels"):
            try:
                bounds.check_count("noise_levels", len(value), name=where)
            except DrakeTailError as err:
                raise NotebookParameterError(f"{VARIABLE}: {err}", field=where) from None
        sample = default[0] if default else None
        if isinstance(sample, float):
            return [_check_number(f"{where}[{i}]", leaf, item) for i, item in enumerate(value)]
        return [_check(f"{where}[{i}]", item, sample) for i, item in enumerate(value)]
    return value


def _check_number(where: str, leaf: str, value):
    """A number parameter (or an item of a list or free mapping), bounded by ``leaf``'s name."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(where, f"{json.dumps(value)} is not a number")
    if not math.isfinite(value):
        _fail(where, f"{value} is not a finite number")
    field, degrees = _bound_of(leaf)
    if field is not None:
        try:
            bounds.check(field, value, name=where, degrees=degrees)
        except DrakeTailError as err:
            raise NotebookParameterError(f"{VARIABLE}: {err}", field=where) from None
    return float(value)


def notebook_parameters(defaults: dict, text: "str | None" = None, *, show: bool = True
                        ) -> dict:
    """The checked overrides of a notebook's parameters.

    Args:
        defaults: the parameters cell's values by name (what may be overridden, and the kind
            and bound each override must have).
        text: the value of ``DRAKE_TAIL_NOTEBOOK_PARAMETERS`` (default: read from the
            environment); empty or unset means no overrides.
        show: print the overrides taken.

    Returns:
        ``{name: value}`` of the overrides (for ``globals().update``).

    Raises:
        NotebookParameterError: not a JSON object, an unknown parameter, a value of the wrong
            kind or outside its bound; the message names the variable and the parameter.
    """
    if text is None:
        text = os.environ.get(VARIABLE)
    if text is None or not text.strip():
        return {}
    try:
        overrides = json.loads(text)
    except ValueError as err:
        raise NotebookParameterError(f"{VARIABLE}: not valid JSON ({err}); expected a JSON "
                                     'object such as {"duration": 0.2}') from None
    if not isinstance(overrides, dict):
        raise NotebookParameterError(f"{VARIABLE}: {json.dumps(overrides)[:80]} is not a JSON "
                                     'object; expected one such as {"duration": 0.2}')
    unknown = sorted(set(overrides) - set(defaults))
    if unknown:
        raise NotebookParameterError(f"{VARIABLE}: unknown parameter(s) {', '.join(unknown)}; "
                                     f"accepted: {', '.join(defaults)}", field=unknown[0])
    checked = {name: _check(name, value, defaults[name]) for name, value in overrides.items()}
    if show and checked:
        print(f"parameters from {VARIABLE}:", json.dumps(overrides))
    return checked


def robot_from_parameters(robot_file, robot_overrides: dict, default):
    """The robot of a notebook's ``robot_file`` and ``robot_overrides`` parameters: the file
    (``default``, a path, when ``robot_file`` is ``None``) with the dotted overrides over it.

    Raises:
        NotebookParameterError: an unreadable or bad robot file, or an override the robot
            refuses (a key it does not have, a 1e-300 kg tail against its body, ...), naming
            the variable and the parameter (``robot_file`` or ``robot_overrides.<key>``).
    """
    try:
        robot = load_robot(default if robot_file is None else robot_file)
    except DrakeTailError as err:
        raise NotebookParameterError(f"{VARIABLE}: robot_file: {err}",
                                     field="robot_file") from None
    if not robot_overrides:
        return robot
    try:
        return robot.override(robot_overrides)
    except DrakeTailError as err:
        where = (f"robot_overrides.{err.field}" if err.field in robot_overrides
                 else "robot_overrides")
        raise NotebookParameterError(f"{VARIABLE}: {where}: {err}", field=where) from None
