"""``drake-tail montecarlo`` as one job: the Monte Carlo study of the flight phase and its result
set in a folder (``flights.csv``, ``statistics.csv``, ``touchdown_error_histogram.png``,
``success_rate.png``, ``verification.csv`` when samples were re-flown on the Drake Diagram,
``MANIFEST.json``), replacing the folder as a whole
(:func:`drake_tail.io.files.atomic_result_set`)."""

from drake_tail.analysis.monte_carlo import MonteCarloResult, monte_carlo
from drake_tail.io.files import atomic_result_set, check_output_place
from drake_tail.io.tables import write_table
from drake_tail.viz.flight import plot_monte_carlo

__all__ = ["OUTPUT_FILES", "run_monte_carlo"]

OUTPUT_FILES = ("flights.csv", "statistics.csv", "touchdown_error_histogram.png",
                "success_rate.png", "verification.csv")


def run_monte_carlo(out, *, scheduler=None, processes: "int | None" = None,
                    progress: bool = True, **task_options) -> MonteCarloResult:
    """Run :func:`drake_tail.analysis.monte_carlo.monte_carlo` (options as there) and write into
    the folder ``out``: ``flights.csv`` (one row per flight, every input and output),
    ``statistics.csv``, ``verification.csv`` (with ``verify``: one row per re-flown sample) and
    the plots. The result's ``files`` maps each to its path. The place is
    checked before any flight (``DrakeTailError``, ``field="out"``); an interrupted run or a
    full disk leaves the previous set intact."""
    check_output_place(out, "out", known=OUTPUT_FILES)
    result = monte_carlo(scheduler=scheduler, processes=processes, progress=progress,
                         **task_options)
    with atomic_result_set(out, known=OUTPUT_FILES,
                           run={"command": "drake-tail montecarlo"}) as staged:
        stage = staged.path
        result.files["flights"] = write_table(result.rows, stage / "flights.csv")
        result.files["statistics"] = write_table(result.statistics, stage / "statistics.csv")
        if result.verification and result.verification["flights"]:
            result.files["verification"] = write_table(result.verification["flights"],
                                                       stage / "verification.csv")
        result.files.update(plot_monte_carlo(result.rows, stage))
        result.files = {key: staged.final(path) for key, path in result.files.items()}
    return result
