"""A misbehaving cluster and interrupted pools (drake_tail.analysis.parallel): malformed
addresses refused before anything runs, a silent scheduler and a dying one end in a
SchedulerError within a bound, and no pool worker outlives an interruption or its parent."""

import math
import os
import re
import signal
import socket
import subprocess
import sys
import textwrap
import threading
import time

import pytest

from drake_tail.analysis.parallel import SchedulerError, check_scheduler_address, run_tasks
from tests.conftest import silent_scheduler
from tests.processes import alive, report_and_sleep, wait_ready

psutil = pytest.importorskip("psutil")


@pytest.mark.parametrize("address", ["garbage", "foo://x:1", "tcp://host", "tcp://:8786",
                                     "tcp://host:0", "tcp://host:99999", "tcp://a b:1", ""])
def test_malformed_addresses_are_refused_up_front(address):
    with pytest.raises(SchedulerError, match="accepted form") as info:
        run_tasks(math.sqrt, [1.0], scheduler=address, progress=False)
    assert info.value.field == "scheduler"


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:8786", "localhost:8786",
                                     "tls://[::1]:8786", "tcp://scheduler.example.org:1"])
def test_well_formed_addresses_pass(address):
    assert check_scheduler_address(address) == address


def test_silent_scheduler_is_an_error_not_a_hang():
    """A port that accepts and never answers Dask's handshake (which Dask's own connect timeout
    does not cover): SchedulerError after timeout + 5 s at most."""
    pytest.importorskip("distributed")
    address, accepted, close = silent_scheduler()
    start = time.monotonic()
    try:
        with pytest.raises(SchedulerError, match="no answer within 2 s"):
            run_tasks(math.sqrt, [1.0, 4.0], scheduler=address, progress=False, timeout=2.0)
    finally:
        close()
    assert time.monotonic() - start < 60.0  # a hang bound, generous for a loaded machine
    assert accepted, "the client never connected: the test did not test the handshake"


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_scheduler_killed_mid_run():
    """A real scheduler and worker on 127.0.0.1; the scheduler is SIGKILLed after the first
    result: SchedulerError naming it within a bound, not FutureCancelledError or a hang."""
    pytest.importorskip("distributed")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    scheduler = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler",
                                  "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                               "--nworkers", "1", "--nthreads", "1", "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                assert time.monotonic() < deadline, "the scheduler did not start"
                time.sleep(0.2)

        class KillAfterFirst:
            """A progress stream that kills the scheduler at the first line counting a finished
            task (off a terminal the bar prints every tenth of the tasks: "2/20")."""
            def write(self, text):
                if scheduler.poll() is None and re.search(r"\b[1-9][0-9]*/20\b", text):
                    scheduler.kill()

            def flush(self):
                pass

        import drake_tail.analysis.parallel as parallel
        real = parallel.progress_bar

        def progress(total, **kwargs):
            return real(total, **{**kwargs, "stream": KillAfterFirst(), "enabled": True})
        parallel.progress_bar = progress
        start = time.monotonic()
        try:
            with pytest.raises(SchedulerError, match="scheduler tcp://127.0.0.1") as info:
                run_tasks(time.sleep, [0.5] * 20, scheduler=address, progress=True, timeout=10.0)
        finally:
            parallel.progress_bar = real
        assert scheduler.poll() is not None, "the scheduler was not killed mid-run"
        assert time.monotonic() - start < 120  # a hang bound, generous for a loaded machine
        assert info.value.field == "scheduler"
    finally:
        for process in (worker, scheduler):
            process.kill()
            process.wait()


def _pool_children(before):
    return [c for c in psutil.Process().children(recursive=True) if c.pid not in before]


def _wait_gone(processes, seconds):
    deadline = time.monotonic() + seconds
    while alive(processes) and time.monotonic() < deadline:
        time.sleep(0.1)
    return alive(processes)


def test_interrupt_terminates_the_pool_workers(tmp_path):
    """KeyboardInterrupt (what SIGINT and, in the CLI, SIGTERM raise) while tasks run: the
    remaining tasks are cancelled and every worker ends (their 600 s tasks would keep them).
    The interruption comes once both workers report being inside a task, however long the
    machine takes to start them."""
    workers = []

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    def interrupt_when_ready():
        try:
            workers.extend(wait_ready(tmp_path, 2))
        finally:  # also when they never start: a failure, not a 600 s hang
            os.kill(os.getpid(), signal.SIGALRM)
    previous = signal.signal(signal.SIGALRM, interrupt)
    watcher = threading.Thread(target=interrupt_when_ready, daemon=True)
    watcher.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            run_tasks(report_and_sleep, [(str(tmp_path), 600.0)] * 4, processes=2,
                      progress=False)
    finally:
        watcher.join(30)
        signal.signal(signal.SIGALRM, previous)
    assert len(workers) == 2
    assert _wait_gone(workers, 60.0) == []


def test_workers_exit_when_their_parent_is_killed(tmp_path):
    """SIGKILL to the process that owns the pool (no clean-up possible there), once both workers
    report being inside their 600 s task: they notice (PR_SET_PDEATHSIG, parent watchdog) and
    exit, long before their task would end."""
    script = tmp_path / "owner.py"
    script.write_text(textwrap.dedent("""
        import os, sys, time
        from pathlib import Path
        from drake_tail.analysis.parallel import run_tasks

        def report_and_sleep(seconds):
            Path(sys.argv[1], f"ready-{os.getpid()}").touch()
            time.sleep(seconds)

        if __name__ == "__main__":
            run_tasks(report_and_sleep, [600.0] * 2, processes=2, progress=False)
    """))
    owner = subprocess.Popen([sys.executable, str(script), str(tmp_path)])
    try:
        workers = wait_ready(tmp_path, 2, owner=owner)
        owner.kill()
        owner.wait()
        assert _wait_gone(workers, 60.0) == []
    finally:
        if owner.poll() is None:
            owner.kill()
