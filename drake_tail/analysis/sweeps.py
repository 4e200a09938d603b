"""Design sweeps (compute only): tails and wheels sampled or on a grid (:func:`sweep_designs`),
screened (:func:`screen_table`), a subset verified by closed-loop simulation
(:func:`verify_design_task`, a picklable task for :func:`drake_tail.analysis.parallel.run_tasks`
on a process pool or Dask), all of it in :func:`run_sweep` -> :class:`SweepResult`. The job that
also writes the tables and plots is :func:`drake_tail.apps.sweep.design_sweep`.
"""

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from drake_tail.analysis.batch import DEFAULT_MAX_STEP, simulate_batch
from drake_tail.analysis.batch_inputs import maneuver_batch
from drake_tail.analysis.parallel import run_tasks
from drake_tail.analysis.screening import screen_designs
from drake_tail.drake.controllers import ControllerConfigurationError, check_body_angle_plan
from drake_tail.drake.maneuver import simulate
from drake_tail.drake.plant import ModelError
from drake_tail.model import bounds, dynamics
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.formulas import (
    PAPER_DTHETA,
    PAPER_DURATION,
    DesignError,
    bang_bang_torque,
    check_finite,
    check_positive,
    design_view,
    peak_hinge_speed,
)
from drake_tail.model.params import ParameterError, TemplateParams, paper_tail, paper_wheel
from drake_tail.model.sampling import random_designs

__all__ = ["SWEEP_RANGES", "SWEEP_DEFAULTS", "SWEEP_APPENDAGES", "SWEEP_LOG_FRACTION",
           "SWEEP_ENGINES", "sweep_designs", "screen_table", "verify_design_task",
           "verify_designs_batch", "select_for_verification",
           "SweepResult", "run_sweep"]

_PAPER_TAIL, _PAPER_WHEEL = paper_tail(), paper_wheel()

SWEEP_RANGES = {
    "m1": (0.1, 4.0),              # appendage mass [kg]
    "tail_length": (0.1, 1.0),     # tail CoM distance l [m]
    "wheel_radius": (0.05, 0.4),   # wheel radius rho [m]
    "r": (0.0, 0.6),               # hinge offset [m]
    "duration": (0.1, 0.4),        # maneuver time T [s]
}
# grid values a sweep does not vary: the paper's designs and maneuver time
SWEEP_DEFAULTS = {"tail": {"m1": _PAPER_TAIL.m1, "size": _PAPER_TAIL.l},
                  "wheel": {"m1": _PAPER_WHEEL.m1, "size": _PAPER_WHEEL.rho},
                  "r": _PAPER_TAIL.r, "duration": PAPER_DURATION}
SWEEP_APPENDAGES = ("tail", "wheel")
SWEEP_LOG_FRACTION = 1.0 / 2000.0    # verification log period, as a fraction of T
SWEEP_ENGINES = ("drake", "batch")   # closed-loop verification engines


def sweep_designs(samples=None, *, grid=None, seed=0, appendages=SWEEP_APPENDAGES,
                  m0=_PAPER_TAIL.m0, I0=_PAPER_TAIL.I0, dtheta=PAPER_DTHETA, q0=math.pi / 2,
                  ranges=None) -> dict:
    """The designs of a sweep: point-mass tails (``I1 = 0``, size ``l``) and rim wheels
    (``I1 = m1 rho^2``, size ``rho``) on one body, each with its own maneuver time.

    Either ``samples`` random designs per appendage
    (:func:`drake_tail.model.sampling.random_designs`, uniform in ``ranges``, default
    :data:`SWEEP_RANGES`, drawn in the order m1, size, r, duration; appendage ``a`` draws from its
    own generator, child ``a`` of ``numpy.random.SeedSequence(seed)``, so its designs do not
    depend on the other appendage), or
    a ``grid``: ``{"m1": [...], "size": [...], "r": [...], "duration": [...]}`` whose Cartesian
    product is taken per appendage (a missing key takes :data:`SWEEP_DEFAULTS`; ``size`` is l for
    tails and rho for wheels).

    Returns:
        A dict of equal-length columns: ``design`` (index), ``appendage`` (str array), ``m0, I0,
        m1, I1, r, l, rho, size, duration, dtheta, q0``.
    """
    appendages = tuple(appendages)
    if not appendages or any(a not in SWEEP_APPENDAGES for a in appendages):
        raise DesignError(f"appendages = {appendages!r}: accepted 'tail' and/or 'wheel'",
                          field="appendages")
    if (samples is None) == (grid is None):
        raise DesignError("samples / grid: give exactly one (random samples or a grid)",
                          field="samples")
    ranges = {**SWEEP_RANGES, **(ranges or {})}
    m0 = float(check_positive("m0", m0, "kg"))
    I0 = float(check_positive("I0", I0, "kg m^2"))
    dtheta = float(check_finite("dtheta", dtheta, "rad", nonzero=True))
    q0 = float(check_finite("q0", q0, "rad"))
    parts = []
    if samples is not None:
        samples = int(samples)
        if samples < 1:
            raise DesignError(f"samples = {samples}: accepted range >= 1", field="samples")
        children = np.random.SeedSequence(int(seed)).spawn(len(SWEEP_APPENDAGES))
        for appendage in appendages:
            tail = appendage == "tail"
            size = "l" if tail else "rho"
            spec = {"m1": ranges["m1"], size: ranges["tail_length" if tail else "wheel_radius"],
                    "r": ranges["r"], "duration": ranges["duration"], "m0": m0, "I0": I0}
            if tail:
                spec["I1"] = 0.0                              # point-mass tails
            drawn = random_designs(samples, seed=children[SWEEP_APPENDAGES.index(appendage)],
                                   appendage=appendage, ranges=spec)
            parts.append((appendage, {"m1": drawn["m1"], "size": drawn[size], "r": drawn["r"],
                                      "duration": drawn["duration"]}))
    else:
        unknown = set(grid) - {"m1", "size", "r", "duration"}
        if unknown:
            raise DesignError(f"grid: unknown keys {sorted(unknown)}; accepted: m1, size, r, "
                              "duration", field="grid")
        for appendage in appendages:
            values = {key: np.atleast_1d(np.asarray(
                grid.get(key, SWEEP_DEFAULTS[appendage].get(key, SWEEP_DEFAULTS.get(key))),
                dtype=float)) for key in ("m1", "size", "r", "duration")}
            for key, v in values.items():
                if v.size == 0:
                    raise DesignError(f"grid[{key!r}]: no values", field=key)
            mesh = np.meshgrid(*(values[k] for k in ("m1", "size", "r", "duration")),
                               indexing="ij")
            parts.append((appendage, {k: x.ravel() for k, x in
                                      zip(("m1", "size", "r", "duration"), mesh)}))
    out = {key: [] for key in ("appendage", "m1", "I1", "r", "l", "rho", "size", "duration")}
    for appendage, cols in parts:
        n = cols["m1"].size
        check_positive("m1", cols["m1"], "kg")
        check_positive("size", cols["size"], "m")
        check_positive("r", cols["r"], "m", zero_ok=True)
        check_positive("duration", cols["duration"], "s")
        tail = appendage == "tail"
        out["appendage"].append(np.full(n, appendage, dtype=object))
        out["m1"].append(cols["m1"])
        out["I1"].append(np.zeros(n) if tail else cols["m1"] * cols["size"] ** 2)
        out["r"].append(cols["r"])
        out["l"].append(cols["size"] if tail else np.zeros(n))
        out["rho"].append(np.zeros(n) if tail else cols["size"])
        out["size"].append(cols["size"])
        out["duration"].append(cols["duration"])
    out = {key: np.concatenate(v) for key, v in out.items()}
    n = out["m1"].size
    return dict(design=np.arange(n), appendage=out["appendage"], m0=np.full(n, m0),
                I0=np.full(n, I0), m1=out["m1"], I1=out["I1"], r=out["r"], l=out["l"],
                rho=out["rho"], size=out["size"], duration=out["duration"],
                dtheta=np.full(n, dtheta), q0=np.full(n, q0))


def _check_plausible(d) -> None:
    """Refuse a sweep holding a design outside the plausibility bounds
    (:func:`drake_tail.model.bounds.check_design`), naming the first one's field; vectorized
    first, so a sweep of 1e5 plausible designs costs milliseconds."""
    m0, I0, m1, I1, l = (np.asarray(d[k], dtype=float) for k in ("m0", "I0", "m1", "I1", "l"))
    mu = m0 * m1 / (m0 + m1)
    bound = bounds.BOUNDS
    with np.errstate(all="ignore"):
        ok = (np.isfinite(m0) & np.isfinite(m1) & (m0 > 0) & (m1 > 0) & (I0 > 0)
              & (m1 / m0 >= bound["mass_ratio"].low) & (m1 / m0 <= bound["mass_ratio"].high)
              & ((I1 + mu * l ** 2) / I0 >= bound["inertia_ratio"].low)
              & ((I1 + mu * l ** 2) / I0 <= bound["inertia_ratio"].high))
        for key in ("m0", "I0", "m1", "I1", "r", "l", "rho"):
            ok &= np.asarray(d[key], dtype=float) <= bound[key].high
    if ok.all():
        return
    i = int(np.flatnonzero(~ok)[0])
    appendage = str(np.asarray(d["appendage"])[i])
    values = {k: float(np.asarray(d[k])[i]) for k in ("m0", "I0", "m1", "I1", "r", "l", "rho")}
    if appendage == "wheel":
        values["l"] = 0.0
    params = TemplateParams(appendage=appendage, **values)
    bounds.check_design(params, error=DrakeTailError)


def screen_table(designs, *, torque_limit=math.inf, speed_limit=math.inf, q_range=None,
                 n_steps=500) -> list:
    """Screen every design of :func:`sweep_designs` (:func:`screen_designs`, the quintic
    body-angle maneuver at the design's r, ideal tracking) and tabulate it.

    Each row holds every input, the r = 0 formulas (``formula_torque`` eq. 12,
    ``formula_speed`` eq. 13/15, ``formula_sweep``), the screening (``screen_peak_torque``,
    ``screen_peak_speed``, ``screen_peak_power``, ``screen_sweep``, ``singular``, ``resolved``,
    ``reach``, ``m12_min``) and ``feasible`` / ``violates`` against ``torque_limit`` [N m],
    ``speed_limit`` [rad/s] and, for tails, ``q_range`` [rad] (largest |sweep|; None: no limit)
    on the screened (r != 0) peaks.
    """
    torque_limit = check_positive("torque_limit", torque_limit, "N m", inf_ok=True)
    speed_limit = check_positive("speed_limit", speed_limit, "rad/s", inf_ok=True)
    if q_range is not None:
        q_range = check_positive("q_range", q_range, "rad", inf_ok=True)
    d = designs
    _check_plausible(d)
    res = screen_designs(m0=d["m0"], I0=d["I0"], m1=d["m1"], I1=d["I1"], r=d["r"], l=d["l"],
                         dtheta=d["dtheta"], duration=d["duration"], q0=d["q0"], n_steps=n_steps)
    tau = bang_bang_torque(d["I0"], d["dtheta"], d["duration"])
    M22 = dynamics.coefficients(design_view(d["m0"], d["I0"], d["m1"], d["I1"], d["r"],
                                            d["l"])).c
    f_speed = peak_hinge_speed(tau, d["duration"], d["I0"], M22)
    f_sweep = (1.0 + d["I0"] / M22) * np.abs(d["dtheta"])
    rows = []
    for i in range(d["m1"].size):
        violates = []
        if res.singular[i]:
            violates.append("singular")
        else:
            if res.peak_torque[i] > torque_limit:
                violates.append("torque limit")
            if res.peak_speed[i] > speed_limit:
                violates.append("speed limit")
            if (q_range is not None and d["appendage"][i] == "tail"
                    and abs(res.sweep[i]) > q_range):
                violates.append("hinge range")
        row = {key: (d[key][i].item() if hasattr(d[key][i], "item") else d[key][i])
               for key in ("design", "appendage", "m0", "I0", "m1", "I1", "r", "l", "rho",
                           "size", "duration", "dtheta", "q0")}
        row.update(formula_torque=float(abs(tau[i])), formula_speed=float(f_speed[i]),
                   formula_sweep=float(f_sweep[i]),
                   screen_peak_torque=float(res.peak_torque[i]),
                   screen_peak_speed=float(res.peak_speed[i]),
                   screen_peak_power=float(res.peak_power[i]), screen_sweep=float(res.sweep[i]),
                   singular=bool(res.singular[i]), resolved=bool(res.resolved[i]),
                   reach=float(res.reach[i]), m12_min=float(res.m12_min[i]),
                   torque_limit=float(torque_limit), speed_limit=float(speed_limit),
                   q_range=None if q_range is None else float(q_range),
                   feasible=not violates, violates=", ".join(violates))
        rows.append(row)
    return rows


_TASK_DESIGN_KEYS = ("appendage", "m0", "I0", "m1", "I1", "r", "l", "rho")


def verify_design_task(task: dict) -> dict:
    """Verify one design with a full closed-loop Drake simulation (picklable, module level: for
    :func:`drake_tail.analysis.parallel.run_tasks` on a ``spawn`` pool or Dask).

    Args:
        task: a dict with the design (``appendage, m0, I0, m1, I1, r, l, rho``), the maneuver
            (``dtheta`` [rad], ``duration`` [s], ``q0`` [rad]) and optionally ``controller``
            (default ``"body-angle"``) and ``log_period`` [s] (default T/2000). Any other keys
            (e.g. a :func:`screen_table` row) are copied to the result; when the screening's
            ``screen_peak_torque``, ``screen_peak_speed``, ``screen_peak_power`` and
            ``screen_sweep`` are present their relative differences are added.

    Returns:
        The task's keys plus ``sim_peak_torque`` [N m], ``sim_peak_speed`` [rad/s],
        ``sim_peak_power`` [W], ``sim_sweep``, ``sim_rotation``, ``sim_final_error`` [rad],
        ``sim_tracking_error`` [rad], ``sim_momentum_drift`` [kg m^2/s], ``sim_singular``,
        ``sim_error`` (``""`` or why the simulation could not run), and ``err_peak_torque``,
        ``err_peak_speed``, ``err_peak_power``, ``err_sweep`` (``sim / screen - 1``). No wall
        times, so a study's table is identical on any scheduler.
    """
    row = dict(task)
    controller = task.get("controller", "body-angle")
    duration = float(task["duration"])
    log_period = float(task.get("log_period") or duration * SWEEP_LOG_FRACTION)
    row.update(controller=controller, log_period=log_period)
    names = ("peak_torque", "peak_speed", "peak_power", "sweep", "rotation", "final_error",
             "tracking_error", "momentum_drift")
    try:
        params = TemplateParams(**{key: task[key] for key in _TASK_DESIGN_KEYS})
        result = simulate(params=params, controller=controller, dtheta=float(task["dtheta"]),
                          duration=duration, q0=float(task["q0"]), settle_time=0.0,
                          log_period=log_period, reuse=True)
    except (ControllerConfigurationError, ParameterError, ModelError, RuntimeError) as err:
        row.update({f"sim_{name}": math.nan for name in names})
        row.update(sim_singular=None, sim_error=f"{type(err).__name__}: {err}")
        s = None
    else:
        s = result.summary()
        row.update(sim_peak_torque=s["peak_torque"], sim_peak_speed=s["peak_hinge_rate"],
                   sim_peak_power=s["peak_power"], sim_sweep=s["hinge_sweep"],
                   sim_rotation=s["body_rotation"], sim_final_error=s["final_body_angle_error"],
                   sim_tracking_error=s["tracking_error"], sim_momentum_drift=s["momentum_drift"],
                   sim_singular=s["singular"], sim_error="")
    for name in ("peak_torque", "peak_speed", "peak_power", "sweep"):
        screen = task.get(f"screen_{name}")
        if screen is not None:
            sim = row[f"sim_{name}"]
            row[f"err_{name}"] = (sim / screen - 1.0) if screen != 0 else sim - screen
    return row


def verify_designs_batch(tasks, max_step: float = DEFAULT_MAX_STEP) -> list:
    """:func:`verify_design_task` for many designs at once on the batch engine
    (:func:`drake_tail.analysis.batch_inputs.maneuver_batch`: the same continuous-time
    body-angle loop on the reduced model, RK4 steps of at most ``max_step`` [s]; peaks read at
    every stage).
    Same rows as :func:`verify_design_task`; designs whose controller is not ``"body-angle"``
    (the batch engine's law) are simulated on the Drake Diagram."""
    rows = [dict(task) for task in tasks]
    names = ("peak_torque", "peak_speed", "peak_power", "sweep", "rotation", "final_error",
             "tracking_error", "momentum_drift")
    flying, params_list = [], []
    for i, row in enumerate(rows):
        if row.get("controller", "body-angle") != "body-angle":
            rows[i] = verify_design_task(row)
            continue
        duration = float(row["duration"])
        row.update(controller="body-angle",
                   log_period=float(row.get("log_period") or duration * SWEEP_LOG_FRACTION))
        try:
            params = TemplateParams(**{key: row[key] for key in _TASK_DESIGN_KEYS})
            check_body_angle_plan(params, q0=float(row["q0"]), dtheta=float(row["dtheta"]),
                                  h0=0.0)
        except (ControllerConfigurationError, ParameterError) as err:
            row.update({f"sim_{name}": math.nan for name in names})
            row.update(sim_singular=None, sim_error=f"{type(err).__name__}: {err}")
            continue
        flying.append(i)
        params_list.append(params)
    if flying:
        r = simulate_batch(maneuver_batch(
            params_list, dtheta=[float(rows[i]["dtheta"]) for i in flying],
            duration=[float(rows[i]["duration"]) for i in flying],
            q0=[float(rows[i]["q0"]) for i in flying]), max_step=max_step)
        for j, i in enumerate(flying):
            row = rows[i]
            row.update(sim_peak_torque=float(r.peak_torque[j]),
                       sim_peak_speed=float(r.peak_hinge_rate[j]),
                       sim_peak_power=float(r.peak_power[j]),
                       sim_sweep=float(r.touchdown_hinge_angle[j] - float(row["q0"])),
                       sim_rotation=float(r.touchdown_pitch[j]),
                       sim_final_error=float(r.touchdown_pitch[j] - float(row["dtheta"])),
                       sim_tracking_error=float(r.tracking_error[j]),
                       sim_momentum_drift=float(r.momentum_drift[j]),
                       sim_singular=bool(r.singular[j]), sim_error="")
    for row in rows:
        for name in ("peak_torque", "peak_speed", "peak_power", "sweep"):
            screen = row.get(f"screen_{name}")
            if screen is not None and f"err_{name}" not in row:
                sim = row[f"sim_{name}"]
                row[f"err_{name}"] = (sim / screen - 1.0) if screen != 0 else sim - screen
    return rows


def _verify_chunk(chunk) -> list:
    return verify_designs_batch(chunk)


def select_for_verification(rows, n) -> list:
    """``n`` rows of a :func:`screen_table` spread evenly over the eligible (non-singular,
    resolved) designs in table order (all of them when fewer)."""
    n = int(n)
    if n < 0:
        raise DesignError(f"verify = {n}: accepted range >= 0", field="verify")
    eligible = [row for row in rows if not row["singular"] and row["resolved"]]
    if n == 0 or not eligible:
        return []
    if n >= len(eligible):
        return list(eligible)
    idx = np.unique(np.round(np.linspace(0, len(eligible) - 1, n)).astype(int))
    return [eligible[i] for i in idx]


@dataclass
class SweepResult:
    """Result of :func:`run_sweep`: the screening table (one row per design), the verification
    table (one row per simulated design), the timing [s] and the files written
    (:func:`drake_tail.apps.sweep.design_sweep` fills ``files``)."""

    screening: list
    verification: list
    timing: dict
    files: dict = dataclasses.field(default_factory=dict)

    def summary(self) -> dict:
        """Counts, the worst screening-vs-simulation difference and the timing."""
        def count(rows, appendage, key=None):
            return sum(1 for r in rows if r["appendage"] == appendage and (key is None or r[key]))
        out = {"designs": len(self.screening), "verified": len(self.verification),
               "timing": dict(self.timing), "appendages": {}}
        for appendage in sorted({r["appendage"] for r in self.screening}):
            out["appendages"][appendage] = {
                "designs": count(self.screening, appendage),
                "singular": count(self.screening, appendage, "singular"),
                "feasible": count(self.screening, appendage, "feasible")}
        worst = {}
        for name in ("peak_torque", "peak_speed", "peak_power", "sweep"):
            errs = [abs(r[f"err_{name}"]) for r in self.verification
                    if r.get(f"err_{name}") is not None and math.isfinite(r[f"err_{name}"])]
            worst[name] = max(errs) if errs else None
        out["worst_relative_difference"] = worst
        out["failed_simulations"] = sum(1 for r in self.verification if r.get("sim_error"))
        out["files"] = {key: str(value) for key, value in self.files.items()}
        return out


def run_sweep(*, samples=None, grid=None, seed=0, appendages=SWEEP_APPENDAGES,
              m0=_PAPER_TAIL.m0, I0=_PAPER_TAIL.I0, dtheta=PAPER_DTHETA, q0=math.pi / 2,
              ranges=None, torque_limit=math.inf, speed_limit=math.inf, q_range=None, verify=0,
              scheduler=None, processes=None, progress=True, n_steps=500,
              engine: str = "drake") -> SweepResult:
    """A design sweep, compute only: screening of every design, closed-loop verification of a
    subset.

    1. Designs from :func:`sweep_designs` (``samples`` random per appendage, default 100, or a
       ``grid``);
    2. :func:`screen_table` for all of them (vectorized, seconds for 10^4);
    3. ``verify`` of them (:func:`select_for_verification`) simulated on the Drake diagram by
       :func:`verify_design_task` through :func:`drake_tail.analysis.parallel.run_tasks` (a local
       ``spawn`` pool, ``processes`` workers, or the Dask cluster ``scheduler``; progress bar on
       stderr with ``progress``). ``engine="batch"`` verifies body-angle maneuvers on the batch
       engine instead (:func:`verify_designs_batch`, chunks of 500 designs as the tasks).

    Returns:
        :class:`SweepResult` (``files`` empty).
    """
    if samples is None and grid is None:
        samples = 100
    start = time.perf_counter()
    designs = sweep_designs(samples, grid=grid, seed=seed, appendages=appendages, m0=m0, I0=I0,
                            dtheta=dtheta, q0=q0, ranges=ranges)
    rows = screen_table(designs, torque_limit=torque_limit, speed_limit=speed_limit,
                        q_range=q_range, n_steps=n_steps)
    t_screen = time.perf_counter() - start
    if engine not in SWEEP_ENGINES:
        raise DesignError(f"engine: {engine!r}; accepted: {', '.join(SWEEP_ENGINES)}",
                          field="engine")
    chosen = select_for_verification(rows, verify)
    start = time.perf_counter()
    if engine == "batch":
        chunks = [chosen[i:i + 500] for i in range(0, len(chosen), 500)]
        verified = [row for part in run_tasks(_verify_chunk, chunks, scheduler=scheduler,
                                              processes=processes, progress=progress,
                                              label="verify (batch)") for row in part]
    else:
        verified = run_tasks(verify_design_task, chosen, scheduler=scheduler,
                             processes=processes, progress=progress,
                             label="verify") if chosen else []
    t_verify = time.perf_counter() - start
    return SweepResult(screening=rows, verification=verified,
                       timing={"screening": t_screen, "verification": t_verify,
                               "designs_per_second": len(rows) / t_screen if t_screen else None})
