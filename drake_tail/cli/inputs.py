"""Every command's ``inputs``, ``units`` and ``warnings`` blocks, written once.

Each command collects every input it resolved in an :class:`Inputs`: the value, its unit and its
source, ``"flag"`` (given on the command line), ``"robot file"`` (``--robot``), ``"scenario"``
(``--scenario``) or ``"default"``. :func:`finish` adds the blocks to the command's JSON document
(``inputs``: ``{name: {"value", "unit", "source"}}``; ``units``; ``warnings``: a list of
sentences) and prints the warnings on stderr. With ``--robot`` nothing defaults to the paper's
cheetah: the lift-off body rate is the file's ``flight.body_rate`` or 0, and q0 the file's
``flight.q0_deg`` or :func:`~drake_tail.model.hinge_start.default_q0`.

The controller's gains (:func:`add_gain_flags`, :func:`gains_from_args`): ``--kp --kv`` or
``--bandwidth``, else the robot file's ``controller:`` section, else the default bandwidth 10
(:func:`~drake_tail.drake.controllers.gains_for_duration`).

The measured rates' noise scale (:func:`rate_noise_scale_from_args`,
:func:`record_rate_noise_scale`): ``--rate-noise-scale``, else the robot file's
``sensor.rate_noise_scale``, else the flown loop's sqrt(kp) [1/s].
"""

import math
import sys
from pathlib import Path

from drake_tail.cli.common import CliError
from drake_tail.cli.lazy import lazy
from drake_tail.model import bounds
from drake_tail.model.errors import DrakeTailError

plausibility_warnings = lazy("drake_tail.model.plausibility", "plausibility_warnings")
Gains = lazy("drake_tail.drake.controllers", "Gains")
gains_for_duration = lazy("drake_tail.drake.controllers", "gains_for_duration")

__all__ = ["DESIGN_UNITS", "SOURCES", "Inputs", "add_gain_flags", "degrees", "finish",
           "gains_from_args", "liftoff_from_robot", "print_robot", "print_warnings",
           "rate_noise_scale_from_args", "record_liftoff", "record_rate_noise_scale",
           "require_flight_time"]

SOURCES = ("flag", "robot file", "scenario", "default")

DESIGN_UNITS = {"appendage": "", "m0": "kg", "I0": "kg m^2", "m1": "kg", "I1": "kg m^2",
                "r": "m", "l": "m", "rho": "m"}
_MOTOR_UNITS = {"stall_torque": "N m", "free_speed": "rad/s", "rotor_inertia": "kg m^2",
                "gear_ratio": "1"}
_MOTOR_FLAGS = {"stall_torque": "motor_stall_torque", "free_speed": "motor_free_speed",
                "rotor_inertia": "rotor_inertia", "gear_ratio": "gear_ratio"}

#: The default bandwidth wn T of the gains (:func:`gains_for_duration`).
DEFAULT_BANDWIDTH = 10.0


def degrees(angle: float) -> float:
    """``angle`` [rad] in degrees to 12 significant digits (60, not 59.99999999999999)."""
    return float(f"{math.degrees(angle):.12g}")


class Inputs:
    """The resolved inputs of one run, in the order they were added."""

    def __init__(self, args=None):
        self._entries = {}
        self.robot = getattr(args, "robot", None)

    def add(self, name: str, value, unit: str, source: str):
        """Record ``name`` (``source`` one of :data:`SOURCES`); returns ``value``."""
        if source not in SOURCES:
            raise ValueError(f"source {source!r}: accepted {SOURCES}")
        if isinstance(value, Path):
            value = str(value)
        self._entries[name] = {"value": value, "unit": unit, "source": source}
        return value

    def pick(self, name: str, unit: str, *, flag=None, robot=None, scenario=None,
             default=None):
        """The first given of ``flag``, ``robot`` (the robot file's), ``scenario``,
        ``default``, recorded with its source; returns the value."""
        for source, value in (("flag", flag), ("robot file", robot), ("scenario", scenario)):
            if value is not None:
                return self.add(name, value, unit, source)
        return self.add(name, default, unit, "default")

    def source(self, name: str) -> "str | None":
        entry = self._entries.get(name)
        return None if entry is None else entry["source"]

    def value(self, name: str):
        return self._entries[name]["value"]

    def design(self, params, args=None, *, robot=None, scenario: bool = False,
               names=("m0", "I0", "m1", "I1", "r", "l", "rho")) -> None:
        """Record the planar design ``params``: a field is ``"flag"`` when its flag was given,
        else ``"robot file"`` with a ``robot``, ``"scenario"`` with a scenario, else
        ``"default"``."""
        fallback = "robot file" if robot is not None else ("scenario" if scenario else "default")
        self.add("appendage", params.appendage, "",
                 "flag" if getattr(args, "appendage", None) not in (None, "both") else fallback)
        for name in names:
            if name == "l" and params.appendage == "wheel":
                continue
            if name == "rho" and params.appendage == "tail":
                continue
            given = getattr(args, name, None) is not None
            self.add(name, float(getattr(params, name)), DESIGN_UNITS[name],
                     "flag" if given else fallback)

    def motor(self, motor, args=None, *, robot=None) -> None:
        """Record the motor (nothing for an ideal actuator)."""
        if motor is None:
            return
        for name, unit in _MOTOR_UNITS.items():
            given = getattr(args, _MOTOR_FLAGS[name], None) is not None
            self.add(f"motor.{name}", float(getattr(motor, name)), unit,
                     "flag" if given or robot is None else "robot file")

    def hinge(self, hinge, args=None, *, robot=None, default: bool = False) -> None:
        """Record the hinge range [deg] (nothing when unlimited)."""
        if hinge is None or not hinge.limited:
            return
        for name, value in (("q_min_deg", hinge.q_min), ("q_max_deg", hinge.q_max)):
            given = getattr(args, name, None) is not None
            source = "flag" if given else ("robot file" if robot is not None else
                                           ("default" if default else "flag"))
            self.add(name, degrees(value), "deg", source)

    def as_dict(self) -> dict:
        return {name: dict(entry) for name, entry in self._entries.items()}


def add_gain_flags(group) -> None:
    """``--kp --kv`` (both) or ``--bandwidth`` of the body-angle controller."""
    group.add_argument("--kp", type=float, default=None, metavar="1/S2",
                       help="controller gain kp [1/s^2], with --kv (default: the robot file's "
                            "controller, else bandwidth 10)")
    group.add_argument("--kv", type=float, default=None, metavar="1/S",
                       help="controller gain kv [1/s], with --kp")
    group.add_argument("--bandwidth", type=float, default=None, metavar="WN_T",
                       help="controller bandwidth wn T (> 0): kp = (wn)^2, kv = 2 wn with "
                            "wn = bandwidth / maneuver time (default 10)")


def _bounded(field: str, value):
    """A gain flag's value (``None`` passes) within :data:`~drake_tail.model.bounds.BOUNDS`,
    else a CliError naming the flag and the accepted range."""
    if value is None:
        return None
    try:
        return bounds.check(field, value, name=f"--{field}")
    except DrakeTailError as err:
        raise CliError(str(err)) from None


def gains_from_args(args, robot, duration: float, inputs: Inputs):
    """The gains: ``--kp/--kv``, or ``--bandwidth`` over ``duration`` [s], else the robot
    file's ``controller:``, else the default bandwidth; recorded in ``inputs`` (``kp``, ``kv``
    and, when it set them, ``bandwidth``).

    Raises:
        CliError: one of ``--kp``/``--kv`` alone, both gains and a bandwidth, a bad value.
    """
    kp, kv, bandwidth = (_bounded(field, getattr(args, field, None))
                         for field in ("kp", "kv", "bandwidth"))
    if (kp is None) != (kv is None):
        raise CliError(f"{'--kp' if kp is not None else '--kv'}: the gains need both --kp and "
                       "--kv")
    if kp is not None and bandwidth is not None:
        raise CliError("--bandwidth: give --kp and --kv or --bandwidth, not both")
    source = "flag"
    if kp is None and bandwidth is None:
        spec = None if robot is None else robot.controller
        if spec is not None and (spec.kp is not None or spec.bandwidth is not None):
            kp, kv, bandwidth, source = spec.kp, spec.kv, spec.bandwidth, "robot file"
        else:
            bandwidth, source = DEFAULT_BANDWIDTH, "default"
    if kp is None:
        try:
            gains = gains_for_duration(duration, bandwidth=bandwidth)
        except DrakeTailError as err:  # too fast a loop for this maneuver time
            name = {"flag": "--bandwidth", "robot file": "the robot file's controller.bandwidth",
                    "default": "the default bandwidth"}[source]
            raise CliError(f"{name}: {err}") from None
        inputs.add("bandwidth", float(bandwidth), "1", source)
    else:
        gains = Gains(kp=float(kp), kv=float(kv))
    inputs.add("kp", gains.kp, "1/s^2", source)
    inputs.add("kv", gains.kv, "1/s", source)
    return gains


def rate_noise_scale_from_args(args, robot, fields: dict) -> str:
    """Set ``fields["rate_noise_scale"]`` [1/s] (a FlightScenario field): ``--rate-noise-scale``,
    else the robot file's ``sensor.rate_noise_scale``, else ``None`` (the flown loop's
    sqrt(kp)). Returns its source (``"flag"``, ``"robot file"`` or ``"default"``) for
    :func:`record_rate_noise_scale`."""
    flag = getattr(args, "rate_noise_scale", None)
    if flag is not None:
        try:
            bounds.check("rate_noise_scale", flag, name="--rate-noise-scale")
        except DrakeTailError as err:
            raise CliError(str(err)) from None
    if flag is not None:
        fields["rate_noise_scale"] = float(flag)
        return "flag"
    sensor = None if robot is None or getattr(args, "robot", None) is None else robot.sensor
    if sensor is not None and sensor.rate_noise_scale is not None:
        fields["rate_noise_scale"] = float(sensor.rate_noise_scale)
        return "robot file"
    fields["rate_noise_scale"] = None
    return "default"


def record_rate_noise_scale(inputs: Inputs, value, gains, source: str) -> float:
    """Record ``rate_noise_scale`` [1/s]: ``value``, or the flown ``gains``' sqrt(kp) when it is
    ``None``, with the ``source`` of :func:`rate_noise_scale_from_args`; returns the value."""
    scale = math.sqrt(gains.kp) if value is None else float(value)
    return inputs.add("rate_noise_scale", scale, "1/s", source)


def print_warnings(command: str, warnings) -> None:
    """Each warning as ``drake-tail CMD: warning: ...`` on stderr."""
    for warning in warnings:
        print(f"drake-tail {command}: warning: {warning}", file=sys.stderr)


def print_robot(args) -> None:
    """Name the robot file in a command's text output (nothing without ``--robot``)."""
    robot = getattr(args, "robot", None)
    if robot is not None:
        print(f"robot: {Path(robot).name} ({robot})")


def finish(command: str, out: "dict | None", inputs: Inputs, *, params=None, warnings=(),
           units=None) -> "dict | None":
    """Add ``inputs``, ``units`` and ``warnings`` to the JSON document ``out`` (in place; None
    for text output) and print the warnings on stderr. ``params`` (a planar design, or a list
    of them) adds its :func:`~drake_tail.model.plausibility.plausibility_warnings`."""
    warnings = list(warnings)
    designs = params if isinstance(params, (list, tuple)) else ([] if params is None
                                                                else [params])
    for design in designs:
        warnings += [w for w in plausibility_warnings(design) if w not in warnings]
    print_warnings(command, warnings)
    if out is None:
        return None
    out["inputs"] = inputs.as_dict()
    merged = dict(out.get("units") or {})
    merged.update(units or {})
    out["units"] = merged
    out["warnings"] = list(out.get("warnings") or []) + warnings
    return out


# ---------------------------------------------------------------- the lift-off of a flight
#: (flag / robot-file ``flight`` key, FlightScenario field, unit, given in degrees)
_LIFTOFF = (("flight_time", "time_of_flight", "s", False), ("vz", "vz", "m/s", False),
            ("body_rate", "body_rate", "rad/s", False),
            ("pitch_error_deg", "theta0", "deg", True), ("q0_deg", "q0", "deg", True),
            ("maneuver_time", "maneuver_time", "s", False))


def liftoff_from_robot(args, robot, fields: dict) -> dict:
    """Fill the lift-off ``fields`` (FlightScenario fields, after
    ``liftoff_fields`` put the flags' in) from the robot file's
    ``flight:`` section; with a robot file a missing body rate is 0 (a missing q0 is left to
    ``FlightScenario.resolved``: :func:`~drake_tail.model.hinge_start.default_q0`). Returns
    ``{key: source}`` for the keys of ``_LIFTOFF`` set by a flag or the file (the rest are
    defaults)."""
    sources = {key: "flag" for key, *_ in _LIFTOFF if getattr(args, key, None) is not None}
    if robot is None or getattr(args, "robot", None) is None:  # no robot file: the paper's
        return sources
    spec = robot.flight
    timing_given = "flight_time" in sources or "vz" in sources
    for key, name, _, degrees in _LIFTOFF:
        if key in sources or spec is None or getattr(spec, key) is None:
            continue
        if key in ("flight_time", "vz") and timing_given:
            continue
        value = float(getattr(spec, key))
        fields[name] = math.radians(value) if degrees else value
        sources[key] = "robot file"
        if key == "pitch_error_deg":
            fields.setdefault("touchdown_pitch", 0.0)
    fields.setdefault("body_rate", 0.0)
    return sources  # a missing q0: FlightScenario.resolved applies the one rule


def require_flight_time(args, sources: dict) -> None:
    """With a robot file, the flight time must come from a flag (``--flight-time``/``--vz``) or
    the file's ``flight:`` section: nothing defaults to the paper's cheetah.

    Raises:
        CliError: naming ``--flight-time`` and the robot file's key (exit code 2).
    """
    if getattr(args, "robot", None) is None or "flight_time" in sources or "vz" in sources:
        return
    raise CliError(f"--flight-time: the robot's flight time [s] is needed (or --vz, or "
                   f"flight.flight_time in {args.robot}); with --robot nothing defaults to the "
                   "paper's cheetah")


def record_liftoff(inputs: Inputs, scenario, sources: dict) -> list:
    """Record the resolved lift-off of ``scenario`` (a resolved FlightScenario) with the
    ``sources`` of :func:`liftoff_from_robot`; returns the warnings (a robot's flight time taken
    from the paper's phase)."""
    values = {"flight_time": scenario.flight_time, "vz": scenario.vz,
              "body_rate": scenario.body_rate, "pitch_error_deg": math.degrees(scenario.theta0),
              "q0_deg": math.degrees(scenario.q0), "maneuver_time": scenario.maneuver_time}
    timing = sources.get("flight_time") or sources.get("vz")
    for key, _, unit, _ in _LIFTOFF:
        source = sources.get(key, "default")
        if key in ("flight_time", "vz") and timing is not None:
            source = timing
        value = float(values[key])
        inputs.add(key, degrees(math.radians(value)) if unit == "deg" else value, unit, source)
    warnings = []
    if inputs.robot is not None and timing is None:
        warnings.append(f"flight time {scenario.flight_time:.4g} s is the paper's "
                        f"{scenario.phase} phase (the robot file has no flight.flight_time or "
                        "flight.vz); give --flight-time for your robot's")
    return warnings
