"""The template derived from the user's robot model, on Drake's MultibodyPlant.

Everything is Drake's: the composite spatial inertia of all the model's links about the base
origin (``MultibodyPlant.CalcSpatialInertia``), shifted to the system CoM
(``SpatialInertia.Shift``; the CoM agrees with ``CalcCenterOfMassPositionInWorld``), at the
nominal joint pose. Reported in the body frame B (x forward, y left, z up, origin at the base
link's origin; :func:`~drake_tail.drake.robot_model.parse.body_rotation`), SI:

* ``mass`` [kg], ``com`` [m] (in B), ``inertia`` [kg m^2] about the system CoM, in B;
* the planar template's body: ``m0`` = the mass, ``I0`` = the pitch inertia about y through the
  CoM (the appendage is not part of the model);
* the spatial template's ``Ix, Iy, Iz`` (the diagonal) and the ``products`` it drops, each also
  relative to the geometric mean of its two diagonal entries;
* from the mount (the hinge point, in the base link's frame): ``r``, the distance from the CoM to
  the hinge in the x-z plane, and ``mount_angle``: the template's body axis runs from the hinge
  through the CoM, pitched ``mount_angle`` nose-up from B's x axis, so the template's pitch is
  the base's pitch + ``mount_angle``. The hinge's lateral offset from the CoM is dropped by the
  planar template (a warning when it is not 0);
* how I0 varies with the legs: its min and max over a sweep of the leg joints through their
  limits (or the pose +- 0.5 rad where a joint has none): the pose, each joint alone at either
  end, all at the lower and all at the upper end, and ``sweep_samples`` seeded random poses
  uniform in the ranges; and I0 at the flight and landing poses.
"""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.plant import MultibodyPlant

from drake_tail.drake.robot_model.parse import (
    RobotModelError,
    add_user_model,
    body_rotation,
    find_base,
    joint_range,
    leg_joints,
    pose_positions,
)
from drake_tail.model.model_source import ModelSource

__all__ = ["DERIVATION_UNITS", "Derivation", "UserModel", "load_user_model",
           "composite_inertia", "template_frame_inertia", "derive_template"]

#: Units of :meth:`Derivation.summary`'s numbers.
DERIVATION_UNITS = {
    "mass": "kg", "com": "m", "inertia": "kg m^2", "body.m0": "kg", "body.I0": "kg m^2",
    "spatial.Ix": "kg m^2", "spatial.Iy": "kg m^2", "spatial.Iz": "kg m^2",
    "products.Ixy": "kg m^2", "products.Ixz": "kg m^2", "products.Iyz": "kg m^2",
    "products.relative": "1", "r": "m", "mount_angle": "rad", "mount": "m",
    "mount_lateral_offset": "m", "I0_range.min": "kg m^2", "I0_range.max": "kg m^2",
    "I0_flight_pose": "kg m^2", "I0_landing_pose": "kg m^2", "pose": "rad (m: prismatic)",
}


@dataclass
class UserModel:
    """The user's model in a finalized plant (no appendage): handles for the derivation."""

    plant: object
    context: object
    model: object
    base: object
    R_LB: np.ndarray  # body frame in the base link's frame
    warnings: list = field(default_factory=list)

    def joints(self) -> list:
        return [j for j in leg_joints(self.plant, self.model) if j.num_positions() == 1]

    def set_pose(self, positions: dict) -> None:
        """Set the one-dof joints to ``positions`` (name -> value) in :attr:`context`."""
        q = self.plant.GetPositions(self.context)
        for joint in self.joints():
            q[joint.position_start()] = positions[joint.name()]
        self.plant.SetPositions(self.context, q)


def load_user_model(source: ModelSource, *, base: "str | None" = None,
                    forward: str = "+x") -> UserModel:
    """Parse ``source`` into its own continuous MultibodyPlant and finalize it."""
    plant = MultibodyPlant(0.0)
    model, warnings = add_user_model(plant, source)
    base_body = find_base(plant, model, base)
    R_LB = body_rotation(forward).matrix()
    plant.Finalize()
    return UserModel(plant=plant, context=plant.CreateDefaultContext(), model=model,
                     base=base_body, R_LB=R_LB, warnings=list(warnings))


def composite_inertia(plant, context, model, base, R_LB) -> tuple:
    """``(mass, com, inertia)`` of all of ``model``'s links at ``context``'s pose: the mass [kg],
    the system CoM [m] and the rotational inertia about it [kg m^2], in the body frame B (axes
    ``R_LB`` in the base link's frame, origin at the base link's origin).

    Raises:
        RobotModelError: the model has no mass.
    """
    bodies = plant.GetBodyIndices(model)
    M = plant.CalcSpatialInertia(context, base.body_frame(), bodies)
    mass = float(M.get_mass())
    if not mass > 0:
        raise RobotModelError("model: the model's links have no mass", field="model")
    com_L = np.asarray(M.get_com())
    inertia_L = M.Shift(com_L).CalcRotationalInertia().CopyToFullMatrix3()
    return mass, R_LB.T @ com_L, R_LB.T @ inertia_L @ R_LB


def template_frame_inertia(inertia, mount_angle: float) -> np.ndarray:
    """``inertia`` (3 x 3, in the body frame B) in the template's frame T: B pitched
    ``mount_angle`` [rad] nose-up, so T's x axis runs from the hinge through the CoM."""
    R_BT = RotationMatrix.MakeYRotation(-mount_angle).matrix()
    return R_BT.T @ np.asarray(inertia) @ R_BT


@dataclass
class Derivation:
    """The numbers derived from the user's model (module docstring; SI, body frame)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray
    mount: np.ndarray  # hinge point in B [m]
    r: float
    mount_angle: float
    mount_lateral_offset: float
    I0_min: float
    I0_max: float
    I0_samples: int
    I0_flight_pose: "float | None"
    I0_landing_pose: "float | None"
    pose: dict
    base: str
    forward: str
    filename: str
    warnings: list

    @property
    def m0(self) -> float:
        return self.mass

    @property
    def I0(self) -> float:
        return float(self.inertia[1, 1])

    def products(self) -> dict:
        """The off-diagonal terms [kg m^2] and each relative to its diagonal pair."""
        I = self.inertia
        out, relative = {}, {}
        for name, (i, j) in (("Ixy", (0, 1)), ("Ixz", (0, 2)), ("Iyz", (1, 2))):
            out[name] = float(I[i, j])
            relative[name] = float(abs(I[i, j]) / math.sqrt(I[i, i] * I[j, j]))
        out["relative"] = relative
        return out

    def summary(self) -> dict:
        """The ``--json`` keys of ``drake-tail import-robot`` (without ``inputs``/``units``)."""
        return {
            "model": self.filename, "base": self.base, "forward": self.forward,
            "mass": self.mass, "com": [float(v) for v in self.com],
            "inertia": [[float(v) for v in row] for row in self.inertia],
            "body": {"m0": self.m0, "I0": self.I0},
            "spatial": {"Ix": float(self.inertia[0, 0]), "Iy": float(self.inertia[1, 1]),
                        "Iz": float(self.inertia[2, 2])},
            "products": self.products(),
            "mount": [float(v) for v in self.mount],
            "r": self.r, "mount_angle": self.mount_angle,
            "mount_lateral_offset": self.mount_lateral_offset,
            "I0_range": {"min": self.I0_min, "max": self.I0_max, "samples": self.I0_samples},
            "I0_flight_pose": self.I0_flight_pose, "I0_landing_pose": self.I0_landing_pose,
            "pose": dict(self.pose),
            "warnings": list(self.warnings),
        }


def _I0(user: UserModel, positions: dict) -> float:
    user.set_pose(positions)
    return float(composite_inertia(user.plant, user.context, user.model, user.base,
                                   user.R_LB)[2][1, 1])


def _sweep(user: UserModel, pose: dict, samples: int, seed: int) -> list:
    ranges = {joint.name(): joint_range(joint, center=pose[joint.name()])
              for joint in user.joints()}
    poses = [dict(pose), {n: lo for n, (lo, hi) in ranges.items()},
             {n: hi for n, (lo, hi) in ranges.items()}]
    for name, (lo, hi) in ranges.items():
        poses += [{**pose, name: lo}, {**pose, name: hi}]
    rng = np.random.default_rng(seed)
    for _ in range(samples):
        poses.append({n: float(rng.uniform(lo, hi)) for n, (lo, hi) in ranges.items()})
    return [_I0(user, p) for p in poses]


def derive_template(source: ModelSource, *, base: "str | None" = None,
                    pose: "dict | None" = None, mount=(0.0, 0.0, 0.0), forward: str = "+x",
                    flight_pose: "dict | None" = None, landing_pose: "dict | None" = None,
                    sweep_samples: int = 256, seed: int = 0) -> Derivation:
    """Derive the template from the model ``source`` (see the module docstring).

    Args:
        source: the prepared model file.
        base: the base link's name (default: the root link, skipping massless dummies).
        pose: joint positions [rad, m for prismatic joints] by name for the nominal pose (the
            rest at 0, or clipped into their limits).
        mount: the hinge point [m] in the base link's frame.
        forward: the model's forward axis in the base link's frame (``+x``, ``-x``, ``+y``,
            ``-y``).
        flight_pose, landing_pose: further poses whose I0 is reported (``None``: not).
        sweep_samples: random poses of the I0 sweep (>= 0), drawn with ``seed``.

    Raises:
        RobotModelError: a bad base, pose or mount (named), or a model without mass.
    """
    mount = np.asarray(mount, dtype=float)
    if mount.shape != (3,) or not np.all(np.isfinite(mount)):
        raise RobotModelError(f"mount: {mount.tolist()} must be 3 finite coordinates [m]",
                              field="mount")
    if int(sweep_samples) < 0:
        raise RobotModelError(f"sweep_samples = {sweep_samples}: accepted range >= 0",
                              field="sweep_samples")
    user = load_user_model(source, base=base, forward=forward)
    warnings = list(source.warnings) + user.warnings
    positions = pose_positions(user.plant, user.model, pose, field="pose")
    extra = {}
    for name, value in (("flight_pose", flight_pose), ("landing_pose", landing_pose)):
        if value is not None:
            extra[name] = _I0(user, pose_positions(user.plant, user.model, value, field=name))
    user.set_pose(positions)
    mass, com, inertia = composite_inertia(user.plant, user.context, user.model, user.base,
                                           user.R_LB)
    mount_B = user.R_LB.T @ mount
    d = com - mount_B  # hinge -> CoM
    r = float(math.hypot(d[0], d[2]))
    if not r > 0:
        raise RobotModelError(f"mount: the hinge {mount.tolist()} m is at the CoM's x-z "
                              "position; the template needs r > 0", field="mount")
    if abs(d[1]) > 1e-9:
        warnings.append(f"mount: the hinge is {-d[1]:+.6g} m to the side (y) of the system CoM; "
                        "the planar template drops the offset")
    values = _sweep(user, positions, int(sweep_samples), seed)
    products = inertia - np.diag(np.diag(inertia))
    if np.max(np.abs(products)) > 0.05 * np.min(np.diag(inertia)):
        warnings.append(f"inertia: the largest product of inertia is "
                        f"{np.max(np.abs(products)):.3g} kg m^2, more than 5 % of the smallest "
                        "diagonal entry; the template drops it")
    return Derivation(
        mass=mass, com=com, inertia=inertia, mount=mount_B, r=r,
        mount_angle=float(math.atan2(d[2], d[0])), mount_lateral_offset=float(-d[1]),
        I0_min=float(min(values)), I0_max=float(max(values)), I0_samples=len(values),
        I0_flight_pose=extra.get("flight_pose"), I0_landing_pose=extra.get("landing_pose"),
        pose=positions, base=user.base.name(), forward=forward, filename=source.filename,
        warnings=warnings)
