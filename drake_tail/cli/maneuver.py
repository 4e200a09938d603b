"""``drake-tail maneuver``: simulate one closed-loop maneuver of the template (paper V-VI).

Values come, in order of precedence, from the explicit flags, then the ``--scenario`` YAML file
(a :class:`~drake_tail.drake.simulation.ManeuverScenario`), then the paper's defaults (the paper's tail at
r = 0.4 m, a 10 deg body rotation in 0.2 s from rest with the tail straight down). Output files
(``--plot``, ``--html``) are written atomically, and only after the simulation succeeded.
"""

import math
from pathlib import Path

from .common import (
    CliError,
    add_param_flags,
    check_output_path,
    figure_suffixes,
    finite,
    params_from_args,
    print_json,
    print_table,
)

CONTROLLER_CHOICES = ("body-angle", "tail-angle", "bang-bang")

# Field names used in the library's error messages -> the flag that sets them.
_FIELD_FLAGS = {
    "dtheta": "--dtheta-deg",
    "duration": "--duration",
    "q0": "--q0-deg",
    "body_rate": "--body-rate",
    "tail_sweep": "--tail-sweep-deg",
    "torque_limit": "--torque-limit",
    "controller": "--controller",
    "settle_time": "settle_time (scenario)",
}

_DESIGN_FIELDS = ("appendage:", "m0", "I0", "m1", "I1", "r", "l", "rho")


def _torque_limit(text: str):
    """``--torque-limit``: a torque [N m] > 0, or ``none`` / ``inf`` for unlimited."""
    if text.strip().lower() in ("none", "inf", "unlimited"):
        return math.inf
    return float(text)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "maneuver",
        help="simulate one closed-loop maneuver (body-angle, tail-angle or bang-bang control)",
        description="Simulate one maneuver of the body + tail/wheel template on Drake's "
                    "MultibodyPlant in closed loop and report peak torque, motor speed and power "
                    "(paper VI). Explicit flags override --scenario, which overrides the paper's "
                    "defaults.")
    add_param_flags(parser)
    group = parser.add_argument_group("maneuver (paper defaults when omitted)")
    group.add_argument("--controller", choices=CONTROLLER_CHOICES, default=None,
                       help="body-angle (eq. 19), tail-angle (eq. 17) or open-loop bang-bang "
                            "(eq. 12) (default body-angle)")
    group.add_argument("--dtheta-deg", type=float, default=None, metavar="DEG",
                       help="body rotation theta_target - theta0 [deg] (default 10)")
    group.add_argument("--duration", type=float, default=None, metavar="S",
                       help="maneuver time T [s] (default 0.2)")
    group.add_argument("--q0-deg", type=float, default=None, metavar="DEG",
                       help="initial hinge angle [deg]; 0 straight back, +90 straight down "
                            "(default 90)")
    group.add_argument("--body-rate", type=float, default=None, metavar="RAD_S",
                       help="initial body pitch rate [rad/s], hinge at rest; sets h0 "
                            "(default 0)")
    group.add_argument("--tail-sweep-deg", type=float, default=None, metavar="DEG",
                       help="hinge sweep for --controller tail-angle [deg] (default -180)")
    group.add_argument("--torque-limit", type=_torque_limit, default=None, metavar="NM",
                       help="hinge effort limit [N m], Drake clamps the command to it; 'none' for "
                            "unlimited (default unlimited)")
    group.add_argument("--scenario", default=None, metavar="FILE.yaml",
                       help="a ManeuverScenario YAML file (design, controller, dtheta_deg, ...)")
    out = parser.add_argument_group("output")
    out.add_argument("--json", action="store_true", help="print the summary as JSON")
    out.add_argument("--plot", default=None, metavar="FILE.png",
                     help="write the time histories (angles, torque, motor speed) to a figure")
    out.add_argument("--html", default=None, metavar="FILE.html",
                     help="write a self-contained Meshcat replay of the maneuver")
    parser.set_defaults(func=run)


# --------------------------------------------------------------------------- resolution
def _load_scenario(path):
    from drake_tail.drake.simulation import ManeuverScenario, load_scenario
    from drake_tail.model.params import ParameterError
    if path is None:
        return None, ManeuverScenario()
    if not Path(path).is_file():
        raise CliError(f"--scenario {path}: no such file")
    try:
        scenario = load_scenario(filename=str(path))
    except ParameterError as err:
        message = str(err)
        if message.split(" ", 1)[0] in _DESIGN_FIELDS:  # a design field failed validation
            message = f"design.{message}"
        raise CliError(f"--scenario {path}: {message}") from None
    except Exception as err:  # YAML syntax errors, unreadable files
        raise CliError(f"--scenario {path}: cannot read the scenario: "
                       f"{type(err).__name__}: {err}") from None
    return path, scenario


def resolve(args) -> dict:
    """The maneuver the flags ask for: a dict of :func:`~drake_tail.drake.simulation.simulate`
    keyword arguments plus ``"inputs"`` (what the user asked, in the flags' units).

    Raises:
        CliError: naming the bad flag or scenario field.
    """
    scenario_path, scenario = _load_scenario(args.scenario)
    params = params_from_args(args, base=scenario.design if scenario_path else None)

    def pick(flag_value, scenario_value):
        return scenario_value if flag_value is None else flag_value

    controller = pick(args.controller, scenario.controller)
    dtheta_deg = finite("--dtheta-deg", pick(args.dtheta_deg, scenario.dtheta_deg))
    duration = finite("--duration", pick(args.duration, scenario.duration), positive=True)
    q0_deg = finite("--q0-deg", pick(args.q0_deg, scenario.q0_deg))
    body_rate = finite("--body-rate", pick(args.body_rate, scenario.body_rate))
    tail_sweep_deg = finite("--tail-sweep-deg", pick(args.tail_sweep_deg,
                                                     scenario.tail_sweep_deg))
    torque_limit = pick(args.torque_limit, scenario.torque_limit)
    if torque_limit is not None:
        if math.isnan(torque_limit) or torque_limit <= 0:
            raise CliError(f"--torque-limit = {torque_limit:g}: accepted range > 0 N m "
                           "(or 'none' for unlimited)")
        if math.isinf(torque_limit):
            torque_limit = None
    settle_time = scenario.settle_time
    inputs = {
        "controller": controller,
        "dtheta_deg": dtheta_deg,
        "duration": duration,
        "q0_deg": q0_deg,
        "body_rate": body_rate,
        "tail_sweep_deg": tail_sweep_deg,
        "torque_limit": torque_limit,
        "settle_time": settle_time,
        "scenario": None if scenario_path is None else str(scenario_path),
    }
    kwargs = dict(params=params, controller=controller, dtheta=math.radians(dtheta_deg),
                  duration=duration, q0=math.radians(q0_deg), body_rate=body_rate,
                  tail_sweep=math.radians(tail_sweep_deg), torque_limit=torque_limit,
                  settle_time=settle_time, simulator_config=scenario.simulator_config)
    return {"inputs": inputs, "kwargs": kwargs}


def _flag_for(message: str) -> str:
    field = message.split(" ", 1)[0].split(":", 1)[0]
    return _FIELD_FLAGS.get(field, "")


# --------------------------------------------------------------------------- outputs
def _start_meshcat():
    from drake_tail.viz.replay import MeshcatUnavailable, start_meshcat
    try:
        return start_meshcat()
    except MeshcatUnavailable as err:  # no free port, sockets forbidden, ...
        raise CliError(f"--html: {err}") from None


def _write_html(meshcat, path: Path) -> None:
    from drake_tail.viz.replay import write_static_html
    write_static_html(meshcat, path)


_UNITS = {
    "duration": "s", "simulated_time": "s", "initial_momentum": "kg m^2/s",
    "peak_torque": "N m", "peak_commanded_torque": "N m", "peak_motor_speed": "rad/s",
    "peak_power": "W", "tail_sweep": "rad", "body_rotation": "rad",
    "final_body_angle_error": "rad", "final_hinge_angle_error": "rad",
    "final_body_rate": "rad/s", "final_hinge_rate": "rad/s", "tracking_error": "rad",
    "momentum_drift": "kg m^2/s", "hinge_angle_min": "rad", "hinge_angle_max": "rad",
    "torque_limit": "N m",
}
_TABLE_KEYS = ("controller", "duration", "initial_momentum", "peak_torque", "peak_motor_speed",
               "peak_power", "body_rotation", "tail_sweep", "final_body_angle_error",
               "final_hinge_angle_error", "tracking_error", "momentum_drift", "torque_limit",
               "saturated", "singular")


# --------------------------------------------------------------------------- command
def run(args) -> int:
    from drake_tail.drake.controllers import ControllerConfigurationError
    from drake_tail.drake.plant import ModelError
    from drake_tail.drake.simulation import simulate
    from drake_tail.model.params import ParameterError

    resolved = resolve(args)
    inputs, kwargs = resolved["inputs"], resolved["kwargs"]
    plot_path = (None if args.plot is None
                 else check_output_path("--plot", args.plot, figure_suffixes()))
    html_path = (None if args.html is None
                 else check_output_path("--html", args.html, {"html", "htm"}))
    meshcat = _start_meshcat() if html_path is not None else None
    try:
        result = simulate(**kwargs, meshcat=meshcat)
    except (ControllerConfigurationError, ParameterError, ModelError) as err:
        flag = _flag_for(str(err))
        raise CliError(f"{flag}: {err}" if flag else str(err)) from None

    summary = result.summary()
    if plot_path is not None:
        from drake_tail.viz.maneuver import plot_maneuver
        try:
            plot_maneuver(result, path=plot_path)
        except (OSError, ValueError) as err:
            raise CliError(f"--plot {plot_path}: {err}") from None
    if html_path is not None:
        try:
            _write_html(meshcat, html_path)
        except OSError as err:
            raise CliError(f"--html {html_path}: {err}") from None

    if args.json:
        print_json({**summary, "parameters": kwargs["params"].as_dict(), "inputs": inputs,
                    "outputs": {"plot": None if plot_path is None else str(plot_path),
                                "html": None if html_path is None else str(html_path)},
                    "wall_time": result.wall_time})
        return 0
    p = kwargs["params"]
    title = (f"maneuver: {p.appendage} (m0 = {p.m0:g} kg, I0 = {p.I0:g} kg m^2, m1 = {p.m1:g} kg, "
             f"I1 = {p.I1:g} kg m^2, r = {p.r:g} m, l = {p.l:g} m), {inputs['controller']}, "
             f"dtheta = {inputs['dtheta_deg']:g} deg, q0 = {inputs['q0_deg']:g} deg")
    rows = []
    for key in _TABLE_KEYS:
        value = summary.get(key)
        if value is None and key not in ("torque_limit",):
            continue
        if key == "torque_limit" and value is None:
            value = "unlimited"
        if isinstance(value, bool):
            value = "yes" if value else "no"
        rows.append((key, value, _UNITS.get(key, "") if not isinstance(value, str) else ""))
    rows.append(("wall_time", result.wall_time, "s"))
    print_table(rows, title=title)
    if plot_path is not None:
        print(f"wrote {plot_path}")
    if html_path is not None:
        print(f"wrote {html_path}")
    return 0
