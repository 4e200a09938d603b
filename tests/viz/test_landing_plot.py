"""The landing figure (:func:`drake_tail.viz.landing.plot_landing`) of the planar quadruped and
of the full robot in 3D, through the figure checker (labels with units, every line in a
legend): the panels follow each robot's own feet and joints."""

import math

import matplotlib.pyplot as plt

from drake_tail.drake.legged.landing import simulate_landing
from drake_tail.drake.robot_model.full_landing import simulate_full_landing
from drake_tail.io.model_import import model_file, prepare_model
from drake_tail.io.robot_file import shipped_robot
from drake_tail.viz.landing import plot_landing
from tests.viz.figure_checks import check_figure


def _labels(ax) -> list:
    return [line.get_label() for line in ax.get_lines()]


def test_planar_and_full_landing_figures():
    planar = simulate_landing(robot=shipped_robot("paper_tail"), phase=None, body_rate=0.0,
                              time_of_flight=0.2)
    robot = shipped_robot("quadruped")
    source = prepare_model(model_file(robot.model.path),
                           package_paths=dict(robot.model.package_paths))
    full = simulate_full_landing(robot=robot, source=source, phase=None, body_rate=0.0,
                                 time_of_flight=0.15, q0=math.radians(-60)).result
    for result, feet, joints in ((planar, 2, 4), (full, 4, 12)):
        figure = plot_landing(result)
        try:
            check_figure(figure)
            axes = figure.axes
            force = [lab for lab in _labels(axes[2]) if lab.endswith("foot")]
            torque = [lab for lab in _labels(axes[3]) if lab not in ("effort limit",
                                                                     "first contact")]
            assert len(force) == feet and len(torque) == joints
            assert ("roll" in _labels(axes[0])) == (result.roll is not None)
        finally:
            plt.close(figure)
