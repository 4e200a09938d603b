"""The cheetah's gallop data of paper Table I (shipped as ``drake_tail/data/cheetah_table1.csv``).

Body pitch samples over the extended and the gathered flight phase; each phase's duration dt,
rotation dtheta (last sample minus first) and mean rate omega = dtheta / dt: extended
dt = 0.08 s, dtheta = -14 deg = -0.244 rad, omega = -3.05 rad/s; gathered dt = 0.06 s,
dtheta = 6.3 deg = 0.110 rad, omega = 1.83 rad/s.
"""

import csv
import io
import math
from importlib import resources

from drake_tail.model.hinge_start import preferred_q0

__all__ = ["PHASE_NAMES", "table1_rows", "flight_phases", "default_hinge_start"]

PHASE_NAMES = ("extended", "gathered")


def table1_rows() -> list:
    """Table I as rows ``{"time_s", "body_pitch_deg", "phase"}`` (s, deg)."""
    text = resources.files("drake_tail.data").joinpath("cheetah_table1.csv").read_text()
    return [{"time_s": float(r["time_s"]), "body_pitch_deg": float(r["body_pitch_deg"]),
             "phase": r["phase"]} for r in csv.DictReader(io.StringIO(text))]


def flight_phases(rows=None) -> dict:
    """``{phase: {"dt" [s], "dtheta" [rad], "omega" [rad/s]}}`` derived from Table I's samples,
    rounded as Table I prints them (dt to 0.01 s, dtheta to 0.001 rad, omega to 0.01 rad/s), so
    the presets are the paper's -3.05 and 1.83 rad/s (unrounded: -3.054 and 1.833)."""
    rows = rows if rows is not None else table1_rows()
    phases = {}
    for name in PHASE_NAMES:
        pts = [r for r in rows if r["phase"] == name]
        dt = pts[-1]["time_s"] - pts[0]["time_s"]
        dtheta = math.radians(pts[-1]["body_pitch_deg"] - pts[0]["body_pitch_deg"])
        phases[name] = {"dt": round(dt, 2), "dtheta": round(dtheta, 3),
                        "omega": round(dtheta / dt, 2)}
    return phases


def default_hinge_start(params, body_rate: float) -> float:
    """The default lift-off hinge angle [rad] for a flight phase: a tail starts at the end of its
    range it sweeps away from (a nose-down rate, h0 < 0, drives q down through the back, so start
    straight down, +90 deg; h0 > 0: straight up, -90 deg); a wheel starts at 0
    (:func:`~drake_tail.model.hinge_start.preferred_q0`; with a hinge range,
    :func:`~drake_tail.model.hinge_start.default_q0`)."""
    return preferred_q0(params.appendage, -body_rate)
