"""``drake-tail reproduce``: every result of the paper, written to a folder.

Writes ``figure3.png``, ``figure4.png``, ``table1.csv``, ``table1_data.csv``, ``table1.png``,
``design.json``, ``holonomy.json``, ``replay_tail_vs_wheel.html`` (not with ``html=False``),
``summary.json``, ``REPORT.md`` and ``MANIFEST.json``.

The result set is replaced all at once (:func:`drake_tail.io.files.atomic_result_set`): the output
place is checked before any simulation, every file is written into a staging folder beside the
output folder, ``MANIFEST.json`` (the run's id and every file's size and SHA-256) last, and the
staging folder then takes the output folder's place in one step. An interrupted run (an error,
Ctrl-C, SIGTERM, SIGKILL, a full disk) leaves the previous set exactly as it was, never a mix of
old and new files; its staging folder is removed by the next run. Two runs into one folder each
publish a complete set (the last one wins).

The paper's conclusions (VI.A a-c, VI.B a-b) are decided from the simulation numbers by
:func:`evaluate_claims`, with thresholds stated in each claim's ``criterion``.
"""

import dataclasses
import math
import sys
import time
from dataclasses import dataclass

import numpy as np

from drake_tail.analysis.holonomy_report import holonomy_report
from drake_tail.analysis.landing_study import landing_study
from drake_tail.drake.legged.scenario import LandingScenario
from drake_tail.drake.maneuver import simulate
from drake_tail.io.files import MANIFEST, atomic_result_set, save_figure, write_json
from drake_tail.io.robot_file import shipped_robot
from drake_tail.io.tables import write_table
from drake_tail.model import cheetah, formulas
from drake_tail.model.params import TemplateParams, paper_tail, paper_wheel
from drake_tail.symbolic.classification import integrability_condition
from drake_tail.symbolic.derivation import verify_derivation
from drake_tail.viz import figures
from drake_tail.viz.landing import plot_landing_study
from drake_tail.viz.replay import MeshcatUnavailable, record_side_by_side, write_static_html

__all__ = ["OUTPUT_FILES", "REPLAY", "PaperSetup", "cheetah_table", "design_numbers",
           "evaluate_claims", "holonomy_cases", "phase_requirements", "reproduce",
           "LANDING_ERRORS", "landing_conclusion"]

OUTPUT_FILES = ("figure3.png", "figure4.png", "table1.csv", "table1_data.csv", "table1.png",
                "design.json", "holonomy.json", "replay_tail_vs_wheel.html", "summary.json",
                "REPORT.md", "landing_study.json", "landing_success.png", MANIFEST)
REPLAY = "replay_tail_vs_wheel.html"


_PAPER_TAIL, _PAPER_WHEEL = paper_tail(), paper_wheel()


@dataclass
class PaperSetup:
    """The numbers of paper section VI (the designs default to :func:`paper_tail` and
    :func:`paper_wheel`; docs/errata.md item 8 for the tail's start)."""

    m0: float = _PAPER_TAIL.m0
    I0: float = _PAPER_TAIL.I0
    tail_m1: float = _PAPER_TAIL.m1
    tail_l: float = _PAPER_TAIL.l
    wheel_m1: float = _PAPER_WHEEL.m1
    wheel_rho: float = _PAPER_WHEEL.rho
    r_edge: float = _PAPER_TAIL.r
    dtheta_deg: float = 10.0
    duration: float = 0.2
    q0_deg: float = 90.0
    hinge_sweep_deg: float = -180.0  # the half-turn sweep of eq. (14) (docs/errata.md item 8)

    def tail(self, r: float) -> TemplateParams:
        return TemplateParams.tail(m1=self.tail_m1, l=self.tail_l, I1=0.0, r=r, m0=self.m0,
                                   I0=self.I0)

    def wheel(self, r: float) -> TemplateParams:
        return TemplateParams.wheel(m1=self.wheel_m1, rho=self.wheel_rho, r=r, m0=self.m0,
                                    I0=self.I0)


def _progress(message: str, quiet: bool) -> None:
    if not quiet:
        print(f"[drake-tail reproduce] {message}", file=sys.stderr, flush=True)


# ----------------------------------------------------------------------------- Table I
def cheetah_table():
    """Table I as ``(rows, phases)``: see :mod:`drake_tail.model.cheetah`."""
    rows = cheetah.table1_rows()
    return rows, cheetah.flight_phases(rows)


def phase_requirements(setup: PaperSetup, phases):
    """What a paper-sized tail and wheel (r = 0.4 m) must do to cancel each phase's rotation:
    the body leaves the ground at the phase's rate omega (h0 = M11(q0) omega) and body-angle
    control brings it back to its lift-off pitch, at rest, by the end of the phase. A tail starts
    at the end of its range it sweeps away from
    (:func:`drake_tail.model.cheetah.default_hinge_start`)."""
    rows = []
    for phase, ph in phases.items():
        for appendage in ("tail", "wheel"):
            p = setup.tail(setup.r_edge) if appendage == "tail" else setup.wheel(setup.r_edge)
            q0 = cheetah.default_hinge_start(p, ph["omega"])
            s = simulate(params=p, dtheta=0.0, duration=ph["dt"], body_rate=ph["omega"], q0=q0,
                         settle_time=0.0).summary()
            rows.append({
                "phase": phase, "dt_s": ph["dt"], "dtheta_rad": ph["dtheta"], "q0_rad": q0,
                "omega_rad_s": ph["omega"], "appendage": appendage,
                "h0_kg_m2_s": s["initial_momentum"], "peak_torque_N_m": s["peak_torque"],
                "peak_hinge_rate_rad_s": s["peak_hinge_rate"],
                "peak_power_W": s["peak_power"], "hinge_sweep_rad": s["hinge_sweep"],
                "final_hinge_rate_rad_s": s["final_hinge_rate"],
                "final_body_angle_error_rad": s["final_body_angle_error"]})
    return rows


# ----------------------------------------------------------------------------- claims
def _ratio(a, b):
    return float(a / b) if b else float("inf")


def _asymmetry(result, duration):
    """max |tau(T/2 + s) + tau(T/2 - s)| / max |tau| over the maneuver: 0 for a torque that is
    antisymmetric about mid-maneuver (a symmetric motion), > 0 otherwise."""
    s = np.linspace(0.0, duration / 2, 201)
    tau = lambda t: np.interp(t, result.time, result.applied_torque)  # noqa: E731
    return float(np.max(np.abs(tau(duration / 2 + s) + tau(duration / 2 - s)))
                 / np.max(np.abs(result.applied_torque)))


def evaluate_claims(fig3, fig4, *, duration):
    """The paper's conclusions decided by this run's numbers.

    Args:
        fig3: ``{"tail_r0.4": ManeuverResult, "wheel_r0.4": ...}``.
        fig4: the same plus ``tail_r0``, ``wheel_r0``.
        duration: the maneuver time [s].

    Returns:
        ``{claim_id: {"wording", "criterion", "numbers", "confirmed"}}``.
    """
    tail, wheel = fig3["tail_r0.4"].summary(), fig3["wheel_r0.4"].summary()
    t0, t4 = fig4["tail_r0"].summary(), fig4["tail_r0.4"].summary()
    w0, w4 = fig4["wheel_r0"].summary(), fig4["wheel_r0.4"].summary()
    asym_w = _asymmetry(fig3["wheel_r0.4"], duration)
    asym_t = _asymmetry(fig3["tail_r0.4"], duration)
    claims = {}
    claims["VI.A.a"] = {
        "wording": "The results reveal a symmetry for the wheel case, but not for the tail case; "
                   "this is because the tail's CoM moves with respect to its hinge, while the "
                   "wheel's CoM does not.",
        "criterion": "torque asymmetry about mid-maneuver < 1e-3 for the wheel and > 1e-2 for "
                     "the tail",
        "numbers": {"wheel_torque_asymmetry": asym_w, "tail_torque_asymmetry": asym_t},
        "confirmed": bool(asym_w < 1e-3 and asym_t > 1e-2)}
    claims["VI.A.b"] = {
        "wording": "Less torque is required for the tail case; this is because a force appears at "
                   "the joint (only in the tail case) creating an extra torque that helps the "
                   "motor rotate the body.",
        "criterion": "peak torque tail < peak torque wheel (both at r = 0.4 m)",
        "numbers": {"tail_peak_torque": tail["peak_torque"],
                    "wheel_peak_torque": wheel["peak_torque"],
                    "ratio_tail_over_wheel": _ratio(tail["peak_torque"], wheel["peak_torque"])},
        "confirmed": bool(tail["peak_torque"] < wheel["peak_torque"])}
    speed_ratio = _ratio(wheel["peak_hinge_rate"], tail["peak_hinge_rate"])
    claims["VI.A.c"] = {
        "wording": "The motor needs to run at a much higher speed in the wheel case; that is for "
                   "the same result, more power is requested from the motor.",
        "criterion": "wheel/tail peak hinge rate (the paper's motor speed) >= 1.25 "
                     "(\"much higher\") and wheel peak power > tail peak power",
        "numbers": {"wheel_peak_hinge_rate": wheel["peak_hinge_rate"],
                    "tail_peak_hinge_rate": tail["peak_hinge_rate"],
                    "speed_ratio_wheel_over_tail": speed_ratio,
                    "wheel_peak_power": wheel["peak_power"], "tail_peak_power": tail["peak_power"]},
        "confirmed": bool(speed_ratio >= 1.25 and wheel["peak_power"] > tail["peak_power"])}
    tq, sp = _ratio(t0["peak_torque"], t4["peak_torque"]), _ratio(t0["peak_hinge_rate"],
                                                                   t4["peak_hinge_rate"])
    claims["VI.B.a"] = {
        "wording": "For the tail case, much greater torque and motor speed are needed if the tail "
                   "is hinged at the body's CoM.",
        "criterion": "tail r = 0 over r = 0.4: torque ratio >= 1.1 and speed ratio >= 1.1",
        "numbers": {"tail_r0_peak_torque": t0["peak_torque"],
                    "tail_r0.4_peak_torque": t4["peak_torque"],
                    "tail_r0_peak_hinge_rate": t0["peak_hinge_rate"],
                    "tail_r0.4_peak_hinge_rate": t4["peak_hinge_rate"],
                    "torque_ratio": tq, "speed_ratio": sp},
        "confirmed": bool(tq >= 1.1 and sp >= 1.1)}
    tq, sp = _ratio(w4["peak_torque"], w0["peak_torque"]), _ratio(w4["peak_hinge_rate"],
                                                                   w0["peak_hinge_rate"])
    claims["VI.B.b"] = {
        "wording": "For the wheel case, slightly greater torque and speed are needed if the "
                   "reaction wheel is hinged at the edge.",
        "criterion": "wheel r = 0.4 over r = 0: 1 < torque ratio < 1.5 and 1 < speed ratio < 1.5 "
                     "(\"slightly\")",
        "numbers": {"wheel_r0.4_peak_torque": w4["peak_torque"],
                    "wheel_r0_peak_torque": w0["peak_torque"],
                    "wheel_r0.4_peak_hinge_rate": w4["peak_hinge_rate"],
                    "wheel_r0_peak_hinge_rate": w0["peak_hinge_rate"],
                    "torque_ratio": tq, "speed_ratio": sp},
        "confirmed": bool(1 < tq < 1.5 and 1 < sp < 1.5)}
    return claims


# ----------------------------------------------------------------------------- holonomy, design
def holonomy_cases(setup: PaperSetup, h0: float):
    """Every case of III.C with the paper's designs; h0 != 0 cases use ``h0``."""
    cases = [("zero momentum, tail at r = 0.4 m", setup.tail(setup.r_edge), 0.0),
             ("zero momentum, wheel at r = 0.4 m", setup.wheel(setup.r_edge), 0.0),
             ("h0 != 0, tail hinged at the body CoM (r = 0), eq. (9)", setup.tail(0.0), h0),
             ("h0 != 0, wheel at r = 0.4 m (l = 0), eq. (10)", setup.wheel(setup.r_edge), h0),
             ("h0 != 0, wheel at the body CoM (r = l = 0), eq. (11)", setup.wheel(0.0), h0),
             ("h0 != 0, tail at r = 0.4 m: nonholonomic", setup.tail(setup.r_edge), h0)]
    out = []
    for label, p, h in cases:
        report = holonomy_report(p, h)
        report["case_label"] = label
        out.append(report)
    return out


def design_numbers(setup: PaperSetup):
    """Section IV's formulas (eqs. 12-15, docs/errata.md item 7: r = 0, h0 = 0, I1 = 0 for the
    tail)."""
    dtheta = math.radians(setup.dtheta_deg)
    T = setup.duration
    tau = formulas.bang_bang_torque(setup.I0, dtheta, T)
    wheel_I1 = setup.wheel(0.0).I1
    m1_sized = formulas.tail_mass(dtheta, math.radians(setup.hinge_sweep_deg), setup.tail_l,
                                  setup.I0, setup.m0)
    return {
        "inputs": {"m0": setup.m0, "I0": setup.I0, "dtheta_rad": dtheta, "duration_s": T,
                   "wheel_m1": setup.wheel_m1, "wheel_rho": setup.wheel_rho,
                   "wheel_I1": wheel_I1, "tail_l": setup.tail_l,
                   "hinge_sweep_rad": math.radians(setup.hinge_sweep_deg),
                   "tail_m1_paper": setup.tail_m1},
        "assumptions": "eqs. (12)-(15) assume the hinge at the body CoM (r = 0), h0 = 0 and, for "
                       "the tail, I1 = 0 (docs/errata.md item 7)",
        "eq12_bang_bang_torque_N_m": tau,
        "eq13_wheel_speed_rad_s": formulas.wheel_speed(tau, T, setup.I0, wheel_I1),
        "eq14_tail_mass_kg": m1_sized,
        "eq15_tail_speed_rad_s_sized_mass": formulas.tail_speed(tau, T, setup.I0, setup.m0,
                                                                m1_sized, setup.tail_l),
        "eq15_tail_speed_rad_s_paper_mass": formulas.tail_speed(tau, T, setup.I0, setup.m0,
                                                                setup.tail_m1, setup.tail_l),
    }


# ----------------------------------------------------------------------------- report
#: The landing step's lift-off pitch-rate errors [rad/s]: the paper's body (40 kg, 2 kg m^2)
#: on the default legs of :mod:`drake_tail.model.legs` (two 0.24 m + 0.24 m legs, 3 kg in
#: all), a 0.3 s flight from rest, one landing per point and appendage (15 landings, a few
#: seconds; ``drake-tail landing-study`` samples more).
LANDING_ERRORS = (-1.0, -0.5, 0.0, 0.5, 1.0)


def landing_conclusion(surviving: dict) -> dict:
    """Does the tail or the wheel widen the range of lift-off rate errors the robot lands
    from? Computed from the surviving ranges (``[low, high]`` or ``None`` per appendage): per
    appendage the width [rad/s] (0 without a range) and, for tail and wheel, whether it is
    wider than without an appendage (``none``)."""
    widths = {name: (0.0 if span is None else float(span[1] - span[0]))
              for name, span in surviving.items()}
    out = {"width": widths}
    for name in ("tail", "wheel"):
        if name in widths and "none" in widths:
            out[f"{name}_widens_range"] = bool(widths[name] > widths["none"])
    return out


def _report_markdown(summary, design_json, table_rows, elapsed, replay_note):
    lines = ["# drake-tail: reproduction of the paper", "",
             f"Generated by `drake-tail reproduce` in {elapsed:.1f} s.", "",
             "## Fig. 3: tail vs reaction wheel (equal MoI, r = 0.4 m)", "",
             "![Figure 3](figure3.png)", "",
             "| case | peak torque [N m] | peak hinge rate [rad/s] | peak power [W] | hinge sweep "
             "[deg] | final error [rad] |", "|---|---|---|---|---|---|"]
    for fig in ("figure3", "figure4"):
        if fig == "figure4":
            lines += ["", "## Fig. 4: hinge at the body CoM (r = 0) vs at the edge (r = 0.4 m)",
                      "", "![Figure 4](figure4.png)", "",
                      "| case | peak torque [N m] | peak hinge rate [rad/s] | peak power [W] | "
                      "hinge sweep [deg] | final error [rad] |", "|---|---|---|---|---|---|"]
        for key, s in summary[fig].items():
            lines.append(f"| {key} | {s['peak_torque']:.2f} | {s['peak_hinge_rate']:.2f} | "
                         f"{s['peak_power']:.1f} | {math.degrees(s['hinge_sweep']):.1f} | "
                         f"{s['final_body_angle_error']:.1e} |")
    lines += ["", "## Conclusions of section VI", ""]
    for cid, c in summary["claims"].items():
        verdict = "confirmed" if c["confirmed"] else "NOT confirmed"
        nums = ", ".join(f"{k} = {v:.4g}" for k, v in c["numbers"].items())
        lines += [f"- **{cid}** ({verdict}): \"{c['wording']}\"  ",
                  f"  criterion: {c['criterion']}; {nums}"]
    d = design_json
    lines += ["", "## Section IV design formulas (r = 0, h0 = 0)", "",
              f"- eq. (12) bang-bang torque: {d['eq12_bang_bang_torque_N_m']:.2f} N m",
              f"- eq. (13) wheel speed (I1 = {d['inputs']['wheel_I1']:.3f} kg m^2): "
              f"{d['eq13_wheel_speed_rad_s']:.2f} rad/s",
              f"- eq. (14) tail mass for a 180 deg sweep (l = 0.5 m): "
              f"{d['eq14_tail_mass_kg']:.3f} kg (the paper's 0.5 kg)",
              f"- eq. (15) tail speed: {d['eq15_tail_speed_rad_s_sized_mass']:.2f} rad/s",
              "", "## Table I: cheetah flight phases and what the appendages must do", "",
              "![Table I](table1.png)", "",
              "| phase | appendage | omega [rad/s] | h0 [kg m^2/s] | peak torque [N m] | "
              "peak speed [rad/s] | hinge sweep [deg] | hinge rate at the end [rad/s] |",
              "|---|---|---|---|---|---|---|---|"]
    for r in table_rows:
        lines.append(f"| {r['phase']} | {r['appendage']} | {r['omega_rad_s']:.2f} | "
                     f"{r['h0_kg_m2_s']:.3f} | {r['peak_torque_N_m']:.2f} | "
                     f"{r['peak_hinge_rate_rad_s']:.2f} | "
                     f"{math.degrees(r['hinge_sweep_rad']):.1f} | "
                     f"{r['final_hinge_rate_rad_s']:.2f} |")
    h = summary["holonomy"]
    lines += ["", "## Holonomy (III.C-E)", "",
              f"Integrability condition (eq. 6, Drake symbolic): `{h['condition']}`; "
              f"matches 2 mu h0 r l sin q exactly: {h['condition_matches_2_mu_h0_r_l_sin_q']}.", "",
              "| case | holonomic | time invariant | closed form |", "|---|---|---|---|"]
    for c in h["cases"]:
        lines.append(f"| {c['case_label']} | {c['holonomic']} | {c['time_invariant']} | "
                     f"{c['closed_form']} |")
    land = summary["landing"]
    lines += ["", "## Does the tail help it land? (the paper's body on default legs)", "",
              "![Landing success](landing_success.png)", "",
              "| appendage | rate error [rad/s] | success |", "|---|---|---|"]
    for row in land["rows"]:
        lines.append(f"| {row['appendage']} | {row['rate_error']:+g} | "
                     f"{row['success_rate']:.0%} |")
    lines.append("")
    for name, span in land["surviving_range"].items():
        width = land["conclusion"]["width"][name]
        text = "none at >= 90 %" if span is None else f"{span[0]:g} .. {span[1]:g} rad/s"
        verdict = ""
        if f"{name}_widens_range" in land["conclusion"]:
            verdict = (" (wider than without an appendage)"
                       if land["conclusion"][f"{name}_widens_range"]
                       else " (NOT wider than without an appendage)")
        lines.append(f"- {name}: survives {text}, width {width:g} rad/s{verdict}")
    if summary["replay"] is not None:
        lines += ["", f"Replay: open `{REPLAY}` in a browser (works offline).", ""]
    else:
        lines += ["", f"No replay in this set: {replay_note}.", ""]
    return "\n".join(lines)


def reproduce(out="results", *, setup: "PaperSetup | None" = None, quiet: bool = False,
              html: bool = True) -> dict:
    """Regenerate the paper's results into ``out`` (see module docstring).

    Args:
        out: output folder (created if missing; a previous result set in it is replaced as a
            whole; a folder holding other files is refused).
        setup: the paper's numbers (:class:`PaperSetup`; change one to see claims move).
        quiet: no progress messages on stderr.
        html: write the Meshcat replay (if Meshcat cannot start, or with ``html=False``,
            ``summary["replay"]`` is None and ``summary["replay_note"]`` says why).

    Returns:
        the summary dict written to ``summary.json``.

    Raises:
        DrakeTailError: ``field="out"``: the output place is unusable (checked before any
            work) or the set could not be written (the previous set is then left as it was).
    """
    start = time.perf_counter()
    setup = setup or PaperSetup()
    with atomic_result_set(out, known=OUTPUT_FILES, run={"command": "drake-tail reproduce"}) \
            as staged:
        stage = staged.path
        dtheta, T, q0 = math.radians(setup.dtheta_deg), setup.duration, math.radians(setup.q0_deg)
        _progress("simulating Fig. 3 and Fig. 4 (4 closed-loop maneuvers on the URDF plant)", quiet)
        cases = {}
        for name in ("tail", "wheel"):
            for r, key in ((setup.r_edge, f"{name}_r0.4"), (0.0, f"{name}_r0")):
                p = setup.tail(r) if name == "tail" else setup.wheel(r)
                cases[key] = simulate(params=p, dtheta=dtheta, duration=T, q0=q0)
        fig3 = {k: cases[k] for k in ("tail_r0.4", "wheel_r0.4")}
        fig4 = {k: cases[k] for k in ("tail_r0", "tail_r0.4", "wheel_r0", "wheel_r0.4")}
        save_figure(figures.figure3(fig3["tail_r0.4"], fig3["wheel_r0.4"]),
                    stage / "figure3.png")
        save_figure(figures.figure4(fig4), stage / "figure4.png")
        claims = evaluate_claims(fig3, fig4, duration=T)

        _progress("Table I: cheetah flight phases", quiet)
        rows, phases = cheetah_table()
        requirements = phase_requirements(setup, phases)
        write_table(requirements, stage / "table1.csv")
        write_table([dict(r, phase_dt_s=phases[r["phase"]]["dt"],
                          phase_dtheta_rad=phases[r["phase"]]["dtheta"],
                          phase_omega_rad_s=phases[r["phase"]]["omega"]) for r in rows],
                    stage / "table1_data.csv")
        save_figure(figures.table1_figure((rows, phases), requirements), stage / "table1.png")

        _progress("section IV design formulas", quiet)
        design_json = design_numbers(setup)
        write_json(stage / "design.json", design_json)

        _progress("holonomy: symbolic integrability condition and the cases of III.C", quiet)
        derivation = verify_derivation()
        h0 = float(setup.tail(setup.r_edge).M11(q0) * phases["extended"]["omega"])
        holonomy_json = {
            "condition": str(integrability_condition()),
            "condition_matches_2_mu_h0_r_l_sin_q": bool(derivation["integrability_eq6"]),
            "derivation_checks": derivation,
            "h0_for_nonzero_cases": h0,
            "h0_source": "extended flight phase of Table I: h0 = M11(q0) omega",
            "cases": holonomy_cases(setup, h0)}
        write_json(stage / "holonomy.json", holonomy_json)

        _progress("landing: tail, wheel and none on the paper's body with default legs", quiet)
        landing = landing_study(robot=shipped_robot("paper_tail"), rate_errors=LANDING_ERRORS,
                                samples=1, processes=1, phase=None, body_rate=0.0,
                                time_of_flight=0.3, q0=0.0,
                                scenario=LandingScenario(settle_time=0.3))
        landing_json = {"rows": landing["rows"], "surviving_range": landing["surviving_range"],
                        "conclusion": landing_conclusion(landing["surviving_range"]),
                        "robot": "paper_tail with the default legs", "samples": 1,
                        "units": {"rate_error": "rad/s", "surviving_range": "rad/s",
                                  "width": "rad/s"}}
        write_json(stage / "landing_study.json", landing_json)
        plot_landing_study(landing["rows"], landing["surviving_range"],
                           stage / "landing_success.png")

        replay_note = "not requested (--no-html)" if not html else None
        if html:
            _progress("recording the Meshcat replay (tail and wheel side by side)", quiet)
            try:
                meshcat, _ = record_side_by_side(
                    [("tail", setup.tail(setup.r_edge)), ("wheel", setup.wheel(setup.r_edge))],
                    dtheta=dtheta, duration=T, q0=q0)
                write_static_html(meshcat, stage / REPLAY)
            except MeshcatUnavailable as err:
                replay_note = f"Meshcat could not start: {err}"
        elapsed = time.perf_counter() - start
        summary = {
            "figure3": {k: v.summary() for k, v in fig3.items()},
            "figure4": {k: v.summary() for k, v in fig4.items()},
            "claims": claims,
            "holonomy": {"condition": holonomy_json["condition"],
                         "condition_matches_2_mu_h0_r_l_sin_q":
                             holonomy_json["condition_matches_2_mu_h0_r_l_sin_q"],
                         "cases": [{k: c[k] for k in ("case_label", "holonomic", "time_invariant",
                                                       "closed_form")}
                                   for c in holonomy_json["cases"]]},
            "landing": {"surviving_range": landing["surviving_range"],
                        "conclusion": landing_json["conclusion"],
                        "rows": [{k: row[k] for k in ("appendage", "rate_error",
                                                      "success_rate")}
                                 for row in landing["rows"]]},
            "setup": dataclasses.asdict(setup),
            "replay": None if replay_note else REPLAY,
            "replay_note": replay_note,
            "elapsed_s": elapsed,
        }
        write_json(stage / "summary.json", summary)
        (stage / "REPORT.md").write_text(_report_markdown(summary, design_json, requirements,
                                                          elapsed, replay_note))
    _progress(f"done in {elapsed:.1f} s: {staged.out}/", quiet)
    return summary
