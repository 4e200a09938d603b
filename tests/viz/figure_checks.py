"""The figure checker every figure test applies: it inspects matplotlib's objects (never pixels).

:func:`check_figure` draws the figure without rendering (so tick labels and the layout are final)
and asserts, for every Axes that shows data:

* legend: every visible line, collection (scatter, shaded region) and patch (axhspan, step
  histogram) with data has a label (not ``_...``) that appears in a legend of the figure (an
  Axes legend or a figure legend); bar containers by their label. Exempt: reference lines made
  by :func:`drake_tail.viz.style.guide_line` (gid ``drake_tail.guide``), which must be straight
  horizontal or vertical lines;
* inside: every line, collection and patch lies within the axes limits (its vertices, in display
  coordinates, inside the Axes' box with a 1.5 pixel tolerance);
* units: the x and y labels of every axis that shows tick labels (a shared axis whose labels
  are hidden needs none) end in a unit in brackets (``[N m]``, ``[-]``);
* log axes: no tick label in ``x10^`` form (no ``^``, ``\\times`` or ``$``);
* numbers: no text of the figure (titles, labels, legends, table cells) prints a number with
  more than 6 decimals (``0.09999999999999999``).

Each failure names the Axes (by its title or y label) and the artist.
"""

import re

import numpy as np
from matplotlib.collections import Collection, PathCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Text

GUIDE = "drake_tail.guide"
UNIT = re.compile(r"\[[^\[\]]+\]\s*$")
LONG_NUMBER = re.compile(r"\d\.\d{7,}")
SCIENTIFIC_TICK = re.compile(r"\^|\\times|\$")
TOLERANCE_PX = 1.5


def _name(ax):
    x, y, _, _ = ax.get_position().bounds
    return repr(ax.get_title() or ax.get_ylabel() or f"axes at ({x:.2f}, {y:.2f})")


def _legend_texts(figure):
    texts = set()
    legends = [ax.get_legend() for ax in figure.axes] + list(figure.legends)
    for leg in legends:
        if leg is not None:
            texts.update(t.get_text() for t in leg.get_texts())
    return texts


def _display_points(artist):
    """The artist's data vertices in display coordinates (finite ones), or an empty array."""
    if isinstance(artist, Line2D):
        xy = np.asarray(artist.get_xydata(), dtype=float)
        transform = artist.get_transform()
    elif isinstance(artist, Patch):
        xy = np.asarray(artist.get_path().vertices, dtype=float)
        transform = artist.get_transform()
    elif isinstance(artist, PathCollection):      # scatter: the marker centres
        xy = np.asarray(artist.get_offsets(), dtype=float).reshape(-1, 2)
        transform = artist.get_offset_transform()
    elif isinstance(artist, Collection):          # fill_between, line collections: the vertices
        verts = [p.vertices for p in artist.get_paths() if len(p.vertices)]
        if not verts:
            return np.zeros((0, 2))
        xy, transform = np.vstack(verts), artist.get_transform()
    else:
        return np.zeros((0, 2))
    if xy.size == 0:
        return np.zeros((0, 2))
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    if xy.size == 0:
        return np.zeros((0, 2))
    return transform.transform(xy)


def _has_data(artist) -> bool:
    return artist.get_visible() and _display_points(artist).size > 0


def _is_axis_aligned(line) -> bool:
    xy = np.asarray(line.get_xydata(), dtype=float)
    return len(xy) >= 2 and (np.ptp(xy[:, 0]) == 0 or np.ptp(xy[:, 1]) == 0)


def _data_artists(ax):
    """(artist, what) for every line, collection and patch of ``ax`` that carries data, with
    bar-container members replaced by their container."""
    in_container = set()
    items = []
    for container in ax.containers:
        members = [c for c in container if isinstance(c, Patch)]
        in_container.update(id(c) for c in members)
        if any(_has_data(m) for m in members):
            items.append((container, "bar container", members))
    for line in ax.lines:
        if _has_data(line):
            items.append((line, "line", [line]))
    for coll in ax.collections:
        if _has_data(coll):
            items.append((coll, type(coll).__name__, [coll]))
    for patch in ax.patches:
        if id(patch) not in in_container and _has_data(patch):
            items.append((patch, type(patch).__name__, [patch]))
    return items


def tick_texts(axis):
    """The non-empty tick labels (major and minor) of ``axis`` whose ticks are in the view."""
    low, high = sorted(axis.get_view_interval())
    texts = []
    for ticks, locs in ((axis.get_major_ticks(), axis.get_majorticklocs()),
                        (axis.get_minor_ticks(), axis.get_minorticklocs())):
        for tick, loc in zip(ticks, locs):
            text = tick.label1.get_text()
            if text and low <= loc <= high:
                texts.append(text)
    return texts


def _shows_data(ax) -> bool:
    return ax.axison and bool(ax.lines or ax.collections or ax.patches or ax.containers)


def check_figure(figure, *, inside: bool = True):
    """Assert the package's figure conventions on ``figure`` (see the module docstring).

    Args:
        figure: a :class:`matplotlib.figure.Figure`.
        inside: also check that every line, collection and patch lies within its axes.

    Returns:
        The number of Axes checked (> 0).
    """
    figure.draw_without_rendering()
    legend_texts = _legend_texts(figure)
    problems = []
    checked = 0
    for ax in figure.axes:
        if not _shows_data(ax):
            continue
        checked += 1
        name = _name(ax)
        box = ax.get_window_extent()
        for artist, what, members in _data_artists(ax):
            text = artist.get_label() or ""
            if what == "bar container" and text.startswith("_"):
                text = members[0].get_label() or ""     # hist() labels the first bar
            if isinstance(artist, Line2D) and artist.get_gid() == GUIDE:
                if not _is_axis_aligned(artist):
                    problems.append(f"{name}: guide line {text!r} is not horizontal/vertical")
            elif text.startswith("_") or not text:
                problems.append(f"{name}: a {what} without a label ({text!r})")
            elif text not in legend_texts:
                problems.append(f"{name}: {what} {text!r} is not in any legend")
            if inside:
                for member in members:
                    points = _display_points(member)
                    low = points.min(axis=0)
                    high = points.max(axis=0)
                    if (low[0] < box.x0 - TOLERANCE_PX or high[0] > box.x1 + TOLERANCE_PX
                            or low[1] < box.y0 - TOLERANCE_PX or high[1] > box.y1 + TOLERANCE_PX):
                        problems.append(f"{name}: {what} {text!r} reaches outside the axes "
                                        f"(x {ax.get_xlim()}, y {ax.get_ylim()})")
                        break
        for which in ("x", "y"):
            axis_label = getattr(ax, f"get_{which}label")()
            shown = any(t.get_visible() and t.get_text()
                        for t in getattr(ax, f"get_{which}ticklabels")())
            if shown and not UNIT.search(axis_label):
                problems.append(f"{name}: {which} label {axis_label!r} has no [unit]")
        for which in ("x", "y"):
            axis = getattr(ax, f"{which}axis")
            if axis.get_scale() != "log":
                continue
            labels = tick_texts(axis)
            bad = [t for t in labels if SCIENTIFIC_TICK.search(t)]
            if bad:
                problems.append(f"{name}: {which} log-axis tick labels in 10^ form: {bad[:4]}")
            if not labels:
                problems.append(f"{name}: {which} log axis without any tick label")
    for text in figure.findobj(Text):
        content = text.get_text()
        if LONG_NUMBER.search(content):
            problems.append(f"text {content!r} prints a number with too many digits")
    assert checked, "a figure without any axes showing data"
    assert not problems, "figure conventions:\n  " + "\n  ".join(problems)
    return checked
