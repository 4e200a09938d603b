"""The user's robot: body, appendage, hinge stops and motor, as one typed record (the robot file's
schema; loading it from YAML is :mod:`drake_tail.io.robot_file`).

A robot file (SI units; keys ending in ``_deg`` are in degrees)::

    body: {m0: 12.0, I0: 0.35}
    appendage: {type: tail, m1: 0.13, l: 0.5, I1: 0.0, r: 0.3}  # wheel: {type: wheel, m1, rho, r}
    hinge: {q_min_deg: -100.0, q_max_deg: 100.0, enforce: false}  # omit for a wheel (unlimited)
    motor: {stall_torque: 1.0, free_speed: 600.0, rotor_inertia: 1.0e-5, gear_ratio: 15.0}
    flight: {flight_time: 0.25, body_rate: 0.0, pitch_error_deg: 15.0, q0_deg: -30.0}
    budget: {m1_max: 1.0, l_max: 0.5}             # the appendage a design may have
    controller: {bandwidth: 10.0}                 # or {kp: 2500.0, kv: 100.0}
    estimator: {type: lowpass, cutoff_hz: 50.0}   # or kalman (process_std); omit: none
    sensor: {rate_noise_scale: 50.0}              # rate noise std / angle noise std [1/s]
    spatial: {appendage: tail2, Ix: 0.26, Iz: 0.52}  # the robot in 3D (SpatialSpec); omit: planar

The optional ``flight``, ``budget``, ``controller`` and ``sensor`` sections carry what a design
needs beyond the body (:class:`~drake_tail.model.robot_design.FlightSpec`,
:class:`~drake_tail.model.robot_design.BudgetSpec`,
:class:`~drake_tail.model.robot_design.ControllerSpec`,
:class:`~drake_tail.model.robot_design.SensorSpec`); with a robot file nothing defaults to the
paper's cheetah: a missing lift-off body rate is 0 and a missing q0 follows
:func:`~drake_tail.model.hinge_start.default_q0`.

The appendage becomes a :class:`~drake_tail.model.params.TemplateParams` (a wheel's ``l = 0`` and
``I1 = m1 rho^2`` follow from its type), the motor a :class:`~drake_tail.model.actuator.Motor`,
the hinge a :class:`~drake_tail.model.robot_hardware.HingeRange`, the estimator
(:class:`~drake_tail.model.robot_design.EstimatorSpec`: the filter between the sensors and the
controller, :mod:`drake_tail.drake.estimator`) a setting of the flight's loop.
``hinge.enforce`` asks for the range to be a joint limit of the plant (Drake enforces joint
limits in a discrete-time plant); the range is always checked and reported whether or not it is
enforced.

The optional ``spatial`` section (:class:`~drake_tail.model.robot_3d.SpatialSpec`) says what
the robot is in 3D: a 2-DOF tail (``tail2``, whose planar projection at zero yaw is exactly the
``appendage`` tail) or three reaction wheels (``wheels3``: the ``appendage`` wheel is each wheel,
m1 and rho, spin inertia m1 rho^2), with the body's roll and yaw inertias ``Ix``, ``Iz`` (``Iy``
is ``body.I0``). The spatial commands read it (:meth:`Robot.spatial_params`); the planar
commands fly the planar projection (:meth:`Robot.params`: for ``wheels3`` the roll and yaw wheels
ride on the body).
The optional ``model`` section (:class:`~drake_tail.model.robot_3d.ModelSpec`) names the robot's
own model file (``drake-tail import-robot`` writes it).

Each section is a small record in the module of its kind: the hardware (body, appendage, hinge,
motor, and :class:`~drake_tail.model.robot_hardware.RobotError`) in
:mod:`drake_tail.model.robot_hardware`, the design inputs (flight, budget, controller, sensor,
estimator) in :mod:`drake_tail.model.robot_design`, the 3D sections (model, spatial) in
:mod:`drake_tail.model.robot_3d`; this module holds the record that joins them,
:class:`Robot`, and its validation across sections, and re-exports every section's names.
"""

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Optional

from drake_tail.model import bounds
from drake_tail.model.actuator import Motor
from drake_tail.model.constants import ESTIMATOR_TYPES, FORWARD_AXES
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.hinge_start import default_q0
from drake_tail.model.legs import Legs, LegsSpec
from drake_tail.model.params import ParameterError, TemplateParams
from drake_tail.model.robot_3d import SPATIAL_APPENDAGES, ModelSpec, SpatialSpec
from drake_tail.model.robot_design import (
    BudgetSpec,
    ControllerSpec,
    EstimatorSpec,
    FlightSpec,
    SensorSpec,
)
from drake_tail.model.robot_hardware import (
    APPENDAGE_TYPES,
    HINGE_RANGE_TOL,
    MOTOR_REQUIRED,
    AppendageSpec,
    BodySpec,
    HingeRange,
    HingeSpec,
    MotorSpec,
    RobotError,
    _number,
    _optional,
)
from drake_tail.model.spatial_params import ROLL_TO_PITCH, YAW_TO_PITCH, SpatialParams

__all__ = ["RobotError", "BodySpec", "AppendageSpec", "HINGE_RANGE_TOL", "HingeRange",
           "HingeSpec", "MOTOR_REQUIRED", "MotorSpec", "FlightSpec", "BudgetSpec",
           "ControllerSpec", "SensorSpec", "EstimatorSpec", "ESTIMATOR_TYPES", "ModelSpec",
           "FORWARD_AXES", "SpatialSpec", "SPATIAL_APPENDAGES", "Robot",
           "APPENDAGE_TYPES"]


@dataclass
class Robot:
    """A whole robot: body, appendage, optional hinge stops and optional motor.

    Use :meth:`params`, :meth:`motor_model` and :meth:`hinge_range` for the package's model
    objects; :meth:`validate` names the first bad key (dotted, as in the file). A record built
    by hand is checked by :meth:`validate` (the loader and :meth:`from_params` call it).
    """

    body: BodySpec = field(default_factory=BodySpec)
    appendage: AppendageSpec = field(default_factory=AppendageSpec)
    hinge: Optional[HingeSpec] = None
    motor: Optional[MotorSpec] = None
    flight: Optional[FlightSpec] = None
    budget: Optional[BudgetSpec] = None
    controller: Optional[ControllerSpec] = None
    legs: Optional[LegsSpec] = None  # the landing's legs (drake_tail.model.legs)
    estimator: Optional[EstimatorSpec] = None
    model: Optional[ModelSpec] = None
    sensor: Optional[SensorSpec] = None
    spatial: Optional[SpatialSpec] = None

    # ------------------------------------------------------------------ validation
    def validate(self) -> "Robot":
        """Raise :class:`RobotError` (or the model's own error) naming the first bad key."""
        a = self.appendage
        if a.type not in APPENDAGE_TYPES:
            raise RobotError(f"appendage.type: {a.type!r}; accepted: 'tail' or 'wheel'",
                             field="appendage.type")
        if a.type == "wheel":
            for key in ("l", "I1"):
                if getattr(a, key) not in (None, 0.0):
                    raise RobotError(
                        f"appendage.{key}: a wheel's {key} follows from its type (l = 0, "
                        f"I1 = m1 rho^2); remove the key or use type: tail",
                        field=f"appendage.{key}")
            if a.rho is None:
                raise RobotError("appendage.rho: a wheel needs its radius rho [m] (> 0)",
                                 field="appendage.rho")
        else:
            if a.l is None:
                raise RobotError("appendage.l: a tail needs the distance l [m] from the hinge to "
                                 "its CoM (>= 0)", field="appendage.l")
            if a.rho not in (None, 0.0):
                raise RobotError("appendage.rho: only a wheel has a radius; remove the key or use "
                                 "type: wheel", field="appendage.rho")
        params = self.params()   # TemplateParams validates masses, inertias and lengths
        section = {"m0": "body", "I0": "body"}
        bounds.check_design(params, name=lambda f: f"{section.get(f, 'appendage')}.{f}",
                            error=RobotError)
        if self.hinge is not None:
            lo = _number("hinge.q_min_deg", self.hinge.q_min_deg, "deg", negative_ok=True)
            hi = _number("hinge.q_max_deg", self.hinge.q_max_deg, "deg", negative_ok=True)
            if not lo < hi:
                raise RobotError(f"hinge.q_min_deg = {lo:g} must be below hinge.q_max_deg = "
                                 f"{hi:g}", field="hinge.q_min_deg")
        bounds.check_motor(self.motor_model(), error=RobotError)
        self._validate_flight()
        if self.budget is not None:
            for name in ("m1_max", "l_max", "rho_max", "r_max"):
                _optional(f"budget.{name}", getattr(self.budget, name),
                          "kg" if name == "m1_max" else "m")
        c = self.controller
        if c is not None:
            kp = _optional("controller.kp", c.kp, "1/s^2", zero_ok=True)
            kv = _optional("controller.kv", c.kv, "1/s", zero_ok=True)
            _optional("controller.bandwidth", c.bandwidth, "(dimensionless)")
            for key, value in (("kp", kp), ("kv", kv), ("bandwidth", c.bandwidth)):
                if value is not None:
                    bounds.check(key, value, name=f"controller.{key}", error=RobotError)
            if (kp is None) != (kv is None):
                key = "controller.kv" if kv is None else "controller.kp"
                raise RobotError(f"{key}: the gains need both kp and kv", field=key)
            if kp is not None and c.bandwidth is not None:
                raise RobotError("controller.bandwidth: give kp and kv or a bandwidth, not both",
                                 field="controller.bandwidth")
        if self.legs is not None:  # a landing's default legs are resolved when it lands
            self.legs_model()
        if self.estimator is not None:
            self.estimator.validate()
        if self.model is not None:
            self.model.validate()
        if self.sensor is not None and self.sensor.rate_noise_scale is not None:
            bounds.check("rate_noise_scale", self.sensor.rate_noise_scale,
                         name="sensor.rate_noise_scale", error=RobotError)
        if self.spatial is not None:
            self._validate_spatial()
        for section in dataclasses.fields(self):  # sections beyond these: by their keys' names
            value = getattr(self, section.name)
            if section.name not in ("body", "appendage", "hinge", "motor", "legs",
                                    "model", "spatial") and \
                    dataclasses.is_dataclass(value):
                bounds.check_fields(value, prefix=f"{section.name}.", error=RobotError)
        return self

    def _validate_spatial(self) -> None:
        s, a = self.spatial, self.appendage
        if s.appendage not in SPATIAL_APPENDAGES:
            raise RobotError(f"spatial.appendage: {s.appendage!r}; accepted: "
                             f"{', '.join(SPATIAL_APPENDAGES)}", field="spatial.appendage")
        _optional("spatial.Ix", s.Ix, "kg m^2")
        _optional("spatial.Iz", s.Iz, "kg m^2")
        if s.wheel_offset is not None and self.spatial_matches():
            if s.appendage != "wheels3":
                raise RobotError("spatial.wheel_offset: only the wheels (wheels3) have it; "
                                 "remove the key", field="spatial.wheel_offset")
            if len(s.wheel_offset) != 3:
                raise RobotError(f"spatial.wheel_offset: {list(s.wheel_offset)} needs 3 "
                                 "coordinates [m]", field="spatial.wheel_offset")
            for i, value in enumerate(s.wheel_offset):
                _number(f"spatial.wheel_offset[{i}]", value, "m", negative_ok=True)
                bounds.check("mount", value, name=f"spatial.wheel_offset[{i}]", error=RobotError)
            length = math.hypot(s.wheel_offset[0], s.wheel_offset[2])
            if abs(length - a.r) > 1e-6 * max(a.r, 1e-3):
                raise RobotError(f"spatial.wheel_offset: its x-z length {length:.9g} m must be "
                                 f"appendage.r = {a.r:.9g} m (the wheels' distance from the "
                                 "CoM)", field="spatial.wheel_offset")
        try:
            self.spatial_params()
        except ParameterError as err:
            name = err.field or str(err).split(" ", 1)[0]
            key = f"spatial.{name}" if name in ("Ix", "Iz") else (
                "body.I0" if name == "Iy" else f"appendage.{name}")
            message = str(err)
            message = message[len(name):] if message.startswith(name) else f": {message}"
            raise RobotError(f"{key}{message}", field=key) from None

    def spatial_matches(self) -> bool:
        """The ``spatial`` section describes this robot's appendage (tail2 a tail, wheels3 a
        wheel). A robot file must match (:func:`drake_tail.io.robot_file.load_robot` refuses
        another); a record whose appendage was swapped (a study's counterpart) keeps only the
        section's body inertias ``Ix``, ``Iz``."""
        return self.spatial is not None and \
            SPATIAL_APPENDAGES.get(self.spatial.appendage) == self.appendage.type

    def check_spatial_match(self) -> "Robot":
        """Raise :class:`RobotError` (``spatial.appendage``) when the ``spatial`` section names
        another appendage than the ``appendage`` section's (a robot file's rule)."""
        if self.spatial is not None and not self.spatial_matches():
            planar = SPATIAL_APPENDAGES.get(self.spatial.appendage)
            raise RobotError(f"spatial.appendage: {self.spatial.appendage} projects onto a "
                             f"planar {planar} (the appendage section, type: {planar}); the "
                             f"file's is a {self.appendage.type}", field="spatial.appendage")
        return self

    def _validate_flight(self) -> None:
        f = self.flight
        if f is None:
            return
        t = _optional("flight.flight_time", f.flight_time, "s")
        _optional("flight.vz", f.vz, "m/s")
        if t is not None and f.vz is not None:
            raise RobotError("flight.vz: give flight.flight_time or flight.vz, not both (each "
                             "sets the other)", field="flight.vz")
        rate = _optional("flight.body_rate", f.body_rate, "rad/s", negative_ok=True)
        if rate is not None and abs(rate) > 100.0:
            raise RobotError(f"flight.body_rate = {rate:g}: accepted range -100 .. 100 rad/s",
                             field="flight.body_rate")
        _optional("flight.pitch_error_deg", f.pitch_error_deg, "deg", negative_ok=True)
        q0 = _optional("flight.q0_deg", f.q0_deg, "deg", negative_ok=True)
        if q0 is not None and self.hinge is not None and not (
                self.hinge.q_min_deg <= q0 <= self.hinge.q_max_deg):
            raise RobotError(f"flight.q0_deg = {q0:g}: outside the hinge range "
                             f"{self.hinge.q_min_deg:g} .. {self.hinge.q_max_deg:g} deg",
                             field="flight.q0_deg")
        T = _optional("flight.maneuver_time", f.maneuver_time, "s")
        if T is not None and t is not None and T > t:
            raise RobotError(f"flight.maneuver_time = {T:g}: accepted range 0 < maneuver_time "
                             f"<= flight.flight_time = {t:g} s", field="flight.maneuver_time")

    # ------------------------------------------------------------------ model objects
    def params(self) -> TemplateParams:
        """The planar template's parameters (a wheel's l and I1 follow from its type; ``Jr`` is
        the motor's reflected inertia gear_ratio^2 x rotor_inertia, 0 without a motor).

        The planar projection of a ``spatial`` robot: ``tail2`` at zero yaw is the appendage's
        tail exactly; for ``wheels3`` the pitch wheel is the template's wheel and the roll and yaw
        wheels (at rest in a planar motion) join the body: m0' = m0 + 2 m1, the CoM moved toward
        the mount, r' = r m0 / m0', I0' = I0 + m1 rho^2 + (m0 2 m1 / m0') r^2 (the two wheels'
        transverse inertias and the parallel-axis terms)."""
        a, b = self.appendage, self.body
        motor = bounds.check_motor(self.motor_model(), error=RobotError)
        Jr = 0.0 if motor is None else motor.reflected_inertia
        try:
            if a.type == "wheel" and self.spatial_matches():
                # the roll and yaw wheels ride on the body in the plane: their mass 2 m1 at the
                # mount and their transverse inertia 2 (m1 rho^2 / 2) join the body's
                m0, m = b.m0, 2.0 * a.m1
                total = m0 + m
                return TemplateParams.wheel(
                    m1=a.m1, rho=a.rho, r=a.r * m0 / total, m0=total,
                    I0=b.I0 + a.m1 * a.rho ** 2 + m0 * m / total * a.r ** 2, Jr=Jr)
            if a.type == "wheel":
                return TemplateParams.wheel(m1=a.m1, rho=a.rho, r=a.r, m0=b.m0, I0=b.I0, Jr=Jr)
            return TemplateParams.tail(m1=a.m1, l=a.l, I1=a.I1 or 0.0, r=a.r, m0=b.m0, I0=b.I0,
                                       Jr=Jr)
        except DrakeTailError as err:
            name = err.field or ""
            section = "body" if name in ("m0", "I0") else "appendage"
            key = f"{section}.{name}" if name else None
            raise RobotError(f"{section}.{err}" if name else str(err), field=key) from None

    def spatial_params(self, appendage: "str | None" = None, **changes) -> SpatialParams:
        """The spatial template of this robot on ``appendage`` (default: the ``spatial``
        section's, else ``tail2``), then ``changes`` applied.

        The body: m0, Iy = I0, and the ``spatial`` section's Ix, Iz (else
        :data:`~drake_tail.model.constants.ROLL_TO_PITCH` and
        :data:`~drake_tail.model.constants.YAW_TO_PITCH` times I0, the default body's
        proportions). A tail file on ``tail2`` gives its m1, l, I1, r; a ``wheels3`` robot on
        ``wheels3`` its wheels (Iw = m1 rho^2, mw = m1, at ``wheel_offset``, default (-r, 0,
        0)); any other pairing keeps only the body and the appendage's defaults.

        Raises:
            ParameterError: the result invalid (naming the field).
        """
        s, a, b = self.spatial, self.appendage, self.body
        appendage = appendage or (s.appendage if s is not None else "tail2")
        values = {"m0": b.m0, "Iy": b.I0,
                  "Ix": ROLL_TO_PITCH * b.I0 if s is None or s.Ix is None else s.Ix,
                  "Iz": YAW_TO_PITCH * b.I0 if s is None or s.Iz is None else s.Iz}
        if appendage == "tail2" and a.type == "tail":
            values.update(m1=a.m1, l=a.l, I1=a.I1 or 0.0, r=a.r)
        if appendage == "wheels3" and self.spatial_matches() and s.appendage == "wheels3":
            offset = s.wheel_offset if s.wheel_offset is not None else (-a.r, 0.0, 0.0)
            values.update(Iw=a.m1 * a.rho ** 2, mw=a.m1,
                          wheel_offset=tuple(float(v) for v in offset))
        values.update(changes)
        return SpatialParams(appendage=appendage, **values)

    def motor_model(self) -> "Motor | None":
        """The :class:`~drake_tail.model.actuator.Motor`, or ``None`` (an ideal actuator)."""
        if self.motor is None:
            return None
        values = dataclasses.asdict(self.motor)
        missing = [key for key in MOTOR_REQUIRED if values[key] is None]
        # the given values are checked first (a placeholder stands in for a missing one)
        motor = Motor(**{k: 1.0 if k in missing else v for k, v in values.items()})
        if missing:
            raise RobotError(f"motor.{missing[0]}: missing; a motor entry needs "
                             f"{', '.join(MOTOR_REQUIRED)} (rotor_inertia defaults to 0)",
                             field=f"motor.{missing[0]}")
        return motor

    def default_q0(self, rotation: float = 0.0) -> float:
        """The lift-off hinge angle [rad] when none is given: the file's ``flight.q0_deg``, else
        :func:`~drake_tail.model.hinge_start.default_q0` in the robot's hinge range for the body
        ``rotation`` [rad] the hinge has to produce
        (:func:`~drake_tail.model.hinge_start.rotation_to_produce`)."""
        if self.flight is not None and self.flight.q0_deg is not None:
            return math.radians(self.flight.q0_deg)
        hinge = self.hinge_range()
        return default_q0(self.appendage.type, rotation, hinge.q_min, hinge.q_max)

    def legs_model(self) -> Legs:
        """The resolved :class:`~drake_tail.model.legs.Legs` (the documented light default legs
        when the file has no ``legs`` entry)."""
        params = self.params()
        return (self.legs or LegsSpec()).resolve(m0=params.m0, r=params.r, m_appendage=params.m1)

    def hinge_range(self) -> HingeRange:
        """The hinge range in radians (unlimited when the file has no ``hinge`` entry)."""
        if self.hinge is None:
            return HingeRange()
        return HingeRange(math.radians(self.hinge.q_min_deg), math.radians(self.hinge.q_max_deg),
                          bool(self.hinge.enforce))

    def override(self, changes: dict) -> "Robot":
        """A validated copy with entries changed: ``changes`` maps dotted keys
        (``"body.m0"``, ``"appendage.l"``, ``"hinge.enforce"``, ``"motor.gear_ratio"``) to values
        (``None`` values are skipped). A ``hinge.*`` key on a robot without hinge stops starts
        from the unlimited -180 .. 180 deg entry; a ``motor.*`` key on a robot without a motor
        needs ``motor.stall_torque`` and ``motor.free_speed`` among the changes.

        Raises:
            RobotError: an unknown key, or a motor without its line (``field`` is the key).
        """
        sections = {"body": BodySpec, "appendage": AppendageSpec, "hinge": HingeSpec,
                    "motor": MotorSpec, "estimator": EstimatorSpec, "sensor": SensorSpec}
        grouped = {}
        for key, value in changes.items():
            if value is None:
                continue
            section, _, name = key.partition(".")
            if section not in sections or name not in {
                    f.name for f in dataclasses.fields(sections[section])}:
                raise RobotError(f"{key}: unknown robot key", field=key)
            grouped.setdefault(section, {})[name] = value
        values = {name: getattr(self, name) for name in sections}
        values.update(flight=self.flight, budget=self.budget, controller=self.controller)
        for section, entries in grouped.items():
            current = values[section]
            if current is None:
                if section == "motor" and not {"stall_torque", "free_speed"} <= set(entries):
                    missing = sorted({"stall_torque", "free_speed"} - set(entries))
                    raise RobotError(f"motor.{missing[0]}: the robot has no motor; a new one "
                                     "needs its stall torque and free speed",
                                     field=f"motor.{missing[0]}")
                # a motor made from flags alone: direct drive unless a gear ratio is given
                current = MotorSpec(gear_ratio=1.0) if section == "motor" else sections[section]()
            values[section] = dataclasses.replace(current, **entries)
        if "appendage" in grouped and "type" in grouped["appendage"]:
            a = values["appendage"]
            if a.type == "wheel":
                values["appendage"] = dataclasses.replace(a, l=None, I1=None)
            elif a.type == "tail":
                values["appendage"] = dataclasses.replace(a, rho=None)
        return dataclasses.replace(self, **values).validate()

    @classmethod
    def from_params(cls, params: TemplateParams, *, motor: "Motor | None" = None,
                    hinge: "HingeRange | None" = None,
                    estimator: "EstimatorSpec | None" = None) -> "Robot":
        """The robot record of a planar design (inverse of :meth:`params`)."""
        if params.appendage == "wheel":
            app = AppendageSpec(type="wheel", m1=params.m1, r=params.r, rho=params.rho)
        else:
            app = AppendageSpec(type="tail", m1=params.m1, r=params.r, l=params.l, I1=params.I1)
        hinge_spec = None
        if hinge is not None and hinge.limited:
            hinge_spec = HingeSpec(math.degrees(hinge.q_min), math.degrees(hinge.q_max),
                                   hinge.enforce)
        motor_spec = None if motor is None else MotorSpec(**dataclasses.asdict(motor))
        return cls(body=BodySpec(params.m0, params.I0), appendage=app, hinge=hinge_spec,
                   motor=motor_spec, estimator=estimator).validate()

