"""The reduced model's derived quantities against independent routes.

- D, C, G of eq. (16) (docs/errata.md item 3, the closed forms) against eliminating thetaddot and
  thetadot from eq. (2) + eq. (3) directly (a linear solve), at random states.
- D*, C* of eq. (18) against solving eq. (2) for (thetaddot, qddot).
- the mass matrix against finite differences of the Lagrangian (eq. 1), the bias terms against
  the Euler-Lagrange equations by finite differences.
"""
import numpy as np
import pytest

from drake_tail.model import dynamics
from tests.conftest import random_params


def test_routh_reduction_matches_direct_elimination(rng):
    for _ in range(30):
        p = random_params(rng)
        q, qdot, h0, tau = rng.uniform(-np.pi, np.pi), rng.uniform(-8, 8), rng.uniform(-3, 3), \
            rng.uniform(-40, 40)
        thetadot = dynamics.body_rate_from_momentum(p, q, qdot, h0)
        _, qddot = dynamics.accelerations(p, q, thetadot, qdot, tau)
        lhs = (dynamics.routh_D(p, q) * qddot + dynamics.routh_C(p, q, qdot) * qdot
               + dynamics.routh_G(p, q, h0))
        assert lhs == pytest.approx(tau, rel=1e-11, abs=1e-11)
        assert dynamics.routh_D(p, q) > 0


def test_routh_D_prime_by_finite_differences(rng):
    for _ in range(10):
        p = random_params(rng)
        q, h = rng.uniform(-np.pi, np.pi), 1e-6
        fd = (dynamics.routh_D(p, q + h) - dynamics.routh_D(p, q - h)) / (2 * h)
        assert dynamics.routh_D_prime(p, q) == pytest.approx(fd, rel=1e-6, abs=1e-9)


def test_body_angle_reduction_matches_forward_dynamics(rng):
    for _ in range(30):
        p = random_params(rng)
        q, thetadot, qdot, tau = rng.uniform(-np.pi, np.pi), rng.uniform(-5, 5), \
            rng.uniform(-8, 8), rng.uniform(-40, 40)
        thetaddot, _ = dynamics.accelerations(p, q, thetadot, qdot, tau)
        tau_back = dynamics.body_angle_inverse_dynamics(p, q, thetadot, qdot, thetaddot)
        assert tau_back == pytest.approx(tau, rel=1e-9, abs=1e-9)
        det = np.linalg.det(dynamics.mass_matrix(p, q))
        assert dynamics.body_D_star(p, q) == pytest.approx(-det / p.M12(q), rel=1e-12)


def _lagrangian(p, qv):
    theta, q, thetadot, qdot = qv
    return dynamics.kinetic_energy(p, q, thetadot, qdot)


def test_mass_matrix_and_bias_from_the_lagrangian_by_finite_differences(rng):
    """Euler-Lagrange by central differences of L (eq. 1 written out independently below):
    d/dt dL/dqdot - dL/dq = [0, tau]. Step 1e-4 gives ~1e-7 relative error; tolerance 1e-5."""
    def L(p, theta, q, thetadot, qdot):
        mu, I0, I1, r, l = p.mu, p.I0, p.I1, p.r, p.l
        return (0.5 * mu * ((l ** 2 + r ** 2 + 2 * r * l * np.cos(q)) * thetadot ** 2
                            + l ** 2 * qdot ** 2
                            + 2 * (l ** 2 + r * l * np.cos(q)) * qdot * thetadot)
                + 0.5 * I0 * thetadot ** 2 + 0.5 * I1 * (thetadot ** 2 + qdot ** 2
                                                         + 2 * qdot * thetadot))
    h = 1e-4
    for _ in range(10):
        p = random_params(rng)
        x = np.array([0.3, rng.uniform(-np.pi, np.pi), rng.uniform(-3, 3), rng.uniform(-6, 6)])
        tau = rng.uniform(-20, 20)
        acc = np.array(dynamics.accelerations(p, x[1], x[2], x[3], tau))
        # Mass matrix = Hessian of L in the velocities.
        M = np.zeros((2, 2))
        for i in range(2):
            for j in range(2):
                def f(di, dj, x=x, i=i, j=j, p=p):
                    y = x.copy()
                    y[2 + i] += di
                    y[2 + j] += dj
                    return L(p, *y)
                M[i, j] = (f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4 * h * h)
        assert np.allclose(M, dynamics.mass_matrix(p, x[1]), rtol=1e-5, atol=1e-6)
        # Generalized forces: d/dt(dL/dv) - dL/dq along the motion.
        def dL_dv(y, p=p):
            out = []
            for i in range(2):
                e = np.zeros(4)
                e[2 + i] = h
                out.append((L(p, *(y + e)) - L(p, *(y - e))) / (2 * h))
            return np.array(out)
        xdot = np.array([x[2], x[3], acc[0], acc[1]])
        dt = 1e-5
        ddt = (dL_dv(x + dt * xdot) - dL_dv(x - dt * xdot)) / (2 * dt)
        e = np.array([0, h, 0, 0])
        dL_dq = np.array([0.0, (L(p, *(x + e)) - L(p, *(x - e))) / (2 * h)])
        generalized = ddt - dL_dq
        assert np.allclose(generalized, [0.0, tau], rtol=1e-4, atol=1e-4 * (1 + abs(tau)))


def test_vectorized_over_designs(rng):
    from drake_tail.model.params import paper_tail
    p = paper_tail()
    q = np.linspace(-3, 3, 7)
    M = dynamics.mass_matrix(p, q)
    assert M.shape == (7, 2, 2)
    for k, qk in enumerate(q):
        assert np.allclose(M[k], dynamics.mass_matrix(p, qk))
