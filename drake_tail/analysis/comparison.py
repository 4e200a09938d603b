"""The r = 0 design formulas (eqs. 12-15) against closed-loop Drake simulations over the hinge
offset r (paper IV: "without bringing important deviations"): :func:`formula_vs_simulation`."""

import math

import numpy as np

from drake_tail.drake.controllers import ControllerConfigurationError
from drake_tail.drake.diagrams import default_simulator_config
from drake_tail.drake.maneuver import simulate
from drake_tail.model.formulas import (
    PAPER_DTHETA,
    PAPER_DURATION,
    DesignError,
    check_positive,
    formula_requirements,
    tail_mass,
)
from drake_tail.model.params import TemplateParams, paper_preset

__all__ = ["formula_vs_simulation"]


def _maneuver_summary(params, controller, *, dtheta, duration, q0, log_period, simulator_config,
                      torque=None):
    """simulate() one maneuver up to T (no settling time) and return its summary dict."""
    result = simulate(params=params, controller=controller, dtheta=dtheta, duration=duration,
                      q0=q0, settle_time=0.0, log_period=log_period,
                      simulator_config=simulator_config, bang_bang_torque=torque)
    return result.summary()


def _calibrate_bang_bang(params, tau0, first, *, dtheta, tol, max_iter, **kw):
    """Secant iteration on the bang-bang torque scale k (torque k tau0) until the body rotation at
    T equals dtheta (relative ``tol``); ``first`` is the summary at k = 1. Returns (k, summary,
    simulations, converged)."""
    k_prev, f_prev = 1.0, first["body_rotation"] / dtheta - 1.0
    if abs(f_prev) <= tol:
        return 1.0, first, 0, True
    ratio = first["body_rotation"] / dtheta
    k = 1.0 / ratio if ratio > 0.05 else 2.0            # exact for linear (wheel) designs
    summary = first
    for iteration in range(1, max_iter + 1):
        summary = _maneuver_summary(params, "bang-bang", dtheta=dtheta, torque=k * tau0, **kw)
        f = summary["body_rotation"] / dtheta - 1.0
        if abs(f) <= tol:
            return k, summary, iteration, True
        if f == f_prev:
            break
        k, k_prev, f_prev = k - f * (k - k_prev) / (f - f_prev), k, f
        if not (math.isfinite(k) and k > 0):
            break
    return k, summary, iteration, False


def formula_vs_simulation(appendage, r_values, *, dtheta=PAPER_DTHETA, duration=PAPER_DURATION,
                          q0=math.pi / 2, calibrate=True, calibrate_tol=1e-9, max_iter=12,
                          log_period=None, simulator_config=None) -> list:
    """Measure how far the r = 0 formulas (eqs. 12-15) are from the closed-loop Drake simulation
    of the same design hinged at ``r`` behind the body CoM (paper IV: "without bringing important
    deviations").

    For each ``r`` the design ``appendage.replace(r=r)`` is simulated with
    :func:`drake_tail.drake.maneuver.simulate` (the URDF MultibodyPlant in closed loop, logged
    every ``log_period``, up to T with no settling time):

    * ``controller="bang-bang"`` with the eq. (12) torque (``bb_*``): the torque is the formula's
      by construction; at r != 0 the body does not turn by exactly dtheta (``bb_rotation``) and is
      not at rest at T (``bb_final_body_rate``);
    * with ``calibrate``, the bang-bang torque rescaled (secant iteration, relative tolerance
      ``calibrate_tol`` on the rotation) until the body turns by dtheta at T (``bbc_*``): the
      torque a bang-bang maneuver needs at this r;
    * ``controller="body-angle"`` (eq. 19 tracking the quintic, ``ba_*``): its peaks against
      eqs. (12)-(15) (``ba_torque_dev``, ``ba_speed_dev``, which include the quintic's own factors
      1.443 and 15/16) and against the quintic's r = 0 closed forms (``ba_torque_dev_r0``,
      ``ba_speed_dev_r0``: the effect of r alone).

    Deviations are relative and signed, ``simulated / formula - 1``.

    Args:
        appendage: a :class:`~drake_tail.model.params.TemplateParams` (its ``r`` is replaced), or
            ``"tail"`` / ``"wheel"`` for the paper's designs (the tail with its eq. 14 mass for
            a half-turn sweep, 0.476 kg; the wheel 2 kg, rho = 0.25 m).
        r_values: hinge offsets [m] (>= 0).
        dtheta: body rotation [rad] (default 10 deg). duration: T [s] (default 0.2).
        q0: initial hinge angle [rad] (default pi/2, straight down).
        calibrate: also run the calibrated bang-bang (a few more simulations per r).
        log_period: logging period [s] (default T/2000; the peaks are the sampled maxima).
        simulator_config: Drake SimulatorConfig (default
            :func:`~drake_tail.drake.diagrams.default_simulator_config`, RK5 at 1e-10: the
            formulas are exact at r = 0 to that accuracy).

    Returns:
        One dict per r (SI: N m, rad/s, rad; ``*_dev`` relative):

        * the design and maneuver: ``appendage, m0, I0, m1, I1, l, rho, r, dtheta, duration,
          q0, log_period``;
        * the formulas: ``formula_torque`` (|eq. 12|), ``formula_speed`` (eq. 13/15),
          ``formula_sweep`` (|dq|), ``quintic_torque``, ``quintic_speed`` (the quintic at r = 0);
        * bang-bang, eq. (12) torque: ``bb_peak_torque, bb_peak_speed, bb_rotation, bb_sweep,
          bb_final_body_rate, bb_rotation_dev, bb_speed_dev``;
        * calibrated bang-bang (with ``calibrate``): ``bbc_torque, bbc_peak_speed, bbc_rotation,
          bbc_sweep, bbc_final_body_rate, bbc_torque_dev, bbc_speed_dev, bbc_simulations,
          bbc_converged``;
        * body-angle: ``ba_peak_torque, ba_peak_speed, ba_rotation, ba_sweep, ba_tracking_error,
          ba_torque_dev, ba_speed_dev, ba_torque_dev_r0, ba_speed_dev_r0`` and ``ba_error``
          (``""``, or the message when the controller refuses the maneuver because its path
          crosses M12 = 0; the peaks are NaN then).
    """
    if isinstance(appendage, str) and appendage in ("tail", "wheel"):
        base = paper_preset(appendage)
        if appendage == "tail":
            base = base.replace(m1=tail_mass(dtheta, -math.pi * math.copysign(1.0, dtheta),
                                             base.l, base.I0, base.m0))
    elif isinstance(appendage, TemplateParams):
        base = appendage
    else:
        raise DesignError(f"appendage: {appendage!r}; accepted: a TemplateParams, 'tail' or "
                          "'wheel'", field="appendage")
    r_values = [float(check_positive("r", r, "m", zero_ok=True)) for r in np.atleast_1d(r_values)]
    duration = check_positive("duration", duration, "s")
    formula = formula_requirements(base, dtheta=dtheta, duration=duration)
    log_period = duration / 2000.0 if log_period is None else float(log_period)
    kw = dict(duration=duration, q0=q0, log_period=log_period,
              simulator_config=simulator_config or default_simulator_config())
    rows = []
    for r in r_values:
        params = base.replace(r=r)
        row = dict(appendage=params.appendage, m0=params.m0, I0=params.I0, m1=params.m1,
                   I1=params.I1, l=params.l, rho=params.rho, r=r, dtheta=float(dtheta),
                   duration=duration, q0=float(q0), log_period=log_period,
                   formula_torque=formula["torque"], formula_speed=formula["speed"],
                   formula_sweep=formula["sweep"], quintic_torque=formula["quintic_torque"],
                   quintic_speed=formula["quintic_speed"])
        bb = _maneuver_summary(params, "bang-bang", dtheta=dtheta,
                               torque=formula["torque_signed"], **kw)
        row.update(bb_peak_torque=bb["peak_torque"], bb_peak_speed=bb["peak_hinge_rate"],
                   bb_rotation=bb["body_rotation"], bb_sweep=bb["hinge_sweep"],
                   bb_final_body_rate=bb["final_body_rate"],
                   bb_rotation_dev=bb["body_rotation"] / dtheta - 1.0,
                   bb_speed_dev=bb["peak_hinge_rate"] / formula["speed"] - 1.0)
        if calibrate:
            k, bbc, sims, ok = _calibrate_bang_bang(params, formula["torque_signed"], bb,
                                                    dtheta=dtheta, tol=calibrate_tol,
                                                    max_iter=max_iter, **kw)
            row.update(bbc_torque=bbc["peak_torque"], bbc_peak_speed=bbc["peak_hinge_rate"],
                       bbc_rotation=bbc["body_rotation"], bbc_sweep=bbc["hinge_sweep"],
                       bbc_final_body_rate=bbc["final_body_rate"],
                       bbc_torque_dev=bbc["peak_torque"] / formula["torque"] - 1.0,
                       bbc_speed_dev=bbc["peak_hinge_rate"] / formula["speed"] - 1.0,
                       bbc_simulations=sims, bbc_converged=ok)
        try:
            ba = _maneuver_summary(params, "body-angle", dtheta=dtheta, **kw)
        except ControllerConfigurationError as err:
            nan = math.nan
            row.update(ba_peak_torque=nan, ba_peak_speed=nan, ba_rotation=nan, ba_sweep=nan,
                       ba_tracking_error=nan, ba_torque_dev=nan, ba_speed_dev=nan,
                       ba_torque_dev_r0=nan, ba_speed_dev_r0=nan, ba_error=str(err))
        else:
            row.update(ba_peak_torque=ba["peak_torque"], ba_peak_speed=ba["peak_hinge_rate"],
                       ba_rotation=ba["body_rotation"], ba_sweep=ba["hinge_sweep"],
                       ba_tracking_error=ba["tracking_error"],
                       ba_torque_dev=ba["peak_torque"] / formula["torque"] - 1.0,
                       ba_speed_dev=ba["peak_hinge_rate"] / formula["speed"] - 1.0,
                       ba_torque_dev_r0=ba["peak_torque"] / formula["quintic_torque"] - 1.0,
                       ba_speed_dev_r0=ba["peak_hinge_rate"] / formula["quintic_speed"] - 1.0,
                       ba_error="")
        rows.append(row)
    return rows

