"""An optimal maneuver run in closed loop on the URDF MultibodyPlant with its limits active
(:func:`track_optimal`), every limit checked on the run (:class:`TrackingCheck`)."""

from dataclasses import dataclass

import numpy as np

from drake_tail.drake.controllers import gains_for_duration
from drake_tail.drake.maneuver import run_plan
from drake_tail.drake.maneuver_result import ManeuverPlan
from drake_tail.drake.trajopt_result import OptimalManeuver
from drake_tail.model.limits import OptimalControlError

__all__ = ["TrackingCheck", "track_optimal"]


@dataclass
class TrackingCheck:
    """The closed-loop run of an optimal plan on the URDF plant (:func:`track_optimal`).

    ``checks`` per limit present: ``{"peak": .., "limit": .., "excess": .., "held": bool}``
    over the whole run (maneuver and settling). ``"torque"`` is checked on the *commanded*
    torque, ``"applied_torque"`` on the torque the plant applied (Drake clamps it at the URDF
    effort limit, so it holds by construction), the motor line on the applied torque and the
    measured hinge rate. ``torque_error`` is the largest difference between the applied torque
    and the plan's during the maneuver [N m].
    """

    limits_held: bool
    checks: dict
    commanded_torque_peak: float
    applied_torque_peak: float
    peak_hinge_rate: float
    final_body_angle_error: float
    final_body_rate: float
    tracking_error: float
    torque_error: float
    maneuver: object

    def summary(self) -> dict:
        return {
            "limits_held": self.limits_held,
            "checks": self.checks,
            "commanded_torque_peak": self.commanded_torque_peak,
            "applied_torque_peak": self.applied_torque_peak,
            "peak_hinge_rate": self.peak_hinge_rate,
            "final_body_angle_error": self.final_body_angle_error,
            "final_body_rate": self.final_body_rate,
            "tracking_error": self.tracking_error,
            "torque_error_vs_plan": self.torque_error,
            "simulated_time": float(self.maneuver.time[-1]),
            "wall_time": self.maneuver.wall_time,
        }


def track_optimal(opt: OptimalManeuver, *, gains=None, settle_time: "float | None" = None,
                  rtol: float = 1e-2, simulator_config=None, gravity: bool = False,
                  meshcat=None, log_period: "float | None" = None) -> TrackingCheck:
    """Run ``opt`` in closed loop on the URDF MultibodyPlant with the torque limit active.

    The run is :func:`drake_tail.drake.maneuver.run_plan` with a body-angle controller (eq. 19,
    feedback linearization) whose :class:`~drake_tail.drake.maneuver_result.ManeuverPlan`
    trajectory is :attr:`~drake_tail.drake.trajopt_result.OptimalManeuver.theta_trajectory` (C2
    quintic Hermite through the knots): with an exact model the feedforward
    ``D* thetaddot_d + C*`` reproduces the optimal torque, and the PD part (default
    :func:`~drake_tail.drake.controllers.gains_for_duration`) only removes interpolation and
    integration errors. The plant's effort limit is
    :attr:`drake_tail.model.limits.ActuatorLimits.torque_bound` (Drake clamps there); a plan
    made for a motor (``opt.motor``) runs with that motor's gearbox and rotor in the plant and
    its envelope before it (:class:`~drake_tail.drake.motor.MotorSystem`), and with its hinge
    range (``opt.hinge``; a joint limit when enforced).

    Args:
        opt: a feasible :class:`~drake_tail.drake.trajopt_result.OptimalManeuver`.
        gains: PD gains; settle_time: simulated time after the maneuver [s] (default T / 4).
        rtol: relative tolerance of the limit checks (torque, speed, motor line; hinge range in
            rad).
        simulator_config: default :func:`drake_tail.drake.diagrams.default_simulator_config`.
        gravity: simulate with gravity (off by default: it moves only the CoM, and the replay
            keeps the body in view).
        meshcat: a ``pydrake.geometry.Meshcat`` (e.g. :func:`drake_tail.viz.replay.start_meshcat`):
            a MeshcatVisualizer records the run and publishes the recording (then
            :func:`drake_tail.viz.replay.write_static_html` writes the replay).

    Raises:
        OptimalControlError: ``opt`` is not feasible.
    """
    if not opt.feasible:
        raise OptimalControlError(f"track_optimal: the plan is not feasible ({opt.reason})",
                                  field="opt")
    T = opt.duration
    settle_time = T / 4 if settle_time is None else float(settle_time)
    t_final = T + settle_time
    log_period = log_period or t_final / 2000
    limits = opt.limits
    plan = ManeuverPlan(controller="body-angle", duration=T, theta0=opt.theta0, q0=opt.q0,
                        body_rate=opt.body_rate, h0=opt.h0, theta_target=opt.theta_target,
                        q_target=None, trajectory=opt.theta_trajectory,
                        gains=gains or gains_for_duration(T))
    run = run_plan(opt.params, plan, t_final=t_final, torque_limit=limits.torque_bound,
                   gravity=gravity, log_period=log_period, simulator_config=simulator_config,
                   meshcat=meshcat, name="drake_tail_optimal_maneuver", motor=opt.motor,
                   hinge=opt.hinge)
    commanded, applied = run.commanded_torque, run.applied_torque
    checks = {}
    margins_cmd = limits.margins(commanded, run.qdot, run.q)
    margins_app = limits.margins(applied, run.qdot, run.q)
    peaks = {"torque": float(np.max(np.abs(commanded))), "speed": float(np.max(np.abs(run.qdot))),
             "q_min": float(np.min(run.q)), "q_max": float(np.max(run.q))}
    for name in limits.present():
        excess, scale = (margins_cmd if name == "torque" else margins_app)[name]
        if name == "motor_line":
            slope = limits.hinge_stall_torque / limits.hinge_free_speed
            line = np.abs(applied) + slope * np.abs(run.qdot)
            peak, bound = float(np.max(line)), limits.hinge_stall_torque
        else:
            peak = peaks[name]
            bound = {"torque": limits.torque_limit, "speed": limits.speed_limit,
                     "q_min": limits.q_min, "q_max": limits.q_max}[name]
        checks[name] = {"peak": peak, "limit": bound, "excess": excess,
                        "held": bool(excess <= rtol * scale)}
    if limits.torque_bound is not None:
        checks["applied_torque"] = {
            "peak": float(np.max(np.abs(applied))), "limit": limits.torque_bound,
            "excess": float(np.max(np.abs(applied)) - limits.torque_bound),
            "held": bool(np.max(np.abs(applied)) <= limits.torque_bound * (1 + 1e-9))}
    inside = run.time < T
    plan_tau = np.array([opt.torque_trajectory.value(s)[0, 0] for s in run.time[inside]])
    return TrackingCheck(
        limits_held=all(c["held"] for c in checks.values()), checks=checks,
        commanded_torque_peak=float(np.max(np.abs(commanded))),
        applied_torque_peak=float(np.max(np.abs(applied))),
        peak_hinge_rate=float(np.max(np.abs(run.qdot))),
        final_body_angle_error=float(run.theta[-1] - opt.theta_target),
        final_body_rate=float(run.thetadot[-1]),
        tracking_error=float(np.max(np.abs(run.theta - run.desired[:, 0]))),
        torque_error=float(np.max(np.abs(applied[inside] - plan_tau))),
        maneuver=run)

