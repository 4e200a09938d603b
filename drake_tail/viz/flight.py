"""Plots of flights and Monte Carlo studies (matplotlib ``Figure`` objects, no pyplot: no backend
or global state; the style of :mod:`drake_tail.viz.style`, written with
:func:`drake_tail.io.files.save_figure`).

The success rate's confidence interval is the Wilson score interval
(:func:`success_interval`, through ``scipy.stats.binomtest``): it stays inside [0, 1] and keeps
its coverage for the small samples and the 0 % / 100 % rates a robustness study produces, where
the normal approximation collapses to a zero-width interval.
"""

import math
from pathlib import Path

import numpy as np
from scipy.stats import binomtest

from drake_tail.analysis.monte_carlo import success_statistics
from drake_tail.drake.flight import FlightResult
from drake_tail.model.flight_phase import get_phase
from drake_tail.viz import actuation, style

__all__ = ["plot_flight", "plot_monte_carlo", "success_interval"]


def _flight_name(scenario) -> str:
    """``"extended flight"`` for the cheetah's own phase (its lift-off rate and flight time),
    else ``"flight of T s"``."""
    phase = get_phase(scenario.phase) if scenario.phase is not None else None
    if (phase is not None and math.isclose(scenario.body_rate, phase.body_rate)
            and math.isclose(scenario.vz, phase.liftoff_vertical_speed())):
        return f"{scenario.phase} flight"
    return f"flight of {style.number(scenario.flight_time)} s"


def plot_flight(result: FlightResult, path=None):
    """Six panels of one flight against time [s]: body pitch with the plan and the touchdown
    target; hinge angle with its range; hinge torque applied, commanded (where a limit clipped
    it) and the limit or the motor envelope; motor (rotor) speed, gear ratio x hinge rate, with
    the motor's free speed; the torque-speed plane at the hinge with the motor envelope
    (:func:`drake_tail.model.actuator.hinge_torque_bounds`) when the result carries a motor; and
    the CoM height with the touchdown height.

    Args:
        result: a :class:`~drake_tail.drake.flight.FlightResult`.
        path: write the figure there (format from the suffix), atomically; None: do not write.

    Returns:
        The :class:`matplotlib.figure.Figure`.
    """
    s = result.scenario
    figure, axes = style.new_figure(3, 2, panel=(5.2, 2.9))
    t = np.asarray(result.time)
    ax = axes[0, 0]
    ax.plot(t, np.degrees(result.theta), label="pitch theta")
    ax.plot(t, np.degrees(result.theta_desired), "--", label="plan")
    ax.plot([result.touchdown_time], [math.degrees(s.touchdown_pitch)], "x", color="k", ms=7,
            label="touchdown target")
    ax.set_ylabel(style.label("body pitch", "deg"))
    ax.set_title("body pitch")
    ax = axes[0, 1]
    ax.plot(t, np.degrees(result.q), label="hinge angle q")
    actuation.draw_hinge_range(ax, *actuation.hinge_range_of(result))
    ax.set_ylabel(style.label("hinge angle", "deg"))
    ax.set_title("hinge angle")
    ax = axes[1, 0]
    actuation.draw_torque(ax, result)
    ax.set_ylabel(style.label("hinge torque", "N m"))
    ax.set_title("hinge torque")
    ax = axes[1, 1]
    actuation.draw_rotor_speed(ax, result)
    ax.set_ylabel(actuation.rotor_speed_label(result))
    ax.set_title("rotor speed")
    actuation.draw_torque_speed(axes[2, 0], result)
    axes[2, 0].set_title("torque-speed plane at the hinge")
    ax = axes[2, 1]
    ax.plot(t, result.com[:, 1], label="system CoM height")
    style.limit_line(ax, s.touchdown_height, color="k", ls=":", label="touchdown height")
    ax.set_ylabel(style.label("CoM height z", "m"))
    ax.set_title("system CoM")
    for ax in (axes[0, 0], axes[0, 1], axes[1, 0], axes[1, 1], axes[2, 1]):
        ax.set_xlabel(style.label("time", "s"))
    for ax in axes.ravel():
        style.legend(ax)
    summary = result.summary()
    causes = summary.get("failure_causes")
    verdict = ("" if causes is None else "succeeded; " if not causes else
               "FAILED (" + ", ".join(_CAUSES.get(c, c) for c in causes) + "); ")
    figure.suptitle(f"{_flight_name(s)}, {s.params.appendage}: {verdict}"
                    "touchdown pitch error "
                    f"{style.number(math.degrees(summary['touchdown_pitch_error']))} deg, hinge "
                    f"{'in' if summary['hinge_in_range'] else 'OUT OF'} range"
                    + ("" if not actuation.was_clipped(result) else
                       ", torque limit hit" if actuation.motor_of(result) is None else
                       ", motor envelope hit"),
                    fontsize=10)
    style.save(figure, path)
    return figure


def success_interval(successes: int, samples: int, confidence: float = 0.95):
    """Wilson score interval of a success rate (``scipy.stats.binomtest(...).proportion_ci``).

    Args:
        successes: flights that succeeded (0 <= successes <= samples).
        samples: flights (>= 0; an empty group gives ``(nan, nan)``).
        confidence: confidence level, in (0, 1).

    Returns:
        ``(low, high)`` bounds of the success rate [-].
    """
    if samples == 0:
        return math.nan, math.nan
    ci = binomtest(int(successes), int(samples)).proportion_ci(confidence_level=confidence,
                                                               method="wilson")
    return float(ci.low), float(ci.high)


def _touchdown_histograms(rows, appendages, levels):
    """One panel per (noise level, appendage): a histogram of the touchdown pitch error [deg]
    on bins shared by every panel, the tolerance band, and in the title how many flights
    succeeded and why the others failed."""
    ran = [r for r in rows if not r.get("error")]
    tolerance = math.degrees(float(rows[0]["tolerance"]))
    errors = [math.degrees(r["touchdown_pitch_error"]) for r in ran]
    low, high = (min(errors + [-tolerance]), max(errors + [tolerance]))
    span = high - low
    edges = np.linspace(low - 0.02 * span, high + 0.02 * span, 31)
    figure, axes = style.new_figure(len(levels), len(appendages), panel=(4.6, 1.7),
                                    sharex=True)
    for row, level in enumerate(levels):
        for col, appendage in enumerate(appendages):
            ax = axes[row, col]
            group = [r for r in rows
                     if r["appendage"] == appendage and float(r["noise"]) == level]
            values = [math.degrees(r["touchdown_pitch_error"]) for r in group
                      if not r.get("error")]
            ax.axvspan(-tolerance, tolerance, color=style.FEASIBLE_COLOR, alpha=0.12, lw=0,
                       label=f"within ±{style.number(tolerance)} deg")
            if values:
                ax.hist(values, bins=edges, color="C0", label="flights")
            succeeded = sum(bool(r["success"]) for r in group)
            ax.set_title(f"{appendage}, noise {style.number(level)} rad: {succeeded} of "
                         f"{len(group)} succeeded\n{_failures(group, tolerance)}", fontsize=8)
            ax.set_ylabel(style.label("flights", "-"))
            ax.set_xlim(edges[0], edges[-1])
    for ax in axes[-1]:
        ax.set_xlabel(style.label("touchdown pitch error", "deg"))
    style.figure_legend(figure, axes)
    return figure


_CAUSES = {"pitch": "pitch error", "body_rate": "body rate", "motor": "motor envelope",
           "hinge": "hinge range", "error": "did not run"}


def _failures(group, tolerance_deg) -> str:
    """Why the flights of ``group`` failed, counted per cause (a flight may fail several
    checks): the rows' ``failure_cause`` (``"pitch+hinge"``) where they carry it, else the pitch
    tolerance and the hinge range."""
    counts = {}
    for row in group:
        if row["success"]:
            continue
        cause = row.get("failure_cause")
        if cause is None:
            parts = [] if not row.get("error") else ["error"]
            if not parts and abs(math.degrees(row["touchdown_pitch_error"])) >= tolerance_deg:
                parts.append("pitch")
            if not parts and not row.get("hinge_in_range", True):
                parts.append("hinge")
            cause = "+".join(parts) or "other"
        for part in cause.split("+"):
            counts[part] = counts.get(part, 0) + 1
    if not counts:
        return "no failure"
    return "failed: " + ", ".join(f"{n} {_CAUSES.get(c, c)}" for c, n in counts.items())


def _success_rates(rows, appendages):
    statistics = success_statistics(rows)
    figure, axes = style.new_figure(1, 1, panel=(6.0, 4.0))
    ax = axes[0, 0]
    markers = ("o", "s", "^", "D")
    levels = sorted({g["noise"] for g in statistics})
    step = min(np.diff(levels)) if len(levels) > 1 else 1.0
    for k, appendage in enumerate(appendages):
        group = [g for g in statistics if g["appendage"] == appendage]
        noise = np.array([g["noise"] for g in group])
        rate = np.array([g["success_rate"] for g in group])
        bounds = np.array([success_interval(g["successes"], g["samples"]) for g in group])
        color = f"C{k}"
        shift = 0.08 * step * (k - (len(appendages) - 1) / 2)   # side by side, no overlap
        ax.vlines(noise + shift, bounds[:, 0], bounds[:, 1], color=color, lw=2.5, alpha=0.45,
                  label=f"{appendage}: 95 % interval (Wilson)")
        samples = sorted({g["samples"] for g in group})
        ax.plot(noise + shift, rate, "-", marker=markers[k % len(markers)], color=color,
                label=f"{appendage} ({'/'.join(str(n) for n in samples)} flights per level)")
    ax.set_xlabel(style.label("angle measurement noise std", "rad"))
    ax.set_ylabel(style.label("success rate", "-"))
    ax.set_ylim(-0.03, 1.03)
    tolerance = style.number(math.degrees(float(rows[0]["tolerance"])))
    ax.set_title(f"success: |touchdown pitch error| < {tolerance} deg and every other check "
                 "passed", fontsize=10)
    style.legend(ax, loc="lower left")
    return figure


def plot_monte_carlo(rows, out_dir=None) -> dict:
    """The Monte Carlo study's figures:

    * ``touchdown_error_histogram.png``: one histogram per noise level (rows) and appendage
      (columns) of the touchdown pitch error [deg], shared bins, the tolerance band shaded, the
      count within tolerance in each title (readable for any number of noise levels: no
      overlapping bars);
    * ``success_rate.png``: success rate against the noise level, per appendage, with its 95 %
      Wilson interval (:func:`success_interval`).

    Args:
        rows: :func:`drake_tail.analysis.monte_carlo.monte_carlo` rows (non-empty).
        out_dir: write both figures into this folder; None: return the figures.

    Returns:
        ``{"histogram": path, "success_rate": path}`` when written, else
        ``{"histogram": Figure, "success_rate": Figure}``.
    """
    if not rows:
        raise ValueError("rows: need at least one Monte Carlo row")
    appendages = sorted({r["appendage"] for r in rows})
    levels = sorted({float(r["noise"]) for r in rows})
    figures = {"histogram": _touchdown_histograms(rows, appendages, levels),
               "success_rate": _success_rates(rows, appendages)}
    if out_dir is None:
        return figures
    names = {"histogram": "touchdown_error_histogram.png", "success_rate": "success_rate.png"}
    return {key: style.save(fig, Path(out_dir) / names[key]) for key, fig in figures.items()}
