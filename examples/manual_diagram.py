"""Wire the closed-loop body-angle maneuver by hand (what ``drake_tail.drake.maneuver.simulate``
does).

The paper's tail (r = 0.4 m) rotates its body by 10 deg in 0.2 s from rest, tail straight down
(paper VI.A). The Diagram, built here system by system:

    MultibodyPlant (URDF template) --state--> BodyAngleController (eq. 19) --hinge_torque--+
          ^                                                                                 |
          +--------------------------------- actuation ------------------------------------+

the plan from a TrajectorySource (the quintic and its first two derivatives), and
LogVectorOutput loggers on the plant state, the plan, the commanded torque and the torque the plant
actually applied (its net_actuation output). The logs are plotted to a PNG.

    python examples/manual_diagram.py --output maneuver.png
"""

import argparse
import math

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource  # noqa: E402

from drake_tail.drake import controllers  # noqa: E402
from drake_tail.drake import plant as models  # noqa: E402
from drake_tail.model import trajectories  # noqa: E402
from drake_tail.model.params import paper_tail  # noqa: E402

DTHETA = math.radians(10.0)   # the paper's maneuver: 10 deg
Q0 = math.radians(90.0)       # tail straight down


def build_and_run(*, duration=0.2, dtheta=DTHETA, q0=Q0,
                  settle_time=0.05, log_period=1e-3):
    """Build the Diagram, simulate ``duration + settle_time`` seconds, return the logs."""
    params = paper_tail(r=0.4)
    builder = DiagramBuilder()
    plant, model, _ = models.make_plant(params, builder=builder)

    # Plan: theta from 0 to dtheta at rest in `duration` (quintic, paper V.B), PD gains from T.
    plan = trajectories.quintic(0.0, dtheta, duration)
    # Drake's TrajectorySource outputs [theta_d, theta_d', theta_d''], the controller's
    # desired_state.
    source = builder.AddSystem(TrajectorySource(plan, output_derivative_order=2))
    controller = builder.AddSystem(controllers.BodyAngleController(
        params, gains=controllers.gains_for_duration(duration),
        state_size=plant.num_multibody_states(), state_indices=model.state_indices()))
    builder.Connect(plant.get_state_output_port(), controller.GetInputPort("plant_state"))
    builder.Connect(source.get_output_port(), controller.GetInputPort("desired_state"))
    builder.Connect(controller.GetOutputPort("hinge_torque"), plant.get_actuation_input_port())

    state_log = LogVectorOutput(plant.get_state_output_port(), builder, log_period)
    plan_log = LogVectorOutput(source.get_output_port(), builder, log_period)
    command_log = LogVectorOutput(controller.GetOutputPort("hinge_torque"), builder, log_period)
    applied_log = LogVectorOutput(plant.get_net_actuation_output_port(), builder, log_period)
    diagram = builder.Build()

    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-8)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    model.set_state_with_momentum(plant_context, theta=0.0, q=q0, qdot=0.0, h0=0.0)
    simulator.AdvanceTo(duration + settle_time)

    indices = model.state_indices()  # [x, z, theta, q, xdot, zdot, thetadot, qdot]
    states = state_log.FindLog(context)
    return {
        "time": states.sample_times(),
        "theta": states.data()[indices[2]],
        "q": states.data()[indices[3]],
        "qdot": states.data()[indices[7]],
        "theta_planned": plan_log.FindLog(context).data()[0],
        "command_time": command_log.FindLog(context).sample_times(),
        "commanded_torque": command_log.FindLog(context).data()[0],
        "applied_time": applied_log.FindLog(context).sample_times(),
        "applied_torque": applied_log.FindLog(context).data()[0],
        "target": dtheta,
    }


def plot_logs(logs, path):
    fig = Figure(figsize=(9, 6), layout="constrained")
    ax = fig.subplots(3, 1, sharex=True)
    ax[0].plot(logs["time"], np.degrees(logs["theta"]), label=r"body $\theta$")
    ax[0].plot(logs["time"], np.degrees(logs["theta_planned"]), "--", label="plan")
    ax[0].plot(logs["time"], np.degrees(logs["q"]), label="hinge $q$")
    ax[0].set_ylabel("angle [deg]")
    ax[0].legend()
    ax[1].plot(logs["command_time"], logs["commanded_torque"], label="commanded")
    ax[1].plot(logs["applied_time"], logs["applied_torque"], ":", label="applied (net_actuation)")
    ax[1].set_ylabel("hinge torque [N m]")
    ax[1].legend()
    ax[2].plot(logs["time"], logs["qdot"])
    ax[2].set_ylabel(r"hinge rate $\dot q$ [rad/s]")
    ax[2].set_xlabel("time [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.savefig(path)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", default="manual_diagram.png", help="PNG to write")
    parser.add_argument("--duration", type=float, default=0.2, help="maneuver time [s]")
    parser.add_argument("--settle-time", type=float, default=0.05,
                        help="simulated time after the maneuver [s]")
    args = parser.parse_args(argv)
    logs = build_and_run(duration=args.duration, settle_time=args.settle_time)
    plot_logs(logs, args.output)
    error = logs["theta"][-1] - logs["target"]
    print(f"final body angle {math.degrees(logs['theta'][-1]):.6f} deg "
          f"(error {error:.2e} rad), peak torque {np.max(np.abs(logs['applied_torque'])):.3f} N m; "
          f"wrote {args.output}")


if __name__ == "__main__":
    main()
