"""drake_tail.viz.style (the shared plotting helpers) and the figure checker of
tests/viz/figure_checks.py, which must accept a figure made with the helpers and reject each
violation it is meant to catch."""

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.ticker import LogFormatterSciNotation

from drake_tail.viz import style
from tests.viz.figure_checks import check_figure, tick_texts


def _draw(fig):
    fig.draw_without_rendering()
    return fig


@pytest.mark.parametrize("value, text", [
    (0.09999999999999999, "0.1"), (0.1 + 0.2, "0.3"), (12345.6, "12346"), (2.0, "2"),
    (0.000123456, "0.000123"), (-3.14159, "-3.14"), (1.5e7, "1.5e+07"), (0.0, "0"),
    (None, "none"), (math.inf, "inf")])
def test_number(value, text):
    assert style.number(value) == text


def test_label():
    assert style.label("peak torque", "N m") == "peak torque [N m]"
    assert style.label("success rate", "-") == "success rate [-]"
    assert style.label("flights", "") == "flights [-]"


def test_new_figure_is_not_registered_with_pyplot():
    before = plt.get_fignums()
    fig, axes = style.new_figure(2, 3, panel=(4.0, 3.0), sharex=True)
    assert axes.shape == (2, 3)
    assert tuple(fig.get_size_inches()) == (12.0, 6.0)
    assert plt.get_fignums() == before


@pytest.mark.parametrize("low, high", [(50.5, 58.0), (2.0, 30000.0), (0.002, 0.009)])
def test_log_ticks_are_plain_numbers(low, high):
    fig, axes = style.new_figure()
    ax = axes[0, 0]
    ax.plot([0, 1], [low, high], label="data")
    style.log_axis(ax, "y")
    _draw(fig)
    labels = tick_texts(ax.yaxis)
    assert labels, "a log axis with no tick label"
    for text in labels:
        float(text)  # a plain number, e.g. "60", not "$\\mathdefault{6\\times10^{1}}$"
    # The labelled values are inside the view.
    values = [float(t) for t in labels]
    assert min(values) >= low * 0.9 and max(values) <= high * 1.1


@pytest.mark.parametrize("low, high, exponent", [(50.5, 58.0, False), (2.0, 3000.0, False),
                                                (10.0, 2e6, True), (3e-6, 0.5, True)])
def test_log_ticks_have_one_format_per_axis(low, high, exponent):
    """Decimals inside 0.001 .. 10000, else every label in the short exponent form: never
    ``10000`` next to ``1e5`` or ``1000000`` spelled out."""
    fig, axes = style.new_figure()
    ax = axes[0, 0]
    ax.plot([0, 1], [low, high], label="data")
    style.log_axis(ax, "y")
    _draw(fig)
    labels = tick_texts(ax.yaxis)
    assert labels and all(("e" in text) is exponent for text in labels), labels
    assert all(len(text) <= 6 for text in labels), labels


def test_log_axis_argument():
    fig, axes = style.new_figure()
    with pytest.raises(ValueError, match="which"):
        style.log_axis(axes[0, 0], "z")


def test_limit_line_widens_the_view():
    fig, axes = style.new_figure()
    ax = axes[0, 0]
    ax.plot([0, 1], [51.0, 58.0], label="data")
    line = style.limit_line(ax, 50.0, label="torque limit 50 N m")
    assert ax.get_ylim()[0] < 50.0
    assert style.limit_line(ax, math.inf) is None and style.limit_line(ax, None) is None
    assert line.get_label() == "torque limit 50 N m"


@pytest.mark.parametrize("log", [False, True])
@pytest.mark.parametrize("limit", [50.0, 55.0, 80.0])
def test_shade_below_stays_inside(limit, log):
    """The limit below, inside or above the data: the shading spans [bottom of the view, limit]
    and the view contains it."""
    fig, axes = style.new_figure()
    ax = axes[0, 0]
    ax.scatter([1, 2, 3], [51.0, 55.0, 58.0], label="designs")
    if log:
        style.log_axis(ax, "y")
    patch = style.shade_below(ax, limit, label="meets the limit")
    ax.set(xlabel=style.label("design", "-"), ylabel=style.label("torque", "N m"))
    bottom, top = ax.get_ylim()
    assert bottom <= limit <= top
    assert patch.get_y() == pytest.approx(bottom)
    assert patch.get_y() + patch.get_height() == pytest.approx(min(limit, top))
    style.legend(ax)
    check_figure(fig)


def test_shade_box_stays_inside():
    fig, axes = style.new_figure()
    ax = axes[0, 0]
    ax.scatter([51.0, 55.0], [20.0, 600.0], label="designs")
    style.log_axis(ax, "both")
    shading = style.shade_box(ax, 50.0, 60.0, label="feasible", x_label="torque limit",
                              y_label="speed limit")
    (x0, x1), (y0, _) = ax.get_xlim(), ax.get_ylim()
    verts = shading.get_paths()[0].vertices
    assert verts[:, 0].min() >= x0 * (1 - 1e-12) and verts[:, 0].max() <= 50.0 * (1 + 1e-12)
    assert verts[:, 1].min() >= y0 * (1 - 1e-12) and verts[:, 1].max() <= 60.0 * (1 + 1e-12)
    assert x0 < 50.0 < x1
    ax.set(xlabel=style.label("torque", "N m"), ylabel=style.label("speed", "rad/s"))
    style.legend(ax)
    check_figure(fig)
    assert style.shade_box(ax, None, math.inf) is None


def test_sequential_colors_are_distinct():
    colors = style.sequential_colors(5)
    assert len(set(colors)) == 5
    assert style.sequential_colors(1) == [colors[0]]


def test_save(tmp_path):
    fig, _ = style.new_figure()
    assert style.save(fig, None) is None
    path = style.save(fig, tmp_path / "a.png")
    assert path.read_bytes()[:4] == b"\x89PNG"


# ------------------------------------------------------------------- the checker itself
def _good_figure():
    fig, axes = style.new_figure(1, 2)
    ax = axes[0, 0]
    t = np.linspace(0.0, 1.0, 11)
    ax.plot(t, 30 * t, label="torque")
    style.limit_line(ax, 20.0, label="torque limit")
    style.guide_line(ax, 0.0)
    ax.set(xlabel=style.label("time", "s"), ylabel=style.label("torque", "N m"))
    style.legend(ax)
    ax = axes[0, 1]
    ax.scatter([1.0, 2.0], [60.0, 70.0], label="designs")
    style.log_axis(ax, "y")
    style.shade_below(ax, 65.0, label="meets the speed limit")
    ax.set(xlabel=style.label("mass", "kg"), ylabel=style.label("speed", "rad/s"))
    style.legend(ax)
    return fig, axes


def test_checker_accepts_a_good_figure():
    fig, _ = _good_figure()
    assert check_figure(fig) == 2


def _violations():
    """(what the checker must say, a change that breaks one convention)."""
    def unlabelled(axes):
        axes[0, 0].plot([0, 1], [1, 2])

    def not_in_legend(axes):
        axes[0, 0].plot([0, 1], [1, 2], label="late")

    def span_outside(axes):
        ax = axes[0, 1]
        ax.axhspan(1e-3, 65.0, label="meets the speed limit", alpha=0.1)
        style.legend(ax)

    def line_outside(axes):
        axes[0, 0].set_ylim(25.0, 40.0)   # the 20 N m limit line below the view

    def no_unit(axes):
        axes[0, 0].set_ylabel("torque")

    def scientific_ticks(axes):
        axes[0, 1].yaxis.set_major_formatter(LogFormatterSciNotation())
        axes[0, 1].yaxis.set_minor_formatter(LogFormatterSciNotation(labelOnlyBase=False))

    def long_number(axes):
        axes[0, 0].set_title(f"r = {np.linspace(0.0, 0.3, 4)[1]} m")

    def slanted_guide(axes):
        axes[0, 0].plot([0, 1], [0, 5], gid=style.GUIDE)

    return [("without a label", unlabelled), ("not in any legend", not_in_legend),
            ("outside the axes", span_outside), ("outside the axes", line_outside),
            ("no [unit]", no_unit), ("10^ form", scientific_ticks),
            ("too many digits", long_number), ("not horizontal/vertical", slanted_guide)]


@pytest.mark.parametrize("message, breaking", _violations(),
                         ids=[f.__name__ for _, f in _violations()])
def test_checker_rejects(message, breaking):
    fig, axes = _good_figure()
    breaking(axes)
    with pytest.raises(AssertionError, match=message.replace("[", r"\[").replace("^", r"\^")):
        check_figure(fig)


def test_every_package_figure_is_made_by_the_style():
    """No module of the package builds a Figure or subplots itself: they all go through
    style.new_figure (the one place that sets the layout and the panel style)."""
    import re
    from pathlib import Path

    import drake_tail
    root = Path(drake_tail.__file__).parent
    pattern = re.compile(r"^[^#\n]*(\bFigure\(|\.subplots\(|\bplt\.|import pyplot)", re.M)
    allowed = {root / "viz" / "style.py",
               root / "cli" / "common.py"}   # Figure().canvas: the writable file formats only
    offenders = [f"{path.relative_to(root)}: {match.group(0).strip()}"
                 for path in sorted(root.rglob("*.py")) if path not in allowed
                 for match in pattern.finditer(path.read_text())
                 if not match.group(0).lstrip().startswith(("\"", "'", ":", "``"))
                 and "`" not in match.group(0)]
    assert not offenders, offenders
