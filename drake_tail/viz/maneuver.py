"""Matplotlib figures from :class:`~drake_tail.drake.maneuver.ManeuverResult` (paper Figs. 3-4).

Figures are built with :class:`matplotlib.figure.Figure` directly, never through ``pyplot``, so
nothing is registered with pyplot's figure manager (no figure to leak or close) and any backend,
including a headless ``Agg``, works. Files are written atomically: a temporary file in the target's
folder, then :func:`os.replace`.
"""

import numpy as np
from matplotlib.figure import Figure

from drake_tail.io.files import save_figure

__all__ = ["plot_maneuver"]

# (title, y label with units, function of a result -> array, function -> desired array or None)
_PANELS = (
    ("Body angle", r"$\theta$ [deg]", lambda r: np.degrees(r.theta),
     lambda r: (np.degrees(r.desired[:, 0])
                if r.desired is not None and r.plan.controller == "body-angle" else None)),
    ("Hinge angle", r"$q$ [deg]", lambda r: np.degrees(r.q),
     lambda r: (np.degrees(r.desired[:, 0])
                if r.desired is not None and r.plan.controller == "tail-angle" else None)),
    ("Applied hinge torque", r"$\tau$ [N m]", lambda r: r.applied_torque, lambda r: None),
    ("Motor speed", r"$\dot q$ [rad/s]", lambda r: r.qdot, lambda r: None),
)


def _as_list(results):
    if isinstance(results, (list, tuple)):
        return list(results)
    return [results]


def _default_label(result) -> str:
    p = result.params
    return f"{p.appendage}, r = {p.r:g} m, {result.plan.controller}"


def plot_maneuver(results, labels=None, colors=None, path=None) -> Figure:
    """Four panels over time [s]: body angle [deg], hinge angle [deg], applied torque [N m] and
    motor (hinge) speed [rad/s]; several results are overlaid.

    The planned trajectory (body angle for body-angle control, hinge angle for tail-angle control)
    is drawn dashed; when a torque limit clipped the command, the commanded torque is drawn dotted.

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
    fig = Figure(figsize=(10.0, 6.5), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True).ravel()
    for i, (result, label) in enumerate(zip(results, labels)):
        color = colors[i] if colors is not None else f"C{i % 10}"
        t = np.asarray(result.time)
        for ax, (_, _, value, desired) in zip(axes, _PANELS):
            ax.plot(t, value(result), color=color, lw=1.6, label=label)
            target = desired(result)
            if target is not None:
                ax.plot(t, target, color=color, lw=1.0, ls="--", alpha=0.7,
                        label=f"{label} (plan)")
        limit = result.torque_limit
        if limit is not None and np.any(np.abs(result.commanded_torque) > limit * (1 + 1e-12)):
            axes[2].plot(t, result.commanded_torque, color=color, lw=1.0, ls=":",
                         label=f"{label} (commanded)")
            for sign in (-1, 1):
                axes[2].axhline(sign * limit, color=color, lw=0.8, ls="-.", alpha=0.5)
    for ax, (title, ylabel, _, _) in zip(axes, _PANELS):
        ax.set_title(title)
        ax.set_ylabel(ylabel)
        ax.set_xlabel("time $t$ [s]")
        ax.tick_params(labelbottom=True)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize="small", loc="best")
    if path is not None:
        save_figure(fig, path)
    return fig
