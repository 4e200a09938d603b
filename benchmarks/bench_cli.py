"""Time the command line's start-up and two short runs; print a table.

    python benchmarks/bench_cli.py              # median of 5 runs per row
    python benchmarks/bench_cli.py --runs 11

Each row is the wall time of a fresh ``drake-tail ...`` subprocess (the installed console script
next to this interpreter, else ``python -m drake_tail.cli``), from start to exit, so it includes
the interpreter's own start-up (printed first, as ``python -c pass``). The rows: ``--help``, each
``SUB --help`` (and the ``spatial`` subcommands'), ``holonomy`` (symbolic classification of the
paper's tail, the lightest run) and a short maneuver (``maneuver --duration 0.05``: imports pydrake,
builds the Diagram, simulates 50 ms). The target for every ``--help`` row is under 0.5 s on the
2-core development machine when it is otherwise idle (a loaded machine scales every row, the bare
interpreter's too). Times are medians over ``--runs`` runs after one untimed warm-up per row
(which fills the file-system cache).
"""

import argparse
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

SUBCOMMANDS = ("holonomy", "maneuver", "reproduce", "design", "sweep", "optimize", "flight",
               "montecarlo", "spatial", "spatial cone", "spatial maneuver", "spatial reorient")


def _command() -> list:
    script = Path(sys.executable).with_name("drake-tail")
    if script.exists():
        return [str(script)]
    found = shutil.which("drake-tail")
    return [found] if found else [sys.executable, "-m", "drake_tail.cli"]


def _median_s(argv, runs: int) -> float:
    subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="runs per row (median; default 5)")
    args = parser.parse_args(argv)
    cli = _command()
    rows = [("python -c pass", [sys.executable, "-c", "pass"]),
            ("drake-tail --help", cli + ["--help"])]
    rows += [(f"drake-tail {sub} --help", cli + sub.split() + ["--help"]) for sub in SUBCOMMANDS]
    rows += [("drake-tail holonomy", cli + ["holonomy"]),
             ("drake-tail maneuver --duration 0.05", cli + ["maneuver", "--duration", "0.05"])]
    width = max(len(name) for name, _ in rows)
    print(f"{'command':<{width}}  median wall [s] ({args.runs} runs)")
    for name, command in rows:
        print(f"{name:<{width}}  {_median_s(command, args.runs):.3f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
