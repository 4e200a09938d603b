"""``drake-tail design`` (eqs. 12-15, sizing under constraints) and ``drake-tail sweep``
(screening + closed-loop verification, tables and plots): JSON fields, errors, files."""

import json
import math

import matplotlib.image
import pytest

from drake_tail.analysis.screening import screen_designs
from drake_tail.cli import main
from drake_tail.io.robot_file import shipped_robot, shipped_robot_path
from drake_tail.io.tables import read_table
from drake_tail.model import formulas

TAU_PAPER = 4 * 2.0 * math.radians(10.0) / 0.2 ** 2        # eq. (12), 34.9066 N m


def run(capsys, *argv):
    """Run the CLI in-process; returns (exit code, stdout, stderr)."""
    try:
        code = main(list(argv))
    except SystemExit as exit_:  # argparse's own errors
        code = exit_.code
    out, err = capsys.readouterr()
    return code, out, err


def design_json(capsys, *argv):
    """The JSON result; the exit code is 1 exactly when a check failed (infeasible limits)."""
    code, out, err = run(capsys, "design", "--json", *argv)
    data = json.loads(out)
    failed = (("design_check" in data and not data["design_check"]["feasible"])
              or ("sizing" in data and not data["sizing"]["feasible"]
                  and not data["request"]["m1_given"]))
    assert code == (1 if failed else 0), err
    return data


# ----------------------------------------------------------------------------- design
def test_design_tail_paper_case(capsys):
    """docs/errata.md item 8: the paper's tail (l = 0.5 m, 10 deg in 0.2 s, half-turn sweep) weighs
    0.476 kg by eq. (14); without --m1 the eq. (15) speed uses that mass: 2 q_range / t."""
    data = design_json(capsys)
    assert data["appendage"] == "tail" and data["mass_source"] == "eq. (14)"
    assert data["tail_mass"] == pytest.approx(0.476, abs=5e-4)
    assert data["tail_mass"] == pytest.approx(10 / 21, rel=1e-12)
    assert data["design"]["m1"] == data["tail_mass"]
    assert data["torque"] == pytest.approx(TAU_PAPER, rel=1e-14)
    assert data["torque_signed"] == pytest.approx(-TAU_PAPER, rel=1e-14)   # nose-up: negative
    assert data["max_hinge_rate"] == pytest.approx(2 * math.pi / 0.2, rel=1e-12)
    assert data["hinge_sweep_deg"] == pytest.approx(180.0, rel=1e-12)
    assert any("r = 0" in a for a in data["assumptions"])
    assert any("I1 = 0" in a for a in data["assumptions"])
    assert "sizing" not in data and data["units"]["torque"] == "N m"
    # the quintic at the design's r = 0.4 m needs less torque and speed than at r = 0
    check = data["quintic_check"]
    assert check["r"] == 0.4 and check["torque_ratio"] < 1 and check["speed_ratio"] < 1


def test_design_tail_with_given_mass(capsys):
    data = design_json(capsys, "--m1", "1.0", "--l", "0.4", "--dtheta-deg", "-15",
                       "--duration", "0.3")
    assert data["mass_source"] == "--m1" and data["design"]["m1"] == 1.0
    dtheta = math.radians(-15)
    tau = formulas.bang_bang_torque(2.0, dtheta, 0.3)
    assert data["torque_signed"] == pytest.approx(tau, rel=1e-14) and tau > 0
    assert data["max_hinge_rate"] == pytest.approx(
        formulas.tail_speed(tau, 0.3, 2.0, 40.0, 1.0, 0.4), rel=1e-14)
    assert data["tail_mass"] == pytest.approx(formulas.tail_mass(dtheta, math.pi, 0.4, 2.0, 40.0),
                                              rel=1e-14)


def test_design_wheel(capsys):
    data = design_json(capsys, "--appendage", "wheel")
    assert "tail_mass" not in data
    assert data["torque"] == pytest.approx(TAU_PAPER, rel=1e-14)      # eq. (12), any appendage
    assert data["max_hinge_rate"] == pytest.approx(
        formulas.wheel_speed(TAU_PAPER, 0.2, 2.0, 2.0 * 0.25 ** 2), rel=1e-14)   # 29.67 rad/s
    assert data["max_hinge_rate"] == pytest.approx(29.6706, rel=1e-5)
    assert data["design"]["I1"] == 0.125 and data["design"]["rho"] == 0.25
    assert any("I1 = m1 rho^2" in a for a in data["assumptions"])
    # a wheel at r = 0.4 needs (I0 + mu r^2)/I0 = 1.152 times the r = 0 torque
    assert data["quintic_check"]["torque_ratio"] == pytest.approx(
        1 + (40 * 2 / 42) * 0.16 / 2.0, rel=1e-9)
    data = design_json(capsys, "--appendage", "wheel", "--m1", "1.0", "--rho", "0.2")
    assert data["design"]["I1"] == pytest.approx(0.04, rel=1e-14)
    assert data["max_hinge_rate"] == pytest.approx(
        formulas.wheel_speed(TAU_PAPER, 0.2, 2.0, 0.04), rel=1e-14)


def test_design_constraints_feasible_and_infeasible(capsys):
    ok = design_json(capsys, "--torque-limit", "40", "--speed-limit", "40", "--mass-budget", "1")
    assert ok["sizing"]["feasible"] is True and ok["sizing"]["reasons"] == []
    assert ok["sizing"]["best"]["m1"] == pytest.approx(10 / 21, rel=1e-12)
    assert ok["design_check"] == {"feasible": True, "violates": []}

    bad = design_json(capsys, "--torque-limit", "5", "--mass-budget", "0.3")
    sizing = bad["sizing"]
    assert sizing["feasible"] is False and sizing["best"] is None
    assert any("torque limit 5 N m < required 34.91 N m" in r for r in sizing["reasons"])
    assert any("mass budget" in r for r in sizing["reasons"])
    assert bad["design_check"]["feasible"] is False
    assert any(v.startswith("torque limit") for v in bad["design_check"]["violates"])

    speed = design_json(capsys, "--speed-limit", "20")
    assert speed["sizing"]["feasible"] is False
    assert "speed limit 20 rad/s < required 31.42 rad/s" in speed["sizing"]["reasons"][0]

    wheel = design_json(capsys, "--appendage", "wheel", "--speed-limit", "30",
                        "--mass-budget", "5")
    assert wheel["sizing"]["feasible"] is True
    assert wheel["sizing"]["best"]["speed"] == pytest.approx(30.0, rel=1e-12)
    heavy = design_json(capsys, "--appendage", "wheel", "--speed-limit", "30",
                        "--mass-budget", "1")
    assert heavy["sizing"]["feasible"] is False
    assert any("m1 needed = 1.977 kg" in r for r in heavy["sizing"]["reasons"])
    assert any("mass budget" in v for v in heavy["design_check"]["violates"])
    # a wheel with only a torque limit: feasible, but no lightest wheel exists
    only = design_json(capsys, "--appendage", "wheel", "--torque-limit", "50")
    assert only["sizing"]["feasible"] is True and only["sizing"]["best"] is None
    # a too short max length for the tail
    short = design_json(capsys, "--max-length", "0.01")
    assert short["sizing"]["feasible"] is False and "too short" in short["sizing"]["reasons"][0]


@pytest.mark.parametrize("appendage", ["tail", "wheel"])
def test_design_motor_too_weak_is_infeasible(capsys, tmp_path, appendage):
    """A motor whose hinge stall torque (15 x 0.05 = 0.75 N m) is below eq. (12)'s 5.86 N m
    gives no speed at that torque (its line): the sizing is infeasible and says why, for a tail
    and for a wheel (it used to report a feasible 'wheel without a speed limit' for both)."""
    shape = ("{type: tail, m1: 1.0, l: 0.5, I1: 0.0, r: 0.3}" if appendage == "tail"
             else "{type: wheel, m1: 1.0, rho: 0.12, r: 0.3}")
    robot = tmp_path / "weak.yaml"
    robot.write_text(f"body: {{m0: 12.0, I0: 0.35}}\nappendage: {shape}\n"
                     "motor: {stall_torque: 0.05, free_speed: 600.0, gear_ratio: 15.0}\n")
    data = design_json(capsys, "--robot", str(robot), "--dtheta-deg", "-15", "--duration",
                       "0.25")
    sizing = data["sizing"]
    assert sizing["feasible"] is False and sizing["best"] is None
    assert any("torque limit 0.75 N m < required 5.864 N m" in r for r in sizing["reasons"])
    assert data["design_check"]["feasible"] is False


def test_design_quintic_check_starts_at_q0(capsys):
    """--q0-deg sets where the quintic check starts the hinge (default: the one q0 rule, -90 deg
    for this nose-down 15 deg rotation): the 12 kg robot from -30 deg needs the screening's
    torque from -30 deg (5.72 N m), less than half of what it needs from +90 deg."""
    robot = str(shipped_robot_path("tail_12kg"))
    args = ("--robot", robot, "--dtheta-deg", "-15", "--duration", "0.25")
    default = design_json(capsys, *args)["quintic_check"]
    down = design_json(capsys, *args, "--q0-deg", "90")["quintic_check"]
    moved = design_json(capsys, *args, "--q0-deg", "-30")["quintic_check"]
    assert default["q0"] == pytest.approx(-math.pi / 2) and moved["q0"] == pytest.approx(
        math.radians(-30))
    p = shipped_robot("tail_12kg").params()
    for check, q0 in ((default, -math.pi / 2), (down, math.pi / 2),
                      (moved, math.radians(-30))):
        res = screen_designs(m0=p.m0, I0=p.I0, m1=p.m1, I1=p.I1, r=p.r, l=p.l,
                             dtheta=math.radians(-15), duration=0.25, q0=q0)
        assert check["at_r"]["peak_torque"] == pytest.approx(float(res.peak_torque), rel=1e-12)
    assert moved["at_r"]["peak_torque"] < 0.5 * down["at_r"]["peak_torque"]


def test_design_human_output(capsys):
    code, out, err = run(capsys, "design", "--torque-limit", "5")
    assert code == 1, err
    assert "tail_mass (eq. 14)" in out and "INFEASIBLE" in out and "torque limit" in out


@pytest.mark.parametrize("argv, flag", [
    (["--duration", "0"], "--duration"),
    (["--duration", "nan"], "--duration"),
    (["--dtheta-deg", "0"], "--dtheta-deg"),
    (["--appendage", "wheel", "--q-range-deg", "90"], "--q-range-deg"),
    (["--q-range-deg", "-5"], "--q-range-deg"),
    (["--torque-limit", "-1"], "--torque-limit"),
    (["--speed-limit", "0"], "--speed-limit"),
    (["--mass-budget", "nan"], "--mass-budget"),
    (["--max-length", "inf"], "--max-length"),
    (["--I1", "0.1"], "--I1"),
    (["--rho", "0.2"], "--rho"),
    (["--m0", "-1"], "--m0"),
    (["--l", "0.01"], "--l"),
    (["--appendage", "wheel", "--l", "0.3"], "--l"),
])
def test_design_bad_flags_exit_2(capsys, argv, flag):
    code, out, err = run(capsys, "design", "--json", *argv)
    assert code == 2 and out == ""
    assert flag in err, err


def test_design_unparsable_flag_exits_2(capsys):
    code, _, err = run(capsys, "design", "--torque-limit", "much")
    assert code == 2 and "--torque-limit" in err


# ----------------------------------------------------------------------------- sweep
def test_sweep_writes_tables_and_plots(capsys, tmp_path):
    out = tmp_path / "sweep"
    code, stdout, err = run(capsys, "sweep", "--samples", "2", "--seed", "4", "--verify", "1",
                            "--processes", "1", "--out", str(out), "--torque-limit", "40",
                            "--speed-limit", "60", "--no-progress", "--json")
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["designs"] == 4 and summary["verified"] == 1
    screening = read_table(out / "screening.csv")
    verification = read_table(out / "verification.csv")
    assert len(screening) == 4 and len(verification) == 1
    for key in ("appendage", "m1", "size", "r", "duration", "dtheta", "formula_torque",
                "screen_peak_torque", "screen_peak_speed", "feasible", "violates",
                "torque_limit"):
        assert key in screening[0], key
    assert verification[0]["sim_error"] is None                 # empty cell: no error
    assert abs(verification[0]["err_peak_torque"]) < 5e-3
    for name in ("sweep_torque_speed.png", "sweep_feasible.png", "sweep_verification.png"):
        image = matplotlib.image.imread(out / name)
        assert image.ndim == 3 and image.shape[0] > 100
    assert json.loads((out / "summary.json").read_text())["designs"] == 4


def test_sweep_grid_and_human_output(capsys, tmp_path):
    code, stdout, err = run(capsys, "sweep", "--appendage", "wheel", "--m1-values", "1,2",
                            "--size-values", "0.1:0.3:3", "--out", str(tmp_path), "--no-progress")
    assert code == 0, err
    assert "6 designs screened" in stdout
    rows = read_table(tmp_path / "screening.csv")
    assert sorted({r["size"] for r in rows}) == pytest.approx([0.1, 0.2, 0.3])
    assert {r["appendage"] for r in rows} == {"wheel"}
    assert not (tmp_path / "verification.csv").exists()


@pytest.mark.parametrize("argv, flag", [
    (["--samples", "0"], "--samples"),
    (["--samples", "2", "--m1-values", "1"], "--samples"),
    (["--verify", "-1"], "--verify"),
    (["--processes", "0"], "--processes"),
    (["--r-values", "-0.1,0.2"], "--r-values"),
    (["--size-values", "0"], "--size-values"),
    (["--m1-values", "abc"], "--m1-values"),
    (["--m1-values", "1:2"], "--m1-values"),
    (["--dtheta-deg", "0"], "--dtheta-deg"),
    (["--torque-limit", "0"], "--torque-limit"),
    (["--appendage", "wheel", "--q-range-deg", "90"], "--q-range-deg"),
    (["--m0", "0"], "--m0"),
])
def test_sweep_bad_flags_exit_2(capsys, tmp_path, argv, flag):
    code, out, err = run(capsys, "sweep", "--out", str(tmp_path / "x"), *argv)
    assert code == 2
    assert flag in err, err
    assert not (tmp_path / "x").exists()


def test_sweep_out_is_a_file(capsys, tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    code, _, err = run(capsys, "sweep", "--samples", "1", "--out", str(target))
    assert code == 2 and "--out" in err
