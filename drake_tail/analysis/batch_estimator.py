"""The state estimator of the batch engine: the Drake flight's estimator
(:mod:`drake_tail.drake.estimator`) vectorized over the samples, with the same matrices.

With sampled control at period ``T`` (the measurement ``m_j = x(t_j) + n_j``, delay ``d``):

* ``"lowpass"``: the filter state ``z`` (theta, q, thetadot, qdot) is integrated with the plant
  by the batch engine's RK4, ``z' = (u - z) / tau``. Its input over ``[t_k, t_k+1)`` is what the
  Diagram's filter sees there: without delay the plant's state plus noise row ``k + 1`` (the
  noise source has moved to the next row after its update at ``t_k``), with a delay the delay
  line's held output ``m_{k+1-d}`` (the lift-off state while ``k + 1 - d < 0``). The controller
  reads ``z(t_k)``.
* ``"kalman"``: the controller reads ``xhat_k``; then ``xhat_{k+1} = A xhat_k + B u_k +
  L (y_k - xhat_k)`` with ``y_k`` the (delayed) measurement at ``t_k`` and ``u_k`` the torque
  asked for (:func:`~drake_tail.drake.estimator.kalman_model`,
  :func:`~drake_tail.drake.estimator.kalman_gain`).

Both start at the lift-off state.
"""

from dataclasses import dataclass

import numpy as np

from drake_tail.drake.estimator import kalman_gain, lowpass_time_constant, unit_torque_response
from drake_tail.model.errors import DrakeTailError

__all__ = ["BatchEstimator", "estimator_from_scenarios", "lowpass_derivative", "kalman_update"]


@dataclass
class BatchEstimator:
    """One estimator kind for every flight of a batch, its settings per flight.

    Attributes:
        kind: ``"lowpass"`` or ``"kalman"``.
        time_constant: (N,) the low-pass filters' time constants [s].
        gain: (N, 4, 4) the Kalman gains.
        unit_response: (N, 2) ``(b_theta, b_q)`` [rad/s^2 per N m] of the controllers' models.
    """

    kind: str
    time_constant: np.ndarray
    gain: np.ndarray
    unit_response: np.ndarray

    def take(self, index) -> "BatchEstimator":
        return BatchEstimator(self.kind, self.time_constant[index], self.gain[index],
                              self.unit_response[index])

    def check(self, n: int) -> "BatchEstimator":
        if self.kind not in ("lowpass", "kalman"):
            raise DrakeTailError(f"estimator: {self.kind!r}; accepted 'lowpass' or 'kalman'",
                                 field="estimator")
        if (self.time_constant.shape != (n,) or self.gain.shape != (n, 4, 4)
                or self.unit_response.shape != (n, 2)):
            raise DrakeTailError(f"estimator: settings for {n} flights needed",
                                 field="estimator")
        return self


def estimator_from_scenarios(resolved, measurements) -> "BatchEstimator | None":
    """The :class:`BatchEstimator` of resolved flight scenarios and their measurement chains
    (``None`` when none has an estimator).

    Raises:
        DrakeTailError: the scenarios mix estimator kinds, or an estimator under continuous
            control (``field="estimator"``).
    """
    kinds = {"none" if s.estimator is None else s.estimator.type for s in resolved}
    if kinds == {"none"}:
        return None
    if len(kinds) > 1:
        raise DrakeTailError(f"estimator: one batch needs one estimator kind, got "
                             f"{sorted(kinds)}", field="estimator")
    kind = kinds.pop()
    period = measurements[0].control_period
    if period is None:
        raise DrakeTailError("estimator: the batch engine filters under sampled control only "
                             "(give a control rate, or fly on the Drake engine)",
                             field="estimator")
    n = len(resolved)
    tau = np.array([lowpass_time_constant(s.estimator.cutoff_hz) for s in resolved])
    gain = np.zeros((n, 4, 4))
    response = np.zeros((n, 2))
    if kind == "kalman":
        gains = {}
        for i, (s, m) in enumerate(zip(resolved, measurements)):
            key = (tuple(m.noise_std), float(s.estimator.process_std))
            if key not in gains:
                gains[key] = kalman_gain(period, m.noise_std, s.estimator.process_std)
            gain[i] = gains[key]
            response[i] = unit_torque_response(s.controller_params, s.q0)
    return BatchEstimator(kind, tau, gain, response).check(n)


def lowpass_derivative(z, u, tau) -> tuple:
    """``(u - z) / tau`` per channel (tuples of (N,) arrays)."""
    return tuple((uj - zj) / tau for uj, zj in zip(u, z))


def kalman_update(estimator: BatchEstimator, xhat, seen, request, period: float) -> tuple:
    """``A xhat + B u + L (y - xhat)`` per flight (tuples of (N,) arrays; module docstring)."""
    T = float(period)
    b_theta, b_q = estimator.unit_response[:, 0], estimator.unit_response[:, 1]
    innovation = np.stack([y - x for y, x in zip(seen, xhat)], axis=-1)
    correction = np.einsum("nij,nj->ni", estimator.gain, innovation)
    theta, q, thetadot, qdot = xhat
    predicted = (theta + T * thetadot + 0.5 * T * T * b_theta * request,
                 q + T * qdot + 0.5 * T * T * b_q * request,
                 thetadot + T * b_theta * request, qdot + T * b_q * request)
    return tuple(p + correction[:, j] for j, p in enumerate(predicted))
