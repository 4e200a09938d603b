"""``drake-tail land``: one landing of the planar quadruped, its verdict and its files.

:func:`run_land` resolves the lift-off inputs (a robot file's robot starts from rest: lift-off
body rate 0 unless given; without one the paper's cheetah: the extended phase's -3.05 rad/s),
lands the robot (:func:`~drake_tail.drake.legged.landing.simulate_landing`) and writes the
figure (:func:`~drake_tail.viz.landing.plot_landing`), the time-history CSV and the Meshcat
replay with the ground (and Drake's contact forces) when asked, each atomically.
"""

import math
from pathlib import Path

from drake_tail.apps.outputs import start_replay, write_output
from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.drake.legged.landing import MOMENTUM_DRIFT_WARNING, simulate_landing
from drake_tail.drake.legged.scenario import LandingScenario
from drake_tail.io.timeseries import uniform_grid, write_timeseries
from drake_tail.model.robot import Robot
from drake_tail.viz.landing import plot_landing
from drake_tail.viz.replay import write_static_html

__all__ = ["DEFAULT_FLIGHT_TIME", "landing_flight_fields", "limit_warnings",
           "run_land"]

#: Flight time [s] of a landing from a robot file when neither --flight-time nor --vz is given
#: (a bound of 0.3 s: ~11 cm of CoM rise, the legs' flight -> landing pose in 0.1 s).
DEFAULT_FLIGHT_TIME = 0.3

def landing_flight_fields(robot_given: bool, fields: dict) -> dict:
    """The flight fields of a landing: with a robot file no phase (lift-off body rate 0 and
    :data:`DEFAULT_FLIGHT_TIME` unless given); without, the paper's extended phase."""
    fields = dict(fields)
    if robot_given:
        fields.setdefault("phase", None)
        fields.setdefault("body_rate", 0.0)
        if "vz" not in fields and "time_of_flight" not in fields:
            fields["time_of_flight"] = DEFAULT_FLIGHT_TIME
    return fields


def limit_warnings(summary: dict) -> list:
    """The warnings of every limit a landing's ``summary`` hit: leg joints clipped at their
    effort limit, the hinge motor's envelope, the hinge range."""
    warnings = []
    if summary["clipped_joints"]:
        warnings.append("leg torque clipped at the effort limit: "
                        + ", ".join(summary["clipped_joints"]))
    if summary["motor_envelope_exceeded"]:
        warnings.append("the hinge motor's envelope clipped the torque asked for")
    if not summary["hinge_in_range"]:
        warnings.append("the hinge left its range")
    return warnings


def run_land(*, robot: Robot, appendage: "str | None" = None,
             scenario: "LandingScenario | None" = None, plot=None, html=None, csv=None,
             csv_dt: float = 0.0, **fields) -> dict:
    """Land ``robot`` once and write the requested files.

    Args:
        robot: the robot (its legs: :meth:`~drake_tail.model.robot.Robot.legs_model`).
        appendage: ``tail``/``wheel`` (the robot's) or ``none`` (its mass kept as a lump).
        scenario: the landing settings (contact, time step, policies, tolerances).
        plot, html, csv: paths of the figure, the Meshcat replay and the time history, or None.
        csv_dt: the time history's uniform step [s] (0: the logged samples, None: their median
            spacing).
        **fields: :class:`~drake_tail.drake.flight_scenario.FlightScenario` fields.

    Returns:
        :meth:`~drake_tail.drake.legged.result.LandingResult.summary` with ``warnings`` and
        ``outputs`` (the command adds the ``inputs`` block).

    Raises:
        DrakeTailError: a bad input (``field`` names it) or a file that cannot be written.
    """
    scenario = (scenario or LandingScenario()).validate()
    mode = appendage or robot.params().appendage
    meshcat = start_replay(html)
    result = simulate_landing(robot=robot, appendage=mode, scenario=scenario, meshcat=meshcat,
                              **fields)
    flight = FlightScenario.from_robot(robot, **{"q0": 0.0, "vx": 0.0, **fields}).resolved()
    summary = result.summary()
    warnings = limit_warnings(summary)
    if robot.legs is None:
        warnings.append(f"no legs in the robot file: the default light legs "
                        f"({robot.legs_model().mass:g} kg) were added")
        if robot.model is not None:
            warnings.append(
                f"the robot file's body (m0 = {robot.body.m0:g} kg, derived from its model "
                "at the flight pose) already holds the model's legs, and the planar landing "
                f"adds the default legs' {robot.legs_model().mass:g} kg to it: give the planar "
                "legs in a legs: section (with the body's own mass and inertia), or land the "
                "model itself with --plant full")
    if summary["momentum_drift_flight"] > MOMENTUM_DRIFT_WARNING * summary["momentum_scale"]:
        warnings.append(
            f"angular momentum drifted {summary['momentum_drift_flight']:.3g} kg m^2/s in flight "
            f"({summary['momentum_drift_flight'] / summary['momentum_scale']:.2g} of "
            f"{summary['momentum_scale']:.3g}): the flight integrator's error; a smaller "
            "simulator accuracy in the scenario reduces it")
    if summary["first_contact_time"] is None:
        warnings.append("nothing touched the ground")
    outputs = {"plot": None, "html": None, "csv": None}
    # the CSV's grid first: a bad csv_dt is refused before any file is written
    columns = None if csv is None else uniform_grid(result.timeseries(), csv_dt)
    if plot is not None:
        write_output(outputs, "plot", plot, lambda: plot_landing(result, Path(plot)),
                     errors=(OSError, ValueError))
    if html is not None:
        write_output(outputs, "html", html, lambda: write_static_html(meshcat, html))
    if csv is not None:
        write_output(outputs, "csv", csv, lambda: write_timeseries(columns, csv))
    summary["warnings"] = warnings
    summary["outputs"] = outputs
    summary["units"]["touchdown"] = {"pitch": "rad", "pitch_rate": "rad/s", "hinge": "rad",
                                     "hinge_rate": "rad/s", "com_height": "m"}
    summary["pitch_error_deg"] = math.degrees(flight.theta0)
    return summary
