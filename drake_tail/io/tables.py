"""Tables of rows (dicts) as CSV files: :func:`write_table` writes atomically (temporary file +
``os.replace``, so a reader never sees a half-written table) with floats as ``repr`` (exact round
trip); :func:`read_table` reads them back with types."""

import csv
import math
from pathlib import Path

from drake_tail.io.files import atomic_output

__all__ = ["write_table", "read_table"]

def _cell(value):
    if value is None:
        return ""
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):  # numpy scalar
        value = value.item()
    if isinstance(value, float):
        # a non-finite number is no number: an empty cell (an unlimited bound, a value that
        # could not be computed; the row says why), never "inf" or "nan" in a table
        return repr(float(value)) if math.isfinite(value) else ""
    return value


def write_table(rows, path) -> Path:
    """Write ``rows`` (dicts) to ``path`` as CSV, atomically.

    The columns are the union of the rows' keys in order of first appearance; missing values,
    ``None`` and non-finite floats (an unlimited bound, a value that could not be computed) are
    empty cells; floats are written with ``repr`` (they read back bit for bit).

    Returns:
        The path written.
    """
    rows = list(rows)
    path = Path(path)
    columns = []
    seen = set()
    for row in rows:
        for key in row:
            if key not in seen:
                seen.add(key)
                columns.append(key)
    with atomic_output(path) as temporary:
        with open(temporary, "w", newline="", encoding="utf-8") as handle:
            writer = csv.DictWriter(handle, fieldnames=columns, restval="")
            writer.writeheader()
            for row in rows:
                writer.writerow({key: _cell(value) for key, value in row.items()})
    return path


def _parse(text: str):
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def read_table(path) -> list:
    """Read a table written by :func:`write_table`: a list of dicts, with empty cells as
    ``None``, ``True``/``False`` as booleans and numbers as int or float."""
    with open(path, newline="", encoding="utf-8") as handle:
        return [{key: _parse(value) for key, value in row.items()}
                for row in csv.DictReader(handle)]
