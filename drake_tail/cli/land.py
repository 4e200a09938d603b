"""``drake-tail land``: one landing of the planar quadruped on Drake's SAP contact
(:func:`drake_tail.apps.land.run_land`)."""

import argparse
import dataclasses

from drake_tail.cli.common import (
    CliError,
    add_liftoff_flags,
    add_output_flags,
    add_robot_flags,
    finite,
    liftoff_fields,
    output_paths,
    robot_from_args,
)
from drake_tail.cli.inputs import Inputs, liftoff_from_robot, record_liftoff
from drake_tail.cli.land_full import (
    add_full_plant_flags,
    check_plant_flags,
    report_landing,
    run_full,
)
from drake_tail.cli.lazy import lazy
from drake_tail.model import bounds
from drake_tail.model.constants import (
    APPENDAGE_MODES,
    CONTACT_MODELS,
    DEFAULT_MU,
    DEFAULT_TIME_STEP,
    LEG_POLICIES,
    STANCE_POLICIES,
)
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.hinge_start import LANDING_Q0_RULE

run_land = lazy("drake_tail.apps.land", "run_land")
landing_flight_fields = lazy("drake_tail.apps.land", "landing_flight_fields")
ContactSettings = lazy("drake_tail.drake.legged.plant", "ContactSettings")
LandingScenario = lazy("drake_tail.drake.legged.scenario", "LandingScenario")
default_plant_config = lazy("drake_tail.drake.legged.scenario", "default_plant_config")
shipped_robot = lazy("drake_tail.io.robot_file", "shipped_robot")
landing_start = lazy("drake_tail.drake.legged.landing", "landing_start")
FlightScenario = lazy("drake_tail.drake.flight_scenario", "FlightScenario")

__all__ = ["add_landing_flags", "landing_q0_help", "landing_scenario", "landing_robot",
           "landing_fields", "resolved_liftoff", "register", "run"]

DESCRIPTION = """\
Fly and land the planar quadruped (the body, a front and a hind leg with hip and knee, the tail or
wheel at the rear): the flight on a continuous plant (error-controlled, the angular momentum
conserved) to the first contact, then Drake's discrete plant with SAP contact. The legs move from
the flight pose to the landing pose under the plant's PD; the appendage's body-angle controller
of the flight phase runs until the first contact, then the stance policy holds the hinge (hold)
or keeps stabilizing the pitch (stabilize). The landing
succeeds with no body or appendage strike, no bounce, the pitch and pitch rate within tolerance
0.5 s after the first contact, the body above half its standing height, no foot slip, foot forces
and leg torques within their limits.

With --robot the robot file's legs (or light default legs) and no default from the paper's
cheetah: the body leaves at rest (--body-rate 0) for a 0.3 s flight unless flags say otherwise.
Without --robot: the paper's tail on default legs, the extended phase's -3.05 rad/s for 0.08 s.
--appendage none keeps the appendage's mass as a lump on the hinge (the comparison "legs alone").

--plant full (with a robot file with a model: section) lands the robot's own model in 3D: its
feet, its joints under the plant's PD from the flight pose to the landing pose, the trunk's pitch
and roll judged by the same verdict (docs/landing.md).

Exit codes: 0 the robot landed, 1 the landing failed (failure_causes names why), 2 bad input."""


def add_landing_flags(parser) -> None:
    """The landing's settings: contact, time step, settle time, leg policy."""
    group = parser.add_argument_group("landing")
    group.add_argument("--mu", type=float, default=None,
                       help=f"ground friction coefficient (default {DEFAULT_MU:g})")
    group.add_argument("--time-step", type=float, default=None, metavar="S",
                       help=f"the discrete plant's step [s] (default {DEFAULT_TIME_STEP:g})")
    group.add_argument("--contact-model", choices=CONTACT_MODELS, default=None,
                       help="point contact (default) or hydroelastic with point fallback")
    group.add_argument("--settle-time", type=float, default=None, metavar="S",
                       help="verdict time after the first contact [s] (default 0.5)")
    group.add_argument("--leg-policy", choices=LEG_POLICIES, default=None,
                       help="legs hold the landing pose in the body frame (body, default) or "
                            "turn the hips by the measured pitch (world)")
    group.add_argument("--stance-policy", choices=STANCE_POLICIES, default=None,
                       help="after the first contact: hold the hinge at its contact angle "
                            "(hold, default) or keep the flight's pitch controller stabilizing "
                            "the body pitch at the touchdown target (stabilize)")


def landing_q0_help(parser) -> None:
    """Say the landing's q0 rule in the ``--q0-deg`` help (the flight commands' rule with the
    landing's clause, :data:`~drake_tail.model.hinge_start.LANDING_Q0_RULE`)."""
    for action in parser._actions:
        if action.dest == "q0_deg":
            action.help = ("lift-off hinge angle [deg] (default: the robot file's "
                           f"flight.q0_deg, else {LANDING_Q0_RULE})")


def _bounded(field: str, value: float, flag: str) -> float:
    """``value`` within :data:`~drake_tail.model.bounds.BOUNDS` ``[field]``, else a CliError
    naming ``flag`` and the accepted range."""
    try:
        return bounds.check(field, value, name=flag)
    except DrakeTailError as err:
        raise CliError(str(err)) from None


def landing_scenario(args) -> "tuple[LandingScenario, set]":
    """The :class:`LandingScenario` of the flags and the names they set."""
    given = set()
    config = default_plant_config()
    contact = ContactSettings()
    changes = {}
    if args.mu is not None:
        contact.mu = _bounded("mu", args.mu, "--mu")
        given.add("mu")
    if args.time_step is not None:
        config.time_step = _bounded("time_step", args.time_step, "--time-step")
        given.add("time_step")
    if args.contact_model is not None:
        config.contact_model = args.contact_model
        given.add("contact_model")
    if args.settle_time is not None:
        changes["settle_time"] = _bounded("landing_settle_time", args.settle_time,
                                          "--settle-time")
        given.add("settle_time")
    if args.leg_policy is not None:
        changes["leg_policy"] = args.leg_policy
        given.add("leg_policy")
    if args.stance_policy is not None:
        changes["stance_policy"] = args.stance_policy
        given.add("stance_policy")
    return LandingScenario(plant=config, contact=contact, **changes), given


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "land", help="fly and land the planar quadruped on Drake's SAP contact",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--appendage", choices=APPENDAGE_MODES, default=None,
                        help="the robot's appendage (default) or none (its mass a lump)")
    group = parser.add_argument_group("lift-off and flight")
    add_liftoff_flags(group)
    group.add_argument("--rate-error", type=float, default=None, metavar="RAD_S",
                       help="lift-off pitch-rate error [rad/s]: the body leaves at the planned "
                            "rate plus this (0)")
    group.add_argument("--noise", type=float, default=None,
                       help="std of the angle measurement noise [rad] (0)")
    group.add_argument("--seed", type=int, default=None, help="noise seed (0)")
    add_landing_flags(parser)
    add_full_plant_flags(parser)
    add_robot_flags(parser, hinge_range_flags=False)
    landing_q0_help(parser)
    add_output_flags(parser, json_help="print the summary as JSON",
                     plot_help="write a figure: pitch, body height, foot forces, leg torques, "
                               "hinge",
                     html_help="write a self-contained Meshcat replay with the ground and the "
                               "contact forces")
    parser.set_defaults(func=run)


def landing_robot(args) -> tuple:
    """``(robot, from_file)``: the robot of the flags and whether a robot file was given:
    ``--robot``'s with every flag over it, else the shipped paper tail (its hinge range, default
    legs) with the actuator flags (``--gear-ratio`` and the motor's) over it."""
    # --appendage none is the landing's comparison, not a design's appendage type
    flags = (argparse.Namespace(**{**vars(args), "appendage": None})
             if getattr(args, "appendage", None) == "none" else args)
    robot = robot_from_args(flags)
    paper = shipped_robot("paper_tail")
    if args.robot is not None:
        return robot, True
    if robot is None:
        return paper, False
    return dataclasses.replace(paper, motor=robot.motor), False


def landing_fields(args, robot, robot_given: bool) -> "tuple[dict, dict]":
    """The lift-off fields of a landing and their sources (:func:`liftoff_from_robot`): the
    flags, else the robot file's ``flight:`` section, else (with a robot file) a body leaving
    at rest for :data:`~drake_tail.apps.land.DEFAULT_FLIGHT_TIME`; without one the paper's
    extended phase. A hinge angle not given follows the landing's rule
    (:data:`~drake_tail.model.hinge_start.LANDING_Q0_RULE`; ``inputs.q0_deg.rule`` says so)."""
    fields = liftoff_fields(args, {})
    sources = liftoff_from_robot(args, robot if robot_given else None, fields)
    fields = landing_flight_fields(robot_given, fields)
    fields.setdefault("vx", 0.0)
    return fields, sources


def resolved_liftoff(robot, fields: dict):
    """The resolved FlightScenario of a landing's ``fields`` with the landing's default q0
    (:func:`~drake_tail.drake.legged.landing.landing_start`) when none is given."""
    flight = FlightScenario.from_robot(robot, **fields)
    if flight.q0 is None:
        flight = flight.replace(q0=landing_start(flight.resolved(), robot.legs_model()))
    return flight.resolved()


def run(args) -> int:
    check_plant_flags(args)
    robot, robot_given = landing_robot(args)
    if args.appendage not in (None, "none") and args.appendage != robot.params().appendage:
        raise CliError(f"--appendage {args.appendage}: the robot's appendage is a "
                       f"{robot.params().appendage} (give that, or none)")
    fields, sources = landing_fields(args, robot, robot_given)
    if args.rate_error is not None:
        fields["liftoff_rate_offset"] = finite("--rate-error", args.rate_error)
    if args.noise is not None:
        fields["noise"] = finite("--noise", args.noise, nonnegative=True)
    if args.seed is not None:
        fields["seed"] = args.seed
    scenario, landing_given = landing_scenario(args)
    if args.plant == "full":
        return run_full(args, robot=robot, fields=fields, sources=sources, scenario=scenario,
                        landing_given=landing_given)
    plot, html, csv = output_paths(args)
    summary = run_land(robot=robot, appendage=args.appendage, scenario=scenario, plot=plot,
                       html=html, csv=csv, csv_dt=0.0 if args.csv_dt is None else args.csv_dt,
                       **fields)
    from_file = robot if robot_given else None
    inputs = Inputs(args)
    params = robot.params()
    inputs.design(params, args, robot=from_file)
    if args.appendage == "none":
        inputs.add("appendage", "none", "", "flag")
    inputs.add("leg_mass", robot.legs_model().mass, "kg",
               "robot file" if robot_given and robot.legs is not None else "default")
    inputs.motor(robot.motor_model(), args, robot=from_file)
    inputs.hinge(robot.hinge_range(), args, robot=from_file, default=True)
    flight = resolved_liftoff(robot, fields)
    warnings = summary.pop("warnings")
    if robot_given and sources.get("flight_time") is None and sources.get("vz") is None:
        sources = {**sources, "flight_time": "default"}
    warnings += record_liftoff(inputs, flight, sources)
    for name, value, unit, given in (
            ("rate_error", flight.liftoff_rate_offset, "rad/s", args.rate_error is not None),
            ("noise", flight.noise, "rad", args.noise is not None),
            ("seed", flight.seed, "", args.seed is not None)):
        inputs.add(name, value, unit, "flag" if given else "default")
    return report_landing(args, summary, inputs, scenario, landing_given, params=params,
                          warnings=warnings)
