"""Hostile input over every subcommand: a clear one-line error, never a traceback, never a hang,
nothing left in the output place.

Each case runs in process through :func:`drake_tail.cli.main` under a SIGALRM time bound (a case
that hangs fails instead of blocking the suite); a few run as subprocesses of the console script
(a closed or full stdout, a silent scheduler). The expected exit code is 2 (a bad input, the flag
or YAML key named) or 1 (an honest infeasible answer). ``python -m tests.cli.test_hostile_inputs
--table`` writes the table of docs/hardening.md from a run of these cases.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from drake_tail.cli import main
from tests.conftest import silent_scheduler

PIPE = str(Path(sys.executable).with_name("drake-tail"))
SCENARIOS = {
    "dup.yaml": "duration: 0.2\nduration: 0.3\n",
    "inf.yaml": "duration: .inf\n",
    "accuracy.yaml": "simulator_config:\n  accuracy: -1.0\n",
    "body.yaml": "design: {appendage: tail, m0: 30.0, I0: 1.5, m1: 0.5, I1: 0.0, l: 0.5, "
                 "rho: 0.0, r: 0.3}\n",
    "nested.yaml": "design: {m1: 0.5, wobble: 2}\n",
    "text.yaml": "dtheta_deg: ten\n",
}

QUADRUPED = str(Path(__file__).resolve().parents[2] / "urdf" / "quadruped.urdf")

#: The bounds below are an idle machine's; the alarm fires at LOAD_SLACK x the bound, so that a
#: busy 2-core machine (several developers' suites at once) is slow, not a hang.
LOAD_SLACK = 6.0

# (id, argv ({tmp}: the case's folder), exit code, text the error must contain, bound [s])
CASES = [
    # the design, any command
    ("negative-mass", ["holonomy", "--m1", "-1"], 2, "--m1 = -1", 20),
    ("nan-h0", ["holonomy", "--h0", "nan"], 2, "--h0", 20),
    ("nan-rho-names-rho", ["holonomy", "--appendage", "wheel", "--rho", "nan"], 2, "--rho", 20),
    ("half-a-sweep", ["holonomy", "--q-from-deg", "0"], 2, "--q-to-deg", 20),
    ("huge-body", ["holonomy", "--m0", "1e308", "--I0", "1e308"], 2, "--m0", 20),
    ("tiny-tail", ["holonomy", "--m1", "1e-300"], 2, "--m1", 20),
    ("tail-with-rho", ["design", "--rho", "0.2"], 2, "--rho", 20),
    ("wheel-with-l", ["design", "--appendage", "wheel", "--l", "0.3"], 2, "--l", 20),
    ("zero-duration", ["design", "--duration", "0"], 2, "--duration", 20),
    ("huge-tail-mass", ["design", "--m1", "1e300"], 2, "--m1", 20),
    ("zero-rotation", ["design", "--dtheta-deg", "0"], 2, "--dtheta-deg", 20),
    # maneuver
    ("singular-with-momentum", ["maneuver", "--l", "0.2", "--dtheta-deg", "10", "--body-rate",
                                "0.001"], 2, "--dtheta-deg", 40),
    ("huge-body-rate", ["maneuver", "--body-rate", "1e12"], 2, "--body-rate", 20),
    ("inf-duration", ["maneuver", "--duration", "inf"], 2, "--duration", 20),
    ("femto-duration", ["maneuver", "--duration", "1e-12"], 2, "--duration", 40),
    ("wheel-of-a-nanogram", ["maneuver", "--appendage", "wheel", "--m1", "1e-9"], 2, "--m1", 20),
    ("negative-torque-limit", ["maneuver", "--torque-limit", "-5"], 2, "--torque-limit", 20),
    ("plot-in-missing-folder", ["maneuver", "--plot", "{tmp}/no/such/x.png"], 2, "--plot", 20),
    ("plot-under-a-file", ["maneuver", "--plot", "{tmp}/afile/x.png"], 2, "--plot", 20),
    ("plot-unknown-type", ["maneuver", "--plot", "{tmp}/x.xyz"], 2, "--plot", 20),
    ("plot-read-only", ["maneuver", "--plot", "/sys/drake_tail_x.png"], 2, "--plot", 20),
    ("scenario-missing", ["maneuver", "--scenario", "{tmp}/none.yaml"], 2, "--scenario", 20),
    ("scenario-inf-names-key", ["maneuver", "--scenario", "{tmp}/inf.yaml"], 2,
     "duration (--scenario", 20),
    ("scenario-duplicate-key", ["maneuver", "--scenario", "{tmp}/dup.yaml"], 2,
     "duration: the key is given twice", 20),
    ("scenario-negative-accuracy", ["maneuver", "--scenario", "{tmp}/accuracy.yaml"], 2,
     "simulator_config.accuracy", 20),
    ("scenario-unknown-nested-key", ["maneuver", "--scenario", "{tmp}/nested.yaml"], 2,
     "design.wobble", 20),
    ("scenario-text-for-number", ["maneuver", "--scenario", "{tmp}/text.yaml"], 2,
     "dtheta_deg", 20),
    # optimize
    ("optimize-check-fails", ["optimize", "--torque-limit", "20", "--l", "0.2", "--knots", "21",
                              "--refine-knots", "0", "--json"], 1, "closed-loop check", 120),
    ("optimize-few-knots", ["optimize", "--torque-limit", "20", "--knots", "3"], 2, "--knots",
     20),
    ("optimize-min-time-unbounded", ["optimize"], 2, "--torque-limit", 20),
    ("optimize-half-motor-line", ["optimize", "--hinge-stall-torque", "5"], 2,
     "--hinge-free-speed", 20),
    # flight
    ("flight-singular-tail", ["flight", "--l", "0.2"], 2, "--l = 0.2", 40),
    ("flight-control-rate-0", ["flight", "--control-rate", "0"], 2, "--control-rate", 20),
    ("flight-control-rate-1e9", ["flight", "--control-rate", "1e9"], 2, "--control-rate", 20),
    ("flight-huge-noise", ["flight", "--noise", "1e300"], 2, "--noise", 20),
    ("flight-delay-not-a-period", ["flight", "--control-rate", "1000", "--delay", "0.00015"], 2,
     "--delay", 20),
    ("flight-inf-vx", ["flight", "--vx", "inf"], 2, "--vx", 20),
    ("flight-plot-under-a-file", ["flight", "--plot", "{tmp}/afile/x.png"], 2, "--plot", 20),
    ("flight-model-error-minus-1", ["flight", "--model-error", "-1"], 2, "--model-error", 20),
    # sweep
    ("sweep-garbage-scheduler", ["sweep", "--samples", "2", "--verify", "1", "--scheduler",
                                 "garbage", "--out", "{tmp}/out"], 2, "--scheduler", 20),
    ("sweep-foo-scheme", ["sweep", "--samples", "2", "--verify", "1", "--scheduler",
                          "foo://x:1", "--out", "{tmp}/out"], 2, "--scheduler", 20),
    ("sweep-scheduler-without-verify", ["sweep", "--samples", "2", "--scheduler",
                                        "tcp://127.0.0.1:1", "--out", "{tmp}/out"], 2,
     "--scheduler", 20),
    ("sweep-refused-connection", ["sweep", "--samples", "2", "--verify", "1", "--scheduler",
                                  "tcp://127.0.0.1:1", "--out", "{tmp}/out", "--no-progress"], 2,
     "--scheduler", 60),
    ("sweep-billion-samples", ["sweep", "--samples", "1000000000", "--out", "{tmp}/out"], 2,
     "--samples", 20),
    ("sweep-billion-grid", ["sweep", "--m1-values", "0.1:1:100000", "--size-values",
                            "0.1:1:10000", "--out", "{tmp}/out"], 2, "--m1-values", 20),
    ("sweep-out-under-a-file", ["sweep", "--samples", "2", "--out", "{tmp}/afile/sub"], 2,
     "--out", 20),
    ("sweep-out-read-only", ["sweep", "--samples", "2", "--out", "/sys/drake_tail_sweep"], 2,
     "--out", 20),
    ("sweep-out-holds-other-files", ["sweep", "--samples", "2", "--out", "{tmp}/own"], 2,
     "--out", 20),
    ("sweep-zero-processes", ["sweep", "--samples", "2", "--processes", "0", "--out",
                              "{tmp}/out"], 2, "--processes", 20),
    # montecarlo
    ("montecarlo-a-million-processes", ["montecarlo", "--samples", "2", "--processes",
                                        "1000000", "--out", "{tmp}/out"], 2, "--processes", 20),
    ("montecarlo-ten-billion", ["montecarlo", "--samples", "10000000000", "--out", "{tmp}/out"],
     2, "--samples", 20),
    ("montecarlo-garbage-scheduler", ["montecarlo", "--samples", "1", "--scheduler", "garbage",
                                      "--out", "{tmp}/out"], 2, "--scheduler", 20),
    ("montecarlo-negative-noise", ["montecarlo", "--noise-levels", "-1", "--out", "{tmp}/out"],
     2, "--noise-levels", 20),
    ("montecarlo-huge-noise", ["montecarlo", "--samples", "1", "--noise-levels", "1e300",
                               "--out", "{tmp}/out"], 2, "--noise-levels", 20),
    ("montecarlo-control-rate-1e9", ["montecarlo", "--samples", "1", "--control-rate", "1e9",
                                     "--out", "{tmp}/out"], 2, "--control-rate", 20),
    ("montecarlo-out-is-a-file", ["montecarlo", "--samples", "1", "--out", "{tmp}/afile"], 2,
     "--out", 20),
    ("montecarlo-out-read-only", ["montecarlo", "--samples", "1", "--processes", "1", "--out",
                                  "/sys/drake_tail_mc"], 2, "--out", 20),
    # reproduce
    ("reproduce-out-is-a-file", ["reproduce", "--out", "{tmp}/afile"], 2, "--out", 20),
    ("reproduce-out-read-only", ["reproduce", "--out", "/sys/drake_tail_results"], 2, "--out",
     20),
    ("reproduce-out-holds-other-files", ["reproduce", "--out", "{tmp}/own"], 2, "--out", 20),
    # spatial
    ("spatial-negative-inertia", ["spatial", "maneuver", "--Ix", "-1"], 2, "--Ix", 20),
    ("spatial-heavy-body", ["spatial", "maneuver", "--m0", "1e30"], 2, "--m0", 20),
    ("spatial-weightless-tail", ["spatial", "maneuver", "--m1", "1e-30"], 2, "--m1", 20),
    ("spatial-kilometre-tail", ["spatial", "maneuver", "--l", "1e6"], 2, "--l", 20),
    ("spatial-massless-wheels", ["spatial", "reorient", "--Iw", "1e-30"], 2, "--Iw", 20),
    ("spatial-billion-second-maneuver", ["spatial", "maneuver", "--duration", "1e9"], 2,
     "--duration", 20),
    ("spatial-nanosecond-reorientation", ["spatial", "reorient", "--duration", "1e-9"], 2,
     "--duration", 20),
    ("spatial-nanosecond-loop", ["spatial", "cone", "--period", "1e-9"], 2, "--period", 20),
    ("spatial-billion-loops", ["spatial", "cone", "--cycles", "1e9"], 2, "--cycles", 20),
    ("spatial-trillion-to-one-gearbox", ["spatial", "maneuver", "--gear-ratio", "1e12",
                                         "--motor-stall-torque", "1", "--motor-free-speed", "1"],
     2, "--gear-ratio", 20),
    ("maneuver-trillion-to-one-gearbox", ["maneuver", "--gear-ratio", "1e12",
                                          "--motor-stall-torque", "1", "--motor-free-speed", "1"],
     2, "--gear-ratio", 20),
    # durations beyond the template's use (they integrated for hours)
    ("maneuver-billion-seconds", ["maneuver", "--duration", "1e9"], 2, "--duration", 20),
    ("flight-million-second-flight", ["flight", "--flight-time", "1e6"], 2, "--flight-time",
     20),
    ("flight-escape-speed", ["flight", "--vz", "1e6"], 2, "--vz", 20),
    ("optimize-ten-thousand-seconds", ["optimize", "--objective", "min-energy", "--duration",
                                       "1e4"], 2, "--duration", 20),
    # the robot's own model (import-robot, --plant full)
    ("import-missing-model", ["import-robot", "{tmp}/none.urdf"], 2, "none.urdf", 20),
    ("import-unknown-model-type", ["import-robot", "{tmp}/afile"], 2, "unknown model type", 20),
    ("import-broken-urdf", ["import-robot", "{tmp}/dup.yaml"], 2, "unknown model type", 20),
    ("import-mount-inf", ["import-robot", QUADRUPED, "--mount=inf,0,0"], 2, "--mount", 20),
    ("import-out-unknown-type", ["import-robot", QUADRUPED, "--mount=-0.2,0,0", "--appendage",
                                 "tail", "--m1", "1", "--l", "0.5", "--out", "{tmp}/r.txt"],
     2, "--out", 20),
    ("import-out-in-missing-folder", ["import-robot", QUADRUPED, "--mount=-0.2,0,0",
                                      "--appendage", "tail", "--m1", "1", "--l", "0.5",
                                      "--out", "{tmp}/no/r.yaml"], 2, "--out", 20),
    ("flight-full-without-model", ["flight", "--plant", "full"], 2, "--plant full", 20),
]


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout


def _prepare(tmp: Path) -> set:
    """The case's folder: a plain file, the YAML scenarios and a folder holding a user's file."""
    (tmp / "afile").write_text("not a folder\n")
    for name, text in SCENARIOS.items():
        (tmp / name).write_text(text)
    (tmp / "own").mkdir()
    (tmp / "own" / "thesis.tex").write_text("a user's file\n")
    return {p.relative_to(tmp) for p in tmp.rglob("*")}


def run_case(argv, tmp: Path, bound: float):
    """``(exit code, stdout, stderr, seconds)`` of one in-process run under a SIGALRM bound
    [s] (the caller's bound times :data:`LOAD_SLACK`)."""
    import contextlib
    import io
    out, err = io.StringIO(), io.StringIO()
    argv = [a.replace("{tmp}", str(tmp)) for a in argv]
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, bound)
    start = time.perf_counter()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as exit_:  # argparse
                code = exit_.code
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    return code, out.getvalue(), err.getvalue(), time.perf_counter() - start


@pytest.mark.parametrize("case_id, argv, code, expected, bound", CASES,
                         ids=[case[0] for case in CASES])
def test_hostile_input(tmp_path, case_id, argv, code, expected, bound):
    before = _prepare(tmp_path)
    try:
        got, out, err, _ = run_case(argv, tmp_path, LOAD_SLACK * bound)
    except _Timeout:
        pytest.fail(f"{case_id}: no answer within {LOAD_SLACK * bound:g} s")
    text = out + err
    assert "Traceback" not in text, text
    assert got == code, (got, text)
    assert expected in text, text
    if code == 2:
        assert err.strip().count("\n") == 0 or "usage:" in err, err  # one line
    after = {p.relative_to(tmp_path) for p in tmp_path.rglob("*")}
    assert after == before, f"left behind: {sorted(map(str, after - before))}"
    assert not [p for p in Path("/sys").glob("drake_tail*")]


def test_scenario_plus_appendage_keeps_the_scenario_body(tmp_path, capsys):
    """``--appendage wheel`` on a tail scenario swaps the appendage, not the body: m0, I0 and r
    stay the scenario's (the paper's body silently replaced them before)."""
    _prepare(tmp_path)
    code = main(["maneuver", "--scenario", str(tmp_path / "body.yaml"), "--appendage", "wheel",
                 "--json"])
    assert code == 0
    parameters = json.loads(capsys.readouterr().out)["parameters"]
    assert parameters["appendage"] == "wheel"
    assert (parameters["m0"], parameters["I0"], parameters["r"]) == (30.0, 1.5, 0.3)


def test_at_least_forty_cases():
    assert len(CASES) >= 40 and len({c[0] for c in CASES}) == len(CASES)


# ----------------------------------------------------------------------------- subprocesses
def _console(*argv, timeout=300, **kwargs):
    return subprocess.run([PIPE, *argv], capture_output=True, text=True, timeout=timeout,
                          **kwargs)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
def test_full_stdout_is_one_line_error():
    with open("/dev/full", "w") as full:
        proc = subprocess.run([PIPE, "holonomy", "--json"], stdout=full, stderr=subprocess.PIPE,
                              text=True, timeout=300)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "cannot write to stdout" in proc.stderr


def test_closed_stdout_is_one_line_error():
    proc = subprocess.run(f"exec {PIPE} holonomy --json >&-", shell=True, text=True,
                          stderr=subprocess.PIPE, timeout=300)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "stdout is closed" in proc.stderr


def test_stdout_closed_early_by_a_pipe():
    proc = subprocess.run(f"{PIPE} holonomy --json | head -c 10 >/dev/null", shell=True,
                          text=True, stderr=subprocess.PIPE, timeout=300)
    assert "Traceback" not in proc.stderr, proc.stderr


def test_silent_scheduler_times_out(tmp_path):
    """A port that accepts and never speaks Dask: a clear error within the connect timeout
    (10 s + 5 s grace, as the message says), not a hang (the subprocess bound, generous for a
    loaded machine); nothing written."""
    address, _, close = silent_scheduler()
    try:
        proc = _console("sweep", "--samples", "2", "--verify", "1", "--scheduler", address,
                        "--out", str(tmp_path / "out"), "--no-progress", timeout=300)
    finally:
        close()
    assert proc.returncode == 2, proc.stderr
    assert "--scheduler" in proc.stderr and "no answer within" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert list(tmp_path.iterdir()) == []


def _table():
    """Run every case and return the markdown table of docs/hardening.md."""
    import tempfile
    lines = ["| case | command | exit | expected | must contain | time [s] | message |",
             "|---|---|---|---|---|---|---|"]
    for case_id, argv, code, expected, bound in CASES:
        with tempfile.TemporaryDirectory() as folder:
            tmp = Path(folder)
            _prepare(tmp)
            got, out, err, seconds = run_case(argv, tmp, bound)
        message = (err.strip().splitlines() or [""])[-1]
        if got == 1 and '"reason"' in out:  # an infeasible answer: its reason, from the JSON
            message = json.loads(out)["reason"]
        message = message.replace("|", "\\|").replace(f"{tmp}/", "")
        if len(message) > 160:
            message = message[:157] + "..."
        shown = " ".join(a.replace("{tmp}/", "") for a in argv)
        lines.append(f"| {case_id} | `drake-tail {shown}` | {got} | {code} | `{expected}` | "
                     f"{seconds:.1f} | {message} |")
    return "\n".join(lines)


if __name__ == "__main__" and "--table" in sys.argv:
    print(_table())
