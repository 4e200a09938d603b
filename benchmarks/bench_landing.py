"""Landing speed: one planar landing (0.3 s flight + 0.5 s stance) and a small landing study,
printed as a table (targets: one landing <= 0.25 s wall; a 1,000-landing study <= 3 min on 2
cores; one landing of the full 12-joint quadruped of ``urdf/quadruped.urdf`` in 3D <= 1.5 s,
its model read and the plant built inside the timed call). One landing is timed as the best of a few
runs, with its CPU time beside the wall time: on a loaded machine the CPU time is the figure a
quiet machine's wall time approaches.

Run: ``python benchmarks/bench_landing.py [--samples N]``.
"""

import argparse
import resource
import time

from drake_tail.analysis.landing_study import landing_study
from drake_tail.drake.legged.landing import clear_diagram_cache, simulate_landing
from drake_tail.drake.robot_model.full_landing import simulate_full_landing
from drake_tail.io.model_import import model_file, prepare_model
from drake_tail.io.robot_file import shipped_robot

FLIGHT = dict(phase=None, body_rate=0.0, time_of_flight=0.3)


def _cpu() -> float:
    """CPU seconds of this process and its finished children (the pool's workers)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--samples", type=int, default=2, help="landings per study point")
    parser.add_argument("--repeats", type=int, default=10, help="timed runs of one landing")
    args = parser.parse_args()
    robot = shipped_robot("paper_tail")
    rows = []
    for appendage in ("tail", "wheel", "none"):
        member = robot if appendage != "wheel" else shipped_robot("paper_wheel")
        simulate_landing(robot=member, appendage=appendage, **FLIGHT)  # warm-up
        for reuse in (False, True):
            walls, cpus = [], []
            for _ in range(args.repeats):
                if not reuse:
                    clear_diagram_cache()
                start, cpu = time.perf_counter(), time.process_time()
                result = simulate_landing(robot=member, appendage=appendage, **FLIGHT)
                walls.append(time.perf_counter() - start)
                cpus.append(time.process_time() - cpu)
            how = "Diagrams kept from the last landing" if reuse else "Diagrams built"
            rows.append((f"one planar landing ({appendage}, {'reused' if reuse else 'built'})",
                         f"{min(walls):.3f} s",
                         f"best of {args.repeats} (median {sorted(walls)[len(walls) // 2]:.3f} "
                         f"s); CPU {min(cpus):.3f} s; {how}; simulated "
                         f"{result.time[-1]:.2f} s", "<= 0.25 s"))
    errors = (-1.0, -0.5, 0.0, 0.5, 1.0)
    n = 3 * len(errors) * args.samples
    start, cpu = time.perf_counter(), _cpu()
    landing_study(robot=robot, rate_errors=errors, samples=args.samples, processes=2, **FLIGHT)
    wall, cpu = time.perf_counter() - start, _cpu() - cpu
    rows.append((f"landing study, {n} landings, 2 processes", f"{wall:.1f} s",
                 f"{wall / n:.3f} s per landing; 1,000 -> {1000 * wall / n / 60:.1f} min; CPU "
                 f"{cpu / n:.3f} s per landing (with the workers' start): 1,000 on 2 cores -> "
                 f"{1000 * cpu / n / 2 / 60:.1f} min", "1,000 <= 3 min"))
    quadruped = shipped_robot("quadruped")

    def full_landing():
        source = prepare_model(model_file(quadruped.model.path),
                               package_paths=dict(quadruped.model.package_paths))
        return simulate_full_landing(robot=quadruped, source=source, **FLIGHT).result

    full_landing()  # warm-up
    walls, cpus = [], []
    for _ in range(args.repeats):
        start, cpu = time.perf_counter(), time.process_time()
        result = full_landing()
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - cpu)
    rows.append(("one full 12-joint quadruped landing (3D)", f"{min(walls):.3f} s",
                 f"best of {args.repeats}; CPU {min(cpus):.3f} s; simulated "
                 f"{result.time[-1]:.2f} s at {result.scenario.plant.time_step:g} s steps",
                 "<= 1.5 s"))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    print("  ".join(h.ljust(w) for h, w in zip(("case", "wall", "detail", "target"), widths)))
    for row in rows:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths)))


if __name__ == "__main__":
    main()
