"""Self-contained 3D Meshcat HTML replays of the spatial templates: a cone loop of the 2-DOF tail
(the falling cat's geometric phase) and a reorientation (three wheels or tail loops).

Meshcat starts on a free localhost port (:func:`drake_tail.viz.replay.start_meshcat`); the recording
is written with ``Meshcat.StaticHtml`` (:func:`drake_tail.viz.replay.write_static_html`) and plays
offline. The camera is a perspective view from behind, left and above, so roll, pitch and yaw
are all visible; the body carries a green marker on its left side and a blue one on top.
"""

import math
from pathlib import Path

from drake_tail.analysis.cone_planner import reorient_with_tail
from drake_tail.drake.spatial_sim import simulate_cone, simulate_reorientation
from drake_tail.model.spatial_params import paper_spatial_tail, paper_spatial_wheels
from drake_tail.viz.replay import MeshcatUnavailable, start_meshcat, write_static_html

__all__ = ["DEFAULT_TARGET", "MeshcatUnavailable", "record_cone", "record_reorientation"]

DEFAULT_TARGET = (math.radians(20.0), 0.0, 0.0)  # a 20 deg roll [rad]


def record_cone(path, *, params=None, cone_angle: float = math.radians(45.0),
                cycles: float = 2.0, period: float = 1.0, meshcat=None, **kwargs):
    """Simulate a cone loop (:func:`~drake_tail.drake.spatial_sim.simulate_cone`) into Meshcat and
    write the replay to ``path`` (HTML). ``kwargs`` go to the simulation (e.g. ``motor``,
    ``torque_limit``: the user's actuator at both tail joints). Raises
    :class:`MeshcatUnavailable` if Meshcat cannot start.

    Returns:
        ``(Path, SpatialResult)``.
    """
    meshcat = meshcat or start_meshcat()
    result = simulate_cone(params=params or paper_spatial_tail(), cone_angle=cone_angle,
                           cycles=cycles, period=period, meshcat=meshcat, **kwargs)
    return Path(write_static_html(meshcat, path)), result


def record_reorientation(path, *, params=None, target=DEFAULT_TARGET,
                         duration: float = 1.0, meshcat=None, **kwargs):
    """Simulate a reorientation into Meshcat and write the replay to ``path``: ``wheels3``
    (default) by :func:`~drake_tail.drake.spatial_sim.simulate_reorientation`, ``tail2`` by
    planned cone loops (:func:`~drake_tail.analysis.cone_planner.reorient_with_tail`);
    ``kwargs`` (e.g. ``motor``, ``torque_limit``) go to the simulation.

    Returns:
        ``(Path, SpatialResult)``.
    """
    params = params or paper_spatial_wheels()
    meshcat = meshcat or start_meshcat()
    if params.appendage == "tail2":
        _, result = reorient_with_tail(params=params, target=target, duration=duration,
                                       meshcat=meshcat, **kwargs)
    else:
        result = simulate_reorientation(params=params, target=target, duration=duration,
                                        meshcat=meshcat, **kwargs)
    return Path(write_static_html(meshcat, path)), result
