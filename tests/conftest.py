import os
import socket
import threading

import matplotlib

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

# the shared seeded random design of the tests (one TemplateParams per call)
from drake_tail.analysis.monte_carlo import monte_carlo_tasks, run_flight_task  # noqa: E402
from drake_tail.analysis.parallel import run_tasks  # noqa: E402
from drake_tail.model.sampling import random_params  # noqa: E402, F401


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)


def silent_scheduler():
    """A socket on 127.0.0.1 that accepts connections and never answers:
    ``(address, accepted, close)`` with the accepted connections (a list that grows)."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(16)
    accepted = []

    def serve():
        while True:
            try:
                accepted.append(server.accept()[0])
            except OSError:
                return

    threading.Thread(target=serve, daemon=True).start()

    def close():
        for conn in accepted:
            conn.close()
        server.close()

    return f"tcp://127.0.0.1:{server.getsockname()[1]}", accepted, close


#: A small seeded Monte Carlo study shared by the study's and the job's tests.
MC_STUDY = dict(samples=2, seed=11, noise_levels=(0.0, 0.01), model_error=0.1, rate_error=0.1,
                control_rate=1000.0)


def assert_rows_bitwise_equal(rows_a, rows_b):
    """Two lists of result rows are the same, floats bit for bit (but the rows' wall time, which
    the data tables leave out)."""
    assert len(rows_a) == len(rows_b)
    for a, b in zip(rows_a, rows_b):
        a = {k: v for k, v in a.items() if k != "wall_time"}
        b = {k: v for k, v in b.items() if k != "wall_time"}
        assert a.keys() == b.keys()
        for key in a:
            if isinstance(a[key], float):
                assert np.float64(a[key]).tobytes() == np.float64(b[key]).tobytes(), key
            else:
                assert a[key] == b[key], key


@pytest.fixture(scope="module")
def serial_rows():
    """MC_STUDY's rows, serially (the reference for the pool, Dask and the job)."""
    return run_tasks(run_flight_task, monte_carlo_tasks(**MC_STUDY), processes=1, progress=False)
