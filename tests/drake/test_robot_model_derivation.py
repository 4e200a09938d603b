"""The template derived from a user's model against an independent numpy computation written
here from the URDF's <inertial> elements: forward kinematics through the joint origins (rpy) and
axes, each link's inertia rotated by its inertial origin's rpy and carried to the system CoM by
the parallel-axis theorem. At the zero pose and a seeded random pose, on the example quadruped
and the quirky model (its invalid inertia repaired by the documented rule, applied here to the
diagonal entries). Tolerance 1e-9: both are double-precision sums of ~20 terms of size <= 1."""

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from drake_tail.drake.robot_model.derivation import derive_template
from drake_tail.drake.robot_model.parse import RobotModelError
from drake_tail.io.model_import import ModelImportError, prepare_model

ROOT = Path(__file__).resolve().parents[2]
QUADRUPED = ROOT / "urdf" / "quadruped.urdf"
QUIRKY = ROOT / "tests" / "data" / "quirky" / "quirky.urdf"


def _rpy(rpy):
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _axis_angle(axis, angle):
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def _vec(text, default="0 0 0"):
    return np.array([float(v) for v in (text or default).split()])


def _repair_diagonal(I):
    """The documented repair for a diagonal inertia: raise the two smaller moments equally."""
    d = np.sort(np.diag(I))
    if d[0] + d[1] < d[2]:
        order = np.argsort(np.diag(I))
        out = np.diag(I).copy()
        out[order[:2]] += (d[2] - d[0] - d[1]) / 2
        return np.diag(out)
    return I


def numpy_composite(urdf: Path, base: str, q: dict):
    """(mass, com, inertia about the com) in the base link's frame, from the XML alone."""
    root = ET.parse(urdf).getroot()
    links = {link.get("name"): link for link in root.findall("link")}
    joints = root.findall("joint")
    children = {}
    for j in joints:
        children.setdefault(j.find("parent").get("link"), []).append(j)
    poses = {base: (np.eye(3), np.zeros(3))}
    stack = [base]
    while stack:
        parent = stack.pop()
        R_p, p_p = poses[parent]
        for j in children.get(parent, []):
            origin = j.find("origin")
            R_o = _rpy(_vec(origin.get("rpy") if origin is not None else None))
            p_o = _vec(origin.get("xyz") if origin is not None else None)
            R, p = R_p @ R_o, p_p + R_p @ p_o
            if j.get("type") in ("revolute", "continuous"):
                axis = _vec(j.find("axis").get("xyz"), "1 0 0")
                R = R @ _axis_angle(axis, q.get(j.get("name"), 0.0))
            child = j.find("child").get("link")
            poses[child] = (R, p)
            stack.append(child)
    items = []
    for name, (R, p) in poses.items():
        inertial = links[name].find("inertial")
        if inertial is None:
            continue
        origin = inertial.find("origin")
        m = float(inertial.find("mass").get("value"))
        e = {k: float(inertial.find("inertia").get(k)) for k in
             ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
        I = np.array([[e["ixx"], e["ixy"], e["ixz"]], [e["ixy"], e["iyy"], e["iyz"]],
                      [e["ixz"], e["iyz"], e["izz"]]])
        if not np.count_nonzero(I - np.diag(np.diag(I))):
            I = _repair_diagonal(I)
        R_i = R @ _rpy(_vec(origin.get("rpy")))
        c = p + R @ _vec(origin.get("xyz"))
        items.append((m, c, R_i @ I @ R_i.T))
    mass = sum(m for m, _, _ in items)
    com = sum(m * c for m, c, _ in items) / mass
    inertia = np.zeros((3, 3))
    for m, c, I in items:
        d = c - com
        inertia += I + m * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def _random_pose(derivation, rng):
    # inside every joint's limits: the quadruped's are all within [-0.8, 0.8] after scaling
    return {name: float(rng.uniform(-0.5, 0.5)) - (0.6 if "knee" in name else 0.0)
            for name in derivation.pose}


@pytest.mark.parametrize("urdf,base", [(QUADRUPED, "trunk"), (QUIRKY, "trunk")])
def test_composite_inertia_matches_an_independent_sum(urdf, base):
    source = prepare_model(urdf)
    zero = derive_template(source, mount=(-0.3, 0.0, 0.0), sweep_samples=0)
    assert zero.base == base
    rng = np.random.default_rng(20261221)
    for pose in ({}, _random_pose(zero, rng)):
        d = derive_template(source, pose=pose, mount=(-0.3, 0.0, 0.0), sweep_samples=0)
        mass, com, inertia = numpy_composite(urdf, base, pose)
        assert d.mass == pytest.approx(mass, abs=1e-9)
        np.testing.assert_allclose(d.com, com, rtol=0, atol=1e-9)
        np.testing.assert_allclose(d.inertia, inertia, rtol=0, atol=1e-9)
        assert d.I0 == pytest.approx(inertia[1, 1], abs=1e-9)
        # r and the mount angle from the numpy CoM: the template axis runs hinge -> CoM
        delta = com - np.array([-0.3, 0.0, 0.0])
        assert d.r == pytest.approx(math.hypot(delta[0], delta[2]), abs=1e-12)
        assert d.mount_angle == pytest.approx(math.atan2(delta[2], delta[0]), abs=1e-12)


def test_quadruped_numbers_are_a_plausible_quadruped():
    d = derive_template(prepare_model(QUADRUPED), mount=(-0.24, 0.0, 0.0))
    assert 10.0 <= d.mass <= 15.0
    assert abs(d.com[1]) < 1e-12  # symmetric about the x-z plane
    products = d.products()
    assert abs(products["Ixy"]) < 1e-12 and abs(products["Iyz"]) < 1e-12
    assert products["Ixz"] != 0.0  # the pitched trunk inertia gives one
    assert d.I0_min < d.I0 < d.I0_max
    assert d.warnings == []


def test_the_forward_axis_rotates_the_frame():
    source = prepare_model(QUADRUPED)
    plus = derive_template(source, mount=(-0.24, 0.0, 0.0), sweep_samples=0)
    minus = derive_template(source, mount=(-0.24, 0.0, 0.0), forward="-x", sweep_samples=0)
    np.testing.assert_allclose(minus.com, plus.com * [-1, -1, 1], atol=1e-12)
    assert minus.I0 == pytest.approx(plus.I0, abs=1e-12)
    assert minus.products()["Ixz"] == pytest.approx(-plus.products()["Ixz"], abs=1e-12)


def test_quirks_are_warnings_naming_link_and_line():
    source = prepare_model(QUIRKY)
    text = "\n".join(source.warnings)
    assert "quirky.urdf:23: link 'trunk': material 'vendor_orange'" in text
    assert "link 'rear_leg': the inertia fails Drake's physical-validity test" in text
    assert "link 'sensor_mount' has no <inertial>" in text
    assert "link 'front_leg': collision mesh package://quirky_bot/meshes/leg.dae" in text


def test_a_missing_mesh_names_the_file(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text(QUIRKY.read_text().replace("shell.obj", "missing.obj"))
    (tmp_path / "package.xml").write_text((QUIRKY.parent / "package.xml").read_text())
    with pytest.raises(ModelImportError, match="missing.obj.*does not exist"):
        prepare_model(bad)


def test_bad_inputs_are_named(tmp_path):
    with pytest.raises(ModelImportError, match="does not exist"):
        prepare_model(tmp_path / "nothing.urdf")
    (tmp_path / "x.stl").write_text("solid")
    with pytest.raises(ModelImportError, match="unknown model type"):
        prepare_model(tmp_path / "x.stl")
    source = prepare_model(QUADRUPED)
    with pytest.raises(RobotModelError, match="pose.fl_knee = 1: outside"):
        derive_template(source, pose={"fl_knee": 1.0}, mount=(-0.24, 0, 0))
    with pytest.raises(RobotModelError, match="base: no link 'nose'"):
        derive_template(source, base="nose", mount=(-0.24, 0, 0))


SDF = """<?xml version="1.0"?>
<sdf version="1.7">
  <model name="two_link">
    <link name="trunk">
      <inertial><pose>0.1 0 0 0 0 0</pose><mass>3.0</mass>
        <inertia><ixx>0.01</ixx><iyy>0.02</iyy><izz>0.025</izz>
                 <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>
    </link>
    <link name="leg">
      <pose relative_to="hip">0 0 -0.1 0 0 0</pose>
      <inertial><mass>1.0</mass>
        <inertia><ixx>0.002</ixx><iyy>0.002</iyy><izz>0.0005</izz>
                 <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>
    </link>
    <joint name="hip" type="revolute">
      <pose relative_to="trunk">-0.2 0 0 0 0 0</pose>
      <parent>trunk</parent><child>leg</child>
      <axis><xyz>0 1 0</xyz><limit><lower>-1</lower><upper>1</upper></limit></axis>
    </joint>
  </model>
</sdf>
"""

MJCF = """<mujoco model="two_link">
  <worldbody>
    <body name="trunk" pos="0 0 0.5">
      <freejoint/>
      <inertial pos="0.1 0 0" mass="3.0" diaginertia="0.01 0.02 0.025"/>
      <body name="leg" pos="-0.2 0 -0.1">
        <joint name="hip" type="hinge" axis="0 1 0" pos="0 0 0.1" range="-1 1"/>
        <inertial pos="0 0 0" mass="1.0" diaginertia="0.002 0.002 0.0005"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.mark.parametrize("name,text", [("two_link.sdf", SDF), ("two_link.xml", MJCF)])
def test_sdf_and_mjcf_through_drakes_parser(tmp_path, name, text):
    """A trunk (3 kg, CoM 0.1 m ahead of its origin) and a 1 kg leg 0.1 m below a hip 0.2 m
    behind: by hand, mass 4 kg, CoM x = (3 0.1 - 0.2) / 4 = 0.025 m, z = -0.1 / 4 = -0.025 m,
    Iyy = 0.02 + 0.002 + 3 (0.075^2 + 0.025^2) + 1 (0.225^2 + 0.075^2)."""
    path = tmp_path / name
    path.write_text(text)
    d = derive_template(prepare_model(path), mount=(-0.3, 0, 0), sweep_samples=0)
    assert d.base == "trunk"
    assert d.mass == pytest.approx(4.0, abs=1e-12)
    np.testing.assert_allclose(d.com, [0.025, 0.0, -0.025], atol=1e-12)
    iyy = 0.02 + 0.002 + 3 * (0.075 ** 2 + 0.025 ** 2) + 1 * (0.225 ** 2 + 0.075 ** 2)
    assert d.I0 == pytest.approx(iyy, abs=1e-12)
    assert list(d.pose) == ["hip"]


def test_I0_range_brackets_the_legs(tmp_path):
    """The SDF's one hip swept through [-1, 1] rad: I0(q) = 0.022 + sum m |d|^2 in the x-z plane
    (the leg's CoM at hip + Ry(q) (0, 0, -0.1)); the sweep's min and max match the extremes on a
    fine grid within 1e-4 relative (they include the ends and 256 random angles)."""
    path = tmp_path / "two_link.sdf"
    path.write_text(SDF)
    d = derive_template(prepare_model(path), mount=(-0.3, 0, 0))
    q = np.linspace(-1.0, 1.0, 4001)
    leg = np.stack([-0.2 - 0.1 * np.sin(q), -0.1 * np.cos(q)], axis=1)
    trunk = np.array([0.1, 0.0])
    com = (3 * trunk + leg) / 4
    i0 = 0.022 + 3 * np.sum((trunk - com) ** 2, axis=1) + np.sum((leg - com) ** 2, axis=1)
    assert d.I0_min == pytest.approx(i0.min(), rel=1e-4)
    assert d.I0_max == pytest.approx(i0.max(), rel=1e-4)
    assert d.I0_min >= i0.min() - 1e-12 and d.I0_max <= i0.max() + 1e-12
