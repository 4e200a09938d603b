"""The gear-ratio study of :func:`drake_tail.analysis.gear_selection.select_gear_ratio` as a
figure: minimum maneuver time against gear ratio, with the best ratio and the inertia match
N* = sqrt(I_load / J_m). A bare matplotlib Figure (never pyplot, so nothing to close; any backend
incl. Agg) in the style of :mod:`drake_tail.viz.style`, saved atomically through
:func:`drake_tail.io.files.save_figure`."""

import math

from drake_tail.analysis.gear_selection import GearSelection
from drake_tail.viz import style

__all__ = ["plot_gear_selection"]


def plot_gear_selection(selection: GearSelection, path=None):
    """Minimum maneuver time [s] (left) and peak rotor speed [rad/s] (right) against the gear
    ratio (log axis); the best ratio and N* marked. Saved to ``path`` if given. Returns the
    Figure."""
    rows = [r for r in selection.table if r["feasible"]]
    fig, axes = style.new_figure(1, 2, panel=(5.0, 4.0))
    ax_time, ax_speed = axes[0]
    ratios = [r["gear_ratio"] for r in rows]
    ax_time.plot(ratios, [r["min_time"] for r in rows], "o-", ms=3, label="minimum time")
    ax_speed.plot(ratios, [r["peak_rotor_speed"] for r in rows], "o-", ms=3, color="C2",
                  label="peak rotor speed")
    free = selection.request.get("free_speed")
    if free is not None:
        style.limit_line(ax_speed, free, label=f"motor free speed {style.number(free)} rad/s")
    for ax in (ax_time, ax_speed):
        if math.isfinite(selection.best_gear_ratio):
            ax.axvline(selection.best_gear_ratio, color="k", lw=1,
                       label=f"best N = {style.number(selection.best_gear_ratio)}")
        if math.isfinite(selection.inertia_match_ratio):
            ax.axvline(selection.inertia_match_ratio, color="C1", ls=":", lw=2,
                       label=f"inertia match N* = {style.number(selection.inertia_match_ratio)}")
        style.log_axis(ax, "x")
        ax.set_xlabel(style.label("gear ratio N", "1"))
        ax.grid(True, which="both", alpha=0.3)
    ax_time.set_ylabel(style.label("minimum maneuver time", "s"))
    ax_speed.set_ylabel(style.label("peak rotor speed", "rad/s"))
    style.log_axis(ax_speed, "y")
    for ax in (ax_time, ax_speed):
        style.legend(ax)
    if math.isfinite(selection.best_time):
        fig.suptitle(f"Gear ratio vs maneuver time: best N = "
                     f"{style.number(selection.best_gear_ratio)}, T = "
                     f"{style.number(selection.best_time, 4)} s")
    style.save(fig, path, dpi=100)
    return fig
