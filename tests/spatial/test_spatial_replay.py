"""3D Meshcat replays are self-contained HTML files (skipped when Meshcat cannot start)."""

import math

import pytest

from drake_tail.model.spatial_params import paper_spatial_tail, paper_spatial_wheels
from drake_tail.viz.replay import start_meshcat
from drake_tail.viz.spatial_replay import MeshcatUnavailable, record_cone, record_reorientation


def _meshcat_or_skip():
    try:
        return start_meshcat()
    except MeshcatUnavailable as err:
        pytest.skip(str(err))


@pytest.mark.parametrize("kind", ["cone", "wheels3", "tail2"])
def test_replay_is_self_contained_html(tmp_path, kind):
    meshcat = _meshcat_or_skip()
    path = tmp_path / f"{kind}.html"
    if kind == "cone":
        written, result = record_cone(path, params=paper_spatial_tail(),
                                      cone_angle=math.radians(45), cycles=1, period=0.5,
                                      meshcat=meshcat)
    else:
        params = paper_spatial_wheels() if kind == "wheels3" else paper_spatial_tail()
        written, result = record_reorientation(path, params=params, duration=0.5,
                                               meshcat=meshcat)
        assert result.summary()["final_attitude_error"] < 1e-6
    text = written.read_text()
    assert written == path and len(text) > 100_000
    assert "<html" in text.lower() and "animation" in text.lower()
    assert "http://" not in text.split("<script", 1)[0]  # no remote resources in the head
