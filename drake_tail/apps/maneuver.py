"""``drake-tail maneuver``: one closed-loop maneuver of a scenario, its summary and its files.

:func:`run_maneuver` simulates a :class:`~drake_tail.io.scenarios.ManeuverScenario` on the URDF
MultibodyPlant (:func:`drake_tail.drake.maneuver.simulate`), with the user's motor and hinge range
when given, and, only once the simulation has succeeded, writes the time-history figure
(``plot``), the self-contained Meshcat replay (``html``) and the time-history CSV (``csv``), each
atomically.
"""

import math

from drake_tail.apps.outputs import start_replay, write_output
from drake_tail.drake.maneuver import simulate
from drake_tail.io.scenarios import ManeuverScenario
from drake_tail.io.timeseries import write_timeseries
from drake_tail.model.actuator import Motor
from drake_tail.model.robot_hardware import HingeRange
from drake_tail.viz.maneuver import plot_maneuver
from drake_tail.viz.replay import write_static_html

__all__ = ["run_maneuver"]


def run_maneuver(*, scenario: ManeuverScenario, plot=None, html=None, csv=None, csv_dt=None,
                 motor: "Motor | None" = None, hinge: "HingeRange | None" = None,
                 scenario_file: "str | None" = None, robot_file: "str | None" = None,
                 gains=None) -> dict:
    """Simulate ``scenario`` and write the requested files.

    Args:
        scenario: the maneuver (design, controller, angles in degrees, torque limit, ...);
            a ``torque_limit`` of None or inf means unlimited.
        plot: figure path (format from the suffix), or None.
        html: Meshcat replay path (``.html``), or None.
        csv: time-history CSV path (:func:`drake_tail.io.timeseries.write_timeseries`), or None.
        csv_dt: its uniform time step [s] (None: the logs' median spacing; 0: the logged
            samples; :func:`drake_tail.io.timeseries.uniform_grid`).
        motor: the hinge motor and gearbox (``None``: an ideal actuator).
        hinge: the hinge range, checked and reported (enforced with ``hinge.enforce``).
        scenario_file, robot_file: where the scenario and the robot came from, echoed in
            ``inputs``.
        gains: the controller's :class:`~drake_tail.drake.controllers.Gains` (default
            :func:`~drake_tail.drake.controllers.gains_for_duration` of the duration).

    Returns:
        The maneuver's :meth:`~drake_tail.drake.maneuver_result.ManeuverResult.summary` plus
        ``parameters`` (the design), ``inputs`` (the scenario's values in its units),
        ``outputs`` (the written files, or None) and ``wall_time`` [s].

    Raises:
        DrakeTailError: a bad scenario value, Meshcat unable to start (``field="html"``) or a
            file that cannot be written (``field="plot"`` / ``"html"`` / ``"csv"``).
    """
    torque_limit = scenario.torque_limit
    if torque_limit is not None and math.isinf(torque_limit):
        torque_limit = None
    meshcat = start_replay(html)
    result = simulate(params=scenario.design, controller=scenario.controller,
                      dtheta=math.radians(scenario.dtheta_deg), duration=scenario.duration,
                      q0=math.radians(scenario.q0_deg), body_rate=scenario.body_rate,
                      hinge_sweep=math.radians(scenario.hinge_sweep_deg),
                      torque_limit=torque_limit, settle_time=scenario.settle_time,
                      simulator_config=scenario.simulator_config, meshcat=meshcat, motor=motor,
                      hinge=hinge, gains=gains)
    outputs = {"plot": None, "html": None, "csv": None}
    if csv is not None:
        write_output(outputs, "csv", csv, lambda: write_timeseries(result.timeseries(), csv,
                                                                   dt=csv_dt))
    if plot is not None:
        write_output(outputs, "plot", plot, lambda: plot_maneuver(result, path=plot),
                     errors=(OSError, ValueError))
    if html is not None:
        write_output(outputs, "html", html, lambda: write_static_html(meshcat, html))
    inputs = {
        "controller": scenario.controller,
        "dtheta_deg": scenario.dtheta_deg,
        "duration": scenario.duration,
        "q0_deg": scenario.q0_deg,
        "body_rate": scenario.body_rate,
        "hinge_sweep_deg": scenario.hinge_sweep_deg,
        "torque_limit": torque_limit,
        "settle_time": scenario.settle_time,
        "scenario": scenario_file,
        "robot": robot_file,
    }
    return {**result.summary(), "parameters": result.params.as_dict(), "inputs": inputs,
            "outputs": outputs, "wall_time": result.wall_time}
