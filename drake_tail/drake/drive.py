"""Prescribed motions on the URDF MultibodyPlant (paper III.D and V.C).

:func:`drive_hinge` drives the hinge of the plant along a prescribed history q(t) (a Drake
trajectory fed to the controller through an input port) to exhibit the path (in)dependence of
III.D; :func:`hold_body` keeps the body at rest while it carries angular momentum, to exhibit the
hinge drift of V.C (eqs. 20-21). Both integrate with Drake's Simulator (RK5) and sample the
plant's state and angular momentum.

The controllers are LeafSystems with the design and the gains as numeric parameters of their
Context: :class:`HingeTrackingController` (computed torque of the Routhian reduced dynamics,
eqs. 16-17, docs/errata.md item 3) and :class:`BodyHoldController` (body-angle computed torque,
eqs. 18-19, docs/errata.md item 4). Units are SI.
"""

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import TrajectorySource

from drake_tail.drake import plant as models
from drake_tail.drake.step_budget import budget_error, budget_monitor
from drake_tail.model import bounds, dynamics
from drake_tail.model.closed_forms import drift_rate
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import TemplateParams

__all__ = ["DriveResult", "HingeTrackingController", "BodyHoldController", "drive_hinge",
           "hold_body"]

_DESIGN_FIELDS = ("mu", "I0", "I1", "r", "l", "Jr")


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


class _HingeTorqueController(LeafSystem):
    """Shared structure: ``plant_state`` in, ``hinge_torque`` out; numeric parameters ``design``
    (mu [kg], I0, I1 [kg m^2], r, l [m], Jr [kg m^2], the reflected rotor inertia of
    :func:`drake_tail.model.dynamics.coefficients`, 0 when ``params`` has none) and ``gains``
    (kp [1/s^2], kd [1/s]).

    Args:
        params: the design. state_size: the plant's state size. state_indices: where
            ``[x, z, theta, q, xdot, zdot, thetadot, qdot]`` sit in the plant state
            (:meth:`drake_tail.drake.plant.TemplateModel.state_indices`). kp, kd: PD gains.
    """

    def __init__(self, params: TemplateParams, state_size: int, state_indices, *, kp: float,
                 kd: float):
        super().__init__()
        self._indices = np.asarray(state_indices, dtype=int)
        self.design_parameter = self.DeclareNumericParameter(
            BasicVector([float(getattr(params, name, 0.0)) for name in _DESIGN_FIELDS]))
        self.gains_parameter = self.DeclareNumericParameter(BasicVector([float(kp), float(kd)]))
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", state_size)
        self.torque_output = self.DeclareVectorOutputPort("hinge_torque", 1,
                                                          self.CalcHingeTorque)

    def design(self, context) -> SimpleNamespace:
        """The design in ``context`` as an object with ``mu, I0, I1, r, l, Jr`` (for
        :mod:`drake_tail.model.dynamics`)."""
        values = context.get_numeric_parameter(self.design_parameter).get_value()
        return SimpleNamespace(**{name: float(v) for name, v in zip(_DESIGN_FIELDS, values)})

    def gains(self, context) -> tuple:
        """``(kp, kd)`` in ``context``."""
        kp, kd = context.get_numeric_parameter(self.gains_parameter).get_value()
        return float(kp), float(kd)

    def plant_state(self, context):
        """``(theta, q, thetadot, qdot)`` from the plant state input."""
        _, _, th, q, _, _, thd, qd = self.plant_state_input.Eval(context)[self._indices]
        return th, q, thd, qd

    def CalcHingeTorque(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        raise NotImplementedError


class HingeTrackingController(_HingeTorqueController):
    """Hinge torque that makes q follow the ``desired_hinge`` input ``[q_d, qdot_d, qddot_d]``:
    the computed torque of the Routhian reduced dynamics (eqs. 16-17, docs/errata.md item 3),

        tau = D(q) (qddot_d + kd (qdot_d - qdot) + kp (q_d - q)) + C(q, qdot) qdot + G(q, h^2)

    (:func:`drake_tail.model.dynamics.hinge_angle_inverse_dynamics`), with h evaluated from the
    measured state by eq. 3. Feed ``desired_hinge`` from a ``TrajectorySource`` of q(t) with
    ``output_derivative_order=2``."""

    def __init__(self, params: TemplateParams, state_size: int, state_indices, *,
                 kp: float = 400.0, kd: float = 40.0):
        super().__init__(params, state_size, state_indices, kp=kp, kd=kd)
        self.desired_input = self.DeclareVectorInputPort("desired_hinge", 3)

    def CalcHingeTorque(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        design = self.design(context)
        kp, kd = self.gains(context)
        _, q, thd, qd = self.plant_state(context)
        q_des, qd_des, qdd_des = self.desired_input.Eval(context)
        qdd = float(qdd_des) + kd * (float(qd_des) - qd) + kp * (float(q_des) - q)
        h = float(dynamics.angular_momentum(design, q, thd, qd))
        output.SetAtIndex(0, float(dynamics.hinge_angle_inverse_dynamics(design, q, qd, qdd, h)))


class BodyHoldController(_HingeTorqueController):
    """Hinge torque that holds the body at the angle ``theta_hold`` (numeric parameter [rad]):
    the body-angle computed torque of eqs. (18)-(19) (docs/errata.md item 4),
    ``tau = D*(q) thetaddot_c + C*(q, qdot, thetadot)``, ``thetaddot_c = kp (theta_hold - theta)
    - kd thetadot`` (:func:`drake_tail.model.dynamics.body_angle_inverse_dynamics`). Singular
    where M12(q) = 0."""

    def __init__(self, params: TemplateParams, state_size: int, state_indices, *,
                 theta_hold: float = 0.0, kp: float = 400.0, kd: float = 40.0):
        super().__init__(params, state_size, state_indices, kp=kp, kd=kd)
        self.hold_parameter = self.DeclareNumericParameter(BasicVector([float(theta_hold)]))

    def CalcHingeTorque(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        design = self.design(context)
        kp, kd = self.gains(context)
        theta_hold = float(context.get_numeric_parameter(self.hold_parameter).GetAtIndex(0))
        th, q, thd, qd = self.plant_state(context)
        thdd = kp * (theta_hold - th) - kd * thd
        output.SetAtIndex(0, float(dynamics.body_angle_inverse_dynamics(design, q, thd, qd, thdd)))


def _simulate(params, make_controller, *, trajectory, theta0, q0, qdot0, h0, sample_times,
              accuracy, gravity) -> DriveResult:
    """Plant + controller (+ a TrajectorySource of ``trajectory`` into ``desired_hinge``),
    integrated with RK5 at ``accuracy`` and sampled at ``sample_times``."""
    builder = DiagramBuilder()
    plant, model, _ = models.make_plant(params, gravity=gravity, builder=builder)
    controller = builder.AddSystem(make_controller(plant.num_multibody_states(),
                                                   model.state_indices()))
    builder.Connect(plant.get_state_output_port(), controller.plant_state_input)
    builder.Connect(controller.torque_output, plant.get_actuation_input_port())
    if trajectory is not None:
        source = builder.AddSystem(TrajectorySource(trajectory, output_derivative_order=2,
                                                    zero_derivatives_beyond_limits=False))
        builder.Connect(source.get_output_port(), controller.desired_input)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    integrator = ResetIntegratorFromFlags(simulator, "runge_kutta5", 0.01)
    integrator.set_target_accuracy(accuracy)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    model.set_state_with_momentum(plant_context, theta=theta0, q=q0, qdot=qdot0, h0=h0)
    t_final = bounds.check("t_final", max(float(t) for t in sample_times), name="sample_times",
                           error=DrakeTailError)
    budget = {}
    simulator.set_monitor(budget_monitor(simulator, diagram, t_final=t_final, record=budget))
    simulator.Initialize()
    rows = []
    for ts in sample_times:
        if ts > context.get_time():
            try:
                simulator.AdvanceTo(float(ts))
            except RuntimeError:
                if budget.get("over"):
                    raise budget_error(budget, t=context.get_time(), t_final=t_final,
                                       params=params) from None
                raise
        rows.append((context.get_time(), model.body_angle(plant_context),
                     model.hinge_angle(plant_context), model.body_rate(plant_context),
                     model.hinge_rate(plant_context), model.angular_momentum(plant_context)))
    cols = np.array(rows).T
    return DriveResult(*cols)


def drive_hinge(params: TemplateParams, trajectory, *, h0=0.0, theta0=0.0, sample_times=None,
                kp=400.0, kd=40.0, accuracy=1e-10, gravity=False) -> DriveResult:
    """Drive the hinge of the MultibodyPlant along ``trajectory`` q(t) and record the body angle.

    The plant is :func:`drake_tail.drake.plant.make_plant` in a Drake Diagram with a
    :class:`HingeTrackingController` fed by a ``TrajectorySource`` of ``trajectory`` (value, rate
    and acceleration), so the hinge follows q(t) essentially exactly and the body does whatever
    conservation of momentum makes it do. The initial state is q(0), qdot(0) of the trajectory and
    the thetadot that gives momentum ``h0``. Integrated with Drake's RK5 at ``accuracy``.

    Args:
        params: the design. trajectory: a Drake trajectory (e.g. a PiecewisePolynomial such as
            :func:`drake_tail.model.trajectories.quintic`) with one row. h0: [kg m^2/s].
        theta0: initial body angle [rad]. sample_times: where to sample [s] (default: start, end).
        kp, kd: PD gains [1/s^2], [1/s] correcting integration drift. gravity: Drake's gravity on
            the plant (it only moves the CoM; the relative motion is unchanged).

    Returns:
        :class:`DriveResult`; ``body_rotation`` is theta_end - theta_start.
    """
    t_start, t_end = trajectory.start_time(), trajectory.end_time()
    if sample_times is None:
        sample_times = [t_start, t_end]
    vel = trajectory.MakeDerivative(1)

    def make_controller(state_size, state_indices):
        return HingeTrackingController(params, state_size, state_indices, kp=kp, kd=kd)

    result = _simulate(params, make_controller, trajectory=trajectory, theta0=theta0,
                       q0=float(trajectory.value(t_start)[0, 0]),
                       qdot0=float(vel.value(t_start)[0, 0]), h0=h0, sample_times=sample_times,
                       accuracy=accuracy, gravity=gravity)
    desired = np.array([float(trajectory.value(t)[0, 0]) for t in result.t])
    result.q_error = float(np.max(np.abs(result.q - desired)))
    return result


def hold_body(params: TemplateParams, *, h0, duration, q0=0.0, theta0=0.0, sample_times=None,
              kp=400.0, kd=40.0, accuracy=1e-10, gravity=False) -> DriveResult:
    """Hold the body at rest on the MultibodyPlant while it carries momentum ``h0`` [kg m^2/s]:
    the hinge then drifts as eqs. (20)-(21) say (paper V.C).

    A :class:`BodyHoldController` holds theta at ``theta0``, starting at rest with
    qdot = h0/M12(q0) (:func:`drake_tail.model.closed_forms.drift_rate`). Only meaningful while
    M12(q) != 0 (see :func:`drake_tail.model.closed_forms.drift_singular_time`).

    Args:
        params: the design. h0: [kg m^2/s]. duration: simulated time [s] (default sampling end).
        q0, theta0: initial hinge and body angles [rad]. sample_times: where to sample [s].
        kp, kd: PD gains [1/s^2], [1/s]. accuracy: RK5 target accuracy. gravity: as
            :func:`drive_hinge`.
    """
    def make_controller(state_size, state_indices):
        return BodyHoldController(params, state_size, state_indices, theta_hold=theta0, kp=kp,
                                  kd=kd)

    if sample_times is None:
        sample_times = [0.0, duration]
    return _simulate(params, make_controller, trajectory=None, theta0=theta0, q0=q0,
                     qdot0=float(drift_rate(params, q0, h0)), h0=h0, sample_times=sample_times,
                     accuracy=accuracy, gravity=gravity)
