"""Figures of the optimal-maneuver study: :func:`plot_comparison` (maneuver time against torque
limit, :func:`drake_tail.analysis.maneuver_times.compare_maneuver_times`) and
:func:`plot_optimal` (one optimal plan and its closed-loop run). Bare matplotlib Figures (never
pyplot, so nothing to close; any backend incl. Agg), saved atomically through
:func:`drake_tail.io.files.save_figure`."""

import numpy as np
from matplotlib.figure import Figure

from drake_tail.drake.tracking import TrackingCheck
from drake_tail.drake.trajopt import OptimalManeuver
from drake_tail.io.files import save_figure
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.limits import OptimalControlError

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
    fig = Figure(figsize=(5.0 * len(kinds), 4.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(kinds), sharey=True))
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
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("torque limit [N m]")
        ax.set_title(kind)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("maneuver time [s]")
    fig.suptitle("Shortest maneuver under a torque limit: optimal vs the paper's plans")
    _save(fig, path)
    return fig


def _save(fig, path):
    if path is not None:
        save_figure(fig, path)


def plot_optimal(opt: OptimalManeuver, *, tracking: "TrackingCheck | None" = None, path=None):
    """theta, q, qdot and tau of the optimal plan (dense curves, knots as dots), the limits
    (dotted), and the closed-loop run on the URDF plant when ``tracking`` is given (dashed). A
    bare Figure as in :func:`plot_comparison`, saved atomically to ``path`` if given."""
    if not opt.feasible:
        raise OptimalControlError(f"plot_optimal: the plan is not feasible ({opt.reason})",
                                  field="opt")
    fig = Figure(figsize=(9, 6.5), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True).ravel()
    dense = np.linspace(0.0, opt.duration, 400)
    X = np.hstack([opt.state_trajectory.value(s) for s in dense])
    U = np.array([opt.torque_trajectory.value(s)[0, 0] for s in dense])
    series = [("body angle theta [deg]", np.degrees(X[0]), np.degrees(opt.theta), "theta"),
              ("hinge angle q [deg]", np.degrees(X[1]), np.degrees(opt.q), "q"),
              ("hinge rate qdot [rad/s]", X[3], opt.qdot, "qdot"),
              ("hinge torque tau [N m]", U, opt.tau, "tau")]
    run = tracking.maneuver if tracking is not None else None
    sim = None if run is None else {"theta": np.degrees(run.theta), "q": np.degrees(run.q),
                                    "qdot": run.qdot, "tau": run.applied_torque}
    lim = opt.limits
    bounds = {"q": [np.degrees(v) for v in (lim.q_min, lim.q_max) if v is not None],
              "qdot": [] if lim.speed_limit is None else [lim.speed_limit, -lim.speed_limit],
              "tau": [] if lim.torque_bound is None else [lim.torque_bound, -lim.torque_bound]}
    for ax, (title, curve, knots, key) in zip(axes, series):
        ax.plot(dense, curve, "-", color="C0", label="optimal plan")
        ax.plot(opt.time, knots, ".", color="C0", ms=3)
        if sim is not None:
            ax.plot(run.time, sim[key], "--", color="C1", label="closed loop (URDF plant)")
        for b in bounds.get(key, []):
            ax.axhline(b, color="0.4", lw=0.8, ls=":")
        ax.set_title(title, fontsize=9)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    for ax in axes[2:]:
        ax.set_xlabel("time [s]")
    fig.suptitle(f"{opt.objective}: T = {opt.duration:.4g} s, peak torque "
                 f"{opt.peak_torque:.3g} N m, active: {', '.join(opt.active_limits) or 'none'}",
                 fontsize=10)
    _save(fig, path)
    return fig
