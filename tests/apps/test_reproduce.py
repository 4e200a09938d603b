"""`drake-tail reproduce`: every file, parsable, real images, a recorded animation, claims that
are computed (a perturbed input flips one), and a real-browser render of the replay."""
import base64
import json
import math
import re

import pytest

from drake_tail.apps.reproduce import (
    OUTPUT_FILES,
    PaperSetup,
    evaluate_claims,
    landing_conclusion,
    reproduce,
)
from drake_tail.drake.maneuver import simulate
from tests.browser import chromium, headless, page_requests


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    summary = reproduce(out, quiet=True)
    return out, summary


def _require_replay(summary):
    if summary["replay"] != "replay_tail_vs_wheel.html":
        pytest.skip(f"Meshcat could not start here: {summary['replay']}")


def test_every_file_is_written(results):
    out, summary = results
    for name in OUTPUT_FILES:
        if name == "replay_tail_vs_wheel.html" and summary["replay"] != name:
            continue  # Meshcat could not start (the summary says why); checked below
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no staging left


def test_no_key_named_tail_sweep_or_motor_speed(results):
    """One meaning per word (tests/cli/test_words.py covers the --json of the other commands)."""
    from tests.cli.test_words import _bad_keys
    out, _ = results
    for name in ("summary.json", "design.json", "holonomy.json"):
        assert _bad_keys(json.loads((out / name).read_text())) == [], name
    assert "motor_speed" not in (out / "table1.csv").read_text().splitlines()[0]


def test_json_and_claims(results):
    out, _ = results
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["figure3"]) == {"tail_r0.4", "wheel_r0.4"}
    assert set(summary["figure4"]) == {"tail_r0.4", "wheel_r0.4", "tail_r0", "wheel_r0"}
    for case in summary["figure4"].values():
        for key in ("peak_torque", "peak_hinge_rate", "peak_power", "hinge_sweep",
                    "body_rotation", "final_body_angle_error", "momentum_drift", "saturated"):
            assert key in case
        assert abs(case["final_body_angle_error"]) < 1e-6
    assert set(summary["claims"]) == {"VI.A.a", "VI.A.b", "VI.A.c", "VI.B.a", "VI.B.b"}
    for claim in summary["claims"].values():
        assert isinstance(claim["confirmed"], bool) and claim["wording"] and claim["numbers"]
    # This run confirms every conclusion of the paper.
    assert all(c["confirmed"] for c in summary["claims"].values())
    design = json.loads((out / "design.json").read_text())
    assert design["eq14_tail_mass_kg"] == pytest.approx(0.476, abs=5e-4)  # docs/errata.md item 8
    assert design["eq12_bang_bang_torque_N_m"] == pytest.approx(-4 * 2 * math.radians(10) / 0.04)
    holonomy = json.loads((out / "holonomy.json").read_text())
    assert holonomy["condition_matches_2_mu_h0_r_l_sin_q"] is True
    assert [c["holonomic"] for c in holonomy["cases"]] == [True] * 5 + [False]
    assert [c["time_invariant"] for c in holonomy["cases"]] == [True, True, False, False, False,
                                                                None]
    table = (out / "table1.csv").read_text().splitlines()
    assert len(table) == 1 + 4 and table[0].startswith("phase,")
    land = summary["landing"]
    assert {row["appendage"] for row in land["rows"]} == {"tail", "wheel", "none"}
    assert land["conclusion"] == landing_conclusion(land["surviving_range"])
    assert "Does the tail help it land?" in (out / "REPORT.md").read_text()


def test_landing_conclusion_from_surviving_ranges():
    """The landing step's conclusion is the comparison of the surviving ranges' widths."""
    out = landing_conclusion({"tail": [0.0, 0.0], "wheel": [-0.5, 1.0], "none": [-0.5, 0.0]})
    assert out == {"width": {"tail": 0.0, "wheel": 1.5, "none": 0.5},
                   "tail_widens_range": False, "wheel_widens_range": True}
    assert landing_conclusion({"tail": [-1.0, 0.0], "none": None})["tail_widens_range"]


def test_pngs_are_real_images(results):
    import matplotlib.image as mpimg
    out, _ = results
    for name, min_w, min_h in (("figure3.png", 1000, 300), ("figure4.png", 1000, 600),
                               ("table1.png", 600, 350)):
        image = mpimg.imread(out / name)
        h, w = image.shape[:2]
        assert w >= min_w and h >= min_h, (name, w, h)
        assert image[..., :3].std() > 0.05  # not blank


def _decoded_payloads(html: str):
    for b64 in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html):
        yield base64.b64decode(b64)


def test_html_contains_the_recorded_animation(results):
    out, summary = results
    _require_replay(summary)
    html = (out / "replay_tail_vs_wheel.html").read_text()
    payloads = list(_decoded_payloads(html))
    assert payloads, "no embedded Meshcat commands"
    animation = [p for p in payloads if b"set_animation" in p]
    assert animation, "the replay has no animation (a still frame)"
    # Keyframes for both templates' bodies and appendages.
    blob = b"".join(animation)
    for path in (b"tail/body", b"tail/tail", b"wheel/body", b"wheel/wheel"):
        assert path in blob, path
    assert blob.count(b"time") > 100
    assert "cdn.jsdelivr" not in html.split("<script")[0]  # nothing fetched before the viewer


def _screenshot(browser, html_path, png_path, budget_ms, profile, net_log):
    """Render ``html_path`` headless, sealed off the network (:func:`tests.browser.headless`)."""
    headless(browser, html_path.as_uri(), profile=profile, net_log=net_log, budget_ms=budget_ms,
             args=[f"--screenshot={png_path}"], timeout=600)


def test_page_request_classifier(tmp_path):
    """The net-log reading of the browser test tells the page's requests from Chromium's."""
    types = {"URL_REQUEST_START_JOB": 7, "SOCKET_ALIVE": 3}
    events = [
        {"type": 7, "params": {"url": "https://update.googleapis.com/x",
                               "initiator": "not an origin",
                               "network_isolation_key": "null null"}},
        {"type": 7, "params": {"url": "https://www.google.com/async/folae",
                               "initiator": "not an origin",
                               "network_isolation_key": "https://google.com https://google.com"}},
        {"type": 7, "params": {"url": "https://cdn.jsdelivr.net/three.js", "initiator": "null",
                               "network_isolation_key": "file:// file://"}},
        {"type": 7, "params": {"url": "https://example.org/frame.js",
                               "initiator": "not an origin",
                               "network_isolation_key": "file:// file://"}},
        {"type": 3, "params": {}}]
    path = tmp_path / "net_log.json"
    path.write_text(json.dumps({"constants": {"logEventTypes": types}, "events": events})[:-2])
    assert page_requests(path) == (4, ["https://cdn.jsdelivr.net/three.js",
                                       "https://example.org/frame.js"])


def test_replay_renders_in_headless_chromium(results, tmp_path):
    """Offline (file://, in a fresh network namespace where allowed, no name resolution,
    background networking off): WebGL with SwiftShader draws the models: the body grey, the
    wheel red and the tail black are all on screen; the net log shows that the page requested
    nothing but file: and data: URLs."""
    import matplotlib.image as mpimg
    browser = chromium()
    if browser is None:
        pytest.skip("Chromium is not installed (.ci/run installs Debian's chromium)")
    out, summary = results
    _require_replay(summary)
    png, net_log = tmp_path / "shot.png", tmp_path / "net_log.json"
    page = out / "replay_tail_vs_wheel.html"
    _screenshot(browser, page, png, 6000, tmp_path / "profile", net_log)
    if not png.exists():
        pytest.skip("Chromium could not take a screenshot on this machine")
    rgb = mpimg.imread(png)[..., :3]
    red = (rgb[..., 0] > 0.45) & (rgb[..., 1] < 0.15) & (rgb[..., 2] < 0.15)
    dark = rgb.max(axis=-1) < 0.2
    assert red.sum() > 500, "the red wheel is not drawn"
    assert dark.sum() > 100, "the black tail is not drawn"
    assert rgb.std() > 0.05
    _, requests = page_requests(net_log)
    outside = [url for url in requests if not url.startswith(("file:", "data:", "blob:"))]
    assert outside == [], f"the replay page requested outside URLs: {outside}"


def test_a_perturbed_input_flips_a_claim():
    """VI.B.a (a tail needs much more torque and speed at the CoM than at the edge) holds for
    the paper's edge r = 0.4 m but not if the "edge" is only 2 cm from the CoM."""
    def run(r_edge):
        setup = PaperSetup(r_edge=r_edge)
        kw = dict(dtheta=math.radians(10), duration=0.2, log_period=1e-3)
        cases = {"tail_r0.4": simulate(params=setup.tail(r_edge), **kw),
                 "wheel_r0.4": simulate(params=setup.wheel(r_edge), **kw),
                 "tail_r0": simulate(params=setup.tail(0.0), **kw),
                 "wheel_r0": simulate(params=setup.wheel(0.0), **kw)}
        return evaluate_claims(cases, cases, duration=0.2)
    assert run(0.4)["VI.B.a"]["confirmed"]
    assert not run(0.02)["VI.B.a"]["confirmed"]


def test_rerun_replaces_files_and_interruption_leaves_old_ones(tmp_path, monkeypatch):
    import drake_tail.apps.reproduce as rp
    out = tmp_path / "res"
    out.mkdir()
    (out / "figure3.png").write_bytes(b"old")
    def boom(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(rp, "holonomy_cases", boom)
    with pytest.raises(KeyboardInterrupt):
        rp.reproduce(out, quiet=True, html=False)
    assert (out / "figure3.png").read_bytes() == b"old"  # untouched: nothing half-written
    assert sorted(p.name for p in out.iterdir()) == ["figure3.png"]
