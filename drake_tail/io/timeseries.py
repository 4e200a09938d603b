"""Time histories as CSV files (``--csv`` of ``maneuver``, ``optimize`` and ``flight``).

One row per sample, one column per signal; each column name carries its SI unit in brackets
(``theta [rad]``, ``torque_applied [N m]``), floats are written with ``repr`` (they read back bit
for bit) and the file is written atomically (:func:`drake_tail.io.files.atomic_output`), so a
failed run leaves no half-written file.
"""

import csv
import math
from pathlib import Path

import numpy as np

from drake_tail.io.files import atomic_output
from drake_tail.model.errors import DrakeTailError

__all__ = ["TIMESERIES_UNITS", "write_timeseries", "read_timeseries"]

#: The units of the columns the package exports (others are written without a unit).
TIMESERIES_UNITS = {
    "time": "s", "theta": "rad", "q": "rad", "thetadot": "rad/s", "qdot": "rad/s",
    "theta_desired": "rad", "q_desired": "rad", "torque_request": "N m",
    "torque_applied": "N m", "rotor_speed": "rad/s", "shaft_torque": "N m", "current": "A",
    "voltage": "V", "electrical_power": "W", "copper_loss": "W", "momentum": "kg m^2/s",
    "com_x": "m", "com_z": "m",
}


def _header(name: str) -> str:
    unit = TIMESERIES_UNITS.get(name)
    return f"{name} [{unit}]" if unit else name


def write_timeseries(columns: dict, path) -> Path:
    """Write ``columns`` (name -> 1-D array, all the same length; ``None`` entries are skipped)
    to ``path`` as CSV, atomically; a non-finite sample is an empty cell (read back as NaN).

    Raises:
        DrakeTailError: the columns differ in length (``field="csv"``).

    Returns:
        The path written.
    """
    data = {name: np.asarray(values, dtype=float).reshape(-1)
            for name, values in columns.items() if values is not None}
    lengths = {name: values.size for name, values in data.items()}
    if len(set(lengths.values())) > 1:
        raise DrakeTailError(f"csv: the time-history columns differ in length: {lengths}",
                             field="csv")
    path = Path(path)
    names = list(data)
    with atomic_output(path) as temporary:
        with open(temporary, "w", newline="") as stream:
            writer = csv.writer(stream)
            writer.writerow([_header(name) for name in names])
            for row in zip(*(data[name] for name in names)):
                # a non-finite sample (not computed) is an empty cell, never "nan" or "inf"
                writer.writerow([repr(float(v)) if np.isfinite(v) else "" for v in row])
    return path


def read_timeseries(path) -> dict:
    """The columns of a file written by :func:`write_timeseries`: ``{name: array}`` with the
    unit suffixes stripped from the names."""
    with open(path, newline="") as stream:
        rows = list(csv.reader(stream))
    names = [header.split(" [")[0] for header in rows[0]]
    values = np.array([[float(v) if v else math.nan for v in row] for row in rows[1:]],
                      dtype=float)
    values = values.reshape(-1, len(names))
    return {name: values[:, k] for k, name in enumerate(names)}
