"""Plots of the design studies: the r = 0 formulas against simulation
(:func:`plot_formula_vs_simulation`) and a design sweep's screening and verification
(:func:`plot_sweep`). ``matplotlib.figure.Figure`` without pyplot: no backend or global state."""

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from drake_tail.io.files import save_figure

__all__ = ["plot_formula_vs_simulation", "plot_sweep"]


def plot_formula_vs_simulation(rows, path=None):
    """Relative deviation [%] of the simulated requirements from the r = 0 formulas against the
    hinge offset r: torque (calibrated bang-bang, body-angle quintic vs its r = 0 value), peak
    hinge speed (bang-bang with the eq. 12 torque, calibrated bang-bang, quintic) and the body
    rotation reached by the eq. (12) torque.

    Args:
        rows: :func:`drake_tail.analysis.comparison.formula_vs_simulation` rows, or
            ``{label: rows}`` for several designs (e.g. tail and wheel).
        path: write the figure there (:func:`drake_tail.io.files.save_figure`; format from the
            suffix).

    Returns:
        The :class:`matplotlib.figure.Figure`.
    """
    groups = rows if isinstance(rows, dict) else {rows[0]["appendage"] if rows else "": rows}
    figure = Figure(figsize=(12, 4))
    axes = figure.subplots(1, 3)
    colors = ("k", "tab:red", "tab:blue", "tab:green", "tab:purple")
    series = (
        (0, "bbc_torque_dev", "-", "bang-bang, torque to reach dtheta"),
        (0, "ba_torque_dev_r0", "--", "body-angle quintic vs its r = 0 value"),
        (1, "bb_speed_dev", ":", "bang-bang, eq. (12) torque"),
        (1, "bbc_speed_dev", "-", "bang-bang, torque to reach dtheta"),
        (1, "ba_speed_dev_r0", "--", "body-angle quintic vs its r = 0 value"),
        (2, "bb_rotation_dev", ":", "bang-bang, eq. (12) torque"),
    )
    for color, (label, group) in zip(colors * 4, groups.items()):
        r = np.array([row["r"] for row in group])
        for ax_index, key, style, what in series:
            values = np.array([row.get(key, math.nan) for row in group], dtype=float)
            if np.all(np.isnan(values)):
                continue
            axes[ax_index].plot(r, 100.0 * values, style, color=color, marker="o", ms=3,
                                label=f"{label}: {what}")
    titles = ("torque vs eq. (12)", "peak hinge speed vs eq. (13)/(15)",
              "body rotation with the eq. (12) torque")
    ylabels = ("torque deviation [%]", "speed deviation [%]", "rotation / dtheta - 1 [%]")
    for ax, title, ylabel in zip(axes, titles, ylabels):
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("hinge offset r [m]")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="best")
    figure.suptitle("r = 0 design formulas vs closed-loop Drake simulation", fontsize=11)
    figure.tight_layout()
    if path is not None:
        save_figure(figure, path, dpi=120)
    return figure



_COLORS = {"tail": "k", "wheel": "tab:red"}


def _shade_below(ax, limit, label):
    """Shade [bottom, limit] (the feasible side of an upper limit) on a log axis."""
    if limit is None or not math.isfinite(limit):
        return
    bottom, top = ax.get_ylim()
    ax.axhspan(min(bottom, limit) * 1e-3, limit, color="tab:green", alpha=0.12, lw=0,
               label=label)
    ax.axhline(limit, color="tab:green", lw=1.0)
    ax.set_ylim(bottom, max(top, limit * 1.5))


def plot_sweep(rows, out_dir=None, *, torque_limit=math.inf, speed_limit=math.inf,
               verification=None) -> dict:
    """Sweep plots (``matplotlib.figure.Figure``, saved with :func:`drake_tail.io.files.save_figure`
    into ``out_dir`` when given):

    * ``sweep_torque_speed.png``: screened peak torque and peak hinge speed (quintic maneuver at
      the design's r) against appendage mass and size (tail l, wheel rho), tail (black) vs wheel
      (red); feasible designs filled, others hollow; the side of each limit that meets it shaded;
    * ``sweep_feasible.png``: peak speed against peak torque with the feasible rectangle shaded;
    * ``sweep_verification.png`` (with ``verification`` rows): simulated / screened - 1 per
      verified design.

    Returns:
        ``{"plot_torque_speed": path, "plot_feasible": path, ...}`` when saved, else
        ``{"torque_speed": Figure, "feasible": Figure, ...}``.
    """
    ok = [r for r in rows if not r["singular"]]
    size, alpha = (10, 1.0) if len(ok) <= 500 else (2, 0.4)    # large sweeps: small, faint dots
    figures = {}
    fig = Figure(figsize=(10, 7.5))
    axes = fig.subplots(2, 2)
    for row_i, (key, ylabel, limit) in enumerate((
            ("screen_peak_torque", "peak torque [N m]", torque_limit),
            ("screen_peak_speed", "peak hinge speed [rad/s]", speed_limit))):
        for col_i, (xkey, xlabel) in enumerate((("m1", "appendage mass m1 [kg]"),
                                                ("size", "size: tail l / wheel rho [m]"))):
            ax = axes[row_i, col_i]
            for appendage in ("tail", "wheel"):
                sel = [r for r in ok if r["appendage"] == appendage]
                if not sel:
                    continue
                x = np.array([r[xkey] for r in sel])
                y = np.array([r[key] for r in sel])
                feas = np.array([r["feasible"] for r in sel])
                ax.scatter(x[feas], y[feas], s=size, color=_COLORS[appendage], alpha=alpha,
                           label=f"{appendage} (feasible)")
                ax.scatter(x[~feas], y[~feas], s=size, facecolors="none", alpha=alpha,
                           edgecolors=_COLORS[appendage], linewidths=0.6,
                           label=f"{appendage} (infeasible)")
            ax.set_yscale("log")
            _shade_below(ax, limit, "meets the limit")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.tick_params(which="minor", labelsize=6)
            ax.grid(alpha=0.3, which="both")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    if handles:
        axes[0, 0].legend(fontsize=7, loc="best")
    n_sing = len(rows) - len(ok)
    fig.suptitle(f"screened quintic maneuver ({len(ok)} designs, {n_sing} singular not shown); "
                 f"torque limit {torque_limit:g} N m, speed limit {speed_limit:g} rad/s",
                 fontsize=10)
    fig.tight_layout()
    figures["torque_speed"] = fig

    fig = Figure(figsize=(6, 5))
    ax = fig.subplots()
    for appendage in ("tail", "wheel"):
        sel = [r for r in ok if r["appendage"] == appendage]
        if sel:
            ax.scatter([r["screen_peak_torque"] for r in sel],
                       [r["screen_peak_speed"] for r in sel], s=size, alpha=alpha,
                       color=_COLORS[appendage], label=appendage)
    ax.set_xscale("log")
    ax.set_yscale("log")
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    tl = torque_limit if math.isfinite(torque_limit) else x1 * 10
    sl = speed_limit if math.isfinite(speed_limit) else y1 * 10
    ax.fill_between([x0 * 1e-3, tl], y0 * 1e-3, sl, color="tab:green", alpha=0.12, lw=0,
                    label="feasible (torque and speed limits)")
    ax.set_xlim(x0, max(x1, tl * 1.5) if math.isfinite(torque_limit) else x1)
    ax.set_ylim(y0, max(y1, sl * 1.5) if math.isfinite(speed_limit) else y1)
    ax.set_xlabel("peak torque [N m]")
    ax.set_ylabel("peak hinge speed [rad/s]")
    ax.tick_params(which="minor", labelsize=6)
    ax.grid(alpha=0.3, which="both")
    if ok:
        ax.legend(fontsize=8, loc="best")
    ax.set_title("tail vs wheel: screened requirements", fontsize=10)
    fig.tight_layout()
    figures["feasible"] = fig

    if verification:
        fig = Figure(figsize=(7, 4))
        ax = fig.subplots()
        for k, (name, marker) in enumerate((("peak_torque", "o"), ("peak_speed", "s"),
                                            ("peak_power", "^"), ("sweep", "x"))):
            x = [i + 0.15 * (k - 1.5) for i, r in enumerate(verification)]
            y = [100.0 * (r.get(f"err_{name}") if r.get(f"err_{name}") is not None else math.nan)
                 for r in verification]
            ax.plot(x, y, marker, ls="none", label=name)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xticks(range(len(verification)))
        ax.set_xticklabels([f"{r['appendage'][0]}{r['design']}" for r in verification],
                           rotation=90, fontsize=7)
        ax.set_ylabel("simulated / screened - 1 [%]")
        ax.set_title("closed-loop Drake simulation vs screening", fontsize=10)
        ax.legend(fontsize=7, loc="best")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        figures["verification"] = fig
    if out_dir is None:
        return figures
    out_dir = Path(out_dir)
    return {f"plot_{name}": save_figure(fig, out_dir / f"sweep_{name}.png", dpi=110)
            for name, fig in figures.items()}
