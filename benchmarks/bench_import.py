"""Time the model import and a full-robot flight against the template's; print a table.

    python benchmarks/bench_import.py            # 5 runs per row
    python benchmarks/bench_import.py --runs 10

*Import*: ``prepare_model`` (package paths, quirk repairs) + ``derive_template`` (Drake's Parser,
CalcSpatialInertia at the pose, the I0 sweep over 256 seeded random leg poses plus the limits) of
a generated 20-link model (a trunk and six 3-link legs plus a head on a neck joint; written to a
temporary folder) and of the example quadruped (13 links). Target: <= 1 s.

*Flight*: the example quadruped's robot file, a 15 deg lift-off pitch error corrected in a
0.3 s flight from q0 = -30 deg: the template (``simulate_flight``), and the full robot with the
legs held by implicit PD (discrete plant, 0.1 ms) and with the legs welded (continuous RK5,
accuracy 1e-10), each built, simulated and read out (``simulate_full_flight`` given the
template's flight, so it is not flown again). Target: full <= 5 x template. Times are medians
over ``--runs``.

*Reorientation*: three reaction wheels (Iw = 0.002 kg m^2, mw = 0.3 kg) turning the example
quadruped 15 deg in roll in 0.5 s: the spatial template (``simulate_reorientation``) and the full
robot (``simulate_full_spatial``, which flies the template too; the full robot's own part is the
difference), legs welded and under PD; medians over ``min(--runs, 2)``. No target (reported).
"""

import argparse
import math
import statistics
import tempfile
import time
from pathlib import Path

from drake_tail.drake.flight import simulate_flight
from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.drake.robot_model.derivation import derive_template
from drake_tail.drake.robot_model.full_flight import simulate_full_flight
from drake_tail.drake.robot_model.full_spatial import simulate_full_spatial
from drake_tail.drake.spatial_sim import simulate_reorientation
from drake_tail.io.model_import import model_file, prepare_model
from drake_tail.io.robot_file import shipped_robot
from drake_tail.model.spatial_params import paper_spatial_wheels

FLIGHT = dict(time_of_flight=0.3, body_rate=0.0, theta0=math.radians(15), touchdown_pitch=0.0,
              q0=math.radians(-30))


def twenty_link_urdf() -> str:
    """A trunk, a head on a neck joint and six 3-link legs: 20 links, 19 joints."""
    parts = ['<?xml version="1.0"?>', '<robot name="hexapod20">']

    def link(name, mass, z):
        parts.append(f'<link name="{name}"><inertial><origin xyz="0 0 {z}"/>'
                     f'<mass value="{mass}"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" '
                     f'iyz="0" izz="0.001"/></inertial><visual><origin xyz="0 0 {z}"/>'
                     f'<geometry><box size="0.04 0.04 0.1"/></geometry></visual></link>')

    def joint(name, parent, child, xyz, axis):
        parts.append(f'<joint name="{name}" type="revolute"><parent link="{parent}"/>'
                     f'<child link="{child}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/>'
                     '<limit lower="-1" upper="1" effort="20" velocity="20"/></joint>')

    parts.append('<link name="trunk"><inertial><mass value="8"/><inertia ixx="0.1" ixy="0" '
                 'ixz="0" iyy="0.3" iyz="0" izz="0.35"/></inertial></link>')
    link("head", 0.8, 0.05)
    joint("neck", "trunk", "head", "0.35 0 0.05", "0 1 0")
    for i, (x, y) in enumerate([(0.25, 0.1), (0.25, -0.1), (0, 0.12), (0, -0.12), (-0.25, 0.1),
                                (-0.25, -0.1)]):
        link(f"hip{i}", 0.4, 0.0)
        link(f"thigh{i}", 0.6, -0.08)
        link(f"shank{i}", 0.2, -0.1)
        joint(f"abduct{i}", "trunk", f"hip{i}", f"{x} {y} 0", "1 0 0")
        joint(f"pitch{i}", f"hip{i}", f"thigh{i}", "0 0 0", "0 1 0")
        joint(f"knee{i}", f"thigh{i}", f"shank{i}", "0 0 -0.16", "0 1 0")
    parts.append("</robot>")
    return "\n".join(parts)


def _median(run, runs):
    run()  # warm-up
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "hexapod20.urdf"
        path.write_text(twenty_link_urdf())
        for label, model in (("import: 20-link model", path),
                             ("import: example quadruped (13 links)",
                              model_file("package://drake_tail/quadruped.urdf"))):
            t = _median(lambda m=model: derive_template(prepare_model(m), mount=(-0.3, 0, 0)),
                        args.runs)
            rows.append((label, t, "<= 1 s", "ok" if t <= 1.0 else "SLOW"))
    robot = shipped_robot("quadruped")
    source = prepare_model(model_file(robot.model.path))
    scenario = FlightScenario.from_robot(robot, **FLIGHT)
    template = _median(lambda: simulate_flight(scenario), args.runs)
    prediction = simulate_flight(scenario)
    rows.append(("flight: template", template, "", ""))
    for legs in ("pd", "weld"):
        t = _median(lambda legs=legs: simulate_full_flight(robot, source, legs=legs,
                                                           template=prediction, **FLIGHT),
                    args.runs)
        ratio = t / template
        rows.append((f"flight: full robot, legs {legs}", t, f"{ratio:.2f} x template (<= 5)",
                     "ok" if ratio <= 5 else "SLOW"))
    wheels, runs = paper_spatial_wheels(Iw=0.002, mw=0.3), min(args.runs, 2)
    reorient = dict(target=(math.radians(15), 0.0, 0.0), duration=0.5)
    run = simulate_full_spatial("reorient", wheels, source, robot.model, legs="weld", **reorient)
    template = _median(lambda: simulate_reorientation(params=run.template_params, **reorient),
                       runs)
    rows.append(("reorient wheels3: template", template, "", ""))
    for legs in ("pd", "weld"):
        t = _median(lambda legs=legs: simulate_full_spatial(
            "reorient", wheels, source, robot.model, legs=legs, **reorient), runs) - template
        rows.append((f"reorient wheels3: full robot, legs {legs}", t,
                     f"{t / template:.2f} x template (reported)", ""))
    width = max(len(r[0]) for r in rows)
    print(f"{'case':<{width}}  {'median [s]':>10}  target")
    for label, t, target, verdict in rows:
        print(f"{label:<{width}}  {t:10.3f}  {target} {verdict}".rstrip())


if __name__ == "__main__":
    main()
