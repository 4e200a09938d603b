"""The batch engine's inputs from what the Drake flight reads: a
:class:`~drake_tail.analysis.batch.FlightBatch` of flight scenarios
(:func:`batch_from_scenarios`, the Monte Carlo studies) or of maneuvers
(:func:`maneuver_batch`, the sweeps), with the same designs, plans, gains, noise, motor and
estimator as the Diagram of each.

Units: SI, radians.
"""

import math

import numpy as np

from drake_tail.analysis.batch import BatchError, FlightBatch, sample_count
from drake_tail.analysis.batch_control import DesignArrays, Plan
from drake_tail.analysis.batch_estimator import estimator_from_scenarios
from drake_tail.drake.controllers import gains_for_duration
from drake_tail.drake.flight import flight_measurement
from drake_tail.drake.sensing import noise_sequence
from drake_tail.model.flight_phase import flight_time

__all__ = ["true_liftoff_rate", "batch_from_scenarios", "maneuver_batch"]


def true_liftoff_rate(s) -> float:
    """The true lift-off pitch rate [rad/s] of a resolved flight scenario: the planned rate with
    its relative error and its offset, ``body_rate (1 + liftoff_rate_error) +
    liftoff_rate_offset``."""
    return s.body_rate * (1.0 + s.liftoff_rate_error) + getattr(s, "liftoff_rate_offset", 0.0)


def batch_from_scenarios(scenarios, *, resolved: bool = False,
                         noise_draws=noise_sequence) -> FlightBatch:
    """The :class:`FlightBatch` of flight scenarios
    (:class:`~drake_tail.drake.flight_scenario.FlightScenario`, resolved here) that share one
    control rate, delay and motor: the same inputs the Drake flight reads, with each scenario's
    noise drawn from its ``seed`` by ``noise_draws``. ``resolved=True`` says the scenarios already
    are (:meth:`~drake_tail.drake.flight_scenario.FlightScenario.resolved`).

    Raises:
        BatchError: the scenarios do not share control rate, delay and motor, or one asks for
            enforced hinge stops (a joint limit of the Drake plant; the batch engine has none).
    """
    resolved = list(scenarios) if resolved else [s.resolved() for s in scenarios]
    if not resolved:
        raise BatchError("scenarios: none given", field="scenarios")
    first = resolved[0]
    for name in ("control_rate", "delay"):
        values = {getattr(s, name) for s in resolved}
        if len(values) > 1:
            raise BatchError(f"{name}: one batch needs one value, got {sorted(values)}",
                             field=name)
    motor = getattr(first, "motor", None)
    if any(getattr(s, "motor", None) != motor for s in resolved):
        raise BatchError("motor: one batch needs one motor", field="motor")
    if any(getattr(s, "hinge_enforce", False) for s in resolved):
        raise BatchError("hinge_enforce: enforced hinge stops are a joint limit of the Drake "
                         "plant; the batch engine has none (fly these on the Drake engine)",
                         field="hinge_enforce")
    end = np.array([flight_time(s.vz, z0=s.com_height, z_td=s.touchdown_height)
                    for s in resolved])
    maneuver = np.array([getattr(s, "maneuver_time", None) or t for s, t in zip(resolved, end)])
    gains = [s.gains or gains_for_duration(t) for s, t in zip(resolved, maneuver)]
    measurements = [flight_measurement(s) for s in resolved]
    period = measurements[0].control_period
    noise_period = measurements[0].noise_sample_period
    std = np.array([m.noise_std for m in measurements], dtype=float)
    noise = None
    if np.any(std > 0):
        count = sample_count(float(end.max()), noise_period) + 1
        noise = np.stack([noise_draws(s.seed, count) for s in resolved])
    planned = np.array([s.body_rate for s in resolved])
    batch = FlightBatch(
        plant=DesignArrays.from_params([s.params for s in resolved]),
        ctrl=DesignArrays.from_params([s.controller_params for s in resolved]),
        theta0=np.array([s.theta0 for s in resolved]), q0=np.array([s.q0 for s in resolved]),
        true_rate=np.array([true_liftoff_rate(s) for s in resolved]),
        plan=Plan(theta0=[s.theta0 for s in resolved],
                  target=[s.touchdown_pitch for s in resolved], duration=maneuver,
                  start_rate=planned),
        kp=np.array([g.kp for g in gains]), kv=np.array([g.kv for g in gains]), end_time=end,
        period=period, noise_period=noise_period, delay_steps=measurements[0].delay_steps,
        noise_std=std, noise=noise,
        torque_limit=np.array([math.inf if s.torque_limit is None else s.torque_limit
                               for s in resolved]),
        motor=motor, q_min=np.array([s.q_min for s in resolved]),
        q_max=np.array([s.q_max for s in resolved]),
        estimator=estimator_from_scenarios(resolved, measurements))
    return batch.check()


def maneuver_batch(params_list, *, dtheta=0.0, duration, q0, theta0=0.0, body_rate=0.0,
                   settle_time=0.0, model_params=None, controller: str = "body-angle",
                   hinge_sweep=-math.pi, intervals: int = 200) -> FlightBatch:
    """N maneuvers under continuous-time control, as :func:`drake_tail.drake.maneuver.simulate`
    flies them (no noise, delay or limit): from pitch ``theta0`` at rate ``body_rate`` with the
    hinge at rest at ``q0``, the quintic to ``theta0 + dtheta`` (body-angle, eq. 19) or to
    ``q0 + hinge_sweep`` (tail-angle, eqs. 16-17) at rest in ``duration``, simulated to
    ``duration + settle_time``, gains :func:`~drake_tail.drake.controllers.gains_for_duration`
    of the duration.

    Args:
        params_list: the designs (:class:`~drake_tail.model.params.TemplateParams`).
        dtheta, duration, q0, theta0, body_rate, settle_time, hinge_sweep: one value or one per
            design [rad, s, rad, rad, rad/s, s, rad].
        controller: ``"body-angle"`` or ``"tail-angle"``.
        model_params: the controllers' models (default the designs).
        intervals: the integration grid: the shortest run is cut into this many intervals
            (each into RK4 steps of at most ``max_step``).
    """
    params_list = list(params_list)
    n = len(params_list)
    if n == 0:
        raise BatchError("params_list: no designs", field="params_list")
    dtheta, duration, q0, theta0, body_rate, settle_time, hinge_sweep = (
        np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()
        for v in (dtheta, duration, q0, theta0, body_rate, settle_time, hinge_sweep))
    if controller == "tail-angle":
        plan = Plan(theta0=q0, target=q0 + hinge_sweep, duration=duration, start_rate=0.0)
    else:
        plan = Plan(theta0=theta0, target=theta0 + dtheta, duration=duration,
                    start_rate=body_rate)
    gains = [gains_for_duration(float(t)) for t in duration]
    end = duration + settle_time
    return FlightBatch(
        plant=DesignArrays.from_params(params_list),
        ctrl=DesignArrays.from_params(model_params or params_list),
        theta0=theta0, q0=q0, true_rate=body_rate,
        plan=plan, kp=np.array([g.kp for g in gains]), kv=np.array([g.kv for g in gains]),
        end_time=end, period=None, noise_period=float(np.min(end)) / intervals, delay_steps=0,
        noise_std=np.zeros((n, 4)), noise=None, torque_limit=np.full(n, math.inf), motor=None,
        q_min=np.full(n, -math.inf), q_max=np.full(n, math.inf),
        controller=controller).check()
