"""Time a Monte Carlo flight and a sweep verification with and without plant reuse; print a table.

    python benchmarks/bench_plant_reuse.py              # 20 designs / flights per row
    python benchmarks/bench_plant_reuse.py --runs 50

*Fresh*: every run writes the design into the URDF, parses it and builds the Diagram (what a
study did per task before). *Reused*: the process's
:func:`drake_tail.drake.diagrams.cached_template_diagram` with the design, the controller's model
and the plan written into a fresh Context (``simulate(..., reuse=True)``,
``simulate_flight(..., reuse=True)``, what ``verify_design_task`` and ``run_flight_task`` do).
Both give the same numbers (tests/drake/test_diagrams.py). Monte Carlo flight: the paper's tail,
extended phase, 1 kHz sampled control, noise 0.01 rad, 10 % model error. Sweep verification: a
body-angle maneuver of 10 deg in 0.2 s (no settling, logged every T/2000) of seeded random
designs (:func:`drake_tail.model.sampling.random_params`). *Setup only*: the part reuse saves
(URDF text, parse, Diagram build and Context, against a Context of the cached Diagram with the
design written into it). Times are medians over ``--runs`` runs, fresh and reused interleaved,
after one untimed warm-up (which builds the cached Diagram).
"""

import argparse
import math
import statistics
import time

import numpy as np

from drake_tail.analysis.monte_carlo import perturbed_params
from drake_tail.analysis.sweeps import SWEEP_LOG_FRACTION
from drake_tail.drake.diagrams import build_template_diagram, cached_template_diagram, set_design
from drake_tail.drake.flight import simulate_flight
from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.drake.maneuver import plan_maneuver, simulate
from drake_tail.model.params import paper_tail
from drake_tail.model.sampling import random_params


def _median_ms(fresh, reused, items):
    """Median times [ms] of ``fresh(item)`` and ``reused(item)``, interleaved item by item (so a
    change of machine load hits both alike)."""
    fresh(items[0])  # warm-up: imports, the cached Diagram
    reused(items[0])
    times = ([], [])
    for item in items:
        for run, out in zip((fresh, reused), times):
            start = time.perf_counter()
            run(item)
            out.append(time.perf_counter() - start)
    return tuple(1e3 * statistics.median(t) for t in times)


def _setup(params, plan, reuse):
    """Only what reuse saves: parse + build + Context (fresh) or Context + set_design (reused)."""
    if reuse:
        built = cached_template_diagram(params.appendage, controller="body-angle",
                                        log_period=1e-4, gravity=False)
        root = built.diagram.CreateDefaultContext()
        set_design(built.controlled, root, params=params, gains=plan.gains,
                   trajectory=plan.trajectory)
        return root
    built = build_template_diagram(params, controller="body-angle", gains=plan.gains,
                                   trajectory=plan.trajectory, log_period=1e-4, gravity=False)
    return built.diagram.CreateDefaultContext()


def flights(n, seed=7):
    rng = np.random.default_rng(seed)
    plant = paper_tail()
    return [FlightScenario(params=plant, control_rate=1000.0, noise=0.01, seed=int(s),
                           controller_params=perturbed_params(plant, e_m1=e[0], e_size=e[1],
                                                              e_I0=e[2], e_r=e[3]))
            for s, e in zip(rng.integers(0, 2 ** 32, n), rng.uniform(-0.1, 0.1, (n, 4)))]


def designs(n, seed=11):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        p = random_params(rng)
        if p.appendage == "tail" and not p.has_body_angle_singularity:
            out.append(p)
    return out


def verify(params, reuse):
    duration = 0.2
    return simulate(params=params, controller="body-angle", dtheta=math.radians(10.0),
                    duration=duration, q0=math.radians(90.0), settle_time=0.0,
                    log_period=duration * SWEEP_LOG_FRACTION, reuse=reuse)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=20, help="timed runs per row (median)")
    args = parser.parse_args(argv)
    rows = []
    scenarios = flights(args.runs)
    rows.append(("Monte Carlo flight", *_median_ms(
        simulate_flight, lambda s: simulate_flight(s, reuse=True), scenarios)))
    params = designs(args.runs)
    rows.append(("sweep verification", *_median_ms(
        lambda p: verify(p, False), lambda p: verify(p, True), params)))
    plans = [(p, plan_maneuver(p, dtheta=math.radians(10.0), duration=0.2, q0=math.pi / 2))
             for p in params]
    rows.append(("  setup only", *_median_ms(lambda item: _setup(*item, False),
                                             lambda item: _setup(*item, True), plans)))
    print(f"{'task':<22}{'fresh [ms]':>12}{'reused [ms]':>13}{'saved [ms]':>12}{'saved':>8}")
    for name, fresh, reused in rows:
        print(f"{name:<22}{fresh:>12.1f}{reused:>13.1f}{fresh - reused:>12.1f}"
              f"{100 * (fresh - reused) / fresh:>7.0f} %")


if __name__ == "__main__":
    main()
