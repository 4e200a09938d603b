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
"""

import math
import multiprocessing
import os
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

try:
    from tqdm import tqdm
except ImportError:  # optional: a plain progress line instead
    tqdm = None

__all__ = ["TaskError", "run_tasks", "Progress"]


class TaskError(RuntimeError):
    """A task raised: the message names its index; ``__cause__`` is the original exception."""

    def __init__(self, index, task, error):
        super().__init__(f"task {index} failed: {type(error).__name__}: {error}")
        self.index, self.task = index, task


class Progress:
    """A minimal progress bar on stderr (``tqdm`` when it is installed).

    On a terminal it redraws one line; otherwise it prints a line every 10 %.
    """

    def __init__(self, total: int, *, enabled: bool = True, label: str = "tasks",
                 stream=None):
        self.total, self.count, self.enabled, self.label = int(total), 0, enabled, label
        self.stream = stream or sys.stderr
        self._start = time.perf_counter()
        self._last_decile = -1
        self._tqdm = None
        if enabled and tqdm is not None:
            self._tqdm = tqdm(total=self.total, desc=label, file=self.stream)

    def update(self, n: int = 1) -> None:
        self.count += n
        if not self.enabled:
            return
        if self._tqdm is not None:
            self._tqdm.update(n)
            return
        elapsed = time.perf_counter() - self._start
        fraction = self.count / self.total if self.total else 1.0
        tty = getattr(self.stream, "isatty", lambda: False)()
        if tty:
            width = 30
            filled = int(round(width * fraction))
            self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] "
                              f"{self.count}/{self.total} {elapsed:.1f} s")
            if self.count >= self.total:
                self.stream.write("\n")
            self.stream.flush()
        else:
            decile = int(math.floor(10 * fraction))
            if decile != self._last_decile or self.count >= self.total:
                self._last_decile = decile
                self.stream.write(f"{self.label}: {self.count}/{self.total} "
                                  f"({100 * fraction:.0f} %) {elapsed:.1f} s\n")
                self.stream.flush()

    def close(self) -> None:
        if self._tqdm is not None:
            self._tqdm.close()


def _default_processes() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def run_tasks(function, tasks, *, scheduler=None, processes: "int | None" = None,
              progress: bool = True, start_method: str = "spawn", label: str = "tasks") -> list:
    """``[function(task) for task in tasks]``, in parallel, results in task order.

    Args:
        function: a picklable (module-level) callable of one argument.
        tasks: an iterable of picklable arguments.
        scheduler: ``None`` for a local process pool; a Dask scheduler address (str), a
            ``dask.distributed.Client`` or a cluster object to run on Dask.
        processes: local pool size (default: the CPUs available to this process, at most the
            number of tasks); 1 runs in this process. Ignored with ``scheduler``.
        progress: show a progress bar on stderr.
        start_method: multiprocessing start method of the local pool (``"spawn"`` or
            ``"forkserver"``; ``"fork"`` is unsafe with Drake's threads).
        label: progress-bar label.

    Returns:
        The list of results, ``results[i] = function(tasks[i])``.

    Raises:
        TaskError: a task raised (the first failure; the remaining local tasks are cancelled).
        ValueError: bad ``processes``.
    """
    tasks = list(tasks)
    if not tasks:
        return []
    bar = Progress(len(tasks), enabled=progress, label=label)
    try:
        if scheduler is not None:
            return _run_dask(function, tasks, scheduler, bar)
        if processes is None:
            processes = _default_processes()
        if not (isinstance(processes, int) and processes >= 1):
            raise ValueError(f"processes = {processes!r}: accepted range >= 1 (an integer)")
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


def _run_pool(function, tasks, processes, start_method, bar):
    context = multiprocessing.get_context(start_method)
    with ProcessPoolExecutor(max_workers=processes, mp_context=context) as pool:
        futures = [pool.submit(function, task) for task in tasks]
        index_of = {future: index for index, future in enumerate(futures)}
        pending = set(futures)
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    error = future.exception()
                    if error is not None:
                        index = index_of[future]
                        raise TaskError(index, tasks[index], error) from error
                    bar.update()
        except BaseException:
            for future in pending:
                future.cancel()
            raise
        return [future.result() for future in futures]


def _run_dask(function, tasks, scheduler, bar):
    try:  # optional and slow to import (~2 s): only when a Dask run is asked for
        from dask.distributed import Client, as_completed
    except ImportError as err:
        raise RuntimeError("scheduler: running on Dask needs dask[distributed] "
                           "(pip install 'drake-tail[dask]')") from err
    own_client = not isinstance(scheduler, Client)
    client = Client(scheduler, timeout="10s") if own_client else scheduler
    try:
        futures = client.map(function, tasks, pure=False)
        index_of = {future.key: index for index, future in enumerate(futures)}
        for future in as_completed(futures):
            if future.status == "error":
                index = index_of[future.key]
                error = future.exception()
                client.cancel(futures)
                raise TaskError(index, tasks[index], error) from error
            bar.update()
        return client.gather(futures)
    finally:
        if own_client:
            client.close()
