"""Monte Carlo throughput: the batch engine against the Drake flight Diagram, sample by sample.

The study: the paper's tail in the extended flight phase of Table I (0.08 s, omega = -3.05 rad/s),
body-angle control at 1 kHz with a zero-order hold, angle noise 0.005 rad (rates 0.005 sqrt(kp)
rad/s), the controller's m1, l, I0, r and the lift-off rate each +-10 % (uniform), seed 2024.

1. ``--samples`` flights (default 10,000) on the batch engine
   (``monte_carlo(engine="batch")``, chunks of ``--chunk-size`` on a local pool of
   ``--processes``), wall time including the pool's start;
2. the first ``--drake-samples`` of them (default 200; the same draws: a sample's draws do not
   depend on how many follow) on the Drake Diagram (``engine="drake"``, same pool);
3. the rates [flights/s], their ratio, and the largest differences between the two engines on
   the common samples: touchdown pitch and hinge angle [rad], peak torque [N m], verdicts.

Targets: 10,000 flights in <= 10 s; batch >= 100x the Drake engine per flight; touchdown pitch
within 1e-6 rad. ``--check`` makes the exit code 1 when a target is missed.

    python benchmarks/bench_montecarlo.py [--samples 10000] [--drake-samples 200] [--check]
"""

import argparse
import math
import os
import platform
import sys
import time

from drake_tail.analysis.batch import DEFAULT_MAX_STEP
from drake_tail.analysis.monte_carlo import DEFAULT_CHUNK_SIZE, monte_carlo

STUDY = dict(seed=2024, appendages=("tail",), noise_levels=(0.005,), model_error=0.1,
             rate_error=0.1, phase="extended", control_rate=1000.0)
TARGET_SECONDS = 10.0
TARGET_RATIO = 100.0
TARGET_PITCH = 1e-6


def compare(batch_rows, drake_rows) -> dict:
    """Largest |batch - drake| over the common samples (rows in the same order)."""
    out = {"pitch": 0.0, "hinge": 0.0, "peak_torque": 0.0, "verdicts": 0, "failed": 0}
    for b, d in zip(batch_rows, drake_rows):
        assert (b["sample"], b["noise"]) == (d["sample"], d["noise"])
        if b["error"] or d["error"]:
            out["failed"] += 1
            continue
        out["pitch"] = max(out["pitch"], abs(b["touchdown_pitch_error"]
                                             - d["touchdown_pitch_error"]))
        out["hinge"] = max(out["hinge"], abs(b["touchdown_hinge_angle"]
                                             - d["touchdown_hinge_angle"]))
        out["peak_torque"] = max(out["peak_torque"], abs(b["peak_torque"] - d["peak_torque"]))
        out["verdicts"] += (b["success"], b["failure_cause"]) != (d["success"],
                                                                   d["failure_cause"])
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--drake-samples", type=int, default=200)
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK_SIZE)
    parser.add_argument("--max-step", type=float, default=DEFAULT_MAX_STEP)
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args(argv)

    start = time.perf_counter()
    batch = monte_carlo(engine="batch", samples=args.samples, chunk_size=args.chunk_size,
                        max_step=args.max_step, processes=args.processes, progress=False,
                        **STUDY)
    t_batch = time.perf_counter() - start
    start = time.perf_counter()
    drake = monte_carlo(engine="drake", samples=args.drake_samples, processes=args.processes,
                        progress=False, **STUDY)
    t_drake = time.perf_counter() - start
    diff = compare(batch.rows[:args.drake_samples], drake.rows)
    rate_batch, rate_drake = args.samples / t_batch, args.drake_samples / t_drake
    ratio = rate_batch / rate_drake
    stats = batch.statistics[0]

    print(f"Monte Carlo, paper tail, extended phase, 1 kHz, noise 0.005 rad, +-10 % model and "
          f"rate error; {args.processes} processes on {os.cpu_count()} CPUs "
          f"({platform.processor() or platform.machine()}), Python {platform.python_version()}")
    print(f"{'engine':<8} {'flights':>8} {'wall [s]':>9} {'flights/s':>10}")
    print(f"{'batch':<8} {args.samples:>8} {t_batch:>9.2f} {rate_batch:>10.1f}")
    print(f"{'drake':<8} {args.drake_samples:>8} {t_drake:>9.2f} {rate_drake:>10.2f}")
    print(f"ratio batch / drake per flight: {ratio:.0f}x")
    print(f"batch: success rate {stats['success_rate']:.4f}, |pitch error| p95 "
          f"{math.degrees(stats['pitch_error_abs_p95']):.3f} deg; RK4 step {args.max_step:g} s")
    print(f"largest batch - drake difference over {args.drake_samples} samples: touchdown pitch "
          f"{diff['pitch']:.2e} rad, hinge angle {diff['hinge']:.2e} rad, peak torque "
          f"{diff['peak_torque']:.2e} N m; verdicts differing: {diff['verdicts']}, failed "
          f"flights: {diff['failed']}")
    checks = [(f"{args.samples} flights <= {TARGET_SECONDS:g} s", t_batch <= TARGET_SECONDS
               or args.samples != 10_000),
              (f"ratio >= {TARGET_RATIO:g}x", ratio >= TARGET_RATIO),
              (f"pitch difference <= {TARGET_PITCH:g} rad", diff["pitch"] <= TARGET_PITCH)]
    for name, ok in checks:
        print(f"target {name}: {'met' if ok else 'MISSED'}")
    if args.check and not all(ok for _, ok in checks):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
