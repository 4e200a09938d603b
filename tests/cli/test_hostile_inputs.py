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
     "inf.yaml: duration = inf", 20),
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


def _check_case(tmp_path, before, case_id, argv, code, expected, bound, *, one_line=True,
                warnings_ok=False):
    """Run one hostile case in ``tmp_path`` (its files ``before``) within ``bound`` seconds:
    no traceback, the exit ``code``, ``expected`` in the output, a one-line error (unless
    ``one_line`` is false; argparse's usage and, with ``warnings_ok``, warning lines allowed)
    and nothing left behind."""
    try:
        got, out, err, _ = run_case(argv, tmp_path, bound)
    except _Timeout:
        pytest.fail(f"{case_id}: no answer within {bound:g} s")
    text = out + err
    assert "Traceback" not in text, text
    assert got == code, (got, text)
    assert expected in text, text
    if one_line:
        assert (err.strip().count("\n") == 0 or "usage:" in err
                or (warnings_ok and "warning:" in err)), err
    after = {p.relative_to(tmp_path) for p in tmp_path.rglob("*")}
    assert after == before, f"left behind: {sorted(map(str, after - before))}"


@pytest.mark.parametrize("case_id, argv, code, expected, bound", CASES,
                         ids=[case[0] for case in CASES])
def test_hostile_input(tmp_path, case_id, argv, code, expected, bound):
    _check_case(tmp_path, _prepare(tmp_path), case_id, argv, code, expected,
                LOAD_SLACK * bound, one_line=code == 2)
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


def _table(cases=None, prepare=None):
    """Run every case and return the markdown table of docs/hardening.md."""
    import tempfile
    cases, prepare = (CASES, _prepare) if cases is None else (cases, prepare)
    lines = ["| case | command | exit | expected | must contain | time [s] | message |",
             "|---|---|---|---|---|---|---|"]
    for case_id, argv, code, expected, bound in cases:
        with tempfile.TemporaryDirectory() as folder:
            tmp = Path(folder)
            prepare(tmp)
            got, out, err, seconds = run_case(argv, tmp, bound)
        message = (err.strip().splitlines() or [""])[-1]
        if got == 1 and '"reason"' in out:  # an infeasible answer: its reason, from the JSON
            message = json.loads(out)["reason"]
        message = message.replace("|", "\\|").replace(f"{tmp}/", "")
        if len(message) > 160:
            message = message[:157] + "..."
        shown = " ".join(a.replace("{tmp}/", "") for a in argv)
        if len(shown) > 90:
            shown = shown[:87] + "..."
        lines.append(f"| {case_id} | `drake-tail {shown}` | {got} | {code} | `{expected}` | "
                     f"{seconds:.1f} | {message} |")
    return "\n".join(lines)




# ------------------------------------------------------------------ the robot file, the scenario
ROBOT = "body: {m0: 12.0, I0: 0.35}\nappendage: {type: tail, m1: 1.0, l: 0.5, I1: 0.0, r: 0.3}\n"
MOTOR = "motor: {stall_torque: 1.0, free_speed: 600.0, rotor_inertia: 1.0e-5, gear_ratio: 15.0}\n"
#: name -> the file's bytes (``None``: made by _prepare_files: a folder, a FIFO)
FILES = {
    "latin1.yaml": ROBOT.encode() + "# caf\xe9 au lait\n".encode("latin-1"),
    "binary.yaml": bytes(range(256)) * 4,
    "empty.yaml": b"",
    "comments.yaml": b"# nothing but a comment\n\n",
    "deep.yaml": b"body: " + b"[" * 5000 + b"]" * 5000 + b"\n",
    "huge.yaml": b"body:\n" + b"  - 1\n" * 60_000,
    "alias.yaml": b"body: &b {m0: 12.0, I0: 0.35}\nappendage: *b\n",
    "motor_empty.yaml": (ROBOT + "motor: {}\n").encode(),
    "motor_gear_only.yaml": (ROBOT + "motor: {gear_ratio: 15}\n").encode(),
    "tiny_tail.yaml": ROBOT.replace("m1: 1.0", "m1: 1.0e-300").encode(),
    "huge_body.yaml": ROBOT.replace("m0: 12.0", "m0: 1.0e+300").encode(),
    "huge_rotor.yaml": (ROBOT + MOTOR.replace("1.0e-5", "1.0e+300")).encode(),
    "huge_stall.yaml": (ROBOT + MOTOR.replace("stall_torque: 1.0", "stall_torque: 1.0e+300")
                        ).encode(),
    "slow_motor.yaml": (ROBOT + MOTOR.replace("free_speed: 600.0", "free_speed: 1.0e-300")
                        ).encode(),
    "geared.yaml": (ROBOT + MOTOR).encode(),
    "singular.yaml": b"body: {m0: 40.0, I0: 2.0}\nappendage: {type: tail, m1: 0.5, l: 0.2, "
                     b"I1: 0.0, r: 0.4}\n",
    "scenario_binary.yaml": b"duration: 0.2\n\xff\xfe\x00\x00",
    "scenario_latin1.yaml": "controller: body-angle # \xe9\n".encode("latin-1"),
    "scenario_tiny_tail.yaml": b"design: {m1: 1.0e-300}\n",
    "scenario_long.yaml": b"duration: 1.0e+9\n",
    "scenario_deep.yaml": b"design: " + b"{a: " * 100 + b"1" + b"}" * 100 + b"\n",
}


def _prepare_files(tmp: Path) -> set:
    """The case's folder with the hostile robot and scenario files, a folder and a FIFO."""
    before = _prepare(tmp)
    for name, data in FILES.items():
        (tmp / name).write_bytes(data)
    (tmp / "folder.yaml").mkdir()
    os.mkfifo(tmp / "fifo.yaml")
    return {p.relative_to(tmp) for p in tmp.rglob("*")} | before


# (id, argv, exit code, text the one-line error must contain, bound [s])
FILE_CASES = [
    ("robot-latin1", ["maneuver", "--robot", "{tmp}/latin1.yaml"], 2, "not UTF-8", 20),
    ("robot-binary", ["maneuver", "--robot", "{tmp}/binary.yaml"], 2, "not UTF-8", 20),
    ("robot-empty", ["maneuver", "--robot", "{tmp}/empty.yaml"], 2, "is empty", 20),
    ("robot-only-comments", ["maneuver", "--robot", "{tmp}/comments.yaml"], 2,
     "holds no YAML document", 20),
    ("robot-deep", ["maneuver", "--robot", "{tmp}/deep.yaml"], 2, "nests deeper than 16", 20),
    ("robot-360-kB", ["maneuver", "--robot", "{tmp}/huge.yaml"], 2, "accepted at most 262144",
     20),
    ("robot-alias", ["maneuver", "--robot", "{tmp}/alias.yaml"], 2, "alias", 20),
    ("robot-a-folder", ["maneuver", "--robot", "{tmp}/folder.yaml"], 2, "is a folder", 20),
    ("robot-a-fifo", ["maneuver", "--robot", "{tmp}/fifo.yaml"], 2, "is a FIFO", 20),
    ("robot-dev-zero", ["maneuver", "--robot", "/dev/zero"], 2, "is a device", 20),
    ("robot-motor-empty", ["maneuver", "--robot", "{tmp}/motor_empty.yaml"], 2,
     "motor.stall_torque: missing", 20),
    ("robot-motor-gear-only", ["flight", "--robot", "{tmp}/motor_gear_only.yaml"], 2,
     "motor.stall_torque: missing", 20),
    ("robot-tiny-tail-montecarlo", ["montecarlo", "--robot", "{tmp}/tiny_tail.yaml",
                                    "--samples", "2", "--out", "{tmp}/out"], 2,
     "appendage.m1: m1 / m0", 20),
    ("robot-tiny-tail-sweep", ["sweep", "--robot", "{tmp}/tiny_tail.yaml", "--samples", "2",
                               "--out", "{tmp}/out"], 2, "appendage.m1", 20),
    ("robot-huge-body", ["maneuver", "--robot", "{tmp}/huge_body.yaml"], 2, "body.m0", 20),
    ("robot-huge-rotor-select-gear", ["design", "--robot", "{tmp}/huge_rotor.yaml",
                                      "--select-gear"], 2, "motor.rotor_inertia", 20),
    ("robot-huge-stall-select-gear", ["design", "--robot", "{tmp}/huge_stall.yaml",
                                      "--select-gear"], 2, "motor.stall_torque", 20),
    ("robot-slow-motor-maneuver", ["maneuver", "--robot", "{tmp}/slow_motor.yaml"], 2,
     "motor.free_speed", 20),
    ("robot-slow-motor-cone", ["spatial", "cone", "--robot", "{tmp}/slow_motor.yaml"], 2,
     "motor.free_speed", 20),
    ("robot-slow-motor-optimize", ["optimize", "--robot", "{tmp}/slow_motor.yaml"], 2,
     "motor.free_speed", 20),
    ("gear-ratio-1e4-documented-max", ["maneuver", "--robot", "{tmp}/geared.yaml",
                                       "--gear-ratio", "1e4"], 2,
     "--gear-ratio = 10000: free_speed / gear_ratio", 20),
    ("scenario-binary", ["maneuver", "--scenario", "{tmp}/scenario_binary.yaml"], 2,
     "not UTF-8", 20),
    ("scenario-latin1", ["maneuver", "--scenario", "{tmp}/scenario_latin1.yaml"], 2,
     "not UTF-8", 20),
    ("scenario-empty", ["maneuver", "--scenario", "{tmp}/empty.yaml"], 2, "is empty", 20),
    ("scenario-fifo", ["maneuver", "--scenario", "{tmp}/fifo.yaml"], 2, "is a FIFO", 20),
    ("scenario-folder", ["maneuver", "--scenario", "{tmp}/folder.yaml"], 2, "is a folder", 20),
    ("scenario-dev-zero", ["maneuver", "--scenario", "/dev/zero"], 2, "is a device", 20),
    ("scenario-deep", ["maneuver", "--scenario", "{tmp}/scenario_deep.yaml"], 2,
     "nests deeper", 20),
    ("scenario-tiny-tail", ["maneuver", "--scenario", "{tmp}/scenario_tiny_tail.yaml"], 2,
     "design.m1", 20),
    ("scenario-billion-seconds", ["maneuver", "--scenario", "{tmp}/scenario_long.yaml"], 2,
     "duration", 20),
    # flags that used to overflow, clip or run for minutes
    ("montecarlo-rate-error-1e300", ["montecarlo", "--rate-error", "1e300", "--out",
                                     "{tmp}/out"], 2, "--rate-error", 20),
    ("montecarlo-model-error-1e300", ["montecarlo", "--model-error", "1e300", "--out",
                                      "{tmp}/out"], 2, "--model-error", 20),
    ("montecarlo-1000-noise-levels", ["montecarlo", "--noise-levels",
                                      ",".join(["0.001"] * 1000), "--out", "{tmp}/out"], 2,
     "--noise-levels", 20),
    ("montecarlo-control-rate-1e-3", ["montecarlo", "--control-rate", "1e-3", "--out",
                                      "{tmp}/out"], 2, "--control-rate", 20),
    ("montecarlo-batch-control-rate-1e-3", ["montecarlo", "--engine", "batch",
                                            "--control-rate", "1e-3", "--out", "{tmp}/out"], 2,
     "--control-rate", 20),
    ("flight-model-error-1e300", ["flight", "--model-error", "1e300"], 2, "--model-error", 20),
    ("flight-pitch-error-1e300", ["flight", "--pitch-error-deg", "1e300"], 2,
     "--pitch-error-deg", 20),
    ("maneuver-dtheta-1e300", ["maneuver", "--dtheta-deg", "1e300"], 2, "--dtheta-deg", 20),
    ("design-gear-ratios-1e300", ["design", "--robot", "{tmp}/geared.yaml", "--select-gear",
                                  "--gear-ratios", "1e300"], 2, "--gear-ratios", 20),
    ("maneuver-free-speed-1e-300", ["maneuver", "--motor-stall-torque", "1",
                                    "--motor-free-speed", "1e-300"], 2, "--motor-free-speed",
     20),
    # the documented bound itself is accepted (it was refused naming internal fields)
    ("cone-at-its-documented-88-deg", ["spatial", "cone", "--cone-deg", "88", "--period",
                                       "0.2"], 0, "cone_angle", 90),
]


@pytest.mark.parametrize("case_id, argv, code, expected, bound", FILE_CASES,
                         ids=[case[0] for case in FILE_CASES])
def test_hostile_file_or_flag(tmp_path, case_id, argv, code, expected, bound):
    _check_case(tmp_path, _prepare_files(tmp_path), case_id, argv, code, expected, bound)


def _finite_everywhere(folder: Path) -> None:
    """No ``nan``/``inf`` in any CSV or JSON file of ``folder``."""
    for path in folder.rglob("*"):
        if path.suffix in (".csv", ".json"):
            text = path.read_text(encoding="utf-8").lower()
            for word in ("nan", "inf"):
                cells = [c for line in text.splitlines() for c in line.split(",")]
                assert not [c for c in cells if c.strip().strip('"').lstrip("-") == word], (
                    path, word)
            if path.suffix == ".json":
                json.loads(path.read_text(encoding="utf-8"),
                           parse_constant=lambda c, p=path: pytest.fail(f"{p}: {c}"))


def test_study_whose_every_flight_fails_exits_1_with_null_statistics(tmp_path):
    """A tail with a D* singularity whose every flight diverges: each flight is a failed row with
    its cause, the statistics are empty with a stated reason, the study exits 1, and no
    non-finite number is written anywhere."""
    _prepare_files(tmp_path)
    out = tmp_path / "out"
    code, stdout, err, seconds = run_case(
        ["montecarlo", "--robot", "{tmp}/singular.yaml", "--flight-time", "0.08",
         "--body-rate", "3", "--samples", "3",
         "--noise-levels", "0", "--processes", "1", "--out", str(out), "--no-progress", "--json"],
        tmp_path, 60)
    assert code == 1, (stdout, err)
    assert "Traceback" not in err
    report = json.loads(stdout, parse_constant=lambda c: pytest.fail(c))
    group = report["statistics"][0]
    assert group["successes"] == 0 and group["failed_flights"] == 3
    assert group["pitch_error_mean"] is None and group["peak_torque_median"] is None
    assert "none of the 3 flights could be computed" in group["statistics_note"]
    rows = (out / "flights.csv").read_text().splitlines()
    assert len(rows) == 4 and all("FlightError" in row for row in rows[1:])
    _finite_everywhere(out)


def test_killed_html_temporary_is_removed_by_the_next_write(tmp_path):
    """A SIGKILL while ``--html`` is written leaves ``.<stem>.<pid>-<random>.html``; the next
    write of that file removes it (its pid is dead)."""
    from drake_tail.io.files import atomic_write_text
    child = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                           capture_output=True, text=True, check=True)
    dead = int(child.stdout)
    stale = tmp_path / f".cone.{dead}-abc123.html"
    stale.write_text("<html>half")
    alive_one = tmp_path / f".cone.{os.getpid()}-def456.html"  # a writer still running
    alive_one.write_text("<html>being written")
    atomic_write_text(tmp_path / "cone.html", "<html>done</html>")
    assert not stale.exists() and alive_one.exists()
    assert (tmp_path / "cone.html").read_text() == "<html>done</html>"


def test_sigkill_during_html_leaves_nothing_after_the_next_run(tmp_path):
    """The console script SIGKILLed while its --html replay is being written (the temporary is
    there): the next run of the command removes the temporary."""
    html = tmp_path / "cone.html"
    proc = subprocess.Popen([PIPE, "maneuver", "--html", str(html)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 90
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if list(tmp_path.glob(".cone.*.html")):
                proc.kill()
                break
            time.sleep(0.005)
    finally:
        proc.kill()
        proc.wait(10)
    left = list(tmp_path.glob(".cone.*.html"))
    if not left:
        pytest.skip("the replay was written before the kill could land")
    from drake_tail.io.files import atomic_write_text
    atomic_write_text(html, "<html>next run</html>")
    assert not list(tmp_path.glob(".cone.*.html"))


# ------------------------------------------------- the landing, the full robot, codesign, import
#: The shipped quadruped's robot file with its model: path made absolute (the checkout's URDF).
_Q = (Path(__file__).resolve().parents[2] / "drake_tail" / "data" / "robots" /
      "quadruped.yaml").read_text().replace("package://drake_tail/quadruped.urdf", QUADRUPED)
_CATALOG = "name,stall_torque,free_speed,rotor_inertia,mass,gear_ratios\n"


def _model_file(**changes) -> bytes:
    text = _Q
    for old, new in changes.items():
        text = text.replace(old, new)
    return text.encode()


_T2 = _Q.replace("model:", "spatial: {appendage: tail2, Ix: 0.26, Iz: 0.52}\nmodel:")
#: import-robot --appendage wheels3's robot file (its x-z wheel offset is r).
_W3 = ("body: {m0: 13.2, I0: 0.475}\nappendage: {type: wheel, m1: 0.5, r: 0.253415647, rho: 0.1}\n"
       "spatial: {appendage: wheels3, Ix: 0.285, Iz: 0.508, wheel_offset: [-0.2507, 0.0, 0.037]}"
       f"\nmodel: {{path: {QUADRUPED}, base: trunk, mount: [-0.24, 0.0, 0.0], forward: +x}}\n")

#: name -> bytes of the surfaces merged last: legs, model: sections, motor catalogs, poses.
SURFACE_FILES = {
    "legs_tiny_foot.yaml": (ROBOT + MOTOR + "legs: {foot_radius: 1.0e-300}\n").encode(),
    "legs_huge_thigh.yaml": (ROBOT + "legs: {thigh: 1.0e+300}\n").encode(),
    "legs_nan_pose.yaml": (ROBOT + "legs: {landing_pose: {front_knee_deg: .nan}}\n").encode(),
    "legs_unknown_joint.yaml": (ROBOT + "legs: {flight_pose: {front_ankle_deg: 3.0}}\n").encode(),
    "legs_negative_kp.yaml": (ROBOT + "legs: {kp: -1.0}\n").encode(),
    "model_missing.yaml": _model_file(**{QUADRUPED: "/nonexistent/none.urdf"}),
    "model_fifo.yaml": _model_file(**{QUADRUPED: "{tmp}/fifo.yaml"}),
    "model_folder.yaml": _model_file(**{QUADRUPED: "{tmp}/folder.yaml"}),
    "model_not_a_model.yaml": _model_file(**{QUADRUPED: "{tmp}/broken.urdf"}),
    "broken.urdf": b"<robot name='x'><link name='a'><broken></robot>\n",
    "model_huge_mount.yaml": _model_file(**{"mount: [-0.24, 0.0, 0.0]":
                                            "mount: [1.0e+300, 0.0, 0.0]"}),
    "model_unknown_joint.yaml": _model_file(**{"fl_hip_pitch: 0.5,": "no_such_joint: 0.5,"}),
    "model_huge_pose.yaml": _model_file(**{"fl_knee: -1.0,": "fl_knee: 1.0e+300,"}),
    "model_ok.yaml": _model_file(),
    "cat_empty.csv": b"",
    "cat_missing_columns.csv": b"name,stall_torque\nm,1\n",
    "cat_binary.csv": bytes(range(256)) * 4,
    "cat_nan.csv": (_CATALOG + "m,nan,600,1e-5,0.3,10\n").encode(),
    "cat_negative.csv": (_CATALOG + "m,-1,600,1e-5,0.3,10\n").encode(),
    "cat_huge_stall.csv": (_CATALOG + "m,1e300,600,1e-5,0.3,10\n").encode(),
    "cat_slow.csv": (_CATALOG + "m,1,1e-300,1e-5,0.3,10\n").encode(),
    "cat_heavy.csv": (_CATALOG + "m,1,600,1e-5,1e300,10\n").encode(),
    "cat_malformed.csv": b'"unclosed,quote\n\x01,,,\n',
    "cat_big.csv": (_CATALOG + "m,1,600,1e-5,0.3,10\n" * 15_000).encode(),
    "pose_binary.yaml": b"\xff\xfe\x00fl_knee: 1\n",
    # land --plant full, the sensor: and controller: sections
    "landing_unknown_joint.yaml": _model_file(**{"fl_hip_pitch: 0.2,": "no_such_joint: 0.2,"}),
    "landing_past_limits.yaml": _model_file(**{"fl_knee: -0.5,": "fl_knee: 50.0,"}),
    "nofeet.urdf": b"<robot name='blob'><link name='trunk'><inertial><mass value='10'/>"
                   b"<inertia ixx='0.1' iyy='0.3' izz='0.3' ixy='0' ixz='0' iyz='0'/></inertial>"
                   b"<collision><geometry><box size='0.5 0.3 0.2'/></geometry></collision>"
                   b"</link></robot>\n",
    "model_no_feet.yaml": (ROBOT + MOTOR + "model: {path: '{tmp}/nofeet.urdf', base: trunk, "
                           "mount: [-0.24, 0.0, 0.0]}\n").encode(),
    "sensor_nan.yaml": (ROBOT + MOTOR + "sensor: {rate_noise_scale: .nan}\n").encode(),
    "sensor_huge.yaml": (ROBOT + MOTOR + "sensor: {rate_noise_scale: 1.0e+300}\n").encode(),
    "sensor_negative.yaml": (ROBOT + MOTOR + "sensor: {rate_noise_scale: -1}\n").encode(),
    "sensor_text.yaml": (ROBOT + MOTOR + "sensor: {rate_noise_scale: lots}\n").encode(),
    "sensor_bool.yaml": (ROBOT + MOTOR + "sensor: {rate_noise_scale: true}\n").encode(),
    "sensor_unknown.yaml": (ROBOT + MOTOR + "sensor: {rate_noise: 3}\n").encode(),
    "sensor_list.yaml": (ROBOT + MOTOR + "sensor: [1, 2]\n").encode(),
    "controller_stiff.yaml": (ROBOT + MOTOR + "controller: {kp: 1.0e+16, kv: 1.0}\n").encode(),
    "controller_fast.yaml": (ROBOT + MOTOR + "controller: {bandwidth: 1.0e+300}\n").encode(),
    # the spatial: section (tail2, wheels3) and spatial reorient --plant full
    "wheels3.yaml": _W3.encode(),
    "tail2_ix_nan.yaml": _T2.replace("Ix: 0.26", "Ix: .nan").encode(),
    "tail2_ix_1e300.yaml": _T2.replace("Ix: 0.26", "Ix: 1.0e+300").encode(),
    "tail2_ix_negative.yaml": _T2.replace("Ix: 0.26", "Ix: -1").encode(),
    "tail2_ix_text.yaml": _T2.replace("Ix: 0.26", "Ix: big").encode(),
    "tail2_unknown_key.yaml": _T2.replace("Iz: 0.52", "Iz: 0.52, Iy: 3").encode(),
    "tail2_wings.yaml": _T2.replace("appendage: tail2", "appendage: wings").encode(),
    "tail2_a_list.yaml": _Q.replace("model:", "spatial: [1, 2]\nmodel:").encode(),
    "tail2_wheel_offset.yaml": _T2.replace("Iz: 0.52", "Iz: 0.52, wheel_offset: [0, 0, 0]"
                                           ).encode(),
    "tail2_as_wheels3.yaml": _T2.replace("appendage: tail2", "appendage: wheels3").encode(),
    "wheels3_offset_y_1e300.yaml": _W3.replace("0.0, 0.037]", "1.0e+300, 0.037]").encode(),
    "wheels3_offset_x_1e300.yaml": _W3.replace("[-0.2507,", "[1.0e+300,").encode(),
    "wheels3_offset_nan.yaml": _W3.replace("[-0.2507,", "[.nan,").encode(),
    "wheels3_offset_two.yaml": _W3.replace("[-0.2507, 0.0,", "[-0.2507,").encode(),
    "wheels3_offset_text.yaml": _W3.replace("[-0.2507, 0.0, 0.037]", "far").encode(),
    "wheels3_iz_1e300.yaml": _W3.replace("Iz: 0.508", "Iz: 1.0e+300").encode(),
}

_LAND = ["land", "--appendage", "none"]
_FULL = ["flight", "--flight-time", "0.15", "--body-rate", "0", "--pitch-error-deg", "5",
         "--q0-deg", "-30", "--plant", "full", "--legs", "weld", "--robot"]
_CODESIGN = ["codesign", "--robot", "{tmp}/geared.yaml", "--flight-time", "0.25", "--samples",
             "400", "--max-candidates", "2", "--population", "2", "--out", "{tmp}/cd"]
_IMPORT = ["import-robot", QUADRUPED]
_LAND_FULL = ["land", "--plant", "full", "--robot", "{tmp}/model_ok.yaml"]
_REORIENT_FULL = ["spatial", "reorient", "--robot", "{tmp}/wheels3.yaml", "--plant", "full",
                  "--legs", "weld"]


def _prepare_surfaces(tmp: Path) -> set:
    """The case's folder with the hostile files of the surfaces merged last."""
    before = _prepare_files(tmp)
    for name, data in SURFACE_FILES.items():
        (tmp / name).write_bytes(data.replace(b"{tmp}", str(tmp).encode()))
    return {p.relative_to(tmp) for p in tmp.rglob("*")} | before


# (id, argv, exit code, text the one-line error must contain, bound [s])
SURFACE_CASES = [
    # land: flags and the legs: section
    ("land-mu-1e300", [*_LAND, "--mu", "1e300"], 2, "--mu = 1e+300: accepted range", 20),
    ("land-mu-nan", [*_LAND, "--mu", "nan"], 2, "--mu", 20),
    ("land-time-step-1e-9", [*_LAND, "--time-step", "1e-9"], 2, "--time-step = 1e-09", 20),
    ("land-settle-time-1e300", [*_LAND, "--settle-time", "1e300"], 2, "--settle-time = 1e+300",
     20),
    ("land-rate-error-1e300", [*_LAND, "--rate-error", "1e300"], 2, "--rate-error", 20),
    ("land-noise-1e300", [*_LAND, "--noise", "1e300"], 2, "--noise", 20),
    ("land-seed-negative", [*_LAND, "--seed", "-1"], 2, "--seed", 20),
    ("land-a-million-steps", [*_LAND, "--time-step", "1e-5", "--settle-time", "10"], 2,
     "--time-step: the landing's horizon", 30),
    ("land-legs-tiny-foot", ["land", "--robot", "{tmp}/legs_tiny_foot.yaml"], 2,
     "legs.foot_radius = 1e-300: accepted range 1e-05 .. 100 m", 20),
    ("land-legs-huge-thigh", ["land", "--robot", "{tmp}/legs_huge_thigh.yaml"], 2,
     "legs.thigh = 1e+300", 20),
    ("land-legs-nan-pose", ["land", "--robot", "{tmp}/legs_nan_pose.yaml"], 2,
     "legs.landing_pose.front_knee_deg", 20),
    ("land-legs-unknown-joint", ["land", "--robot", "{tmp}/legs_unknown_joint.yaml"], 2,
     "legs.flight_pose.front_ankle_deg: unknown key", 20),
    ("land-legs-negative-kp", ["land", "--robot", "{tmp}/legs_negative_kp.yaml"], 2,
     "legs.kp = -1", 20),
    # landing-study
    ("landing-study-a-million-landings", ["landing-study", "--samples", "100000", "--out",
                                          "{tmp}/ls"], 2, "--samples x --rate-errors", 20),
    ("landing-study-rate-error-1e300", ["landing-study", "--rate-errors=1e300", "--out",
                                        "{tmp}/ls"], 2, "--rate-errors: 1e+300", 20),
    ("landing-study-no-appendage", ["landing-study", "--appendages=", "--out", "{tmp}/ls"], 2,
     "--appendages", 20),
    ("landing-study-seed-negative", ["landing-study", "--seed", "-1", "--out", "{tmp}/ls"], 2,
     "--seed", 20),
    ("landing-study-rate-jitter-1e300", ["landing-study", "--rate-jitter", "1e300", "--out",
                                         "{tmp}/ls"], 2, "--rate-jitter", 20),
    ("landing-study-a-million-steps", ["landing-study", "--time-step", "1e-5", "--settle-time",
                                       "10", "--out", "{tmp}/ls"], 2, "--time-step", 20),
    # flight / spatial --plant full: the robot file's model: section and the leg flags
    ("full-model-missing", [*_FULL, "{tmp}/model_missing.yaml"], 2,
     "model.path: /nonexistent/none.urdf: the model file does not exist", 20),
    ("full-model-a-fifo", [*_FULL, "{tmp}/model_fifo.yaml"], 2, "is a FIFO", 20),
    ("full-model-a-folder", [*_FULL, "{tmp}/model_folder.yaml"], 2, "is a directory", 20),
    ("full-model-not-a-model", [*_FULL, "{tmp}/model_not_a_model.yaml"], 2,
     "model.path: ", 20),
    ("full-mount-1e300", [*_FULL, "{tmp}/model_huge_mount.yaml"], 2, "model.mount[0] = 1e+300",
     20),
    ("full-pose-unknown-joint", [*_FULL, "{tmp}/model_unknown_joint.yaml"], 2,
     "model.flight_pose: no_such_joint: no such joint", 30),
    ("full-pose-1e300", [*_FULL, "{tmp}/model_huge_pose.yaml"], 2,
     "model.flight_pose.fl_knee = 1e+300", 20),
    ("full-leg-kp-1e300", [*_FULL[:-2], "pd", "--leg-kp", "1e300", "--robot",
                           "{tmp}/model_ok.yaml"], 2, "--leg-kp = 1e+300", 20),
    ("full-leg-kd-nan", [*_FULL[:-2], "pd", "--leg-kd", "nan", "--robot",
                         "{tmp}/model_ok.yaml"], 2, "--leg-kd", 20),
    ("full-pd-a-million-steps", ["flight", "--robot", "{tmp}/model_ok.yaml", "--flight-time",
                                 "100", "--plant", "full", "--legs", "pd"], 2,
     "--flight-time: the full robot's flight = 100 s", 30),
    ("spatial-full-model-missing", ["spatial", "cone", "--robot", "{tmp}/model_missing.yaml",
                                    "--plant", "full", "--legs", "weld"], 2, "model.path", 20),
    ("spatial-full-mount-1e300", ["spatial", "cone", "--robot", "{tmp}/model_huge_mount.yaml",
                                  "--plant", "full", "--legs", "weld"], 2, "model.mount[0]", 20),
    # codesign: budgets, counts, the motor catalog
    ("codesign-mass-budget-0", [*_CODESIGN, "--mass-budget", "0"], 2, "--mass-budget", 20),
    ("codesign-mass-budget-1e300", [*_CODESIGN, "--mass-budget", "1e300"], 2,
     "--mass-budget = 1e+300", 20),
    ("codesign-mass-budget-1e-300", [*_CODESIGN, "--mass-budget", "1e-300"], 2,
     "--mass-budget: m1 / m0", 20),
    ("codesign-max-length-1e300", [*_CODESIGN, "--max-length", "1e300"], 2,
     "--max-length = 1e+300", 20),
    ("codesign-samples-huge", [*_CODESIGN[:-6], "--samples", "1000000000000", "--out",
                               "{tmp}/cd"], 2, "--samples x --max-candidates", 20),
    ("codesign-max-step-1e-300", [*_CODESIGN, "--max-step", "1e-300"], 2, "--max-step", 20),
    ("codesign-verify-1e9", [*_CODESIGN, "--verify", "1000000000"], 2, "--verify", 20),
    ("codesign-cutoff-1e300", [*_CODESIGN, "--estimator", "lowpass", "--estimator-cutoff-hz",
                               "1e300"], 2, "--estimator-cutoff-hz", 20),
    ("codesign-process-std-1e300", [*_CODESIGN, "--estimator", "kalman",
                                    "--estimator-process-std", "1e300"], 2,
     "--estimator-process-std", 20),
    ("codesign-catalog-empty", [*_CODESIGN, "--catalog", "{tmp}/cat_empty.csv"], 2, "is empty",
     20),
    ("codesign-catalog-missing-columns", [*_CODESIGN, "--catalog",
                                          "{tmp}/cat_missing_columns.csv"], 2,
     "missing column(s) free_speed", 20),
    ("codesign-catalog-binary", [*_CODESIGN, "--catalog", "{tmp}/cat_binary.csv"], 2,
     "not UTF-8", 20),
    ("codesign-catalog-malformed", [*_CODESIGN, "--catalog", "{tmp}/cat_malformed.csv"], 2,
     "--catalog", 20),
    ("codesign-catalog-nan", [*_CODESIGN, "--catalog", "{tmp}/cat_nan.csv"], 2,
     "catalog line 2: stall_torque = nan", 20),
    ("codesign-catalog-negative", [*_CODESIGN, "--catalog", "{tmp}/cat_negative.csv"], 2,
     "catalog line 2: stall_torque = -1", 20),
    ("codesign-catalog-1e300-stall", [*_CODESIGN, "--catalog", "{tmp}/cat_huge_stall.csv"], 2,
     "catalog line 2: stall_torque = 1e+300", 20),
    ("codesign-catalog-1e-300-speed", [*_CODESIGN, "--catalog", "{tmp}/cat_slow.csv"], 2,
     "catalog line 2 (gear ratio 10): motor.free_speed", 20),
    ("codesign-catalog-1e300-mass", [*_CODESIGN, "--catalog", "{tmp}/cat_heavy.csv"], 2,
     "catalog line 2: mass = 1e+300", 20),
    ("codesign-catalog-a-fifo", [*_CODESIGN, "--catalog", "{tmp}/fifo.yaml"], 2, "is a FIFO",
     20),
    ("codesign-catalog-dev-zero", [*_CODESIGN, "--catalog", "/dev/zero"], 2, "is a device", 20),
    ("codesign-bandwidth-range-negative", [*_CODESIGN, "--bandwidth-range", "-5,10"], 2,
     "--bandwidth-range -5,10: accepted 0.1 <= LOW < HIGH <= 1000", 20),
    ("codesign-catalog-oversized", [*_CODESIGN, "--catalog", "{tmp}/cat_big.csv"], 2,
     "accepted at most 262144 bytes", 20),
    # land --plant full: the leg gains, the model: section, the time bounds, the files
    ("landing-study-full-wheel", ["landing-study", "--plant", "full", "--robot",
                                  "{tmp}/model_ok.yaml", "--appendages", "wheel", "--out",
                                  "{tmp}/ls"], 2, "--appendages: 'wheel'", 20),
    ("landing-study-full-model-error", ["landing-study", "--plant", "full", "--robot",
                                        "{tmp}/model_ok.yaml", "--model-error", "0.2", "--out",
                                        "{tmp}/ls"], 2, "--model-error = 0.2", 20),
    ("landing-study-full-no-model", ["landing-study", "--plant", "full", "--robot",
                                     "{tmp}/geared.yaml", "--out", "{tmp}/ls"], 2,
     "has no model: section", 20),
    ("land-full-leg-kp-1e300", [*_LAND_FULL, "--leg-kp", "1e300"], 2,
     "--leg-kp = 1e+300: accepted range 0 < value <= 1e+06 N m/rad", 20),
    ("land-full-leg-kp-negative", [*_LAND_FULL, "--leg-kp", "-1"], 2, "--leg-kp = -1", 20),
    ("land-full-leg-kd-inf", [*_LAND_FULL, "--leg-kd", "inf"], 2, "--leg-kd = inf", 20),
    ("land-full-leg-kd-1e300", [*_LAND_FULL, "--leg-kd", "1e300"], 2, "--leg-kd = 1e+300", 20),
    ("land-full-settle-1e300", [*_LAND_FULL, "--settle-time", "1e300"], 2,
     "--settle-time = 1e+300", 20),
    ("land-full-time-step-1e-300", [*_LAND_FULL, "--time-step", "1e-300"], 2,
     "--time-step = 1e-300", 20),
    ("land-full-a-million-steps", [*_LAND_FULL, "--time-step", "1e-5", "--settle-time", "10"],
     2, "--time-step: the flight, its wait for a contact and the settle time", 20),
    ("land-full-flight-1e300", [*_LAND_FULL, "--flight-time", "1e300"], 2,
     "--flight-time = 1e+300", 20),
    ("land-full-flight-100", [*_LAND_FULL, "--flight-time", "100"], 2,
     "needs 2.01e+05 discrete steps; accepted at most 200000", 20),
    ("land-full-vz-1e300", [*_LAND_FULL, "--vz", "1e300"], 2,
     "--vz = 1e+300: accepted range -1000 .. 1000 m/s", 20),
    ("land-full-pitch-1e300", [*_LAND_FULL, "--pitch-error-deg", "1e300"], 2,
     "--pitch-error-deg", 20),
    ("land-full-mu-nan", [*_LAND_FULL, "--mu", "nan"], 2, "--mu = nan", 20),
    ("land-full-gear-1e300", [*_LAND_FULL, "--gear-ratio", "1e300"], 2, "--gear-ratio", 20),
    ("land-full-free-speed-1e-300", [*_LAND_FULL, "--motor-free-speed", "1e-300"], 2,
     "--motor-free-speed", 20),
    ("land-full-no-robot", ["land", "--plant", "full"], 2, "--plant full: needs --robot", 20),
    ("land-full-no-model-section", ["land", "--plant", "full", "--robot", "{tmp}/geared.yaml"],
     2, "has no model: section", 20),
    ("land-full-leg-kp-on-template", ["land", "--leg-kp", "100"], 2,
     "--leg-kp: only with --plant full", 20),
    ("land-full-leg-policy", [*_LAND_FULL, "--leg-policy", "world"], 2, "--leg-policy world",
     20),
    ("land-full-model-missing", ["land", "--plant", "full", "--robot",
                                 "{tmp}/model_missing.yaml"], 2,
     "model.path: /nonexistent/none.urdf: the model file does not exist", 20),
    ("land-full-model-a-fifo", ["land", "--plant", "full", "--robot", "{tmp}/model_fifo.yaml"],
     2, "model.path: ", 20),
    ("land-full-model-a-folder", ["land", "--plant", "full", "--robot",
                                  "{tmp}/model_folder.yaml"], 2, "is a directory", 20),
    ("land-full-model-not-a-model", ["land", "--plant", "full", "--robot",
                                     "{tmp}/model_not_a_model.yaml"], 2,
     "model.path: ", 20),
    ("land-full-model-no-feet", ["land", "--plant", "full", "--robot",
                                 "{tmp}/model_no_feet.yaml"], 2,
     "model: no collision geometry on a leaf link (a foot)", 20),
    ("land-full-mount-1e300", ["land", "--plant", "full", "--robot",
                               "{tmp}/model_huge_mount.yaml"], 2, "model.mount[0] = 1e+300", 20),
    ("land-full-flight-pose-unknown-joint", ["land", "--plant", "full", "--robot",
                                             "{tmp}/model_unknown_joint.yaml"], 2,
     "model.flight_pose: no_such_joint: no such joint", 30),
    ("land-full-landing-pose-unknown-joint", ["land", "--plant", "full", "--robot",
                                              "{tmp}/landing_unknown_joint.yaml"], 2,
     "model.landing_pose: no_such_joint: no such joint", 30),
    ("land-full-landing-pose-past-limits", ["land", "--plant", "full", "--robot",
                                            "{tmp}/landing_past_limits.yaml"], 2,
     "model.landing_pose: fl_knee = 50: outside the joint's limits", 30),
    ("land-full-csv-dt-1e-300", [*_LAND_FULL, "--csv", "{tmp}/x.csv", "--plot", "{tmp}/x.png",
                                 "--csv-dt", "1e-300"], 2,
     "--csv-dt = 1e-300: the 0.798 s history would have 7.98e+299 rows", 30),
    ("land-csv-dt-1e-300", ["land", "--csv", "{tmp}/x.csv", "--plot", "{tmp}/x.png",
                            "--csv-dt", "1e-300"], 2, "--csv-dt = 1e-300", 30),
    ("land-full-html-missing-folder", [*_LAND_FULL, "--html", "{tmp}/no/x.html"], 2,
     "--html", 20),
    ("land-full-csv-under-a-file", [*_LAND_FULL, "--csv", "{tmp}/afile/x.csv"], 2, "--csv",
     20),
    # land: the continuous flight and the stance policy
    ("land-vz-1e300", ["land", "--vz", "1e300"], 2, "--vz = 1e+300", 20),
    ("land-flight-100", ["land", "--flight-time", "100"], 2, "--time-step: the landing's horizon",
     20),
    ("land-stabilize-long", ["land", "--stance-policy", "stabilize", "--flight-time", "20",
                             "--time-step", "1e-4"], 2, "--time-step: the landing's horizon", 20),
    ("land-stance-policy-unknown", ["land", "--stance-policy", "bogus"], 2, "--stance-policy",
     20),
    ("land-maneuver-past-flight", ["land", "--maneuver-time", "5", "--flight-time", "0.3"], 2,
     "--maneuver-time = 5.0", 20),
    # the robot file's sensor: and controller: sections; the gains' flags
    *[(f"sensor-{name}-{command}", [command, "--robot", f"{{tmp}}/sensor_{name}.yaml",
                                    *extra], 2, words, 20)
      for name, words in (("nan", "sensor.rate_noise_scale: nan"),
                          ("huge", "sensor.rate_noise_scale = 1e+300: accepted range 0 .. 1000"),
                          ("negative", "sensor.rate_noise_scale = -1"),
                          ("text", "sensor.rate_noise_scale: 'lots' is not a number"),
                          ("bool", "rate_noise_scale"),
                          ("unknown", "sensor.rate_noise: unknown key"),
                          ("list", "sensor: expected a mapping"))
      for command, extra in (("flight", ["--flight-time", "0.2"]), ("codesign", _CODESIGN[3:]))],
    ("controller-kp-1e16", ["flight", "--robot", "{tmp}/controller_stiff.yaml", "--flight-time",
                            "0.2"], 2, "controller.kp = 1e+16: accepted range 0 .. 1e+09", 20),
    ("controller-bandwidth-1e300", ["flight", "--robot", "{tmp}/controller_fast.yaml",
                                    "--flight-time", "0.2"], 2, "controller.bandwidth = 1e+300",
     20),
    ("flight-kp-1e16", ["flight", "--kp", "1e16", "--kv", "1"], 2, "--kp = 1e+16", 20),
    ("flight-kv-nan", ["flight", "--kp", "1", "--kv", "nan"], 2, "--kv = nan", 20),
    ("flight-bandwidth-1e300", ["flight", "--bandwidth", "1e300"], 2, "--bandwidth = 1e+300", 20),
    ("flight-bandwidth-too-fast", ["flight", "--bandwidth", "1000", "--maneuver-time", "0.001"],
     2, "--bandwidth: bandwidth = 1000 over a maneuver of 0.001 s", 20),
    ("maneuver-kp-1e300", ["maneuver", "--kp", "1e300", "--kv", "1"], 2, "--kp = 1e+300", 20),
    # codesign: --bandwidth-range LOW,HIGH and the gains it excludes
    *[(f"codesign-bandwidth-range-{name}", [*_CODESIGN, f"--bandwidth-range={text}"], 2, words,
       20)
      for name, text, words in (
          ("nan", "nan,10", "--bandwidth-range nan,10: accepted 0.1 <= LOW < HIGH <= 1000"),
          ("inf", "1,inf", "--bandwidth-range 1,inf: accepted"),
          ("reversed", "40,2", "--bandwidth-range 40,2: accepted 0.1 <= LOW < HIGH"),
          ("equal", "5,5", "--bandwidth-range 5,5"),
          ("negative", "-5,10", "--bandwidth-range -5,10"),
          ("1e300", "1,1e300", "--bandwidth-range 1,1e+300"),
          ("1e-300", "1e-300,1", "--bandwidth-range 1e-300,1"),
          ("one-number", "5", "--bandwidth-range: '5': give LOW,HIGH"),
          ("three-numbers", "1,2,3", "--bandwidth-range: '1,2,3': give LOW,HIGH"),
          ("empty", "", "--bandwidth-range: '': give LOW,HIGH"),
          ("text", "a,b", "--bandwidth-range: 'a,b': give LOW,HIGH"))],
    ("codesign-bandwidth-range-with-kp", [*_CODESIGN, "--bandwidth-range", "2,40", "--kp", "100",
                                          "--kv", "20"], 2,
     "--bandwidth-range: the gains are fixed", 20),
    ("codesign-bandwidth-1e300", [*_CODESIGN, "--bandwidth", "1e300"], 2,
     "--bandwidth = 1e+300", 20),
    ("codesign-rate-noise-scale-1e300", [*_CODESIGN, "--rate-noise-scale", "1e300"], 2,
     "--rate-noise-scale = 1e+300: accepted range 0 .. 1000 1/s", 20),
    ("codesign-gear-range-reversed", [*_CODESIGN, "--gear-range", "40,2"], 2,
     "--gear-range 40,2", 20),
    ("codesign-gear-range-nan", [*_CODESIGN, "--gear-range", "nan,2"], 2, "--gear-range nan,2",
     20),
    # the robot file's spatial: section (tail2, wheels3)
    *[(f"spatial-section-{name}", ["spatial", "reorient", "--robot", f"{{tmp}}/{name}.yaml"], 2,
       words, 20)
      for name, words in (
          ("tail2_ix_nan", "spatial.Ix: nan"), ("tail2_ix_1e300", "spatial.Ix = 1e+300"),
          ("tail2_ix_negative", "spatial.Ix = -1"), ("tail2_ix_text", "spatial.Ix: 'big'"),
          ("tail2_unknown_key", "spatial.Iy: unknown key"),
          ("tail2_wings", "spatial.appendage: 'wings'; accepted: tail2, wheels3"),
          ("tail2_a_list", "spatial: expected a mapping"),
          ("tail2_wheel_offset", "spatial.wheel_offset: only the wheels"),
          ("tail2_as_wheels3", "spatial.appendage: wheels3 projects onto a planar wheel"),
          ("wheels3_offset_y_1e300", "spatial.wheel_offset[1] = 1e+300: accepted range"),
          ("wheels3_offset_x_1e300", "spatial.wheel_offset"),
          ("wheels3_offset_nan", "spatial.wheel_offset[0]"),
          ("wheels3_offset_two", "needs 3 coordinates"),
          ("wheels3_offset_text", "spatial.wheel_offset: 'far' is not a list of numbers"),
          ("wheels3_iz_1e300", "spatial.Iz = 1e+300"))],
    # spatial reorient --plant full
    ("reorient-full-duration-1e300", [*_REORIENT_FULL, "--duration", "1e300"], 2,
     "--duration = 1e+300", 20),
    ("reorient-full-pd-legs-100-s", ["spatial", "reorient", "--robot", "{tmp}/wheels3.yaml",
                                     "--plant", "full", "--legs", "pd", "--duration", "100"], 2,
     "--duration: the full robot's reorient (its duration alone) = 100 s", 20),
    ("reorient-full-rpy-1e300", [*_REORIENT_FULL, "--rpy-deg", "1e300,0,0"], 2,
     "--rpy-deg 1e+300,0,0: accepted range -5729.58 .. 5729.58 deg", 20),
    ("reorient-full-rpy-nan", [*_REORIENT_FULL, "--rpy-deg", "nan,0,0"], 2, "--rpy-deg", 20),
    ("reorient-full-rpy-two", [*_REORIENT_FULL, "--rpy-deg", "1,2"], 2, "--rpy-deg", 20),
    ("reorient-full-torque-1e300", [*_REORIENT_FULL, "--torque-limit", "1e300"], 2,
     "--torque-limit = 1e+300", 20),
    ("reorient-full-no-model", ["spatial", "reorient", "--robot", "{tmp}/geared.yaml",
                                "--plant", "full"], 2, "--plant full: needs --robot", 20),
    ("reorient-full-model-missing", ["spatial", "reorient", "--robot",
                                     "{tmp}/model_missing.yaml", "--plant", "full"], 2,
     "model.path: /nonexistent/none.urdf", 20),
    ("reorient-full-html-missing-folder", [*_REORIENT_FULL, "--html", "{tmp}/no/x.html"], 2,
     "--html", 20),
    # import-robot --appendage tail2|wheels3
    ("import-tail2-m1-1e300", [*_IMPORT, "--appendage", "tail2", "--mount=-0.24,0,0", "--m1",
                               "1e300", "--l", "0.5", "--out", "{tmp}/o.yaml"], 2,
     "--m1 = 1e+300", 20),
    ("import-tail2-no-l", [*_IMPORT, "--appendage", "tail2", "--mount=-0.24,0,0", "--m1", "0.5",
                           "--out", "{tmp}/o.yaml"], 2, "--l: a tail needs", 20),
    ("import-wheels3-rho-nan", [*_IMPORT, "--appendage", "wheels3", "--mount=-0.24,0,0", "--m1",
                                "0.5", "--rho", "nan", "--out", "{tmp}/o.yaml"], 2, "--rho = nan",
     20),
    ("import-wheels3-rho-1e-300", [*_IMPORT, "--appendage", "wheels3", "--mount=-0.24,0,0",
                                   "--m1", "0.5", "--rho", "1e-300", "--out", "{tmp}/o.yaml"], 2,
     "no inertia about its hinge", 20),
    ("import-wheels3-no-mount", [*_IMPORT, "--appendage", "wheels3", "--m1", "0.5", "--rho",
                                 "0.1", "--out", "{tmp}/o.yaml"], 2, "--mount", 20),
    ("import-wheels3-with-l", [*_IMPORT, "--appendage", "wheels3", "--mount=-0.24,0,0", "--m1",
                               "0.5", "--rho", "0.1", "--l", "0.3", "--out", "{tmp}/o.yaml"], 2,
     "--l: a wheel's l", 20),
    ("import-tail2-out-a-folder", [*_IMPORT, "--appendage", "tail2", "--mount=-0.24,0,0", "--m1",
                                   "0.5", "--l", "0.5", "--out", "{tmp}/folder.yaml"], 2,
     "is a directory", 20),
    # flight --plant full with the estimator
    ("full-estimator-cutoff-1e300", [*_FULL, "{tmp}/model_ok.yaml", "--estimator", "lowpass",
                                     "--estimator-cutoff-hz", "1e300"], 2,
     "--estimator-cutoff-hz", 20),
    ("full-estimator-process-std-nan", [*_FULL, "{tmp}/model_ok.yaml", "--estimator", "kalman",
                                        "--control-rate", "1000", "--estimator-process-std",
                                        "nan"], 2, "--estimator-process-std", 20),
    ("full-estimator-rate-noise-1e300", [*_FULL, "{tmp}/model_ok.yaml", "--estimator",
                                         "kalman", "--control-rate", "1000",
                                         "--rate-noise-scale", "1e300"], 2,
     "--rate-noise-scale = 1e+300", 20),
    ("full-estimator-kalman-continuous", [*_FULL, "{tmp}/model_ok.yaml", "--estimator",
                                          "kalman"], 2, "needs a control rate", 20),
    # import-robot
    ("import-model-a-fifo", ["import-robot", "{tmp}/fifo.yaml"], 2, "is a FIFO", 20),
    ("import-model-dev-zero", ["import-robot", "/dev/zero"], 2, "is a device", 20),
    ("import-model-not-parsable", ["import-robot", "{tmp}/broken.urdf"], 2,
     "not a readable URDF", 20),
    ("import-pose-malformed", [*_IMPORT, "--pose", "=1"], 2, "--pose: '=1' is not NAME=RAD",
     20),
    ("import-pose-twice", [*_IMPORT, "--pose", "fl_knee=-0.5,fl_knee=-0.4"], 2,
     "--pose: fl_knee: the joint is given twice", 20),
    ("import-pose-1e300", [*_IMPORT, "--pose", "fl_knee=1e300"], 2, "--pose: fl_knee = 1e+300",
     20),
    ("import-pose-unknown-joint", [*_IMPORT, "--pose", "no_joint=0.1"], 2,
     "--pose: no_joint: no such joint", 20),
    ("import-pose-binary-file", [*_IMPORT, "--pose", "{tmp}/pose_binary.yaml"], 2,
     "not UTF-8", 20),
    ("import-mount-malformed", [*_IMPORT, "--mount=a,b,c"], 2, "--mount", 20),
    ("import-mount-1e300", [*_IMPORT, "--mount=1e300,0,0"], 2, "--mount X = 1e+300", 20),
    ("import-package-path-malformed", [*_IMPORT, "--package-path", "noequals"], 2,
     "--package-path: 'noequals' is not NAME=DIR", 20),
    ("import-package-path-missing", [*_IMPORT, "--package-path", "p=/nonexistent/dir"], 2,
     "--package-path", 20),
    ("import-sweep-samples-1e9", [*_IMPORT, "--sweep-samples", "1000000000"], 2,
     "--sweep-samples", 20),
    ("import-seed-negative", [*_IMPORT, "--seed", "-1"], 2, "--seed", 20),
    ("import-m1-1e300", [*_IMPORT, "--mount=-0.24,0,0", "--appendage", "tail", "--m1", "1e300",
                         "--l", "0.5"], 2, "--m1 = 1e+300", 20),
]


@pytest.mark.parametrize("case_id, argv, code, expected, bound", SURFACE_CASES,
                         ids=[case[0] for case in SURFACE_CASES])
def test_hostile_input_of_the_newer_surfaces(tmp_path, case_id, argv, code, expected, bound):
    _check_case(tmp_path, _prepare_surfaces(tmp_path), case_id, argv, code, expected,
                LOAD_SLACK * bound, warnings_ok=True)


def test_notebook_robot_parameters_name_the_parameter(tmp_path):
    """Notebook 07's robot_file and robot_overrides: a 1e-300 kg tail (a ZeroDivisionError in the
    notebook before), an unknown key and a binary file are one NotebookParameterError naming
    DRAKE_TAIL_NOTEBOOK_PARAMETERS and the parameter."""
    from drake_tail.io.notebook_parameters import NotebookParameterError, robot_from_parameters
    from drake_tail.io.robot_file import shipped_robot_path
    default = shipped_robot_path("tail_12kg")
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(FILES["binary.yaml"])
    for robot_file, overrides, words in (
            (None, {"appendage.m1": 1e-300}, "robot_overrides.appendage.m1: appendage.m1: m1 / m0"),
            (None, {"appendage.wings": 2}, "robot_overrides"),
            (str(binary), {}, "robot_file: the robot file")):
        with pytest.raises(NotebookParameterError) as caught:
            robot_from_parameters(robot_file, overrides, default)
        prefix = "DRAKE_TAIL_NOTEBOOK_PARAMETERS: " + words.split(":")[0]
        assert str(caught.value).startswith(prefix), str(caught.value)
        assert words in str(caught.value), str(caught.value)
    assert robot_from_parameters(None, {"motor.gear_ratio": 20.0}, default).motor.gear_ratio == 20


# ------------------------------------------------------------------ the Python API
#: (id, a Python expression (drake_tail imported as d), the field the error must name). These
#: used to exit the interpreter (Drake's MakeZRotation assertion), raise a non-DrakeTailError or
#: run unbounded; each must now raise a DrakeTailError naming the argument, within seconds.
API_CASES = [
    ("torque-limit-negative", "d.simulate(torque_limit=-1)", "torque_limit"),
    ("body-1e300", "d.simulate(params=d.TemplateParams.tail(m0=1e300, I0=1e300))", "m0"),
    ("duration-nan", "d.simulate(duration=float('nan'))", "duration"),
    ("params-a-string", "d.simulate(params='tail')", "params"),
    ("motor-a-string", "d.simulate(motor='fast')", "motor"),
    ("duration-1e9", "d.simulate(duration=1e9)", "duration"),
    ("settle-1e9", "d.simulate(settle_time=1e9)", "settle_time"),
    ("flight-vz-1e9", "d.simulate_flight(vz=1e9)", "vz"),
    ("flight-noise-1e300", "d.simulate_flight(noise=1e300)", "noise"),
    ("flight-control-rate-1e-3", "d.simulate_flight(control_rate=1e-3)", "control_rate"),
    ("flight-params-a-dict", "d.simulate_flight(params={'m1': 1})", "params"),
    ("spatial-duration-1e9", "sp.simulate_spatial_maneuver(duration=1e9)", "duration"),
    ("spatial-cone-89-deg", "sp.simulate_cone(cone_angle=math.radians(89))", "cone_angle"),
    ("spatial-params-none-like", "sp.simulate_cone(params=3)", "params"),
    ("spatial-billion-loops", "sp.simulate_cone(cycles=1e9)", "cycles"),
    ("monte-carlo-rate-error", "mc.monte_carlo_tasks(rate_error=1e300)", "rate_error"),
    ("monte-carlo-normal-clip", "mc.monte_carlo_tasks(samples=2000, distribution='normal', "
                                "model_error=0.5)", "model_error"),
    ("monte-carlo-1000-levels", "mc.monte_carlo_tasks(noise_levels=[0.01] * 1000)",
     "noise_levels"),
    ("sweep-tiny-wheel", "sw.screen_table(sw.sweep_designs(grid={'m1': [1e-300]}))", "m1"),
    ("gear-ratios-1e300", "gs.select_gear_ratio(d.paper_tail(), Motor(), "
                          "gear_ratios=[1e300])", "gear_ratios"),
    ("robot-override-motor-empty", "Robot().override({'motor.gear_ratio': 15})",
     "motor.free_speed"),
    # the lower-level runs and the surfaces merged last
    ("run-plan-1e9-seconds", "ma.run_plan(d.paper_tail(), ma.plan_maneuver(d.paper_tail(), "
                             "controller='body-angle', dtheta=0.1, duration=0.2, q0=1.5), "
                             "t_final=1e9)",
     "t_final"),
    ("batch-max-step-1e-300", "ba.simulate_batch(bi.batch_from_scenarios([FlightScenario("
                              "control_rate=1000.0)]), max_step=1e-300)", "max_step"),
    ("batch-million-steps", "ba.simulate_batch(bi.batch_from_scenarios([FlightScenario("
                            "control_rate=1000.0, time_of_flight=50.0)]), max_step=1e-5)",
     "max_step"),
    ("landing-settle-nan", "la.simulate_landing(robot=PAPER, scenario=ls.LandingScenario("
                           "settle_time=float('nan')))", "settle_time"),
    ("landing-flight-1e9", "la.simulate_landing(robot=PAPER, time_of_flight=1e9)",
     "time_of_flight"),
    ("landing-million-steps", "la.simulate_landing(robot=PAPER, scenario=ls.LandingScenario("
                              "plant=plant(1e-5), settle_time=10.0))", "time_step"),
    ("full-flight-kp-1e300", "ff.simulate_full_flight(QUAD, mi.prepare_robot_model(QUAD.model), "
                             "legs='pd', kp=1e300, time_of_flight=0.15, body_rate=0.0)", "kp"),
    ("full-spatial-kd-1e300", "fs.simulate_full_spatial('cone', sparams.paper_spatial_tail(), "
                              "mi.prepare_robot_model(QUAD.model), QUAD.model, legs='pd', "
                              "kd=1e300)", "kd"),
    ("catalog-dev-zero", "cat.load_motor_catalog('/dev/zero')", "catalog"),
    ("model-dev-zero", "mi.prepare_model('/dev/zero')", "model"),
    # the gains, the bandwidth, the lift-off speed, the full landing, codesign's search range
    ("gains-kp-1e16", "d.simulate(gains=co.Gains(kp=1e16, kv=1.0))", "kp"),
    ("gains-kv-inf", "co.Gains(kp=1.0, kv=math.inf)", "kv"),
    ("bandwidth-1e300", "co.gains_for_duration(0.25, bandwidth=1e300)", "bandwidth"),
    ("bandwidth-too-fast", "co.gains_for_duration(1e-3, bandwidth=1000.0)", "bandwidth"),
    ("flight-vz-1e300", "d.simulate_flight(vz=1e300)", "vz"),
    ("landing-vz-1e300", "la.simulate_landing(robot=PAPER, vz=1e300)", "vz"),
    ("csv-dt-1e-300", "ts.uniform_grid({'time': [0.0, 1.0], 'x': [0.0, 1.0]}, 1e-300)",
     "csv_dt"),
    ("full-landing-kp-1e300", "fl.simulate_full_landing(robot=QUAD, source=mi."
                              "prepare_robot_model(QUAD.model), kp=1e300)", "kp"),
    ("full-landing-million-steps", "fl.simulate_full_landing(robot=QUAD, source=mi."
                                   "prepare_robot_model(QUAD.model), scenario=ls."
                                   "LandingScenario(plant=plant(1e-5), settle_time=10.0))",
     "time_step"),
    ("full-landing-landing-pose-unknown", "fl.simulate_full_landing(robot=dataclasses.replace("
                                          "QUAD, model=dataclasses.replace(QUAD.model, "
                                          "landing_pose={'no_joint': 0.1})), source=mi."
                                          "prepare_robot_model(QUAD.model))", "landing_pose"),
    ("codesign-bandwidth-range-reversed", "cd.codesign(QUAD, study={'samples': 1000, "
                                          "'noise_levels': [0.0]}, budget=cd.Budget(m1_max=1.0, "
                                          "size_max=0.5), bandwidth_range=(40.0, 2.0))",
     "bandwidth_range"),
    ("codesign-bandwidth-range-a-string", "cd.codesign(QUAD, study={'samples': 1000, "
                                          "'noise_levels': [0.0]}, budget=cd.Budget(m1_max=1.0, "
                                          "size_max=0.5), bandwidth_range='2,40')",
     "bandwidth_range"),
    ("sensor-1e300", "dataclasses.replace(PAPER, sensor=SensorSpec(rate_noise_scale=1e300))"
                     ".validate()",
     "sensor.rate_noise_scale"),
    ("legs-1e-300-foot", "LegsSpec(foot_radius=1e-300).resolve(m0=40.0, r=0.4, "
                         "m_appendage=0.5)", "legs.foot_radius"),
]
#: Cases that used to abort the interpreter: one subprocess each, so an abort is caught.
ABORT_CASES = [
    ("dtheta-1e300", "d.simulate(dtheta=1e300)", "dtheta"),
    ("tail-1e-300", "d.simulate(params=d.TemplateParams.tail(m1=1e-300))", "m1"),
    ("flight-pitch-1e300", "d.simulate_flight(theta0=1e300)", "theta0"),
    ("spatial-pitch-1e300", "sp.simulate_spatial_maneuver(pitch=1e300)", "pitch"),
]
_API_RUNNER = """
import dataclasses, json, math, sys, time
import drake_tail as d
import drake_tail.analysis.codesign as cd
import drake_tail.drake.controllers as co
import drake_tail.drake.robot_model.full_landing as fl
import drake_tail.io.timeseries as ts
from drake_tail.model.robot_design import SensorSpec
import drake_tail.analysis.gear_selection as gs
import drake_tail.analysis.monte_carlo as mc
import drake_tail.analysis.sweeps as sw
import drake_tail.drake.spatial_sim as sp
from drake_tail.model.actuator import Motor
from drake_tail.model.robot import Robot
import drake_tail.analysis.batch as ba
import drake_tail.analysis.batch_inputs as bi
import drake_tail.drake.legged.landing as la
import drake_tail.drake.legged.scenario as ls
import drake_tail.drake.maneuver as ma
import drake_tail.drake.robot_model.full_flight as ff
import drake_tail.drake.robot_model.full_spatial as fs
import drake_tail.io.model_import as mi
import drake_tail.io.motor_catalog as cat
import drake_tail.model.spatial_params as sparams
from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.io.robot_file import shipped_robot
from drake_tail.model.legs import LegsSpec
PAPER, QUAD = shipped_robot("paper_tail"), shipped_robot("quadruped")
def plant(dt):
    config = ls.default_plant_config()
    config.time_step = dt
    return config
results = {}
for case_id, expression in json.loads(sys.argv[1]):
    start = time.perf_counter()
    try:
        eval(expression)
        outcome = {"raised": None}
    except BaseException as err:  # SystemExit too: a library must never exit
        outcome = {"raised": type(err).__name__, "drake_tail": isinstance(err, d.DrakeTailError),
                   "field": getattr(err, "field", None), "message": str(err)}
    outcome["seconds"] = time.perf_counter() - start
    results[case_id] = outcome
print(json.dumps(results))
"""


def _api(cases, timeout):
    proc = subprocess.run([sys.executable, "-c", _API_RUNNER,
                           json.dumps([(c[0], c[1]) for c in cases])],
                          capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _check_api(case_id, expected, outcome):
    assert outcome["raised"] is not None, f"{case_id}: no error"
    assert outcome["drake_tail"], (case_id, outcome)
    assert outcome["field"] == expected or expected in outcome["message"], (case_id, outcome)
    assert outcome["seconds"] < 20, (case_id, outcome)


def test_python_api_raises_only_drake_tail_errors_naming_the_argument():
    """The batch of API cases in one subprocess (none of them is expected to abort)."""
    results = _api(API_CASES, timeout=240)
    for case_id, _, expected in API_CASES:
        _check_api(case_id, expected, results[case_id])


@pytest.mark.parametrize("case_id, expression, expected", ABORT_CASES,
                         ids=[c[0] for c in ABORT_CASES])
def test_python_api_never_exits_the_interpreter(case_id, expression, expected):
    results = _api([(case_id, expression, expected)], timeout=120)
    _check_api(case_id, expected, results[case_id])


def test_step_budget_ends_a_stiff_run_naming_the_motor(monkeypatch):
    """A motor line so stiff (1e5 N m stall at 1 rad/s free speed on the paper's tail) that the
    error-controlled integrator rejects step after step: the evaluation budget ends the run with
    a StepBudgetError naming the motor's stall torque (budget shrunk here to keep the test
    short; the same path ends the full budget)."""
    import drake_tail.drake.step_budget as budget
    from drake_tail.drake.maneuver import simulate
    from drake_tail.model.actuator import Motor
    monkeypatch.setattr(budget, "BASE_EVALUATIONS", 3000)
    monkeypatch.setattr(budget, "EVALUATIONS_PER_SECOND", 0)
    with pytest.raises(budget.StepBudgetError) as caught:
        simulate(motor=Motor(stall_torque=1e5, free_speed=1.0), duration=0.05)
    assert caught.value.field == "motor.free_speed"
    assert "too stiff" in str(caught.value) and "3000 derivative evaluations" in str(caught.value)
    # a healthy run stays far inside the same shrunk budget's per-second part
    monkeypatch.setattr(budget, "EVALUATIONS_PER_SECOND", 100_000)
    assert simulate(duration=0.05).time[-1] == pytest.approx(0.0625)


def test_drake_engine_flight_has_a_wall_time_guard(monkeypatch):
    """A Monte Carlo flight on the Drake Diagram past its wall-time guard (shrunk to 0 s here)
    is a failed row naming the guard, not a study that hangs."""
    import drake_tail.analysis.monte_carlo as mc
    monkeypatch.setattr(mc, "WALL_TIME_BASE", 0.0)
    monkeypatch.setattr(mc, "WALL_TIME_PER_SECOND", 0.0)
    task = mc.monte_carlo_tasks(samples=1, appendages=("tail",), noise_levels=(0.0,))[0]
    row = mc.run_flight_task(task)
    assert row["success"] is False and row["failure_cause"] == "error"
    assert "StepBudgetError" in row["error"] and "wall-time guard of 0 s" in row["error"]
    assert mc.flight_wall_time(task["scenario"]) == 0.0


def test_full_landing_has_a_wall_time_guard(tmp_path, monkeypatch):
    """The full robot's landing (a discrete SAP plant) past its wall-time guard (shrunk to 0 s
    here) ends with exit 2 naming --time-step and the guard, nothing written in its files'
    place; the step count itself is refused up front (the land-full-a-million-steps case)."""
    import drake_tail.drake.step_budget as budget
    monkeypatch.setattr(budget, "DISCRETE_WALL_BASE", 0.0)
    monkeypatch.setattr(budget, "DISCRETE_WALL_PER_STEP", 0.0)
    before = _prepare_surfaces(tmp_path)
    code, out, err, _ = run_case([*_LAND_FULL, "--csv", "{tmp}/x.csv", "--json"], tmp_path,
                                 LOAD_SLACK * 30)
    assert code == 2, (code, out, err)
    assert "Traceback" not in out + err
    assert err.startswith("drake-tail land: error: --time-step: ") or "time_step" in err, err
    assert "wall-time guard of 0 s" in err, err
    assert {p.relative_to(tmp_path) for p in tmp_path.rglob("*")} == before


if __name__ == "__main__" and "--table" in sys.argv:
    print(_table())
if __name__ == "__main__" and "--file-table" in sys.argv:
    print(_table(FILE_CASES, _prepare_files))


def _api_table() -> str:
    """The markdown table of the Python API cases (the batch in one subprocess, each abort case
    in its own), for docs/hardening.md."""
    lines = ["| case | call | raised | field | time [s] |", "|---|---|---|---|---|"]
    results = _api(API_CASES, timeout=600)
    for case_id, expression, _ in API_CASES:
        o = results[case_id]
        lines.append(f"| {case_id} | `{expression}` | {o['raised']} | `{o['field']}` | "
                     f"{o['seconds']:.2f} |")
    for case_id, expression, expected in ABORT_CASES:
        start = time.perf_counter()
        o = _api([(case_id, expression, expected)], timeout=300)[case_id]
        lines.append(f"| {case_id} (own subprocess) | `{expression}` | {o['raised']} | "
                     f"`{o['field']}` | {o['seconds']:.2f} (process "
                     f"{time.perf_counter() - start:.1f}) |")
    return "\n".join(lines)


if __name__ == "__main__" and "--api-table" in sys.argv:
    print(_api_table())
if __name__ == "__main__" and "--surface-table" in sys.argv:
    print(_table(SURFACE_CASES, _prepare_surfaces))


def test_stiff_gains_are_named_when_the_step_budget_ends_the_run(capsys):
    """A loop too stiff to integrate (kp = 1e9 1/s^2, 31,600 rad/s) is ended by the step budget
    with exit 2, and the error names --kp (the input that made it expensive), not the design."""
    code = main(["flight", "--kp", "1e9", "--kv", "1"])
    err = capsys.readouterr().err
    assert code == 2
    assert "--kp:" in err and "too stiff" in err and "--I1" not in err
