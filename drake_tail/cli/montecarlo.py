"""``drake-tail montecarlo``: flight robustness against model error, lift-off rate error and
measurement noise, on a local process pool or a Dask cluster
(:func:`drake_tail.apps.montecarlo.run_monte_carlo`)."""

import argparse
import math
import os

from drake_tail.apps.montecarlo import run_monte_carlo
from drake_tail.cli.common import (
    CliError,
    add_execution_flags,
    finite,
    print_json,
    print_table,
    scheduler_errors,
)
from drake_tail.cli.flight import add_control_flags, control_fields
from drake_tail.drake.flight import FlightScenario
from drake_tail.model.params import paper_preset

__all__ = ["register", "run"]

DEFAULT_RATE = 1000.0

DESCRIPTION = f"""\
Monte Carlo robustness of the flight phase (see `drake-tail flight`): per sample, the controller's
m1, l (tail) or rho (wheel), I0 and r are each multiplied by (1 + e), e uniform in
[-E, E] (--model-error E; or normal with std E), the true lift-off pitch rate by (1 + e_rate)
(--rate-error), and the measurements get Gaussian noise of each --noise-levels std [rad]. Every
draw is made up front from --seed and shared by the appendages and noise levels, so the results do
not depend on the scheduling. A flight succeeds when |touchdown pitch error| < --tolerance-deg and
the hinge stayed in its range. Writes OUT/flights.csv (every input and output, one row per
flight), OUT/statistics.csv, OUT/touchdown_error_histogram.png and OUT/success_rate.png.
Control defaults to {DEFAULT_RATE:g} Hz sampled control."""


def _noise_levels(text):
    try:
        levels = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: give comma-separated noise stds in rad, e.g. 0,0.005,0.01") from None
    if not levels or any(not (math.isfinite(v) and v >= 0) for v in levels):
        raise argparse.ArgumentTypeError(f"{text!r}: each noise level must be a number >= 0 rad")
    return levels


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "montecarlo", help="flight robustness study (model error, noise) on a pool or Dask",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    group = parser.add_argument_group("study")
    group.add_argument("--samples", type=int, default=20,
                       help="flights per appendage and noise level (20)")
    group.add_argument("--seed", type=int, default=0, help="the study's seed (0)")
    group.add_argument("--appendage", choices=("tail", "wheel", "both"), default="both",
                       help="paper tail, paper wheel or both (default both)")
    group.add_argument("--noise-levels", type=_noise_levels, default=(0.0, 0.005, 0.01, 0.02, 0.04),
                       metavar="A,B,...", help="angle-noise stds [rad] (0,0.005,0.01,0.02,0.04)")
    group.add_argument("--model-error", type=float, default=0.1,
                       help="relative model-error level of the controller's parameters (0.1)")
    group.add_argument("--rate-error", type=float, default=0.1,
                       help="relative error level of the lift-off pitch rate (0.1)")
    group.add_argument("--distribution", choices=("uniform", "normal"), default="uniform",
                       help="error distribution (uniform in [-E, E], or normal with std E)")
    group.add_argument("--tolerance-deg", type=float, default=1.0,
                       help="success tolerance on |touchdown pitch error| [deg] (1)")
    add_control_flags(parser, default_rate=DEFAULT_RATE)
    add_execution_flags(parser, default_out="montecarlo", json_help="print the statistics as JSON")
    parser.set_defaults(func=run)


def run(args) -> int:
    if args.samples < 1:
        raise CliError(f"--samples = {args.samples}: accepted range >= 1")
    if args.processes is not None and args.processes < 1:
        raise CliError(f"--processes = {args.processes}: accepted range >= 1")
    finite("--model-error", args.model_error, nonnegative=True)
    finite("--rate-error", args.rate_error, nonnegative=True)
    finite("--tolerance-deg", args.tolerance_deg, positive=True)
    if not 0 <= args.seed < 2 ** 63:
        raise CliError(f"--seed = {args.seed}: accepted range >= 0")
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise CliError(f"--out {args.out}: exists and is not a folder")
    fields = control_fields(args, default_rate=DEFAULT_RATE)
    appendages = ("tail", "wheel") if args.appendage == "both" else (args.appendage,)
    with scheduler_errors(args.scheduler):
        # Check the shared scenario once here, so a bad flag is an error and not N failed rows.
        for appendage in appendages:
            FlightScenario(params=paper_preset(appendage), **fields).resolved()
        result = run_monte_carlo(
            args.out, samples=args.samples, seed=args.seed, appendages=appendages,
            noise_levels=args.noise_levels, model_error=args.model_error,
            rate_error=args.rate_error, distribution=args.distribution,
            tolerance=math.radians(args.tolerance_deg), scheduler=args.scheduler,
            processes=args.processes, progress=not args.no_progress, **fields)
    if args.json:
        print_json({"statistics": result.statistics, "wall_time": result.wall_time,
                    "files": {key: str(value) for key, value in result.files.items()}})
        return 0
    print(f"drake-tail montecarlo: {len(result.rows)} flights in {result.wall_time:.1f} s; "
          f"tables and plots in {args.out}")
    for group in result.statistics:
        print_table([
            ("samples", group["samples"], ""),
            ("success_rate", group["success_rate"], ""),
            ("hinge_out_of_range", group["hinge_out_of_range"], "flights"),
            ("failed_flights", group["failed_flights"], "flights"),
            ("pitch_error_mean", group["pitch_error_mean"], "rad"),
            ("pitch_error_std", group["pitch_error_std"], "rad"),
            ("pitch_error_abs_p95", group["pitch_error_abs_p95"], "rad"),
            ("peak_torque_median", group["peak_torque_median"], "N m"),
        ], title=f"{group['appendage']}, noise {group['noise']:g} rad:")
    return 0
