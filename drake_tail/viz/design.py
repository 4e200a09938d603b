"""Plots of the design studies: the r = 0 formulas against simulation
(:func:`plot_formula_vs_simulation`) and a design sweep's screening and verification
(:func:`plot_sweep`). ``matplotlib.figure.Figure`` without pyplot (no backend or global state),
in the style of :mod:`drake_tail.viz.style`."""

import math
from pathlib import Path

import numpy as np
from matplotlib.ticker import MaxNLocator

from drake_tail.viz import style

__all__ = ["plot_formula_vs_simulation", "plot_sweep", "hinge_groups"]

_APPENDAGE_COLORS = ("k", "tab:red", "tab:blue", "tab:green", "tab:purple")


def plot_formula_vs_simulation(rows, path=None):
    """Relative deviation [%] of the simulated requirements from the r = 0 formulas against the
    hinge offset r: torque (calibrated bang-bang, body-angle quintic vs its r = 0 value), peak
    hinge speed (bang-bang with the eq. 12 torque, calibrated bang-bang, quintic) and the body
    rotation reached by the eq. (12) torque. One legend below the panels (colour: the design,
    line style: the plan).

    Args:
        rows: :func:`drake_tail.analysis.comparison.formula_vs_simulation` rows, or
            ``{label: rows}`` for several designs (e.g. tail and wheel).
        path: write the figure there (:func:`drake_tail.io.files.save_figure`; format from the
            suffix).

    Returns:
        The :class:`matplotlib.figure.Figure`.
    """
    groups = rows if isinstance(rows, dict) else {rows[0]["appendage"] if rows else "": rows}
    figure, grid = style.new_figure(1, 3, panel=(4.2, 3.6))
    axes = grid[0]
    series = (
        (0, "bbc_torque_dev", "-", "bang-bang, torque to reach dtheta"),
        (0, "ba_torque_dev_r0", "--", "body-angle quintic vs its r = 0 value"),
        (1, "bb_speed_dev", ":", "bang-bang, eq. (12) torque"),
        (1, "bbc_speed_dev", "-", "bang-bang, torque to reach dtheta"),
        (1, "ba_speed_dev_r0", "--", "body-angle quintic vs its r = 0 value"),
        (2, "bb_rotation_dev", ":", "bang-bang, eq. (12) torque"),
    )
    for color, (label, group) in zip(_APPENDAGE_COLORS * 4, groups.items()):
        r = np.array([row["r"] for row in group])
        for ax_index, key, ls, what in series:
            values = np.array([row.get(key, math.nan) for row in group], dtype=float)
            if np.all(np.isnan(values)):
                continue
            axes[ax_index].plot(r, 100.0 * values, ls=ls, color=color, marker="o", ms=3,
                                label=f"{label}: {what}")
    titles = ("torque vs eq. (12)", "peak hinge speed vs eq. (13)/(15)",
              "body rotation with the eq. (12) torque")
    ylabels = (style.label("torque deviation", "%"), style.label("speed deviation", "%"),
               style.label("rotation / dtheta - 1", "%"))
    for ax, title, ylabel in zip(axes, titles, ylabels):
        style.guide_line(ax, 0.0)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel(style.label("hinge offset r", "m"))
        ax.set_ylabel(ylabel)
    style.figure_legend(figure, axes, ncols=2)
    figure.suptitle("r = 0 design formulas vs closed-loop Drake simulation", fontsize=11)
    style.save(figure, path)
    return figure


#: Tail circles, wheel triangles: shapes that stay apart at the small sizes of a large sweep.
_MARKERS = {"tail": "o", "wheel": "^"}


def hinge_groups(r_values, max_levels: int = 6):
    """Group hinge offsets for colouring: each distinct value (up to ``max_levels`` of them, as in
    a grid sweep) or, beyond that, about 4 bins with round edges (a random sweep).

    Args:
        r_values: hinge offsets [m].
        max_levels: most distinct values shown one by one.

    Returns:
        ``(index, labels, colors)``: the group of each value (int array), the legend text of each
        group (``"r = 0.1 m"``, printed with :func:`drake_tail.viz.style.number`, or
        ``"r 0-0.15 m"``) and a colour per group (ordered, dark = small r).
    """
    r = np.asarray(r_values, dtype=float)
    distinct = np.unique(np.round(r, 12))
    if len(distinct) <= max_levels:
        index = np.searchsorted(distinct, np.round(r, 12))
        labels = [f"r = {style.number(v)} m" for v in distinct]
    else:
        ticks = MaxNLocator(nbins=4).tick_values(distinct[0], distinct[-1])
        first = np.flatnonzero(ticks <= distinct[0] + 1e-12)[-1]
        last = np.flatnonzero(ticks >= distinct[-1] - 1e-12)[0]
        edges = ticks[first:last + 1]              # round edges covering every value
        index = np.clip(np.searchsorted(edges, r, side="right") - 1, 0, len(edges) - 2)
        labels = [f"r {style.number(a)}-{style.number(b)} m" for a, b in zip(edges, edges[1:])]
    return index, labels, style.sequential_colors(len(labels))


def _scatter_designs(ax, rows, xkey, ykey, size, alpha, groups):
    """Scatter ``ykey`` against ``xkey``: colour by hinge group, marker by appendage, filled
    when feasible, hollow when not (both under one legend label). The legend gets one grey entry
    per appendage present naming its marker (``tail: o``), then one per group and appendage."""
    index, labels, colors = groups
    for appendage in ("tail", "wheel"):
        if any(row["appendage"] == appendage for row in rows):
            ax.scatter([], [], s=36, color="0.45", marker=_MARKERS[appendage],
                       label=f"{appendage} ({'circles' if appendage == 'tail' else 'triangles'})")
    for appendage in ("tail", "wheel"):
        for g, (text, color) in enumerate(zip(labels, colors)):
            sel = [row for row, k in zip(rows, index) if k == g and row["appendage"] == appendage]
            if not sel:
                continue
            x = np.array([row[xkey] for row in sel], dtype=float)
            y = np.array([row[ykey] for row in sel], dtype=float)
            feasible = np.array([bool(row["feasible"]) for row in sel])
            label = f"{appendage}, {text}"
            marker = _MARKERS.get(appendage, "^")
            if feasible.any():
                ax.scatter(x[feasible], y[feasible], s=size, color=color, alpha=alpha,
                           marker=marker, label=label)
            if (~feasible).any():
                ax.scatter(x[~feasible], y[~feasible], s=size, facecolors="none", alpha=alpha,
                           edgecolors=color, linewidths=0.7, marker=marker, label=label)


def _positive(row, *keys) -> bool:
    """All of ``row[keys]`` finite and > 0 (plottable on a log axis)."""
    return all(math.isfinite(float(row[k])) and float(row[k]) > 0 for k in keys)


def plot_sweep(rows, out_dir=None, *, torque_limit=math.inf, speed_limit=math.inf,
               verification=None) -> dict:
    """Sweep plots (``matplotlib.figure.Figure``, saved with :func:`drake_tail.io.files.save_figure`
    into ``out_dir`` when given):

    * ``sweep_torque_speed.png``: screened peak torque and peak hinge speed (quintic maneuver at
      the design's r) against appendage mass and size (tail l, wheel rho); colour: the hinge
      offset r (each grid value, or bins of a random sweep), marker: tail (circle) or wheel
      (triangle; the legend's first two entries say so), filled when the design meets every
      limit, hollow when not; the side of each limit that meets it shaded, inside the axes;
    * ``sweep_feasible.png``: peak speed against peak torque with the feasible rectangle shaded;
    * ``sweep_verification.png`` (with ``verification`` rows): simulated / screened - 1 per
      verified design.

    Log axes carry plain-number tick labels; values in titles and legends are printed with
    :func:`drake_tail.viz.style.number`.

    Returns:
        ``{"plot_torque_speed": path, "plot_feasible": path, ...}`` when saved, else
        ``{"torque_speed": Figure, "feasible": Figure, ...}``.
    """
    ok = [r for r in rows if not r["singular"]]
    size, alpha = (16, 1.0) if len(ok) <= 500 else (9, 0.5)    # large sweeps: smaller, fainter
    groups_all = hinge_groups([r["r"] for r in ok]) if ok else (np.zeros(0, int), [], [])
    figures = {}
    fig, axes = style.new_figure(2, 2, panel=(5.0, 3.4))
    limits = (("screen_peak_torque", "peak torque", "N m", torque_limit, "torque"),
              ("screen_peak_speed", "peak hinge speed", "rad/s", speed_limit, "speed"))
    for row_i, (key, quantity, unit, limit, name) in enumerate(limits):
        for col_i, (xkey, xlabel) in enumerate((
                ("m1", style.label("appendage mass m1", "kg")),
                ("size", style.label("size: tail l / wheel rho", "m")))):
            ax = axes[row_i, col_i]
            shown = [k for k, r in enumerate(ok) if _positive(r, key)]
            sel = [ok[k] for k in shown]
            _scatter_designs(ax, sel, xkey, key, size, alpha,
                             (groups_all[0][shown], groups_all[1], groups_all[2]))
            style.log_axis(ax, "y")
            if math.isfinite(limit):
                style.shade_below(ax, limit, label=f"meets the {name} limit",
                                  line_label=f"{name} limit {style.number(limit)} {unit}")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(style.label(quantity, unit))
    style.figure_legend(fig, axes, title="filled: meets every limit; hollow: does not")
    n_sing = len(rows) - len(ok)
    fig.suptitle(f"screened quintic maneuver ({len(ok)} designs, {n_sing} singular not shown); "
                 f"torque limit {_limit_text(torque_limit, 'N m')}, speed limit "
                 f"{_limit_text(speed_limit, 'rad/s')}", fontsize=10)
    figures["torque_speed"] = fig

    fig, axes = style.new_figure(1, 1, panel=(6.4, 5.2))
    ax = axes[0, 0]
    shown = [k for k, r in enumerate(ok) if _positive(r, "screen_peak_torque",
                                                      "screen_peak_speed")]
    _scatter_designs(ax, [ok[k] for k in shown], "screen_peak_torque", "screen_peak_speed",
                     size, alpha, (groups_all[0][shown], groups_all[1], groups_all[2]))
    style.log_axis(ax, "both")
    style.shade_box(ax, torque_limit, speed_limit, label="feasible (meets both limits)",
                    x_label=(f"torque limit {style.number(torque_limit)} N m"
                             if math.isfinite(torque_limit) else None),
                    y_label=(f"speed limit {style.number(speed_limit)} rad/s"
                             if math.isfinite(speed_limit) else None))
    ax.set_xlabel(style.label("peak torque", "N m"))
    ax.set_ylabel(style.label("peak hinge speed", "rad/s"))
    ax.set_title("tail vs wheel: screened requirements", fontsize=10)
    style.figure_legend(fig, axes, ncols=3,
                        title="filled: meets every limit; hollow: does not")
    figures["feasible"] = fig

    if verification:
        fig, axes = style.new_figure(1, 1, panel=(7.0, 4.2))
        ax = axes[0, 0]
        for k, (name, marker, text) in enumerate((
                ("peak_torque", "o", "peak torque"), ("peak_speed", "s", "peak hinge speed"),
                ("peak_power", "^", "peak power"), ("sweep", "x", "hinge sweep"))):
            x = [i + 0.15 * (k - 1.5) for i, r in enumerate(verification)]
            y = [100.0 * (r.get(f"err_{name}") if r.get(f"err_{name}") is not None else math.nan)
                 for r in verification]
            ax.plot(x, y, marker, ls="none", label=text)
        style.guide_line(ax, 0.0)
        ax.set_xticks(range(len(verification)))
        ax.set_xticklabels([f"{r['appendage'][0]}{r['design']}" for r in verification],
                           rotation=90, fontsize=7)
        ax.set_xlabel(style.label("verified design (t: tail, w: wheel; number: its row)", "-"))
        ax.set_ylabel(style.label("simulated / screened - 1", "%"))
        ax.set_title("closed-loop Drake simulation vs screening", fontsize=10)
        style.legend(ax)
        figures["verification"] = fig
    if out_dir is None:
        return figures
    out_dir = Path(out_dir)
    return {f"plot_{name}": style.save(fig, out_dir / f"sweep_{name}.png", dpi=110)
            for name, fig in figures.items()}


def _limit_text(value, unit):
    return f"{style.number(value)} {unit}" if math.isfinite(value) else "none"
