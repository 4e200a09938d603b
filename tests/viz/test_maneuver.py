"""viz.maneuver.plot_maneuver: four panels with units, overlays, atomic saving, no pyplot
leaks."""
import math
import os

import matplotlib
import matplotlib.image
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.figure import Figure

from drake_tail.drake.maneuver import simulate
from drake_tail.model.params import paper_tail, paper_wheel
from drake_tail.viz.maneuver import plot_maneuver

UNITS = ("[deg]", "[deg]", "[N m]", "[rad/s]")


@pytest.fixture(scope="module")
def results():
    kwargs = dict(dtheta=math.radians(10.0), duration=0.2, log_period=2e-3)
    tail = simulate(params=paper_tail(0.4), **kwargs)
    limited = simulate(params=paper_wheel(0.4), torque_limit=20.0, **kwargs)
    return tail, limited


def test_backend_is_agg():
    assert matplotlib.get_backend().lower() == "agg"


def test_four_panels_with_units(results):
    before = plt.get_fignums()
    fig = plot_maneuver(results[0])
    assert isinstance(fig, Figure)
    assert plt.get_fignums() == before  # not registered with pyplot: nothing to close or leak
    axes = fig.get_axes()
    assert len(axes) == 4
    for ax, unit in zip(axes, UNITS):
        assert ax.get_ylabel().endswith(unit), ax.get_ylabel()
        assert "[s]" in ax.get_xlabel()
        assert ax.get_lines(), "every panel has data"
    # The body-angle panel shows the simulated angle in degrees (10 deg at the end) and the plan.
    theta_line = axes[0].get_lines()[0]
    assert np.isclose(theta_line.get_ydata()[-1], 10.0, atol=1e-6)
    assert len(axes[0].get_lines()) == 2
    np.testing.assert_allclose(axes[3].get_lines()[0].get_ydata(), results[0].qdot)


def test_overlay_labels_and_colors(results):
    fig = plot_maneuver(list(results), labels=["tail", "wheel 20 N m"], colors=["k", "r"])
    axes = fig.get_axes()
    for ax in axes:
        main = [line for line in ax.get_lines() if line.get_label() in ("tail", "wheel 20 N m")]
        assert [line.get_label() for line in main] == ["tail", "wheel 20 N m"]
        assert [line.get_color() for line in main] == ["k", "r"]
    legend = [t.get_text() for t in axes[0].get_legend().get_texts()]
    assert "tail" in legend and "wheel 20 N m" in legend
    # The wheel's command saturated at 20 N m: the commanded torque is drawn too.
    assert results[1].summary()["saturated"]
    torque_labels = [line.get_label() for line in axes[2].get_lines()]
    assert any(text.startswith("wheel 20 N m (commanded)") for text in torque_labels)
    assert max(abs(y) for y in axes[2].get_lines()[1].get_ydata()) <= 20.0 + 1e-9


def test_mismatched_labels_or_colors(results):
    with pytest.raises(ValueError, match="labels"):
        plot_maneuver(list(results), labels=["one"])
    with pytest.raises(ValueError, match="colors"):
        plot_maneuver(results[0], colors=["k", "r"])
    with pytest.raises(ValueError, match="results"):
        plot_maneuver([])


def test_saves_png_atomically(results, tmp_path):
    before = plt.get_fignums()
    path = tmp_path / "maneuver.png"
    path.write_bytes(b"old")
    fig = plot_maneuver(results[0], path=path)
    image = matplotlib.image.imread(path)
    width, height = fig.get_size_inches() * fig.dpi
    assert image.shape[:2] == (round(height), round(width))
    assert image.std() > 0.01  # not blank
    assert sorted(os.listdir(tmp_path)) == ["maneuver.png"]  # no temporary file left
    assert plt.get_fignums() == before


def test_bad_suffix_or_folder_leaves_target_untouched(results, tmp_path):
    target = tmp_path / "figure.xyz"
    with pytest.raises(ValueError, match="format"):
        plot_maneuver(results[0], path=target)
    assert os.listdir(tmp_path) == []  # nothing half-written
    plot_maneuver(results[0], path=tmp_path / "new" / "figure.png")  # folders are created
    assert os.listdir(tmp_path / "new") == ["figure.png"]
