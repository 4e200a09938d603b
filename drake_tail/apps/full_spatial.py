"""``drake-tail spatial cone|maneuver --plant full``: the 2-DOF tail on the full multibody robot
of a robot file's ``model:`` section beside the spatial template
(:func:`drake_tail.drake.robot_model.full_spatial.simulate_full_spatial`), with the Meshcat replay
of the full robot when asked."""

from drake_tail.apps.outputs import start_replay, write_output
from drake_tail.drake.robot_model.full_plant import LEG_KD, LEG_KP
from drake_tail.drake.robot_model.full_spatial import simulate_full_spatial
from drake_tail.drake.robot_model.parse import RobotModelError
from drake_tail.io.model_import import prepare_robot_model
from drake_tail.model.actuator import Motor
from drake_tail.model.robot import HingeRange, Robot
from drake_tail.model.spatial_params import SpatialParams
from drake_tail.viz.replay import write_static_html
from drake_tail.viz.spatial import plot_spatial

__all__ = ["run_full_spatial"]


def run_full_spatial(kind: str, *, robot: Robot, params: SpatialParams, legs: str = "pd",
                     kp: float = LEG_KP, kd: float = LEG_KD, motor: "Motor | None" = None,
                     torque_limit: "float | None" = None, hinge: "HingeRange | None" = None,
                     html=None, plot=None, **inputs) -> dict:
    """Run ``kind`` (``"cone"`` or ``"maneuver"``, ``inputs`` as the spatial simulations take
    them) on the full robot and the template; ``html``/``plot``: the full robot's replay and
    figure (:func:`drake_tail.viz.spatial.plot_spatial`), or None.

    Returns:
        :meth:`~drake_tail.drake.robot_model.full_spatial.FullSpatial.summary` with ``outputs``.

    Raises:
        DrakeTailError: a bad input (named); a robot without a ``model:`` section.
    """
    if robot is None or robot.model is None:
        raise RobotModelError("plant: --plant full needs a robot file with a model: section",
                              field="plant")
    source = prepare_robot_model(robot.model)
    meshcat = start_replay(html)
    run = simulate_full_spatial(kind, params, source, robot.model, legs=legs, kp=kp, kd=kd,
                                motor=motor, torque_limit=torque_limit, hinge=hinge,
                                meshcat=meshcat, **inputs)
    summary = run.summary()
    summary["warnings"] = list(source.warnings) + summary["warnings"]
    outputs = {"html": None, "plot": None}
    if html is not None:
        write_output(outputs, "html", html, lambda: write_static_html(meshcat, html))
    if plot is not None:  # the full robot's time histories
        write_output(outputs, "plot", plot, lambda: plot_spatial(run.full, plot))
    summary["outputs"] = outputs
    return summary
