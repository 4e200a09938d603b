"""Plots of a 3D simulation (``drake-tail spatial ... --plot``): matplotlib ``Figure`` objects in
the style of :mod:`drake_tail.viz.style`, no pyplot.

The body's attitude is drawn as Drake's roll-pitch-yaw of R_WB (``RollPitchYaw``,
R = Rz(yaw) Ry(pitch) Rx(roll); body x forward, y left, z up), so a nose-up pitch is a *negative*
RPY pitch (docs/spatial.md); the panel's label says so.
"""

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RollPitchYaw

from drake_tail.drake.spatial_result import SpatialResult
from drake_tail.viz import style

__all__ = ["JOINT_NAMES", "attitude_rpy", "plot_spatial"]

#: The actuators' names, in the order of the result's columns.
JOINT_NAMES = {"tail2": ("tail yaw", "tail pitch"), "wheels3": ("wheel x", "wheel y", "wheel z")}


def attitude_rpy(result: SpatialResult) -> np.ndarray:
    """The body's roll, pitch, yaw [rad] per sample (N x 3), unwrapped in time."""
    rpy = np.array([RollPitchYaw(Quaternion(q / np.linalg.norm(q))).vector()
                    for q in np.asarray(result.quaternion, dtype=float)])
    return np.unwrap(rpy, axis=0) if len(rpy) else rpy


def plot_spatial(result: SpatialResult, path=None):
    """Four panels against time [s]: the body's roll, pitch, yaw [deg]; the appendage's joint
    angles [deg]; the torque applied at each actuator [N m] (the request dashed where a limit
    clipped it, the effort limit dotted); the rotor speed of each actuator [rad/s] (gear ratio x
    joint rate; the joint rate without a motor).

    Args:
        result: a :class:`~drake_tail.drake.spatial_result.SpatialResult`.
        path: write the figure there (format from the suffix), atomically; None: do not write.

    Returns:
        The :class:`matplotlib.figure.Figure`.
    """
    t = np.asarray(result.time)
    names = JOINT_NAMES.get(result.params.appendage,
                            tuple(f"joint {i}" for i in range(result.shape.shape[1])))
    figure, axes = style.new_figure(2, 2, panel=(5.2, 3.0))
    ax = axes[0, 0]
    for i, name in enumerate(("roll", "pitch", "yaw")):
        ax.plot(t, np.degrees(attitude_rpy(result)[:, i]), label=name)
    ax.set_ylabel(style.label("body RPY (nose-up pitch < 0)", "deg"))
    ax.set_title("body attitude (Drake roll-pitch-yaw)")
    ax = axes[0, 1]
    for i, name in enumerate(names):
        ax.plot(t, np.degrees(result.shape[:, i]), label=name)
    if result.hinge is not None and result.params.appendage == "tail2":
        for value, text in ((result.hinge.q_min, "hinge range"), (result.hinge.q_max, None)):
            if np.isfinite(value):
                style.limit_line(ax, float(np.degrees(value)), ls=":", label=text)
    ax.set_ylabel(style.label("joint angle", "deg"))
    ax.set_title("appendage joints")
    ax = axes[1, 0]
    commanded = result.commanded_torque
    for i, name in enumerate(names):
        line, = ax.plot(t, result.torque[:, i], label=f"{name} applied")
        if commanded is not None and not np.allclose(commanded[:, i], result.torque[:, i]):
            ax.plot(t, commanded[:, i], "--", color=line.get_color(), label=f"{name} asked")
    if result.torque_limit is not None:
        style.limit_line(ax, result.torque_limit, ls=":", label="effort limit")
        style.limit_line(ax, -result.torque_limit, ls=":", label="effort limit")
    ax.set_ylabel(style.label("joint torque", "N m"))
    ax.set_title("actuator torque")
    ax = axes[1, 1]
    for i, name in enumerate(names):
        ax.plot(t, result.rotor_speed[:, i], label=name)
    if result.motor is not None:
        text = f"motor free speed ±{style.number(result.motor.free_speed)} rad/s"
        style.limit_line(ax, result.motor.free_speed, label=text)
        style.limit_line(ax, -result.motor.free_speed, label=text)
        ax.set_ylabel(style.label(f"rotor speed = {style.number(result.gear_ratio)} x joint "
                                  "rate", "rad/s"))
    else:
        ax.set_ylabel(style.label("joint rate (no gearbox)", "rad/s"))
    ax.set_title("rotor speed")
    for ax in axes.ravel():
        ax.set_xlabel(style.label("time", "s"))
        style.legend(ax)
    figure.suptitle(f"spatial {result.kind}: {result.params.appendage}")
    if path is not None:
        style.save(figure, path)
    return figure
