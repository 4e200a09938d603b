"""A catalog of motors and gearboxes as a CSV file, for ``drake-tail codesign --catalog``.

Columns (one motor a row, SI units at the motor's shaft): ``name``, ``stall_torque`` [N m],
``free_speed`` [rad/s], ``rotor_inertia`` [kg m^2], ``mass`` [kg] (motor and gearbox, counted
in the design's mass), ``gear_ratios`` (the gearboxes it comes with, separated by ``;`` or
spaces, e.g. ``5;10;20``). Every (motor, gear ratio) pair is one option of the search.
"""

import csv
import math
from dataclasses import dataclass
from pathlib import Path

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
    return value


def load_motor_catalog(path) -> list:
    """The :class:`CatalogOption` list of a catalog CSV (module docstring), in file order.

    Raises:
        DrakeTailError: a missing file or column, a bad value (``field="catalog"``, naming the
            line and the column).
    """
    path = Path(path)
    if not path.is_file():
        raise DrakeTailError(f"catalog {str(path)!r}: no such file", field="catalog")
    with open(path, newline="", encoding="utf-8") as handle:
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
            for text in ratios:
                ratio = _value({"gear_ratios": text}, "gear_ratios", line)
                if ratio > 1e4:
                    raise DrakeTailError(f"catalog line {line}: gear ratio {ratio:g}: accepted "
                                         "range > 0 .. 1e4", field="catalog")
                options.append(CatalogOption(name=name, gear_ratio=ratio, **numbers))
    if not options:
        raise DrakeTailError(f"catalog {path.name}: no motors", field="catalog")
    return options
