"""``drake-tail import-robot MODEL``: derive the template from the user's URDF / SDF / MJCF and
write a robot file (:func:`drake_tail.apps.import_robot.import_robot`)."""

import argparse
import math
from pathlib import Path

from drake_tail.cli.common import (
    CliError,
    check_output_path,
    print_json,
    print_table,
    print_written,
)
from drake_tail.cli.lazy import lazy
from drake_tail.model import bounds
from drake_tail.model.constants import FORWARD_AXES
from drake_tail.model.errors import DrakeTailError

import_robot = lazy("drake_tail.apps.import_robot", "import_robot")
parse_package_paths = lazy("drake_tail.io.model_import", "parse_package_paths")
read_text_file = lazy("drake_tail.io.yaml_typed", "read_text_file")
yaml = lazy("yaml")

__all__ = ["parse_pose", "parse_mount", "register", "run"]

DESCRIPTION = """\
Import your robot's own model (URDF, SDF or MJCF .xml, read by Drake's Parser) and derive the
template from it on Drake's MultibodyPlant, all SI in the body frame (x forward, y left, z up,
origin at the base link's origin): total mass, system CoM, the rotational inertia about the CoM,
the planar template's m0 and I0 (pitch about y through the CoM), the spatial template's Ix, Iy,
Iz with the products it drops, from --mount the template's r and mount_angle (the template's
pitch = the base's pitch + mount_angle: its body axis runs from the hinge through the CoM), and
the min and max of I0 over a sweep of the leg joints through their limits (+-0.5 rad where none).

package:// URLs resolve from a package.xml beside or above the model, or --package-path
NAME=DIR. Vendor quirks are repaired and reported as warnings naming the link and line (an
undefined material, an inertia failing Drake's validity test, a link without <inertial>, a mesh
Drake cannot use for collision). With --out a robot file of today's schema plus a model: section
is written; every command that takes --robot reads it. --appendage tail2 or wheels3 adds a
spatial: section (the model's roll and yaw inertias, the wheels' offset from the CoM) that the
spatial commands read; the planar commands fly its planar projection (tail2 at zero yaw: the
tail; wheels3: the pitch wheel, the roll and yaw wheels riding on the body). Exit codes: 0 done,
2 bad input (a missing or unreadable model or mesh file is named)."""


def parse_pose(text: "str | None", flag: str) -> "dict | None":
    """``NAME=RAD,NAME=RAD`` or a YAML file mapping joint names to positions [rad]."""
    if text is None:
        return None
    if "=" not in text and (Path(text).exists() or text.endswith((".yaml", ".yml"))):
        try:
            data = yaml.safe_load(read_text_file(text, "pose file"))
        except DrakeTailError as err:
            raise CliError(f"{flag} {text}: {err}") from None
        except yaml.YAMLError as err:
            raise CliError(f"{flag} {text}: cannot read the YAML map: {err}") from None
        if not isinstance(data, dict):
            raise CliError(f"{flag} {text}: the YAML file is not a map of joint -> rad")
        items = data.items()
    else:
        items = []
        for part in text.split(","):
            name, sep, value = part.partition("=")
            if not sep or not name.strip():
                raise CliError(f"{flag}: {part!r} is not NAME=RAD (or give a YAML file)")
            items.append((name.strip(), value))
    out = {}
    for name, value in items:
        if str(name) in out:
            raise CliError(f"{flag}: {name}: the joint is given twice")
        try:
            out[str(name)] = float(value)
        except (TypeError, ValueError):
            raise CliError(f"{flag}: {name} = {value!r} is not a number [rad]") from None
        if not math.isfinite(out[str(name)]):
            raise CliError(f"{flag}: {name} = {value}: must be finite")
        try:
            bounds.check("joint_angle", out[str(name)], name=f"{flag}: {name}")
        except DrakeTailError as err:
            raise CliError(str(err)) from None
    return out


def parse_mount(text: "str | None") -> "list | None":
    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise CliError(f"--mount {text!r}: give X,Y,Z [m]") from None
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise CliError(f"--mount {text!r}: give three finite numbers X,Y,Z [m]")
    for axis, value in zip("XYZ", values):
        try:
            bounds.check("mount", value, name=f"--mount {axis}")
        except DrakeTailError as err:
            raise CliError(str(err)) from None
    return values


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "import-robot", help="derive the template from your robot's URDF / SDF / MJCF",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("model", metavar="MODEL", help="the model file (.urdf, .sdf, .xml)")
    group = parser.add_argument_group("the model")
    group.add_argument("--package-path", action="append", default=[], metavar="NAME=DIR",
                       help="a package for package:// URLs (repeatable)")
    group.add_argument("--base", default=None, metavar="LINK",
                       help="the base link (default: the root, skipping massless dummies)")
    group.add_argument("--forward", choices=FORWARD_AXES, default="+x",
                       help="the model's forward axis in the base link's frame (+x)")
    group.add_argument("--pose", default=None, metavar="NAME=RAD,...|FILE.yaml",
                       help="the nominal joint pose (default all 0)")
    group.add_argument("--flight-pose", default=None, metavar="NAME=RAD,...|FILE.yaml",
                       help="the legs in flight (written to the robot file, I0 reported)")
    group.add_argument("--landing-pose", default=None, metavar="NAME=RAD,...|FILE.yaml",
                       help="the legs at landing (written to the robot file, I0 reported)")
    group.add_argument("--mount", default=None, metavar="X,Y,Z",
                       help="the appendage's hinge point [m] in the base link's frame")
    group.add_argument("--sweep-samples", type=int, default=256, metavar="N",
                       help="random leg poses of the I0 sweep (256), seeded by --seed")
    group.add_argument("--seed", type=int, default=0, help="the sweep's seed (0)")
    group = parser.add_argument_group("the appendage and motor written to --out")
    group.add_argument("--appendage", choices=("tail", "wheel", "tail2", "wheels3"),
                       default=None,
                       help="the planar tail or wheel, the 2-DOF tail (tail2) or three reaction "
                            "wheels (wheels3): a planar tail / wheel with a spatial: section")
    group.add_argument("--m1", type=float, default=None,
                       help="appendage mass [kg] (wheels3: each wheel's)")
    group.add_argument("--l", type=float, default=None,
                       help="tail, tail2: hinge to tail CoM [m]")
    group.add_argument("--I1", type=float, default=None,
                       help="tail, tail2: inertia about its CoM [kg m^2] (0)")
    group.add_argument("--rho", type=float, default=None,
                       help="wheel, wheels3: radius [m] (spin inertia m1 rho^2)")
    group.add_argument("--q-min-deg", type=float, default=None, help="hinge lower stop [deg]")
    group.add_argument("--q-max-deg", type=float, default=None, help="hinge upper stop [deg]")
    group.add_argument("--motor-stall-torque", type=float, default=None, metavar="NM")
    group.add_argument("--motor-free-speed", type=float, default=None, metavar="RAD_S")
    group.add_argument("--rotor-inertia", type=float, default=None, metavar="KG_M2")
    group.add_argument("--gear-ratio", type=float, default=None, metavar="N")
    parser.add_argument("--out", default=None, metavar="ROBOT.yaml",
                        help="write a robot file (today's schema + a model: section)")
    parser.add_argument("--json", action="store_true", help="print the numbers as JSON")
    parser.set_defaults(func=run)


def _appendage(args) -> "dict | None":
    if args.appendage is None:
        given = [f for f in ("m1", "l", "I1", "rho") if getattr(args, f) is not None]
        if given:
            raise CliError(f"--{given[0]}: give --appendage tail|wheel|tail2|wheels3 with it")
        return None
    out = {"type": args.appendage}
    if args.m1 is None:
        raise CliError("--m1: the appendage's mass [kg] is required with --appendage")
    out["m1"] = args.m1
    if args.appendage in ("tail", "tail2"):
        if args.l is None:
            raise CliError("--l: a tail needs the hinge-to-CoM length [m]")
        out.update(l=args.l, I1=args.I1 if args.I1 is not None else 0.0)
        if args.rho is not None:
            raise CliError("--rho: only a wheel has a radius")
    else:
        if args.rho is None:
            raise CliError("--rho: a wheel needs its radius [m]")
        out["rho"] = args.rho
        for flag in ("l", "I1"):
            if getattr(args, flag) is not None:
                raise CliError(f"--{flag}: a wheel's {flag} follows from its type")
    try:
        for key in ("m1", "l", "I1", "rho"):
            if key in out:
                bounds.check(key, out[key], name=f"--{key}")
    except DrakeTailError as err:
        raise CliError(str(err)) from None
    return out


def _motor(args) -> "dict | None":
    keys = {"stall_torque": args.motor_stall_torque, "free_speed": args.motor_free_speed,
            "rotor_inertia": args.rotor_inertia, "gear_ratio": args.gear_ratio}
    if all(v is None for v in keys.values()):
        return None
    if keys["stall_torque"] is None or keys["free_speed"] is None:
        raise CliError("--motor-stall-torque/--motor-free-speed: a motor needs both")
    flags = {"stall_torque": "--motor-stall-torque", "free_speed": "--motor-free-speed",
             "rotor_inertia": "--rotor-inertia", "gear_ratio": "--gear-ratio"}
    try:
        for key, value in keys.items():
            if value is not None:
                bounds.check(key, value, name=flags[key])
    except DrakeTailError as err:
        raise CliError(str(err)) from None
    return {k: v for k, v in keys.items() if v is not None}


def run(args) -> int:
    try:
        bounds.check_count("sweep_samples", args.sweep_samples, name="--sweep-samples")
        if args.seed is not None and not 0 <= args.seed < 2 ** 32:
            raise CliError(f"--seed = {args.seed}: accepted range 0 .. 2^32 - 1 (an integer)")
    except DrakeTailError as err:
        raise CliError(str(err)) from None
    out = None if args.out is None else check_output_path("--out", args.out, {"yaml", "yml"})
    hinge = None
    if args.q_min_deg is not None or args.q_max_deg is not None:
        hinge = {"q_min_deg": -180.0 if args.q_min_deg is None else args.q_min_deg,
                 "q_max_deg": 180.0 if args.q_max_deg is None else args.q_max_deg}
    try:
        packages = parse_package_paths(args.package_path)
    except DrakeTailError as err:
        raise CliError(f"--package-path: {str(err).partition(': ')[2]}") from None
    try:
        summary = import_robot(
            args.model, package_paths=packages, base=args.base,
            pose=parse_pose(args.pose, "--pose"), mount=parse_mount(args.mount),
            forward=args.forward, flight_pose=parse_pose(args.flight_pose, "--flight-pose"),
            landing_pose=parse_pose(args.landing_pose, "--landing-pose"),
            appendage=_appendage(args), hinge=hinge, motor=_motor(args), out=out,
            sweep_samples=args.sweep_samples, seed=args.seed)
    except DrakeTailError as err:
        field = getattr(err, "field", None)
        if field == "model":
            raise CliError(str(err)) from None  # the message names the file
        if field in ("mount", "base", "pose", "forward", "flight_pose", "landing_pose",
                     "appendage", "out"):
            flag = "--" + field.replace("_", "-")
            message = str(err)
            if message.startswith(field):
                message = message[len(field):].lstrip(":. ")
            raise CliError(f"{flag}: {message}") from None
        raise
    if args.json:
        print_json(summary)
        return 0
    rows = [("mass", summary["mass"], "kg"),
            ("com", ", ".join(f"{v:.6g}" for v in summary["com"]), "m"),
            ("m0", summary["body"]["m0"], "kg"), ("I0", summary["body"]["I0"], "kg m^2"),
            ("Ix", summary["spatial"]["Ix"], "kg m^2"), ("Iy", summary["spatial"]["Iy"], "kg m^2"),
            ("Iz", summary["spatial"]["Iz"], "kg m^2")]
    for key in ("Ixy", "Ixz", "Iyz"):
        rows.append((key, summary["products"][key],
                     f"kg m^2 ({summary['products']['relative'][key]:.2%} of the diagonal)"))
    if summary["r"] is not None:
        rows += [("r", summary["r"], "m"), ("mount_angle", summary["mount_angle"], "rad")]
    rows += [("I0 min", summary["I0_range"]["min"], "kg m^2"),
             ("I0 max", summary["I0_range"]["max"], "kg m^2")]
    print_table(rows, title=f"drake-tail import-robot {args.model} (base {summary['base']})")
    for warning in summary["warnings"]:
        print(f"warning: {warning}")
    print_written(summary["outputs"])
    return 0
