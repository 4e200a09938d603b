"""An interrupt is honoured within 5 s whatever the number of tasks: a local pool of thousands of
one-flight tasks (``montecarlo --chunk-size 1``) interrupted by SIGINT ends, its workers with it,
and leaves no leaked semaphore (the resource tracker's warning).

Before, the pool's loop waited in ``concurrent.futures.wait()``, which takes every pending
future's lock in Python code; the KeyboardInterrupt landing among those acquisitions left locks
held, the pool's manager thread blocked on its next ``set_result()``, and the interpreter hung
at exit. Run as a subprocess (the hang was at interpreter exit).
"""

import signal
import subprocess
import sys
import time

import pytest

psutil = pytest.importorskip("psutil")

SCRIPT = """
import math, sys
from drake_tail.analysis.parallel import run_tasks
if __name__ == "__main__":
    try:
        run_tasks(math.sqrt, [float(i) for i in range(40000)], processes=2, progress=False)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr, flush=True)
        sys.exit(130)
    print("finished", file=sys.stderr)
"""


@pytest.mark.parametrize("delay", [6.0, 7.5])
def test_interrupt_with_many_tasks_ends_within_5_s(tmp_path, delay):
    script = tmp_path / "many_tasks.py"
    script.write_text(SCRIPT)
    proc = subprocess.Popen([sys.executable, str(script)], stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(delay)  # the workers are started and the loop is busy with 40,000 futures
        if proc.poll() is not None:
            pytest.skip("the tasks finished before the interrupt")
        children = psutil.Process(proc.pid).children(recursive=True)
        proc.send_signal(signal.SIGINT)
        sent = time.monotonic()
        try:
            _, err = proc.communicate(timeout=5.0)
        except subprocess.TimeoutExpired:
            pytest.fail("no exit within 5 s of SIGINT (the pool hung)")
        elapsed = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    if "finished" in err:
        pytest.skip("the tasks finished before the interrupt")
    assert proc.returncode == 130, err
    assert "leaked semaphore" not in err and "leaked shared_memory" not in err, err
    assert elapsed < 5.0
    deadline = time.monotonic() + 3.0
    while [c for c in children if c.is_running() and c.status() != psutil.STATUS_ZOMBIE]:
        assert time.monotonic() < deadline, "a worker outlived the interrupted pool"
        time.sleep(0.1)
