"""``drake-tail flight``: one flight phase with gravity and touchdown, its summary and its files.

:func:`run_flight` builds the :class:`~drake_tail.drake.flight_scenario.FlightScenario` (the
controller's model of the design off by a relative ``model_error``,
:func:`~drake_tail.analysis.monte_carlo.perturbed_params`), with the user's robot (design, motor,
hinge range) when given, flies it on the URDF plant
(:func:`~drake_tail.drake.flight.simulate_flight`) and writes the figure, the Meshcat replay and
the time-history CSV when asked, each atomically.
"""

from pathlib import Path

from drake_tail.analysis.monte_carlo import perturbed_params
from drake_tail.apps.outputs import start_replay, write_output
from drake_tail.drake.flight import simulate_flight
from drake_tail.drake.flight_scenario import DEFAULT_RATE_TOLERANCE, FlightScenario
from drake_tail.io.timeseries import write_timeseries
from drake_tail.model import bounds
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.flight_phase import DEFAULT_TOLERANCE
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot import Robot
from drake_tail.viz.flight import plot_flight
from drake_tail.viz.replay import write_static_html

__all__ = ["run_flight"]


def run_flight(*, params: "TemplateParams | None" = None, robot: "Robot | None" = None,
               model_error: float = 0.0, plot=None, html=None, csv=None, csv_dt=None,
               tolerance: float = DEFAULT_TOLERANCE,
               rate_tolerance: float = DEFAULT_RATE_TOLERANCE, **fields) -> dict:
    """Fly one flight phase and write the requested files.

    Args:
        params: the plant's design (default the robot's).
        robot: the user's robot: its design, motor and hinge range
            (:meth:`~drake_tail.drake.flight_scenario.FlightScenario.from_robot`; ``fields``
            override).
        model_error: the controller's model has m1, the size (l or rho), I0 and r each
            ``(1 + model_error)`` times the plant's (> -1).
        plot: figure path (PNG) of pitch, hinge angle, torque and CoM height, or None.
        html: Meshcat replay path (``.html``), or None.
        csv: time-history CSV path, or None.
        csv_dt: its uniform time step [s] (None: the logs' median spacing; 0: the logged
            samples; :func:`drake_tail.io.timeseries.uniform_grid`).
        tolerance, rate_tolerance: success tolerances on |touchdown pitch error| [rad] and
            |touchdown body rate| [rad/s] (:meth:`~drake_tail.drake.flight.FlightResult.success`).
        **fields: any other :class:`~drake_tail.drake.flight_scenario.FlightScenario` field (phase,
            control_rate, delay, noise, seed, q0, ...).

    Returns:
        :meth:`~drake_tail.drake.flight.FlightResult.summary` with ``outputs`` (the written
        files, or None).

    Raises:
        DrakeTailError: a bad input (``field`` names it), Meshcat unable to start
            (``field="html"``) or a file that cannot be written (``field="plot"`` / ``"html"`` /
            ``"csv"``).
    """
    if robot is not None:
        base = FlightScenario.from_robot(robot)
        params = params if params is not None else base.params
        for key in ("motor", "q_min", "q_max", "hinge_enforce"):
            if fields.get(key) is None:
                fields[key] = getattr(base, key)
    if params is None:
        raise DrakeTailError("params: give a design or a robot", field="params")
    e = bounds.check("relative_error", model_error, name="model_error")
    if fields.get("liftoff_rate_error") is not None:
        bounds.check("relative_error", fields["liftoff_rate_error"], name="liftoff_rate_error")
    controller = perturbed_params(params, e_m1=e, e_size=e, e_I0=e, e_r=e)
    scenario = FlightScenario(params=params, controller_params=controller, **fields).resolved()
    meshcat = start_replay(html)
    result = simulate_flight(scenario, meshcat=meshcat)
    outputs = {"plot": None, "html": None, "csv": None}
    if plot is not None:
        write_output(outputs, "plot", plot, lambda: plot_flight(result, Path(plot)),
                     errors=(OSError, ValueError))
    if html is not None:
        write_output(outputs, "html", html, lambda: write_static_html(meshcat, html))
    if csv is not None:
        write_output(outputs, "csv", csv, lambda: write_timeseries(result.timeseries(), csv,
                                                                   dt=csv_dt))
    return {**result.summary(tolerance, rate_tolerance), "outputs": outputs}
