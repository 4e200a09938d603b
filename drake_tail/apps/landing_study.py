"""``drake-tail landing-study`` as one job: the landing study
(:func:`drake_tail.analysis.landing_study.landing_study`) and its result set in a folder
(``landings.csv``, ``success.csv``, ``success_vs_rate_error.png``, ``MANIFEST.json``), replaced as
a whole (:func:`drake_tail.io.files.atomic_result_set`)."""

from drake_tail.analysis.landing_study import landing_study
from drake_tail.io.files import atomic_result_set, check_output_place
from drake_tail.io.tables import write_table
from drake_tail.viz.landing import plot_landing_study

__all__ = ["OUTPUT_FILES", "STUDY_UNITS", "run_landing_study"]

OUTPUT_FILES = ("landings.csv", "success.csv", "success_vs_rate_error.png")

#: Units of the study's JSON keys.
STUDY_UNITS = {"rate_error": "rad/s", "success_rate": "1", "ci_low": "1", "ci_high": "1",
               "landings": "1", "surviving_range": "rad/s"}


def run_landing_study(out, *, robot, scheduler=None, processes: "int | None" = None,
                      progress: bool = True, **options) -> dict:
    """Run the study (``options`` as :func:`~drake_tail.analysis.landing_study.landing_study`)
    and write its result set into ``out`` (checked before any landing; an interrupted run
    leaves the previous set intact).

    Returns:
        ``{"rows", "surviving_range", "files", "units"}`` (``landings`` stays in the CSV).
    """
    check_output_place(out, "out", known=OUTPUT_FILES)
    study = landing_study(robot=robot, scheduler=scheduler, processes=processes,
                          progress=progress, **options)
    files = {}
    with atomic_result_set(out, known=OUTPUT_FILES,
                           run={"command": "drake-tail landing-study"}) as staged:
        stage = staged.path
        files["landings"] = write_table(study["landings"], stage / "landings.csv")
        files["success"] = write_table(
            [{**row, "failure_causes": "+".join(f"{k}:{v}" for k, v in
                                                row["failure_causes"].items())}
             for row in study["rows"]], stage / "success.csv")
        figure = stage / "success_vs_rate_error.png"
        plot_landing_study(study["rows"], study["surviving_range"], figure)
        files["figure"] = figure
        files = {key: str(staged.final(path)) for key, path in files.items()}
    return {"rows": study["rows"], "surviving_range": study["surviving_range"], "files": files,
            "units": dict(STUDY_UNITS)}
