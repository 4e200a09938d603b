"""Process helpers shared by the fault tests (psutil; a test module importing this is skipped
without it)."""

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
