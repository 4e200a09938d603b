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

The user's robot and actuator: every subcommand takes ``--robot FILE.yaml`` and the motor flags
of :func:`~drake_tail.cli.common.add_robot_flags` (``--gear-ratio --rotor-inertia
--motor-stall-torque --motor-free-speed``) and ``--torque-limit``. A robot file maps onto
the spatial template by :meth:`~drake_tail.model.robot.Robot.spatial_params` (body m0, I0 -> Iy;
Ix and Iz from its ``spatial:`` section, else in the default body's proportions; a tail file's
m1, l, I1, r for tail2; a wheels3 file's wheels for wheels3; otherwise its body only) and its
motor drives every actuated joint. ``--plant full`` (every subcommand) flies the robot file's
own model with the appendage attached at the mount beside the template
(:mod:`drake_tail.apps.full_spatial`), the template's body the one the model gives. Design flags
override the file. A tail file's hinge range is checked on tail2's pitch joint and reported
(``hinge_range_exceeded``), not enforced (the spatial commands have no ``--enforce-hinge-range``).

Exit codes: 0 the run finished and passed its checks; 1 it finished but a check failed (``cone``:
a request clipped by the torque limit or the motor's envelope, or the hinge range left;
``maneuver`` and ``reorient``: not ``feasible``, i.e. the attitude missed, a request clipped, the
hinge range left, or the tail2 plan infeasible); 2 bad input; 130/143 interrupted.
"""

import argparse
import math

from drake_tail.cli.common import (
    DURATION_RANGE,
    CliError,
    add_robot_flags,
    check_duration,
    check_output_path,
    error_message,
    figure_suffixes,
    print_json,
    print_table,
    robot_from_args,
)
from drake_tail.cli.inputs import Inputs, degrees, finish, print_robot
from drake_tail.cli.lazy import lazy
from drake_tail.model import bounds
from drake_tail.model.constants import ROLL_TO_PITCH, YAW_TO_PITCH
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.hinge_start import default_q0

jobs = lazy("drake_tail.apps.spatial")
run_full_spatial = lazy("drake_tail.apps.full_spatial", "run_full_spatial")
cone_planner = lazy("drake_tail.analysis.cone_planner")
SUMMARY_UNITS = lazy("drake_tail.drake.spatial_result", "SUMMARY_UNITS")
params_module = lazy("drake_tail.model.params")  # its ParameterError, read at the except clauses
HingeRange = lazy("drake_tail.model.robot_hardware", "HingeRange")
SpatialParams = lazy("drake_tail.model.spatial_params", "SpatialParams")

__all__ = ["parse_rpy", "register", "run_cone", "run_maneuver", "run_reorient"]

_BODY_FLAGS = (("m0", "body mass [kg] (40)"), ("Ix", "body roll inertia [kg m^2] (0.5)"),
               ("Iy", "body pitch inertia [kg m^2] (2.0)"),
               ("Iz", "body yaw inertia [kg m^2] (2.2)"))
_TAIL_FLAGS = (("m1", "tail mass [kg] (0.5)"), ("I1", "tail inertia about its CoM [kg m^2] (0)"),
               ("l", "hinge -> tail CoM [m] (0.5)"), ("r", "hinge behind the body CoM [m] (0.4)"))
_WHEEL_FLAGS = (("Iw", "wheel spin inertia [kg m^2] (0.01)"), ("mw", "wheel mass [kg] (1.0)"))

#: The units the subcommands add to :data:`drake_tail.drake.spatial_result.SUMMARY_UNITS`.
_MORE_UNITS = {"parameters": "SI (kg, m, kg m^2)", "target_rpy": "rad (roll, pitch, yaw)",
               "template": "as the same keys above (the template's run)",
               "template_error": "as the same keys above (full robot minus template)",
               "template_params": "SI (kg, kg m^2, m)", "mount_angle": "rad"}
_FULL_KEYS = ("plant", "legs", "template", "template_error", "template_params", "mount_angle")


def _units() -> dict:
    return {**SUMMARY_UNITS, **_MORE_UNITS}

#: The actuator's fields of every subcommand's output (request and applied torque per actuator,
#: every limit hit, rotor speeds, the gearbox).
_ACTUATOR_KEYS = ("peak_commanded_torques", "peak_torques", "torque_limit", "saturated",
                  "motor_envelope_exceeded", "clipped", "peak_shape_rates", "peak_rotor_speeds",
                  "gear_ratio", "reflected_inertia", "peak_currents", "energy", "motor",
                  "hinge_angle_min", "hinge_angle_max", "q_min", "q_max",
                  "hinge_range_exceeded")

_ROBOT_EPILOG = (
    f"--robot FILE.yaml (a robot file, drake_tail/data/robots/*.yaml): its body gives m0 and Iy "
    f"= I0, with its spatial: section's Ix and Iz (drake-tail import-robot --appendage "
    f"tail2|wheels3 writes the model's), else Ix = {ROLL_TO_PITCH:g} Iy and Iz = "
    f"{YAW_TO_PITCH:g} Iy (the default body's proportions), unless --Ix / --Iz are given; a "
    "tail file gives tail2 its m1, l, I1, r; a wheels3 file (spatial: {appendage: wheels3}) "
    "gives wheels3 its wheels (Iw = m1 rho^2, mw = m1, at spatial.wheel_offset); any other "
    "pairing gives only the body and motor (the appendage keeps its defaults). Its motor "
    "drives every actuated joint (both tail joints, each wheel): gearbox and rotor inertia in "
    "the plant, requests clipped to the motor's envelope. A tail "
    "file's hinge range is checked on tail2's pitch joint (hinge_range_exceeded), not enforced. "
    "Design and motor flags override the file.")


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


def _add_actuator(parser, *, torque_limit: bool = True) -> None:
    """``--robot`` and the motor flags (:func:`~drake_tail.cli.common.add_robot_flags`) and
    ``--torque-limit``."""
    add_robot_flags(parser, hinge_range_flags=False, enforce_flag=False)
    if torque_limit:
        group = parser.add_argument_group("effort limit")
        group.add_argument("--torque-limit", type=float, default=None, metavar="NM",
                           help="effort limit of every actuator [N m], > 0 (default unlimited)")


def _add_plant(parser, appendage: str = "the 2-DOF tail") -> None:
    group = parser.add_argument_group(
        f"the plant (full: the robot file's own model with {appendage} attached)")
    group.add_argument("--plant", choices=("template", "full"), default="template",
                       help="the spatial template (default) or the full multibody robot of "
                            "--robot's model: section beside the template's run")
    group.add_argument("--legs", choices=("pd", "weld"), default="pd",
                       help="full plant: legs held at the flight pose by Drake's implicit PD "
                            "(a discrete plant, 0.1 ms) or welded there (pd)")


def _full(args, robot, params, motor, kind, **inputs):
    """The ``--plant full`` run's summary (None for the template)."""
    if args.plant == "template":
        return None
    if robot is None or robot.model is None:
        raise CliError("--plant full: needs --robot FILE.yaml with a model: section (write one "
                       "with drake-tail import-robot MODEL ... --out FILE.yaml)")
    try:
        return run_full_spatial(kind, robot=robot, params=params, legs=args.legs, motor=motor,
                                torque_limit=args.torque_limit,
                                hinge=_hinge(robot, params.appendage),
                                html=_html_path(args), plot=_plot_path(args), **inputs)
    except params_module.ParameterError as err:
        raise _simulation_error(err) from None
    except cone_planner.PlanningError as err:  # nothing to plan
        raise CliError(f"--rpy-deg: {err}") from None
    except RuntimeError as err:  # e.g. the body-angle law meets D* = 0 (docs/errata.md item 4)
        raise CliError(f"the {kind} failed on the full robot: {err}") from None


def _add_output(parser) -> None:
    group = parser.add_argument_group("output")
    group.add_argument("--json", action="store_true", help="print the results as JSON (SI)")
    group.add_argument("--html", default=None, metavar="FILE.html",
                       help="write a self-contained 3D Meshcat replay")
    group.add_argument("--plot", default=None, metavar="FILE.png",
                       help="write the time histories (body roll-pitch-yaw, joint angles, "
                            "torques, rotor speeds) to a figure")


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
                                      "rest at zero momentum; report the body's net rotation.",
                          epilog=_ROBOT_EPILOG)
    _add_design(cone, tail=True, wheels=False)
    _add_actuator(cone)
    _add_plant(cone)
    group = cone.add_argument_group("loop")
    group.add_argument("--cone-deg", type=float, default=30.0, metavar="A",
                       help="cone half-angle [deg], 0 < A <= 88 (default 30)")
    group.add_argument("--cycles", type=float, default=1.0, metavar="N",
                       help="number of loops, non-zero; negative runs backwards (default 1)")
    group.add_argument("--period", type=float, default=1.0, metavar="T",
                       help="time per loop [s], 0.001 .. 100 (default 1)")
    _add_output(cone)
    cone.set_defaults(func=run_cone)

    maneuver = sub.add_parser("maneuver", help="the planar pitch maneuver (eq. 19) in 3D",
                              description="A rest-to-rest quintic in body pitch by the tail's "
                                          "pitch/yaw body-angle controller (eq. 19 generalized).",
                              epilog=_ROBOT_EPILOG)
    maneuver.add_argument("--appendage", choices=("tail2",), default="tail2",
                          help="appendage (tail2 only)")
    _add_design(maneuver, tail=True, wheels=False)
    _add_actuator(maneuver)
    _add_plant(maneuver)
    group = maneuver.add_argument_group("maneuver")
    group.add_argument("--pitch-deg", type=float, default=10.0, metavar="D",
                       help="body pitch change [deg], nose-up > 0 as the planar theta (about "
                            "the body's -y axis: Drake's roll-pitch-yaw pitch, about +y = left, "
                            "changes by -D) (default 10)")
    group.add_argument("--duration", type=float, default=0.2, metavar="T",
                       help="maneuver time [s], 0.001 .. 100 (default 0.2)")
    group.add_argument("--q0-deg", type=float, default=None, metavar="DEG",
                       help="initial tail pitch angle [deg], -180..180; 0 straight back, 90 "
                            "straight down (default: a tail robot file's flight.q0_deg, else "
                            "+90 for a nose-up --pitch-deg, -90 nose-down; the middle of its "
                            "hinge range if that is outside it)")
    _add_output(maneuver)
    maneuver.set_defaults(func=run_maneuver)

    reorient = sub.add_parser("reorient", help="rest-to-rest reorientation to roll, pitch, yaw",
                              description="Reorient the body from level to --rpy-deg at zero "
                                          "momentum: wheels3 by an SO(3) controller tracking a "
                                          "quintic about a fixed axis, tail2 by planned cone "
                                          "loops.",
                              epilog=_ROBOT_EPILOG)
    reorient.add_argument("--appendage", choices=("wheels3", "tail2"), default="wheels3",
                          help="appendage (default wheels3)")
    _add_design(reorient, tail=True, wheels=True)
    _add_actuator(reorient)
    _add_plant(reorient, "the wheels or the 2-DOF tail")
    group = reorient.add_argument_group("target")
    group.add_argument("--rpy-deg", type=parse_rpy, default=[20.0, 0.0, 0.0], metavar="R,P,Y",
                       help="target roll, pitch, yaw [deg]: Drake's RollPitchYaw of R_WB, R = "
                            "Rz(Y) Ry(P) Rx(R) about the body's x forward, y left, z up, so a "
                            "nose-up pitch is P < 0 (default 20,0,0)")
    group.add_argument("--duration", type=float, default=None, metavar="T",
                       help="maneuver time [s], 0.001 .. 100 (default wheels3 0.5, tail2 1.0)")
    _add_output(reorient)
    reorient.set_defaults(func=run_reorient)


# ----------------------------------------------------------------------------- helpers
def _positive(flag, value, unit=""):
    if value is None or not math.isfinite(value) or value <= 0:
        raise CliError(f"{flag} = {value}: accepted range > 0 {unit}".rstrip())
    return value


def _robot(args):
    """The robot file (or None) with the motor flags applied: ``(robot, motor)``; ``robot`` only
    with ``--robot``, ``motor`` None for an ideal actuator. Bad input raises CliError naming the
    flag (or the file and its dotted key)."""
    for flag in ("gear_ratio", "rotor_inertia", "motor_stall_torque", "motor_free_speed",
                 "torque_limit"):
        value = getattr(args, flag, None)
        if value is not None and not math.isfinite(value):
            raise CliError(f"--{flag.replace('_', '-')} = {value}: must be a finite number")
    if args.torque_limit is not None:
        _positive("--torque-limit", args.torque_limit, "N m")
    actuator_flags = argparse.Namespace(
        robot=args.robot, appendage=None, gear_ratio=args.gear_ratio,
        rotor_inertia=args.rotor_inertia, motor_stall_torque=args.motor_stall_torque,
        motor_free_speed=args.motor_free_speed, enforce_hinge_range=None)
    robot = robot_from_args(actuator_flags)  # the design flags are applied by _params
    motor = None if robot is None else robot.motor_model()
    return (robot if args.robot is not None else None), motor


def _hinge(robot, appendage):
    """The robot file's hinge range for tail2's pitch joint (checked, not enforced), or None (no
    file, a wheel file, or wheels3)."""
    if robot is None or appendage != "tail2" or robot.appendage.type != "tail":
        return None
    hinge = robot.hinge_range()
    return HingeRange(q_min=hinge.q_min, q_max=hinge.q_max) if hinge.limited else None


def _check_plausible(params: SpatialParams) -> SpatialParams:
    """Refuse a design outside the plausibility bounds (:func:`drake_tail.model.bounds.
    check_spatial`: every field, the appendage's mass and inertia ratios), naming the flag and
    the accepted range."""
    try:
        return bounds.check_spatial(params)
    except DrakeTailError as err:
        raise CliError(error_message(err)) from None


def _params(args, appendage, robot=None):
    """The design: the robot file's mapped onto ``appendage``
    (:meth:`~drake_tail.model.robot.Robot.spatial_params`) or the defaults, with every
    given design flag overriding it; refused when implausible (:func:`_check_plausible`)."""
    values = {}
    for name in ("m0", "Ix", "Iy", "Iz", "m1", "I1", "l", "r", "Iw", "mw"):
        value = getattr(args, name, None)
        if value is not None:
            values[name] = value
    try:
        if robot is not None:
            params = robot.spatial_params(appendage, **values)
        else:
            params = SpatialParams(appendage=appendage, **values)
    except params_module.ParameterError as err:
        raise _simulation_error(err) from None
    return _check_plausible(params)


def _html_path(args):
    return None if args.html is None else check_output_path("--html", args.html,
                                                            {"html", "htm"})


def _plot_path(args):
    return None if args.plot is None else check_output_path("--plot", args.plot,
                                                            figure_suffixes())


def _fields(summary, keys):
    """``keys`` of ``summary`` followed by the actuator's fields (:data:`_ACTUATOR_KEYS`)."""
    keys = list(keys) + [k for k in _ACTUATOR_KEYS if k not in keys]
    return {k: summary[k] for k in keys if k in summary}


_SPATIAL_UNITS = {"m0": "kg", "Ix": "kg m^2", "Iy": "kg m^2", "Iz": "kg m^2", "m1": "kg",
                  "I1": "kg m^2", "l": "m", "r": "m", "Iw": "kg m^2", "mw": "kg"}


def _inputs(args, params, robot, motor, entries=()) -> Inputs:
    """The run's inputs: the design (a flag, the robot file's mapping or the default), the
    motor, the torque limit and ``entries`` ``(name, value, unit, default)`` of the command
    (``"flag"`` when the value differs from ``default``)."""
    inputs = Inputs(args)
    default = {"maneuver": "tail2", "reorient": "wheels3"}.get(args.spatial_command)
    inputs.add("appendage", params.appendage, "", "flag" if getattr(args, "appendage", None)
               not in (None, default) else "default")
    from_file = set() if robot is None else {"m0", "Ix", "Iy", "Iz"}
    if robot is not None and params.appendage == "tail2" and robot.appendage.type == "tail":
        from_file |= {"m1", "I1", "l", "r"}
    wheels_file = (robot is not None and robot.spatial is not None
                   and robot.spatial.appendage == "wheels3")
    if params.appendage == "wheels3" and wheels_file:
        from_file |= {"Iw", "mw"}
    names = ("m0", "Ix", "Iy", "Iz") + (("m1", "I1", "l", "r") if params.appendage == "tail2"
                                        else ("Iw", "mw"))
    for name in names:
        source = ("flag" if getattr(args, name, None) is not None else
                  "robot file" if name in from_file else "default")
        inputs.add(name, float(getattr(params, name)), _SPATIAL_UNITS[name], source)
    if params.appendage == "wheels3":
        inputs.add("wheel_offset", list(params.wheel_offset), "m",
                   "robot file" if wheels_file else "default")
    inputs.motor(motor, args, robot=robot)
    inputs.add("torque_limit", getattr(args, "torque_limit", None), "N m",
               "flag" if getattr(args, "torque_limit", None) is not None else "default")
    for name, value, unit, default in entries:
        inputs.add(name, value, unit, "flag" if value != default else "default")
    plant = getattr(args, "plant", "template")
    inputs.add("plant", plant, "", "flag" if plant != "template" else "default")
    if plant == "full":
        inputs.add("legs", args.legs, "", "flag" if args.legs != "pd" else "default")
    return inputs


def _full_inputs(inputs: Inputs, summary: "dict | None") -> None:
    """The full run's own inputs (the model, base, mount, flight pose, leg gains) into
    ``inputs``."""
    for name, entry in ((summary or {}).get("inputs") or {}).items():
        if inputs.source(name) is None:
            inputs.add(name, entry["value"], entry["unit"], entry["source"])


def _print(args, title, fields, params, outputs, extra=None, *, inputs=None, failed=False,
           robot=None):
    extra = {"robot": args.robot, **(extra or {})}
    status = 1 if failed else 0
    command = f"spatial {args.spatial_command}"
    planar = None if robot is None else robot.params()  # the file's plausibility warnings
    if args.json:
        out = dict(fields)
        out["parameters"] = params.as_dict()
        out.update(extra)
        out["outputs"] = outputs
        out["units"] = {k: v for k, v in _units().items() if k in out}
        print_json(finish(command, out, inputs or Inputs(args), params=planar))
        return status
    finish(command, None, inputs or Inputs(args), params=planar)
    print_robot(args)
    rows = []
    for key, value in fields.items():
        if isinstance(value, list):
            value = ", ".join(f"{v:.6g}" for v in value)
        elif isinstance(value, bool):
            value = "yes" if value else "no"
        elif isinstance(value, dict):
            value = ", ".join(
                f"{k} ({', '.join(f'{x:g}' for x in v)})" if isinstance(v, list) else f"{k} {v:g}"
                for k, v in value.items() if v is not None)
        elif value is None:
            value = "-"
        unit = _units().get(key, "").split(" (")[0]
        rows.append((key, value, "" if unit == "1" or key == "motor" else unit))
    print_table(rows, title=title)
    if fields.get("motor_envelope_exceeded") and fields.get("motor") is not None:
        print("MOTOR ENVELOPE EXCEEDED: the torque asked for was clipped to the motor's line")
    if fields.get("saturated"):
        print(f"TORQUE LIMIT HIT: the torque asked for was clamped to {args.torque_limit:g} N m")
    if fields.get("hinge_range_exceeded"):
        print(f"HINGE RANGE EXCEEDED: the tail's pitch joint went "
              f"{math.degrees(fields['hinge_angle_min']):.4g} .. "
              f"{math.degrees(fields['hinge_angle_max']):.4g} deg")
    if failed:
        print("CHECK FAILED: " + (f"not feasible ({extra['plan']['message']})"
                                  if "plan" in extra and not extra["plan"]["feasible"]
                                  else "see feasible, clipped and hinge_range_exceeded above"))
    for path in (outputs["html"], outputs.get("plot")):
        if path is not None:
            print(f"wrote {path}")
    return status


def _simulation_error(err):
    """The error in flag terms (:data:`~drake_tail.cli.common.FLAGS`); the spatial library names
    the input at the start of its message where it sets no ``field``."""
    field = err.field or str(err).split(" ", 1)[0]
    return CliError(error_message(DrakeTailError(str(err), field=field)))


# ----------------------------------------------------------------------------- commands
def run_cone(args) -> int:
    try:
        bounds.check("cone_angle", args.cone_deg, name="--cone-deg", degrees=True)
    except DrakeTailError as err:
        raise CliError(str(err)) from None
    if not math.isfinite(args.cycles) or args.cycles == 0:
        raise CliError(f"--cycles = {args.cycles:g}: accepted: a finite non-zero number of loops")
    check_duration("--period", args.period)
    total, (low, high) = abs(args.cycles) * args.period, DURATION_RANGE
    if not low <= total <= high:
        raise CliError(f"--cycles = {args.cycles:g}: {abs(args.cycles):g} loops of "
                       f"{args.period:g} s last {total:g} s; accepted total {low:g} .. "
                       f"{high:g} s")
    robot, motor = _robot(args)
    params = _params(args, "tail2", robot)
    html, plot = _html_path(args), _plot_path(args)
    full = _full(args, robot, params, motor, "cone", cone_angle=math.radians(args.cone_deg),
                 cycles=args.cycles, period=args.period)
    try:
        s = full or jobs.run_cone(params=params, cone_angle=math.radians(args.cone_deg),
                          cycles=args.cycles, period=args.period, motor=motor,
                          torque_limit=args.torque_limit, hinge=_hinge(robot, "tail2"),
                          html=html, plot=plot)
    except params_module.ParameterError as err:
        raise _simulation_error(err) from None
    fields = _fields(s, ("net_rotation_vector", "net_rotation_deg", "momentum_drift",
                         "peak_torques", "peak_shape_rates", "final_tail_direction_error",
                         "cone_angle", "cycles", "period", "simulated_time", "wall_time")
                     + (_FULL_KEYS if full else ()))
    title = (f"spatial cone: a = {args.cone_deg:g} deg, {args.cycles:g} loop(s) of "
             f"{args.period:g} s, zero momentum{' (full robot)' if full else ''}")
    inputs = _inputs(args, params, robot, motor, (
        ("cone_deg", args.cone_deg, "deg", 30.0), ("cycles", args.cycles, "", 1.0),
        ("period", args.period, "s", 1.0)))
    _full_inputs(inputs, full)
    failed = bool(s.get("clipped") or s.get("hinge_range_exceeded"))
    if failed:
        fields.setdefault("clipped", s.get("clipped"))
    extra = {"warnings": s["warnings"]} if full else None
    return _print(args, title, fields, params, s["outputs"], extra, inputs=inputs,
                  failed=failed, robot=robot)


def run_maneuver(args) -> int:
    if not math.isfinite(args.pitch_deg) or abs(args.pitch_deg) >= 90:
        raise CliError(f"--pitch-deg = {args.pitch_deg:g}: accepted range -90 < D < 90 deg")
    check_duration("--duration", args.duration)
    if args.q0_deg is not None and (not math.isfinite(args.q0_deg) or abs(args.q0_deg) > 180):
        raise CliError(f"--q0-deg = {args.q0_deg:g}: accepted range -180..180 deg")
    robot, motor = _robot(args)
    params = _params(args, "tail2", robot)
    q0_source = "flag"
    if args.q0_deg is None:
        hinge = _hinge(robot, "tail2") or HingeRange()
        tail_file = robot is not None and robot.appendage.type == "tail"
        spec = robot.flight if tail_file else None
        q0_source = "robot file" if spec is not None and spec.q0_deg is not None else "default"
        rotation = math.radians(args.pitch_deg)
        args.q0_deg = degrees(robot.default_q0(rotation) if tail_file else
                              default_q0("tail", rotation, hinge.q_min, hinge.q_max))
    html, plot = _html_path(args), _plot_path(args)
    full = _full(args, robot, params, motor, "maneuver", pitch=math.radians(args.pitch_deg),
                 duration=args.duration, q0=math.radians(args.q0_deg))
    try:
        s = full or jobs.run_spatial_maneuver(params=params, pitch=math.radians(args.pitch_deg),
                                      duration=args.duration, q0=math.radians(args.q0_deg),
                                      motor=motor, torque_limit=args.torque_limit,
                                      hinge=_hinge(robot, "tail2"), html=html,
                                      plot=plot)
    except params_module.ParameterError as err:
        raise _simulation_error(err) from None
    except RuntimeError as err:  # e.g. the body-angle law meets D* = 0 (docs/errata.md item 4)
        raise CliError(f"the maneuver failed: {err}") from None
    fields = _fields(s, ("peak_torque", "peak_torques", "peak_hinge_rate",
                         "final_attitude_error", "feasible", "momentum_drift", "pitch",
                         "duration", "q0", "simulated_time", "wall_time")
                     + (_FULL_KEYS if full else ()))
    title = (f"spatial maneuver: tail2, pitch {args.pitch_deg:g} deg in {args.duration:g} s, "
             f"q0 = {args.q0_deg:g} deg{' (full robot)' if full else ''}")
    inputs = _inputs(args, params, robot, motor, (
        ("pitch_deg", args.pitch_deg, "deg", 10.0), ("duration", args.duration, "s", 0.2)))
    inputs.add("q0_deg", args.q0_deg, "deg", q0_source)
    _full_inputs(inputs, full)
    extra = {"warnings": s["warnings"]} if full else None
    return _print(args, title, fields, params, s["outputs"], extra, inputs=inputs,
                  failed=not s["feasible"], robot=robot)


def run_reorient(args) -> int:
    duration = args.duration
    if duration is None:
        duration = 0.5 if args.appendage == "wheels3" else 1.0
    check_duration("--duration", duration)
    for flag in ("m1", "I1", "l", "r") if args.appendage == "wheels3" else ("Iw", "mw"):
        if getattr(args, flag, None) is not None:
            raise CliError(f"--{flag}: not a parameter of --appendage {args.appendage}")
    robot, motor = _robot(args)
    params = _params(args, args.appendage, robot)
    rpy = [math.radians(v) for v in args.rpy_deg]
    bound = bounds.BOUNDS["rpy"]  # the bounds table's, in the flag's degrees
    if not all(bound.contains(v) for v in rpy):
        raise CliError(f"--rpy-deg {','.join(f'{v:g}' for v in args.rpy_deg)}: accepted range "
                       f"{math.degrees(bound.low):g} .. {math.degrees(bound.high):g} deg each "
                       f"({bound.why})")
    html, plot = _html_path(args), _plot_path(args)
    full = _full(args, robot, params, motor, "reorient", target=rpy, duration=duration)
    try:
        s = full or jobs.run_reorientation(params=params, target=rpy, duration=duration,
                                           torque_limit=args.torque_limit, motor=motor,
                                           hinge=_hinge(robot, args.appendage), html=html,
                                           plot=plot)
    except params_module.ParameterError as err:
        raise _simulation_error(err) from None
    except cone_planner.PlanningError as err:  # nothing to plan
        raise CliError(f"--rpy-deg: {err}") from None
    extra = {"target_rpy": rpy}
    if args.appendage == "tail2":
        extra["plan"] = s["plan"]
    keys = ["final_attitude_error", "peak_torques", "feasible", "momentum_drift",
            "simulated_time", "wall_time"]
    if args.appendage == "tail2":
        keys.insert(3, "final_tail_direction_error")
    fields = _fields(s, keys + (list(_FULL_KEYS) if full else []))
    title = (f"spatial reorient: {args.appendage} to roll, pitch, yaw = "
             f"{', '.join(f'{v:g}' for v in args.rpy_deg)} deg in {duration:g} s"
             f"{' (full robot)' if full else ''}")
    if args.appendage == "tail2" and not extra["plan"]["feasible"]:
        title += f" ({extra['plan']['message']})"
    inputs = _inputs(args, params, robot, motor, (
        ("rpy_deg", list(args.rpy_deg), "deg (roll, pitch, yaw)", [20.0, 0.0, 0.0]),))
    inputs.add("duration", duration, "s", "flag" if args.duration is not None else "default")
    _full_inputs(inputs, full)
    if full:
        extra["warnings"] = s["warnings"]
    failed = not s["feasible"] or ("plan" in extra and not extra["plan"]["feasible"])
    return _print(args, title, fields, params, s["outputs"], extra, inputs=inputs,
                  failed=failed, robot=robot)
