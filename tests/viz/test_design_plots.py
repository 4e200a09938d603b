"""Tests of drake_tail.viz.design: the formula-vs-simulation figure (the sweep plots are checked
by tests/apps/test_sweep.py, which writes them)."""

import matplotlib.image
import pytest
from pydrake.systems.analysis import SimulatorConfig

from drake_tail.analysis.comparison import formula_vs_simulation
from drake_tail.viz.design import plot_formula_vs_simulation
from tests.viz.figure_checks import check_figure

R_VALUES = (0.0, 0.2, 0.4)


@pytest.fixture(scope="module")
def deviations():
    """formula_vs_simulation for the paper's tail (eq. 14 mass, 0.476 kg) and wheel, r = 0, 0.2,
    0.4 m, with the calibrated bang-bang. Sized for the figure (tests/analysis/test_comparison.py
    checks the numbers): RK3 at 1e-6, 1 ms logs, the calibration to 1e-4 in at most 5 steps."""
    config = SimulatorConfig(integration_scheme="runge_kutta3", accuracy=1e-6,
                             max_step_size=1e-3, use_error_control=True)
    return {appendage: formula_vs_simulation(appendage, R_VALUES, calibrate_tol=1e-4,
                                             max_iter=5, log_period=1e-3,
                                             simulator_config=config)
            for appendage in ("tail", "wheel")}


def test_plot_formula_vs_simulation(deviations, tmp_path):
    path = tmp_path / "deviation.png"
    figure = plot_formula_vs_simulation(deviations, path)
    assert len(figure.axes) == 3
    check_figure(figure)
    image = matplotlib.image.imread(path)
    assert image.ndim == 3 and image.shape[0] > 200
    check_figure(plot_formula_vs_simulation(deviations["tail"]))   # a plain list works too
