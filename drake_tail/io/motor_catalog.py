"""A catalog of motors and gearboxes as a CSV file, for ``drake-tail codesign --catalog``.

Columns (one motor a row, SI units at the motor's shaft): ``name``, ``stall_torque`` [N m],
``free_speed`` [rad/s], ``rotor_inertia`` [kg m^2], ``mass`` [kg] (motor and gearbox, counted
in the design's mass), ``gear_ratios`` (the gearboxes it comes with, separated by ``;`` or
spaces, e.g. ``5;10;20``). Every (motor, gear ratio) pair is one option of the search.
"""

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

from drake_tail.io.yaml_typed import read_text_file
from drake_tail.model import bounds
from drake_tail.model.actuator import Motor
from drake_tail.model.errors import DrakeTailError

__all__ = ["CATALOG_COLUMNS", "CatalogOption", "load_motor_catalog"]

CATALOG_COLUMNS = ("name", "stall_torque", "free_speed", "rotor_inertia", "mass", "gear_ratios")


@dataclass(frozen=True)
class CatalogOption:
    """One motor of the catalog behind one of its gear ratios."""

    name: str
    stall_torque: float
    free_speed: float
    rotor_inertia: float
    mass: float
    gear_ratio: float

    def motor(self) -> Motor:
        return Motor(stall_torque=self.stall_torque, free_speed=self.free_speed,
                     rotor_inertia=self.rotor_inertia, gear_ratio=self.gear_ratio)


#: The bound of each column (:data:`~drake_tail.model.bounds.BOUNDS`; a motor's mass as an
#: appendage's).
_BOUND_OF = {"stall_torque": "stall_torque", "free_speed": "free_speed",
             "rotor_inertia": "rotor_inertia", "mass": "m1", "gear_ratios": "gear_ratio"}


def _value(row, key, line, *, zero_ok=False):
    text = (row.get(key) or "").strip()
    try:
        value = float(text)
    except ValueError:
        raise DrakeTailError(f"catalog line {line}: {key} = {text!r} is not a number",
                             field="catalog") from None
    if not (math.isfinite(value) and (value > 0 or (zero_ok and value == 0))):
        raise DrakeTailError(f"catalog line {line}: {key} = {value:g}: accepted range "
                             f"{'>=' if zero_ok else '>'} 0", field="catalog")
    try:
        bounds.check(_BOUND_OF[key], value, name=f"catalog line {line}: {key}")
    except DrakeTailError as err:
        raise DrakeTailError(str(err), field="catalog") from None
    return value


def load_motor_catalog(path) -> list:
    """The :class:`CatalogOption` list of a catalog CSV (module docstring), in file order.

    The file is read safely (:func:`~drake_tail.io.yaml_typed.read_text_file`: a regular
    file, UTF-8, at most 262,144 bytes); every value is within its plausibility bound
    (:mod:`drake_tail.model.bounds`; the mass as an appendage's), and so is what the hinge
    sees of each (motor, gear ratio) pair.

    Raises:
        DrakeTailError: a missing, unreadable or oversized file, a missing column, a bad value
            (``field="catalog"``, naming the line and the column).
    """
    path = Path(path)
    try:
        text = read_text_file(path, "catalog", field="catalog")
    except DrakeTailError as err:
        raise DrakeTailError(str(err), field="catalog") from None
    with io.StringIO(text, newline="") as handle:
        reader = csv.DictReader(handle)
        missing = [c for c in CATALOG_COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise DrakeTailError(f"catalog {path.name}: missing column(s) {', '.join(missing)}; "
                                 f"needed: {', '.join(CATALOG_COLUMNS)}", field="catalog")
        options = []
        for line, row in enumerate(reader, start=2):
            name = (row["name"] or "").strip() or f"motor{line - 1}"
            numbers = {key: _value(row, key, line, zero_ok=key == "rotor_inertia")
                       for key in ("stall_torque", "free_speed", "rotor_inertia", "mass")}
            ratios = (row["gear_ratios"] or "").replace(";", " ").split()
            if not ratios:
                raise DrakeTailError(f"catalog line {line}: gear_ratios is empty",
                                     field="catalog")
            for ratio_text in ratios:
                ratio = _value({"gear_ratios": ratio_text}, "gear_ratios", line)
                option = CatalogOption(name=name, gear_ratio=ratio, **numbers)
                try:  # what the hinge sees: free_speed / N, N x stall, N^2 x rotor inertia
                    bounds.check_motor(option.motor())
                except DrakeTailError as err:
                    raise DrakeTailError(f"catalog line {line} (gear ratio {ratio:g}): {err}",
                                         field="catalog") from None
                options.append(option)
    if not options:
        raise DrakeTailError(f"catalog {path.name}: no motors", field="catalog")
    return options
