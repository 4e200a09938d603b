"""A misbehaving cluster and interrupted pools (drake_tail.analysis.parallel): malformed
addresses refused before anything runs, a silent scheduler and a dying one end in a
SchedulerError within a bound, and no pool worker outlives an interruption or its parent."""

import math
import signal
import socket
import subprocess
import sys
import textwrap
import time

import pytest

from drake_tail.analysis.parallel import SchedulerError, check_scheduler_address, run_tasks
from tests.conftest import silent_scheduler
from tests.processes import alive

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
    assert time.monotonic() - start < 12.0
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
        deadline = time.monotonic() + 30
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                assert time.monotonic() < deadline, "the scheduler did not start"
                time.sleep(0.2)

        class KillAfterFirst:
            """A progress stream that kills the scheduler when the first task is done."""
            def write(self, text):
                if scheduler.poll() is None and "1/" in text:
                    scheduler.kill()

            def flush(self):
                pass

        import drake_tail.analysis.parallel as parallel
        real = parallel.Progress

        def progress(total, **kwargs):
            return real(total, **{**kwargs, "stream": KillAfterFirst(), "enabled": True})
        parallel.Progress = progress
        start = time.monotonic()
        try:
            with pytest.raises(SchedulerError, match="scheduler tcp://127.0.0.1") as info:
                run_tasks(time.sleep, [0.5] * 20, scheduler=address, progress=True, timeout=3.0)
        finally:
            parallel.Progress = real
        assert scheduler.poll() is not None, "the scheduler was not killed mid-run"
        assert time.monotonic() - start < 40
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


def test_interrupt_terminates_the_pool_workers():
    """KeyboardInterrupt (what SIGINT and, in the CLI, SIGTERM raise) while tasks run: the
    remaining tasks are cancelled and every worker ends before run_tasks re-raises."""
    before = {c.pid for c in psutil.Process().children(recursive=True)}
    seen = []

    def interrupt(signum, frame):
        for child in _pool_children(before):
            try:
                seen.append((child, " ".join(child.cmdline())))
            except psutil.Error:
                pass
        raise KeyboardInterrupt
    previous = signal.signal(signal.SIGALRM, interrupt)
    signal.setitimer(signal.ITIMER_REAL, 6.0)
    start = time.monotonic()
    try:
        with pytest.raises(KeyboardInterrupt):
            run_tasks(time.sleep, [60.0] * 4, processes=2, progress=False)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert time.monotonic() - start < 15
    workers = [p for p, cmdline in seen if "spawn_main" in cmdline]
    assert len(workers) == 2
    assert _wait_gone(workers, 3.0) == []


def test_workers_exit_when_their_parent_is_killed(tmp_path):
    """SIGKILL to the process that owns the pool (no clean-up possible there): its workers
    notice (PR_SET_PDEATHSIG, parent watchdog) and exit within seconds, not after their task."""
    script = tmp_path / "owner.py"
    script.write_text(textwrap.dedent("""
        import time
        from drake_tail.analysis.parallel import run_tasks
        if __name__ == "__main__":
            run_tasks(time.sleep, [120.0] * 2, processes=2, progress=False)
    """))
    owner = subprocess.Popen([sys.executable, str(script)])
    try:
        deadline = time.monotonic() + 60
        workers = []
        while len(workers) < 2:
            assert time.monotonic() < deadline, "the pool did not start"
            workers = [c for c in psutil.Process(owner.pid).children(recursive=True)
                       if "spawn_main" in " ".join(c.cmdline())]
            time.sleep(0.2)
        time.sleep(1.0)  # the workers are in their 120 s task
        owner.kill()
        owner.wait()
        assert _wait_gone(workers, 5.0) == []
    finally:
        if owner.poll() is None:
            owner.kill()
