"""The one seeded random-design sampler: tails and wheels drawn for screenings, sweeps and tests.

A design is drawn from a *spec*, a dict ``{quantity: (low, high)}`` (uniform; numpy
``Generator.uniform``) or ``{quantity: value}`` (fixed, nothing drawn). Quantities are drawn in the
spec's order, one array of ``n`` at a time, so a spec and a seed fix every design. The quantities:

* body: ``m0`` [kg], and ``I0`` [kg m^2] or ``k0`` [m] (radius of gyration, ``I0 = m0 k0^2``);
* appendage mass: ``m1`` [kg] or ``m1_fraction`` (``m1 = m0 m1_fraction``);
* hinge offset ``r`` [m];
* tail: ``l`` [m], and ``I1`` [kg m^2] or ``I1_fraction`` (``I1 = m1 l^2 I1_fraction``; 0 for a
  point mass, 1/3 for a uniform rod of length 2 l); ``rho = 0``;
* wheel: ``rho`` [m], ``I1 = m1 rho^2`` (rim), ``l = 0``;
* ``duration`` [s]: a per-design maneuver time (sweeps), returned as its own column.

:func:`random_designs` returns the designs as arrays (for the vectorized screening),
:func:`random_params` one :class:`~drake_tail.model.params.TemplateParams` (for the tests' seeded
random states).
"""

import numpy as np

from drake_tail.model.formulas import DesignError
from drake_tail.model.params import TemplateParams

__all__ = ["DESIGN_SPECS", "PARAMS_SPECS", "R_ZERO_PROBABILITY", "random_designs", "random_params"]

# The default populations of random_designs. The paper's body, 40 kg and 2 kg m^2, has
# k0 = 0.224 m; tails with l < r (roughly) can hit the M12 = 0 singularity.
DESIGN_SPECS = {
    "tail": {"m0": (10.0, 80.0), "k0": (0.15, 0.30), "r": (0.0, 0.6),
             "m1_fraction": (0.005, 0.08), "l": (0.1, 1.0), "I1_fraction": (0.0, 1.0 / 3.0)},
    "wheel": {"m0": (10.0, 80.0), "k0": (0.15, 0.30), "r": (0.0, 0.6),
              "m1_fraction": (0.01, 0.1), "rho": (0.05, 0.4)},
}
# The population of random_params: absolute body and appendage ranges; r = 0 with probability
# R_ZERO_PROBABILITY and a tail's I1 = 0 for half of the tails (point-mass and finite tails).
PARAMS_SPECS = {
    "tail": {"m0": (5.0, 60.0), "I0": (0.2, 4.0), "m1": (0.2, 5.0), "r": (0.05, 0.6),
             "I1": (0.001, 0.2), "l": (0.1, 0.8)},
    "wheel": {"m0": (5.0, 60.0), "I0": (0.2, 4.0), "m1": (0.2, 5.0), "r": (0.05, 0.6),
              "rho": (0.05, 0.4)},
}
R_ZERO_PROBABILITY = 0.3

_QUANTITIES = {"tail": {"m0", "I0", "k0", "m1", "m1_fraction", "r", "l", "I1", "I1_fraction",
                        "duration"},
               "wheel": {"m0", "I0", "k0", "m1", "m1_fraction", "r", "rho", "duration"}}


def _draw(rng, name, spec, n):
    """``n`` values of one quantity: uniform on ``spec = (low, high)`` or the fixed ``spec``."""
    if np.ndim(spec) == 0:
        return np.full(n, float(spec))
    low, high = spec
    if not high >= low:
        raise DesignError(f"ranges[{name!r}] = {spec!r}: accepted (low, high) with low <= high",
                          field=name)
    return rng.uniform(low, high, n)


def _one_of(values, first, second, name):
    """``values[first]`` or ``values[second]``: the spec must give exactly one of them."""
    if (first in values) == (second in values):
        raise DesignError(f"ranges: give exactly one of {first!r} and {second!r}", field=name)
    return values[first] if first in values else None


def random_designs(n, *, seed=0, appendage="tail", ranges=None) -> dict:
    """``n`` seeded random tails or wheels as a dict of arrays ``m0, I0, m1, I1, r, l, rho``
    (plus ``duration`` when the spec draws it).

    Args:
        n: number of designs, >= 1.
        seed: anything ``numpy.random.default_rng`` takes (an int, a ``SeedSequence``, or a
            ``Generator``, which is drawn from in place).
        appendage: ``"tail"``, ``"wheel"`` or ``"mixed"`` (the first ``n // 2`` tails, the rest
            wheels, each from its own child of ``SeedSequence(seed)``).
        ranges: the spec (module docstring), default :data:`DESIGN_SPECS` of the appendage;
            a given spec replaces the default as a whole and fixes the draw order.

    Returns:
        A dict of equal-length float arrays; pass it to
        :func:`drake_tail.analysis.screening.screen_designs` with ``**`` (``rho`` is accepted
        there and ignored).

    Raises:
        DesignError: ``n < 1``, an unknown appendage, or a spec with an unknown quantity, a
            missing one or an empty range (``field`` names it).
    """
    n = int(n)
    if n < 1:
        raise DesignError(f"n = {n}: accepted range >= 1", field="n")
    if appendage == "mixed":
        if ranges is not None:
            raise DesignError("ranges: not with appendage 'mixed' (draw tails and wheels "
                              "separately)", field="ranges")
        rng_seeds = np.random.SeedSequence(seed).spawn(2)
        t = random_designs(n // 2, seed=int(rng_seeds[0].generate_state(1)[0]),
                           appendage="tail") if n // 2 else None
        w = random_designs(n - n // 2, seed=int(rng_seeds[1].generate_state(1)[0]),
                           appendage="wheel")
        if t is None:
            return w
        return {key: np.concatenate([t[key], w[key]]) for key in w}
    if appendage not in DESIGN_SPECS:
        raise DesignError(f"appendage: unknown appendage {appendage!r}; accepted: 'tail', "
                          "'wheel' or 'mixed'", field="appendage")
    spec = DESIGN_SPECS[appendage] if ranges is None else ranges
    unknown = set(spec) - _QUANTITIES[appendage]
    if unknown:
        raise DesignError(f"ranges: unknown quantities {sorted(unknown)} for a {appendage}; "
                          f"accepted: {sorted(_QUANTITIES[appendage])}", field="ranges")
    size = "l" if appendage == "tail" else "rho"
    for name in ("m0", "r", size):
        if name not in spec:
            raise DesignError(f"ranges: {name!r} missing", field=name)
    rng = np.random.default_rng(seed)
    v = {name: _draw(rng, name, value, n) for name, value in spec.items()}
    m0 = v["m0"]
    k0 = _one_of(v, "k0", "I0", "I0")
    I0 = v["I0"] if k0 is None else m0 * k0 ** 2
    fraction = _one_of(v, "m1_fraction", "m1", "m1")
    m1 = v["m1"] if fraction is None else m0 * fraction
    if appendage == "tail":
        l, rho = v["l"], np.zeros(n)
        inertia = _one_of(v, "I1_fraction", "I1", "I1")
        I1 = v["I1"] if inertia is None else m1 * l ** 2 * inertia
    else:
        rho, l = v["rho"], np.zeros(n)
        I1 = m1 * rho ** 2
    out = dict(m0=m0, I0=I0, m1=m1, I1=I1, r=v["r"], l=l, rho=rho)
    if "duration" in v:
        out["duration"] = v["duration"]
    return out


def random_params(rng: np.random.Generator, *, appendage=None, ranges=None) -> TemplateParams:
    """One random design as a :class:`~drake_tail.model.params.TemplateParams`, drawn from
    ``rng`` in place.

    Args:
        rng: a ``numpy.random.Generator`` (seeded by the caller).
        appendage, ranges: ``"tail"`` or ``"wheel"`` and its spec (module docstring), drawn as
            given. Without them (the default population, :data:`PARAMS_SPECS`): point-mass tails,
            tails with I1 > 0 and wheels (1/4, 1/4, 1/2), with ``r = 0`` for a fraction
            :data:`R_ZERO_PROBABILITY` of them, so every branch of the model (r = 0 / r > 0,
            I1 = 0 / I1 > 0, l = 0 / l > 0) is represented.
    """
    if (appendage is None) != (ranges is None):
        raise DesignError("appendage / ranges: give both (one spec) or neither (the default "
                          "population)", field="ranges")
    if ranges is None:
        kind = rng.integers(4)
        appendage = "tail" if kind < 2 else "wheel"
        ranges = dict(PARAMS_SPECS[appendage])
        if rng.random() < R_ZERO_PROBABILITY:
            ranges["r"] = 0.0
        if kind == 0:
            ranges["I1"] = 0.0
    d = random_designs(1, seed=rng, appendage=appendage, ranges=ranges)
    return TemplateParams(appendage=appendage, **{key: float(d[key][0]) for key in
                                                  ("m0", "I0", "m1", "I1", "r", "l", "rho")})
