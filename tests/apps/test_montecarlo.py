"""The Monte Carlo job (drake_tail.apps.montecarlo): the study and its tables and plots."""


from drake_tail.apps.montecarlo import run_monte_carlo
from drake_tail.io.tables import read_table
from tests.conftest import MC_STUDY, assert_rows_bitwise_equal

STUDY = MC_STUDY


def test_monte_carlo_writes_tables_and_plots(tmp_path, serial_rows):
    result = run_monte_carlo(tmp_path, engine="drake", processes=1, progress=False, **STUDY)
    assert_rows_bitwise_equal(result.rows, serial_rows)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["MANIFEST.json", "flights.csv", "statistics.csv", "success_rate.png",
                     "touchdown_error_histogram.png"]
    table = read_table(tmp_path / "flights.csv")
    assert len(table) == 8
    for written, row in zip(table, result.rows):
        assert written["touchdown_pitch_error"] == row["touchdown_pitch_error"]
        assert written["ctrl_I0"] == row["ctrl_I0"] and written["seed"] == row["seed"]
    assert len(read_table(tmp_path / "statistics.csv")) == 4


def test_batch_monte_carlo_writes_its_verification(tmp_path):
    """The batch engine with --verify: the verification table has one row per re-flown sample,
    within 1e-6 rad of the batch's touchdown pitch."""
    result = run_monte_carlo(tmp_path, engine="batch", verify=2, processes=1, progress=False,
                             **STUDY)
    assert result.engine == "batch" and len(result.rows) == 8
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["MANIFEST.json", "flights.csv", "statistics.csv", "success_rate.png",
                     "touchdown_error_histogram.png", "verification.csv"]
    table = read_table(tmp_path / "verification.csv")
    assert len(table) == 2 and all(row["pitch_difference"] <= 1e-6 for row in table)
    assert {r["engine"] for r in read_table(tmp_path / "flights.csv")} == {"batch"}
