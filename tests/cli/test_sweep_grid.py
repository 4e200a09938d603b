"""``drake-tail sweep --r-values START:STOP:N``: the grid holds the values the user wrote (they
reach screening.csv, summary.json and the plots' legends), not linspace's rounding noise."""

import numpy as np

from drake_tail.cli.sweep import _values


def test_grid_values_are_the_ones_written():
    assert np.linspace(0.0, 0.3, 4)[1] == 0.09999999999999999     # what the grid used to hold
    assert _values("0:0.3:4") == [0.0, 0.1, 0.2, 0.3]
    assert _values("0.1:1.0:10") == [round(0.1 * k, 12) for k in range(1, 11)]
    assert _values("1e-9:3e-9:3") == [1e-9, 2e-9, 3e-9]          # significant digits, not places
