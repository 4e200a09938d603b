"""A replay prints no ``INFO ... Meshcat listening at http://localhost:PORT`` line: the server is
an implementation detail of writing an HTML file."""

import logging

import pytest

from drake_tail.viz.replay import MeshcatUnavailable, start_meshcat


def _listening(records) -> list:
    return [r.getMessage() for r in records if "localhost" in r.getMessage()]


def test_starting_meshcat_logs_no_localhost_line(caplog):
    caplog.set_level(logging.INFO, logger="drake")
    try:
        start_meshcat()
    except MeshcatUnavailable as err:
        pytest.skip(str(err))
    assert _listening(caplog.records) == []
    assert logging.getLogger("drake").level == logging.INFO  # the level is restored


def test_drake_does_log_the_line_otherwise(caplog):
    """The check above can fail: Meshcat started as is logs the line at INFO."""
    from pydrake.geometry import Meshcat, MeshcatParams
    caplog.set_level(logging.INFO, logger="drake")
    params = MeshcatParams()
    params.port, params.host = 0, "localhost"
    try:
        Meshcat(params)
    except RuntimeError as err:
        pytest.skip(f"Meshcat could not start: {err}")
    assert _listening(caplog.records)
