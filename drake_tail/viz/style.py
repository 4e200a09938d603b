"""The one plotting style of the package: helpers every figure of :mod:`drake_tail.viz` uses.

* :func:`new_figure`: a bare :class:`matplotlib.figure.Figure` (never pyplot: nothing registered
  with a figure manager, any backend incl. Agg) with a constrained layout and styled panels;
* :func:`label`: an axis label with its unit in brackets, ``"peak torque [N m]"`` (``[-]`` for a
  dimensionless quantity);
* :func:`number`: a value with sensible precision for titles and legends (``0.1``, never
  ``0.09999999999999999``);
* :func:`log_axis`: a logarithmic axis whose tick labels are plain numbers in one format per
  axis: decimals (``60``, ``0.02``) when the view lies within 0.001 .. 10000, else every label
  in the short exponent form (``1e-5``, ``2e3``, ``1e6``), never ``6x10^1`` or ``1000000``;
* :func:`limit_line`, :func:`shade_below`, :func:`shade_box`: actuator limits and the feasible
  region drawn so that they always lie inside the axes (the limits are widened to include them,
  the shading is clipped to the final view);
* :func:`guide_line`: a reference line (zero, a phase boundary) that carries no data and so no
  legend entry;
* :func:`legend`, :func:`figure_legend`: every labelled artist in a legend;
* :func:`save`: write through :func:`drake_tail.io.files.save_figure` (atomic).

Conventions the figure tests check (``tests/viz/figure_checks.py``): every plotted line,
collection and patch has a legend entry (guide lines excepted), limit lines and shaded regions
lie within the axes limits, every axis label carries its unit in brackets, log-axis tick labels
are plain numbers, and no printed value has more digits than it means.
"""

import math

import numpy as np
from matplotlib import colormaps
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from matplotlib.ticker import LogFormatter

from drake_tail.io.files import save_figure

__all__ = ["GUIDE", "LIMIT_COLOR", "FEASIBLE_COLOR", "DECIMAL_RANGE", "number", "label",
           "new_figure",
           "PlainLogFormatter", "log_axis", "limit_line", "shade_below", "shade_box",
           "guide_line", "sequential_colors", "legend", "figure_legend", "save"]

GUIDE = "drake_tail.guide"        # gid of reference lines that need no legend entry
LIMIT_COLOR = "tab:red"           # actuator limits
FEASIBLE_COLOR = "tab:green"      # the region that meets every limit
_FEASIBLE_ALPHA = 0.12
_FONT = 8                         # legend and tick-label size [pt]


def number(value, digits: int = 3) -> str:
    """``value`` with ``digits`` significant digits for a title or a legend: ``0.1`` for
    0.09999999999999999, ``12346`` (not ``1.23e+04``) below a million, ``"none"`` for None,
    ``"inf"``/``"nan"`` as such.

    Args:
        value: a real number (or None).
        digits: significant digits (>= 1).

    Returns:
        The text, without trailing zeros.
    """
    if value is None:
        return "none"
    x = float(value)
    if not math.isfinite(x):
        return str(x)
    if x == 0.0:
        return "0"
    if 10 ** digits <= abs(x) < 1e6:
        return f"{x:.0f}"
    return f"{x:.{digits}g}"


def label(quantity: str, unit: str) -> str:
    """An axis label with its unit: ``label("peak torque", "N m") == "peak torque [N m]"``.

    Args:
        quantity: what is plotted.
        unit: its SI unit; ``"-"`` (or ``""``) for a dimensionless quantity or a count.
    """
    return f"{quantity} [{unit or '-'}]"


def _style_axes(ax):
    ax.grid(True, which="major", alpha=0.3)
    ax.tick_params(labelsize=_FONT + 1)
    ax.tick_params(which="minor", labelsize=_FONT)


def new_figure(nrows: int = 1, ncols: int = 1, *, panel=(5.0, 3.2), **subplots_kw):
    """A constrained-layout Figure with ``nrows x ncols`` styled panels.

    Args:
        nrows, ncols: the grid of panels.
        panel: (width, height) of one panel [in]; the figure is ``ncols x width`` by
            ``nrows x height``.
        **subplots_kw: passed to :meth:`matplotlib.figure.Figure.subplots` (``sharex``,
            ``height_ratios``, ...); ``squeeze`` defaults to False (always a 2-D array).

    Returns:
        ``(figure, axes)``, ``axes`` an array of shape (nrows, ncols) unless ``squeeze=True``.
    """
    subplots_kw.setdefault("squeeze", False)
    figure = Figure(figsize=(panel[0] * ncols, panel[1] * nrows), layout="constrained")
    axes = figure.subplots(nrows, ncols, **subplots_kw)
    for ax in np.ravel(axes):
        _style_axes(ax)
    return figure, axes


#: A log axis whose view lies within this range is labelled in decimals, any other in the short
#: exponent form (one format per axis, so that ``10000`` and ``1e5`` never stand side by side).
DECIMAL_RANGE = (1e-3, 1e4)


class PlainLogFormatter(LogFormatter):
    """Log-axis tick labels as plain numbers in one format per axis (:data:`DECIMAL_RANGE`):
    ``60``, ``200``, ``0.005``, or ``1e-5``, ``3e2``, ``1e6``, instead of ``6x10^1``; which
    ticks are labelled follows :class:`matplotlib.ticker.LogFormatter` (the decades, and the
    minor ticks too when the axis spans less than a decade or so)."""

    def _num_to_string(self, x, vmin, vmax):
        low, high = sorted((abs(vmin), abs(vmax)))
        decimal = DECIMAL_RANGE[0] * (1 - 1e-9) <= low and high <= DECIMAL_RANGE[1] * (1 + 1e-9)
        return _plain(x) if decimal else _exponent(x)


def _plain(x: float) -> str:
    return np.format_float_positional(x, precision=3, unique=True, fractional=False, trim="-")


def _exponent(x: float) -> str:
    """``x`` as ``Me`` + exponent with no ``+`` or leading zeros: ``1e6``, ``2.5e-5``."""
    mantissa, exponent = f"{x:.2e}".split("e")
    return f"{float(mantissa):g}e{int(exponent)}"


def log_axis(ax, which: str = "y"):
    """Make ``which`` (``"x"``, ``"y"`` or ``"both"``) of ``ax`` logarithmic with plain-number tick
    labels (:class:`PlainLogFormatter` on the major and minor ticks)."""
    if which not in ("x", "y", "both"):
        raise ValueError(f"which: {which!r}; accepted 'x', 'y', 'both'")
    for name in ("x", "y") if which == "both" else (which,):
        getattr(ax, f"set_{name}scale")("log")
        axis = getattr(ax, f"{name}axis")
        axis.set_major_formatter(PlainLogFormatter(labelOnlyBase=True))
        axis.set_minor_formatter(PlainLogFormatter(labelOnlyBase=False,
                                                   minor_thresholds=(1, 0.5)))


def _include(ax, values, which: str):
    """Widen the data limits of ``which`` axis so that the autoscaled view shows ``values``."""
    finite = [float(v) for v in np.ravel(values) if v is not None and math.isfinite(float(v))]
    if which == "y" and ax.get_yscale() == "log":
        finite = [v for v in finite if v > 0]
    if which == "x" and ax.get_xscale() == "log":
        finite = [v for v in finite if v > 0]
    if not finite:
        return
    if which == "y":
        ax.dataLim.update_from_data_y(np.asarray(finite), ignore=False)
    else:
        ax.dataLim.update_from_data_x(np.asarray(finite), ignore=False)
    ax.autoscale_view(scalex=which == "x", scaley=which == "y")


def limit_line(ax, value, *, which: str = "y", label=None, color=LIMIT_COLOR, ls="--",
               lw=1.0, **kwargs):
    """A horizontal (``which="y"``) or vertical (``"x"``) limit line at ``value``, inside the axes:
    the view is widened to include it. Nothing is drawn for None or a non-finite value.

    Returns:
        The :class:`matplotlib.lines.Line2D`, or None.
    """
    if value is None or not math.isfinite(float(value)):
        return None
    draw = ax.axhline if which == "y" else ax.axvline
    line = draw(float(value), color=color, ls=ls, lw=lw, label=label, **kwargs)
    _include(ax, [value], which)
    return line


def _freeze(ax):
    """Fix the current (autoscaled) view so that artists added later do not move it."""
    ax.set_xlim(ax.get_xlim())
    ax.set_ylim(ax.get_ylim())


def shade_below(ax, limit, *, which: str = "y", label="meets the limit", color=FEASIBLE_COLOR,
                line_label=None):
    """Shade the feasible side of an upper limit, from the axis edge up to ``limit``, and draw
    the limit line. Call it after the data: the view is widened to include ``limit``, then frozen,
    so the shaded region lies exactly inside the axes.

    Args:
        ax: the Axes.
        limit: the upper limit (data units); nothing is drawn for None or a non-finite value.
        which: ``"y"`` (a horizontal band) or ``"x"`` (a vertical band).
        label: legend entry of the shading; line_label: of the limit line (then drawn dashed in
            :data:`LIMIT_COLOR`; default none: the line is the shading's edge).

    Returns:
        The shading patch, or None.
    """
    if limit is None or not math.isfinite(float(limit)):
        return None
    limit = float(limit)
    _include(ax, [limit], which)
    _freeze(ax)
    low, high = ax.get_ylim() if which == "y" else ax.get_xlim()
    top = min(limit, max(low, high))
    bottom = min(low, high)
    span = ax.axhspan if which == "y" else ax.axvspan
    patch = span(bottom, top, color=color, alpha=_FEASIBLE_ALPHA, lw=0, label=label)
    draw = ax.axhline if which == "y" else ax.axvline
    if line_label is None:  # the edge of the labelled shading
        draw(limit, color=color, lw=1.0, gid=GUIDE)
    else:
        draw(limit, color=LIMIT_COLOR, lw=1.0, ls="--", label=line_label)
    _freeze(ax)
    return patch


def shade_box(ax, x_max, y_max, *, label="feasible", color=FEASIBLE_COLOR, x_label=None,
              y_label=None):
    """Shade the rectangle x <= ``x_max``, y <= ``y_max`` (either None or inf: no bound on that
    axis) from the lower-left corner of the view, after widening the view to include both
    bounds; the region is clipped to the final view, so it lies inside the axes. The bounds are
    drawn as lines, labelled ``x_label``/``y_label`` when given (else they are the shading's
    edges, without a legend entry of their own).

    Returns:
        The shading (a :class:`matplotlib.collections.PolyCollection`), or None when neither
        bound is finite.
    """
    bounds = [None if b is None or not math.isfinite(float(b)) else float(b)
              for b in (x_max, y_max)]
    if bounds == [None, None]:
        return None
    _include(ax, [bounds[0]], "x")
    _include(ax, [bounds[1]], "y")
    _freeze(ax)
    (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
    xe = x1 if bounds[0] is None else min(bounds[0], x1)
    ye = y1 if bounds[1] is None else min(bounds[1], y1)
    shading = ax.fill_between([x0, xe], y0, ye, color=color, alpha=_FEASIBLE_ALPHA, lw=0,
                              label=label)
    for value, which, text in ((bounds[0], "x", x_label), (bounds[1], "y", y_label)):
        if value is not None:
            draw = ax.axvline if which == "x" else ax.axhline
            if text is None:
                draw(value, color=color, lw=1.0, gid=GUIDE)
            else:
                draw(value, color=LIMIT_COLOR, lw=1.0, ls="--", label=text)
    _freeze(ax)
    return shading


def guide_line(ax, value=0.0, *, which: str = "y", **kwargs):
    """A thin grey reference line (zero, a phase boundary): it carries no data, so it has no
    legend entry (gid :data:`GUIDE`). The view is widened to include it."""
    kwargs = {"color": "0.6", "lw": 0.8, **kwargs}
    draw = ax.axhline if which == "y" else ax.axvline
    line = draw(float(value), gid=GUIDE, **kwargs)
    _include(ax, [value], which)
    return line


def sequential_colors(n: int, cmap: str = "viridis"):
    """``n`` distinguishable colours in order (dark to light, without viridis' pale yellow end):
    for ordered levels such as noise levels."""
    cm = colormaps[cmap]
    if n <= 1:
        return [to_hex(cm(0.0))]
    return [to_hex(cm(0.85 * k / (n - 1))) for k in range(n)]


def _unique(pairs, skip=()):
    seen = {}
    for handle, text in pairs:
        if text not in skip:
            seen.setdefault(text, handle)
    return seen


def legend(ax, *, skip=(), **kwargs):
    """A legend of ``ax``'s labelled artists, one entry per distinct label (e.g. the two lines
    of a +-limit), small font, best place; labels in ``skip`` (already in another legend) left
    out. Nothing when no label is left. Returns the legend or None."""
    entries = _unique(zip(*ax.get_legend_handles_labels()), skip)
    if not entries:
        return None
    kwargs = {"fontsize": _FONT, "loc": "best", "framealpha": 0.85, **kwargs}
    return ax.legend(list(entries.values()), list(entries.keys()), **kwargs)


def figure_legend(figure, axes=None, **kwargs):
    """One legend for the whole figure with every distinct label of ``axes`` (default: all the
    figure's axes), placed outside the panels (below by default). Returns the legend or None."""
    pairs = [pair for ax in (figure.axes if axes is None else np.ravel(axes))
             for pair in zip(*ax.get_legend_handles_labels())]
    seen = _unique(pairs)
    if not seen:
        return None
    kwargs = {"fontsize": _FONT, "loc": "outside lower center",
              "ncols": min(len(seen), 4), **kwargs}
    return figure.legend(list(seen.values()), list(seen.keys()), **kwargs)


def save(figure, path, *, dpi: int = 120):
    """Write ``figure`` to ``path`` atomically (format from the suffix; see
    :func:`drake_tail.io.files.save_figure`); None does nothing. Returns the path (or None)."""
    if path is None:
        return None
    return save_figure(figure, path, dpi=dpi)
