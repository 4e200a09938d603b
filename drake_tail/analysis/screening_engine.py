"""The Newton path solver and peak search of the screening (:mod:`drake_tail.analysis.screening`).

:class:`Maneuver` holds the ideal-tracking quintic maneuver of a chunk of designs (1-D arrays);
:func:`solve_final_angle` finds the hinge angle where eq. (8) reaches the requested rotation;
:func:`screen_chunk` samples the path on a grid uniform in the path parameter, tracks the peaks of
|tau|, |qdot| and |tau qdot| on the fly and refines them; :func:`resample` re-samples designs whose
M12 changes too fast between samples on a finer grid. The inertias come from
:func:`drake_tail.model.dynamics.coefficients` (``M11 = a + 2 b cos q``, ``M12 = M22 + b cos q``),
the rest-to-rest profile from :func:`drake_tail.model.trajectories.rest_to_rest_profile`.
"""

import numpy as np

from drake_tail.model.trajectories import rest_to_rest_profile

__all__ = ["cos_sin", "Maneuver", "solve_final_angle", "screen_chunk", "resample", "LOBE_TOL"]


def cos_sin(q):
    """cos q, sin q through t = tan(q/2) (numpy's tan is SIMD-vectorized, several times faster
    than cos + sin; accurate to a few ulp, also near q = pi)."""
    t = np.tan(0.5 * q)
    t2 = t * t
    inv = 1.0 / (1.0 + t2)
    return (1.0 - t2) * inv, 2.0 * t * inv


class Maneuver:
    """The ideal-tracking maneuver of a set of (non-singular, moving) designs, 1-D arrays.

    Path parameter: ``p = (u + x) / 2`` in [0, 1] with ``u = t/T`` and the normalized hinge
    travel ``x = (q - q0) / (qT - q0)``; both grow monotonically along the path, so a grid uniform
    in p is dense in time where the hinge moves slowly and dense in q where it moves fast (the
    sharp torque and speed peaks of designs whose M12 gets small).

    Attributes (keyword arguments, arrays over designs): ``a``, ``b``, ``two_b = 2 b`` and ``M22``
    of :func:`drake_tail.model.dynamics.coefficients` (``M11 = a + two_b cos q``,
    ``M12 = M22 + b cos q``); ``AC = A/C``, ``lin = -(1 + A/C)/2``, ``cmb = C - B``, ``cpb = C + B``
    and ``g0 = G(q0)`` of eq. (8); ``q0``, ``dth`` (dtheta), ``T``; after
    :func:`solve_final_angle`, ``dq = qT - q0`` and ``inv_dth = 1/dtheta``."""

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def subset(self, idx):
        return Maneuver(**{k: v[idx] for k, v in self.__dict__.items()})

    def theta(self, q, c, s):
        """theta(q) - theta0 of eq. (8), c = cos q, s = sin q: the continuous form of
        :func:`drake_tail.model.closed_forms.body_angle_zero_momentum`,
        ``-(1 + A/C)(q - q0)/2 + (A/C)(G(q) - G(q0))``, ``G = atan((C - B) s / ((C + B) +
        (C - B) c))`` (the denominator is > 0), with (A, B, C) from
        :func:`~drake_tail.model.closed_forms.eq8_coefficients`.

        Evaluated here rather than by calling ``body_angle_zero_momentum`` because this is the
        inner loop of the screening (two Newton steps per grid point): it reuses the caller's
        cos/sin (from tan(q/2)), G(q0) and the coefficients (timings:
        ``benchmarks/bench_screening.py``). The tests check the screening's end point against
        ``body_angle_zero_momentum`` (tests/analysis/test_screening.py)."""
        g = np.arctan(self.cmb * s / (self.cpb + self.cmb * c))
        return self.lin * (q - self.q0) + self.AC * (g - self.g0)

    def slope(self, c):
        """dtheta/dq = -M12(q)/M11(q) along the h0 = 0 constraint."""
        return -(self.M22 + self.b * c) / (self.a + self.two_b * c)

    def newton(self, p, x):
        """One Newton step on G(x) = theta(q)/dtheta - s(u) = 0, u = 2p - x, q = q0 + x dq.

        G increases with x (dG/dx = theta'(q) dq / dtheta + s'(u) > 0 away from singular
        designs). Returns the new x, the step, and cos/sin at the old q."""
        q = self.q0 + x * self.dq
        c, s = cos_sin(q)
        u = 2.0 * p - x
        # s(u), s'(u) of trajectories.rest_to_rest_profile written out: calling it here (it also
        # computes s'' and clips u) made bench_screening.py ~10 % slower (10,000 designs, best of
        # 7, three runs each: 1.17-1.19 s vs 1.03-1.12 s); elsewhere the screening calls it.
        u2 = u * u
        v = 1.0 - u
        su = u2 * u * (10.0 + u * (6.0 * u - 15.0))
        dsu = 30.0 * u2 * v * v
        G = self.theta(q, c, s) * self.inv_dth - su
        dG = self.slope(c) * self.dq * self.inv_dth + dsu
        step = G / dG
        return x - step, step, c, s

    def point(self, p, x, c, s, step):
        """(u, q, cos q, sin q) after the last Newton step (cos/sin rotated by the tiny step)."""
        dq = -step * self.dq
        return 2.0 * p - x, self.q0 + x * self.dq, c - s * dq, s + c * dq

    def signals(self, u, c, s, out=None):
        """|tau|, |qdot|, |tau qdot| at u = t/T for cos q = c, sin q = s, stacked on axis 0;
        also returns M12(q)."""
        _, ds, dds = rest_to_rest_profile(u)
        thd = ds * self.dth / self.T
        thdd = dds * self.dth / self.T ** 2
        m11 = self.a + self.two_b * c
        m12 = self.M22 + self.b * c
        ratio = m11 / m12
        qd = -ratio * thd
        # d(M11/M12)/dq with M11' = -b sin q and M12' = -f sin q
        dratio = s * (m11 * self.b - self.two_b * m12) / (m12 * m12)
        qdd = -ratio * thdd - dratio * qd * thd
        tau = m12 * thdd + self.M22 * qdd + self.b * s * thd * thd    # eq. (2), second line
        if out is None:
            out = np.empty((3,) + np.shape(tau))
        np.abs(tau, out=out[0])
        np.abs(qd, out=out[1])
        np.multiply(out[0], out[1], out=out[2])
        return out, m12

    def solve(self, p, pa, pb, xa, xb, iterations=30, tol=1e-12):
        """x at path parameter p, knowing x(pa) = xa and x(pb) = xb (G(xa) <= 0 <= G(xb)):
        Newton steps from the linear interpolation, bisection whenever a step leaves the
        bracket."""
        xa, xb = np.broadcast_arrays(xa, xb)
        x = xa + (xb - xa) * np.clip((p - pa) / (pb - pa), 0.0, 1.0)
        for _ in range(iterations):
            xn, step, _, _ = self.newton(p, x)
            G_pos = step > 0                        # G(x) > 0 (dG > 0)
            xb = np.where(G_pos, x, xb)
            xa = np.where(G_pos, xa, x)
            inside = (xn >= xa) & (xn <= xb)
            done = np.abs(step) <= tol              # converged (to round-off of G)
            x = np.where(inside, xn, np.where(done, x, 0.5 * (xa + xb)))
            if np.all(done):
                break
        return x


def solve_final_angle(model, q_hit, sigma, rho_min):
    """qT with theta(qT) = dtheta (eq. 8), bracketed between q0 and the first M12 = 0 angle or
    q0 + sigma |dtheta| / min(M12/M11); Newton with bisection safeguard."""
    span = np.where(np.isfinite(q_hit), np.abs(q_hit - model.q0),
                    np.abs(model.dth) / np.where(rho_min > 0, rho_min, np.inf))
    span = np.where(np.isfinite(span), span, 0.0)
    lo, hi = np.zeros_like(span), span              # distance travelled from q0 along sigma
    d = np.minimum(np.abs(model.dth) * (model.a + model.two_b * np.cos(model.q0))
                   / np.abs(model.M22 + model.b * np.cos(model.q0)), span)
    adth = np.abs(model.dth)
    for _ in range(200):
        q = model.q0 + sigma * d
        c, s = cos_sin(q)
        F = np.abs(model.theta(q, c, s)) - adth     # increasing in d on [0, span]
        dF = np.abs(model.slope(c))
        lo = np.where(F < 0, d, lo)
        hi = np.where(F < 0, hi, d)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = F / dF
        dn = d - step
        inside = (dn >= lo) & (dn <= hi)
        done = np.abs(step) <= 1e-14 * (1.0 + d)
        d = np.where(inside, dn, np.where(done, d, 0.5 * (lo + hi)))
        if np.all(done):
            break
    return model.q0 + sigma * d


def _parabola_peak(ym, y0, yp):
    """Vertex value of the parabola through three equally spaced samples around a maximum y0."""
    den = ym - 2.0 * y0 + yp
    with np.errstate(divide="ignore", invalid="ignore"):
        corr = -(yp - ym) ** 2 / (8.0 * den)
    ok = (den < 0) & np.isfinite(corr)
    return np.where(ok, y0 + np.where(ok, corr, 0.0), y0)


def _zoom_peaks(model, sig, pa, pb, xa, xb, ya, yc, yb, points=7, max_rounds=20, rtol=1e-11):
    """Refine bracketed peaks in the path parameter p: evaluate ``points`` (odd) equally spaced
    interior samples, keep the best one and its neighbours, repeat (each round shrinks the bracket
    by (points + 1)/2). Returns the refined peaks and their last relative parabola correction."""
    frac = np.linspace(0.0, 1.0, points + 2)[:, None]
    cols = np.arange(pa.size)
    best = _parabola_peak(ya, yc, yb)
    for _ in range(max_rounds):
        pp = pa + (pb - pa) * frac                                  # (points + 2, m)
        xx = np.empty_like(pp)
        xx[0], xx[-1] = xa, xb
        xx[1:-1] = model.solve(pp[1:-1], pa, pb, xa, xb)
        yy = np.empty_like(pp)
        yy[0], yy[-1] = ya, yb
        q = model.q0 + xx[1:-1] * model.dq
        inner, _ = model.signals(2.0 * pp[1:-1] - xx[1:-1], *cos_sin(q))
        yy[1:-1] = np.take_along_axis(inner, sig[None, None, :], axis=0)[0]
        j = np.clip(np.argmax(yy, axis=0), 1, points)
        pa, pb = pp[j - 1, cols], pp[j + 1, cols]
        xa, xb = xx[j - 1, cols], xx[j + 1, cols]
        ya, yc, yb = yy[j - 1, cols], yy[j, cols], yy[j + 1, cols]
        new = _parabola_peak(ya, yc, yb)
        converged = np.abs(new - best) <= rtol * np.abs(new)
        best = new
        if np.all(converged):
            break
    return best, np.abs(best - yc) / np.where(best > 0, best, 1.0)



def screen_chunk(model, n_steps, refine_tol):
    """Sample one chunk of designs on the p grid, streaming (memory O(designs) apart from the
    stored x), with the peaks tracked on the fly; then refine them."""
    n = model.q0.size
    p_grid = np.linspace(0.0, 1.0, n_steps + 1)
    x_hist = np.empty((n_steps + 1, n))
    x_hist[0] = 0.0
    x_prev = np.zeros(n)
    x = np.zeros(n)
    m12_prev = model.M22 + model.b * np.cos(model.q0)
    m12_min = m12_prev.copy()
    jump = np.zeros(n)
    y = np.zeros((3, n))                     # signals at the current sample (0 at rest)
    y_prev = np.zeros((3, n))
    y_new = np.empty((3, n))
    best = np.zeros((3, n))                  # best parabola rating of a local maximum
    best2 = np.zeros((3, n))                 # the second best (another lobe)
    best_i = np.zeros((3, n), dtype=np.int64)
    best2_i = np.zeros((3, n), dtype=np.int64)
    for j in range(1, n_steps + 1):
        p = p_grid[j]
        hi = min(1.0, 2.0 * p)
        lo = np.maximum(x, 2.0 * p - 1.0)    # x grows along the path
        xg = np.minimum(np.maximum(2.0 * x - x_prev, lo), hi)    # extrapolated guess
        x_prev = x
        x1, _, _, _ = model.newton(p, xg)
        x1 = np.minimum(np.maximum(x1, lo), hi)
        x, step, c, s = model.newton(p, x1)
        x = np.minimum(np.maximum(x, lo), hi)
        u, q, c, s = model.point(p, x, c, s, step)
        x_hist[j] = x
        _, m12 = model.signals(u, c, s, out=y_new)
        np.minimum(m12_min, m12, out=m12_min)
        np.maximum(jump, np.abs(m12 - m12_prev) / np.minimum(np.abs(m12), np.abs(m12_prev)),
                   out=jump)
        m12_prev = m12
        # sample j - 1 is a local maximum: rate it by its parabola
        den = y_prev - 2.0 * y + y_new
        rating = y - (y_new - y_prev) ** 2 / (8.0 * den)
        is_max = (y >= y_prev) & (y > y_new)
        better = is_max & (rating > best)
        second = is_max & ~better & (rating > best2)
        np.copyto(best2, best, where=better)
        np.copyto(best2_i, best_i, where=better)
        np.copyto(best2, rating, where=second)
        np.copyto(best2_i, j - 1, where=second)
        np.copyto(best, rating, where=better)
        np.copyto(best_i, j - 1, where=better)
        y_prev, y, y_new = y, y_new, y_prev
    peaks, resolution, residual = _finish_peaks(model, p_grid, x_hist, best, best_i, refine_tol)
    # a second lobe rated within LOBE_TOL of the best: refine it too and keep the higher
    tie = (best2 >= best * (1.0 - LOBE_TOL)) & (best2 > 0)
    if np.any(tie):
        cand = np.where(tie, best2, 0.0)
        pk2, res2, _ = _finish_peaks(model, p_grid, x_hist, cand, np.where(tie, best2_i, best_i),
                                     refine_tol)
        take = tie & (pk2 > peaks)
        peaks, resolution = np.where(take, pk2, peaks), np.where(take, res2, resolution)
    return _part(model, peaks, resolution, residual, m12_min, jump), x_hist


LOBE_TOL = 1e-2     # relative rating gap below which the second lobe of a signal is refined too


def _part(model, peaks, resolution, residual, m12_min, jump):
    return dict(peak_torque=peaks[0], peak_speed=peaks[1], peak_power=peaks[2],
                sweep=model.dq.copy(), constraint_residual=residual,
                peak_resolution=resolution.max(axis=0), m12_min=m12_min / model.M22,
                m12_jump=jump)


def resample(model, x_coarse, factor, refine_tol, lobes=3):
    """Sample designs on a grid ``factor`` times finer than ``x_coarse`` (all points at once,
    each bracketed by its coarse neighbours), then refine the ``lobes`` best-rated local maxima
    of each signal and keep the highest."""
    n_coarse = x_coarse.shape[0] - 1
    n_fine = n_coarse * factor
    p_grid = np.linspace(0.0, 1.0, n_fine + 1)
    jc = np.minimum(np.arange(n_fine + 1) // factor, n_coarse - 1)
    pa, pb = (jc / n_coarse)[:, None], ((jc + 1) / n_coarse)[:, None]
    x = model.solve(p_grid[:, None], pa, pb, x_coarse[jc], x_coarse[jc + 1])
    x[0], x[-1] = 0.0, 1.0
    u = 2.0 * p_grid[:, None] - x
    y, m12 = model.signals(u, *cos_sin(model.q0 + x * model.dq))
    jump = np.max(np.abs(np.diff(m12, axis=0)) / np.minimum(np.abs(m12[1:]), np.abs(m12[:-1])),
                  axis=0)
    ym, y0, yp = y[:, :-2], y[:, 1:-1], y[:, 2:]
    rating = np.where((y0 >= ym) & (y0 > yp),
                      y0 - (yp - ym) ** 2 / (8.0 * (ym - 2.0 * y0 + yp)), -np.inf)
    # refine the `lobes` best-rated local maxima of each signal and keep the highest
    lobes = min(lobes, rating.shape[1])
    top = np.argpartition(-rating, lobes - 1, axis=1)[:, :lobes]           # (3, lobes, m)
    peaks = resolution = None
    for kk in range(lobes):
        best_i = top[:, kk] + 1
        best = np.take_along_axis(rating, top[:, kk][:, None], axis=1)[:, 0]
        best = np.where(np.isfinite(best), best, 0.0)
        pk, res, residual = _finish_peaks(model, p_grid, x, best, best_i, refine_tol)
        if peaks is None:
            peaks, resolution = pk, res
        else:
            take = pk > peaks
            peaks, resolution = np.where(take, pk, peaks), np.where(take, res, resolution)
    return _part(model, peaks, resolution, residual, m12.min(axis=0), jump)


def _finish_peaks(model, p_grid, x_hist, best, best_i, refine_tol):
    """Parabola through the samples around each chosen peak (recomputed from the stored x) and
    zoom refinement where its correction exceeds ``refine_tol``; residual of eq. (8)."""
    n_steps = p_grid.size - 1
    n = model.q0.size
    q_end = model.q0 + x_hist[-1] * model.dq
    residual = np.abs(model.theta(q_end, *cos_sin(q_end)) - model.dth)
    cols = np.broadcast_to(np.arange(n), (3, n))
    i = np.clip(best_i, 1, n_steps - 1)
    sig = np.broadcast_to(np.arange(3)[:, None], (3, n))
    samples = []
    for off in (-1, 0, 1):
        xs = x_hist[i + off, cols]
        us = 2.0 * p_grid[i + off] - xs
        qs = model.q0 + xs * model.dq
        cs, ss = cos_sin(qs)
        ys, _ = model.signals(us, cs, ss)
        samples.append(np.take_along_axis(ys, sig[None], axis=0)[0])
        miss = np.abs(model.theta(qs, cs, ss)
                      - model.dth * rest_to_rest_profile(us)[0]).max(axis=0)
        np.maximum(residual, miss, out=residual)
    ym, y0, yp = samples
    peaks = np.where(best > 0, _parabola_peak(ym, y0, yp), 0.0)
    resolution = np.abs(peaks - y0) / np.where(peaks > 0, peaks, 1.0)
    need = (best > 0) & (resolution > refine_tol)
    if np.any(need):
        sg, ds = np.nonzero(need)
        ii = i[sg, ds]
        ref, res = _zoom_peaks(model.subset(ds), sg, p_grid[ii - 1], p_grid[ii + 1],
                               x_hist[ii - 1, ds], x_hist[ii + 1, ds], ym[sg, ds], y0[sg, ds],
                               yp[sg, ds])
        peaks[sg, ds] = ref
        resolution[sg, ds] = res
    return peaks, resolution, residual

