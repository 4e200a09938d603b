"""``drake-tail spatial``: the body in 3D with a 2-DOF tail or three reaction wheels.

Subcommands (each with ``--json`` and ``--html FILE``):

* ``cone`` - the tail's direction loops ``--cycles`` times around a cone of half-angle
  ``--cone-deg`` at zero momentum; reports the body's net rotation (the geometric phase).
* ``maneuver`` - the planar body-angle maneuver (eq. 19) on the 3D plant: pitch only.
* ``reorient`` - rest-to-rest reorientation to ``--rpy-deg R,P,Y``: wheels3 on SO(3), or tail2
  by planned cone loops at zero momentum.

Design flags omitted take the defaults of :class:`~drake_tail.model.spatial_params.SpatialParams`
(the paper's 40 kg body, Iy = 2 kg m^2, Ix = 0.5, Iz = 2.2 kg m^2; the paper's tail). Each
subcommand's run and replay is a function of :mod:`drake_tail.apps.spatial`.
"""

import argparse
import math

from drake_tail.analysis.cone_planner import PlanningError
from drake_tail.apps import spatial as jobs
from drake_tail.cli.common import (
    CliError,
    check_output_path,
    error_message,
    print_json,
    print_table,
)
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import ParameterError
from drake_tail.model.spatial_params import SpatialParams

__all__ = ["parse_rpy", "register", "run_cone", "run_maneuver", "run_reorient"]

_BODY_FLAGS = (("m0", "body mass [kg] (40)"), ("Ix", "body roll inertia [kg m^2] (0.5)"),
               ("Iy", "body pitch inertia [kg m^2] (2.0)"),
               ("Iz", "body yaw inertia [kg m^2] (2.2)"))
_TAIL_FLAGS = (("m1", "tail mass [kg] (0.5)"), ("I1", "tail inertia about its CoM [kg m^2] (0)"),
               ("l", "hinge -> tail CoM [m] (0.5)"), ("r", "hinge behind the body CoM [m] (0.4)"))
_WHEEL_FLAGS = (("Iw", "wheel spin inertia [kg m^2] (0.01)"), ("mw", "wheel mass [kg] (1.0)"))

_UNITS = {
    "net_rotation_vector": "rad (rotation vector of R_WB(end) R_WB(0)^T, world frame)",
    "net_rotation_deg": "deg", "momentum_drift": "kg m^2/s", "initial_momentum": "kg m^2/s",
    "peak_torque": "N m", "peak_torques": "N m (per actuator)", "peak_hinge_rate": "rad/s",
    "peak_shape_rates": "rad/s (per joint)", "final_attitude_error": "rad",
    "final_tail_direction_error": "rad", "simulated_time": "s", "wall_time": "s",
    "cone_angle": "rad", "period": "s", "duration": "s", "pitch": "rad", "yaw": "rad",
    "q0": "rad", "tilt_pitch": "rad", "tilt_yaw": "rad", "rotation_angle": "rad",
    "torque_limit": "N m", "cycles": "loops", "parameters": "SI (kg, m, kg m^2)",
}


def parse_rpy(text: str):
    """``R,P,Y`` in degrees -> three floats (argparse type)."""
    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(
            f"{text!r}: give three finite angles in degrees, roll,pitch,yaw (e.g. 20,0,0)")
    return values


def _add_design(parser, *, tail: bool, wheels: bool) -> None:
    group = parser.add_argument_group("design (defaults when omitted)")
    flags = _BODY_FLAGS + (_TAIL_FLAGS if tail else ()) + (_WHEEL_FLAGS if wheels else ())
    for name, text in flags:
        group.add_argument(f"--{name}", type=float, default=None, help=text)


def _add_output(parser) -> None:
    group = parser.add_argument_group("output")
    group.add_argument("--json", action="store_true", help="print the results as JSON (SI)")
    group.add_argument("--html", default=None, metavar="FILE.html",
                       help="write a self-contained 3D Meshcat replay")


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "spatial", help="the body in 3D: 2-DOF tail cone loops, pitch maneuver, reorientation",
        description="The body in 3D with a 2-DOF tail (tail2) or three reaction wheels "
                    "(wheels3) on Drake's MultibodyPlant; the falling cat's geometric phase.")
    sub = parser.add_subparsers(dest="spatial_command", metavar="SUBCOMMAND")
    parser.set_defaults(func=lambda args: (parser.print_help(), 0)[1])

    cone = sub.add_parser("cone", help="tail loops around a cone at zero momentum",
                          description="Drive the tail's direction around the cone "
                                      "u = (-cos a, -sin a sin phi, -sin a cos phi) N times from "
                                      "rest at zero momentum; report the body's net rotation.")
    _add_design(cone, tail=True, wheels=False)
    group = cone.add_argument_group("loop")
    group.add_argument("--cone-deg", type=float, default=30.0, metavar="A",
                       help="cone half-angle [deg], 0 < A <= 88 (default 30)")
    group.add_argument("--cycles", type=float, default=1.0, metavar="N",
                       help="number of loops, non-zero; negative runs backwards (default 1)")
    group.add_argument("--period", type=float, default=1.0, metavar="T",
                       help="time per loop [s], > 0 (default 1)")
    _add_output(cone)
    cone.set_defaults(func=run_cone)

    maneuver = sub.add_parser("maneuver", help="the planar pitch maneuver (eq. 19) in 3D",
                              description="A rest-to-rest quintic in body pitch by the tail's "
                                          "pitch/yaw body-angle controller (eq. 19 generalized).")
    maneuver.add_argument("--appendage", choices=("tail2",), default="tail2",
                          help="appendage (tail2 only)")
    _add_design(maneuver, tail=True, wheels=False)
    group = maneuver.add_argument_group("maneuver")
    group.add_argument("--pitch-deg", type=float, default=10.0, metavar="D",
                       help="body pitch change [deg], nose-up > 0 (default 10)")
    group.add_argument("--duration", type=float, default=0.2, metavar="T",
                       help="maneuver time [s], > 0 (default 0.2)")
    group.add_argument("--q0-deg", type=float, default=90.0, metavar="DEG",
                       help="initial tail pitch angle [deg], -180..180; 0 straight back, 90 "
                            "straight down (default 90)")
    _add_output(maneuver)
    maneuver.set_defaults(func=run_maneuver)

    reorient = sub.add_parser("reorient", help="rest-to-rest reorientation to roll, pitch, yaw",
                              description="Reorient the body from level to --rpy-deg at zero "
                                          "momentum: wheels3 by an SO(3) controller tracking a "
                                          "quintic about a fixed axis, tail2 by planned cone "
                                          "loops.")
    reorient.add_argument("--appendage", choices=("wheels3", "tail2"), default="wheels3",
                          help="appendage (default wheels3)")
    _add_design(reorient, tail=True, wheels=True)
    group = reorient.add_argument_group("target")
    group.add_argument("--rpy-deg", type=parse_rpy, default=[20.0, 0.0, 0.0], metavar="R,P,Y",
                       help="target roll, pitch, yaw [deg] (R = Rz Ry Rx; default 20,0,0)")
    group.add_argument("--duration", type=float, default=None, metavar="T",
                       help="maneuver time [s], > 0 (default wheels3 0.5, tail2 1.0)")
    group.add_argument("--torque-limit", type=float, default=None, metavar="NM",
                       help="effort limit of every actuator [N m], > 0 (default unlimited)")
    _add_output(reorient)
    reorient.set_defaults(func=run_reorient)


# ----------------------------------------------------------------------------- helpers
def _positive(flag, value, unit=""):
    if value is None or not math.isfinite(value) or value <= 0:
        raise CliError(f"{flag} = {value}: accepted range > 0 {unit}".rstrip())
    return value


def _params(args, appendage):
    values = {}
    for name in ("m0", "Ix", "Iy", "Iz", "m1", "I1", "l", "r", "Iw", "mw"):
        value = getattr(args, name, None)
        if value is not None:
            values[name] = value
    try:
        return SpatialParams(appendage=appendage, **values)
    except ParameterError as err:
        raise _simulation_error(err) from None


def _html_path(args):
    return None if args.html is None else check_output_path("--html", args.html,
                                                            {"html", "htm"})


def _print(args, title, fields, params, outputs, extra=None):
    if args.json:
        out = dict(fields)
        out["parameters"] = params.as_dict()
        out.update(extra or {})
        out["outputs"] = outputs
        out["units"] = {k: v for k, v in _UNITS.items() if k in out}
        print_json(out)
        return 0
    rows = []
    for key, value in fields.items():
        if isinstance(value, list):
            value = ", ".join(f"{v:.6g}" for v in value)
        elif isinstance(value, bool):
            value = "yes" if value else "no"
        rows.append((key, value, _UNITS.get(key, "").split(" (")[0]))
    print_table(rows, title=title)
    if outputs["html"] is not None:
        print(f"wrote {outputs['html']}")
    return 0


def _simulation_error(err):
    """The error in flag terms (:data:`~drake_tail.cli.common.FLAGS`); the spatial library names
    the input at the start of its message where it sets no ``field``."""
    field = err.field or str(err).split(" ", 1)[0]
    return CliError(error_message(DrakeTailError(str(err), field=field)))


# ----------------------------------------------------------------------------- commands
def run_cone(args) -> int:
    if not (math.isfinite(args.cone_deg) and 0 < args.cone_deg <= 88):
        raise CliError(f"--cone-deg = {args.cone_deg:g}: accepted range 0 < A <= 88 deg "
                       "(the tail must stay off the gimbal singularity at 90 deg)")
    if not math.isfinite(args.cycles) or args.cycles == 0:
        raise CliError(f"--cycles = {args.cycles:g}: accepted: a finite non-zero number of loops")
    _positive("--period", args.period, "s")
    params = _params(args, "tail2")
    html = _html_path(args)
    try:
        s = jobs.run_cone(params=params, cone_angle=math.radians(args.cone_deg),
                          cycles=args.cycles, period=args.period, html=html)
    except ParameterError as err:
        raise _simulation_error(err) from None
    fields = {k: s[k] for k in ("net_rotation_vector", "net_rotation_deg", "momentum_drift",
                                "peak_torques", "peak_shape_rates",
                                "final_tail_direction_error", "cone_angle", "cycles", "period",
                                "simulated_time", "wall_time")}
    title = (f"spatial cone: a = {args.cone_deg:g} deg, {args.cycles:g} loop(s) of "
             f"{args.period:g} s, zero momentum")
    return _print(args, title, fields, params, s["outputs"])


def run_maneuver(args) -> int:
    if not math.isfinite(args.pitch_deg) or abs(args.pitch_deg) >= 90:
        raise CliError(f"--pitch-deg = {args.pitch_deg:g}: accepted range -90 < D < 90 deg")
    _positive("--duration", args.duration, "s")
    if not math.isfinite(args.q0_deg) or abs(args.q0_deg) > 180:
        raise CliError(f"--q0-deg = {args.q0_deg:g}: accepted range -180..180 deg")
    params = _params(args, "tail2")
    html = _html_path(args)
    try:
        s = jobs.run_spatial_maneuver(params=params, pitch=math.radians(args.pitch_deg),
                                      duration=args.duration, q0=math.radians(args.q0_deg),
                                      html=html)
    except ParameterError as err:
        raise _simulation_error(err) from None
    except RuntimeError as err:  # e.g. the body-angle law meets D* = 0 (docs/errata.md item 4)
        raise CliError(f"the maneuver failed: {err}") from None
    fields = {k: s[k] for k in ("peak_torque", "peak_torques", "peak_hinge_rate",
                                "final_attitude_error", "momentum_drift", "pitch", "duration",
                                "q0", "simulated_time", "wall_time")}
    title = (f"spatial maneuver: tail2, pitch {args.pitch_deg:g} deg in {args.duration:g} s, "
             f"q0 = {args.q0_deg:g} deg")
    return _print(args, title, fields, params, s["outputs"])


def run_reorient(args) -> int:
    duration = args.duration
    if duration is None:
        duration = 0.5 if args.appendage == "wheels3" else 1.0
    _positive("--duration", duration, "s")
    if args.torque_limit is not None:
        _positive("--torque-limit", args.torque_limit, "N m")
    for flag in ("m1", "I1", "l", "r") if args.appendage == "wheels3" else ("Iw", "mw"):
        if getattr(args, flag, None) is not None:
            raise CliError(f"--{flag}: not a parameter of --appendage {args.appendage}")
    params = _params(args, args.appendage)
    rpy = [math.radians(v) for v in args.rpy_deg]
    html = _html_path(args)
    try:
        s = jobs.run_reorientation(params=params, target=rpy, duration=duration,
                                   torque_limit=args.torque_limit, html=html)
    except ParameterError as err:
        raise _simulation_error(err) from None
    except PlanningError as err:  # nothing to plan
        raise CliError(f"--rpy-deg: {err}") from None
    extra = {"target_rpy": rpy}
    if args.appendage == "tail2":
        extra["plan"] = s["plan"]
    keys = ["final_attitude_error", "peak_torques", "feasible", "momentum_drift",
            "simulated_time", "wall_time"]
    if args.appendage == "tail2":
        keys.insert(3, "final_tail_direction_error")
    fields = {k: s[k] for k in keys}
    title = (f"spatial reorient: {args.appendage} to roll, pitch, yaw = "
             f"{', '.join(f'{v:g}' for v in args.rpy_deg)} deg in {duration:g} s")
    if args.appendage == "tail2" and not extra["plan"]["feasible"]:
        title += f" ({extra['plan']['message']})"
    return _print(args, title, fields, params, s["outputs"], extra)
