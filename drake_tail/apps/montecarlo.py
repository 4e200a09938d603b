"""``drake-tail montecarlo`` as one job: the Monte Carlo study of the flight phase and its result
set in a folder (``flights.csv``, ``statistics.csv``, ``touchdown_error_histogram.png``,
``success_rate.png``), each file written atomically."""

from pathlib import Path

from drake_tail.analysis.monte_carlo import MonteCarloResult, monte_carlo
from drake_tail.io.tables import write_table
from drake_tail.viz.flight import plot_monte_carlo

__all__ = ["run_monte_carlo"]


def run_monte_carlo(out, *, scheduler=None, processes: "int | None" = None,
                    progress: bool = True, **task_options) -> MonteCarloResult:
    """Run :func:`drake_tail.analysis.monte_carlo.monte_carlo` (options as there) and write into
    the folder ``out``: ``flights.csv`` (one row per flight, every input and output),
    ``statistics.csv`` and the plots. The result's ``files`` maps each to its path."""
    result = monte_carlo(scheduler=scheduler, processes=processes, progress=progress,
                         **task_options)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    result.files["flights"] = write_table(result.rows, out / "flights.csv")
    result.files["statistics"] = write_table(result.statistics, out / "statistics.csv")
    result.files.update(plot_monte_carlo(result.rows, out))
    return result
