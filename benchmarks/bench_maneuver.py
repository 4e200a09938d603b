"""Speed of one closed-loop body-angle maneuver: Drake (``simulation.simulate``) vs plain scipy.

The maneuver: the paper's tail (r = 0.4 m) rotates its body by 10 deg in 0.2 s from rest, tail
straight down, simulated to T + T/4 (simulate's default settle time). Both sides integrate the same
closed loop (eq. 19: the quintic plan + PD feedback, gains ``controllers.gains_for_duration``,
torque from ``dynamics.body_angle_inverse_dynamics``):

* Drake: the URDF MultibodyPlant + the plan's TrajectorySource + the BodyAngleController
  LeafSystem + loggers, error-controlled RK5, through :func:`drake_tail.drake.maneuver.simulate`
  (the momentum and CoM are read out from the logged states after the run);
* scipy: ``solve_ivp(method="DOP853")`` on the reduced model (``dynamics.accelerations``).

With an exact model the closed loop tracks the plan exactly, so the final body-angle error
theta(T_end) - (theta0 + dtheta) measures the integration error alone. For each configuration the
coarsest tolerance (Drake ``SimulatorConfig.accuracy``; scipy ``rtol = atol``) whose final error is
<= ``--target-error`` (default 1e-8 rad) is picked, then timed (median of ``--repeats``).

Drake's periodic logging ends an integration step at every log sample, so the logging period bounds
the step size; the table shows simulate's defaults (RK5 at accuracy 3e-8, a log sample after
every integrator step), a dense period ((T + settle) / 2000) and coarser ones.
Two "what-if" rows (not the package's code path) show the floor of a Python controller in a
Drake Diagram: the same law in a LeafSystem that evaluates the plan itself by Horner's rule (no
plan source, no singularity flag or plan logger), logged periodically or after every step. The
remaining cost of the package's row over them is its plan source, plan and singularity loggers
and the momentum read-out.

    python benchmarks/bench_maneuver.py [--repeats 7] [--target-error 1e-8]
"""

import argparse
import math
import statistics
import time

import numpy as np
from numpy.polynomial import polynomial as npoly
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput
from scipy.integrate import solve_ivp

from drake_tail.drake import controllers
from drake_tail.drake.maneuver import simulate
from drake_tail.drake.plant import make_plant
from drake_tail.model import dynamics
from drake_tail.model.params import paper_tail
from drake_tail.model.trajectories import quintic, quintic_coefficients

DURATION = 0.2
SETTLE = DURATION / 4  # simulate()'s default
T_FINAL = DURATION + SETTLE
DTHETA = math.radians(10.0)
Q0 = math.radians(90.0)
DENSE_LOG_PERIOD = T_FINAL / 2000  # a dense log (simulate()'s default logs every step)

DRAKE_ACCURACIES = (1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 1e-10)
SCIPY_TOLERANCES = (1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 1e-9, 1e-10)


def drake_config(accuracy: float, **kwargs) -> SimulatorConfig:
    return SimulatorConfig(integration_scheme="runge_kutta5", accuracy=accuracy,
                           max_step_size=0.01, use_error_control=True, **kwargs)


# ----------------------------------------------------------------------------- runners
def run_simulate(accuracy, log_period):
    """Drake through the package's simulate(); returns (final error, stats)."""
    cfg = None if accuracy is None else drake_config(accuracy)
    result = simulate(params=paper_tail(0.4), controller="body-angle", dtheta=DTHETA,
                      duration=DURATION, q0=Q0, simulator_config=cfg, log_period=log_period)
    s = result.summary()
    return s["final_body_angle_error"], {"advance": result.wall_time,
                                         "drift": s["momentum_drift"],
                                         "samples": len(result.time)}


class ScalarBodyAngleController(controllers.BodyAngleController):
    """What-if: eq. (19) with the same gains and plan, evaluated with scalar ``math`` (no numpy
    broadcasting, no errstate contexts, plan coefficients evaluated by Horner's rule). Valid away
    from the D* singularity only (the paper's tail has none)."""

    def __init__(self, params, trajectory, coefficients, duration, **kwargs):
        super().__init__(params, **kwargs)
        self.gains = kwargs["gains"]
        p = params
        self._k = p.mu * p.r * p.l
        self._m22 = p.M22
        self._a = p.I0 + p.I1 + p.mu * (p.l ** 2 + p.r ** 2)
        self._b = p.I1 + p.mu * p.l ** 2
        self._c = [float(x) for x in coefficients]
        self._c1 = [float(x) for x in npoly.polyder(coefficients)]
        self._c2 = [float(x) for x in npoly.polyder(coefficients, 2)]
        self._T = duration
        self._end = self._horner(self._c, duration)

    @staticmethod
    def _horner(c, s):
        value = 0.0
        for coefficient in reversed(c):
            value = value * s + coefficient
        return value

    def CalcHingeTorque(self, context, output):  # noqa: N802
        x = self.plant_state_input.Eval(context)
        i = self._indices
        theta, q, thetadot, qdot = x[i[2]], x[i[3]], x[i[6]], x[i[7]]
        t = context.get_time()
        if t < self._T:
            theta_d = self._horner(self._c, t)
            rate_d, accel_d = self._horner(self._c1, t), self._horner(self._c2, t)
        else:
            theta_d, rate_d, accel_d = self._end, 0.0, 0.0
        g = self.gains
        command = accel_d + g.kv * (rate_d - thetadot) + g.kp * (theta_d - theta)
        c, s = math.cos(q), math.sin(q)
        ks = self._k * s
        m11 = self._a + 2 * self._k * c
        m12 = self._b + self._k * c
        b1 = -ks * (qdot * qdot + 2 * qdot * thetadot)
        b2 = ks * thetadot * thetadot
        torque = (m12 - m11 * self._m22 / m12) * command + b2 - self._m22 * b1 / m12
        output.SetAtIndex(0, torque)


def run_manual(accuracy, log_mode):
    """What-if Drake Diagram: the scalar controller; ``log_mode`` is a period [s] or "step"
    (LogVectorOutput with period 0: a sample after every integrator step, no bound on the step
    size)."""
    params = paper_tail(0.4)
    builder = DiagramBuilder()
    plant, model, _ = make_plant(params, builder=builder)
    coefficients = quintic_coefficients(0.0, DTHETA, DURATION)
    controller = builder.AddSystem(ScalarBodyAngleController(
        params, quintic(0.0, DTHETA, DURATION), coefficients, DURATION,
        gains=controllers.gains_for_duration(DURATION),
        state_size=plant.num_multibody_states(), state_indices=model.state_indices()))
    builder.Connect(plant.get_state_output_port(), controller.plant_state_input)
    builder.Connect(controller.torque_output, plant.get_actuation_input_port())
    period = 0.0 if log_mode == "step" else log_mode  # 0: Drake's per-step publishing
    state_log = LogVectorOutput(plant.get_state_output_port(), builder, period)
    LogVectorOutput(controller.torque_output, builder, period)
    LogVectorOutput(plant.get_net_actuation_output_port(), builder, period)
    config = drake_config(accuracy)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ApplySimulatorConfig(config, simulator)
    context = simulator.get_mutable_context()
    model.set_state_with_momentum(plant.GetMyMutableContextFromRoot(context), theta=0.0, q=Q0)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(T_FINAL)
    advance = time.perf_counter() - start
    log = state_log.FindLog(context)
    theta_index = model.state_indices()[2]
    integrator = simulator.get_integrator()
    return float(log.data()[theta_index, -1] - DTHETA), {
        "advance": advance, "samples": log.num_samples(),
        "derivatives": integrator.get_num_derivative_evaluations(),
        "steps": integrator.get_num_steps_taken()}


def run_scipy(tolerance, n_eval=None):
    """Plain scipy DOP853 on the reduced model with the same control law."""
    params = paper_tail(0.4)
    gains = controllers.gains_for_duration(DURATION)
    c = quintic_coefficients(0.0, DTHETA, DURATION)
    c1, c2 = npoly.polyder(c), npoly.polyder(c, 2)
    evaluations = [0]

    def rhs(t, x):
        evaluations[0] += 1
        theta, q, thetadot, qdot = x
        if t < DURATION:
            theta_d = npoly.polyval(t, c)
            rate_d, accel_d = npoly.polyval(t, c1), npoly.polyval(t, c2)
        else:
            theta_d, rate_d, accel_d = DTHETA, 0.0, 0.0
        command = accel_d + gains.kv * (rate_d - thetadot) + gains.kp * (theta_d - theta)
        tau = dynamics.body_angle_inverse_dynamics(params, q, thetadot, qdot, command)
        thetaddot, qddot = dynamics.accelerations(params, q, thetadot, qdot, tau)
        return [thetadot, qdot, float(thetaddot), float(qddot)]

    t_eval = None if n_eval is None else np.linspace(0.0, T_FINAL, n_eval)
    start = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, T_FINAL), [0.0, Q0, 0.0, 0.0], method="DOP853", rtol=tolerance,
                    atol=tolerance, t_eval=t_eval)
    advance = time.perf_counter() - start
    h = dynamics.angular_momentum(params, sol.y[1], sol.y[2], sol.y[3])
    return float(sol.y[0, -1] - DTHETA), {"advance": advance, "derivatives": evaluations[0],
                                          "drift": float(np.max(np.abs(h - h[0]))),
                                          "samples": sol.t.size}


# ----------------------------------------------------------------------------- harness
def coarsest(candidates, run, target):
    """The first (coarsest) tolerance whose final error is <= target."""
    for tolerance in candidates:
        error, _ = run(tolerance)
        if abs(error) <= target:
            return tolerance
    raise RuntimeError(f"no tolerance in {candidates} reaches {target:g} rad")


def check_scalar_controller(samples=50, seed=0):
    """The what-if controller computes the package's torque (relative difference <= 1e-9) below
    the package's clamp."""
    params = paper_tail(0.4)
    builder = DiagramBuilder()
    plant, model, _ = make_plant(params, builder=builder)
    kwargs = dict(gains=controllers.gains_for_duration(DURATION),
                  state_size=plant.num_multibody_states(), state_indices=model.state_indices())
    plan = quintic(0.0, DTHETA, DURATION)
    ours = ScalarBodyAngleController(params, plan, quintic_coefficients(0.0, DTHETA, DURATION),
                                     DURATION, **kwargs)
    reference = controllers.BodyAngleController(params, **kwargs)
    rng = np.random.default_rng(seed)
    for _ in range(samples):
        x = np.zeros(plant.num_multibody_states())
        x[model.state_indices()[[2, 3, 6, 7]]] = rng.uniform([-0.5, -2, -2, -20], [0.5, 2, 2, 20])
        t = rng.uniform(0.0, T_FINAL)
        values = []
        for system in (ours, reference):
            context = system.CreateDefaultContext()
            context.SetTime(t)
            system.plant_state_input.FixValue(context, x)
            system.desired_input.FixValue(context, [plan.value(t)[0, 0],
                                                    plan.EvalDerivative(t, 1)[0, 0],
                                                    plan.EvalDerivative(t, 2)[0, 0]])
            values.append(system.torque_output.Eval(context)[0])
        if abs(values[1]) >= reference.singular_torque:
            continue  # the package clamps there; the what-if controller does not
        if abs(values[0] - values[1]) > 1e-9 * max(1.0, abs(values[1])):
            raise AssertionError(f"scalar controller {values[0]} != package {values[1]} N m")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed runs per row (median)")
    parser.add_argument("--target-error", type=float, default=1e-8,
                        help="final body-angle error every row must reach [rad]")
    args = parser.parse_args(argv)
    target = args.target_error
    check_scalar_controller()
    run_simulate(None, None)  # warm up (imports, URDF parsing caches)

    # Pick each row's coarsest tolerance meeting the target, then time all rows round-robin
    # (robust to load changes on a shared machine).
    specs = [("drake simulate(), defaults", "accuracy 3e-8, per-step log",
              lambda: run_simulate(None, None))]
    coarse_log = T_FINAL / 20
    for label, period in (("dense log", DENSE_LOG_PERIOD), ("log T_end/20", coarse_log),
                          ("log T_end", T_FINAL), ("log each step", 0.0)):
        acc = coarsest(DRAKE_ACCURACIES, lambda a, p=period: run_simulate(a, p), target)
        setting = f"accuracy {acc:g}, " + (f"log {period:.4g} s" if period else "per-step log")
        specs.append((f"drake simulate(), {label}", setting,
                      lambda a=acc, p=period: run_simulate(a, p)))
    acc = coarsest(DRAKE_ACCURACIES, lambda a: run_manual(a, coarse_log), target)
    specs.append(("what-if: scalar controller", f"accuracy {acc:g}, log {coarse_log:.4g} s",
                  lambda a=acc: run_manual(a, coarse_log)))
    acc = coarsest(DRAKE_ACCURACIES, lambda a: run_manual(a, "step"), target)
    specs.append(("what-if: scalar ctrl, log each step", f"accuracy {acc:g}, per-step log",
                  lambda a=acc: run_manual(a, "step")))
    tol = coarsest(SCIPY_TOLERANCES, run_scipy, target)
    specs.append(("scipy DOP853", f"rtol = atol = {tol:g}", lambda t=tol: run_scipy(t)))
    n_eval = round(T_FINAL / DENSE_LOG_PERIOD) + 1
    tol_dense = coarsest(SCIPY_TOLERANCES, lambda t: run_scipy(t, n_eval), target)
    specs.append((f"scipy DOP853, t_eval {n_eval} pts", f"rtol = atol = {tol_dense:g}",
                  lambda t=tol_dense: run_scipy(t, n_eval)))

    totals = [[] for _ in specs]
    advances = [[] for _ in specs]
    last = [None] * len(specs)
    for _ in range(args.repeats):
        for k, (_, _, run) in enumerate(specs):
            start = time.perf_counter()
            error, stats = run()
            totals[k].append(time.perf_counter() - start)
            advances[k].append(stats["advance"])
            last[k] = (error, stats)
    median = [statistics.median(t) for t in totals]
    index = {name: k for k, (name, _, _) in enumerate(specs)}

    print(f"Closed-loop body-angle maneuver, paper tail r = 0.4 m, 10 deg in {DURATION} s, "
          f"simulated to {T_FINAL} s; target |final error| <= {target:g} rad; "
          f"median of {args.repeats} (total = build + integrate + read logs; advance = "
          "integration only).")
    header = (f"{'configuration':<37} {'setting':<32} {'total [ms]':>10} {'advance [ms]':>12} "
              f"{'final err [rad]':>15} {'derivs':>7} {'samples':>7}")
    print(header)
    print("-" * len(header))
    for k, (name, setting, _) in enumerate(specs):
        error, stats = last[k]
        derivs = stats.get("derivatives")
        print(f"{name:<37} {setting:<32} {median[k] * 1e3:>10.1f} "
              f"{statistics.median(advances[k]) * 1e3:>12.1f} {error:>15.2e} "
              f"{'' if derivs is None else derivs:>7} {stats.get('samples', ''):>7}")
    t_scipy = median[index["scipy DOP853"]]
    print()
    for label, name in (
            ("drake simulate(), log each step", "drake simulate(), log each step"),
            ("drake simulate(), log T_end/20", "drake simulate(), log T_end/20"),
            ("drake simulate(), defaults", "drake simulate(), defaults"),
            ("what-if scalar ctrl, per-step log", "what-if: scalar ctrl, log each step")):
        print(f"ratio {label:<34} / scipy DOP853: {median[index[name]] / t_scipy:6.2f}")
    print("target: Drake no slower than 2x scipy")


if __name__ == "__main__":
    main()
