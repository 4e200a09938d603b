"""apps.design.design_report: the section IV formulas, the eq. (14) mass, the sizing and the
design check for one design, against the formulas called directly."""

import math

import pytest

from drake_tail.apps.design import design_report
from drake_tail.model.formulas import DesignError, bang_bang_torque, tail_mass, wheel_speed
from drake_tail.model.params import paper_tail, paper_wheel

DTHETA, T = math.radians(10.0), 0.2


def test_tail_sized_by_eq14_matches_the_formulas():
    """docs/errata.md item 8: the paper's tail weighs 10/21 kg by eq. (14); its speed is then
    2 q_range / t (eq. 15 with mu l^2 = I0 dtheta / (pi - dtheta))."""
    result = design_report(paper_tail(), dtheta=DTHETA, duration=T, q_range=math.pi,
                           size_tail_mass=True)
    assert result["mass_source"] == "eq. (14)"
    assert result["tail_mass"] == pytest.approx(tail_mass(DTHETA, -math.pi, 0.5, 2.0, 40.0),
                                                rel=1e-15)
    assert result["design"]["m1"] == result["tail_mass"]
    assert result["torque"] == pytest.approx(abs(bang_bang_torque(2.0, DTHETA, T)), rel=1e-15)
    assert result["max_hinge_rate"] == pytest.approx(2 * math.pi / T, rel=1e-12)
    assert "sizing" not in result and result["notes"] == []


def test_given_wheel_and_limits():
    wheel = paper_wheel()
    result = design_report(wheel, dtheta=DTHETA, duration=T, torque_limit=30.0)
    tau = bang_bang_torque(2.0, DTHETA, T)
    assert result["max_hinge_rate"] == pytest.approx(wheel_speed(tau, T, 2.0, wheel.I1),
                                                      rel=1e-12)
    assert "mass_source" not in result
    # 34.9 N m > 30 N m: no wheel meets the limit, and this one violates it
    assert result["sizing"]["feasible"] is False
    assert result["design_check"]["feasible"] is False
    assert result["design_check"]["violates"][0].startswith("torque limit")


def test_wheel_without_speed_limit_has_no_lightest_design():
    result = design_report(paper_wheel(), dtheta=DTHETA, duration=T, torque_limit=50.0)
    assert result["sizing"]["feasible"] is True and result["sizing"]["best"] is None
    assert "no lightest wheel" in result["sizing"]["notes"][0]


def test_no_eq14_mass_is_a_note_or_an_error_naming_the_field():
    short = paper_tail().replace(l=0.01)
    result = design_report(short, dtheta=DTHETA, duration=T, q_range=math.pi)
    assert result["tail_mass"] is None and "too short" in result["notes"][0]
    with pytest.raises(DesignError) as info:
        design_report(short, dtheta=DTHETA, duration=T, q_range=math.pi, size_tail_mass=True)
    assert info.value.field == "l"
