"""Plots of a landing and of the landing study (matplotlib ``Figure`` objects in the style of
:mod:`drake_tail.viz.style`, written atomically by :func:`drake_tail.viz.style.save`)."""

import numpy as np

from drake_tail.drake.legged.result import LandingResult
from drake_tail.viz import style

__all__ = ["plot_landing", "plot_landing_study"]


def plot_landing(result: LandingResult, path=None):
    """Five panels against time [s]: body pitch (and roll in 3D); body height with the
    standing height and the ground; each foot's normal force with the robot's weight; the leg
    joints' applied torques with their limits; the hinge angle. The first contact is a vertical
    guide on each.

    Args:
        result: a :class:`~drake_tail.drake.legged.result.LandingResult`.
        path: write the figure there (PNG, SVG, PDF), atomically; None: do not write.

    Returns:
        The :class:`matplotlib.figure.Figure`.
    """
    r = result
    figure, axes = style.new_figure(5, 1, panel=(7.0, 2.1), sharex=True)
    axes = np.ravel(axes)
    t = r.time
    ax = axes[0]
    ax.plot(t, np.degrees(r.theta), label="pitch theta")
    if r.roll is not None:
        ax.plot(t, np.degrees(r.roll), label="roll")
    ax.set_ylabel(style.label("pitch", "deg"))
    ax = axes[1]
    ax.plot(t, r.z, label="body frame origin (the planar body's CoM)" if r.roll is None
            else "body frame origin")
    style.limit_line(ax, r.standing_height, label="standing height", color="0.4")
    style.limit_line(ax, r.scenario.height_fraction * r.standing_height,
                     label="lowest allowed")
    style.guide_line(ax, 0.0, label="ground")
    ax.set_ylabel(style.label("height", "m"))
    ax = axes[2]
    for foot in r.feet:
        ax.plot(t, r.contact[:, r.contact_columns.index(f"{foot}_normal")],
                label=foot.replace("_", " "))
    style.limit_line(ax, r.weight, label="robot weight", color="0.4")
    ax.set_ylabel(style.label("normal force", "N"))
    ax = axes[3]
    for k, name in enumerate(r.joint_names):
        ax.plot(t, r.leg_torque[:, k], label=name.replace("_", " "))
    style.limit_line(ax, max(r.torque_limits), label="effort limit")
    style.limit_line(ax, -max(r.torque_limits), label="effort limit")
    ax.set_ylabel(style.label("leg torque", "N m"))
    ax = axes[4]
    if r.appendage != "none":
        ax.plot(t, np.degrees(r.q), label="hinge q")
    else:
        ax.plot(t, np.zeros_like(t), label="no appendage (lump)")
    ax.set_ylabel(style.label("hinge", "deg"))
    ax.set_xlabel(style.label("time", "s"))
    for ax in axes:
        if r.first_contact_time is not None:
            ax.axvline(r.first_contact_time, color="0.6", ls=":", label="first contact")
        style.legend(ax, fontsize="small")
    verdict = "lands" if r.success() else "fails: " + ", ".join(r.failure_causes())
    axes[0].set_title(f"landing with {r.appendage}: {verdict}")
    if path is not None:
        style.save(figure, path)
    return figure


def plot_landing_study(rows, surviving, path=None):
    """Success probability against the lift-off pitch-rate error, one line per appendage, with
    the Wilson 95 % interval as error bars and the 90 % line.

    Args:
        rows: the study's rows (``appendage``, ``rate_error`` [rad/s], ``success_rate``,
            ``ci_low``, ``ci_high``).
        surviving: ``{appendage: [low, high] or None}`` (rad/s), drawn as a band label.
        path: write the figure there, atomically; None: do not write.

    Returns:
        The :class:`matplotlib.figure.Figure`.
    """
    figure, ax = style.new_figure(1, 1, panel=(6.5, 3.8))
    ax = np.ravel(ax)[0]
    for appendage in dict.fromkeys(row["appendage"] for row in rows):
        mine = sorted((row for row in rows if row["appendage"] == appendage),
                      key=lambda row: row["rate_error"])
        x = np.array([row["rate_error"] for row in mine])
        y = np.array([row["success_rate"] for row in mine])
        low = y - np.array([row["ci_low"] for row in mine])
        high = np.array([row["ci_high"] for row in mine]) - y
        span = surviving.get(appendage)
        where = ("none >= 90 %" if span is None
                 else f"{style.number(span[0])} .. {style.number(span[1])} rad/s")
        ax.errorbar(x, y, yerr=[low, high], marker="o", capsize=3,
                    label=f"{appendage} (survives {where})")
    style.limit_line(ax, 0.9, label="90 % success")
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel(style.label("lift-off pitch-rate error", "rad/s"))
    ax.set_ylabel(style.label("landing success", "1"))
    ax.set_title("does the appendage help it land? (Wilson 95 % intervals)")
    style.legend(ax, fontsize="small")
    if path is not None:
        style.save(figure, path)
    return figure

