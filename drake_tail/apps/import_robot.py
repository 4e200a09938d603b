"""``drake-tail import-robot``: the user's model file -> the derived template -> a robot file.

:func:`import_robot` prepares the model (:func:`drake_tail.io.model_import.prepare_model`:
packages, vendor quirks as warnings), derives the template on Drake's MultibodyPlant
(:func:`drake_tail.drake.robot_model.derivation.derive_template`) and, with ``out``, writes a robot
file of today's schema (body ``m0``/``I0`` and the appendage's ``r`` derived; the appendage, hinge
range and motor as given) plus its ``model:`` section (the model's path relative to the robot
file, base link, mount, forward axis, poses), which every command that takes ``--robot`` reads.
"""

import math
import os
from pathlib import Path

import yaml

from drake_tail.drake.robot_model.derivation import (
    DERIVATION_UNITS,
    derive_template,
    template_frame_inertia,
)
from drake_tail.io.files import atomic_write_text
from drake_tail.io.model_import import model_file, prepare_model
from drake_tail.io.robot_file import load_robot
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.robot import Robot
from drake_tail.model.robot_3d import SPATIAL_APPENDAGES, ModelSpec, SpatialSpec
from drake_tail.model.robot_hardware import AppendageSpec, BodySpec, HingeSpec, MotorSpec

__all__ = ["import_robot", "robot_file_text", "spatial_section"]


def _input(value, unit, given):
    return {"value": value, "unit": unit, "source": "flag" if given else "default"}


def _relative(path, folder: Path) -> str:
    """``path`` relative to ``folder`` when they share more than the file system's root (the
    robot file and its model move together), else absolute."""
    path = str(Path(path).resolve())
    if os.path.commonpath([path, str(folder)]) == os.path.sep:
        return path
    return os.path.relpath(path, folder)


def spatial_section(derivation, kind: str) -> "SpatialSpec | None":
    """The robot file's ``spatial:`` section for the appendage ``kind`` (None for a planar
    ``tail`` or ``wheel``): the model's roll and yaw inertias about its CoM in the template's
    frame, T for ``tail2`` (B pitched by the mount angle: the tail hinges on T's x axis) and the
    body frame B for ``wheels3`` (the wheels spin about the body's axes), and the wheels' centre,
    the mount, from the CoM in B (``wheel_offset``)."""
    if kind not in SPATIAL_APPENDAGES:
        return None
    if kind == "tail2":
        inertia = template_frame_inertia(derivation.inertia, derivation.mount_angle)
        return SpatialSpec(appendage=kind, Ix=float(inertia[0, 0]), Iz=float(inertia[2, 2]))
    inertia = derivation.inertia
    offset = [float(v) for v in derivation.mount - derivation.com]
    return SpatialSpec(appendage=kind, Ix=float(inertia[0, 0]), Iz=float(inertia[2, 2]),
                       wheel_offset=offset)


def robot_file_text(robot: Robot, *, header: str = "") -> str:
    """The YAML text of ``robot`` (sections in the schema's order, ``None`` entries left out)."""
    def clean(spec):
        return {k: v for k, v in vars(spec).items() if v is not None}

    data = {"body": clean(robot.body), "appendage": clean(robot.appendage)}
    if robot.hinge is not None:
        data["hinge"] = clean(robot.hinge)
    if robot.motor is not None:
        data["motor"] = clean(robot.motor)
    if robot.spatial is not None:
        data["spatial"] = clean(robot.spatial)
        if robot.spatial.wheel_offset is not None:
            data["spatial"]["wheel_offset"] = [float(v) for v in robot.spatial.wheel_offset]
    if robot.model is not None:
        model = clean(robot.model)
        model["mount"] = [float(v) for v in robot.model.mount]
        for key in ("flight_pose", "landing_pose", "package_paths"):
            if not model.get(key):
                model.pop(key, None)
        data["model"] = model
    body = yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
    return header + body


def import_robot(model, *, package_paths: "dict | None" = None, base: "str | None" = None,
                 pose: "dict | None" = None, mount=None, forward: str = "+x",
                 flight_pose: "dict | None" = None, landing_pose: "dict | None" = None,
                 appendage: "dict | None" = None, hinge: "dict | None" = None,
                 motor: "dict | None" = None, out=None, sweep_samples: int = 256,
                 seed: int = 0) -> dict:
    """Import the model file ``model`` and derive its template.

    Args:
        model: a ``.urdf``, ``.sdf`` or MJCF ``.xml`` file.
        package_paths: extra packages, name -> directory.
        base: the base link (default: the root, skipping massless dummies).
        pose: the nominal pose, joint name -> position [rad] (default all 0).
        mount: the hinge point [m] in the base link's frame (``None``: no r, no mount angle).
        forward: the model's forward axis in the base link's frame.
        flight_pose, landing_pose: joint positions for the flight and landing (written to the
            robot file; their I0 reported).
        appendage: the robot file's ``appendage`` entries but ``r`` (``type``, ``m1``, ``l``,
            ``I1`` or ``rho``); required with ``out``. ``type`` ``tail2`` or ``wheels3`` writes
            the planar ``tail`` / ``wheel`` (each wheel: m1, rho) with a ``spatial:`` section
            (:func:`spatial_section`).
        hinge: ``{q_min_deg, q_max_deg, enforce}`` or None; motor: the ``motor`` entries or None.
        out: the robot file to write (YAML), or None.
        sweep_samples, seed: the I0 sweep's random poses and their seed.

    Returns:
        The derivation's JSON keys (``mass``, ``com``, ``inertia``, ``body``, ``spatial``,
        ``products``, ``r``, ``mount_angle``, ``I0_range``, ...) with ``inputs``, ``units``,
        ``warnings`` and ``outputs``.

    Raises:
        DrakeTailError: a bad input, named (``field``); the model file is named in the message.
    """
    source = prepare_model(model_file(model), package_paths=package_paths)
    mount_given = mount is not None
    if out is not None and not mount_given:
        raise DrakeTailError("mount: a robot file needs the hinge point (the mount) to derive r",
                             field="mount")
    derivation = derive_template(source, base=base, pose=pose,
                                 mount=mount if mount_given else (0.0, 0.0, 0.0),
                                 forward=forward, flight_pose=flight_pose,
                                 landing_pose=landing_pose, sweep_samples=sweep_samples,
                                 seed=seed)
    summary = derivation.summary()
    if not mount_given:
        summary.update(r=None, mount_angle=None, mount=None, mount_lateral_offset=None)
    outputs = {"robot": None}
    if out is not None:
        if not appendage:
            raise DrakeTailError("appendage: a robot file needs the appendage (type, m1, l or "
                                 "rho)", field="appendage")
        out = Path(out)
        model_path = _relative(source.filename, out.resolve().parent)
        spec = ModelSpec(path=model_path, base=derivation.base,
                         mount=[float(v) for v in mount], forward=forward,
                         flight_pose=dict(flight_pose or {}),
                         landing_pose=dict(landing_pose or {}),
                         package_paths={name: _relative(folder, out.resolve().parent)
                                        for name, folder in (package_paths or {}).items()})
        kind = appendage.get("type")
        planar = {**appendage, "type": SPATIAL_APPENDAGES.get(kind, kind)}
        robot = Robot(body=BodySpec(m0=derivation.m0, I0=derivation.I0),
                      appendage=AppendageSpec(**{**planar, "r": derivation.r}),
                      spatial=spatial_section(derivation, kind),
                      hinge=None if hinge is None else HingeSpec(**hinge),
                      motor=None if motor is None else MotorSpec(**motor), model=spec)
        robot.validate()
        header = (f"# Written by drake-tail import-robot from {Path(source.filename).name}: "
                  f"body and r derived on Drake's MultibodyPlant\n# (mass {derivation.mass:.6g} "
                  f"kg, pitch inertia {derivation.I0:.6g} kg m^2 about the system CoM, hinge "
                  f"{derivation.r:.6g} m from it,\n# template pitch = base pitch "
                  f"{derivation.mount_angle:+.6g} rad).\n")
        try:
            atomic_write_text(out, robot_file_text(robot, header=header))
        except OSError as err:
            raise DrakeTailError(f"out: cannot write {out}: {err}", field="out") from None
        load_robot(out)  # the written file reads back (a defect if not)
        outputs["robot"] = str(out)
    inputs = {
        "model": _input(source.filename, "", True),
        "base": _input(derivation.base, "", base is not None),
        "forward": _input(forward, "", forward != "+x"),
        "mount": _input(None if not mount_given else [float(v) for v in mount], "m",
                        mount_given),
        "pose": _input(summary["pose"], "rad", bool(pose)),
        "flight_pose": _input(flight_pose, "rad", flight_pose is not None),
        "landing_pose": _input(landing_pose, "rad", landing_pose is not None),
        "package_paths": _input(dict(package_paths or {}), "", bool(package_paths)),
        "sweep_samples": _input(int(sweep_samples), "1", sweep_samples != 256),
    }
    if appendage:
        for key, value in appendage.items():
            unit = {"m1": "kg", "l": "m", "I1": "kg m^2", "rho": "m"}.get(key, "")
            inputs[f"appendage.{key}"] = _input(value, unit, True)
    units = dict(DERIVATION_UNITS)
    summary.update(inputs=inputs, units=units, outputs=outputs)
    if mount_given and not math.isfinite(summary["r"]):
        raise DrakeTailError("mount: r is not finite", field="mount")
    return summary
