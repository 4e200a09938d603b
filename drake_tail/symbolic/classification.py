"""Classification of the momentum constraint (paper III.C-E; docs/errata.md item 6).

:func:`classify` decides holonomic / scleronomic by exact symbolic zero tests
(:func:`is_identically_zero`) of eq. (6) (:func:`integrability_condition`, ``2 mu h0 r l sin q``)
and of R = -h0 with the design's numbers substituted: no float threshold.
"""

import dataclasses
import math

from pydrake.symbolic import Expression, ExpressionKind

from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import TemplateParams
from drake_tail.symbolic.derivation import derive, numeric_environment

__all__ = ["integrability_condition", "is_identically_zero", "Classification", "classify"]


def integrability_condition(params: "TemplateParams | None" = None, h0: "float | None" = None):
    """The integrability expression of eq. (6), ``2 mu h0 r l sin q`` (docs/errata.md item 6), as
    a symbolic Expression; with ``params`` and/or ``h0`` [kg m^2/s] given, their numbers are
    substituted so that only the free symbols (q, and h0 when not given) remain."""
    expr = derive().integrability
    env = numeric_environment(params, h0)
    return expr.Substitute(env) if env else expr


def _factors(expanded):
    """The factors of an expanded product as Expressions (``[expanded]`` if not a product)."""
    if expanded.get_kind() != ExpressionKind.Mul:
        return [expanded]
    _, factors = expanded.Unapply()
    return [f if isinstance(f, Expression) else Expression(float(f)) for f in factors]


def is_identically_zero(expr, env: "dict | None" = None) -> bool:
    """Exact test that ``expr`` (with the numbers of ``env`` substituted) is the zero function of
    its remaining variables.

    The expression is expanded; a product is identically zero iff one of its factors is (each
    factor is substituted and tested on its own, so a product of tiny nonzero numbers that would
    underflow to 0.0 is not mistaken for zero); any other expression is substituted, expanded and
    compared with ``EqualTo(0)``. For the trigonometric polynomials here, Drake's expanded form of a
    nonzero function is never the zero expression, so the test is exact in both directions.
    """
    env = env or {}
    factors = _factors(expr.Expand())
    if len(factors) > 1:
        return any(is_identically_zero(f, env) for f in factors)
    value = factors[0].Substitute(env).Expand() if env else factors[0]
    return bool(value.EqualTo(0.0))


def _substituted_text(expr, env) -> str:
    """``expr`` with ``env`` substituted, as text; a product whose constants underflow to 0.0 is
    shown factor by factor instead of as a misleading "0"."""
    value = expr.Substitute(env).Expand()
    factors = _factors(expr.Expand())
    if value.EqualTo(0.0) and len(factors) > 1:
        return " * ".join(f"({f.Substitute(env)})" for f in factors)
    return str(value)


@dataclasses.dataclass(frozen=True)
class Classification:
    """What the momentum constraint (4) is for one design and h0 (paper III.C-E).

    Attributes:
        holonomic: eq. (6) vanishes identically in q (exact symbolic test).
        time_invariant: True (scleronomic, h0 = 0), False (rheonomic, h0 != 0 but integrable),
            None when the constraint is nonholonomic (the notion does not apply).
        case: ``"zero_momentum"``, ``"hinge_at_body_com"`` (r = 0, eq. 9), ``"com_on_hinge"``
            (l = 0, eq. 10), ``"both_at_com"`` (r = l = 0, eq. 11) or ``"nonholonomic"``.
        closed_form: ``"eq. (8)"``, ``"eq. (9)"``, ``"eq. (10)"``, ``"eq. (11)"`` or None.
        reason: the paper's reason, in words, with the numbers.
        condition: eq. (6) as text, symbolic (``2 * mu * h0 * r * l * sin(q)`` up to ordering).
        condition_value: eq. (6) with the design's numbers substituted, as text.
    """

    holonomic: bool
    time_invariant: "bool | None"
    case: str
    closed_form: "str | None"
    reason: str
    condition: str
    condition_value: str


def classify(params: TemplateParams, h0: float = 0.0) -> Classification:
    """Classify the momentum constraint of ``params`` with initial angular momentum ``h0``
    [kg m^2/s] (paper III.C table, III.E).

    Holonomy is decided by :func:`is_identically_zero` on the symbolic eq. (6) with the numbers of
    ``params`` and ``h0`` substituted; time invariance by the same test on R = -h0 (no dt term in
    the Pfaffian (4)). Which of h0, r, l vanish (the reason text and the closed form) is read off
    the factors of the same expression.
    """
    dv = derive()
    s = dv.symbols
    h0 = float(h0)
    if not math.isfinite(h0):
        raise DrakeTailError(f"h0 = {h0}: must be a finite number [kg m^2/s]", field="h0")
    env = numeric_environment(params, h0)
    holonomic = is_identically_zero(dv.integrability, env)
    scleronomic = is_identically_zero(dv.R, env)
    r_zero = is_identically_zero(s.r + 0.0, env)
    l_zero = is_identically_zero(s.l + 0.0, env)
    condition = str(dv.integrability)
    value = "0" if holonomic else _substituted_text(dv.integrability, env)
    nums = f"h0 = {h0:g} kg m^2/s, r = {params.r:g} m, l = {params.l:g} m"
    if holonomic and scleronomic:
        reason = ("h0 = 0 (zero initial angular momentum; "
                  f"r = {params.r:g} m, l = {params.l:g} m): R = -h0 = 0, so the Pfaffian "
                  "(4) has no dt term and eq. (6) vanishes for every geometry; (4) integrates to "
                  "eq. (8), a time-invariant (scleronomic) holonomic constraint (III.C.1, III.E)")
        if r_zero or l_zero:
            which = ("r = 0 (hinge at the body CoM)" if r_zero
                     else "l = 0 (appendage CoM on the hinge)")
            reason += (f"; with {which} B = C and eq. (8) reduces to the linear relation "
                       "theta - theta0 = -(M12/M11) (q - q0)")
        return Classification(True, True, "zero_momentum", "eq. (8)", reason, condition, value)
    if holonomic:
        if r_zero and l_zero:
            case, eq, which = ("both_at_com", "eq. (11)",
                               "r = 0 and l = 0 (a reaction wheel hinged at the body CoM, "
                               "\"Elroy's beanie\")")
        elif r_zero:
            case, eq, which = ("hinge_at_body_com", "eq. (9)",
                               "r = 0 (the appendage is hinged at the body CoM)")
        else:
            case, eq, which = ("com_on_hinge", "eq. (10)",
                               "l = 0 (the appendage's CoM is on the hinge, a reaction wheel)")
        reason = (f"h0 != 0 but {which} ({nums}): eq. (6) = 2 mu h0 r l sin q vanishes, so (4) is "
                  f"integrable and gives {eq}; because R = -h0 != 0 the constraint depends on "
                  "time (rheonomic): a steady drift h0/M11 adds to the shape-driven rotation "
                  "(III.C.2, III.E)")
        return Classification(True, False, case, eq, reason, condition, value)
    reason = (f"h0, r and l are all nonzero ({nums}): eq. (6) = {value} does not vanish "
              "identically, so (4) has no integrating factor; the constraint is nonholonomic and "
              "the body angle depends on the path q(t), not only on its end points (III.C, "
              "III.D); time invariance does not apply")
    return Classification(False, None, "nonholonomic", None, reason, condition, value)

