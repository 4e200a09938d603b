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
from drake_tail.io.timeseries import write_timeseries
from drake_tail.model.robot import Robot
from drake_tail.viz.landing import plot_landing
from drake_tail.viz.replay import write_static_html

__all__ = ["DEFAULT_FLIGHT_TIME", "INPUT_UNITS", "landing_flight_fields", "input_entry",
           "inputs_block",
           "run_land"]

#: Flight time [s] of a landing from a robot file when neither --flight-time nor --vz is given
#: (a bound of 0.3 s: ~11 cm of CoM rise, the legs' flight -> landing pose in 0.1 s).
DEFAULT_FLIGHT_TIME = 0.3

#: Units of the ``inputs`` block's entries.
INPUT_UNITS = {"appendage": "-", "body_rate": "rad/s", "time_of_flight": "s", "vz": "m/s",
               "vx": "m/s", "theta0": "rad", "touchdown_pitch": "rad", "q0": "rad",
               "liftoff_rate_offset": "rad/s", "liftoff_rate_error": "1", "noise": "rad",
               "seed": "-", "control_rate": "Hz", "delay": "s", "mu": "1", "time_step": "s",
               "contact_model": "-", "settle_time": "s", "leg_policy": "-",
               "stance_policy": "-", "m0": "kg", "I0": "kg m^2", "m1": "kg",
               "leg_mass": "kg", "robot": "-", "gear_ratio": "1", "rotor_inertia": "kg m^2",
               "motor_stall_torque": "N m", "motor_free_speed": "rad/s", "samples": "1",
               "rate_errors": "rad/s", "appendages": "-", "model_error": "1",
               "rate_jitter": "rad/s"}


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


def input_entry(name: str, value, *, given, robot_source: str, from_robot: bool = False) -> dict:
    """One ``inputs`` entry ``{value, unit, source}``: ``flag`` when ``name`` is in ``given``,
    ``robot file`` for a robot entry (``from_robot``) when the robot came from a file, else
    ``default``."""
    source = ("flag" if name in given else
              "robot file" if from_robot and robot_source == "robot file" else "default")
    return {"value": value, "unit": INPUT_UNITS.get(name, "-"), "source": source}


def inputs_block(*, robot: Robot, robot_source: str, appendage: str, flight: FlightScenario,
                 scenario: LandingScenario, given: set) -> dict:
    """Every resolved input ``{name: {value, unit, source}}``; ``source`` is ``flag`` for the
    names in ``given``, ``robot file`` for the robot's own entries when a file was given, else
    ``default``."""
    def entry(name, value, from_robot=False):
        return input_entry(name, value, given=given, robot_source=robot_source,
                           from_robot=from_robot)

    params, legs = robot.params(), robot.legs_model()
    block = {"appendage": entry("appendage", appendage, from_robot=True),
             "m0": entry("m0", params.m0, True), "I0": entry("I0", params.I0, True),
             "m1": entry("m1", params.m1, True),
             "leg_mass": entry("leg_mass", legs.mass, robot.legs is not None)}
    if robot.motor is not None:
        for name, key in (("gear_ratio", "gear_ratio"), ("rotor_inertia", "rotor_inertia"),
                          ("motor_stall_torque", "stall_torque"),
                          ("motor_free_speed", "free_speed")):
            block[name] = entry(name, getattr(robot.motor, key), True)
    for name in ("body_rate", "vz", "vx", "theta0", "touchdown_pitch", "q0",
                 "liftoff_rate_offset", "liftoff_rate_error", "noise", "seed", "control_rate",
                 "delay"):
        block[name] = entry(name, getattr(flight, name))
    block["time_of_flight"] = entry("time_of_flight", flight.flight_time)
    block["mu"] = entry("mu", scenario.contact.mu)
    block["time_step"] = entry("time_step", scenario.plant.time_step)
    block["contact_model"] = entry("contact_model", scenario.plant.contact_model)
    block["settle_time"] = entry("settle_time", scenario.settle_time)
    block["leg_policy"] = entry("leg_policy", scenario.leg_policy)
    block["stance_policy"] = entry("stance_policy", scenario.stance_policy)
    return block


def run_land(*, robot: Robot, appendage: "str | None" = None,
             scenario: "LandingScenario | None" = None, robot_source: str = "default",
             given=(), plot=None, html=None, csv=None, **fields) -> dict:
    """Land ``robot`` once and write the requested files.

    Args:
        robot: the robot (its legs: :meth:`~drake_tail.model.robot.Robot.legs_model`).
        appendage: ``tail``/``wheel`` (the robot's) or ``none`` (its mass kept as a lump).
        scenario: the landing settings (contact, time step, policies, tolerances).
        robot_source: ``"robot file"`` when the robot came from a file, else ``"default"``.
        given: the input names set by flags (for the ``inputs`` block's sources).
        plot, html, csv: paths of the figure, the Meshcat replay and the time history, or None.
        **fields: :class:`~drake_tail.drake.flight_scenario.FlightScenario` fields.

    Returns:
        :meth:`~drake_tail.drake.legged.result.LandingResult.summary` with ``inputs``,
        ``warnings`` and ``outputs``.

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
    warnings = []
    if summary["clipped_joints"]:
        warnings.append("leg torque clipped at the effort limit: "
                        + ", ".join(summary["clipped_joints"]))
    if summary["motor_envelope_exceeded"]:
        warnings.append("the hinge motor's envelope clipped the torque asked for")
    if not summary["hinge_in_range"]:
        warnings.append("the hinge left its range")
    if robot.legs is None:
        warnings.append(f"no legs in the robot file: the default light legs "
                        f"({robot.legs_model().mass:g} kg) were added")
    if summary["momentum_drift_flight"] > MOMENTUM_DRIFT_WARNING * summary["momentum_scale"]:
        warnings.append(
            f"angular momentum drifted {summary['momentum_drift_flight']:.3g} kg m^2/s in flight "
            f"({100 * summary['momentum_drift_flight'] / summary['momentum_scale']:.1f} % of "
            f"{summary['momentum_scale']:.3g}): Drake's discrete step with a fast-spinning "
            "tail (its inertia changes with the hinge angle); a smaller --time-step reduces it in "
            "proportion")
    if summary["first_contact_time"] is None:
        warnings.append("nothing touched the ground")
    outputs = {"plot": None, "html": None, "csv": None}
    if plot is not None:
        write_output(outputs, "plot", plot, lambda: plot_landing(result, Path(plot)),
                     errors=(OSError, ValueError))
    if html is not None:
        write_output(outputs, "html", html, lambda: write_static_html(meshcat, html))
    if csv is not None:
        write_output(outputs, "csv", csv, lambda: write_timeseries(result.timeseries(), csv))
    summary["inputs"] = inputs_block(robot=robot, robot_source=robot_source, appendage=mode,
                                     flight=flight, scenario=scenario, given=set(given))
    summary["warnings"] = warnings
    summary["outputs"] = outputs
    summary["units"]["touchdown"] = {"pitch": "rad", "pitch_rate": "rad/s", "hinge": "rad",
                                     "hinge_rate": "rad/s", "com_height": "m"}
    summary["pitch_error_deg"] = math.degrees(flight.theta0)
    return summary
