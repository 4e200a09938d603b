"""``drake-tail sweep --engine``: the closed-loop checks on the batch engine; bad values exit 2."""

import json

import pytest

from drake_tail.cli import main


def test_cli_sweep_batch_engine(tmp_path, capsys):
    assert main(["sweep", "--samples", "2", "--verify", "3", "--engine", "batch", "--json",
                 "--processes", "1", "--no-progress", "--out", str(tmp_path / "s")]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["verified"] == 3 and summary["failed_simulations"] == 0
    assert summary["worst_relative_difference"]["peak_torque"] < 1e-3


def test_cli_sweep_bad_engine_exits_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main(["sweep", "--engine", "fish", "--out", str(tmp_path / "s")]))
    assert info.value.code == 2
    assert "--engine" in capsys.readouterr().err
    assert not (tmp_path / "s").exists()
