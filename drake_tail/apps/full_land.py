"""``drake-tail land --plant full``: one landing of the full robot of a robot file's ``model:``
section in 3D (:func:`~drake_tail.drake.robot_model.full_landing.simulate_full_landing`), its
verdict (the planar landing's) and its files: the figure, the time history and the Meshcat
replay with the ground and Drake's contact forces, each written atomically."""

import math
from pathlib import Path

from drake_tail.apps.land import limit_warnings
from drake_tail.apps.outputs import start_replay, write_output
from drake_tail.drake.legged.scenario import LandingScenario
from drake_tail.drake.robot_model.full_landing import simulate_full_landing
from drake_tail.drake.robot_model.full_plant import LEG_KD, LEG_KP
from drake_tail.drake.robot_model.parse import RobotModelError, robot_file_error
from drake_tail.io.model_import import prepare_robot_model
from drake_tail.io.timeseries import uniform_grid, write_timeseries
from drake_tail.model.robot import Robot
from drake_tail.viz.landing import plot_landing
from drake_tail.viz.replay import write_static_html

__all__ = ["run_full_land"]


def run_full_land(*, robot: Robot, appendage: "str | None" = None,
                  scenario: "LandingScenario | None" = None, kp: float = LEG_KP,
                  kd: float = LEG_KD, plot=None, html=None, csv=None, csv_dt: float = 0.0,
                  **fields) -> dict:
    """Land the full robot once and write the requested files.

    Args:
        robot: a robot with a ``model:`` section (its flight and landing poses).
        appendage: ``tail``/``wheel`` (the robot's) or ``none`` (its mass a lump, hinge
            locked).
        scenario: the landing settings (time step, contact material, settle time, tolerances).
        kp, kd: the leg PD gains [N m/rad], [N m s/rad].
        plot, html, csv: paths of the figure, the Meshcat replay and the time history, or None.
        csv_dt: the time history's uniform step [s] (0: the logged samples, None: their median
            spacing).
        **fields: :class:`~drake_tail.drake.flight_scenario.FlightScenario` fields (pitch the
            trunk's).

    Returns:
        :meth:`~drake_tail.drake.legged.result.LandingResult.summary` with ``plant``,
        ``full_robot`` (mount angle, final yaw and lateral drift, feet, joints), ``warnings``
        and ``outputs`` (the command adds the ``inputs`` block).

    Raises:
        DrakeTailError: a bad input (named) or a file that cannot be written.
    """
    if robot.model is None:
        raise RobotModelError("plant: --plant full needs a robot file with a model: section "
                              "(drake-tail import-robot MODEL ... --out robot.yaml)",
                              field="plant")
    scenario = (scenario or LandingScenario()).validate()
    source = prepare_robot_model(robot.model)
    meshcat = start_replay(html)
    try:
        landing = simulate_full_landing(robot=robot, source=source, appendage=appendage,
                                        scenario=scenario, kp=kp, kd=kd, meshcat=meshcat,
                                        **fields)
    except RobotModelError as err:
        raise robot_file_error(err) from None
    result = landing.result
    summary = result.summary()
    warnings = list(source.warnings) + list(landing.warnings) + limit_warnings(summary)
    if summary["first_contact_time"] is None:
        warnings.append("nothing touched the ground")
    if robot.legs is not None:
        warnings.append("legs: the robot file's legs section describes the planar template's "
                        "legs; the full robot lands on its model's own legs")
    outputs = {"plot": None, "html": None, "csv": None}
    columns = None  # the CSV's grid first: a bad csv_dt is refused before any file is written
    if csv is not None:
        columns = uniform_grid({**result.timeseries(), "yaw": landing.yaw, "y": landing.y,
                                "template_pitch": landing.template_pitch}, csv_dt)
    if plot is not None:
        write_output(outputs, "plot", plot, lambda: plot_landing(result, Path(plot)),
                     errors=(OSError, ValueError))
    if html is not None:
        write_output(outputs, "html", html, lambda: write_static_html(meshcat, html))
    if csv is not None:
        write_output(outputs, "csv", csv, lambda: write_timeseries(columns, csv))
    summary["plant"] = "full"
    summary["full_robot"] = {
        "mount_angle": landing.mount_angle, "final_yaw": float(landing.yaw[-1]),
        "final_lateral_drift": float(landing.y[-1] - landing.y[0]),
        "feet": list(result.feet), "joints": list(result.joint_names),
        "leg_kp": kp, "leg_kd": kd, "q0": landing.q0,
        "pitch": "the trunk's (the model's forward axis; the template's pitch = trunk pitch + "
                 "mount_angle)"}
    summary["warnings"] = warnings
    summary["outputs"] = outputs
    summary["units"].update({
        "touchdown": {"pitch": "rad", "pitch_rate": "rad/s", "hinge": "rad",
                      "hinge_rate": "rad/s", "com_height": "m"},
        "full_robot.mount_angle": "rad", "full_robot.q0": "rad", "full_robot.final_yaw": "rad",
        "full_robot.final_lateral_drift": "m", "full_robot.leg_kp": "N m/rad",
        "full_robot.leg_kd": "N m s/rad"})
    summary["pitch_error_deg"] = math.degrees(fields.get("theta0", 0.0))
    return summary
