"""The paper's figures and Table I as matplotlib figures (paper Fig. 3, Fig. 4, Table I).

Colors follow the paper: Fig. 3 red = reaction wheel, black = tail; Fig. 4 red = hinge at the
body's CoM (r = 0), black = hinge at the edge (r = 0.4 m). Every axis carries its unit (the style
of :mod:`drake_tail.viz.style`).
"""

import math

import numpy as np

from drake_tail.viz import style

__all__ = ["figure3", "figure4", "table1_figure"]

_PANELS = (("body angle", style.label(r"$\theta$", "deg"), lambda r: np.degrees(r.theta)),
           ("hinge angle", style.label("$q$", "deg"), lambda r: np.degrees(r.q)),
           ("hinge torque", style.label(r"$\tau$", "N m"), lambda r: r.applied_torque),
           ("hinge rate", style.label(r"$\dot q$", "rad/s"), lambda r: r.qdot))


def _figure(rows, cols, width=12.0, height=3.0):
    fig, axes = style.new_figure(rows, cols, panel=(width / cols, height))
    fig.set_dpi(100)
    return fig, axes


def _draw_row(axes_row, curves, row_title=None):
    for ax, (title, ylabel, getter) in zip(axes_row, _PANELS):
        for result, label, color in curves:
            ax.plot(result.time, getter(result), color=color, label=label, lw=1.6)
        ax.set_title(f"{row_title}: {title}" if row_title else title, fontsize=10)
        ax.set_xlabel(style.label("time", "s"))
        ax.set_ylabel(ylabel)
    style.legend(axes_row[0])


def figure3(tail, wheel):
    """Fig. 3: tail (black) vs reaction wheel (red) of equal MoI, both at r = 0.4 m.

    Args:
        tail, wheel: :class:`~drake_tail.drake.maneuver_result.ManeuverResult` of the 10 deg
            maneuver.
    Returns:
        a matplotlib Figure (not attached to pyplot; nothing to close).
    """
    fig, axes = _figure(1, 4, height=3.4)
    _draw_row(axes[0], [(wheel, "reaction wheel", "red"), (tail, "tail", "black")])
    fig.suptitle("Fig. 3: body-angle control of a 10 deg maneuver in 0.2 s, appendages of equal "
                 "MoI hinged at r = 0.4 m")
    return fig


def figure4(cases):
    """Fig. 4: first row tail, second row wheel; red r = 0 (hinge at the body CoM), black r = 0.4.

    Args:
        cases: dict with ``tail_r0, tail_r0.4, wheel_r0, wheel_r0.4`` ManeuverResults.
    """
    fig, axes = _figure(2, 4, height=3.2)
    for row, name in enumerate(("tail", "wheel")):
        _draw_row(axes[row], [(cases[f"{name}_r0"], "hinge at body CoM (r = 0)", "red"),
                              (cases[f"{name}_r0.4"], "hinge at edge (r = 0.4 m)", "black")],
                  row_title=name)
    fig.suptitle("Fig. 4: the 10 deg maneuver for different hinge positions")
    return fig


def table1_figure(table, requirements=None):
    """Table I: the cheetah's body pitch over the two flight phases, with the derived rates and,
    when given, what a paper-sized tail and wheel must do to cancel each phase's rotation.

    Args:
        table: ``(rows, phases)`` of :func:`drake_tail.apps.reproduce.cheetah_table`.
        requirements: rows of :func:`drake_tail.apps.reproduce.phase_requirements` (optional).
    """
    rows, phases = table
    if requirements:
        fig, axes = style.new_figure(2, 1, panel=(8.0, 3.2), height_ratios=[3, 2])
        ax, ax_table = axes[0, 0], axes[1, 0]
    else:
        fig, axes = style.new_figure(1, 1, panel=(8.0, 4.0))
        ax, ax_table = axes[0, 0], None
    fig.set_dpi(100)
    for name, color in (("extended", "tab:blue"), ("gathered", "tab:green")):
        t = [r["time_s"] for r in rows if r["phase"] == name]
        y = [r["body_pitch_deg"] for r in rows if r["phase"] == name]
        ph = phases[name]
        ax.plot(t, y, "o-", color=color,
                label=f"{name}: dt = {ph['dt']:.2f} s, dtheta = {math.degrees(ph['dtheta']):.1f} "
                      f"deg, omega = {ph['omega']:.2f} rad/s")
    ax.set_xlabel(style.label("time", "s"))
    ax.set_ylabel(style.label("body pitch", "deg"))
    ax.set_title("Table I: cheetah body pitch during the flight phases")
    style.legend(ax)
    if requirements:
        cells = [[r["phase"], r["appendage"], f"{r['h0_kg_m2_s']:.2f}",
                  f"{r['peak_torque_N_m']:.0f}", f"{r['peak_hinge_rate_rad_s']:.1f}",
                  f"{math.degrees(r['hinge_sweep_rad']):.0f}", f"{r['final_hinge_rate_rad_s']:.1f}"]
                 for r in requirements]
        ax_table.axis("off")
        table_artist = ax_table.table(
            cellText=cells, loc="center", cellLoc="center",
            colLabels=["phase", "appendage", "h0\n[kg m^2/s]", "peak torque\n[N m]",
                       "peak speed\n[rad/s]", "hinge sweep\n[deg]", "end hinge rate\n[rad/s]"])
        table_artist.auto_set_font_size(False)
        table_artist.set_fontsize(8)
        table_artist.scale(1.0, 1.6)
        ax_table.set_title("what the paper's tail and wheel (r = 0.4 m) must do to bring the "
                           "body back to its lift-off pitch by the phase's end", fontsize=9)
    return fig
