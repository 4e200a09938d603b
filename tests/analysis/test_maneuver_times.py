"""drake_tail.analysis.maneuver_times and drake_tail.viz.optimal.plot_comparison: the optimum
against the paper's plans over torque limits."""

import math

import pytest

from drake_tail.analysis.maneuver_times import compare_maneuver_times
from drake_tail.model.params import paper_tail, paper_wheel
from drake_tail.viz.optimal import plot_comparison


# ------------------------------------------------------------------------------- study
def test_comparison_table_and_plot(tmp_path):
    rows = compare_maneuver_times([2.0, 20.0], designs=[("tail r=0.4", paper_tail(0.4)),
                                                        ("wheel r=0", paper_wheel(0.0))],
                                  num_knots=21, refine_knots=None)
    assert len(rows) == 4
    for row in rows:
        assert row["optimal_time"] <= row["quintic_time"] * (1 + 1e-6)
        if row["r"] == 0.0:  # the optimum is the bang-bang (21 knots: 2e-3)
            assert row["optimal_vs_bang_bang"] == pytest.approx(1.0, abs=3e-3)
    # Torque scaling at h0 = 0: T ~ 1 / sqrt(tau_max), so a 10x limit gives sqrt(10) less time.
    tail = [r for r in rows if r["design"] == "tail r=0.4"]
    assert tail[0]["optimal_time"] / tail[1]["optimal_time"] == pytest.approx(math.sqrt(10),
                                                                              rel=3e-3)
    path = tmp_path / "study.png"
    fig = plot_comparison(rows, path=path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and fig.axes
