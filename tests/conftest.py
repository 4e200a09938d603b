import os
import socket
import threading

import matplotlib

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

# the shared seeded random design of the tests (one TemplateParams per call)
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
