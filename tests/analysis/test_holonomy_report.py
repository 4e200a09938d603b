"""drake_tail.analysis.holonomy_report: the fields of the ``drake-tail holonomy`` result."""

import math

import pytest

from drake_tail.analysis.holonomy_report import holonomy_report
from drake_tail.model.closed_forms import body_angle_rheonomic, body_angle_zero_momentum
from drake_tail.model.params import paper_tail, paper_wheel


# ------------------------------------------------------------------------------------------ report
def test_holonomy_report_fields():
    p = paper_tail()
    rep = holonomy_report(p, 0.0, q_from=math.pi / 2, q_to=-math.pi / 2)
    assert rep["holonomic"] is True and rep["time_invariant"] is True
    assert rep["body_rotation"] == pytest.approx(
        body_angle_zero_momentum(p, -math.pi / 2, q0=math.pi / 2), rel=1e-15)
    assert rep["parameters"]["mu"] == pytest.approx(p.mu) and rep["parameters"]["h0"] == 0.0
    rep = holonomy_report(p, 1.0, q_from=0.0, q_to=1.0)
    assert rep["holonomic"] is False and rep["time_invariant"] is None
    assert rep["body_rotation"] is None and "path" in rep["body_rotation_note"]
    rep = holonomy_report(paper_wheel(), 1.0, q_from=0.0, q_to=1.0)
    assert rep["time_invariant"] is False and rep["body_rotation"] is None
    assert "elapsed time" in rep["body_rotation_note"]
    # shape part + drift rate * dt is eq. (10).
    dt = 0.37
    assert rep["body_rotation_shape_part"] + rep["body_drift_rate"] * dt == pytest.approx(
        body_angle_rheonomic(paper_wheel(), 1.0, dt, 1.0), rel=1e-14)
    assert "body_rotation" not in holonomy_report(p, 0.0)
    with pytest.raises(ValueError):
        holonomy_report(p, 0.0, q_from=1.0)
