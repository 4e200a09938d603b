"""Matplotlib figures from :class:`~drake_tail.drake.maneuver_result.ManeuverResult` (paper
Figs. 3-4).

Figures are built with :class:`matplotlib.figure.Figure` directly, never through ``pyplot``, so
nothing is registered with pyplot's figure manager (no figure to leak or close) and any backend,
including a headless ``Agg``, works; the style is :mod:`drake_tail.viz.style`. Files are written
atomically: a temporary file in the target's folder, then :func:`os.replace`.
"""

import numpy as np

from drake_tail.viz import actuation, style

__all__ = ["plot_maneuver"]

# (title, y label with units, function of a result -> array, function -> desired array or None)
_PANELS = (
    ("Body angle", style.label(r"body angle $\theta$", "deg"), lambda r: np.degrees(r.theta),
     lambda r: (np.degrees(r.desired[:, 0])
                if r.desired is not None and r.plan.controller == "body-angle" else None)),
    ("Hinge angle", style.label("hinge angle $q$", "deg"), lambda r: np.degrees(r.q),
     lambda r: (np.degrees(r.desired[:, 0])
                if r.desired is not None and r.plan.controller == "tail-angle" else None)),
    ("Hinge torque: applied (solid)", style.label(r"hinge torque $\tau$", "N m"), None, None),
    ("Motor speed", None, None, None),
)


def _as_list(results):
    if isinstance(results, (list, tuple)):
        return list(results)
    return [results]


def _default_label(result) -> str:
    p = result.params
    return f"{p.appendage}, r = {style.number(p.r)} m, {result.plan.controller}"


def plot_maneuver(results, labels=None, colors=None, path=None):
    """Four panels over time [s]: body angle [deg], hinge angle [deg], hinge torque [N m] and
    rotor speed [rad/s] (gear ratio x hinge rate; the hinge rate itself without a motor);
    several results are overlaid.

    The planned trajectory (body angle for body-angle control, hinge angle for tail-angle control)
    is drawn dashed, the hinge range (when the result has one) dotted. The torque panel shows the
    applied torque (solid) and, when a limit clipped the command, the commanded torque (dotted),
    the torque limit (dash-dot) and, for a result with a motor, its envelope at the logged hinge
    rate; each has a legend entry (the runs' entries in the first panel's legend, the torque
    details in the torque panel's).

    Args:
        results: one ManeuverResult or a sequence of them.
        labels: legend entries, one per result (default: appendage, hinge offset, controller).
        colors: matplotlib colors, one per result (default: the property cycle).
        path: if given, the figure is saved there (format from the suffix, e.g. ``.png``, ``.pdf``),
            atomically.

    Returns:
        The :class:`matplotlib.figure.Figure` (not registered with pyplot).

    Raises:
        ValueError: empty ``results``, mismatched ``labels``/``colors``, or an unknown file suffix.
        OSError: the target folder is missing or not writable (the target is left untouched).
    """
    results = _as_list(results)
    if not results:
        raise ValueError("results: need at least one ManeuverResult")
    labels = [_default_label(r) for r in results] if labels is None else list(labels)
    if len(labels) != len(results):
        raise ValueError(f"labels: got {len(labels)} for {len(results)} results")
    if colors is not None:
        colors = list(colors)
        if len(colors) != len(results):
            raise ValueError(f"colors: got {len(colors)} for {len(results)} results")
    fig, grid = style.new_figure(2, 2, panel=(5.0, 3.25), sharex=True)
    axes = grid.ravel()
    drawn = set()    # limits already drawn (overlaid runs often share them)
    for i, (result, label) in enumerate(zip(results, labels)):
        color = colors[i] if colors is not None else f"C{i % 10}"
        t = np.asarray(result.time)
        for ax, (_, _, value, desired) in zip(axes[:2], _PANELS):
            ax.plot(t, value(result), color=color, lw=1.6, label=label)
            target = desired(result)
            if target is not None:
                ax.plot(t, target, color=color, lw=1.0, ls="--", alpha=0.7,
                        label=f"{label} (plan)")
        hinge_range = actuation.hinge_range_of(result)
        if hinge_range not in drawn:
            actuation.draw_hinge_range(axes[1], *hinge_range)
            drawn.add(hinge_range)
        limit = actuation.torque_limit_of(result)
        actuation.draw_torque(axes[2], result, color=color, label=label,
                              show_limit=("torque", limit) not in drawn)
        drawn.add(("torque", limit))
        actuation.draw_rotor_speed(axes[3], result, color=color, label=label)
    speed_label = actuation.rotor_speed_label(results[0])
    if len({actuation.gear_ratio_of(r) for r in results}) > 1:
        speed_label = style.label("rotor speed = gear ratio x hinge rate", "rad/s")
    for ax, (title, ylabel, _, _) in zip(axes, _PANELS):
        ax.set_title(title)
        ax.set_ylabel(ylabel or speed_label)
        ax.set_xlabel(style.label("time $t$", "s"))
        ax.tick_params(labelbottom=True)
    first = style.legend(axes[0])
    shown = {t.get_text() for t in first.get_texts()} if first is not None else set()
    for ax in axes[1:]:   # the limits and details each panel adds
        style.legend(ax, skip=shown)
    style.save(fig, path, dpi=100)
    return fig
