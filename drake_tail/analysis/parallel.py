"""Run many independent tasks - sweeps, Monte Carlo - on a local process pool or a Dask cluster.

:func:`run_tasks` is generic: ``function`` is any picklable, module-level callable and each task
one picklable argument (a dict of inputs is the usual choice); results come back in task order
whatever the scheduling, so a seeded study gives the same table on one core, a pool or a cluster
as long as each task carries its own seed.

* Local (default): ``concurrent.futures.ProcessPoolExecutor`` with the ``"spawn"`` start method
  (a fresh interpreter per worker: safe with Drake's threads and pybind11 state, unlike fork).
  ``processes=1`` runs the tasks in this process, one after the other (no pool). As always with
  "spawn", a script that starts a pool must guard its top level with
  ``if __name__ == "__main__":``.
* Dask: ``scheduler`` is a scheduler address (``"tcp://host:8786"``), a
  ``dask.distributed.Client`` or a cluster object (e.g. ``LocalCluster``); the tasks go through
  ``Client.map`` / ``Client.gather``. The workers must be able to import ``function``'s module.

Failure modes are bounded. A malformed address is refused before anything runs
(:func:`check_scheduler_address`); a scheduler that does not complete Dask's handshake within
``timeout`` seconds (e.g. a port that accepts and never answers), that is lost during the run or
that cancels the tasks raises :class:`SchedulerError` naming the address. An interruption
(``KeyboardInterrupt``, or SIGTERM turned into one by the command line) cancels the remaining
tasks and terminates the local workers before it propagates; a local worker also exits by itself
when its parent process dies (SIGKILL), so no worker outlives the study.
"""

import ctypes
import logging
import math
import multiprocessing
import os
import queue
import re
import signal
import sys
import threading
import time
from concurrent.futures import CancelledError, ProcessPoolExecutor
from concurrent.futures import process as _process_module
from concurrent.futures.process import BrokenProcessPool

from tqdm import tqdm

from drake_tail.model.errors import DrakeTailError

__all__ = ["MAIN_GUARD_MESSAGE", "SCHEDULER_TIMEOUT", "SchedulerError", "TaskError",
           "progress_bar", "check_scheduler_address", "max_processes", "check_processes",
           "run_tasks"]

SCHEDULER_TIMEOUT = 10.0  # [s] connect + handshake with a Dask scheduler; also its lost-grace

# [scheme://]host:port, host a name, an IPv4 address or a bracketed IPv6 address
_ADDRESS = re.compile(r"^(?:(?P<scheme>[A-Za-z][A-Za-z0-9+.-]*)://)?"
                      r"(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(?P<port>[0-9]{1,5})$")
_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")

MAIN_GUARD_MESSAGE = (
    "the process pool's workers could not start the tasks: a script that runs a parallel study "
    "(monte_carlo, a sweep, run_tasks) must guard its top level with "
    "'if __name__ == \"__main__\":' because each worker of the \"spawn\" pool re-imports the "
    "script (without the guard the workers start the study again and die). Put the call under "
    "the guard, or pass processes=1")


class SchedulerError(DrakeTailError):
    """The Dask scheduler is malformed, unreachable, silent or lost (``field="scheduler"``)."""

    def __init__(self, message: str):
        super().__init__(message, field="scheduler")


class TaskError(RuntimeError):
    """A task raised: the message names its index; ``__cause__`` is the original exception."""

    def __init__(self, index, task, error):
        super().__init__(f"task {index} failed: {type(error).__name__}: {error}")
        self.index, self.task = index, task


class _SparseLines:
    """A text stream for tqdm off a terminal: each refresh becomes one line (tqdm's carriage
    returns and padding dropped), so a log file gets a readable line per refresh."""

    def __init__(self, stream):
        self.stream = stream

    def write(self, text: str) -> None:
        line = text.replace("\r", "").rstrip()
        if line:
            self.stream.write(line + "\n")

    def flush(self) -> None:
        getattr(self.stream, "flush", lambda: None)()


def progress_bar(total: int, *, enabled: bool = True, label: str = "tasks", stream=None) -> tqdm:
    """A ``tqdm`` progress bar on ``stream`` (default stderr) for ``total`` tasks.

    On a terminal it redraws one line; elsewhere (a pipe, a log file) it prints a line every
    10 % of the tasks and at the end.

    Args:
        total: the number of tasks.
        enabled: ``False`` (``--no-progress``) prints nothing (tqdm's ``disable``).
        label: the bar's description.
        stream: a text stream; default ``sys.stderr``.

    Returns:
        The bar; call ``update(n)`` per finished task and ``close()`` at the end.
    """
    stream = stream or sys.stderr
    if getattr(stream, "isatty", lambda: False)():
        return tqdm(total=int(total), desc=label, file=stream, disable=not enabled)
    return tqdm(total=int(total), desc=label, file=_SparseLines(stream), disable=not enabled,
                miniters=max(1, math.ceil(int(total) / 10)), mininterval=0.0,
                maxinterval=math.inf, ascii=True)


def check_scheduler_address(address: str) -> str:
    """Check the form of a Dask scheduler address, ``[scheme://]host:port`` (scheme one of tcp,
    tls, ws, wss, ucx; port 1-65535), without connecting.

    Returns:
        ``address``.

    Raises:
        SchedulerError: the address is malformed (the message gives the accepted form).
    """
    form = "accepted form [tcp://]HOST:PORT (schemes " + ", ".join(_SCHEMES) + ", port 1-65535)"
    match = _ADDRESS.match(address.strip()) if isinstance(address, str) else None
    if match is None:
        raise SchedulerError(f"scheduler {address!r}: not a scheduler address; {form}")
    if match["scheme"] is not None and match["scheme"].lower() not in _SCHEMES:
        raise SchedulerError(f"scheduler {address!r}: unknown scheme {match['scheme']!r}; {form}")
    if not 1 <= int(match["port"]) <= 65535:
        raise SchedulerError(f"scheduler {address!r}: port {match['port']} out of range; {form}")
    return address


def _default_processes() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def max_processes() -> int:
    """The largest local pool :func:`run_tasks` starts: 4 x the CPUs available to this process.
    The tasks are CPU-bound, so more workers than CPUs only add start-up time and memory (each
    worker is an interpreter that imports Drake)."""
    return 4 * _default_processes()


def check_processes(processes) -> None:
    """Refuse a local pool size outside ``1 .. max_processes()``.

    Raises:
        ValueError: naming ``processes`` and the accepted range.
    """
    limit = max_processes()
    if not (isinstance(processes, int) and 1 <= processes <= limit):
        raise ValueError(f"processes = {processes!r}: accepted range 1 .. {limit} (an integer; "
                         f"4 x the {_default_processes()} CPUs available)")


def run_tasks(function, tasks, *, scheduler=None, processes: "int | None" = None,
              progress: bool = True, start_method: str = "spawn", label: str = "tasks",
              timeout: float = SCHEDULER_TIMEOUT) -> list:
    """``[function(task) for task in tasks]``, in parallel, results in task order.

    Args:
        function: a picklable (module-level) callable of one argument.
        tasks: an iterable of picklable arguments.
        scheduler: ``None`` for a local process pool; a Dask scheduler address (str), a
            ``dask.distributed.Client`` or a cluster object to run on Dask.
        processes: local pool size, 1 .. :func:`max_processes` (default: the CPUs available to
            this process, at most the number of tasks); 1 runs in this process. Ignored with
            ``scheduler``.
        progress: show a progress bar on stderr.
        start_method: multiprocessing start method of the local pool (``"spawn"`` or
            ``"forkserver"``; ``"fork"`` is unsafe with Drake's threads).
        label: progress-bar label.
        timeout: [s] how long a Dask scheduler may take to complete the handshake, and how long
            it may stay unreachable during the run.

    Returns:
        The list of results, ``results[i] = function(tasks[i])``.

    Raises:
        TaskError: a task raised (the first failure; the remaining tasks are cancelled).
        SchedulerError: the Dask scheduler is malformed, silent, unreachable or lost.
        DrakeTailError: the local pool broke (a worker died), as it does when the calling script
            lacks an ``if __name__ == "__main__":`` guard (:data:`MAIN_GUARD_MESSAGE`).
        ValueError: bad ``processes``.
    """
    if isinstance(scheduler, str):
        check_scheduler_address(scheduler)
    tasks = list(tasks)
    if not tasks:
        return []
    if getattr(multiprocessing.current_process(), "_inheriting", False):
        # A spawned worker is importing an unguarded script that starts a pool again.
        raise DrakeTailError(MAIN_GUARD_MESSAGE, field="__main__")
    bar = progress_bar(len(tasks), enabled=progress, label=label)
    try:
        if scheduler is not None:
            return _run_dask(function, tasks, scheduler, bar, timeout)
        if processes is None:
            processes = _default_processes()
        check_processes(processes)
        processes = min(processes, len(tasks))
        if processes == 1:
            results = []
            for index, task in enumerate(tasks):
                try:
                    results.append(function(task))
                except Exception as err:
                    raise TaskError(index, task, err) from err
                bar.update()
            return results
        return _run_pool(function, tasks, processes, start_method, bar)
    finally:
        bar.close()


def _worker_init(parent_pid: int) -> None:
    """Pool-worker setup: leave SIGINT to the parent (which cancels and terminates the pool) and
    exit as soon as the parent is gone: ``PR_SET_PDEATHSIG`` on Linux, plus a watchdog thread
    that polls the parent's PID (any platform; covers a parent killed by SIGKILL)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:  # the parent died before this worker started
        os._exit(1)

    def watchdog():
        while os.getppid() == parent_pid:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watchdog, name="drake-tail-parent-watchdog", daemon=True).start()


def _terminate_workers(pool: ProcessPoolExecutor, grace: float = 2.0) -> None:
    """Cancel what has not started and end every worker process now (SIGTERM, then SIGKILL after
    ``grace`` seconds). ``ProcessPoolExecutor`` has no public way to stop running tasks on
    Python < 3.14, hence its ``_processes`` and manager-thread internals."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    manager = getattr(pool, "_executor_manager_thread", None)
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    deadline = time.monotonic() + grace
    for process in processes:
        process.join(max(0.0, deadline - time.monotonic()))
        if process.is_alive():
            process.kill()
            process.join(1.0)
    if manager is not None:
        # The pool's manager thread ends once its workers are gone; drop its exit hook so
        # that the interpreter does not wake a closed pipe at exit (EBADF, Python 3.11).
        manager.join(grace)
        if not manager.is_alive():
            getattr(_process_module, "_threads_wakeups", {}).pop(manager, None)


def _next_finished(finished: "queue.SimpleQueue"):
    """The next completed future (short timed waits: a signal is handled within 0.2 s)."""
    while True:
        try:
            return finished.get(timeout=0.2)
        except queue.Empty:
            continue


def _run_pool(function, tasks, processes, start_method, bar):
    context = multiprocessing.get_context(start_method)
    pool = ProcessPoolExecutor(max_workers=processes, mp_context=context,
                               initializer=_worker_init, initargs=(os.getpid(),))
    try:
        # Completed futures arrive on a SimpleQueue (its put never blocks the pool's manager
        # thread), not through concurrent.futures.wait(): wait() takes every pending future's
        # lock in Python code, and a KeyboardInterrupt landing among those acquisitions leaves
        # some held, so the manager thread blocks forever on its next set_result() and the
        # interpreter hangs at exit (thousands of futures with a chunk size of 1).
        finished = queue.SimpleQueue()
        futures = []
        for task in tasks:
            future = pool.submit(function, task)
            future.add_done_callback(finished.put)
            futures.append(future)
        index_of = {future: index for index, future in enumerate(futures)}
        for _ in range(len(futures)):
            done = [_next_finished(finished)]
            for future in done:
                error = future.exception()
                if isinstance(error, BrokenProcessPool):  # a worker died, not a task's error
                    raise error
                if error is not None:
                    index = index_of[future]
                    raise TaskError(index, tasks[index], error) from error
                bar.update()
        results = [future.result() for future in futures]
    except BrokenProcessPool:
        _terminate_workers(pool)
        raise DrakeTailError(MAIN_GUARD_MESSAGE, field="__main__") from None
    except BaseException:
        _terminate_workers(pool)
        raise
    pool.shutdown(wait=True)
    return results


def _connect(scheduler, timeout):
    """A ``Client`` for an address or a cluster object, within ``timeout`` seconds. Dask's own
    ``timeout`` covers the TCP connection but not the handshake (a port that accepts and never
    answers blocks forever), so the connection is made in a daemon thread and abandoned if it
    does not finish in time."""
    from dask.distributed import Client
    box = {}

    def connect():
        try:
            box["client"] = Client(scheduler, timeout=f"{timeout}s")
        except BaseException as err:  # reported by the caller's thread
            box["error"] = err

    name = scheduler if isinstance(scheduler, str) else type(scheduler).__name__
    thread = threading.Thread(target=connect, name="drake-tail-dask-connect", daemon=True)
    thread.start()
    thread.join(timeout + 5.0)
    if thread.is_alive():
        raise SchedulerError(f"scheduler {name}: no answer within {timeout:g} s (the port "
                             "accepts connections but does not speak Dask's protocol, or the "
                             "scheduler is stuck)")
    if "error" in box:
        err = box["error"]
        raise SchedulerError(f"scheduler {name}: cannot connect within {timeout:g} s: "
                             f"{type(err).__name__}: {err}") from None
    return box["client"]


def _run_dask(function, tasks, scheduler, bar, timeout):
    try:  # optional and slow to import (~2 s): only when a Dask run is asked for
        from dask.distributed import Client
        from dask.distributed import wait as dask_wait
    except ImportError as err:
        raise SchedulerError("scheduler: running on Dask needs dask[distributed] "
                             "(pip install 'drake-tail[dask]')") from err
    own_client = not isinstance(scheduler, Client)
    client = _connect(scheduler, timeout) if own_client else scheduler
    name = scheduler if isinstance(scheduler, str) else getattr(client, "scheduler", client)
    futures = []
    try:
        futures = client.map(function, tasks, pure=False)
        index_of = {future.key: index for index, future in enumerate(futures)}
        pending, lost_since = set(futures), None
        while pending:
            try:
                done, pending = dask_wait(pending, timeout=0.5, return_when="FIRST_COMPLETED")
            except TimeoutError:  # nothing finished in this half second
                done = ()
            for future in done:
                if future.status == "error":
                    index = index_of[future.key]
                    error = future.exception()
                    raise TaskError(index, tasks[index], error) from error
                if future.status != "finished":  # cancelled: the scheduler or its workers lost
                    raise SchedulerError(f"scheduler {name}: task {index_of[future.key]} was "
                                         f"{future.status} (scheduler or workers lost)")
                bar.update()
            if client.status == "running":
                lost_since = None
            elif lost_since is None:
                lost_since = time.monotonic()
            elif time.monotonic() - lost_since > timeout:
                raise SchedulerError(f"scheduler {name}: connection lost during the run "
                                     f"(client {client.status} for more than {timeout:g} s)")
        return client.gather(futures)
    except CancelledError:  # Dask cancels every future when the scheduler is lost
        _quiet_dask()
        raise SchedulerError(f"scheduler {name}: lost during the run (its tasks were "
                             "cancelled)") from None
    except BaseException:
        if client.status != "running":
            _quiet_dask()
        if futures and client.status == "running":
            try:
                client.cancel(futures)
            except Exception:  # the scheduler is already gone: nothing to cancel
                pass
        raise
    finally:
        if own_client:
            _close_client(client)


def _quiet_dask() -> None:
    """The scheduler is gone and the error says so: keep Dask's reconnection tracebacks (logged
    at ERROR while the client closes) off stderr."""
    logging.getLogger("distributed").setLevel(logging.CRITICAL)


def _close_client(client) -> None:
    """Close a Client without waiting long for a scheduler that may be gone."""
    thread = threading.Thread(target=lambda: client.close(timeout=2), daemon=True)
    thread.start()
    thread.join(5.0)
