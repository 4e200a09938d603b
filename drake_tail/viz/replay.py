"""Meshcat recordings -> self-contained HTML replays (``Meshcat.StaticHtml``).

The HTML embeds Meshcat's viewer and the recorded animation; it plays offline in a browser.
Meshcat is always started on a free port (``MeshcatParams(port=0)``) on localhost, without its
``Meshcat listening for connections at http://localhost:PORT`` line (Drake's INFO log): a replay
is a file, nobody connects to the server.
"""

import logging
import math
from pathlib import Path

from pydrake.geometry import Box, Meshcat, MeshcatParams, MeshcatVisualizer, Rgba
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_tail.drake.diagrams import (
    add_controlled_template,
    default_simulator_config,
    set_initial_state,
)
from drake_tail.drake.maneuver import collect_result, plan_maneuver
from drake_tail.drake.plant import add_template
from drake_tail.drake.step_budget import budget_error, budget_monitor
from drake_tail.io.files import atomic_write_text
from drake_tail.model import bounds

__all__ = ["MeshcatUnavailable", "start_meshcat", "write_static_html", "record_side_by_side"]


class MeshcatUnavailable(RuntimeError):
    """Meshcat could not start (e.g. no loopback networking)."""


def start_meshcat():
    """A Meshcat server on a free localhost port (raises :class:`MeshcatUnavailable`)."""
    params = MeshcatParams()
    params.port = 0
    params.host = "localhost"
    drake_log = logging.getLogger("drake")  # pydrake forwards Drake's log here
    level = drake_log.level
    drake_log.setLevel(max(level, logging.WARNING))
    try:
        return Meshcat(params)
    except RuntimeError as err:
        raise MeshcatUnavailable(f"Meshcat could not start: {err}") from None
    finally:
        drake_log.setLevel(level)


def write_static_html(meshcat, path) -> Path:
    """Write Meshcat's self-contained HTML (scene + published recording) to ``path`` atomically."""
    return atomic_write_text(path, meshcat.StaticHtml())


def record_side_by_side(designs, *, dtheta: float = math.radians(10.0), duration: float = 0.2,
                        q0: float = math.radians(90.0), controller: str = "body-angle",
                        settle_time: "float | None" = None, spacing: float = 1.8,
                        meshcat=None, hop: bool = True, simulator_config=None):
    """Simulate several designs in ONE MultibodyPlant and Meshcat scene, side by side along x.

    Args:
        designs: ``[(label, TemplateParams), ...]``; each gets its own controller and loggers.
        dtheta, duration, q0, controller, settle_time: the maneuver (see
            :func:`drake_tail.drake.maneuver.simulate`).
        spacing: distance between the templates' starting positions along x [m].
        meshcat: a Meshcat to draw into (default: :func:`start_meshcat`).
        hop: launch each system CoM upward at g (T + settle) / 2 so it lands where it started
            (gravity is on; it does not change the relative motion).

    Returns:
        ``(meshcat, {label: ManeuverResult})`` with the recording published in ``meshcat``.
    """
    meshcat = meshcat or start_meshcat()
    settle_time = duration / 4 if settle_time is None else settle_time
    t_final = bounds.check("t_final", duration + settle_time, name="duration + settle_time")
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    models = []
    for label, params in designs:
        model = add_template(plant, params, model_name=label)
        models.append((label, params, model))
    plant.Finalize()
    controlled = []
    for label, params, model in models:
        plan = plan_maneuver(params, controller=controller, dtheta=dtheta, duration=duration,
                             q0=q0)
        controlled.append((label, params, plan, add_controlled_template(
            builder, plant, model, controller=plan.controller, gains=plan.gains,
            trajectory=plan.trajectory, bang_bang_torque=plan.bang_bang_torque,
            duration=plan.duration, log_period=t_final / 1000, per_instance=True)))
    visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ApplySimulatorConfig(simulator_config or default_simulator_config(), simulator)
    root = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(root)
    vz = 9.81 * t_final / 2 if hop else 0.0
    for k, (_, _, plan, ct) in enumerate(controlled):
        set_initial_state(ct, plant_context, theta0=plan.theta0, q0=plan.q0, h0=plan.h0,
                          x=k * spacing, com_velocity=(0.0, vz))
    meshcat.Delete()
    for k, (label, _, _, _) in enumerate(controlled):
        meshcat.SetObject(f"/labels/{label}", _label_geometry(), _label_color(k))
        meshcat.SetTransform(f"/labels/{label}", RigidTransform([k * spacing, 0.0, -0.45]))
    center = 0.5 * spacing * (len(controlled) - 1)
    meshcat.SetCameraPose(camera_in_world=[center - 0.3, -2.6, 0.25],
                          target_in_world=[center - 0.3, 0.0, 0.0])  # side view of the x-z plane
    visualizer.StartRecording()
    simulator.Initialize()
    budget = {}
    simulator.set_monitor(budget_monitor(simulator, diagram, t_final=t_final,
                                         log_period=t_final / 1000, record=budget))
    try:
        simulator.AdvanceTo(t_final)
    except RuntimeError:
        if budget.get("over"):
            raise budget_error(budget, t=root.get_time(), t_final=t_final) from None
        raise
    visualizer.StopRecording()
    visualizer.PublishRecording()
    results = {label: collect_result(ct, root, plan=plan, params=params, torque_limit=None)
               for label, params, plan, ct in controlled}
    return meshcat, results


def _label_geometry():
    return Box(0.3, 0.05, 0.02)


def _label_color(k):
    return [Rgba(0.1, 0.1, 0.1, 1.0), Rgba(0.8, 0.1, 0.1, 1.0)][k % 2]
