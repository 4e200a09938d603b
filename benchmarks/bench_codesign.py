"""Co-design throughput: differential evolution over >= 200 candidates x 1,000 flights.

The search (``drake_tail.analysis.codesign.codesign``): the 12 kg example robot
(``drake_tail/data/robots/tail_12kg.yaml``) correcting a 15 deg lift-off pitch error in a 0.25 s
flight from q0 = -30 deg, 1 kHz sampled control, angle noise 0.005 rad, the controller's model
and the lift-off rate each +-10 % (uniform), a first-order low-pass estimator whose cut-off is
searched with the tail's mass and length (budget 1 kg, 0.5 m), the gear ratio (3.75 .. 60 on
the robot's motor) and the controller's bandwidth (2 .. 40), target 0.99 (the 95 % Wilson lower
bound), RK4 step 1 ms; a generation's candidates flown together, one task per process of a
local pool of ``--processes`` (2). Then the best design re-flown on the Drake Diagram
(``--verify``).

Target: ``--candidates`` (200) x ``--samples`` (1,000) flights in <= 5 min on 2 cores. The
table also gives the CPU time of this process and its workers (divided by the processes: the
wall time the search takes on idle cores), the CPU seconds per 1,000 flights and the load
average before and after (a shared machine slows it).
``--check`` makes the exit code 1 when it is missed.

    python benchmarks/bench_codesign.py [--candidates 200] [--samples 1000] [--check]
"""

import argparse
import dataclasses
import math
import os
import platform
import resource
import sys
import time

from drake_tail.analysis.codesign import Budget, codesign
from drake_tail.io.robot_file import shipped_robot
from drake_tail.model.robot_design import EstimatorSpec

TARGET_SECONDS = 300.0
SCENARIO = dict(q_min=-math.radians(100), q_max=math.radians(100), control_rate=1000.0,
                phase=None, body_rate=0.0, time_of_flight=0.25, theta0=math.radians(15),
                touchdown_pitch=0.0, q0=math.radians(-30))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--candidates", type=int, default=200)
    parser.add_argument("--samples", type=int, default=1000)
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--verify", type=int, default=5)
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    robot = dataclasses.replace(shipped_robot("tail_12kg"),
                                estimator=EstimatorSpec("lowpass", cutoff_hz=30.0))
    study = dict(samples=args.samples, seed=2024, noise_levels=(0.005,), model_error=0.1,
                 rate_error=0.1, rate_error_abs=0.0, distribution="uniform",
                 tolerance=math.radians(1.0), rate_tolerance=1.0, scenario=SCENARIO)
    # 5 variables x a population of 10 = 50 candidates a generation, 4 generations.
    load_before = os.getloadavg()[0]
    start = time.perf_counter()
    result = codesign(robot, study=study, budget=Budget(1.0, 0.5), target=0.99,
                      gear_range=(3.75, 60.0), max_candidates=args.candidates, popsize=10,
                      seed=0, max_step=1e-3, processes=args.processes, verify=args.verify)
    wall = time.perf_counter() - start
    usage = [resource.getrusage(who) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)]
    cpu = sum(u.ru_utime + u.ru_stime for u in usage)
    evaluated = len(result.candidates) + 1  # and the nominal design
    flights = evaluated * args.samples
    print(f"bench_codesign: {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, {args.processes} processes")
    rows = [("candidates evaluated (with the nominal)", evaluated, ""),
            ("flights", flights, ""), ("wall time (search + verify)", f"{wall:.1f}", "s"),
            ("throughput", f"{flights / wall:.0f}", "flights/s"),
            ("CPU time (this process and its workers)", f"{cpu:.1f}", "s"),
            (f"CPU time / {args.processes} (the wall time on idle cores)",
             f"{cpu / args.processes:.1f}", "s"),
            ("CPU time per 1,000 flights", f"{1000 * cpu / flights:.2f}", "s"),
            ("load average (1 min) before, at the end",
             f"{load_before:.1f}, {os.getloadavg()[0]:.1f}", ""),
            ("target", f"<= {TARGET_SECONDS:g}", "s")]
    for name, record in (("best", result.best), ("nominal", result.nominal)):
        if record is None:
            rows.append((name, "none met the target", ""))
            continue
        rows.append((f"{name}: m1, l, gear, bandwidth, cut-off",
                     f"{record['appendage_mass']:.3f} kg, {record['size']:.3f} m, "
                     f"{record['gear_ratio']:.1f}, {record['bandwidth']:.2f}, "
                     f"{record['estimator_setting']:.1f} Hz", ""))
        rows.append((f"{name}: success [95 % Wilson]",
                     f"{record['success_rate']:.3f} [{record['ci_low']:.4f}, "
                     f"{record['ci_high']:.4f}]", ""))
    if result.verification:
        v = result.verification
        rows.append(("verify: samples, max |pitch diff|",
                     f"{v['samples']}, {v['max_pitch_difference']:.2e}", "rad"))
        rows.append(("verify: verdict mismatches", v["verdict_mismatches"], ""))
    width = max(len(r[0]) for r in rows)
    for name, value, unit in rows:
        print(f"  {name:<{width}}  {value} {unit}")
    missed = wall > TARGET_SECONDS
    print("target missed" if missed else "target met")
    return 1 if (args.check and missed) else 0


if __name__ == "__main__":
    sys.exit(main())
