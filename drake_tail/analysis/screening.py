"""Vectorized screening of many designs on the ideal-tracking quintic maneuver (any hinge offset r).

The body follows the rest-to-rest quintic ``theta(t) = theta0 + dtheta s(t/T)``,
``s(u) = 10u^3 - 15u^4 + 6u^5``, at ``h0 = 0``; the hinge follows from the momentum constraint
(eq. 3, in its closed form eq. 8) and the torque from eq. (2), second line. numpy, vectorized over
designs: seconds for 10^4 designs. The path solver and peak search are in
:mod:`drake_tail.analysis.screening_engine`.

Sign convention (the one of :mod:`drake_tail.model.dynamics`): ``tau`` is the hinge motor's torque
on the appendage, positive in the +q sense; ``q = 0`` straight back, ``q = +pi/2`` straight down.
"""

import dataclasses
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from drake_tail.analysis.screening_engine import (
    Maneuver,
    resample,
    screen_chunk,
    solve_final_angle,
)
from drake_tail.model import dynamics
from drake_tail.model.closed_forms import body_angle_zero_momentum, eq8_coefficients
from drake_tail.model.formulas import DesignError, check_finite, check_positive

__all__ = ["ScreeningResult", "screen_designs"]


@dataclass
class ScreeningResult:
    """Per-design results of :func:`screen_designs` (numpy arrays of the broadcast input shape).

    Attributes:
        peak_torque: max |tau| [N m] over the maneuver.
        peak_speed: max |qdot| [rad/s] (hinge rate relative to the body; the paper's "motor speed").
        peak_power: max |tau qdot| [W] (motor mechanical power).
        sweep: q(T) - q(0) [rad] (signed).
        singular: True where the path needs M12(q) = 0 (docs/errata.md item 4): the requested
            rotation is beyond the extremum of theta(q) of eq. (8), which ideal tracking cannot
            pass (qdot -> inf); the other fields are NaN there.
        reach: the largest rotation |theta - theta0| [rad] reachable in the direction of
            ``dtheta`` before M12 = 0 (inf for designs without that singularity).
        constraint_residual: |theta(q) - theta0 - dtheta s(t/T)| [rad] of eq. (8) at the end and
            at the samples around the peaks: a check of the Newton solves.
        peak_resolution: max over the three peaks of the last relative parabola correction
            (grid parabola, or the last zoom round for refined peaks): an indicator of the peak
            sampling error, which is much smaller than this number.
        m12_min: min over the path of M12(q) / M22 (1 - r l mu / M22 at worst); small values mean
            the design passes close to the M12 = 0 singularity (large, sharp qdot and tau peaks).
        resolved: False where M12 changes by more than ``resolve_tol`` between samples even on
            the finest grid (peaks may then be underestimated), and for singular designs.
        grid: number of grid intervals used per design (``n_steps`` or a refinement).
    """

    peak_torque: np.ndarray
    peak_speed: np.ndarray
    peak_power: np.ndarray
    sweep: np.ndarray
    singular: np.ndarray
    reach: np.ndarray
    constraint_residual: np.ndarray
    peak_resolution: np.ndarray
    m12_min: np.ndarray
    resolved: np.ndarray
    grid: np.ndarray

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


def _reach(design, k, q0, m12_0, dtheta):
    """The rotation reachable before M12 = 0 in the direction of dtheta (inf if M12 never
    vanishes), the hinge angle where that happens (nan if never) and the direction of the
    hinge motion sigma = sign(dq) (dq/dtheta = -M11/M12, M11 > 0); ``k`` holds the
    :func:`drake_tail.model.dynamics.coefficients` of ``design``."""
    M22, f = k.c, k.b
    sigma = -np.sign(m12_0) * np.sign(dtheta)
    sigma = np.where(sigma == 0, 1.0, sigma)
    reach = np.full(M22.shape, np.inf)
    q_hit = np.full(M22.shape, np.nan)
    has = M22 <= f
    if not np.any(has):
        return reach, q_hit, sigma
    with np.errstate(divide="ignore", invalid="ignore"):
        qs = np.arccos(np.clip(-M22 / np.where(has, f, 1.0), -1.0, 1.0))  # in [pi/2, pi]
    two_pi = 2.0 * np.pi
    hits = []
    for base in (qs, -qs):
        up = base + two_pi * np.ceil((q0 - base) / two_pi)         # first >= q0
        down = base - two_pi * np.ceil((base - q0) / two_pi)       # last <= q0
        hits.append(np.where(sigma > 0, up, down))
    q_hit = np.where(sigma > 0, np.minimum(*hits), np.maximum(*hits))
    dth = body_angle_zero_momentum(design, q_hit, q0=q0)
    return np.where(has, np.abs(dth), np.inf), np.where(has, q_hit, np.nan), sigma


def screen_designs(*, m0, I0, m1, I1, r, l, dtheta, duration, q0=np.pi / 2, n_steps=500,
                   rho=None, refine_tol=1e-7, resolve_tol=0.05, max_refine=32,
                   chunk=8192) -> ScreeningResult:
    """Screen many designs on the ideal-tracking quintic maneuver (numpy, vectorized over designs).

    The maneuver (h0 = 0, any hinge offset r): the body follows
    ``theta(t) = theta0 + dtheta s(t/T)``, ``s(u) = 10u^3 - 15u^4 + 6u^5`` (rest to rest). The
    momentum constraint (eq. 3, h0 = 0) is holonomic, so q(t) follows from the closed form
    eq. (8), ``theta(q) - theta0 = dtheta s(t/T)``, solved by Newton's method (no time
    integration, no accumulated error). Then, analytically,

        qdot  = -(M11/M12) thetadot,
        qddot = -(M11/M12) thetaddot - d(M11/M12)/dq qdot thetadot,
        tau   = M12 thetaddot + M22 qddot + mu r l sin q thetadot^2       (eq. 2, second line).

    Sampling: ``n_steps + 1`` points uniform in the path parameter ``p = (t/T + x) / 2``, where
    ``x = (q - q0)/(qT - q0)`` is the normalized hinge travel: a time grid that is also dense where
    the hinge moves fast (the sharp peaks of tails whose M12 gets small). Every local maximum of
    the samples of |tau|, |qdot|, |tau qdot| is rated by the parabola through it and its
    neighbours and the best rating wins (the right lobe when a signal has several); peaks whose
    parabola correction exceeds ``refine_tol`` are zoomed into until they converge. Designs whose
    M12 changes by more than ``resolve_tol`` (relative) between samples are re-sampled on a finer
    grid (up to ``max_refine`` times more points); ``resolved`` is False where that is not enough.

    Args:
        m0, I0, m1, I1, r, l: design arrays (numpy broadcasting; SI; the conventions of
            :class:`~drake_tail.model.params.TemplateParams`: wheel l = 0 and I1 = m1 rho^2).
        dtheta: body rotation [rad] (broadcast). duration: maneuver time T [s] (broadcast).
        q0: initial hinge angle [rad] (default pi/2, tail straight down; broadcast).
        n_steps: grid intervals (>= 50).
        rho: ignored (accepted so a :func:`drake_tail.model.sampling.random_designs` dict can be
            passed with ``**``).
        refine_tol: relative parabola correction above which a peak is zoom-refined (the error
            of an unrefined peak is about 100 refine_tol^2 or less).
        resolve_tol: largest relative change of M12 between samples of a resolved design.
        max_refine: largest grid refinement factor for unresolved designs.
        chunk: designs processed at once (memory ~ 8 (n_steps + 1) chunk bytes).

    Returns:
        :class:`ScreeningResult`, arrays in the broadcast shape of the inputs.
    """
    del rho
    n_steps = int(n_steps)
    if n_steps < 50:
        raise DesignError(f"n_steps = {n_steps}: accepted range >= 50", field="n_steps")
    arrays = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in
                                   (m0, I0, m1, I1, r, l, dtheta, duration, q0)))
    shape = arrays[0].shape
    m0, I0, m1, I1, r, l, dtheta, T, q0 = (np.array(x.ravel()) for x in arrays)
    check_positive("m0", m0, "kg")
    check_positive("I0", I0, "kg m^2")
    check_positive("m1", m1, "kg")
    check_positive("I1", I1, "kg m^2", zero_ok=True)
    check_positive("r", r, "m", zero_ok=True)
    check_positive("l", l, "m", zero_ok=True)
    check_positive("duration", T, "s")
    check_finite("dtheta", dtheta, "rad")
    check_finite("q0", q0, "rad")
    design = SimpleNamespace(mu=dynamics.effective_mass(m0, m1), I0=I0, I1=I1, r=r, l=l, Jr=0.0)
    k = dynamics.coefficients(design)
    M22 = k.c
    if np.any(M22 <= 0):
        i = int(np.flatnonzero(M22 <= 0)[0])
        raise DesignError(f"I1 + mu l^2 [{i}] = 0: the appendage has no inertia about its hinge; "
                          "accepted: I1 > 0 or l > 0", field="I1")
    n = m0.size
    two_b = 2.0 * k.b                              # M11 = a + 2 b cos q, M12 = M22 + b cos q
    m12_0 = M22 + k.b * np.cos(q0)
    reach, q_hit, sigma = _reach(design, k, q0, m12_0, dtheta)
    singular = (m12_0 == 0) | (np.abs(dtheta) >= reach)
    rho_min = np.minimum((M22 + k.b) / (k.a + two_b), (M22 - k.b) / (k.a - two_b))  # min M12/M11
    A, B, C = eq8_coefficients(design)
    cmb = 2.0 * two_b * B / (C + B)       # C - B without cancellation (C^2 - B^2 = 2 (2b) B)
    cpb = C + B
    full = Maneuver(a=k.a, two_b=two_b, b=k.b, M22=M22, AC=A / C, lin=-0.5 * (1.0 + A / C),
                    cmb=cmb, cpb=cpb, g0=np.arctan(cmb * np.sin(q0) / (cpb + cmb * np.cos(q0))),
                    q0=q0, dth=dtheta, T=T)

    names = ("peak_torque", "peak_speed", "peak_power", "sweep", "constraint_residual",
             "peak_resolution", "m12_min")
    out = {name: np.full(n, np.nan) for name in names}
    out["resolved"] = np.zeros(n, dtype=bool)
    out["grid"] = np.zeros(n, dtype=np.int64)
    rest = ~singular & (dtheta == 0)                 # nothing moves
    for name in names[:-1]:
        out[name][rest] = 0.0
    out["m12_min"][rest] = m12_0[rest] / M22[rest]
    out["resolved"][rest] = True
    out["grid"][rest] = n_steps
    active = np.flatnonzero(~singular & (dtheta != 0))
    chunk = max(1, int(chunk))

    def store(idx, part, steps):
        jump = part.pop("m12_jump")
        for key, v in part.items():
            out[key][idx] = v
        out["grid"][idx] = steps
        out["resolved"][idx] = jump <= resolve_tol
        return jump

    with np.errstate(all="ignore"):
        for j0 in range(0, active.size, chunk):
            idx = active[j0:j0 + chunk]
            model = full.subset(idx)
            qT = solve_final_angle(model, q_hit[idx], sigma[idx], rho_min[idx])
            model.dq = qT - model.q0
            model.inv_dth = 1.0 / model.dth
            part, x_hist = screen_chunk(model, n_steps, refine_tol)
            jump = store(idx, part, n_steps)
            bad = np.flatnonzero(jump > resolve_tol)
            if bad.size and max_refine >= 2:
                # re-sample the unresolved designs on finer grids, bracketed by the coarse one
                need = np.ceil(jump[bad] / resolve_tol)
                factor = np.minimum(2 ** np.ceil(np.log2(need)), max_refine).astype(int)
                for F in np.unique(factor):
                    sel = bad[factor == F]
                    per = max(1, 2_000_000 // (n_steps * F + 1))
                    for s0 in range(0, sel.size, per):
                        s = sel[s0:s0 + per]
                        part = resample(model.subset(s), x_hist[:, s], int(F), refine_tol)
                        store(idx[s], part, n_steps * int(F))
    for name in names:
        out[name][singular] = np.nan
    out["singular"] = singular
    out["reach"] = reach
    return ScreeningResult(**{key: v.reshape(shape) for key, v in out.items()})


