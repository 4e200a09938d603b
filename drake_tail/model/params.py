"""The two-body template's parameters, presets, validation and YAML loading (paper III.A).

The template (paper Fig. 2) is a body (mass ``m0``, pitch inertia ``I0`` about its CoM) carrying an
appendage (mass ``m1``, inertia ``I1`` about its own CoM) on a hinge a distance ``r`` behind the
body's CoM; the appendage's CoM lies ``l`` beyond the hinge. A reaction wheel of radius ``rho`` has
its CoM on the hinge (``l = 0``) and ``I1 = m1 rho^2`` (paper IV.A).

Field names follow the paper's symbols because the command line and YAML scenarios use them.
``Jr`` is the hinge motor's reflected rotor inertia (gear_ratio^2 x rotor inertia, see
:mod:`drake_tail.model.actuator`); the paper's ideal actuator has ``Jr = 0``.
"""


import dataclasses
import math
from dataclasses import dataclass

from drake_tail.model import bounds, dynamics
from drake_tail.model.errors import DrakeTailError

__all__ = ["APPENDAGES", "ParameterError", "TemplateParams", "check_number", "paper_tail",
           "paper_wheel", "paper_preset", "load_params_yaml"]

APPENDAGES = ("tail", "wheel")


class ParameterError(DrakeTailError):
    """A template parameter is outside its accepted range (the message names the field)."""


def check_number(name: str, value, unit: str, *, zero_ok: bool) -> float:
    """``value`` as a float if it is a finite number > 0 (>= 0 with ``zero_ok``) [``unit``].

    Raises:
        ParameterError: naming ``name`` (also its ``field``) and the accepted range.
    """
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: {value!r} is not a number", field=name) from None
    accepted = f">= 0 {unit}" if zero_ok else f"> 0 {unit}"
    if not math.isfinite(value):
        raise ParameterError(f"{name} = {value}: must be finite; accepted range {accepted}",
                             field=name)
    if value < 0 or (value == 0 and not zero_ok):
        raise ParameterError(f"{name} = {value:g}: accepted range {accepted}", field=name)
    return value


@dataclass
class TemplateParams:
    """Parameters of the planar two-body template, SI units.

    Attributes:
        appendage: ``"tail"`` or ``"wheel"`` (only changes validation and the drawn geometry).
        m0: body mass [kg], > 0.
        I0: body pitch inertia about the body CoM [kg m^2], > 0.
        m1: appendage mass [kg], > 0.
        I1: appendage inertia about its own CoM [kg m^2], >= 0.
        r: hinge offset behind the body CoM [m], >= 0.
        l: distance from the hinge to the appendage CoM [m], >= 0 (0 for a wheel).
        rho: wheel radius [m], >= 0 (geometry only; the wheel constructor sets I1 = m1 rho^2).
        Jr: reflected rotor inertia at the hinge [kg m^2], >= 0 (gear_ratio^2 x the motor's
            rotor inertia). It adds to the hinge's diagonal entry M22 of the mass matrix only
            (Drake's ``drake:rotor_inertia`` model), not to M11 or M12.
    """

    appendage: str = "tail"
    m0: float = 40.0
    I0: float = 2.0
    m1: float = 0.5
    I1: float = 0.0
    r: float = 0.4
    l: float = 0.5
    rho: float = 0.0
    Jr: float = 0.0

    def __post_init__(self):
        self.validate()

    # ----------------------------------------------------------------- validation
    def validate(self) -> "TemplateParams":
        """Raise :class:`ParameterError` naming the first bad field and its accepted range."""
        if self.appendage not in APPENDAGES:
            raise ParameterError(
                f"appendage: unknown appendage {self.appendage!r}; accepted: 'tail' or 'wheel'",
                field="appendage")
        rules = (("m0", "kg", False), ("I0", "kg m^2", False), ("m1", "kg", False),
                 ("rho", "m", True), ("I1", "kg m^2", True), ("r", "m", True), ("l", "m", True),
                 ("Jr", "kg m^2", True))  # rho before I1: a wheel's I1 follows from it
        for name, unit, zero_ok in rules:
            value = check_number(name, getattr(self, name), unit, zero_ok=zero_ok)
            setattr(self, name, bounds.check(name, value, error=ParameterError))
        if self.appendage == "wheel" and self.l != 0.0:
            raise ParameterError(
                f"l = {self.l:g}: a wheel has its CoM on the hinge; accepted value l = 0 m "
                "(use appendage='tail' for an off-axis mass)", field="l")
        if self.I1 + self.mu * self.l ** 2 <= 0.0:
            raise ParameterError(
                "I1 + mu l^2 = 0: the appendage has no inertia about its hinge; accepted: I1 > 0 "
                "or l > 0", field="I1")
        return self

    # ----------------------------------------------------------------- constructors
    @classmethod
    def tail(cls, *, m1: float = 0.5, l: float = 0.5, I1: float = 0.0, r: float = 0.4,
             m0: float = 40.0, I0: float = 2.0, Jr: float = 0.0) -> "TemplateParams":
        """A tail of mass ``m1`` [kg] with CoM ``l`` [m] beyond the hinge (paper defaults)."""
        return cls(appendage="tail", m0=m0, I0=I0, m1=m1, I1=I1, r=r, l=l, rho=0.0, Jr=Jr)

    @classmethod
    def wheel(cls, *, m1: float = 2.0, rho: float = 0.25, r: float = 0.4, m0: float = 40.0,
              I0: float = 2.0, I1: "float | None" = None, Jr: float = 0.0) -> "TemplateParams":
        """A reaction wheel of mass ``m1`` [kg] and radius ``rho`` [m]; I1 = m1 rho^2 unless
        given."""
        if I1 is None:
            I1 = float(m1) * float(rho) ** 2
        return cls(appendage="wheel", m0=m0, I0=I0, m1=m1, I1=I1, r=r, l=0.0, rho=rho, Jr=Jr)

    def replace(self, **changes) -> "TemplateParams":
        """A validated copy with some fields changed."""
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)

    # ----------------------------------------------------------------- derived quantities
    @property
    def mu(self) -> float:
        """Effective mass mu = m0 m1 / (m0 + m1) [kg] (docs/errata.md item 1)."""
        return dynamics.effective_mass(self.m0, self.m1)

    @property
    def M22(self) -> float:
        """M22 = I1 + mu l^2 + Jr [kg m^2] (eq. 3 with the reflected rotor inertia): the hinge's
        diagonal entry of the mass matrix. Without the rotor (Jr = 0) it is the appendage's
        inertia about the hinge in the CoM frame, :attr:`appendage_inertia`."""
        return dynamics.coefficients(self).m22

    @property
    def appendage_inertia(self) -> float:
        """c = I1 + mu l^2 [kg m^2], the appendage's inertia about the hinge in the CoM frame (the
        constant part of M12, eq. 3; no rotor)."""
        return dynamics.coefficients(self).c

    def M11(self, q):
        """M11(q) = I0 + I1 + mu (l^2 + r^2 + 2 r l cos q) [kg m^2] (eq. 3); ``q`` may be an
        array."""
        return dynamics.m11(self, q)

    def M12(self, q):
        """M12(q) = I1 + mu (l^2 + r l cos q) [kg m^2] (eq. 3). ``q`` may be an array."""
        return dynamics.m12(self, q)

    @property
    def has_body_angle_singularity(self) -> bool:
        """True when M12(q) = 0 for some q (I1 + mu l^2 < mu r l, docs/errata.md item 4)."""
        return self.appendage_inertia < self.mu * self.r * self.l

    def singular_hinge_angles(self):
        """The hinge angles in (-pi, pi] where M12(q) = 0 (D* singular), an empty tuple if none."""
        if not self.has_body_angle_singularity:
            return ()
        q = math.acos(-self.appendage_inertia / (self.mu * self.r * self.l))
        return (-q, q)


def paper_tail(r: float = 0.4) -> TemplateParams:
    """The paper's tail (VI.A): l = 0.5 m, m1 = 0.5 kg, I1 = 0, body 40 kg / 2 kg m^2."""
    return TemplateParams.tail(m1=0.5, l=0.5, I1=0.0, r=r)


def paper_wheel(r: float = 0.4) -> TemplateParams:
    """The paper's wheel (VI.A): rho = 0.25 m, m1 = 2 kg (I1 = 0.125 kg m^2), body 40 kg /
    2 kg m^2."""
    return TemplateParams.wheel(m1=2.0, rho=0.25, r=r)


def paper_preset(appendage: str, r: float = 0.4) -> TemplateParams:
    """``paper_tail(r)`` or ``paper_wheel(r)`` by name."""
    if appendage == "tail":
        return paper_tail(r)
    if appendage == "wheel":
        return paper_wheel(r)
    raise ParameterError(f"appendage: unknown appendage {appendage!r}; accepted: 'tail' or "
                         "'wheel'", field="appendage")


def load_params_yaml(*, filename: "str | None" = None, data: "str | None" = None,
                     child_name: "str | None" = None) -> TemplateParams:
    """Load :class:`TemplateParams` from YAML with Drake's ``yaml_load_typed``.

    Unknown keys are an error (Drake's strict schema check); the result is validated.
    """
    from pydrake.common.yaml import yaml_load_typed
    try:
        params = yaml_load_typed(schema=TemplateParams, filename=filename, data=data,
                                 child_name=child_name)
    except (RuntimeError, ValueError, TypeError) as err:
        raise ParameterError(f"bad template YAML: {err}") from None
    return params.validate()
