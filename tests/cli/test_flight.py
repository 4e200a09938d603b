"""``drake-tail flight``: JSON, flags, --plot, --html, errors (exit code 2)."""
import json

import pytest

from drake_tail.cli import main
from drake_tail.drake.flight import simulate_flight
from drake_tail.model.params import paper_tail


@pytest.fixture(scope="module")
def perfect():
    """Continuous control, perfect model, no noise: the extended phase with the paper's tail."""
    return {("extended", "tail"): simulate_flight(phase="extended", params=paper_tail())}


FIELDS = ("flight_time", "touchdown_pitch_error", "touchdown_hinge_angle",
          "touchdown_hinge_rate", "hinge_in_range", "peak_torque", "peak_rotor_speed")


def test_cli_flight_json_defaults(capsys, perfect):
    assert main(["flight", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in FIELDS:
        assert key in data
    reference = perfect[("extended", "tail")].summary()
    assert data["flight_time"] == 0.08 and data["hinge_in_range"] is True
    assert data["appendage"] == "tail" and data["control_rate"] is None and data["noise"] == 0
    for key in FIELDS:
        assert data[key] == reference[key]


def test_cli_flight_flags_plot_and_html(tmp_path, capsys):
    from drake_tail.viz.replay import MeshcatUnavailable, start_meshcat
    try:
        start_meshcat()
    except MeshcatUnavailable as err:
        pytest.skip(f"Meshcat cannot start here: {err}")
    png, html = tmp_path / "flight.png", tmp_path / "flight.html"
    code = main(["flight", "--json", "--phase", "gathered", "--appendage", "wheel",
                 "--control-rate", "500", "--noise", "0.002", "--seed", "3", "--delay", "0.004",
                 "--model-error", "0.1", "--torque-limit", "150", "--plot", str(png),
                 "--html", str(html)])
    data = json.loads(capsys.readouterr().out)
    assert code == (0 if data["success"] else 1)  # a failed flight exits 1
    assert data["appendage"] == "wheel" and data["control_rate"] == 500.0
    assert data["delay"] == 0.004 and data["torque_limit"] == 150.0
    assert data["peak_torque"] <= 150.0 * (1 + 1e-12)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = html.read_text()
    assert "<html" in text.lower() and "meshcat" in text.lower()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["flight.html", "flight.png"]
    # the hinge leaves the range: said in the output and in the exit code (issue 13)
    assert main(["flight", "--json", "--q-min-deg", "-60"]) == 1
    assert json.loads(capsys.readouterr().out)["hinge_in_range"] is False


@pytest.mark.parametrize("argv", [
    ["flight", "--control-rate", "-5"], ["flight", "--delay", "0.001"],
    ["flight", "--control-rate", "1000", "--delay", "0.0015"], ["flight", "--noise", "-1"],
    ["flight", "--q0-deg", "150"], ["flight", "--phase", "bogus"], ["flight", "--rho", "0.3"],
    ["flight", "--control-rate", "fast"], ["flight", "--q-min-deg", "50", "--q-max-deg", "40"],
])
def test_cli_flight_bad_flags_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main(argv))
    assert info.value.code == 2
    assert "error" in capsys.readouterr().err
