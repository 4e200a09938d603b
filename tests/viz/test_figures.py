"""Every figure the package makes (the CLI's plots and the paper's figures), rendered and checked
through matplotlib's objects by tests/viz/figure_checks.check_figure: every plotted line in a
legend, limit lines and shaded regions inside the axes, units on the axis labels, plain tick
labels on log axes, no over-long numbers. Plus what each figure must show: the motor-speed panel
and the motor envelope (against drake_tail.model.actuator.hinge_torque_bounds), the commanded
torque and the limits, the hinge positions of a sweep, the Monte Carlo success interval (against
the Wilson formula written out). The formula-vs-simulation figure is checked in
tests/viz/test_design_plots.py (its deviations fixture)."""

import math

import numpy as np
import pytest
from scipy.stats import norm

from drake_tail.analysis.monte_carlo import monte_carlo
from drake_tail.analysis.sweeps import run_sweep
from drake_tail.apps.reproduce import PaperSetup, cheetah_table, phase_requirements
from drake_tail.drake.flight import simulate_flight
from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.drake.maneuver import simulate
from drake_tail.drake.tracking import track_optimal
from drake_tail.drake.trajopt import optimize_maneuver
from drake_tail.model.actuator import Motor, hinge_torque_bounds
from drake_tail.model.limits import ActuatorLimits
from drake_tail.model.params import paper_tail, paper_wheel
from drake_tail.model.robot_hardware import HingeRange
from drake_tail.viz import actuation, design, figures, flight, maneuver, optimal
from tests.viz.figure_checks import check_figure

MANEUVER = dict(dtheta=math.radians(10.0), duration=0.2, log_period=2e-3)


# A geared motor the paper's wheel saturates: 40 N m stall, 40 rad/s free speed at the hinge.
GEARED = Motor(stall_torque=4.0, free_speed=400.0, gear_ratio=10.0)


@pytest.fixture(scope="module")
def maneuvers():
    tail = simulate(params=paper_tail(0.4), **MANEUVER)
    limited = simulate(params=paper_wheel(0.4), torque_limit=20.0, **MANEUVER)
    return tail, limited


@pytest.fixture(scope="module")
def flights():
    tail = simulate_flight(FlightScenario())
    wheel = simulate_flight(FlightScenario(params=paper_wheel(), torque_limit=30.0))
    return tail, wheel


# ------------------------------------------------------------------------------ maneuver
def test_maneuver_figure(maneuvers):
    check_figure(maneuver.plot_maneuver(maneuvers[1]))
    fig = maneuver.plot_maneuver(list(maneuvers), labels=["tail", "wheel 20 N m"])
    check_figure(fig)
    torque = fig.axes[2]
    labels = [line.get_label() for line in torque.get_lines()]
    assert any(text.startswith("wheel 20 N m (commanded)") for text in labels)
    limits = [line for line in torque.get_lines() if line.get_label().startswith("torque limit")]
    assert sorted(line.get_ydata()[0] for line in limits) == [-20.0, 20.0]
    shown = {t.get_text() for t in torque.get_legend().get_texts()}
    assert {"torque limit ±20 N m"} <= shown
    assert any(text.startswith("wheel 20 N m (commanded)") for text in shown)


def test_maneuver_with_a_motor():
    """The torque panel draws the motor envelope at the logged hinge rate
    (hinge_torque_bounds), the speed panel the rotor speed (gear ratio x hinge rate) and the
    free speed, the hinge panel the hinge range."""
    result = simulate(params=paper_wheel(0.4), motor=GEARED,
                      hinge=HingeRange(q_min=-math.radians(170), q_max=math.radians(100)),
                      **MANEUVER)
    assert result.summary()["motor_envelope_exceeded"]
    fig = maneuver.plot_maneuver(result, labels=["geared wheel"])
    check_figure(fig)
    lower, upper = hinge_torque_bounds(GEARED, result.qdot)
    envelope = [line for line in fig.axes[2].get_lines()
                if line.get_label() == "geared wheel: motor envelope at the hinge rate"]
    assert len(envelope) == 2
    np.testing.assert_allclose(envelope[0].get_ydata(), upper)
    np.testing.assert_allclose(envelope[1].get_ydata(), lower)
    applied = fig.axes[2].get_lines()[0].get_ydata()
    assert np.all(applied <= upper + 1e-6 * 40.0) and np.all(applied >= lower - 1e-6 * 40.0)
    speed = fig.axes[3].get_lines()[0]
    np.testing.assert_allclose(speed.get_ydata(), 10.0 * result.qdot)
    assert "10 x hinge rate" in fig.axes[3].get_ylabel()
    free = [line.get_ydata()[0] for line in fig.axes[3].get_lines()
            if line.get_label().startswith("motor free speed")]
    assert sorted(free) == [-400.0, 400.0]
    stops = [line.get_ydata()[0] for line in fig.axes[1].get_lines()
             if line.get_label().startswith("hinge range")]
    assert sorted(stops) == pytest.approx([-170.0, 100.0])


def test_commanded_torque_far_beyond_the_limit_is_said(maneuvers):
    """The wheel's command peaks far above its 20 N m limit: drawn to 3x the view's scale, the
    peak stated in the label, so the applied torque stays readable."""
    fig = maneuver.plot_maneuver(maneuvers[1], labels=["wheel"])
    line = next(ln for ln in fig.axes[2].get_lines() if ln.get_label().startswith("wheel (comm"))
    peak = np.max(np.abs(maneuvers[1].commanded_torque))
    assert peak > 100.0
    assert np.max(np.abs(line.get_ydata())) == pytest.approx(60.0)
    assert f"peak {peak:.0f} N m" in line.get_label()


# -------------------------------------------------------------------------------- flight
def test_flight_figures(flights, tmp_path):
    for result in flights:
        fig = flight.plot_flight(result, tmp_path / "flight.png")
        check_figure(fig)
        assert len(fig.axes) == 6
        titles = [ax.get_title() for ax in fig.axes]
        assert "rotor speed" in titles and "torque-speed plane at the hinge" in titles
    assert (tmp_path / "flight.png").read_bytes()[:4] == b"\x89PNG"
    wheel = flight.plot_flight(flights[1])
    assert "torque limit hit" in wheel._suptitle.get_text()


def test_flight_motor_envelope():
    result = simulate_flight(FlightScenario(params=paper_wheel(), motor=GEARED))
    fig = flight.plot_flight(result)
    check_figure(fig)
    plane = next(ax for ax in fig.axes if ax.get_title() == "torque-speed plane at the hinge")
    envelope = [ln for ln in plane.get_lines() if ln.get_label().startswith("motor envelope")]
    assert len(envelope) == 2
    w = envelope[0].get_xdata()
    lower, upper = hinge_torque_bounds(GEARED, w)
    np.testing.assert_allclose(envelope[0].get_ydata(), upper)
    np.testing.assert_allclose(envelope[1].get_ydata(), lower)
    # The run's operating points lie inside the envelope (at their own hinge rate).
    applied = next(ln for ln in plane.get_lines() if ln.get_label() == "applied torque")
    low, high = hinge_torque_bounds(GEARED, applied.get_xdata())
    assert np.all(applied.get_ydata() <= high + 1e-6)
    assert np.all(applied.get_ydata() >= low - 1e-6)
    speed = next(ax for ax in fig.axes if ax.get_title() == "rotor speed")
    np.testing.assert_allclose(speed.get_lines()[0].get_ydata(), 10.0 * result.qdot)
    np.testing.assert_allclose(actuation.rotor_speed_of(result), 10.0 * result.qdot)


# ---------------------------------------------------------------------------- Monte Carlo
@pytest.fixture(scope="module")
def mc_rows():
    """A real study on the batch engine: 20 flights per appendage and each of the 5 default
    noise levels (seeded), 1 kHz sampled control."""
    return monte_carlo(samples=20, seed=0, processes=1, progress=False,
                       control_rate=1000.0).rows


def test_monte_carlo_figures(mc_rows, tmp_path):
    rows = mc_rows
    figs = flight.plot_monte_carlo(rows)
    for fig in figs.values():
        check_figure(fig)
    histogram = figs["histogram"]
    assert len(histogram.axes) == 10          # one panel per noise level and appendage
    for ax in histogram.axes:                 # no overlapping translucent bars: one histogram
        assert len(ax.containers) <= 1
    files = flight.plot_monte_carlo(rows, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["success_rate.png",
                                                          "touchdown_error_histogram.png"]
    assert set(files) == {"histogram", "success_rate"}


def test_success_rate_carries_the_wilson_interval(mc_rows):
    rows = mc_rows
    fig = flight.plot_monte_carlo(rows)["success_rate"]
    ax = fig.axes[0]
    band = next(c for c in ax.collections if c.get_label() == "tail: 95 % interval (Wilson)")
    segments = band.get_segments()
    tail = [r for r in rows if r["appendage"] == "tail"]
    for segment, level in zip(segments, sorted({r["noise"] for r in rows})):
        group = [r for r in tail if r["noise"] == level]
        n, k = len(group), sum(r["success"] for r in group)
        p, z = k / n, norm.ppf(0.975)
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        np.testing.assert_allclose(sorted(segment[:, 1]), [centre - half, centre + half],
                                   atol=1e-12)


def test_success_interval():
    assert flight.success_interval(20, 20)[1] == pytest.approx(1.0)
    low, high = flight.success_interval(0, 20)
    assert low == pytest.approx(0.0, abs=1e-15) and 0.1 < high < 0.2   # not a zero-width band
    assert all(math.isnan(v) for v in flight.success_interval(0, 0))


# -------------------------------------------------------------------------------- sweeps
@pytest.fixture(scope="module")
def sweeps():
    grid = run_sweep(grid={"m1": [0.5, 1.0, 1.5, 2.0], "size": [0.1, 0.2, 0.3],
                           "r": list(np.linspace(0.0, 0.3, 4))},
                     appendages=("wheel",), torque_limit=50.0, speed_limit=60.0,
                     progress=False)
    random = run_sweep(samples=40, torque_limit=50.0, speed_limit=60.0, verify=2, processes=1,
                       progress=False)
    return grid, random


def test_sweep_figures(sweeps):
    grid, random = sweeps
    for result, limits in ((grid, dict(torque_limit=50.0, speed_limit=60.0)),
                           (random, dict(torque_limit=50.0, speed_limit=60.0)),
                           (random, {})):
        figs = design.plot_sweep(result.screening, verification=result.verification, **limits)
        for fig in figs.values():
            check_figure(fig)
    # The wheel grid: every design needs more than the 50 N m limit, which still lies inside
    # the axes with the shading below it; the hinge positions are told apart by colour, with
    # the grid's values printed as 0.1 m (linspace gives 0.09999999999999999).
    figs = design.plot_sweep(grid.screening, torque_limit=50.0, speed_limit=60.0)
    ax = figs["torque_speed"].axes[0]
    assert ax.get_ylim()[0] < 50.0 < ax.get_ylim()[1]
    legend = {t.get_text() for t in figs["torque_speed"].legends[0].get_texts()}
    assert {f"wheel, r = {v} m" for v in ("0", "0.1", "0.2", "0.3")} <= legend
    colors = {tuple(np.round(c.get_edgecolor()[0], 6)) for c in ax.collections
              if c.get_label().startswith("wheel, r =")}
    assert len(colors) == 4


def test_hinge_groups():
    index, labels, colors = design.hinge_groups(np.linspace(0.0, 0.3, 4))
    assert labels == ["r = 0 m", "r = 0.1 m", "r = 0.2 m", "r = 0.3 m"]
    assert list(index) == [0, 1, 2, 3] and len(set(colors)) == 4
    r = np.random.default_rng(0).uniform(0.0, 0.6, 200)
    index, labels, _ = design.hinge_groups(r)
    assert labels == ["r 0-0.15 m", "r 0.15-0.3 m", "r 0.3-0.45 m", "r 0.45-0.6 m"]
    edges = np.array([0.0, 0.15, 0.3, 0.45, 0.6])
    assert np.all((edges[index] <= r) & (r <= edges[index + 1]))


# ------------------------------------------------------------------------------ optimal
def test_optimal_figures():
    limits = ActuatorLimits(torque_limit=60.0, speed_limit=40.0, q_min=-math.pi, q_max=math.pi)
    opt = optimize_maneuver(paper_tail(0.4), limits=limits, num_knots=21, refine_knots=None)
    check_figure(optimal.plot_optimal(opt, tracking=track_optimal(opt)))
    motor_line = ActuatorLimits(hinge_stall_torque=80.0, hinge_free_speed=60.0)
    opt = optimize_maneuver(paper_wheel(0.0), limits=motor_line, num_knots=21, refine_knots=None)
    fig = optimal.plot_optimal(opt)
    check_figure(fig)
    line = next(ln for ln in fig.axes[3].get_lines() if ln.get_label().startswith("motor line"))
    assert np.all(np.abs(opt.tau) <= 80.0 * (1 - np.abs(opt.qdot) / 60.0) + 1e-6)
    assert np.max(line.get_ydata()) <= 80.0
    rows = [{"appendage": a, "design": d, "torque_limit": t, "optimal_time": 0.9 * b,
             "quintic_time": 1.2 * b, "bang_bang_time": b}
            for a, d in (("tail", "tail r=0.4"), ("wheel", "wheel r=0"))
            for t, b in ((2.0, 0.53), (20.0, 0.17), (200.0, 0.053))]
    check_figure(optimal.plot_comparison(rows))


# -------------------------------------------------------------------------- paper figures
def test_paper_figures():
    setup = PaperSetup()
    cases = {f"{name}_r{r:g}": simulate(params=setup.tail(r) if name == "tail"
                                        else setup.wheel(r), **MANEUVER)
             for name in ("tail", "wheel") for r in (0.0, setup.r_edge)}
    check_figure(figures.figure3(cases["tail_r0.4"], cases["wheel_r0.4"]))
    check_figure(figures.figure4(cases))
    rows, phases = cheetah_table()
    check_figure(figures.table1_figure((rows, phases)))
    check_figure(figures.table1_figure((rows, phases), phase_requirements(setup, phases)))


# ---------------------------------------------------------------------------- gear ratio
def test_gear_selection_figure():
    from drake_tail.analysis.gear_selection import GearSelection
    from drake_tail.viz.gear_selection import plot_gear_selection
    ratios = np.geomspace(1.0, 100.0, 9)
    # A pure inertia load: T ~ sqrt(I_load / N + N J_m), smallest at N* = sqrt(I_load / J_m).
    load, rotor = 0.12, 1.2e-5
    table = [{"gear_ratio": n, "feasible": True, "min_time": 0.05 * math.sqrt(load / n + n * rotor),
              "peak_rotor_speed": 40.0 * n} for n in ratios]
    best = min(table, key=lambda row: row["min_time"])
    selection = GearSelection(best_gear_ratio=best["gear_ratio"], best_time=best["min_time"],
                              inertia_match_ratio=math.sqrt(load / rotor), load_inertia=load,
                              table=table, request={"free_speed": 600.0})
    check_figure(plot_gear_selection(selection))
