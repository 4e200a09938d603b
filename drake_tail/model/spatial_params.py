"""Parameters of the spatial templates: a rigid body in 3D with a 2-DOF tail or three reaction
wheels (numpy only; see ``docs/spatial.md``).

Body frame B: x forward, y left, z up, origin at the body's CoM, principal axes along x, y, z.

* ``tail2``: a tail hinged at (-r, 0, 0) in B through two revolute joints in series, first
  ``tail_pitch`` (angle q about the body's -y axis, the planar hinge), then ``tail_yaw`` (angle
  psi about the pitch link's z axis, a lateral swing). The tail's CoM lies ``l`` beyond the hinge
  along the tail's -x axis, so its direction in B is u = (-cos psi cos q, -sin psi,
  -cos psi sin q): with psi = 0 this is the planar template's convention (q = 0 straight back,
  q = +90 deg straight down). The gimbal is singular only at psi = +-90 deg (tail sideways); the
  other order (yaw first) would be singular with the tail straight down, the planar start.
* ``wheels3``: three thin discs (spin inertia Iw about their axis, Iw / 2 about any diameter,
  mass mw) spinning about the body's x, y and z axes, their centres at ``wheel_offset`` in B
  (default the body's CoM).

The defaults describe the paper's 40 kg quadruped body (pitch inertia Iy = I0 = 2.0 kg m^2 of
paper VI.A) with a roll inertia Ix = 0.5 kg m^2 (a body about 4x narrower than long) and a yaw
inertia Iz = 2.2 kg m^2 (close to Ix + Iy, as for a flat box), and the paper's tail (m1 = 0.5 kg,
l = 0.5 m, r = 0.4 m, I1 = 0).
"""

import dataclasses
import math
from dataclasses import dataclass, field

from drake_tail.model import bounds
from drake_tail.model.constants import ROLL_TO_PITCH, YAW_TO_PITCH
from drake_tail.model.params import ParameterError, TemplateParams, check_number

__all__ = ["APPENDAGES_3D", "ROLL_TO_PITCH", "YAW_TO_PITCH", "SpatialParams",
           "paper_spatial_tail", "paper_spatial_wheels", "spatial_from_planar"]

APPENDAGES_3D = ("tail2", "wheels3")


@dataclass
class SpatialParams:
    """Parameters of a spatial template, SI units (validated on construction).

    Attributes:
        appendage: ``"tail2"`` (2-DOF tail) or ``"wheels3"`` (three reaction wheels).
        m0: body mass [kg], > 0.
        Ix, Iy, Iz: the body's principal inertias about its CoM [kg m^2], > 0, satisfying the
            triangle inequalities (Ix <= Iy + Iz, ...) of a physical rigid body.
        m1: tail mass [kg], > 0 (tail2).
        I1: the tail's inertia about its own CoM [kg m^2], >= 0, isotropic (I1 times the identity,
            as in the planar URDF; the planar template sees only its pitch component).
        r: hinge offset behind the body CoM [m], >= 0 (tail2).
        l: hinge -> tail CoM distance [m], > 0 (tail2).
        Iw: wheel spin inertia [kg m^2], > 0 (wheels3); transverse inertia Iw / 2.
        mw: wheel mass [kg], > 0 (wheels3).
        wheel_offset: the wheels' centre in B [m] (wheels3), default the body CoM (0, 0, 0).
        link_mass: mass [kg] >= 0 of the pitch link between the two tail joints, a point mass at
            the hinge (default 0: Drake accepts a massless link because the tail beyond it has
            mass). A non-zero value is modelled exactly by the numpy and symbolic formulas too.
    """

    appendage: str = "tail2"
    m0: float = 40.0
    Ix: float = 0.5
    Iy: float = 2.0
    Iz: float = 2.2
    m1: float = 0.5
    I1: float = 0.0
    r: float = 0.4
    l: float = 0.5
    Iw: float = 0.01
    mw: float = 1.0
    wheel_offset: tuple = field(default=(0.0, 0.0, 0.0))
    link_mass: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self) -> "SpatialParams":
        """Raise :class:`~drake_tail.model.params.ParameterError` naming the first bad field and its
        accepted range."""
        if self.appendage not in APPENDAGES_3D:
            raise ParameterError(f"appendage: unknown appendage {self.appendage!r}; accepted: "
                                 "'tail2' or 'wheels3'")
        rules = (("m0", "kg", False), ("Ix", "kg m^2", False), ("Iy", "kg m^2", False),
                 ("Iz", "kg m^2", False), ("m1", "kg", False), ("I1", "kg m^2", True),
                 ("r", "m", True), ("l", "m", False), ("Iw", "kg m^2", False),
                 ("mw", "kg", False), ("link_mass", "kg", True))
        for name, unit, zero_ok in rules:
            value = check_number(name, getattr(self, name), unit, zero_ok=zero_ok)
            if name in bounds.BOUNDS:
                value = bounds.check(name, value, error=ParameterError)
            setattr(self, name, value)
        for name, a, b, c in (("Ix", self.Ix, self.Iy, self.Iz), ("Iy", self.Iy, self.Iz, self.Ix),
                              ("Iz", self.Iz, self.Ix, self.Iy)):
            if a > (b + c) * (1 + 1e-12):
                raise ParameterError(
                    f"{name} = {a:g}: a rigid body's principal inertias obey the triangle "
                    f"inequality; accepted range <= {b + c:g} kg m^2 (the sum of the other two)")
        try:
            offset = tuple(float(v) for v in self.wheel_offset)
        except (TypeError, ValueError):
            raise ParameterError(f"wheel_offset: {self.wheel_offset!r} is not three numbers [m]"
                                 ) from None
        if len(offset) != 3 or not all(math.isfinite(v) for v in offset):
            raise ParameterError(f"wheel_offset = {self.wheel_offset!r}: accepted: three finite "
                                 "numbers [m]")
        self.wheel_offset = offset
        return self

    def replace(self, **changes) -> "SpatialParams":
        """A validated copy with some fields changed."""
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        data = dataclasses.asdict(self)
        data["wheel_offset"] = list(self.wheel_offset)
        return data

    # ---------------------------------------------------------------- derived quantities
    @property
    def body_inertia(self):
        """diag(Ix, Iy, Iz) [kg m^2] as a tuple."""
        return (self.Ix, self.Iy, self.Iz)

    @property
    def mu(self) -> float:
        """Effective mass m0' m1 / (m0' + m1) [kg] of the body (with the pitch link's mass at the
        hinge counted in the body, m0' = m0 + link_mass) and the tail."""
        m0 = self.m0 + self.link_mass
        return m0 * self.m1 / (m0 + self.m1)

    def planar(self) -> TemplateParams:
        """The planar template this spatial tail reduces to with yaw held at 0 (I0 = Iy)."""
        if self.appendage != "tail2":
            raise ParameterError("appendage: the planar reduction is defined for 'tail2' only")
        if self.link_mass != 0.0:
            raise ParameterError("link_mass: the planar template has no pitch link; accepted "
                                 "value 0 kg for the planar reduction")
        return TemplateParams.tail(m1=self.m1, l=self.l, I1=self.I1, r=self.r, m0=self.m0,
                                   I0=self.Iy)


def paper_spatial_tail(**changes) -> SpatialParams:
    """The paper's body (m0 = 40 kg, Iy = 2 kg m^2; Ix = 0.5, Iz = 2.2 kg m^2) with the paper's
    tail (m1 = 0.5 kg, l = 0.5 m, r = 0.4 m, I1 = 0) on a 2-DOF hinge."""
    return SpatialParams(appendage="tail2", **changes)


def paper_spatial_wheels(**changes) -> SpatialParams:
    """The paper's body with three reaction wheels at its CoM (Iw = 0.01 kg m^2, mw = 1 kg:
    a 1 kg disc of radius ~0.14 m)."""
    return SpatialParams(appendage="wheels3", **changes)


def spatial_from_planar(planar: TemplateParams, appendage: str = "tail2",
                        **changes) -> SpatialParams:
    """The spatial template of a planar design (e.g. a robot file's,
    :meth:`drake_tail.model.robot.Robot.params`), then ``changes`` applied.

    The body: m0, and Iy = I0; the planar design has no roll and yaw inertias, so Ix and Iz keep
    the default body's proportions, Ix = :data:`ROLL_TO_PITCH` I0 and Iz = :data:`YAW_TO_PITCH`
    I0 (a body about four times longer than wide; a 0.35 kg m^2 pitch inertia with the defaults'
    absolute 0.5 / 2.2 kg m^2 would break the triangle inequality). A planar *tail* on ``tail2``
    gives its m1, l, I1 and r; any other pairing (a planar wheel on ``tail2``, a planar tail or
    wheel on ``wheels3``) keeps only the body, and the appendage is the default one.

    Raises:
        ParameterError: ``appendage`` unknown, or the result invalid (naming the field).
    """
    if appendage not in APPENDAGES_3D:
        raise ParameterError(f"appendage: unknown appendage {appendage!r}; accepted: "
                             "'tail2' or 'wheels3'", field="appendage")
    values = {"m0": planar.m0, "Iy": planar.I0, "Ix": ROLL_TO_PITCH * planar.I0,
              "Iz": YAW_TO_PITCH * planar.I0}
    if appendage == "tail2" and planar.appendage == "tail":
        values.update(m1=planar.m1, l=planar.l, I1=planar.I1, r=planar.r)
    values.update(changes)
    return SpatialParams(appendage=appendage, **values)
