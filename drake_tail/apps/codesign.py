"""``drake-tail codesign`` as one job: the robust co-design
(:func:`drake_tail.analysis.codesign.codesign`) and its result set in a folder, replaced as a whole
(:func:`drake_tail.io.files.atomic_result_set`): ``best_robot.yaml`` (the best design as a
ready robot file), ``nominal_robot.yaml``, ``candidates.csv`` (every evaluated candidate),
``pareto.csv`` and ``pareto.png`` (the Pareto front of design mass against success rate),
``verification.csv`` (the best re-flown on the Drake Diagram) and ``MANIFEST.json``."""

from drake_tail.analysis.codesign import CodesignResult, codesign
from drake_tail.io.files import atomic_result_set, check_output_place
from drake_tail.io.robot_file import write_robot
from drake_tail.io.tables import write_table
from drake_tail.viz.codesign import plot_pareto

__all__ = ["OUTPUT_FILES", "SUMMARY_KEYS", "run_codesign"]

OUTPUT_FILES = ("best_robot.yaml", "nominal_robot.yaml", "candidates.csv", "pareto.csv",
                "pareto.png", "verification.csv")

#: The entries of the ``best`` and ``nominal`` summaries, with their units.
SUMMARY_KEYS = {
    "success_rate": "1", "ci_low": "1", "ci_high": "1", "successes": "flights",
    "samples": "flights", "appendage_mass": "kg", "size": "m", "design_mass": "kg",
    "motor_mass": "kg", "gear_ratio": "1",
    "estimator_type": "none, lowpass or kalman",
    "estimator_setting": "Hz (lowpass) or rad/s^2 (kalman)", "estimator_cutoff_hz": "Hz",
    "estimator_process_std": "rad/s^2", "bandwidth": "1 (wn T)", "kp": "1/s^2", "kv": "1/s",
    "peak_shaft_torque": "N m (shaft)", "peak_rotor_speed": "rad/s (shaft)",
    "peak_hinge_torque": "N m", "peak_hinge_rate": "rad/s",
    "motor_envelope_exceeded": "flights", "pitch_out_of_tolerance": "flights",
    "rate_out_of_tolerance": "flights", "hinge_out_of_range": "flights",
    "failed_flights": "flights", "demand_ratio": "1 (median peak request / hinge stall torque)"}


def run_codesign(out, *, robot, **options) -> CodesignResult:
    """Run :func:`~drake_tail.analysis.codesign.codesign` (``robot`` and ``options`` as there)
    and write its result set into the folder ``out`` (module docstring). The place is checked
    before any flight (``DrakeTailError``, ``field="out"``); an interrupted run leaves the
    previous set intact. Without a design that meets the target there is no
    ``best_robot.yaml``."""
    check_output_place(out, "out", known=OUTPUT_FILES)
    result = codesign(robot, **options)
    with atomic_result_set(out, known=OUTPUT_FILES,
                           run={"command": "drake-tail codesign"}) as staged:
        stage = staged.path
        files = {}
        if result.best_robot is not None:
            best = result.best
            files["best_robot"] = write_robot(
                result.best_robot, stage / "best_robot.yaml",
                comment=(f"drake-tail codesign: the lightest design whose 95 % Wilson lower "
                         f"bound of success ({best['ci_low']:.4f}) meets {result.target:g}\n"
                         f"success {best['successes']}/{best['samples']} under the study's "
                         "uncertainty; re-fly it with drake-tail montecarlo --robot and the "
                         "same flags" + _rate_noise(result)))
        files["nominal_robot"] = write_robot(
            result.nominal_robot, stage / "nominal_robot.yaml",
            comment=f"drake-tail codesign: the nominal design ({result.nominal_note})")
        files["candidates"] = write_table(result.candidates, stage / "candidates.csv")
        files["pareto"] = write_table(result.pareto, stage / "pareto.csv")
        plot_pareto(result, stage / "pareto.png")
        files["pareto_figure"] = stage / "pareto.png"
        if result.verification and result.verification["flights"]:
            files["verification"] = write_table(result.verification["flights"],
                                                stage / "verification.csv")
        result.files = {key: staged.final(path) for key, path in files.items()}
    return result


def _rate_noise(result) -> str:
    """The rate-noise flag a re-flight needs (the bandwidth was searched under a fixed sensor)."""
    scale = result.optimizer.get("rate_noise_scale")
    return "" if scale is None else f" and --rate-noise-scale {scale:.17g}"
