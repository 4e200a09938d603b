"""Time histories as CSV files (``--csv`` of ``maneuver``, ``optimize`` and ``flight``).

One row per time, one column per signal; each column name carries its SI unit in brackets
(``theta [rad]``, ``torque_applied [N m]``), floats are written with ``repr`` (they read back bit
for bit) and the file is written atomically (:func:`drake_tail.io.files.atomic_output`), so a
failed run leaves no half-written file.

The rows are on a uniform time grid (:func:`uniform_grid`): ``t0, t0 + dt, ...`` up to the last
logged time, each signal linearly interpolated between the two logged samples around each grid
time (``numpy.interp``). Drake's loggers sample at a fixed period but add samples where the
simulation stops (a touchdown, the end of the run), so the raw logs are not uniform. The default
``dt`` is the logs' median sample spacing, so grid times fall on the periodic samples and keep
their values exactly; a zero-order-held torque (sampled control) shows each step as a ramp one
``dt`` wide. ``dt = 0`` writes the logged samples as they are.
"""

import csv
import math
from pathlib import Path

import numpy as np

from drake_tail.io.files import atomic_output
from drake_tail.model.errors import DrakeTailError

__all__ = ["TIMESERIES_UNITS", "MAX_ROWS", "uniform_grid", "write_timeseries",
           "read_timeseries"]

#: The most rows a time-history file may have (a ``dt`` far below the logs' spacing would
#: write gigabytes of interpolated values).
MAX_ROWS = 1_000_000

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


def uniform_grid(columns: dict, dt: "float | None" = None) -> dict:
    """``columns`` (with a ``"time"`` column [s], non-decreasing) resampled on the uniform grid
    ``t0 + k dt`` (k = 0, 1, ... while <= the last time), every other column linearly
    interpolated (see the module docstring).

    Args:
        columns: name -> 1-D array, all the same length.
        dt: the grid step [s], > 0; None: the median spacing of the logged times; 0: no
            resampling (``columns`` returned as they are).

    Raises:
        DrakeTailError: a bad ``dt`` or a grid over :data:`MAX_ROWS` rows (``field="csv_dt"``).
    """
    if dt == 0:
        return columns
    time = np.asarray(columns["time"], dtype=float)
    steps = np.diff(time)
    if dt is None:
        positive = steps[steps > 0]
        if positive.size == 0:
            return columns
        dt = float(np.median(positive))
    if not (np.isfinite(dt) and dt > 0):
        raise DrakeTailError(f"csv_dt = {dt:g}: accepted range > 0 s (0: the logged samples)",
                             field="csv_dt")
    span = float(time[-1] - time[0])
    rows = int(np.floor(span / dt * (1 + 1e-12))) + 1
    if rows > MAX_ROWS:
        raise DrakeTailError(f"csv_dt = {dt:g}: the {span:g} s history would have "
                             f"{float(rows):.4g} rows; "
                             f"accepted at most {MAX_ROWS} (dt >= {span / (MAX_ROWS - 1):.3g} s)",
                             field="csv_dt")
    grid = time[0] + dt * np.arange(rows)
    return {name: grid if name == "time" else np.interp(grid, time, values)
            for name, values in columns.items()}


def write_timeseries(columns: dict, path, *, dt: "float | None" = 0.0) -> Path:
    """Write ``columns`` (name -> 1-D array, all the same length; ``None`` entries are skipped)
    to ``path`` as CSV, atomically; with a ``dt`` other than 0 on the uniform grid of
    :func:`uniform_grid` (``dt`` None: the logs' median spacing). A non-finite sample is an
    empty cell (read back as NaN).

    Raises:
        DrakeTailError: the columns differ in length (``field="csv"``), a bad ``dt``
            (``field="csv_dt"``).

    Returns:
        The path written.
    """
    data = {name: np.asarray(values, dtype=float).reshape(-1)
            for name, values in columns.items() if values is not None}
    lengths = {name: values.size for name, values in data.items()}
    if len(set(lengths.values())) > 1:
        raise DrakeTailError(f"csv: the time-history columns differ in length: {lengths}",
                             field="csv")
    if dt != 0 and "time" in data:
        data = uniform_grid(data, dt)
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
