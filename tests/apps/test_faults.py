"""Interrupted result sets: SIGINT, SIGTERM and SIGKILL at several points of ``reproduce``,
``sweep`` and ``montecarlo`` (console-script subprocesses), and in-process faults during the
final swap and on a full disk.

After every interruption the output folder holds the previous complete set (its MANIFEST.json's
run id, every file matching its size and SHA-256) or a new complete one, never a mix; the next
run removes the staging folder a killed run left; no process of the killed run survives it.
"""

import errno
import hashlib
import json
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import drake_tail.io.files as files
from drake_tail.apps.montecarlo import OUTPUT_FILES as MONTECARLO_FILES
from drake_tail.apps.reproduce import OUTPUT_FILES as REPRODUCE_FILES
from drake_tail.apps.sweep import OUTPUT_FILES as SWEEP_FILES
from drake_tail.io.files import MANIFEST, atomic_result_set, check_output_place, write_json
from drake_tail.model.errors import DrakeTailError
from tests.processes import alive

psutil = pytest.importorskip("psutil")

CONSOLE = str(Path(sys.executable).with_name("drake-tail"))
KNOWN = {"reproduce": REPRODUCE_FILES, "sweep": SWEEP_FILES, "montecarlo": MONTECARLO_FILES}
ARGS = {
    "reproduce": ["--no-html"],
    "sweep": ["--samples", "4", "--verify", "8", "--processes", "2"],
    "montecarlo": ["--samples", "20", "--appendage", "tail", "--noise-levels", "0,0.01",
                   "--engine", "drake", "--processes", "2"],
}


def previous_set(out: Path, command: str) -> str:
    """A complete result set of ``command`` in ``out`` (two of its files); its run id."""
    names = [n for n in KNOWN[command] if n != MANIFEST][:2]
    with atomic_result_set(out, known=KNOWN[command], run={"command": "previous"}) as staged:
        for name in names:
            (staged.path / name).write_text(f"previous {name}\n")
    return json.loads((out / MANIFEST).read_text())["run_id"]


def assert_complete_set(out: Path) -> str:
    """``out`` is one complete set: every file its manifest lists, unchanged, and no other;
    returns the run id."""
    manifest = json.loads((out / MANIFEST).read_text())
    present = {p.name for p in out.iterdir()} - {MANIFEST}
    assert present == set(manifest["files"]), (present, set(manifest["files"]))
    for name, facts in manifest["files"].items():
        data = (out / name).read_bytes()
        assert len(data) == facts["bytes"] and hashlib.sha256(data).hexdigest() == facts["sha256"]
    return manifest["run_id"]


def _staging(out: Path):
    return sorted(p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}."))


def _descendants(pid):
    try:
        return psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def interrupt(command, out, sig, *, when, bound=300.0):
    """Start ``drake-tail command``, send ``sig`` once ``when(stderr_so_far, children)`` is true,
    and return ``(exit code, stderr, the run's processes alive 60 s after it ended)`` (a bound
    that tells a leak from a loaded machine's slow exit)."""
    proc = subprocess.Popen([CONSOLE, command, "--out", str(out), *ARGS[command]],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    chunks = []
    reader = threading.Thread(target=lambda: chunks.extend(iter(proc.stderr.readline, "")),
                              daemon=True)
    reader.start()
    children, start = [], time.monotonic()
    try:
        while True:
            text = "".join(chunks)
            assert proc.poll() is None, f"{command} ended before the signal:\n{text}"
            assert time.monotonic() - start < bound, f"no signal point within {bound} s:\n{text}"
            children = _descendants(proc.pid) or children
            if when(text, children):
                break
            time.sleep(0.1)
        children = _descendants(proc.pid) or children
        proc.send_signal(sig)
        proc.wait(timeout=600)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    reader.join(10)
    text = "".join(chunks)
    deadline = time.monotonic() + 60.0
    while alive(children) and time.monotonic() < deadline:
        time.sleep(0.2)
    return proc.returncode, text, alive(children)


def _workers(count, *, started=False):
    """Once ``count`` pool workers run (with ``started``, also the first task done: a worker
    still importing when its parent is SIGKILLed exits only when its start-up ends)."""
    def when(text, children):
        running = sum("spawn_main" in " ".join(_cmdline(c)) for c in children) >= count
        # tqdm off a terminal prints a line per tenth of the tasks: "label: ..| 4/40 [.."
        done = re.search(r"(: |\| )[1-9][0-9]*/[0-9]+ ", text) is not None
        return running and (not started or done)
    return when


def _cmdline(process):
    try:
        return process.cmdline()
    except psutil.Error:
        return []


def _after(line):
    return lambda text, children: line in text


CASES = [
    ("sweep", signal.SIGINT, _workers(2)),
    ("sweep", signal.SIGTERM, _workers(2)),
    ("sweep", signal.SIGKILL, _workers(2, started=True)),
    ("sweep", signal.SIGTERM, _after("")),  # at once: still importing (default action)
    ("montecarlo", signal.SIGTERM, _workers(2)),
    ("montecarlo", signal.SIGKILL, _workers(2, started=True)),
    ("reproduce", signal.SIGINT, _after("simulating")),
    ("reproduce", signal.SIGTERM, _after("Table I")),
    ("reproduce", signal.SIGKILL, _after("Table I")),
]
CODES = {signal.SIGINT: (130,), signal.SIGTERM: (143, -15), signal.SIGKILL: (-9,)}


@pytest.mark.parametrize("command, sig, when", CASES,
                         ids=[f"{c}-{s.name}-{i}" for i, (c, s, _) in enumerate(CASES)])
def test_signal_leaves_a_complete_set_and_no_orphan(tmp_path, command, sig, when):
    out = tmp_path / "results"
    run_id = previous_set(out, command)
    code, text, alive = interrupt(command, out, sig, when=when)
    assert not alive, f"orphans: {[(p.pid, _cmdline(p)) for p in alive]}"
    assert "Traceback" not in text, text
    finished = "done in" in text  # the signal came after the new set was published
    assert code in CODES[sig] or (finished and code == 0), (code, text)
    if code in (130, 143):
        assert text.strip().splitlines()[-1].startswith(f"drake-tail {command}: interrupted")
    check_output_place(out, known=KNOWN[command])  # what the next run does first
    assert _staging(out) == []
    now = assert_complete_set(out)
    assert (now != run_id) if finished else (now == run_id), (finished, text)


def test_next_run_after_sigkill_publishes_a_complete_set(tmp_path):
    out = tmp_path / "results"
    run_id = previous_set(out, "reproduce")
    code, text, alive = interrupt("reproduce", out, signal.SIGKILL, when=_after("Table I"))
    assert code == -9 and not alive and "done in" not in text
    assert _staging(out), "the killed run left its staging folder (removed by the next run)"
    assert assert_complete_set(out) == run_id
    done = subprocess.run([CONSOLE, "reproduce", "--no-html", "--quiet", "--out", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert _staging(out) == []
    assert assert_complete_set(out) != run_id
    assert {p.name for p in out.iterdir()} == set(REPRODUCE_FILES) - {"replay_tail_vs_wheel.html"}


# ----------------------------------------------------------------------------- in process
def test_interruption_during_the_swap_keeps_the_previous_set(tmp_path, monkeypatch):
    out = tmp_path / "set"
    run_id = previous_set(out, "sweep")

    def interrupted(a, b):
        raise KeyboardInterrupt
    monkeypatch.setattr(files, "_exchange", interrupted)
    with pytest.raises(KeyboardInterrupt):
        with atomic_result_set(out, known=SWEEP_FILES) as staged:
            write_json(staged.path / "summary.json", {"new": True})
    assert assert_complete_set(out) == run_id
    assert _staging(out) == []


def test_fallback_swap_killed_between_renames_is_repaired(tmp_path, monkeypatch):
    """Without renameat2 the swap is two renames; a run that dies between them leaves the
    previous set beside the folder, and the next run puts it back."""
    out = tmp_path / "set"
    run_id = previous_set(out, "sweep")
    monkeypatch.setattr(files, "_exchange", lambda a, b: False)
    real_rename = files.os.rename
    calls = []

    def rename(a, b):
        calls.append((a, b))
        if len(calls) == 3:  # stage -> out: the process "dies" here
            raise SystemExit("killed")
        return real_rename(a, b)
    monkeypatch.setattr(files.os, "rename", rename)
    monkeypatch.setattr(files, "_pid_alive", lambda pid: False)  # as seen by the next run
    with pytest.raises(SystemExit):
        with atomic_result_set(out, known=SWEEP_FILES) as staged:
            write_json(staged.path / "summary.json", {"new": True})
    monkeypatch.setattr(files.os, "rename", real_rename)
    check_output_place(out, known=SWEEP_FILES)
    assert assert_complete_set(out) == run_id
    assert _staging(out) == []


def test_full_disk_keeps_the_previous_set(tmp_path, monkeypatch):
    """ENOSPC while the set is written: a DrakeTailError naming the output, the previous set
    intact, no staging left."""
    out = tmp_path / "set"
    run_id = previous_set(out, "montecarlo")
    with pytest.raises(DrakeTailError, match="No space left") as info:
        with atomic_result_set(out, known=MONTECARLO_FILES) as staged:
            write_json(staged.path / "flights.csv", {"rows": 1})
            raise OSError(errno.ENOSPC, "No space left on device")
    assert info.value.field == "out"
    assert assert_complete_set(out) == run_id
    assert _staging(out) == []


def test_full_disk_in_sweep_cli(tmp_path, monkeypatch, capsys):
    """The same through ``drake-tail sweep`` (the plots fail with ENOSPC): exit 2, --out named,
    the previous set intact."""
    import drake_tail.apps.sweep as sweep_app
    from drake_tail.cli import main
    out = tmp_path / "sweep"
    run_id = previous_set(out, "sweep")

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(sweep_app, "plot_sweep", full)
    assert main(["sweep", "--samples", "2", "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "No space left" in err and "Traceback" not in err
    assert assert_complete_set(out) == run_id
    assert _staging(out) == []


def test_concurrent_sets_into_one_folder(tmp_path):
    """Two writers publishing into one folder: each publication is a complete set."""
    out = tmp_path / "set"
    errors = []

    def writer(tag):
        try:
            for i in range(10):
                with atomic_result_set(out, known=SWEEP_FILES) as staged:
                    write_json(staged.path / "summary.json", {"writer": tag, "i": i})
                    write_json(staged.path / "screening.csv", {"writer": tag, "i": i})
        except Exception as err:  # reported below
            errors.append(err)
    threads = [threading.Thread(target=writer, args=(tag,)) for tag in "ab"]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not errors
    assert_complete_set(out)
    a = json.loads((out / "summary.json").read_text())
    b = json.loads((out / "screening.csv").read_text())
    assert a == b
    assert _staging(out) == []
