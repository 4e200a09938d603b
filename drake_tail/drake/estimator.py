"""The state estimator between the measurement chain and the controller, from Drake's systems.

The controller of a real robot does not see its sensors' raw readings: they pass through a
filter first. :func:`add_estimator` puts one between the measurement chain
(:mod:`drake_tail.drake.sensing`: noise, then delay) and the controller::

    plant state --(+ noise)--(delay)--> estimator --> controller --(hold)--> plant

* ``"lowpass"``: Drake's ``FirstOrderLowPassFilter`` on every measured channel, time constant
  ``tau = 1 / (2 pi cutoff_hz)``: ``z' = (y - z) / tau``, started at the lift-off state. A
  continuous-time system: between control samples it integrates the measurement as it changes
  (the plant's state plus the noise sample held over the period, or the delay line's held
  output).
* ``"kalman"``: a discrete steady-state Kalman filter in predictor form with the gain of
  Drake's ``DiscreteTimeSteadyStateKalmanFilter``, as a discrete Drake ``LinearSystem``
  ``xhat_{k+1} = (A - L) xhat_k + [B, L] (u_k, y_k)``, output ``xhat`` (the observer
  ``LuenbergerObserver`` would be the same system, but in Drake 1.51 it also declares time
  derivatives for a discrete model, which crash a Diagram with continuous states: the plant).
  The model (:func:`kalman_model`) is the template's reduced dynamics (eq. 2) linearized about
  rest at the lift-off hinge angle ``q0`` on the controller's model: ``thetaddot = b_theta
  tau``, ``qddot = b_q tau`` with ``(b_theta, b_q) = M(q0)^-1 (0, 1)`` (at zero rates the
  Coriolis terms and their derivatives vanish), discretized exactly with the torque held over
  each control period (two double integrators). The state and measurement are ``(theta, q,
  thetadot, qdot)``; the input is the torque the controller asks for
  (the hold samples it at the same instants). Process noise: white acceleration of std
  ``process_std`` [rad/s^2] on each of the two coordinates, ``W = G diag(s^2, s^2) G'`` with the
  held-acceleration map ``G``; measurement noise ``V = diag(std^2)`` of the chain's noise stds
  (floored at :data:`MEASUREMENT_STD_FLOOR`, so that a noise-free chain still has a gain). With
  this model the gain depends only on the period and the stds, not on the design.
  At every control instant ``t_k`` the controller reads ``xhat_k``, and the observer updates
  ``xhat_{k+1} = A xhat_k + B u_k + L (y_k - xhat_k)`` from the measurement ``y_k`` and the
  torque ``u_k`` it asked for at ``t_k``. Sampled control only.

The batch engine (:mod:`drake_tail.analysis.batch`) mirrors both, with these same matrices.
"""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.estimators import DiscreteTimeSteadyStateKalmanFilter
from pydrake.systems.primitives import (
    FirstOrderLowPassFilter,
    LinearSystem,
    MatrixGain,
    Multiplexer,
)

from drake_tail.model import dynamics
from drake_tail.model.constants import ESTIMATOR_TYPES
from drake_tail.model.errors import DrakeTailError

__all__ = ["MEASUREMENT_STD_FLOOR", "Estimator", "EstimatorError", "EstimatorHandles",
           "lowpass_time_constant",
           "unit_torque_response", "kalman_model", "kalman_gain", "add_estimator",
           "initialize_estimator"]

#: Smallest measurement-noise std [rad, rad/s] in the Kalman filter's V (V must be positive
#: definite; a noise-free chain gets a gain that trusts the measurement almost entirely).
MEASUREMENT_STD_FLOOR = 1e-6


class EstimatorError(DrakeTailError):
    """An estimator setting is out of range (``field`` names it)."""


@dataclass(frozen=True)
class Estimator:
    """A resolved estimator (hashable: part of a cached Diagram's structure).

    Attributes:
        kind: ``"none"``, ``"lowpass"`` or ``"kalman"``.
        cutoff_hz: the low-pass filter's cut-off frequency [Hz].
        process_std: the Kalman filter's acceleration-noise std [rad/s^2].
        unit_response: ``(b_theta, b_q)`` [rad/s^2 per N m], the controller's model's
            accelerations per unit hinge torque at rest at ``q0`` (:func:`unit_torque_response`;
            the Kalman filter's input matrix).
    """

    kind: str = "none"
    cutoff_hz: float = 50.0
    process_std: float = 200.0
    unit_response: tuple = (0.0, 0.0)

    def __post_init__(self):
        if self.kind not in ESTIMATOR_TYPES:
            raise EstimatorError(f"estimator.type: {self.kind!r}; accepted: "
                                 f"{', '.join(ESTIMATOR_TYPES)}", field="estimator.type")
        if not (math.isfinite(self.cutoff_hz) and self.cutoff_hz > 0):
            raise EstimatorError(f"estimator.cutoff_hz = {self.cutoff_hz}: accepted range > 0 Hz",
                                 field="estimator.cutoff_hz")
        if not (math.isfinite(self.process_std) and self.process_std > 0):
            raise EstimatorError(f"estimator.process_std = {self.process_std}: accepted range "
                                 "> 0 rad/s^2", field="estimator.process_std")

    @property
    def active(self) -> bool:
        return self.kind != "none"

    @property
    def time_constant(self) -> float:
        """The low-pass filter's time constant [s]."""
        return lowpass_time_constant(self.cutoff_hz)


@dataclass
class EstimatorHandles:
    """The systems :func:`add_estimator` added (``None`` where absent)."""

    kind: str = "none"
    system: object = None  # FirstOrderLowPassFilter or the Kalman filter's LinearSystem
    select: object = None  # (4, state size): the template's coordinates of a plant state


def lowpass_time_constant(cutoff_hz: float) -> float:
    """``tau = 1 / (2 pi f_c)`` [s] of a first-order low-pass filter of cut-off ``f_c`` [Hz]."""
    return 1.0 / (2.0 * math.pi * float(cutoff_hz))


def unit_torque_response(params, q0) -> tuple:
    """``(b_theta, b_q)``: the accelerations [rad/s^2] of a unit hinge torque [N m] at rest at
    hinge angle ``q0`` [rad] (eq. 2 on ``params``; arrays broadcast)."""
    return dynamics.accelerations(params, q0, 0.0, 0.0, 1.0)


def kalman_model(period: float, unit_response) -> tuple:
    """``(A, B)`` of the Kalman filter's model (module docstring): the state ``(theta, q,
    thetadot, qdot)`` advanced over one control period [s] with the torque held,
    ``A = [[I, T I], [0, I]]``, ``B = (T^2 / 2 b, T b)``, ``b = unit_response``."""
    T = float(period)
    b = np.asarray(unit_response, dtype=float)
    A = np.block([[np.eye(2), T * np.eye(2)], [np.zeros((2, 2)), np.eye(2)]])
    B = np.concatenate([0.5 * T ** 2 * b, T * b]).reshape(4, 1)
    return A, B


def kalman_gain(period: float, noise_std, process_std: float) -> np.ndarray:
    """The steady-state gain ``L`` (4 x 4) of Drake's ``DiscreteTimeSteadyStateKalmanFilter``
    for :func:`kalman_model` with ``C = I``, ``W = G diag(s^2, s^2) G'`` (``G = [T^2/2 I;
    T I]``, ``s = process_std`` [rad/s^2]) and ``V = diag(max(noise_std, floor)^2)``
    (``noise_std``: stds on theta, q, thetadot, qdot [rad, rad, rad/s, rad/s])."""
    T = float(period)
    A, _ = kalman_model(T, (0.0, 0.0))
    G = np.vstack([0.5 * T ** 2 * np.eye(2), T * np.eye(2)])
    W = G @ np.diag([process_std ** 2] * 2) @ G.T
    std = np.maximum(np.asarray(noise_std, dtype=float), MEASUREMENT_STD_FLOOR)
    # Drake's DARE loses every digit on the raw problem (W spans T^4 .. T^2, V the squares of
    # stds from 1e-6 up): solve it in scaled coordinates, x' = S x with S = diag(1, 1, T, T) /
    # (s T^2) and y' = y / std (the gain is invariant: L = S^-1 L' diag(1 / std)); a floor of
    # 1e-14 of W's largest entry keeps its rank-2 form positive definite for Drake's LDL'.
    scale = float(process_std) * T * T
    S = np.diag([1.0, 1.0, T, T]) / scale
    S_inv = np.linalg.inv(S)
    R = np.diag(1.0 / std)
    W_scaled = S @ W @ S.T
    W_scaled += np.eye(4) * 1e-14 * float(np.max(W_scaled))
    L_scaled = np.asarray(DiscreteTimeSteadyStateKalmanFilter(S @ A @ S_inv, R @ S_inv,
                                                              W_scaled, np.eye(4)))
    return S_inv @ L_scaled @ R


def add_estimator(builder, measured_port, torque_port, estimator: "Estimator | None", *,
                  control_period: "float | None", noise_std, state_indices, state_size: int):
    """Put ``estimator`` between ``measured_port`` (the measurement chain's output, a plant
    state vector) and the controller; ``torque_port`` is the controller's torque (the Kalman
    filter's input). Returns ``(estimated_port, EstimatorHandles)``: ``measured_port`` itself
    without an estimator.

    Raises:
        EstimatorError: a Kalman filter without a control period.
    """
    if estimator is None or not estimator.active:
        return measured_port, EstimatorHandles()
    if estimator.kind == "lowpass":
        system = builder.AddSystem(FirstOrderLowPassFilter(estimator.time_constant, state_size))
        system.set_name("estimator_lowpass")
        builder.Connect(measured_port, system.get_input_port())
        return system.get_output_port(), EstimatorHandles("lowpass", system)
    if control_period is None:
        raise EstimatorError("estimator.type: the Kalman filter is discrete; it needs a control "
                             "rate (sampled control)", field="estimator.type")
    A, B = kalman_model(control_period, estimator.unit_response)
    L = kalman_gain(control_period, noise_std, estimator.process_std)
    system = builder.AddSystem(LinearSystem(A - L, np.hstack([B, L]), np.eye(4),
                                            np.zeros((4, 5)), control_period))
    system.set_name("estimator_kalman")
    select = np.zeros((4, state_size))
    for row, index in enumerate(np.asarray(state_indices, dtype=int)[[2, 3, 6, 7]]):
        select[row, index] = 1.0
    inputs = builder.AddSystem(Multiplexer([1, 4]))
    to_template = builder.AddSystem(MatrixGain(select))
    to_plant = builder.AddSystem(MatrixGain(select.T))
    builder.Connect(torque_port, inputs.get_input_port(0))
    builder.Connect(measured_port, to_template.get_input_port())
    builder.Connect(to_template.get_output_port(), inputs.get_input_port(1))
    builder.Connect(inputs.get_output_port(), system.get_input_port())
    builder.Connect(system.get_output_port(), to_plant.get_input_port())
    return to_plant.get_output_port(), EstimatorHandles("kalman", system, select)


def initialize_estimator(handles: EstimatorHandles, root_context, state) -> None:
    """Start the estimator at the plant ``state`` (a state vector: the lift-off state, as the
    delay line's buffer)."""
    if handles.system is None:
        return
    context = handles.system.GetMyMutableContextFromRoot(root_context)
    state = np.asarray(state, dtype=float)
    if handles.kind == "lowpass":
        handles.system.set_initial_output_value(context, state)
    else:
        context.SetDiscreteState(handles.select @ state)
