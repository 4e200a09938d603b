"""The mechanical connection of the body + 2-DOF tail at zero angular momentum, and its curvature,
derived with :mod:`pydrake.symbolic` (the falling cat's geometric phase).

Derivation (body frame B at the body CoM; shape s = (s1, s2) = (psi, q), see
:mod:`drake_tail.model.spatial_kinematics`): the tail CoM sits at x_T(s) = (-r, 0, 0) + l u(s) with
u = (-cos psi cos q, -sin psi, -cos psi sin q); the pitch link's (optional) point mass at the hinge.
With the CoM c(s) = sum m_i x_i / M, the angular momentum about the system CoM in B is

    H_B = I_lock(s) omega_B + A(s) sdot,
    I_lock = J0 + J1 + sum_i m_i ([x_i]^T [x_i]) - M [c]^T [c],
    A      = J1 W(s) + sum_i m_i [x_i] (dx_i/ds) - M [c] (dc/ds),

where dx_i/ds is the symbolic Jacobian and W(s) the tail's relative angular velocity map. At zero
momentum the body turns with omega_B = A_conn(s) sdot, A_conn = -I_lock^-1 A (inverse by the
adjugate, so every entry is one symbolic Expression in psi and q).

Curvature, sign convention (stated once, used everywhere): with R_WB' = R_WB [omega_B]x and
omega_B = A_1 psidot + A_2 qdot (A_k the columns of A_conn),

    F(s) = dA_2/dpsi - dA_1/dq + A_1 x A_2      (a vector in so(3) ~ R^3, body coordinates),

and a small loop of signed area a in the (psi, q) plane (positive counter-clockwise: psi to the
right, q up) turns the body by R(0)^T R(T) = exp([F a]x) + O(a^(3/2)) (second-order Magnus
expansion). In the local-form convention omega_B = -A_loc sdot (A_loc = -A_conn) this is
F = -(dA_loc,2/ds1 - dA_loc,1/ds2 - [A_loc,1, A_loc,2]), the usual F = dA - [A, A] up to sign.
F != 0: the zero-momentum constraint is nonholonomic in 3D, unlike the planar eq. (8).
"""

import dataclasses

import numpy as np
from pydrake.symbolic import Evaluate, Expression, Variable, cos, sin

from drake_tail.model.spatial_params import SpatialParams

__all__ = [
    "ConnectionDerivation",
    "connection_at",
    "curvature_at",
    "derive_connection",
    "is_nonholonomic",
]


def _expr(e) -> Expression:
    return e if isinstance(e, Expression) else Expression(e)


def _matmul(a, b):
    """Matrix product of symbolic object arrays (explicit sums; numpy's object matmul warns)."""
    a, b = np.asarray(a, dtype=object), np.asarray(b, dtype=object)
    out = np.empty((a.shape[0], b.shape[1]), dtype=object)
    for i in range(a.shape[0]):
        for j in range(b.shape[1]):
            total = Expression(0.0)
            for k in range(a.shape[1]):
                total = total + a[i, k] * b[k, j]
            out[i, j] = total
    return out


def _cross_matrix(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]], dtype=object)


def _jacobian(vector, variables):
    return np.array([[_expr(e).Differentiate(v) for v in variables] for e in vector],
                    dtype=object)


def _adjugate_inverse(m):
    """(adj m, det m) of a symmetric 3 x 3 symbolic matrix."""
    cof = np.empty((3, 3), dtype=object)
    for i in range(3):
        for j in range(3):
            rows = [k for k in range(3) if k != i]
            cols = [k for k in range(3) if k != j]
            minor = (m[rows[0], cols[0]] * m[rows[1], cols[1]]
                     - m[rows[0], cols[1]] * m[rows[1], cols[0]])
            cof[i, j] = minor if (i + j) % 2 == 0 else -minor
    det = m[0, 0] * cof[0, 0] + m[0, 1] * cof[0, 1] + m[0, 2] * cof[0, 2]
    return cof.T, det


@dataclasses.dataclass
class ConnectionDerivation:
    """The symbolic results (numpy object arrays of :class:`pydrake.symbolic.Expression`).

    Attributes:
        psi, q: the shape variables.
        locked_inertia: I_lock(s), 3 x 3.
        momentum_map: A(s), 3 x 2.
        connection: A_conn(s) = -I_lock^-1 A, 3 x 2 (omega_B = A_conn sdot).
        dconnection: (dA_conn/dpsi, dA_conn/dq), each 3 x 2.
        params: the numbers substituted for the design.
    """

    psi: Variable
    q: Variable
    locked_inertia: np.ndarray
    momentum_map: np.ndarray
    connection: np.ndarray
    dconnection: tuple
    params: SpatialParams

    def env(self, psi: float, q: float) -> dict:
        return {self.psi: float(psi), self.q: float(q)}


def derive_connection(params: SpatialParams) -> ConnectionDerivation:
    """Build I_lock, A, A_conn and dA_conn/ds symbolically for the design ``params`` (tail2)."""
    # numpy checks the floating-point flags after its object-array loops; Drake's Expression
    # arithmetic leaves the "invalid" flag raised internally, which is not a numerical event here.
    with np.errstate(invalid="ignore"):
        return _derive_connection(params)


def _derive_connection(params: SpatialParams) -> ConnectionDerivation:
    if params.appendage != "tail2":
        raise ValueError("appendage: the connection is derived for 'tail2' (wheels3 has a "
                         "constant, flat connection)")
    psi, q = Variable("psi"), Variable("q")
    shape = [psi, q]
    u = np.array([-cos(psi) * cos(q), -sin(psi), -cos(psi) * sin(q)], dtype=object)
    hinge = np.array([-params.r, 0.0, 0.0], dtype=object)
    points = [(params.m0, np.array([Expression(0.0)] * 3, dtype=object)),
              (params.link_mass, hinge + Expression(0.0)),
              (params.m1, hinge + params.l * u)]
    total = sum(m for m, _ in points)
    c = sum(m * x for m, x in points) / total
    # The tail's relative angular velocity: psidot Ry(-q) e_z + qdot (-e_y).
    W = np.array([[-sin(q), 0.0], [0.0, -1.0], [cos(q), 0.0]], dtype=object)
    inertia = np.diag([params.Ix + params.I1, params.Iy + params.I1,
                       params.Iz + params.I1]).astype(object)
    A = params.I1 * W
    for m, x in points:
        X = _cross_matrix(x)
        inertia = inertia + m * _matmul(X.T, X)
        A = A + m * _matmul(X, _jacobian(x, shape))
    C = _cross_matrix(c)
    inertia = inertia - total * _matmul(C.T, C)
    A = A - total * _matmul(C, _jacobian(c, shape))
    adj, det = _adjugate_inverse(inertia)
    conn = _matmul(adj, A) * (-1.0 / det)
    dconn = tuple(np.array([[_expr(e).Differentiate(v) for e in row] for row in conn],
                           dtype=object) for v in shape)
    return ConnectionDerivation(psi=psi, q=q, locked_inertia=inertia, momentum_map=A,
                                connection=conn, dconnection=dconn, params=params)


def _eval(matrix, env) -> np.ndarray:
    return np.asarray(Evaluate(np.vectorize(_expr, otypes=[object])(matrix), env), dtype=float)


def connection_at(derivation: ConnectionDerivation, psi: float, q: float) -> np.ndarray:
    """A_conn(psi, q) (3 x 2), evaluated from the symbolic expression."""
    return _eval(derivation.connection, derivation.env(psi, q))


def curvature_at(derivation: ConnectionDerivation, psi: float, q: float) -> np.ndarray:
    """F(psi, q) = dA_2/dpsi - dA_1/dq + A_1 x A_2 (body coordinates, [rad / rad^2]); a small
    counter-clockwise loop of area a in (psi, q) turns the body by the rotation vector F a."""
    env = derivation.env(psi, q)
    A = _eval(derivation.connection, env)
    d_psi = _eval(derivation.dconnection[0], env)
    d_q = _eval(derivation.dconnection[1], env)
    return d_psi[:, 1] - d_q[:, 0] + np.cross(A[:, 0], A[:, 1])


def is_nonholonomic(derivation: ConnectionDerivation, *, psi: float = 0.0,
                    q: float = 0.0, tolerance: float = 1e-12) -> bool:
    """True when |F(psi, q)| exceeds ``tolerance``: a loop around (psi, q) leaves the body
    rotated at zero momentum (one point with F != 0 suffices to show non-integrability)."""
    return bool(np.linalg.norm(curvature_at(derivation, psi, q)) > tolerance)
