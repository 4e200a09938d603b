"""Figures of the optimal-maneuver study: :func:`plot_comparison` (maneuver time against torque
limit, :func:`drake_tail.analysis.maneuver_times.compare_maneuver_times`) and
:func:`plot_optimal` (one optimal plan and its closed-loop run). Bare matplotlib Figures (never
pyplot, so nothing to close; any backend incl. Agg) in the style of :mod:`drake_tail.viz.style`,
saved atomically through :func:`drake_tail.io.files.save_figure`."""

import numpy as np

from drake_tail.drake.tracking import TrackingCheck
from drake_tail.drake.trajopt_result import OptimalManeuver
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.limits import OptimalControlError
from drake_tail.viz import style

__all__ = ["plot_comparison", "plot_optimal"]


def plot_comparison(rows, path=None):
    """Maneuver time against torque limit, one panel per appendage, one colour per design: the
    optimum (solid, dots), the quintic (dashed) and the bang-bang estimate of eq. (12) (dotted).

    Like :mod:`drake_tail.viz.maneuver`: a bare :class:`matplotlib.figure.Figure` (never pyplot, so
    nothing to close; any backend incl. Agg), saved atomically to ``path`` if given (format from
    the suffix). Returns the Figure."""
    if not rows:
        raise DrakeTailError("rows: need at least one row of compare_maneuver_times",
                             field="rows")
    kinds = list(dict.fromkeys(row["appendage"] for row in rows))
    fig, grid = style.new_figure(1, len(kinds), panel=(5.0, 4.6), sharey=True)
    axes = grid[0]
    for ax, kind in zip(axes, kinds):
        labels = list(dict.fromkeys(r["design"] for r in rows if r["appendage"] == kind))
        for i, label in enumerate(labels):
            sel = sorted((r for r in rows if r["design"] == label),
                         key=lambda r: r["torque_limit"])
            x = [r["torque_limit"] for r in sel]
            color = f"C{i}"
            ax.plot(x, [r["optimal_time"] for r in sel], "-o", color=color, ms=3,
                    label=f"{label}: optimal")
            ax.plot(x, [r["quintic_time"] for r in sel], "--", color=color,
                    label=f"{label}: quintic")
            ax.plot(x, [r["bang_bang_time"] for r in sel], ":", color=color, lw=2,
                    label=f"{label}: bang-bang (eq. 12)")
        style.log_axis(ax, "both")
        ax.set_xlabel(style.label("torque limit", "N m"))
        ax.set_title(kind)
        ax.grid(True, which="both", alpha=0.3)
        style.legend(ax)
    axes[0].set_ylabel(style.label("maneuver time", "s"))
    fig.suptitle("Shortest maneuver under a torque limit: optimal vs the paper's plans")
    style.save(fig, path, dpi=100)
    return fig


def plot_optimal(opt: OptimalManeuver, *, tracking: "TrackingCheck | None" = None, path=None):
    """theta, q, qdot and tau of the optimal plan (dense curves, knots as dots), the limits
    (dotted), and the closed-loop run on the URDF plant when ``tracking`` is given (dashed). A
    bare Figure as in :func:`plot_comparison`, saved atomically to ``path`` if given."""
    if not opt.feasible:
        raise OptimalControlError(f"plot_optimal: the plan is not feasible ({opt.reason})",
                                  field="opt")
    fig, grid = style.new_figure(2, 2, panel=(4.6, 3.1), sharex=True)
    axes = grid.ravel()
    dense = np.linspace(0.0, opt.duration, 400)
    X = np.hstack([opt.state_trajectory.value(s) for s in dense])
    U = np.array([opt.torque_trajectory.value(s)[0, 0] for s in dense])
    series = [("body angle", style.label(r"body angle $\theta$", "deg"), np.degrees(X[0]),
               np.degrees(opt.theta), "theta"),
              ("hinge angle", style.label("hinge angle $q$", "deg"), np.degrees(X[1]),
               np.degrees(opt.q), "q"),
              ("hinge rate", style.label(r"hinge rate $\dot q$", "rad/s"), X[3], opt.qdot,
               "qdot"),
              ("hinge torque", style.label(r"hinge torque $\tau$", "N m"), U, opt.tau, "tau")]
    run = tracking.maneuver if tracking is not None else None
    sim = None if run is None else {"theta": np.degrees(run.theta), "q": np.degrees(run.q),
                                    "qdot": run.qdot, "tau": run.applied_torque}
    for ax, (title, ylabel, curve, knots, key) in zip(axes, series):
        ax.plot(dense, curve, "-", color="C0", label="optimal plan")
        ax.plot(opt.time, knots, ".", color="C0", ms=3, label="collocation knots")
        if sim is not None:
            ax.plot(run.time, sim[key], "--", color="C1", label="closed loop (URDF plant)")
        ax.set_title(title, fontsize=9)
        ax.set_ylabel(ylabel)
    _draw_limits(axes, opt.limits, dense, X[3])
    for ax in axes[2:]:
        ax.set_xlabel(style.label("time", "s"))
    style.figure_legend(fig, axes)
    fig.suptitle(f"{opt.objective}: T = {style.number(opt.duration, 4)} s, peak torque "
                 f"{style.number(opt.peak_torque)} N m, active: "
                 f"{', '.join(opt.active_limits) or 'none'}", fontsize=10)
    style.save(fig, path, dpi=100)
    return fig


def _draw_limits(axes, lim, time, qdot):
    """The limits on their panels, labelled: the hinge range, the speed limit, the torque limit
    and the motor line |tau| <= stall (1 - |qdot| / free) at the plan's hinge rate."""
    range_text = "hinge range"
    for bound in (lim.q_min, lim.q_max):
        if bound is not None:
            style.limit_line(axes[1], np.degrees(bound), ls=":", label=range_text)
    if lim.speed_limit is not None:
        text = f"speed limit ±{style.number(lim.speed_limit)} rad/s"
        for sign in (1, -1):
            style.limit_line(axes[2], sign * lim.speed_limit, ls=":", label=text)
    if lim.torque_limit is not None:
        text = f"torque limit ±{style.number(lim.torque_limit)} N m"
        for sign in (1, -1):
            style.limit_line(axes[3], sign * lim.torque_limit, ls=":", label=text)
    if lim.hinge_stall_torque is not None:
        line = lim.hinge_stall_torque * (1.0 - np.abs(qdot) / lim.hinge_free_speed)
        text = (f"motor line (stall {style.number(lim.hinge_stall_torque)} N m, free "
                f"{style.number(lim.hinge_free_speed)} rad/s)")
        for sign in (1, -1):
            axes[3].plot(time, sign * line, color=style.LIMIT_COLOR, lw=0.9, ls="-.",
                         label=text)
