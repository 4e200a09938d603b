"""The installed package carries its URDFs and loads them through package://drake_tail/.

`.ci/run` installs the project non-editably (`pip install ".[test]"`) into a fresh venv and sets
DRAKE_TAIL_EXPECT_INSTALLED=1; then the package under test must be the installed wheel, not the
checkout. The subprocess check runs from a folder outside the checkout.
"""
import os
import subprocess
import sys
from pathlib import Path

import pytest

import drake_tail
from drake_tail.drake.plant import urdf_directory

CHECKOUT = Path(__file__).resolve().parent.parent


@pytest.mark.skipif(os.environ.get("DRAKE_TAIL_EXPECT_INSTALLED") != "1",
                    reason="set DRAKE_TAIL_EXPECT_INSTALLED=1 after a non-editable install")
def test_package_is_the_installed_wheel():
    package_dir = Path(drake_tail.__file__).resolve().parent
    assert package_dir != CHECKOUT / "drake_tail", package_dir  # not the source tree
    assert "site-packages" in package_dir.parts, package_dir
    assert urdf_directory() == package_dir / "urdf"


def test_urdf_loads_via_package_url_from_outside_checkout(tmp_path):
    code = (
        "from pydrake.multibody.parsing import Parser\n"
        "from pydrake.multibody.plant import MultibodyPlant\n"
        "from drake_tail.drake.plant import urdf_directory\n"
        "plant = MultibodyPlant(0.0)\n"
        "parser = Parser(plant)\n"
        "parser.package_map().AddPackageXml(str(urdf_directory() / 'package.xml'))\n"
        "parser.AddModelsFromUrl('package://drake_tail/tail.urdf')\n"
        "parser.SetAutoRenaming(True)\n"
        "parser.AddModelsFromUrl('package://drake_tail/reaction_wheel.urdf')\n"
        "plant.Finalize()\n"
        "print(plant.num_positions(), plant.num_actuators(), urdf_directory())\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                         env=env, check=True).stdout.split()
    assert out[:2] == ["8", "2"]
    if os.environ.get("DRAKE_TAIL_EXPECT_INSTALLED") == "1":
        urdf = Path(out[2])
        assert urdf != CHECKOUT / "urdf" and "site-packages" in urdf.parts, urdf


def test_console_script_help(tmp_path):
    exe = Path(sys.executable).with_name("drake-tail")
    if not exe.exists():
        pytest.skip("drake-tail console script not installed next to this interpreter")
    out = subprocess.run([str(exe), "--help"], cwd=tmp_path, capture_output=True, text=True,
                         check=True).stdout
    assert "usage: drake-tail" in out
