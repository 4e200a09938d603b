"""``drake-tail spatial``: the body in 3D, one job per subcommand (the simulation, its summary
and the optional 3D Meshcat replay, written atomically once the simulation has succeeded).

* :func:`run_cone` - tail loops around a cone at zero momentum
  (:func:`drake_tail.drake.spatial_sim.simulate_cone`).
* :func:`run_spatial_maneuver` - the planar pitch maneuver on the 3D plant
  (:func:`drake_tail.drake.spatial_sim.simulate_spatial_maneuver`).
* :func:`run_reorientation` - rest-to-rest reorientation: wheels3 on SO(3)
  (:func:`drake_tail.drake.spatial_sim.simulate_reorientation`), tail2 by planned cone loops
  (:func:`drake_tail.analysis.cone_planner.reorient_with_tail`).

Each takes the user's actuator: ``motor`` (one :class:`~drake_tail.model.actuator.Motor` at every
actuated joint: gearbox and rotor in the plant, its envelope before it) and ``torque_limit`` (the
effort limit of every actuator [N m]); the summary says whether a request was clipped
(``saturated``, ``motor_envelope_exceeded``, ``clipped``). With a 2-DOF tail, ``hinge`` (the
robot's hinge range) is checked on the tail's pitch joint (``hinge_range_exceeded``).
"""


from drake_tail.analysis.cone_planner import reorient_with_tail
from drake_tail.apps.outputs import start_replay, write_output
from drake_tail.drake.spatial_sim import (
    simulate_cone,
    simulate_reorientation,
    simulate_spatial_maneuver,
)
from drake_tail.model.actuator import Motor
from drake_tail.model.robot_hardware import HingeRange
from drake_tail.model.spatial_params import SpatialParams
from drake_tail.viz.replay import write_static_html
from drake_tail.viz.spatial import plot_spatial

__all__ = ["run_cone", "run_reorientation", "run_spatial_maneuver"]


def _finish(result, meshcat, html, plot) -> dict:
    outputs = {"html": None, "plot": None}
    if html is not None:
        write_output(outputs, "html", html, lambda: write_static_html(meshcat, html))
    if plot is not None:
        write_output(outputs, "plot", plot, lambda: plot_spatial(result, plot))
    return {**result.summary(), "outputs": outputs}


def run_cone(*, params: SpatialParams, cone_angle: float, cycles: float, period: float,
             motor: "Motor | None" = None, torque_limit: "float | None" = None,
             hinge: "HingeRange | None" = None, html=None,
             plot=None) -> dict:
    """Tail loops around a cone of half-angle ``cone_angle`` [rad], ``cycles`` times of
    ``period`` [s] each, from rest at zero momentum, with ``motor`` at both tail joints and the
    effort limit ``torque_limit`` [N m] (None: ideal, unlimited).

    Returns:
        The :class:`~drake_tail.drake.spatial_result.SpatialResult` summary plus ``outputs``
        (the replay and the figure (``plot``, :func:`drake_tail.viz.spatial.plot_spatial`)
        written, or None).
    """
    meshcat = start_replay(html)
    result = simulate_cone(params=params, cone_angle=cone_angle, cycles=cycles, period=period,
                           motor=motor, torque_limit=torque_limit, hinge=hinge,
                           meshcat=meshcat)
    return _finish(result, meshcat, html, plot)


def run_spatial_maneuver(*, params: SpatialParams, pitch: float, duration: float, q0: float,
                         motor: "Motor | None" = None, torque_limit: "float | None" = None,
                         hinge: "HingeRange | None" = None, html=None,
                         plot=None) -> dict:
    """A rest-to-rest body pitch change ``pitch`` [rad] in ``duration`` [s] from the tail pitch
    angle ``q0`` [rad] (eq. 19 on the 3D plant), with ``motor`` at both tail joints and the
    effort limit ``torque_limit`` [N m].

    Returns:
        The summary plus ``outputs``.
    """
    meshcat = start_replay(html)
    result = simulate_spatial_maneuver(params=params, pitch=pitch, duration=duration, q0=q0,
                                       motor=motor, torque_limit=torque_limit, hinge=hinge,
                                       meshcat=meshcat)
    return _finish(result, meshcat, html, plot)


def run_reorientation(*, params: SpatialParams, target, duration: float,
                      torque_limit: "float | None" = None, motor: "Motor | None" = None,
                      hinge: "HingeRange | None" = None, html=None,
                      plot=None) -> dict:
    """Reorient the body from level to ``target`` (roll, pitch, yaw [rad]) at zero momentum in
    ``duration`` [s]: three wheels by the SO(3) controller, a 2-DOF tail by planned cone loops;
    ``motor`` at every actuated joint, effort limit ``torque_limit`` [N m].

    Returns:
        The summary plus ``outputs`` and, for the tail, ``plan`` (the cone-loop plan's fields).
    """
    meshcat = start_replay(html)
    plan = None
    if params.appendage == "wheels3":
        result = simulate_reorientation(params=params, target=target, duration=duration,
                                        torque_limit=torque_limit, motor=motor, meshcat=meshcat)
    else:
        plan, result = reorient_with_tail(params=params, target=target, duration=duration,
                                          torque_limit=torque_limit, motor=motor, hinge=hinge,
                                          meshcat=meshcat)
    out = _finish(result, meshcat, html, plot)
    out["plan"] = None if plan is None else plan.as_dict()
    return out
