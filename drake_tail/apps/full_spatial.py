"""``drake-tail spatial cone|maneuver|reorient --plant full``: the 2-DOF tail (cone, maneuver) or
the three reaction wheels (reorient) on the full multibody robot of a robot file's ``model:``
section beside the spatial template
(:func:`drake_tail.drake.robot_model.full_spatial.simulate_full_spatial`), with the Meshcat replay
of the full robot when asked."""

import numpy as np
from pydrake.math import RollPitchYaw, RotationMatrix

from drake_tail.analysis.cone_planner import PlanningError, plan_cone_reorientation
from drake_tail.apps.full_flight import full_plant_inputs
from drake_tail.apps.outputs import start_replay, write_output
from drake_tail.drake.robot_model.full_plant import LEG_KD, LEG_KP
from drake_tail.drake.robot_model.full_spatial import simulate_full_spatial
from drake_tail.drake.robot_model.parse import RobotModelError, robot_file_error
from drake_tail.io.model_import import prepare_robot_model
from drake_tail.model.actuator import Motor
from drake_tail.model.robot import Robot
from drake_tail.model.robot_hardware import HingeRange
from drake_tail.model.spatial_params import SpatialParams
from drake_tail.viz.replay import write_static_html
from drake_tail.viz.spatial import plot_spatial

__all__ = ["run_full_spatial"]


def run_full_spatial(kind: str, *, robot: Robot, params: SpatialParams, legs: str = "pd",
                     kp: float = LEG_KP, kd: float = LEG_KD, motor: "Motor | None" = None,
                     torque_limit: "float | None" = None, hinge: "HingeRange | None" = None,
                     html=None, plot=None, **inputs) -> dict:
    """Run ``kind`` (``"cone"``, ``"maneuver"`` or ``"reorient"``, ``inputs`` as
    :func:`~drake_tail.drake.robot_model.full_spatial.simulate_full_spatial` takes them; a tail2
    reorientation's cone loops planned on the template's body by
    :func:`~drake_tail.analysis.cone_planner.plan_cone_reorientation`, reported as ``plan``)
    on the full robot and the template; ``html``/``plot``: the full robot's replay and figure
    (:func:`drake_tail.viz.spatial.plot_spatial`), or None.

    Returns:
        :meth:`~drake_tail.drake.robot_model.full_spatial.FullSpatial.summary` with ``outputs``
        and ``inputs`` (the full plant's own: plant, legs, leg gains, model, base, mount,
        forward axis, flight pose; value, unit, source).

    Raises:
        DrakeTailError: a bad input (named); a robot without a ``model:`` section.
    """
    if robot is None or robot.model is None:
        raise RobotModelError("plant: --plant full needs a robot file with a model: section",
                              field="plant")
    source = prepare_robot_model(robot.model)
    meshcat = start_replay(html)
    spec = robot.model
    plans = []
    if kind == "reorient" and params.appendage == "tail2":
        target = np.asarray(inputs.get("target", (0.0, 0.0, 0.0)), dtype=float)
        if target.shape == (3,):
            target = RotationMatrix(RollPitchYaw(target)).matrix()

        def planner(template_params):
            """The cone loops on the template's body (the model's), kept for the summary."""
            plan = plan_cone_reorientation(template_params, target)
            if plan.loop.cycles == 0:
                raise PlanningError("target: equals the start attitude; nothing to plan")
            plans.append(plan)
            return plan.loop
        inputs = dict(inputs, planner=planner)
    try:
        run = simulate_full_spatial(kind, params, source, spec, legs=legs, kp=kp, kd=kd,
                                    motor=motor, torque_limit=torque_limit, hinge=hinge,
                                    meshcat=meshcat, **inputs)
    except RobotModelError as err:
        raise robot_file_error(err) from None
    summary = run.summary()
    if plans:
        summary["plan"] = plans[0].as_dict()
        summary["feasible"] = bool(summary["feasible"] and plans[0].feasible)
    summary["warnings"] = list(source.warnings) + summary["warnings"]
    outputs = {"html": None, "plot": None}
    if html is not None:
        write_output(outputs, "html", html, lambda: write_static_html(meshcat, html))
    if plot is not None:  # the full robot's time histories
        write_output(outputs, "plot", plot, lambda: plot_spatial(run.full, plot))
    summary["outputs"] = outputs
    summary["inputs"] = full_plant_inputs(spec, run.robot, source, legs=legs, kp=kp, kd=kd)
    return summary
