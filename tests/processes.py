"""Process helpers shared by the fault tests (psutil; a test module importing this is skipped
without it) and a pool task that reports when its worker is ready.

The fault tests act when the workers *report* ready (a file each writes from inside its task), not
after a sleep that assumes an idle machine; their bounds only tell a hang from a slow start."""

import os
import time
from pathlib import Path

import pytest

psutil = pytest.importorskip("psutil")


def alive(processes):
    """The processes of ``processes`` still running (zombies count as gone)."""
    running = []
    for process in processes:
        try:
            if process.is_running() and process.status() != psutil.STATUS_ZOMBIE:
                running.append(process)
        except psutil.NoSuchProcess:
            pass
    return running


def report_and_sleep(task):
    """A pool task ``(folder, seconds)``: touch ``folder/ready-PID`` (the worker is past its
    start-up and inside its task), then sleep ``seconds``."""
    folder, seconds = task
    Path(folder, f"ready-{os.getpid()}").touch()
    time.sleep(seconds)


def wait_ready(folder, count: int, *, owner=None, bound: float = 300.0) -> list:
    """The ``count`` workers (psutil processes) that reported ready in ``folder``
    (:func:`report_and_sleep`), waiting for them. ``bound`` [s] only turns a pool that never
    starts into a failure instead of a hang; ``owner`` (a Popen) must stay alive meanwhile."""
    deadline = time.monotonic() + bound
    while True:
        pids = sorted(int(p.name.split("-", 1)[1]) for p in Path(folder).glob("ready-*"))
        if len(pids) >= count:
            return [psutil.Process(pid) for pid in pids]
        assert owner is None or owner.poll() is None, "the pool's owner ended before its workers"
        assert time.monotonic() < deadline, f"{len(pids)} of {count} workers ready in {bound} s"
        time.sleep(0.1)
