"""Tests of drake_tail.model.sampling: seeded, reproducible draws inside their ranges."""

import math

import numpy as np
import pytest

from drake_tail.analysis.screening import screen_designs
from drake_tail.model.formulas import DesignError
from drake_tail.model.sampling import PARAMS_SPECS, random_designs, random_params

DEG = math.pi / 180.0


def test_random_designs_reproducible_and_in_range():
    a = random_designs(500, seed=3, appendage="tail")
    b = random_designs(500, seed=3, appendage="tail")
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    assert not np.array_equal(a["m1"], random_designs(500, seed=4)["m1"])
    assert (a["l"] >= 0.1).all() and (a["l"] <= 1.0).all() and (a["r"] <= 0.6).all()
    assert (a["I1"] <= a["m1"] * a["l"] ** 2 / 3 + 1e-15).all()
    w = random_designs(300, seed=3, appendage="wheel")
    assert (w["l"] == 0).all()
    np.testing.assert_allclose(w["I1"], w["m1"] * w["rho"] ** 2, rtol=1e-15)
    mixed = random_designs(101, seed=5, appendage="mixed")
    assert mixed["m0"].size == 101 and (mixed["l"] == 0).sum() == 51
    res = screen_designs(**mixed, dtheta=10 * DEG, duration=0.2)
    ok = ~res.singular
    assert ok.sum() > 80 and np.isfinite(res.peak_power[ok]).all()
    with pytest.raises(DesignError, match="appendage"):
        random_designs(5, appendage="fin")


def test_same_seed_same_draws_and_spec_ranges_respected():
    spec = {"m1": (0.1, 4.0), "l": (0.1, 1.0), "r": (0.0, 0.6), "duration": (0.1, 0.4),
            "m0": 40.0, "I0": 2.0, "I1": 0.0}
    a = random_designs(400, seed=np.random.SeedSequence(8), appendage="tail", ranges=spec)
    b = random_designs(400, seed=np.random.SeedSequence(8), appendage="tail", ranges=spec)
    assert a.keys() == b.keys() == {"m0", "I0", "m1", "I1", "r", "l", "rho", "duration"}
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    for key in ("m1", "l", "r", "duration"):
        lo, hi = spec[key]
        assert ((a[key] >= lo) & (a[key] <= hi)).all(), key
        assert a[key].max() - a[key].min() > 0.9 * (hi - lo), key      # the range is covered
    assert (a["m0"] == 40.0).all() and (a["I0"] == 2.0).all() and (a["I1"] == 0.0).all()
    # quantities are drawn in the spec's order: the first column is the generator's first draw
    np.testing.assert_array_equal(a["m1"], np.random.default_rng(
        np.random.SeedSequence(8)).uniform(0.1, 4.0, 400))
    with pytest.raises(DesignError, match="unknown quantities") as err:
        random_designs(3, appendage="wheel", ranges={**spec, "rho": (0.1, 0.2)})
    assert err.value.field == "ranges"
    with pytest.raises(DesignError, match="exactly one") as err:
        random_designs(3, appendage="tail", ranges={**spec, "k0": (0.1, 0.2)})
    assert err.value.field == "I0"
    with pytest.raises(DesignError, match="low <= high") as err:
        random_designs(3, appendage="tail", ranges={**spec, "r": (0.6, 0.0)})
    assert err.value.field == "r"


def test_random_params_seeded_and_every_branch_drawn():
    first = [random_params(np.random.default_rng(42)) for _ in range(2)]
    assert first[0] == first[1]
    rng = np.random.default_rng(20261212)
    draws = [random_params(rng) for _ in range(400)]
    tails = [p for p in draws if p.appendage == "tail"]
    wheels = [p for p in draws if p.appendage == "wheel"]
    assert 150 < len(wheels) < 250                                   # 1/2 of the draws
    assert any(p.I1 == 0 for p in tails) and any(p.I1 > 0 for p in tails)
    assert 80 < sum(p.r == 0 for p in draws) < 160                   # 30 % hinged at the CoM
    for p in draws:
        spec = PARAMS_SPECS[p.appendage]
        for key in ("m0", "I0", "m1"):
            lo, hi = spec[key]
            assert lo <= getattr(p, key) <= hi, key
        assert p.r == 0 or spec["r"][0] <= p.r <= spec["r"][1]
    for p in wheels:
        assert p.l == 0 and p.I1 == pytest.approx(p.m1 * p.rho ** 2, rel=1e-15)
