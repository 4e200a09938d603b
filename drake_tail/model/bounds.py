"""The plausibility bounds of every input: one table, used by every way in.

The flags, the robot file, the scenario file, the notebooks' parameters and the public Python
API (``simulate``, ``simulate_flight``, the spatial entry points, the studies) check their numbers
against :data:`BOUNDS`, keyed by the library's field name (``"m1"``, ``"gear_ratio"``,
``"duration"``). Each surface names the input in its own terms: the command line maps the field to
its flag (``drake_tail.cli.common.FLAGS``), the robot file to its dotted key (``name=
"appendage.m1"``), a notebook to its parameter. Outside these bounds an integration overflows
(Drake then aborts the process on a non-finite angle), stiffens until it cannot end in a sensible
time, or models nothing a legged robot could be; they are wide on purpose (a 100 t body, a 100 m
tail pass). Sections added later use the same table: add an entry keyed by the new field.

Derived bounds (``mass_ratio``, ``inertia_ratio``, ``hinge_free_speed``, ...) are checked by
:func:`check_design` and :func:`check_motor`, which blame the input that set them.
:func:`bounds_table` prints the table (``docs/hardening.md`` holds its output).
"""

import dataclasses
import math
from dataclasses import dataclass

from drake_tail.model.errors import DrakeTailError

__all__ = ["Bound", "BoundError", "BOUNDS", "MASS_RATIO", "INERTIA_RATIO", "DURATION_RANGE",
           "GEAR_RATIO_MAX", "NOISE_LEVELS_MAX", "COUNTS", "accepted", "bounds_table", "check",
           "check_design", "check_fields", "check_motor", "check_spatial", "check_count"]


class BoundError(DrakeTailError):
    """An input outside its plausibility bound (:data:`BOUNDS`); ``field`` names it as the
    surface that gave it knows it (field name, dotted robot-file key, ...)."""


@dataclass(frozen=True)
class Bound:
    """``low <= value <= high`` in ``unit`` (``low_open``: ``low < value``); ``why`` says what
    lies beyond."""

    low: float
    high: float
    unit: str
    low_open: bool = False
    why: str = ""
    what: str = ""

    def contains(self, value: float) -> bool:
        if not math.isfinite(value):
            return False
        above = value > self.low if self.low_open else value >= self.low
        return above and value <= self.high

    def accepted(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        if self.low_open:
            return f"{self.low:g} < value <= {self.high:g}{unit}"
        if self.low == -self.high:
            return f"-{self.high:g} .. {self.high:g}{unit}"
        return f"{self.low:g} .. {self.high:g}{unit}"


_MASS = "beyond any legged robot; the integration loses all precision"
_ANGLE = "an angle of more than 16 turns is a typo; huge angles overflow Drake's rotations"
_TIME = ("shorter is below Drake's minimum integration step for the closed loop; longer is "
         "beyond the template's use (a flight lasts well under 1 s) and integrates for hours")

#: Every plausibility bound, keyed by the library's field name.
BOUNDS = {
    # the planar design (TemplateParams) and the spatial body (SpatialParams)
    "m0": Bound(0.0, 1e5, "kg", True, _MASS, "body mass"),
    "I0": Bound(0.0, 1e5, "kg m^2", True, _MASS, "body pitch inertia"),
    "m1": Bound(0.0, 1e5, "kg", True, _MASS, "appendage mass"),
    "I1": Bound(0.0, 1e5, "kg m^2", False, _MASS, "appendage inertia about its CoM"),
    "r": Bound(0.0, 100.0, "m", False, _MASS, "hinge offset"),
    "l": Bound(0.0, 100.0, "m", False, _MASS, "tail CoM distance beyond the hinge"),
    "rho": Bound(0.0, 100.0, "m", False, _MASS, "wheel radius"),
    "Jr": Bound(0.0, 1e5, "kg m^2", False, _MASS, "reflected rotor inertia"),
    "Ix": Bound(0.0, 1e5, "kg m^2", True, _MASS, "body roll inertia (3D)"),
    "Iy": Bound(0.0, 1e5, "kg m^2", True, _MASS, "body pitch inertia (3D)"),
    "Iz": Bound(0.0, 1e5, "kg m^2", True, _MASS, "body yaw inertia (3D)"),
    "Iw": Bound(0.0, 1e5, "kg m^2", True, _MASS, "wheel spin inertia (3D)"),
    "mw": Bound(0.0, 1e5, "kg", True, _MASS, "wheel mass (3D)"),
    "mass_ratio": Bound(1e-4, 1e3, "", False, "a lighter appendage needs speeds ~1e10 rad/s; "
                        "heavier is no appendage", "m1 / m0 (3D: m1 or mw over m0)"),
    "inertia_ratio": Bound(1e-6, 1e6, "", False, "the appendage's inertia about its hinge "
                           "against the body's: outside, the dynamics are too stiff to "
                           "integrate", "(I1 + mu l^2) / I0 (3D: over Iy; wheels: Iw / "
                           "min(Ix, Iy, Iz))"),
    # the motor at its shaft (Motor) and what the hinge sees of it
    "stall_torque": Bound(0.0, 1e5, "N m", True, _MASS, "motor stall torque"),
    "free_speed": Bound(0.0, 1e7, "rad/s", True, "beyond any motor (1e5 rpm is 1e4 rad/s); "
                        "larger stands for no speed limit at all", "motor no-load speed"),
    "rotor_inertia": Bound(0.0, 10.0, "kg m^2", False, "beyond any motor's rotor",
                           "motor rotor inertia"),
    "gear_ratio": Bound(0.0, 1e4, "", True, "beyond any gearbox", "gearbox ratio N"),
    "torque_constant": Bound(0.0, 100.0, "N m/A", True, "beyond any motor", "torque constant"),
    "resistance": Bound(0.0, 1e4, "ohm", True, "beyond any motor", "winding resistance"),
    "voltage": Bound(0.0, 1e5, "V", True, "beyond any drive", "supply voltage"),
    "peak_current": Bound(0.0, 1e5, "A", True, "beyond any drive", "drive current limit"),
    "hinge_free_speed": Bound(0.1, 1e7, "rad/s", False, "a slower hinge cannot move in a "
                              "flight, and its motor line is so stiff that the closed loop "
                              "integrates for hours", "free_speed / gear_ratio"),
    "hinge_stall_torque": Bound(0.0, 1e6, "N m", True, _MASS, "gear_ratio x stall_torque"),
    "reflected_inertia": Bound(0.0, 1e5, "kg m^2", False, _MASS,
                               "gear_ratio^2 x rotor_inertia"),
    "torque_limit": Bound(0.0, 1e6, "N m", True, _MASS, "hinge effort limit"),
    "speed_limit": Bound(0.0, 1e6, "rad/s", True, _MASS, "hinge speed limit"),
    # the maneuver and the flight
    "duration": Bound(1e-3, 100.0, "s", False, _TIME, "maneuver duration"),
    "settle_time": Bound(0.0, 100.0, "s", False, _TIME, "time simulated after the maneuver"),
    "time_of_flight": Bound(1e-3, 100.0, "s", False, _TIME, "flight time"),
    "maneuver_time": Bound(1e-3, 100.0, "s", False, _TIME, "correction's duration in a flight"),
    "period": Bound(1e-3, 100.0, "s", False, _TIME, "one loop of a cone (3D)"),
    "t_final": Bound(0.0, 200.0, "s", True, _TIME, "simulated time of one run (a maneuver's "
                     "duration plus its settle time)"),
    "log_period": Bound(0.0, 1.0, "s", False, "a coarser log misses the maneuver",
                        "logging period"),
    "dtheta": Bound(-100.0, 100.0, "rad", False, _ANGLE, "body rotation"),
    "theta0": Bound(-100.0, 100.0, "rad", False, _ANGLE, "initial pitch"),
    "q0": Bound(-100.0, 100.0, "rad", False, _ANGLE, "initial hinge angle"),
    "hinge_sweep": Bound(-100.0, 100.0, "rad", False, _ANGLE, "hinge sweep"),
    "rpy": Bound(-100.0, 100.0, "rad", False, _ANGLE, "a reorientation's roll, pitch or yaw "
                 "target"),
    "touchdown_pitch": Bound(-100.0, 100.0, "rad", False, _ANGLE, "pitch at touchdown"),
    "body_rate": Bound(-100.0, 100.0, "rad/s", False, "a gallop pitches at ~3 rad/s; beyond, "
                       "the integration overflows and Drake aborts", "pitch rate"),
    "vx": Bound(-1e3, 1e3, "m/s", False, "beyond any runner", "forward speed"),
    "vz": Bound(-1e3, 1e3, "m/s", False, "beyond any jump (1e3 m/s flies 204 s)",
                "lift-off vertical speed"),
    "com_height": Bound(-1e3, 1e3, "m", False, "beyond any jump", "lift-off CoM height"),
    "control_rate": Bound(1.0, 1e5, "Hz", False, "a slower loop than 1 Hz acts at most once "
                          "in a flight; faster is beyond Drake's step", "controller rate"),
    "noise": Bound(0.0, 1.0, "rad", False, "a std beyond a radian measures nothing",
                   "angle noise std"),
    "rate_noise_scale": Bound(0.0, 1e3, "1/s", False, "beyond it the rate measurement is "
                              "noise alone", "rate noise std / angle noise std"),
    "bandwidth": Bound(0.1, 1e3, "", False, "a slower loop does not act within its maneuver; "
                       "a faster one is stiffer than any integration step", "controller "
                       "bandwidth wn T (kp = (wn T / T)^2, kv = 2 wn T / T)"),
    "kp": Bound(0.0, 1e9, "1/s^2", False, "wn ~ 3e4 rad/s; beyond, the loop is too stiff to "
                "integrate and Drake aborts on a non-finite angle", "controller gain kp"),
    "kv": Bound(0.0, 1e5, "1/s", False, "2 wn at wn = 5e4 rad/s (as kp)", "controller gain kv"),
    "delay": Bound(0.0, 1.0, "s", False, "a longer delay than a flight is no control",
                   "measurement delay"),
    # the studies
    "model_error": Bound(0.0, 0.99, "", False, "a larger relative error makes a parameter "
                         "negative (the draw would be clipped)", "controller model error level"),
    "rate_error": Bound(0.0, 0.99, "", False, "a larger relative error reverses the lift-off "
                        "rate (the draw would be clipped)", "lift-off rate error level"),
    "relative_error": Bound(-0.99, 10.0, "", False, "at -1 a parameter vanishes; beyond 10x "
                            "the model is of another robot", "one flight's relative model or "
                            "lift-off rate error"),
    "rate_error_abs": Bound(0.0, 100.0, "rad/s", False, "as body_rate", "absolute lift-off "
                            "rate error level"),
    "cone_angle": Bound(0.0, math.radians(88.0), "rad", True, "a cone of 90 deg and more "
                        "passes through the tail's singular straight-up pose",
                        "cone half-angle (3D)"),
    # the state estimator
    "cutoff_hz": Bound(0.0, 1e5, "Hz", True, "beyond the fastest control rate", "low-pass "
                       "estimator's cut-off frequency"),
    "process_std": Bound(0.0, 1e6, "rad/s^2", True, "beyond any body's angular acceleration",
                         "Kalman estimator's acceleration-noise std"),
    # the batch engine
    "max_step": Bound(1e-5, 1e-2, "s", False, "a finer RK4 step integrates 1e4 steps per "
                      "0.1 s of every flight of a study; a coarser one misses the control "
                      "loop", "batch engine's largest RK4 step"),
    # the landing (a discrete plant with SAP contact) and the full robot's model
    "mu": Bound(0.0, 5.0, "", True, "beyond any ground's friction", "ground friction "
                "coefficient"),
    "time_step": Bound(1e-5, 1e-2, "s", False, "a finer step costs minutes per landing (and "
                       "the run's steps are capped); a coarser one misses the contact",
                       "landing's discrete plant step"),
    "landing_settle_time": Bound(0.01, 10.0, "s", False, "the verdict needs the stance to "
                                 "start; a longer stance is no landing", "landing's time after "
                                 "the first contact"),
    "leg_length": Bound(1e-5, 100.0, "m", False, "a shorter segment or foot is no leg (Drake's "
                        "contact geometry degenerates); longer is beyond any legged robot",
                        "a leg segment, the hip spacing, the foot radius or the body's box"),
    "leg_mass": Bound(0.0, 1e5, "kg", True, _MASS, "a pair of thighs or shanks"),
    "leg_kp": Bound(0.0, 1e6, "N m/rad", True, "beyond any joint servo", "full robot's leg PD "
                    "stiffness"),
    "leg_kd": Bound(0.0, 1e6, "N m s/rad", False, "beyond any joint servo", "full robot's leg "
                    "PD damping"),
    "mount": Bound(-100.0, 100.0, "m", False, _MASS, "a coordinate of the appendage's hinge "
                   "point in the model's base link"),
    "joint_angle": Bound(-100.0, 100.0, "rad", False, _ANGLE, "a joint angle of a model's "
                         "pose"),
}

#: m1 / m0 and (I1 + mu l^2) / I0 (the command line's names for two entries of BOUNDS).
MASS_RATIO = (BOUNDS["mass_ratio"].low, BOUNDS["mass_ratio"].high)
INERTIA_RATIO = (BOUNDS["inertia_ratio"].low, BOUNDS["inertia_ratio"].high)
DURATION_RANGE = (BOUNDS["duration"].low, BOUNDS["duration"].high)
GEAR_RATIO_MAX = BOUNDS["gear_ratio"].high

#: The most noise levels of one Monte Carlo study (each level is a whole set of flights).
NOISE_LEVELS_MAX = 20

#: Counts (integers): field -> (smallest, largest, what).
COUNTS = {"noise_levels": (1, NOISE_LEVELS_MAX, "noise levels per study"),
          "flights": (1, 100_000, "flights of one Monte Carlo study (every task is drawn up "
                      "front: memory and time grow with them)"),
          "designs": (1, 100_000, "designs per appendage of a sweep (each takes ~3 kB)"),
          "landings": (1, 10_000, "landings of one landing study (~0.3 s each on Drake's SAP "
                       "contact: 10,000 take about an hour on two cores)"),
          "sweep_samples": (0, 100_000, "random leg poses of import-robot's inertia sweep "
                            "(each is a Drake inertia evaluation)")}


def accepted(field: str) -> str:
    """The accepted range of ``field`` in words (``"0 < value <= 100000 kg"``)."""
    return BOUNDS[field].accepted()


def check(field: str, value, *, name: "str | None" = None, error=BoundError,
          degrees: bool = False) -> float:
    """``value`` as a float if within ``BOUNDS[field]``; else raise ``error`` naming ``name``
    (default ``field``; also its ``field`` attribute) and the accepted range. With ``degrees``
    the value and the message are in degrees (the bound of a field in radians).

    A value that is not a real number (a string, ``None``, a bool) is refused likewise.
    """
    name = name or field
    bound = BOUNDS[field]
    if degrees:
        bound = Bound(math.degrees(bound.low), math.degrees(bound.high), "deg", bound.low_open,
                      bound.why, bound.what)
    if isinstance(value, bool):
        raise error(f"{name}: {value!r} is not a number; accepted range {bound.accepted()}",
                    field=name)
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{name}: {value!r} is not a number; accepted range {bound.accepted()}",
                    field=name) from None
    if not math.isfinite(number):
        raise error(f"{name} = {number}: must be a finite number; accepted range "
                    f"{bound.accepted()}", field=name)
    if not bound.contains(number):
        raise error(f"{name} = {number:g}: accepted range {bound.accepted()} ({bound.why})",
                    field=name)
    return number


def check_fields(record, *, prefix: str = "", error=BoundError):
    """Check every field of a dataclass ``record`` that has a bound (by its name, or by its name
    without a ``_deg`` suffix, in degrees); ``None`` values pass. The generic gate of a robot
    file's sections: a section added later is checked by naming its keys after the fields of
    :data:`BOUNDS` (errors name ``prefix + key``, e.g. ``flight.control_rate``).

    Returns:
        ``record``.
    """
    for item in dataclasses.fields(record):
        value = getattr(record, item.name)
        degrees = item.name.endswith("_deg")
        field = item.name[:-4] if degrees else item.name
        if field in BOUNDS and value is not None and not isinstance(value, bool):
            check(field, value, name=prefix + item.name, error=error, degrees=degrees)
    return record


def check_count(field: str, count: int, *, name: "str | None" = None, error=BoundError) -> int:
    """A count (``len`` of a list input) within :data:`COUNTS`."""
    low, high, what = COUNTS[field]
    if not low <= count <= high:
        raise error(f"{name or field}: {count} {what}; accepted {low} .. {high}",
                    field=name or field)
    return count


def _ratio(field: str, value: float, blame: str, detail: str, error) -> None:
    bound = BOUNDS[field]
    if not bound.contains(value):
        raise error(f"{blame}: {bound.what.split(' (')[0]} = {value:.3g}; accepted range "
                    f"{bound.low:g} to {bound.high:g} ({detail}; {bound.why})", field=blame)


def check_design(params, *, name=None, given=(), error=BoundError):
    """Check a planar design (a :class:`~drake_tail.model.params.TemplateParams`) against
    :data:`BOUNDS`: every field, m1 / m0 and (I1 + mu l^2) / I0.

    Args:
        params: the design.
        name: field -> how the caller names it (default the field itself).
        given: the fields the caller set (a ratio blames one of them when it can).
        error: the error class to raise.

    Returns:
        ``params``.
    """
    name = name or (lambda f: f)

    def blame(*fields):
        for f in fields:
            if f in given:
                return name(f)
        return name(fields[0])
    for f in ("m0", "I0", "m1", "I1", "r", "l", "rho", "Jr"):
        check(f, getattr(params, f), name=name(f), error=error)
    _ratio("mass_ratio", params.m1 / params.m0, blame("m1", "m0"),
           f"m1 = {params.m1:g} kg, m0 = {params.m0:g} kg", error)
    mu = params.m0 * params.m1 / (params.m0 + params.m1)
    if params.appendage == "wheel":
        suspects = ("rho", "I1", "m1", "I0")
    elif params.I1 == 0:
        suspects = ("l", "m1", "I0", "I1")
    else:
        suspects = ("I1", "l", "m1", "I0")
    _ratio("inertia_ratio", (params.I1 + mu * params.l ** 2) / params.I0, blame(*suspects),
           "the appendage's inertia about its hinge against the body's", error)
    return params


def check_spatial(params, *, name=None, error=BoundError):
    """Check a spatial design (:class:`~drake_tail.model.spatial_params.SpatialParams`)
    against :data:`BOUNDS` (every field, the appendage's mass and inertia ratios)."""
    name = name or (lambda f: f)
    for f in ("m0", "Ix", "Iy", "Iz", "m1", "I1", "r", "l", "Iw", "mw"):
        check(f, getattr(params, f), name=name(f), error=error)
    tail = params.appendage == "tail2"
    mass = "m1" if tail else "mw"
    _ratio("mass_ratio", getattr(params, mass) / params.m0, name(mass),
           f"{mass} / m0", error)
    if tail:
        mu = params.m0 * params.m1 / (params.m0 + params.m1)
        ratio, what = (params.I1 + mu * params.l ** 2) / params.Iy, "(I1 + mu l^2) / Iy"
    else:
        ratio, what = params.Iw / min(params.Ix, params.Iy, params.Iz), "Iw / min(Ix, Iy, Iz)"
    _ratio("inertia_ratio", ratio, name("I1" if tail else "Iw"), what, error)
    return params


def check_motor(motor, *, name=None, error=BoundError):
    """Check a :class:`~drake_tail.model.actuator.Motor` against :data:`BOUNDS`: every given
    value and what the hinge sees (free_speed / N, N x stall_torque, N^2 x rotor_inertia; each
    product computed only once its factors are bounded, so nothing overflows).

    Args:
        motor: the motor (``None`` passes).
        name: motor field -> how the caller names it (default ``"motor.<field>"``).
    """
    if motor is None:
        return None
    name = name or (lambda f: f"motor.{f}")
    for f in ("stall_torque", "free_speed", "rotor_inertia", "gear_ratio", "torque_constant",
              "resistance", "voltage", "peak_current"):
        value = getattr(motor, f)
        if value is not None or f in ("stall_torque", "free_speed", "gear_ratio"):
            check(f, value, name=name(f), error=error)
    n = motor.gear_ratio
    geared = n > 100.0  # blame the gearbox when it is unusual, else the motor's own number
    slow = motor.free_speed < BOUNDS["hinge_free_speed"].low
    for derived, value, blame in (
            ("hinge_free_speed", motor.free_speed / n,
             "free_speed" if slow else "gear_ratio"),
            ("hinge_stall_torque", n * motor.stall_torque,
             "gear_ratio" if geared else "stall_torque"),
            ("reflected_inertia", n * n * motor.rotor_inertia,
             "gear_ratio" if geared else "rotor_inertia")):
        bound = BOUNDS[derived]
        if not bound.contains(value):
            raise error(f"{name(blame)} = {getattr(motor, blame):g}: {bound.what} = {value:.3g};"
                        f" accepted range {bound.accepted()} ({bound.why})", field=name(blame))
    return motor


def bounds_table() -> str:
    """The markdown table of :data:`BOUNDS` and :data:`COUNTS` (``docs/hardening.md``)."""
    lines = ["| field | what | accepted | why |", "|---|---|---|---|"]
    for field, bound in BOUNDS.items():
        lines.append(f"| `{field}` | {bound.what} | {bound.accepted()} | {bound.why} |")
    for field, (low, high, what) in COUNTS.items():
        lines.append(f"| `{field}` | a count | {low} .. {high} | {what} |")
    return "\n".join(lines)
