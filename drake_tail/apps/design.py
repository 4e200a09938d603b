"""``drake-tail design``: the section IV design formulas for one design (eqs. 12-15), the quintic
check at the design's hinge offset and, under limits, the sizing of the lightest appendage.

:func:`design_report` gathers :func:`~drake_tail.model.formulas.formula_requirements`,
:func:`~drake_tail.model.formulas.tail_mass` (eq. 14),
:func:`~drake_tail.analysis.screening.screen_designs` (the quintic body-angle maneuver at r and at
r = 0) and :func:`~drake_tail.analysis.sizing.size_appendage` into one JSON-ready dict. The
formulas assume the hinge at the body CoM, h0 = 0 and, for a tail, I1 = 0 (docs/errata.md item 7);
the result lists these assumptions. With a motor the sizing uses its limits at the hinge, and
``select_gear`` adds the gear ratio that minimizes the maneuver time under the motor's line with
the reflected inertia (:func:`~drake_tail.analysis.gear_selection.select_gear_ratio`, trajectory
optimization on the design at its real hinge offset), its table and its figure.
"""

import math
from pathlib import Path

from drake_tail.analysis.gear_selection import DEFAULT_MARGIN, GEAR_UNITS, select_gear_ratio
from drake_tail.analysis.screening import screen_designs
from drake_tail.analysis.sizing import size_appendage
from drake_tail.model.actuator import Motor
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.formulas import DesignError, formula_requirements, tail_mass
from drake_tail.model.hinge_start import default_q0
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot_hardware import HingeRange
from drake_tail.viz.gear_selection import plot_gear_selection

__all__ = ["design_report"]

_UNITS = {"torque": "N m", "max_hinge_rate": "rad/s", "tail_mass": "kg", "peak_power": "W",
          "hinge_sweep": "rad"}


def design_report(params: TemplateParams, *, dtheta: float, duration: float,
                  q_range: "float | None" = None, size_tail_mass: bool = False,
                  torque_limit: "float | None" = None, speed_limit: "float | None" = None,
                  mass_budget: "float | None" = None, max_length: "float | None" = None,
                  inputs: "dict | None" = None, motor: "Motor | None" = None,
                  hinge: "HingeRange | None" = None, select_gear: bool = False,
                  gear_ratios=None, q0: "float | None" = None, gear_plot=None,
                  gear_margin: float = DEFAULT_MARGIN) -> dict:
    """The design formulas of paper IV for ``params`` and, with any limit, the sizing.

    Args:
        params: the design (tail or wheel); its ``r`` is used only by the quintic check.
        dtheta: body rotation [rad], nonzero. duration: maneuver time t [s], > 0.
        q_range: tail only: the allowed hinge sweep magnitude [rad] (the eq. 14 sweep is
            ``-q_range sign(dtheta)``).
        size_tail_mass: tail only: replace ``params.m1`` by the eq. (14) mass (else the given
            mass is evaluated and the eq. 14 mass is still reported, or a note says why there is
            none).
        torque_limit, speed_limit, mass_budget, max_length: limits [N m, rad/s, kg, m]; with any
            of them given the request is sized (:func:`size_appendage`, ``max_length`` defaulting
            to the design's l or rho) and the evaluated design checked against them.
        inputs: the request as the caller states it (units of its choosing), echoed under
            ``"inputs"``.
        motor: the hinge motor and gearbox: the request is sized with its limits at the hinge
            (:func:`size_appendage`'s ``motor``).
        hinge: the hinge range (the gear selection's plans stay in it).
        select_gear: add the gear-ratio selection (needs ``motor``): ``best_gear_ratio``,
            ``best_time`` [s], ``gear_table`` and ``gear_selection`` (its request, N*, ...).
        gear_ratios: the ratios to try (default the selection's grid around N*).
        q0: the initial hinge angle [rad] of the quintic check and of the gear selection
            (default :func:`~drake_tail.model.hinge_start.default_q0` for ``dtheta`` in the
            hinge range: a tail +-pi/2 by the sign of dtheta when the range holds it, else the
            range's middle).
        gear_plot: figure path of time (and rotor speed) against the gear ratio, or None.
        gear_margin: the gear selection also finds the lowest ratio whose minimum time is at
            most ``(1 - gear_margin) duration`` (``lowest_gear_ratio``, ``requirement``).

    Returns:
        ``appendage``; for a tail ``tail_mass`` [kg] (None when eq. 14 has no solution) and
        ``mass_source`` (``"eq. (14)"`` or ``"given"``); ``torque``, ``torque_signed`` [N m],
        ``max_hinge_rate`` [rad/s], ``peak_power`` [W], ``hinge_sweep`` [rad] and
        ``hinge_sweep_deg``; ``design``; ``units``; ``inputs``; ``assumptions``;
        ``quintic_check``; with limits ``sizing`` and ``design_check``; ``notes``; with
        ``select_gear`` the gear selection and ``outputs``.

    Raises:
        DesignError: an input out of range, or no eq. (14) mass when ``size_tail_mass``
            (``field`` names the input).
    """
    appendage = params.appendage
    notes = []
    result = {"appendage": appendage}
    if appendage == "tail":
        dq = -q_range * math.copysign(1.0, dtheta)
        try:
            sized = float(tail_mass(dtheta, dq, params.l, params.I0, params.m0))
        except DesignError as err:
            if size_tail_mass:
                raise
            sized = None
            notes.append(f"no eq. (14) mass for this sweep: {err}")
        if size_tail_mass:
            params = params.replace(m1=sized)
        result["tail_mass"] = sized
        result["mass_source"] = "eq. (14)" if size_tail_mass else "given"
    formula = formula_requirements(params, dtheta=dtheta, duration=duration)
    length = params.l if appendage == "tail" else params.rho
    result.update({
        "torque": formula["torque"],
        "torque_signed": formula["torque_signed"],
        "max_hinge_rate": formula["speed"],
        "peak_power": formula["torque"] * formula["speed"],
        "hinge_sweep": formula["sweep"],
        "hinge_sweep_deg": math.degrees(formula["sweep"]),
        "design": {"m0": params.m0, "I0": params.I0, "m1": params.m1, "I1": params.I1,
                   ("l" if appendage == "tail" else "rho"): length, "M22": formula["M22"],
                   "r": params.r},
        "units": dict(_UNITS),
        "inputs": dict(inputs or {}),
    })
    result["assumptions"] = _assumptions(params, size_tail_mass, q_range)
    if q0 is None:
        span = hinge or HingeRange()
        q0 = default_q0(params.appendage, dtheta, span.q_min, span.q_max)
    result["quintic_check"] = _quintic_check(params, dtheta, duration, q0)
    limits = {"torque_limit": torque_limit, "speed_limit": speed_limit,
              "mass_budget": mass_budget, "max_length": max_length}
    given = dict(limits)  # the sizing applies the motor itself (size_appendage(motor=...))
    if motor is not None:
        torque = motor.hinge_stall_torque
        line = motor.hinge_free_speed * max(0.0, 1.0 - result["torque"] / torque)
        limits["torque_limit"] = min(torque, torque_limit or math.inf)
        limits["speed_limit"] = min(line, speed_limit or math.inf)
    if any(v is not None for v in limits.values()):
        result["sizing"] = _sizing(params, dtheta, duration, q_range, given, length, motor)
        result["design_check"] = _design_check(result, params, q_range, limits, length)
    if select_gear:
        result.update(_gear_selection(params, motor, dtheta=dtheta, hinge=hinge,
                                      gear_ratios=gear_ratios, q0=q0, gear_plot=gear_plot,
                                      required_time=duration, margin=gear_margin))
        result["units"].update({key: GEAR_UNITS[key] for key in (
            "best_gear_ratio", "best_time", "lowest_gear_ratio", "lowest_time")})
    result["notes"] = notes
    return result


def _gear_selection(params, motor, *, dtheta, hinge, gear_ratios, q0, gear_plot,
                    required_time=None, margin=DEFAULT_MARGIN) -> dict:
    if motor is None:
        raise DrakeTailError("select_gear: the gear selection needs a motor (its stall torque, "
                             "free speed and rotor inertia)", field="robot")
    hinge = hinge or HingeRange()
    selection = select_gear_ratio(params, motor, dtheta=dtheta, q0=q0, hinge=hinge,
                                  gear_ratios=gear_ratios, required_time=required_time,
                                  margin=margin)
    outputs = {"gear_plot": None}
    if gear_plot is not None:
        try:
            plot_gear_selection(selection, gear_plot)
        except (OSError, ValueError) as err:
            raise DrakeTailError(str(err), field="gear_plot") from None
        outputs["gear_plot"] = str(Path(gear_plot))
    summary = selection.summary()
    requirement = summary["requirement"]
    return {"best_gear_ratio": summary["best_gear_ratio"], "best_time": summary["best_time"],
            "lowest_gear_ratio": requirement.get("lowest_gear_ratio"),
            "lowest_time": requirement.get("lowest_time"),
            "gear_table": summary["gear_table"],
            "gear_selection": {k: v for k, v in summary.items()
                               if k not in ("best_gear_ratio", "best_time", "gear_table")},
            "outputs": outputs}


def _assumptions(params, size_tail_mass, q_range) -> list:
    assumptions = [
        "hinge at the body CoM (r = 0): eqs. (12)-(15) decouple the body and the hinge "
        "(docs/errata.md item 7); the design's r is not used by them",
        "zero initial angular momentum (h0 = 0)",
        "bang-bang torque: +tau for t/2, -tau for t/2 (eq. 12); the speed peaks at t/2",
        "torque_signed is the motor's torque on the appendage (positive +q); a nose-up rotation "
        "needs a negative one",
    ]
    if params.appendage == "tail":
        assumptions.append("point-mass tail, I1 = 0 (eqs. 14, 15)" if params.I1 == 0 else
                           f"tail with I1 = {params.I1:g} kg m^2: eq. (15) evaluated with "
                           "mu l^2 -> I1 + mu l^2")
        if size_tail_mass:
            assumptions.append(f"tail mass from eq. (14) for the full hinge sweep of "
                               f"{math.degrees(q_range):g} deg")
    else:
        assumptions.append("rim wheel, I1 = m1 rho^2 (eq. 13), CoM on its axis (l = 0)")
    return assumptions


def _quintic_check(params, dtheta, duration, q0) -> dict:
    """The quintic body-angle maneuver from hinge angle ``q0`` [rad] at the design's r and at
    r = 0 (screen_designs)."""
    out = {"maneuver": "quintic body-angle plan, ideal tracking (screen_designs)", "r": params.r,
           "q0": q0}
    for label, r in (("at_r", params.r), ("at_r0", 0.0)):
        res = screen_designs(m0=params.m0, I0=params.I0, m1=params.m1, I1=params.I1, r=r,
                             l=params.l, dtheta=dtheta, duration=duration, q0=q0)
        if bool(res.singular):
            out[label] = None
            out.setdefault("notes", []).append(
                f"r = {r:g} m: the maneuver needs M12(q) = 0 (body-angle singularity)")
        else:
            out[label] = {"peak_torque": float(res.peak_torque),
                          "peak_speed": float(res.peak_speed),
                          "hinge_sweep": float(res.sweep)}
    if out["at_r"] and out["at_r0"]:
        out["torque_ratio"] = out["at_r"]["peak_torque"] / out["at_r0"]["peak_torque"]
        out["speed_ratio"] = out["at_r"]["peak_speed"] / out["at_r0"]["peak_speed"]
    return out


def _sizing(params, dtheta, duration, q_range, limits, length, motor=None) -> dict:
    inf = math.inf
    kwargs = dict(m0=params.m0, I0=params.I0, dtheta=dtheta, duration=duration,
                  max_length=length if limits["max_length"] is None else limits["max_length"],
                  **{key: inf if limits[key] is None else limits[key]
                     for key in ("torque_limit", "speed_limit", "mass_budget")})
    if params.appendage == "tail":
        kwargs["q_range"] = q_range
    try:
        res = size_appendage(params.appendage, motor=motor, **kwargs)
    except DesignError as err:
        if params.appendage != "wheel" or err.field != "speed_limit":
            raise
        # A wheel without a speed limit or mass budget: any mass works, there is no lightest.
        return {"feasible": True, "reasons": [], "best": None, "feasible_candidates": None,
                "torque_required": formula_requirements(params, dtheta=dtheta,
                                                        duration=duration)["torque"],
                "notes": ["no speed limit or mass budget: every wheel mass meets the other "
                          "limits (eq. 13 speed -> inf as m1 -> 0), so there is no lightest "
                          "wheel; give a speed limit to size one"]}
    return {"feasible": res.feasible, "reasons": list(res.reasons),
            "best": None if res.best is None else res.best.as_dict(),
            "feasible_candidates": int(res.candidates["feasible"].sum()),
            "candidates": int(len(res.candidates["m1"])),
            "torque_required": res.torque_required, "notes": list(res.notes)}


def _design_check(result, params, q_range, limits, length) -> dict:
    """The evaluated design against the limits (its eq. 12-15 values)."""
    violates = []
    torque_limit, speed_limit = limits["torque_limit"], limits["speed_limit"]
    mass_budget, max_length = limits["mass_budget"], limits["max_length"]
    if torque_limit is not None and result["torque"] > torque_limit:
        violates.append(f"torque limit: {result['torque']:.4g} N m > {torque_limit:g} N m")
    if speed_limit is not None and result["max_hinge_rate"] > speed_limit:
        violates.append(f"speed limit: {result['max_hinge_rate']:.4g} rad/s > "
                        f"{speed_limit:g} rad/s")
    if mass_budget is not None and params.m1 > mass_budget:
        violates.append(f"mass budget: m1 = {params.m1:.4g} kg > {mass_budget:g} kg")
    if max_length is not None and length > max_length:
        name = "l" if params.appendage == "tail" else "rho"
        violates.append(f"max length: {name} = {length:g} m > {max_length:g} m")
    if params.appendage == "tail" and result["hinge_sweep"] > q_range * (1 + 1e-12):
        violates.append(f"hinge range: sweep {result['hinge_sweep_deg']:.4g} deg > "
                        f"{math.degrees(q_range):g} deg")
    return {"feasible": not violates, "violates": violates}
