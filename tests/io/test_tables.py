"""CSV tables (drake_tail.io.tables): atomic writes, exact round trip, no non-finite cell."""
import math
import os

import numpy as np

from drake_tail.io.tables import read_table, write_table


def test_write_table_is_atomic_and_round_trips(tmp_path):
    rows = [{"a": 0.1 + 0.2, "b": None, "name": "tail", "ok": True, "n": 3},
            {"a": -1e-300, "c": math.inf, "ok": False, "n": np.int64(4),
             "x": np.float64(1 / 3)}]
    path = write_table(rows, tmp_path / "sub" / "table.csv")
    assert os.listdir(path.parent) == ["table.csv"]  # no temporary left
    assert oct(path.stat().st_mode & 0o777) == oct(0o666 & ~_umask())
    back = read_table(path)
    assert list(back[0]) == ["a", "b", "name", "ok", "n", "c", "x"]
    assert back[0]["a"] == 0.1 + 0.2 and back[0]["b"] is None and back[0]["ok"] is True
    # a non-finite number is no number in a table: an empty cell (an unlimited bound)
    assert back[1]["a"] == -1e-300 and back[1]["c"] is None and back[1]["n"] == 4
    assert "inf" not in path.read_text()
    assert back[1]["x"] == 1 / 3 and back[1]["name"] is None
    write_table(rows[:1], path)  # replaced in place
    assert len(read_table(path)) == 1


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask
