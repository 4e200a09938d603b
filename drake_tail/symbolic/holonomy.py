"""Holonomy of the momentum constraint: symbolic derivation, classification, closed forms, drift
(paper III.A-E and V.C; ERRATA items 1-6).

Everything symbolic is done with :mod:`pydrake.symbolic`:

* :func:`derive` builds the CoM-frame kinetic energy from the template's kinematics (relative
  position of the two CoMs, eq. 1), the Euler-Lagrange equations (eq. 2), the momentum (eq. 3), the
  Pfaffian coefficients P, Q, R (eqs. 4-5) and the integrability expression of eq. (6);
  :func:`verify_derivation` proves each printed (ERRATA-corrected) formula by expanding the
  difference to the exact zero expression.
* :func:`urdf_mass_matrix` converts the URDF MultibodyPlant to ``MultibodyPlant_[Expression]``
  (``ToSymbolic``), evaluates ``CalcMassMatrix`` with symbolic positions (optionally symbolic
  masses, inertias and hinge geometry written into the symbolic context's parameters) and
  eliminates the CoM translation with a Schur complement; :func:`compare_urdf_mass_matrix`
  checks it against the Lagrangian's mass matrix.
* :func:`classify` decides holonomic / scleronomic by exact symbolic zero tests of eq. (6) and of
  R = -h0 with the design's numbers substituted (no float threshold).

The closed forms are plain numpy: eq. (8) in a branch-free, continuous form valid over any sweep
(:func:`body_angle_zero_momentum`), eqs. (9)-(11) (:func:`body_angle_rheonomic`), the drift of
eqs. (20)-(21) (:func:`drift_rate`, :func:`drift_hinge_angle`). :func:`drive_hinge` drives the hinge
of the MultibodyPlant along a prescribed history q(t) (Drake Simulator) to exhibit the path
(in)dependence of III.D; :func:`hold_body` keeps the body at rest to exhibit the drift of V.C.

Units are SI: angles [rad], times [s], inertias [kg m^2], angular momentum h0 [kg m^2/s].
Notation (ERRATA): M11(q) = I0 + I1 + mu (l^2 + r^2 + 2 r l cos q), M12(q) = I1 + mu (l^2 + r l
cos q), M22 = I1 + mu l^2, mu = m0 m1 / (m0 + m1).
"""

import dataclasses
import functools
import math

import numpy as np

from drake_tail.model import dynamics
from drake_tail.model.params import TemplateParams

__all__ = [
    "TemplateSymbols", "Derivation", "derive", "printed_lagrangian", "printed_eom",
    "verify_derivation", "integrability_condition", "is_identically_zero", "Classification",
    "classify", "urdf_mass_matrix", "compare_urdf_mass_matrix", "urdf_mass_matrix_residual",
    "eq8_coefficients", "body_angle_zero_momentum", "body_angle_eq8_principal",
    "body_angle_rheonomic", "body_angle", "NonholonomicError", "drift_rate", "drift_is_monotone",
    "drift_interval", "drift_singular_time", "drift_hinge_angle", "quintic_hinge_trajectory",
    "via_hinge_trajectory", "DriveResult", "drive_hinge", "hold_body", "holonomy_report",
]


class NonholonomicError(ValueError):
    """No closed form: h0, r and l are all nonzero (eq. 7), the body angle is path dependent."""


# ============================================================================= symbolic derivation
@dataclasses.dataclass(frozen=True)
class TemplateSymbols:
    """The :class:`pydrake.symbolic.Variable` s of the derivation (paper III.A notation)."""

    m0: object
    m1: object
    mu: object
    I0: object
    I1: object
    r: object
    l: object
    h0: object
    t: object
    theta: object
    q: object
    thetadot: object
    qdot: object
    thetaddot: object
    qddot: object
    tau: object

    @property
    def positions(self):
        return np.array([self.theta, self.q], dtype=object)

    @property
    def velocities(self):
        return np.array([self.thetadot, self.qdot], dtype=object)

    @property
    def accelerations(self):
        return np.array([self.thetaddot, self.qddot], dtype=object)


@dataclasses.dataclass(frozen=True)
class Derivation:
    """The symbolic results of :func:`derive` (all :class:`pydrake.symbolic.Expression`).

    Attributes:
        symbols: the variables.
        relative_position: the vector from the body CoM to the appendage CoM in the world x-z
            plane, ``-(r [cos th, sin th] + l [cos(th+q), sin(th+q)])`` [m].
        lagrangian: eq. (1), the kinetic energy in the CoM frame [J], derived from
            ``relative_position`` (two-body reduction with mu, ERRATA item 1) and reduced with
            sin^2 + cos^2 = 1; it contains no theta.
        momenta: ``dL/d(thetadot, qdot)`` [kg m^2/s].
        mass_matrix: 2x2 Hessian of L in the velocities [kg m^2].
        eom: the Euler-Lagrange residuals ``d/dt dL/dv - dL/dx - (0, tau)`` (= 0 is eq. 2) [N m].
        momentum: eq. (3), ``dL/dthetadot`` (theta is cyclic) [kg m^2/s].
        P, Q, R: the Pfaffian coefficients of eqs. (4)-(5) (``P dtheta + Q dq + R dt = 0``,
            ``R = -h0``).
        integrability: eq. (6) evaluated and expanded; equals ``2 mu h0 r l sin q`` (ERRATA 6).
    """

    symbols: TemplateSymbols
    relative_position: np.ndarray
    lagrangian: object
    momenta: np.ndarray
    mass_matrix: np.ndarray
    eom: np.ndarray
    momentum: object
    P: object
    Q: object
    R: object
    integrability: object


def _matmul(a, b):
    """``a @ b`` for object arrays of Expressions (numpy's object matmul raises spurious float
    warnings)."""
    a, b = np.asarray(a, dtype=object), np.asarray(b, dtype=object)
    vec_b = b.ndim == 1
    B = b.reshape(-1, 1) if vec_b else b
    A = a.reshape(1, -1) if a.ndim == 1 else a
    out = np.empty((A.shape[0], B.shape[1]), dtype=object)
    for i in range(A.shape[0]):
        for j in range(B.shape[1]):
            total = A[i, 0] * B[0, j]
            for k in range(1, A.shape[1]):
                total = total + A[i, k] * B[k, j]
            out[i, j] = total
    if a.ndim == 1 and vec_b:
        return out[0, 0]
    if a.ndim == 1:
        return out[0]
    if vec_b:
        return out[:, 0]
    return out


def _pythagorean_normal_form(expr, pairs):
    """Rewrite ``expr`` (a polynomial in the sine/cosine variables of ``pairs``) in the unique
    normal form of R[s, c]/(s^2 + c^2 - 1): every ``s^k`` becomes ``s^(k mod 2) (1 - c^2)^(k//2)``.

    Two trigonometric polynomials are equal as functions iff their normal forms expand to the same
    expression, so ``(normal(a) - normal(b)).Expand().EqualTo(0)`` is an exact proof.
    """
    import pydrake.symbolic as sym
    indeterminates = sym.Variables([v for pair in pairs for v in pair])
    sines = {pair[0].get_id(): pair[1] for pair in pairs}
    poly = sym.Polynomial(expr.Expand(), indeterminates)
    result = sym.Expression(0.0)
    for monomial, coefficient in poly.monomial_to_coefficient_map().items():
        term = coefficient
        for var, power in monomial.get_powers().items():
            if var.get_id() in sines:
                cosine = sines[var.get_id()]
                term = term * var ** (power % 2) * (1 - cosine ** 2) ** (power // 2)
            else:
                term = term * var ** power
        result = result + term
    return result.Expand()


@functools.cache
def derive() -> Derivation:
    """Derive eqs. (1)-(6) symbolically with pydrake.symbolic (cached; about 0.1 s).

    Kinematics (paper Fig. 2, x forward, z up, theta nose-up, q relative, q = 0 straight back): the
    hinge is ``r`` behind the body CoM and the appendage CoM ``l`` beyond the hinge, so the
    relative position is ``d = R(th) [(-r, 0) + R(q) (-l, 0)]``. With the system CoM at rest the
    two CoMs move at ``-m1/(m0+m1) d'`` and ``m0/(m0+m1) d'``, whose kinetic energy is
    ``mu |d'|^2 / 2`` (ERRATA 1). ``d' = (dd/d(th, q)) (thetadot, qdot)`` uses the symbolic
    Jacobian; sin/cos of theta and q are replaced by variables (``symbolic.Substitute`` with
    ``SinCos``), reduced with ``s^2 + c^2 = 1`` and turned back into ``sin(q)``, ``cos(q)``.

    The Euler-Lagrange equations use ``d/dt f = (df/dx) xdot + (df/dv) vdot`` (Jacobians), the
    Pfaffian coefficients are ``P = dh/dthetadot``, ``Q = dh/dqdot``, ``R = -h0`` and eq. (6) is
    ``I = P (Q_t - R_q) + Q (R_th - P_t) + R (P_q - Q_th)`` with ``Differentiate``.
    """
    import pydrake.symbolic as sym
    V = sym.Variable
    s = TemplateSymbols(*(V(name) for name in (
        "m0", "m1", "mu", "I0", "I1", "r", "l", "h0", "t", "theta", "q", "thetadot", "qdot",
        "thetaddot", "qddot", "tau")))
    th, q = s.theta, s.q
    x, v, a = s.positions, s.velocities, s.accelerations

    def rot(angle, vec):
        c, sn = sym.cos(angle), sym.sin(angle)
        return np.array([c * vec[0] - sn * vec[1], sn * vec[0] + c * vec[1]], dtype=object)

    zero = sym.Expression(0.0)
    tail_in_body = rot(q, np.array([-s.l + zero, zero], dtype=object))
    d = rot(th, np.array([tail_in_body[0] - s.r, tail_in_body[1]], dtype=object))
    d_dot = _matmul(sym.Jacobian(d, x), v)
    kinetic = (0.5 * s.mu * _matmul(d_dot, d_dot) + 0.5 * s.I0 * s.thetadot ** 2
               + 0.5 * s.I1 * (s.thetadot + s.qdot) ** 2)
    sth, cth, sq, cq = V("sin_theta"), V("cos_theta"), V("sin_q"), V("cos_q")
    trig = sym.Substitute(kinetic, {th: sym.SinCos(sth, cth), q: sym.SinCos(sq, cq)})
    reduced = _pythagorean_normal_form(trig, [(sth, cth), (sq, cq)])
    if reduced.GetVariables().include(sth) or reduced.GetVariables().include(cth):
        raise AssertionError(f"the CoM-frame kinetic energy still depends on theta: {reduced}")
    lagrangian = reduced.Substitute({sq: sym.sin(q), cq: sym.cos(q)}).Expand()

    momenta = sym.Jacobian(np.array([lagrangian]), v)[0]
    mass = sym.Jacobian(momenta, v)
    dLdx = sym.Jacobian(np.array([lagrangian]), x)[0]
    ddt_momenta = [i + j for i, j in zip(_matmul(sym.Jacobian(momenta, x), v), _matmul(mass, a))]
    eom = np.array([(ddt_momenta[i] - dLdx[i] - (s.tau if i == 1 else 0.0)).Expand()
                    for i in range(2)], dtype=object)

    momentum = momenta[0].Expand()
    P = momentum.Differentiate(s.thetadot).Expand()
    Q = momentum.Differentiate(s.qdot).Expand()
    R = -s.h0 + zero
    t = s.t
    integrability = (P * (Q.Differentiate(t) - R.Differentiate(q))
                     + Q * (R.Differentiate(th) - P.Differentiate(t))
                     + R * (P.Differentiate(q) - Q.Differentiate(th))).Expand()
    return Derivation(symbols=s, relative_position=d, lagrangian=lagrangian, momenta=momenta,
                      mass_matrix=mass, eom=eom, momentum=momentum, P=P, Q=Q, R=R,
                      integrability=integrability)


def printed_lagrangian(s: TemplateSymbols):
    """Eq. (1) exactly as printed, as an Expression in the variables ``s``."""
    import pydrake.symbolic as sym
    cq = sym.cos(s.q)
    return (0.5 * s.mu * ((s.l ** 2 + s.r ** 2 + 2 * s.r * s.l * cq) * s.thetadot ** 2
                          + s.l ** 2 * s.qdot ** 2
                          + 2 * (s.l ** 2 + s.r * s.l * cq) * s.qdot * s.thetadot)
            + 0.5 * s.I0 * s.thetadot ** 2
            + 0.5 * s.I1 * (s.thetadot ** 2 + s.qdot ** 2 + 2 * s.qdot * s.thetadot))


def _printed_matrix(s: TemplateSymbols):
    import pydrake.symbolic as sym
    cq = sym.cos(s.q)
    m11 = s.I0 + s.I1 + s.mu * (s.l ** 2 + s.r ** 2 + 2 * s.r * s.l * cq)
    m12 = s.I1 + s.mu * (s.l ** 2 + s.r * s.l * cq)
    m22 = s.I1 + s.mu * s.l ** 2
    return m11, m12, m22


def printed_eom(s: TemplateSymbols) -> np.ndarray:
    """Eq. (2) as corrected by ERRATA item 2, as residuals (lhs - rhs):
    ``M11 thetaddot + M12 qddot - mu r l sin q qdot^2 - 2 mu r l sin q qdot thetadot`` and
    ``M12 thetaddot + M22 qddot + mu r l sin q thetadot^2 - tau``."""
    import pydrake.symbolic as sym
    m11, m12, m22 = _printed_matrix(s)
    k = s.mu * s.r * s.l * sym.sin(s.q)
    return np.array([
        m11 * s.thetaddot + m12 * s.qddot - k * s.qdot ** 2 - 2 * k * s.qdot * s.thetadot,
        m12 * s.thetaddot + m22 * s.qddot + k * s.thetadot ** 2 - s.tau], dtype=object)


def _exactly_equal(a, b) -> bool:
    return bool((a - b).Expand().EqualTo(0.0))


def verify_derivation() -> dict:
    """Prove the paper's printed formulas against :func:`derive`, each by
    ``(derived - printed).Expand().EqualTo(0)`` (an exact symbolic identity, no sampling).

    Returns ``{name: bool}`` for: ``effective_mass`` (ERRATA 1: m0 m1^2 + m1 m0^2 =
    mu (m0 + m1)^2 with mu = m0 m1 / (m0 + m1), checked multiplied out), ``lagrangian_eq1``,
    ``eom_eq2`` (ERRATA 2), ``momentum_eq3``, ``pfaffian_eq4`` (P, Q are M11, M12 and
    P thetadot + Q qdot = h), ``integrability_eq6`` (= 2 mu h0 r l sin q, ERRATA 6).
    """
    import pydrake.symbolic as sym
    dv = derive()
    s = dv.symbols
    m11, m12, _ = _printed_matrix(s)
    eom = printed_eom(s)
    return {
        "effective_mass": _exactly_equal(s.m0 * s.m1 ** 2 + s.m1 * s.m0 ** 2,
                                         (s.m0 * s.m1) * (s.m0 + s.m1)),
        "lagrangian_eq1": _exactly_equal(dv.lagrangian, printed_lagrangian(s)),
        "eom_eq2": all(_exactly_equal(dv.eom[i], eom[i]) for i in range(2)),
        "momentum_eq3": _exactly_equal(dv.momentum, m11 * s.thetadot + m12 * s.qdot),
        "pfaffian_eq4": (_exactly_equal(dv.P, m11) and _exactly_equal(dv.Q, m12)
                         and _exactly_equal(dv.P * s.thetadot + dv.Q * s.qdot, dv.momentum)),
        "integrability_eq6": _exactly_equal(
            dv.integrability, 2 * s.mu * s.h0 * s.r * s.l * sym.sin(s.q)),
    }


def _numeric_environment(params: "TemplateParams | None", h0) -> dict:
    s = derive().symbols
    env = {}
    if params is not None:
        env.update({s.mu: float(params.mu), s.I0: float(params.I0), s.I1: float(params.I1),
                    s.r: float(params.r), s.l: float(params.l), s.m0: float(params.m0),
                    s.m1: float(params.m1)})
    if h0 is not None:
        env[s.h0] = float(h0)
    return env


def integrability_condition(params: "TemplateParams | None" = None, h0: "float | None" = None):
    """The integrability expression of eq. (6), ``2 mu h0 r l sin q`` (ERRATA 6), as a symbolic
    Expression; with ``params`` and/or ``h0`` [kg m^2/s] given, their numbers are substituted so
    that only the free symbols (q, and h0 when not given) remain."""
    expr = derive().integrability
    env = _numeric_environment(params, h0)
    return expr.Substitute(env) if env else expr


def _factors(expanded):
    """The factors of an expanded product as Expressions (``[expanded]`` if not a product)."""
    from pydrake.symbolic import Expression, ExpressionKind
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


# ================================================================================== classification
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
        raise ValueError(f"h0 = {h0}: must be a finite number [kg m^2/s]")
    env = _numeric_environment(params, h0)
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


# ================================================================= mass matrix from the URDF plant
def urdf_mass_matrix(params: "TemplateParams | None" = None):
    """The CoM-frame 2x2 mass matrix in (theta, q) of the URDF MultibodyPlant, symbolic.

    The plant of :func:`drake_tail.drake.plant.make_plant` (no gravity) is converted with
    ``plant.ToSymbolic()``; ``CalcMassMatrix`` is evaluated on a symbolic context whose positions
    ``[x, z, theta, q]`` are Variables. The CoM translation is eliminated by the Schur complement
    over the translational block: ``M_rr - M_rt M_tt^-1 M_tr`` (the reduced kinetic energy when the
    translational momentum is zero, i.e. in the CoM frame).

    Args:
        params: a design, whose numbers stay in the model (symbolic theta and q only). ``None``:
            the tail URDF with *symbolic* m0, m1, I0, I1, r, l written into the symbolic context's
            parameters (``SetSpatialInertiaInBodyFrame`` of both bodies and
            ``SetPoseInParentFrame`` of the hinge's parent frame). The result is then a rational
            expression in the masses.

    Returns:
        ``(M, variables)``: a 2x2 object array of Expressions [kg m^2] and a dict name -> Variable
        (``theta``, ``q``, ``x``, ``z``, and ``m0 m1 I0 I1 r l`` when symbolic).
    """
    import pydrake.symbolic as sym
    from pydrake.math import RigidTransform_
    from pydrake.multibody.tree import RotationalInertia_, SpatialInertia_

    from drake_tail.drake import plant as models

    Expr = sym.Expression
    base = params if params is not None else TemplateParams.tail()
    plant, model, _ = models.make_plant(base, gravity=False)
    splant = plant.ToSymbolic()
    context = splant.CreateDefaultContext()
    variables = {name: sym.Variable(name) for name in ("x", "z", "theta", "q")}
    if params is None:
        for name in ("m0", "m1", "I0", "I1", "r", "l"):
            variables[name] = sym.Variable(name)
        vs = {k: Expr(v) for k, v in variables.items()}
        zero = Expr(0.0)

        def inertia(mass, com_x, moment):
            return SpatialInertia_[Expr].MakeFromCentralInertia(
                mass, np.array([com_x, zero, zero], dtype=object),
                RotationalInertia_[Expr](moment, moment, moment))

        splant.get_body(model.body.index()).SetSpatialInertiaInBodyFrame(
            context, inertia(vs["m0"], zero, vs["I0"]))
        splant.get_body(model.appendage_body.index()).SetSpatialInertiaInBodyFrame(
            context, inertia(vs["m1"], -vs["l"], vs["I1"]))
        frame = splant.get_joint(model.hinge_joint.index()).frame_on_parent()
        X = frame.GetPoseInParentFrame(context)
        frame.SetPoseInParentFrame(context, RigidTransform_[Expr](
            X.rotation(), np.array([-vs["r"], zero, zero], dtype=object)))
    idx = model.state_indices()[:4]
    positions = np.array([Expr(0.0)] * splant.num_positions(), dtype=object)
    for i, name in zip(idx, ("x", "z", "theta", "q")):
        positions[i] = Expr(variables[name])
    splant.SetPositions(context, positions)
    M = splant.CalcMassMatrix(context)
    iv = np.array([model.base_joint.velocity_start(), model.base_joint.velocity_start() + 1])
    ir = np.array([model.base_joint.velocity_start() + 2, model.hinge_joint.velocity_start()])
    Mtt, Mtr, Mrr = M[np.ix_(iv, iv)], M[np.ix_(iv, ir)], M[np.ix_(ir, ir)]
    det = Mtt[0, 0] * Mtt[1, 1] - Mtt[0, 1] * Mtt[1, 0]
    Mtt_inv = np.array([[Mtt[1, 1] / det, -Mtt[0, 1] / det],
                        [-Mtt[1, 0] / det, Mtt[0, 0] / det]], dtype=object)
    correction = _matmul(_matmul(Mtr.T, Mtt_inv), Mtr)
    reduced = np.array([[Mrr[i, j] - correction[i, j] for j in range(2)] for i in range(2)],
                       dtype=object)
    return reduced, variables


def compare_urdf_mass_matrix(params: "TemplateParams | None" = None, *, samples: int = 20,
                             seed: int = 0) -> float:
    """Max relative difference between :func:`urdf_mass_matrix` and the Lagrangian's mass matrix
    (eq. 1, :attr:`Derivation.mass_matrix`), evaluated with ``pydrake.symbolic.Evaluate`` at
    ``samples`` seeded random points.

    Drake's simplifier cannot prove the trigonometric identities involved (and the plant's
    joint-axis rotation carries 6e-17 float residues of cos(pi/2)), so this is a sampled check:
    theta, q uniform in [-2 pi, 2 pi] and, for ``params=None``, random parameters (m0 in [1, 100],
    m1 in [0.1, 10], I0 in [0.1, 5], I1 in [0, 1], r and l in [0, 1]). Returns
    ``max |M_urdf - M_eq1| / max |M_eq1|`` over the samples (about 1e-16 when they agree).
    """
    import pydrake.symbolic as sym
    M_urdf, var = urdf_mass_matrix(params)
    dv = derive()
    s = dv.symbols
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(samples):
        th, q = rng.uniform(-2 * math.pi, 2 * math.pi, 2)
        if params is None:
            p = TemplateParams.tail(m0=rng.uniform(1, 100), m1=rng.uniform(0.1, 10),
                                    I0=rng.uniform(0.1, 5), I1=rng.uniform(0, 1),
                                    r=rng.uniform(0, 1), l=rng.uniform(0, 1))
            env_u = {var[k]: getattr(p, k) for k in ("m0", "m1", "I0", "I1", "r", "l")}
        else:
            p, env_u = params, {}
        env_u.update({var["theta"]: th, var["q"]: q, var["x"]: 0.3, var["z"]: -0.2})
        Mu = sym.Evaluate(M_urdf, env_u)
        env_l = _numeric_environment(p, None)
        env_l[s.q] = q
        Ml = sym.Evaluate(dv.mass_matrix, env_l)
        worst = max(worst, float(np.max(np.abs(Mu - Ml)) / np.max(np.abs(Ml))))
    return worst


def urdf_mass_matrix_residual(params: TemplateParams) -> float:
    """A check of :func:`urdf_mass_matrix` for *all* (theta, q), not only samples: sin/cos of theta
    and q are replaced by variables (``Substitute`` with ``SinCos``), both matrices are brought to
    the normal form modulo s^2 + c^2 = 1 and the largest coefficient of the difference is returned
    (relative to max |M|). Exact arithmetic would give 0; the plant's float residues (the 6e-17 of
    cos(pi/2) in the planar joint's axis rotation) leave ~1e-16."""
    import pydrake.symbolic as sym
    M_urdf, var = urdf_mass_matrix(params)
    dv = derive()
    s = dv.symbols
    env = _numeric_environment(params, None)
    sth, cth, sq, cq = (sym.Variable(n) for n in ("s_theta", "c_theta", "s_q", "c_q"))
    worst, scale = 0.0, 0.0
    for i in range(2):
        for j in range(2):
            a = sym.Substitute(M_urdf[i, j], {var["theta"]: sym.SinCos(sth, cth),
                                               var["q"]: sym.SinCos(sq, cq)})
            b = sym.Substitute(dv.mass_matrix[i, j].Substitute(env), {s.q: sym.SinCos(sq, cq)})
            diff = _pythagorean_normal_form(a - b, [(sth, cth), (sq, cq)])
            poly = sym.Polynomial(diff, sym.Variables([sth, cth, sq, cq]))
            for coefficient in poly.monomial_to_coefficient_map().values():
                worst = max(worst, abs(coefficient.Evaluate()))
            scale = max(scale, abs(b.Substitute({sq: 0.0, cq: 1.0}).Evaluate()))
    return worst / scale


# ==================================================================================== closed forms
def eq8_coefficients(params: TemplateParams):
    """``(A, B, C)`` of eq. (8) [kg m^2]: A = I1 + mu l^2 - I0 - mu r^2,
    B = I0 + I1 + mu (l - r)^2, C = sqrt((I0 + I1 + mu l^2 + mu r^2)^2 - (2 mu r l)^2).
    C >= B > 0 with C = B exactly when r l = 0 (then eq. 8 is linear in q).

    ``params`` is any object with attributes ``mu, I0, I1, r, l`` (a :class:`TemplateParams`,
    or numpy arrays of many designs, which broadcast: e.g. a ``types.SimpleNamespace``)."""
    mu, I0, I1, r, l = params.mu, params.I0, params.I1, params.r, params.l
    a = I0 + I1 + mu * (l ** 2 + r ** 2)
    b = 2 * mu * r * l
    A = I1 + mu * l ** 2 - I0 - mu * r ** 2
    B = I0 + I1 + mu * (l - r) ** 2
    C = np.sqrt(B * (a + b))  # = sqrt(a^2 - b^2), since a - b = B
    return A, B, C


def _eq8_periodic_part(params, q):
    """G(q) = atan2((C - B) sin q, (C + B) + (C - B) cos q), smooth and 2 pi periodic."""
    mu, r, l = params.mu, params.r, params.l
    A, B, C = eq8_coefficients(params)
    b = 2 * mu * r * l
    c_minus_b = 2 * b * B / (C + B)  # C - B without cancellation (C^2 - B^2 = 2 b B)
    q = np.asarray(q, dtype=float)
    return np.arctan2(c_minus_b * np.sin(q), (C + B) + c_minus_b * np.cos(q))


def body_angle_zero_momentum(params: TemplateParams, q, q0=0.0, theta0=0.0):
    """Body angle theta(q) [rad] for h0 = 0, eq. (8), continuous over any sweep (any geometry).

    Eq. (8) integrates dtheta/dq = -M12/M11 = -1/2 - (A/2)/(a + b cos q) (a = I0 + I1 + mu (l^2 +
    r^2), b = 2 mu r l). Its ``atan((B/C) tan(q/2))`` jumps by pi at every q = pi (mod 2 pi), so
    the printed form is only right while the sweep stays inside (-pi, pi). With k = B/C,
    ``atan(k tan(q/2)) = q/2 - G(q)``, ``G(q) = atan2((1 - k) sin q, (1 + k) + (1 - k) cos q)``
    (the second argument is > 0, so G is smooth and periodic), which gives the continuous form

        theta = theta0 - (1 + A/C) (q - q0) / 2 + (A/C) (G(q) - G(q0)).

    For r = 0 or l = 0 (C = B, G = 0) it is the linear relation theta - theta0 =
    -(M12/M11) (q - q0) of eqs. (9)-(11) with h0 = 0.

    Args:
        params: the design: any object with attributes ``mu, I0, I1, r, l`` (see
            :func:`eq8_coefficients`); numpy arrays of many designs broadcast against ``q``.
        q: hinge angle(s) [rad] (array allowed, unwrapped: 4 pi is two turns).
        q0, theta0: the initial hinge and body angles [rad] (arrays broadcast).
    """
    A, _, C = eq8_coefficients(params)
    q = np.asarray(q, dtype=float)
    theta = (theta0 - 0.5 * (1 + A / C) * (q - q0)
             + (A / C) * (_eq8_periodic_part(params, q) - _eq8_periodic_part(params, q0)))
    return theta if theta.ndim else float(theta)


def body_angle_eq8_principal(params: TemplateParams, q, q0=0.0, theta0=0.0):
    """Eq. (8) literally as printed (principal ``arctan``), right only while q and q0 stay in
    (-pi, pi); kept to show why :func:`body_angle_zero_momentum` unwraps it."""
    A, B, C = eq8_coefficients(params)
    q = np.asarray(q, dtype=float)
    theta = (theta0 - 0.5 * (q - q0) - (A / C) * np.arctan((B / C) * np.tan(q / 2))
             + (A / C) * np.arctan((B / C) * np.tan(q0 / 2)))
    return theta if theta.ndim else float(theta)


def body_angle_rheonomic(params: TemplateParams, q, t, h0, q0=0.0, theta0=0.0, t0=0.0):
    """Body angle theta(t) [rad] given the hinge angle q(t) [rad] at time t [s] for the integrable
    geometries r l = 0, any h0 [kg m^2/s]: eqs. (9) (r = 0), (10) (l = 0), (11) (r = l = 0), all

        M11 (theta - theta0) + M12 (q - q0) = h0 (t - t0)

    with the constants M11 = I0 + I1 + mu (l^2 + r^2), M12 = I1 + mu l^2.

    Raises:
        NonholonomicError: r and l are both nonzero (M11, M12 depend on q: use eq. 8 when
            h0 = 0; there is no closed form when h0 != 0).
    """
    if params.r != 0.0 and params.l != 0.0:
        raise NonholonomicError(
            f"eqs. (9)-(11) need r = 0 or l = 0 (r = {params.r:g} m, l = {params.l:g} m)")
    m11 = params.I0 + params.I1 + params.mu * (params.l ** 2 + params.r ** 2)
    m12 = params.I1 + params.mu * params.l ** 2
    q, t = np.asarray(q, dtype=float), np.asarray(t, dtype=float)
    theta = theta0 + (h0 * (t - t0) - m12 * (q - q0)) / m11
    return theta if theta.ndim else float(theta)


def body_angle(params: TemplateParams, q, *, h0=0.0, t=None, q0=0.0, theta0=0.0, t0=0.0):
    """The closed-form body angle [rad] wherever the constraint is holonomic (III.C):
    eq. (8) for h0 = 0 (``t`` unused), eqs. (9)-(11) for h0 != 0 and r l = 0 (``t`` [s] needed).

    Raises:
        NonholonomicError: h0, r, l all nonzero (path dependent, no closed form).
        ValueError: h0 != 0 without ``t``.
    """
    if h0 == 0.0:
        return body_angle_zero_momentum(params, q, q0=q0, theta0=theta0)
    if params.r != 0.0 and params.l != 0.0:
        raise NonholonomicError(
            f"h0 = {h0:g}, r = {params.r:g}, l = {params.l:g} are all nonzero: the constraint is "
            "nonholonomic and the body angle depends on the path q(t) (use drive_hinge)")
    if t is None:
        raise ValueError("h0 != 0: the constraint is rheonomic, the body angle needs the time t")
    return body_angle_rheonomic(params, q, t, h0, q0=q0, theta0=theta0, t0=t0)


# =========================================================================================== drift
def drift_rate(params: TemplateParams, q, h0):
    """Hinge rate [rad/s] that keeps the body at rest, eq. (20): qdot = h0 / (I1 + mu l^2 +
    mu r l cos q) = h0 / M12(q); +-inf where M12(q) = 0 (only when I1 + mu l^2 < mu r l)."""
    with np.errstate(divide="ignore"):
        return h0 / params.M12(np.asarray(q, dtype=float))


def drift_is_monotone(params: TemplateParams) -> bool:
    """True when the left side of eq. (21), f(q) = (I1 + mu l^2) q + mu r l sin q (f' = M12), is
    strictly increasing: I1 + mu l^2 >= mu r l. (At equality M12 touches 0 at q = pi: q passes it
    with an instantaneously infinite rate, f stays invertible.)"""
    return params.M22 >= params.mu * params.r * params.l


def _drift_f(params, q):
    return params.M22 * q + params.mu * params.r * params.l * np.sin(q)


def drift_interval(params: TemplateParams, q0=0.0):
    """The hinge interval [rad] around ``q0`` on which M12 keeps its sign, i.e. that the held-body
    drift of eq. (21) can reach: ``(-inf, inf)`` when :func:`drift_is_monotone`, else bounded by
    consecutive zeros of M12 (cos q = -(I1 + mu l^2)/(mu r l), ERRATA 4).

    Raises:
        ValueError: M12(q0) = 0 (the body cannot be held at rest there).
    """
    if drift_is_monotone(params):
        return -math.inf, math.inf
    q_star = math.acos(-params.M22 / (params.mu * params.r * params.l))  # in (pi/2, pi)
    k = round(q0 / (2 * math.pi))
    w = q0 - 2 * math.pi * k
    c = 2 * math.pi * k
    if abs(w) < q_star:
        return c - q_star, c + q_star
    if abs(w) == q_star:
        raise ValueError(f"q0 = {q0:g} rad: M12(q0) = 0, the drift rate h0/M12 is infinite")
    if w > 0:
        return c + q_star, c + 2 * math.pi - q_star
    return c - 2 * math.pi + q_star, c - q_star


def drift_singular_time(params: TemplateParams, h0, q0=0.0, t0=0.0) -> float:
    """The time [s] at which the held-body drift reaches M12(q) = 0 (qdot -> infinity, the body can
    no longer be held at rest); ``inf`` when the drift is monotone or h0 = 0."""
    lo, hi = drift_interval(params, q0)
    if h0 == 0.0 or not math.isfinite(lo):
        return math.inf
    direction = np.sign(h0 / params.M12(q0))
    q_end = hi if direction > 0 else lo
    return t0 + float(_drift_f(params, q_end) - _drift_f(params, q0)) / h0


def drift_hinge_angle(params: TemplateParams, t, h0, q0=0.0, t0=0.0):
    """Hinge angle q(t) [rad] while the body is held at rest, the implicit eq. (21):

        (I1 + mu l^2) q + mu r l sin q = (I1 + mu l^2) q0 + mu r l sin q0 + h0 (t - t0)

    solved with scipy's ``brentq`` (xtol 1e-14) on a bracket where the left side f(q) is monotone:
    ``[(y - mu r l)/M22, (y + mu r l)/M22]`` when :func:`drift_is_monotone` (then one root for every
    t), else the :func:`drift_interval` around q0. In the non-monotone case (I1 + mu l^2 < mu r l)
    M12 vanishes at the interval's ends, the held-body drift reaches it at
    :func:`drift_singular_time` with an infinite hinge rate and cannot continue: times beyond it
    (either direction) give NaN.

    Args:
        t: time(s) [s] (array allowed). h0: angular momentum [kg m^2/s]. q0, t0: start [rad], [s].
    """
    from scipy.optimize import brentq
    t_arr = np.asarray(t, dtype=float)
    f0 = float(_drift_f(params, q0))
    k = params.mu * params.r * params.l
    monotone = drift_is_monotone(params)
    if not monotone:
        lo, hi = drift_interval(params, q0)
        f_lo, f_hi = float(_drift_f(params, lo)), float(_drift_f(params, hi))
        f_min, f_max = min(f_lo, f_hi), max(f_lo, f_hi)

    def solve(ti):
        y = f0 + h0 * (ti - t0)
        if k == 0.0:
            return y / params.M22
        if monotone:
            a, b = (y - k) / params.M22, (y + k) / params.M22
        else:
            if not (f_min <= y <= f_max):
                return math.nan
            a, b = lo, hi
        ga, gb = float(_drift_f(params, a)) - y, float(_drift_f(params, b)) - y
        if ga == 0.0:
            return a
        if gb == 0.0:
            return b
        return brentq(lambda x: float(_drift_f(params, x)) - y, a, b, xtol=1e-14,
                      rtol=4 * np.finfo(float).eps, maxiter=200)

    out = np.vectorize(solve, otypes=[float])(t_arr)
    return out if out.ndim else float(out)


# ============================================================ hinge histories on the plant (III.D)
def _quintic_polynomial(q_start, q_end, duration):
    from pydrake.polynomial import Polynomial
    T, dq = float(duration), float(q_end) - float(q_start)
    return Polynomial(np.array([float(q_start), 0.0, 0.0, 10 * dq / T ** 3, -15 * dq / T ** 4,
                                6 * dq / T ** 5]))


def quintic_hinge_trajectory(q_start, q_end, duration):
    """Rest-to-rest quintic q(t) [rad] from ``q_start`` to ``q_end`` over ``duration`` [s]
    (zero rate and acceleration at both ends, as the paper's plans in V.A), a Drake
    PiecewisePolynomial on [0, duration]."""
    from pydrake.trajectories import PiecewisePolynomial
    if not duration > 0:
        raise ValueError(f"duration = {duration}: accepted range > 0 s")
    return PiecewisePolynomial([_quintic_polynomial(q_start, q_end, duration)], [0.0, duration])


def via_hinge_trajectory(q_start, q_via, q_end, duration):
    """Two rest-to-rest quintics ``q_start -> q_via -> q_end``, each ``duration/2`` [s]: the same
    end points and duration as :func:`quintic_hinge_trajectory` but another history (a detour that
    overshoots when q_via lies beyond q_end)."""
    from pydrake.trajectories import PiecewisePolynomial
    if not duration > 0:
        raise ValueError(f"duration = {duration}: accepted range > 0 s")
    half = duration / 2
    return PiecewisePolynomial([_quintic_polynomial(q_start, q_via, half),
                                _quintic_polynomial(q_via, q_end, half)], [0.0, half, duration])


@dataclasses.dataclass
class DriveResult:
    """Samples of a plant simulation (:func:`drive_hinge`, :func:`hold_body`).

    Attributes:
        t, theta, q, thetadot, qdot: samples [s], [rad], [rad], [rad/s], [rad/s].
        h: angular momentum about the system CoM from Drake's spatial momentum [kg m^2/s].
        q_error: max |q - q_desired| over the samples [rad] (:func:`drive_hinge`; NaN otherwise).
    """

    t: np.ndarray
    theta: np.ndarray
    q: np.ndarray
    thetadot: np.ndarray
    qdot: np.ndarray
    h: np.ndarray
    q_error: float = math.nan

    @property
    def theta_final(self) -> float:
        return float(self.theta[-1])

    @property
    def body_rotation(self) -> float:
        """theta_end - theta_start [rad]."""
        return float(self.theta[-1] - self.theta[0])


def _controller_class():
    from pydrake.systems.framework import BasicVector, LeafSystem

    class _TemplateController(LeafSystem):
        """Hinge torque from the plant state by a law ``law(t, theta, q, thetadot, qdot)``."""

        def __init__(self, n_state, indices, law):
            LeafSystem.__init__(self)
            self._idx = indices
            self._law = law
            self.DeclareVectorInputPort("plant_state", BasicVector(n_state))
            self.DeclareVectorOutputPort("hinge_torque", BasicVector(1), self._calc)

        def _calc(self, context, output):
            x = self.get_input_port(0).Eval(context)
            _, _, th, q, _, _, thd, qd = x[self._idx]
            output.SetAtIndex(0, self._law(context.get_time(), th, q, thd, qd))

    return _TemplateController


def _simulate(params, law, *, theta0, q0, qdot0, h0, sample_times, accuracy, gravity):
    from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
    from pydrake.systems.framework import DiagramBuilder

    from drake_tail.drake import plant as models
    builder = DiagramBuilder()
    plant, model, _ = models.make_plant(params, gravity=gravity, builder=builder)
    controller = builder.AddSystem(_controller_class()(plant.num_multibody_states(),
                                                       model.state_indices(), law))
    builder.Connect(plant.get_state_output_port(), controller.get_input_port(0))
    builder.Connect(controller.get_output_port(0), plant.get_actuation_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    integrator = ResetIntegratorFromFlags(simulator, "runge_kutta5", 0.01)
    integrator.set_target_accuracy(accuracy)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    model.set_state_with_momentum(plant_context, theta=theta0, q=q0, qdot=qdot0, h0=h0)
    simulator.Initialize()
    rows = []
    for ts in sample_times:
        if ts > context.get_time():
            simulator.AdvanceTo(float(ts))
        rows.append((context.get_time(), model.body_angle(plant_context),
                     model.hinge_angle(plant_context), model.body_rate(plant_context),
                     model.hinge_rate(plant_context), model.angular_momentum(plant_context)))
    cols = np.array(rows).T
    return DriveResult(*cols)


def drive_hinge(params: TemplateParams, trajectory, *, h0=0.0, theta0=0.0, sample_times=None,
                kp=400.0, kd=40.0, accuracy=1e-10, gravity=False) -> DriveResult:
    """Drive the hinge of the MultibodyPlant along ``trajectory`` q(t) and record the body angle.

    The plant is :func:`drake_tail.drake.plant.make_plant` in a Drake Diagram with a LeafSystem that
    applies the computed torque of the Routhian reduced dynamics (eqs. 16-17, ERRATA 3),
    ``tau = D(q) (qddot_d + kd (qdot_d - qdot) + kp (q_d - q)) + C(q, qdot) qdot + G(q, h0^2)``
    (:func:`drake_tail.model.dynamics.hinge_angle_inverse_dynamics`, with h evaluated from the measured
    state by eq. 3), so the hinge follows q(t) essentially exactly and the body does whatever
    conservation of momentum makes it do. The initial state is q(0), qdot(0) of the trajectory and
    the thetadot that gives momentum ``h0``. Integrated with Drake's RK5 at ``accuracy``.

    Args:
        params: the design. trajectory: a Drake trajectory (e.g. a PiecewisePolynomial) with
            ``value``, ``derivative``, ``start_time``, ``end_time``. h0: [kg m^2/s].
        theta0: initial body angle [rad]. sample_times: where to sample [s] (default: start, end).
        kp, kd: PD gains [1/s^2], [1/s] correcting integration drift. gravity: Drake's gravity on
            the plant (it only moves the CoM; the relative motion is unchanged).

    Returns:
        :class:`DriveResult`; ``body_rotation`` is theta_end - theta_start.
    """
    t_start, t_end = trajectory.start_time(), trajectory.end_time()
    if sample_times is None:
        sample_times = [t_start, t_end]
    vel, acc = trajectory.derivative(1), trajectory.derivative(2)

    def law(t, th, q, thd, qd):
        qd_des = float(vel.value(t)[0, 0])
        qdd = (float(acc.value(t)[0, 0]) + kd * (qd_des - qd)
               + kp * (float(trajectory.value(t)[0, 0]) - q))
        h = float(dynamics.angular_momentum(params, q, thd, qd))
        return float(dynamics.hinge_angle_inverse_dynamics(params, q, qd, qdd, h))

    result = _simulate(params, law, theta0=theta0, q0=float(trajectory.value(t_start)[0, 0]),
                       qdot0=float(vel.value(t_start)[0, 0]), h0=h0, sample_times=sample_times,
                       accuracy=accuracy, gravity=gravity)
    desired = np.array([float(trajectory.value(t)[0, 0]) for t in result.t])
    result.q_error = float(np.max(np.abs(result.q - desired)))
    return result


def hold_body(params: TemplateParams, *, h0, duration, q0=0.0, theta0=0.0, sample_times=None,
              kp=400.0, kd=40.0, accuracy=1e-10, gravity=False) -> DriveResult:
    """Hold the body at rest on the MultibodyPlant while it carries momentum ``h0`` [kg m^2/s]:
    the hinge then drifts as eqs. (20)-(21) say (paper V.C).

    A LeafSystem applies the body-angle computed torque of eq. (18)-(19) (ERRATA 4),
    ``tau = D*(q) thetaddot_c + C*(q, qdot, thetadot)``, ``thetaddot_c = kp (theta0 - theta) -
    kd thetadot`` (:func:`drake_tail.model.dynamics.body_angle_inverse_dynamics`), starting at rest with
    qdot = h0/M12(q0). Only meaningful while M12(q) != 0 (see :func:`drift_singular_time`).
    """
    def law(t, th, q, thd, qd):
        thdd = kp * (theta0 - th) - kd * thd
        return float(dynamics.body_angle_inverse_dynamics(params, q, thd, qd, thdd))

    if sample_times is None:
        sample_times = [0.0, duration]
    return _simulate(params, law, theta0=theta0, q0=q0, qdot0=float(drift_rate(params, q0, h0)),
                     h0=h0, sample_times=sample_times, accuracy=accuracy, gravity=gravity)


# ========================================================================================== report
def holonomy_report(params: TemplateParams, h0: float = 0.0, q_from: "float | None" = None,
                    q_to: "float | None" = None) -> dict:
    """The ``drake-tail holonomy`` result as a JSON-ready dict.

    Args:
        params: the design. h0: initial angular momentum [kg m^2/s].
        q_from, q_to: optional hinge sweep [rad] (unwrapped; both or neither).

    Returns:
        ``parameters`` (the design, mu [kg] and h0), ``condition`` (eq. 6, symbolic text),
        ``condition_value`` (with the numbers), ``holonomic``, ``time_invariant`` (None when
        nonholonomic), ``constraint`` (words), ``case``, ``closed_form``, ``reason``; with a sweep
        also ``q_from``/``q_to`` [rad], ``body_rotation`` [rad] (theta_end - theta_start by eq. 8
        when h0 = 0, else None) and, when None, ``body_rotation_note``; for h0 != 0 holonomic
        also ``body_rotation_shape_part`` [rad] (-M12 dq / M11) and ``body_drift_rate`` [rad/s]
        (h0 / M11), whose sum over the elapsed time gives the rotation (eqs. 9-11).
    """
    if (q_from is None) != (q_to is None):
        raise ValueError("q_from and q_to go together (both or neither)")
    cls = classify(params, h0)
    parameters = params.as_dict()
    parameters.update(mu=params.mu, h0=float(h0))
    if cls.holonomic:
        constraint = "holonomic, " + ("scleronomic (time invariant)" if cls.time_invariant
                                      else "rheonomic (time varying)")
    else:
        constraint = "nonholonomic"
    report = {
        "parameters": parameters,
        "condition": cls.condition,
        "condition_value": cls.condition_value,
        "holonomic": cls.holonomic,
        "time_invariant": cls.time_invariant,
        "constraint": constraint,
        "case": cls.case,
        "closed_form": cls.closed_form,
        "reason": cls.reason,
    }
    if q_from is None:
        return report
    q_from, q_to = float(q_from), float(q_to)
    report.update(q_from=q_from, q_to=q_to)
    if cls.time_invariant:
        report["body_rotation"] = float(body_angle_zero_momentum(params, q_to, q0=q_from))
    elif cls.holonomic:
        m11 = params.I0 + params.I1 + params.mu * (params.l ** 2 + params.r ** 2)
        m12 = params.I1 + params.mu * params.l ** 2
        shape = -m12 * (q_to - q_from) / m11
        rate = float(h0) / m11
        report["body_rotation"] = None
        report["body_rotation_shape_part"] = shape
        report["body_drift_rate"] = rate
        report["body_rotation_note"] = (
            f"h0 != 0: the constraint is holonomic but rheonomic ({cls.closed_form}), "
            f"theta_end - theta_start = (h0 dt - M12 dq) / M11 = {shape:.6g} rad + "
            f"{rate:.6g} rad/s * dt depends on the elapsed time dt of the sweep, which is not "
            "given")
    else:
        report["body_rotation"] = None
        report["body_rotation_note"] = (
            "nonholonomic (h0, r, l all nonzero): theta_end - theta_start depends on the whole "
            "hinge history q(t) (its path and timing), not only on q_from and q_to (III.D); "
            "simulate a history with drake_tail.symbolic.holonomy.drive_hinge")
    return report
