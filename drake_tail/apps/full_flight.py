"""``drake-tail flight --plant full``: the full multibody robot of a robot file's ``model:``
section beside the template
(:func:`drake_tail.drake.robot_model.full_flight.simulate_full_flight`), with the Meshcat replay
of the full robot when asked."""

from pathlib import Path

from drake_tail.analysis.monte_carlo import perturbed_params
from drake_tail.apps.outputs import start_replay, write_output
from drake_tail.drake.flight_scenario import DEFAULT_RATE_TOLERANCE
from drake_tail.drake.robot_model.full_flight import simulate_full_flight
from drake_tail.drake.robot_model.full_plant import LEG_KD, LEG_KP
from drake_tail.drake.robot_model.parse import RobotModelError, robot_file_error
from drake_tail.io.model_import import prepare_robot_model
from drake_tail.io.timeseries import write_timeseries
from drake_tail.model.flight_phase import DEFAULT_TOLERANCE
from drake_tail.model.robot import Robot
from drake_tail.viz.flight import plot_flight
from drake_tail.viz.replay import write_static_html

__all__ = ["run_full_flight", "full_plant_inputs"]


def run_full_flight(*, robot: Robot, legs: str = "pd", kp: float = LEG_KP, kd: float = LEG_KD,
                    model_error: float = 0.0, plot=None, html=None, csv=None, csv_dt=None,
                    tolerance: float = DEFAULT_TOLERANCE,
                    rate_tolerance: float = DEFAULT_RATE_TOLERANCE, **fields) -> dict:
    """Fly the full robot and the template; the full robot's summary decides ``success``.

    Args:
        robot: a robot with a ``model:`` section (its path absolute or a ``package://`` URL, as
            :func:`~drake_tail.io.robot_file.load_robot` leaves it).
        legs: ``"pd"``, ``"weld"`` or ``"free"``; kp, kd: leg PD gains [N m/rad], [N m s/rad].
        model_error: the controller's model off by this relative error (as ``flight``).
        plot: a figure of the full robot's flight (PNG), or None.
        html: a Meshcat replay of the full robot (``.html``), or None; csv: the full robot's
            time history, or None; csv_dt: its uniform time step [s] (as ``flight``'s).
        tolerance, rate_tolerance: the success tolerances [rad], [rad/s].
        **fields: :class:`~drake_tail.drake.flight_scenario.FlightScenario` fields.

    Returns:
        :meth:`~drake_tail.drake.robot_model.full_flight.FullFlight.summary` with ``outputs``.

    Raises:
        DrakeTailError: a bad input (named), the model file named when it cannot be read.
    """
    if robot.model is None:
        raise RobotModelError("plant: --plant full needs a robot file with a model: section "
                              "(drake-tail import-robot MODEL ... --out robot.yaml)",
                              field="plant")
    source = prepare_robot_model(robot.model)
    if model_error:
        e = model_error
        fields["controller_params"] = perturbed_params(robot.params(), e_m1=e, e_size=e, e_I0=e,
                                                       e_r=e)
    meshcat = start_replay(html)
    try:
        flight = simulate_full_flight(robot, source, legs=legs, kp=kp, kd=kd, meshcat=meshcat,
                                      **fields)
    except RobotModelError as err:
        raise robot_file_error(err) from None
    summary = flight.summary(tolerance, rate_tolerance)
    summary["warnings"] = list(source.warnings) + summary["warnings"]
    outputs = {"plot": None, "html": None, "csv": None}
    if plot is not None:
        write_output(outputs, "plot", plot, lambda: plot_flight(flight.full, Path(plot)),
                     errors=(OSError, ValueError))
    if html is not None:
        write_output(outputs, "html", html, lambda: write_static_html(meshcat, html))
    if csv is not None:
        write_output(outputs, "csv", csv,
                     lambda: write_timeseries(flight.full.timeseries(), csv, dt=csv_dt))
    summary["outputs"] = outputs
    summary.setdefault("inputs", {}).update(
        full_plant_inputs(robot.model, flight.robot, source, legs=legs, kp=kp, kd=kd))
    return summary


def full_plant_inputs(spec, full, source, *, legs: str, kp: float, kd: float) -> dict:
    """The ``inputs`` entries of a ``--plant full`` run: the plant, the legs' treatment and PD
    gains (None when welded), and the robot file's ``model:`` section as resolved (``spec``
    the :class:`~drake_tail.model.robot_3d.ModelSpec`, ``full`` the built
    :class:`~drake_tail.drake.robot_model.full_plant.FullRobot`, ``source`` the model read)."""
    given = {"legs": legs != "pd", "kp": kp != LEG_KP, "kd": kd != LEG_KD}
    return {
        "plant": {"value": "full", "unit": "", "source": "flag"},
        "legs": {"value": legs, "unit": "", "source": "flag" if given["legs"] else "default"},
        "leg_kp": {"value": kp if legs == "pd" else None, "unit": "N m/rad",
                   "source": "flag" if given["kp"] else "default"},
        "leg_kd": {"value": kd if legs == "pd" else None, "unit": "N m s/rad",
                   "source": "flag" if given["kd"] else "default"},
        "model": {"value": source.filename, "unit": "", "source": "robot file"},
        "base": {"value": full.base.name(), "unit": "",
                 "source": "robot file" if spec.base else "default"},
        "mount": {"value": [float(v) for v in spec.mount], "unit": "m", "source": "robot file"},
        "forward": {"value": spec.forward, "unit": "", "source": "robot file"},
        "flight_pose": {"value": dict(full.pose), "unit": "rad",
                        "source": "robot file" if spec.flight_pose else "default"},
    }
