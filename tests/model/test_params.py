import math

import numpy as np
import pytest

from drake_tail.model.params import (
    ParameterError,
    TemplateParams,
    load_params_yaml,
    paper_preset,
    paper_tail,
    paper_wheel,
)


def test_paper_presets():
    tail, wheel = paper_tail(), paper_wheel()
    assert (tail.m0, tail.I0, tail.m1, tail.I1, tail.r, tail.l) == (40, 2, 0.5, 0, 0.4, 0.5)
    assert (wheel.m1, wheel.rho, wheel.l) == (2, 0.25, 0)
    assert wheel.I1 == pytest.approx(2 * 0.25 ** 2)
    # Equal MoI about the hinge (paper VI.A): m1 l^2 for the tail, m1 rho^2 for the wheel.
    assert tail.m1 * tail.l ** 2 == pytest.approx(wheel.I1)
    assert paper_preset("wheel", r=0).r == 0
    with pytest.raises(ParameterError, match="appendage"):
        paper_preset("propeller")


def test_derived_quantities():
    p = TemplateParams.tail(m1=2.0, l=0.3, I1=0.01, r=0.2, m0=8.0, I0=1.5)
    mu = 8 * 2 / 10
    assert p.mu == pytest.approx(mu)
    q = 0.7
    assert p.M11(q) == pytest.approx(1.5 + 0.01 + mu * (0.09 + 0.04 + 2 * 0.2 * 0.3 * math.cos(q)))
    assert p.M12(q) == pytest.approx(0.01 + mu * (0.09 + 0.2 * 0.3 * math.cos(q)))
    assert p.M22 == pytest.approx(0.01 + mu * 0.09)
    assert np.allclose(p.M11(np.array([q, q])), p.M11(q))


def test_singularity_detection():
    assert not paper_tail().has_body_angle_singularity  # M22 = 0.122 > mu r l = 0.0976
    light = TemplateParams.tail(m1=0.5, l=0.1, r=0.4)
    assert light.has_body_angle_singularity
    for q in light.singular_hinge_angles():
        assert abs(light.M12(q)) < 1e-12


@pytest.mark.parametrize("field,value,match", [
    ("m0", -1.0, r"m0 = -1: accepted range > 0 kg"),
    ("m0", 0.0, r"m0 = 0: accepted range > 0 kg"),
    ("I0", 0.0, r"I0 = 0: accepted range > 0 kg m\^2"),
    ("m1", -0.5, r"m1 = -0.5: accepted range > 0 kg"),
    ("I1", -0.1, r"I1 = -0.1: accepted range >= 0 kg m\^2"),
    ("r", -0.4, r"r = -0.4: accepted range >= 0 m"),
    ("l", -0.5, r"l = -0.5: accepted range >= 0 m"),
    ("rho", -0.2, r"rho = -0.2: accepted range >= 0 m"),
    ("m1", float("nan"), r"m1 = nan: must be finite"),
    ("I0", float("inf"), r"I0 = inf: must be finite"),
    ("appendage", "propeller", r"appendage: unknown appendage 'propeller'"),
])
def test_bad_values_name_the_field(field, value, match):
    with pytest.raises(ParameterError, match=match):
        TemplateParams(**{field: value})


def test_degenerate_appendages():
    with pytest.raises(ParameterError, match=r"l = 0.3: a wheel has its CoM on the hinge"):
        TemplateParams(appendage="wheel", l=0.3, I1=0.1)
    with pytest.raises(ParameterError, match=r"I1 \+ mu l\^2 = 0"):
        TemplateParams.tail(l=0.0, I1=0.0)
    with pytest.raises(ParameterError, match="I0 = 0"):
        paper_tail().replace(I0=0.0)


def test_yaml(tmp_path):
    path = tmp_path / "design.yaml"
    path.write_text("appendage: wheel\nm1: 3.0\nI1: 0.2\nl: 0.0\nr: 0.1\n")
    p = load_params_yaml(filename=str(path))
    assert (p.appendage, p.m1, p.I1, p.r, p.l, p.m0) == ("wheel", 3.0, 0.2, 0.1, 0.0, 40.0)
    with pytest.raises(ParameterError, match="foo"):
        load_params_yaml(data="m1: 1.0\nfoo: 2\n")
    with pytest.raises(ParameterError, match=r"m1 = -1: accepted range > 0 kg"):
        load_params_yaml(data="m1: -1.0\n")
    p = load_params_yaml(data="design:\n  m1: 0.7\n", child_name="design")
    assert p.m1 == 0.7
