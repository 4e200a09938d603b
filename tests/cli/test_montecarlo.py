"""``drake-tail montecarlo``: tables and plots, errors (exit code 2)."""

import pytest

from drake_tail.cli import main
from drake_tail.io.tables import read_table


def test_cli_montecarlo(tmp_path, capsys):
    out = tmp_path / "mc"
    assert main(["montecarlo", "--samples", "2", "--appendage", "wheel", "--noise-levels",
                 "0,0.02", "--processes", "1", "--no-progress", "--seed", "3", "--out",
                 str(out), "--control-rate", "500"]) == 0
    text = capsys.readouterr().out
    assert "4 flights" in text and "wheel, noise 0.02 rad" in text
    table = read_table(out / "flights.csv")
    assert len(table) == 4 and {r["appendage"] for r in table} == {"wheel"}
    assert {r["control_rate"] for r in table} == {500.0}
    assert (out / "success_rate.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "touchdown_error_histogram.png").stat().st_size > 1000


@pytest.mark.parametrize("argv", [
    ["montecarlo", "--samples", "0"], ["montecarlo", "--noise-levels", "a,b"],
    ["montecarlo", "--noise-levels", "-1"], ["montecarlo", "--model-error", "-0.1"],
    ["montecarlo", "--control-rate", "1000", "--delay", "0.0005"],
    ["montecarlo", "--appendage", "fish"],
])
def test_cli_montecarlo_bad_flags_exit_2(argv, tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main(argv + ["--out", str(tmp_path / "x"), "--no-progress"]))
    assert info.value.code == 2
    assert not (tmp_path / "x").exists()
