"""``drake-tail reproduce``: exit code, the claims line and the summary file."""

from drake_tail.cli import main


def test_cli_reproduce(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path / "r"), "--no-html", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "5 of 5 conclusions" in text
    assert (tmp_path / "r" / "summary.json").is_file()
