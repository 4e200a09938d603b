"""Plots of flights and Monte Carlo studies (matplotlib ``Figure`` objects, no pyplot: no backend
or global state; written with :func:`drake_tail.io.files.save_figure`)."""

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from drake_tail.analysis.monte_carlo import success_statistics
from drake_tail.drake.flight import FlightResult
from drake_tail.io.files import save_figure

__all__ = ["plot_flight", "plot_monte_carlo"]

def _save_figure(figure, path):
    return save_figure(figure, path, dpi=120)


def plot_flight(result: FlightResult, path) -> "object":
    """Pitch (with the plan), hinge angle (with its range), torque and CoM height against time;
    written to ``path`` (PNG)."""
    s = result.scenario
    figure = Figure(figsize=(7, 9))
    axes = figure.subplots(4, 1, sharex=True)
    t = result.time
    axes[0].plot(t, np.degrees(result.theta), label="theta")
    axes[0].plot(t, np.degrees(result.theta_desired), "--", label="plan")
    axes[0].set_ylabel("pitch [deg]")
    axes[0].legend(loc="best")
    axes[1].plot(t, np.degrees(result.q), label="q")
    for bound in (s.q_min, s.q_max):
        if math.isfinite(bound):
            axes[1].axhline(math.degrees(bound), color="r", lw=0.8, ls=":")
    axes[1].set_ylabel("hinge [deg]")
    axes[2].plot(t, result.applied_torque, label="applied")
    axes[2].set_ylabel("torque [N m]")
    axes[3].plot(t, result.com[:, 1])
    axes[3].axhline(s.touchdown_height, color="k", lw=0.8, ls=":")
    axes[3].set_ylabel("CoM z [m]")
    axes[3].set_xlabel("time [s]")
    summary = result.summary()
    figure.suptitle(f"{s.phase or 'custom'} flight, {s.params.appendage}: touchdown pitch error "
                    f"{math.degrees(summary['touchdown_pitch_error']):.3g} deg, hinge "
                    f"{'in' if summary['hinge_in_range'] else 'OUT OF'} range", fontsize=10)
    figure.tight_layout()
    _save_figure(figure, path)
    return path


def plot_monte_carlo(rows, out_dir) -> dict:
    """``touchdown_error_histogram.png`` (touchdown pitch error [deg] per appendage and noise
    level) and ``success_rate.png`` (success rate against noise level) in ``out_dir``."""
    out_dir = Path(out_dir)
    ran = [r for r in rows if not r.get("error")]
    appendages = sorted({r["appendage"] for r in rows})
    levels = sorted({float(r["noise"]) for r in rows})
    figure = Figure(figsize=(5 * len(appendages), 4))
    axes = figure.subplots(1, len(appendages), squeeze=False)
    for ax, appendage in zip(axes[0], appendages):
        everything = [math.degrees(r["touchdown_pitch_error"]) for r in ran
                      if r["appendage"] == appendage]
        if everything:  # common bins for every noise level
            low, high = min(everything), max(everything)
            span = high - low or max(abs(high), 1e-6)
            edges = np.linspace(low - 0.02 * span, high + 0.02 * span, 31)
        for level in levels:
            errors = [math.degrees(r["touchdown_pitch_error"]) for r in ran
                      if r["appendage"] == appendage and float(r["noise"]) == level]
            if errors:
                ax.hist(errors, bins=edges, alpha=0.5, label=f"noise {level:g} rad")
        tolerance = math.degrees(float(rows[0]["tolerance"]))
        for x in (-tolerance, tolerance):
            ax.axvline(x, color="r", lw=0.8, ls=":")
        ax.set_title(appendage)
        ax.set_xlabel("touchdown pitch error [deg]")
        ax.set_ylabel("flights")
        ax.legend(fontsize=8)
    figure.tight_layout()
    files = {"histogram": _save_figure(figure, out_dir / "touchdown_error_histogram.png")}
    statistics = success_statistics(rows)
    figure = Figure(figsize=(6, 4))
    ax = figure.subplots()
    for appendage in appendages:
        group = [g for g in statistics if g["appendage"] == appendage]
        ax.plot([g["noise"] for g in group], [g["success_rate"] for g in group], "o-",
                label=appendage)
    ax.set_xlabel("angle measurement noise std [rad]")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title(f"|touchdown pitch error| < {math.degrees(float(rows[0]['tolerance'])):g} deg "
                 "and hinge in range")
    ax.legend()
    figure.tight_layout()
    files["success_rate"] = _save_figure(figure, out_dir / "success_rate.png")
    return files
