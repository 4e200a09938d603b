"""The gear-ratio study of :func:`drake_tail.analysis.gear_selection.select_gear_ratio` as a
figure: minimum maneuver time against gear ratio, with the best ratio and the inertia match
N* = sqrt(I_load / J_m). A bare matplotlib Figure (never pyplot, so nothing to close; any backend
incl. Agg), saved atomically through :func:`drake_tail.io.files.save_figure`."""

import math

from matplotlib.figure import Figure

from drake_tail.analysis.gear_selection import GearSelection
from drake_tail.io.files import save_figure

__all__ = ["plot_gear_selection"]


def plot_gear_selection(selection: GearSelection, path=None) -> Figure:
    """Minimum maneuver time [s] (left) and peak rotor speed [rad/s] (right) against the gear
    ratio (log axis); the best ratio and N* marked. Saved to ``path`` if given. Returns the
    Figure."""
    rows = [r for r in selection.table if r["feasible"]]
    fig = Figure(figsize=(10.0, 4.0), layout="constrained")
    ax_time, ax_speed = fig.subplots(1, 2)
    ratios = [r["gear_ratio"] for r in rows]
    ax_time.plot(ratios, [r["min_time"] for r in rows], "o-", ms=3, label="minimum time")
    ax_speed.plot(ratios, [r["peak_rotor_speed"] for r in rows], "o-", ms=3, color="C2",
                  label="peak rotor speed")
    free = selection.request.get("free_speed")
    if free is not None:
        ax_speed.axhline(free, color="C3", ls="--", label="motor free speed")
    for ax in (ax_time, ax_speed):
        if math.isfinite(selection.best_gear_ratio):
            ax.axvline(selection.best_gear_ratio, color="k", lw=1,
                       label=f"best N = {selection.best_gear_ratio:.3g}")
        if math.isfinite(selection.inertia_match_ratio):
            ax.axvline(selection.inertia_match_ratio, color="C1", ls=":", lw=2,
                       label=f"inertia match N* = {selection.inertia_match_ratio:.3g}")
        ax.set_xscale("log")
        ax.set_xlabel("gear ratio N [1]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    ax_time.set_ylabel("minimum maneuver time [s]")
    ax_speed.set_ylabel("peak rotor speed [rad/s]")
    ax_speed.set_yscale("log")
    if math.isfinite(selection.best_time):
        fig.suptitle(f"Gear ratio vs maneuver time: best N = {selection.best_gear_ratio:.3g}, "
                     f"T = {selection.best_time:.4g} s")
    if path is not None:
        save_figure(fig, path)
    return fig
