"""Symbolic derivation of the template's equations with pydrake.symbolic (paper III.A-B;
docs/errata.md items 1, 2 and 6).

:func:`derive` builds the CoM-frame kinetic energy from the template's kinematics (relative
position of the two CoMs, eq. 1), the Euler-Lagrange equations (eq. 2), the momentum (eq. 3), the
Pfaffian coefficients P, Q, R (eqs. 4-5) and the integrability expression of eq. (6);
:func:`verify_derivation` proves each printed (errata-corrected) formula by expanding the
difference to the exact zero expression. :func:`pythagorean_normal_form` is the exact equality
test for trigonometric polynomials that the derivation (and the URDF comparison of
:mod:`drake_tail.drake.plant_symbolic`) rest on.

Notation: M11(q) = I0 + I1 + mu (l^2 + r^2 + 2 r l cos q), M12(q) = I1 + mu (l^2 + r l cos q),
M22 = I1 + mu l^2, mu = m0 m1 / (m0 + m1) (docs/errata.md item 1).
"""

import dataclasses
import functools

import numpy as np
import pydrake.symbolic as sym

from drake_tail.model.params import TemplateParams

__all__ = [
    "TemplateSymbols", "Derivation", "derive", "printed_lagrangian", "printed_eom",
    "verify_derivation", "expression_matmul", "pythagorean_normal_form", "numeric_environment",
]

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
            ``relative_position`` (two-body reduction with mu, docs/errata.md item 1) and
            reduced with sin^2 + cos^2 = 1; it contains no theta.
        momenta: ``dL/d(thetadot, qdot)`` [kg m^2/s].
        mass_matrix: 2x2 Hessian of L in the velocities [kg m^2].
        eom: the Euler-Lagrange residuals ``d/dt dL/dv - dL/dx - (0, tau)`` (= 0 is eq. 2) [N m].
        momentum: eq. (3), ``dL/dthetadot`` (theta is cyclic) [kg m^2/s].
        P, Q, R: the Pfaffian coefficients of eqs. (4)-(5) (``P dtheta + Q dq + R dt = 0``,
            ``R = -h0``).
        integrability: eq. (6) evaluated and expanded; equals ``2 mu h0 r l sin q``
            (docs/errata.md item 6).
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


def expression_matmul(a, b):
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


def pythagorean_normal_form(expr, pairs):
    """Rewrite ``expr`` (a polynomial in the sine/cosine variables of ``pairs``) in the unique
    normal form of R[s, c]/(s^2 + c^2 - 1): every ``s^k`` becomes ``s^(k mod 2) (1 - c^2)^(k//2)``.

    Two trigonometric polynomials are equal as functions iff their normal forms expand to the same
    expression, so ``(normal(a) - normal(b)).Expand().EqualTo(0)`` is an exact proof.
    """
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
    ``mu |d'|^2 / 2`` (docs/errata.md item 1). ``d' = (dd/d(th, q)) (thetadot, qdot)`` uses the
    symbolic Jacobian; sin/cos of theta and q are replaced by variables (``symbolic.Substitute``
    with ``SinCos``), reduced with ``s^2 + c^2 = 1`` and turned back into ``sin(q)``, ``cos(q)``.

    The Euler-Lagrange equations use ``d/dt f = (df/dx) xdot + (df/dv) vdot`` (Jacobians), the
    Pfaffian coefficients are ``P = dh/dthetadot``, ``Q = dh/dqdot``, ``R = -h0`` and eq. (6) is
    ``I = P (Q_t - R_q) + Q (R_th - P_t) + R (P_q - Q_th)`` with ``Differentiate``.
    """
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
    d_dot = expression_matmul(sym.Jacobian(d, x), v)
    kinetic = (0.5 * s.mu * expression_matmul(d_dot, d_dot) + 0.5 * s.I0 * s.thetadot ** 2
               + 0.5 * s.I1 * (s.thetadot + s.qdot) ** 2)
    sth, cth, sq, cq = V("sin_theta"), V("cos_theta"), V("sin_q"), V("cos_q")
    trig = sym.Substitute(kinetic, {th: sym.SinCos(sth, cth), q: sym.SinCos(sq, cq)})
    reduced = pythagorean_normal_form(trig, [(sth, cth), (sq, cq)])
    if reduced.GetVariables().include(sth) or reduced.GetVariables().include(cth):
        raise AssertionError(f"the CoM-frame kinetic energy still depends on theta: {reduced}")
    lagrangian = reduced.Substitute({sq: sym.sin(q), cq: sym.cos(q)}).Expand()

    momenta = sym.Jacobian(np.array([lagrangian]), v)[0]
    mass = sym.Jacobian(momenta, v)
    dLdx = sym.Jacobian(np.array([lagrangian]), x)[0]
    ddt_momenta = [i + j for i, j in zip(expression_matmul(sym.Jacobian(momenta, x), v),
                                         expression_matmul(mass, a))]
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
    cq = sym.cos(s.q)
    return (0.5 * s.mu * ((s.l ** 2 + s.r ** 2 + 2 * s.r * s.l * cq) * s.thetadot ** 2
                          + s.l ** 2 * s.qdot ** 2
                          + 2 * (s.l ** 2 + s.r * s.l * cq) * s.qdot * s.thetadot)
            + 0.5 * s.I0 * s.thetadot ** 2
            + 0.5 * s.I1 * (s.thetadot ** 2 + s.qdot ** 2 + 2 * s.qdot * s.thetadot))


def _printed_matrix(s: TemplateSymbols):
    """M11, M12, M22 as printed with eq. (2) (the statement under test, formed from the paper's
    text, not from :mod:`drake_tail.model.dynamics`)."""
    cq = sym.cos(s.q)
    m11 = s.I0 + s.I1 + s.mu * (s.l ** 2 + s.r ** 2 + 2 * s.r * s.l * cq)
    m12 = s.I1 + s.mu * (s.l ** 2 + s.r * s.l * cq)
    m22 = s.I1 + s.mu * s.l ** 2
    return m11, m12, m22


def printed_eom(s: TemplateSymbols) -> np.ndarray:
    """Eq. (2) as corrected by docs/errata.md item 2, as residuals (lhs - rhs):
    ``M11 thetaddot + M12 qddot - mu r l sin q qdot^2 - 2 mu r l sin q qdot thetadot`` and
    ``M12 thetaddot + M22 qddot + mu r l sin q thetadot^2 - tau``."""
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

    Returns ``{name: bool}`` for: ``effective_mass`` (docs/errata.md item 1: m0 m1^2 + m1 m0^2 =
    mu (m0 + m1)^2 with mu = m0 m1 / (m0 + m1), checked multiplied out), ``lagrangian_eq1``,
    ``eom_eq2`` (docs/errata.md item 2), ``momentum_eq3``, ``pfaffian_eq4`` (P, Q are M11, M12
    and P thetadot + Q qdot = h), ``integrability_eq6`` (= 2 mu h0 r l sin q, docs/errata.md
    item 6).
    """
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


def numeric_environment(params: "TemplateParams | None", h0) -> dict:
    """``{Variable: number}`` substituting the design's ``mu, I0, I1, r, l, m0, m1`` (if
    ``params`` is given) and ``h0`` [kg m^2/s] (if given) into :func:`derive`'s expressions."""
    s = derive().symbols
    env = {}
    if params is not None:
        env.update({s.mu: float(params.mu), s.I0: float(params.I0), s.I1: float(params.I1),
                    s.r: float(params.r), s.l: float(params.l), s.m0: float(params.m0),
                    s.m1: float(params.m1)})
    if h0 is not None:
        env[s.h0] = float(h0)
    return env

