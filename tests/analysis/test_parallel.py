"""The task executor (drake_tail.analysis.parallel): order, failures, progress."""
import io
import math

import pytest

from drake_tail.analysis.parallel import TaskError, max_processes, progress_bar, run_tasks


def test_run_tasks_in_order_serial_and_on_a_pool():
    tasks = list(range(12))
    expected = [math.factorial(n) for n in tasks]
    assert run_tasks(math.factorial, tasks, processes=1, progress=False) == expected
    assert run_tasks(math.factorial, tasks, processes=2, progress=False) == expected
    assert run_tasks(math.factorial, [], progress=False) == []


def test_run_tasks_reports_the_failing_task():
    for processes in (1, 2):
        with pytest.raises(TaskError, match="task 2 failed: ValueError") as info:
            run_tasks(math.sqrt, [4.0, 1.0, -1.0, 9.0], processes=processes, progress=False)
        assert info.value.index == 2 and info.value.task == -1.0
    with pytest.raises(ValueError, match="processes"):
        run_tasks(math.sqrt, [1.0], processes=0, progress=False)


def test_progress_bar_without_a_terminal():
    """Off a terminal tqdm prints one line per tenth of the tasks (and the start), no carriage
    returns; disabled (--no-progress) it prints nothing."""
    stream = io.StringIO()
    bar = progress_bar(20, label="demo", stream=stream)
    for _ in range(20):
        bar.update()
    bar.close()
    text = stream.getvalue()
    lines = text.splitlines()
    assert "\r" not in text
    assert lines[-1].startswith("demo: 100%") and "20/20" in lines[-1]
    assert 10 <= len(lines) <= 12
    silent = io.StringIO()
    bar = progress_bar(3, enabled=False, stream=silent)
    bar.update()
    bar.close()
    assert silent.getvalue() == ""


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_on_a_terminal_redraws_one_line():
    stream = _Terminal()
    bar = progress_bar(5, label="demo", stream=stream)
    for _ in range(5):
        bar.update()
    bar.close()
    text = stream.getvalue()
    assert text.count("\n") == 1 and "\r" in text and "5/5" in text.rsplit("\r", 1)[-1]


@pytest.mark.parametrize("processes", [0, -1, 2.0, "2"])
def test_bad_pool_sizes_are_refused(processes):
    with pytest.raises(ValueError, match="processes"):
        run_tasks(math.sqrt, [1.0, 4.0], processes=processes)


def test_pool_size_is_capped_at_four_per_cpu():
    """A pool beyond 4 x the CPUs is refused before any worker starts, naming the range."""
    limit = max_processes()
    with pytest.raises(ValueError, match=rf"accepted range 1 \.\. {limit}"):
        run_tasks(math.sqrt, [1.0] * 3, processes=limit + 1)
