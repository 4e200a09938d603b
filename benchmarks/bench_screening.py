"""Time drake_tail.analysis.screening.screen_designs on many random designs and print a table.

    python benchmarks/bench_screening.py                 # 1,000 and 10,000 designs, 5 repeats
    python benchmarks/bench_screening.py --designs 10000 100000 --repeats 3 --check

Designs: ``drake_tail.model.sampling.random_designs(n, seed=seed, appendage="mixed")`` (half
tails, half wheels, hinge offsets 0-0.6 m); maneuver: the paper's dtheta = 10 deg in T = 0.2 s
from the tail hanging straight down. The time is the median of ``--repeats`` runs (after one
untimed warm-up run). Target: 10,000 designs in <= 2 s. With ``--check`` the exit code is 1 when
a 10,000-design run misses the target.
"""

import argparse
import math
import os
import platform
import statistics
import sys
import time

import numpy as np

from drake_tail.analysis.screening import screen_designs
from drake_tail.model.sampling import random_designs

TARGET_DESIGNS = 10_000
TARGET_SECONDS = 2.0


def bench(n, repeats, n_steps, seed=2024):
    designs = random_designs(n, seed=seed, appendage="mixed")
    kwargs = dict(dtheta=math.radians(10.0), duration=0.2, n_steps=n_steps)
    result = screen_designs(**designs, **kwargs)                 # warm-up (imports, caches)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = screen_designs(**designs, **kwargs)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times), result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, nargs="+", default=[1_000, TARGET_DESIGNS])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--n-steps", type=int, default=500, help="grid intervals (default 500)")
    parser.add_argument("--check", action="store_true",
                        help=f"exit 1 if {TARGET_DESIGNS} designs take > {TARGET_SECONDS} s")
    args = parser.parse_args(argv)

    print(f"screen_designs benchmark: numpy {np.__version__}, Python {platform.python_version()},"
          f" {os.cpu_count()} CPU(s), load average {os.getloadavg()[0]:.2f}")
    print(f"maneuver: dtheta = 10 deg, T = 0.2 s, q0 = 90 deg; designs: random 'mixed'; "
          f"n_steps = {args.n_steps}; median of {args.repeats}")
    header = (f"{'designs':>9} {'median s':>9} {'min s':>8} {'designs/s':>11} {'singular':>9} "
              f"{'refined':>8} {'target':>12}")
    print(header)
    print("-" * len(header))
    missed = False
    for n in args.designs:
        median, fastest, res = bench(n, args.repeats, args.n_steps)
        refined = int(np.count_nonzero(res.grid > args.n_steps))
        if n == TARGET_DESIGNS:
            ok = median <= TARGET_SECONDS
            missed |= not ok
            target = f"<= {TARGET_SECONDS:g} s {'ok' if ok else 'MISSED'}"
        else:
            target = "-"
        print(f"{n:>9} {median:>9.3f} {fastest:>8.3f} {n / median:>11.0f} "
              f"{int(res.singular.sum()):>9} {refined:>8} {target:>12}")
    return 1 if (args.check and missed) else 0


if __name__ == "__main__":
    sys.exit(main())
