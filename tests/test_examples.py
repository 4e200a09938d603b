"""The examples run as scripts (short horizons, output into tmp_path)."""
import subprocess
import sys
from pathlib import Path

import matplotlib.image

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_manual_diagram(tmp_path):
    output = tmp_path / "manual.png"
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / "manual_diagram.py"), "--output", str(output),
         "--duration", "0.1", "--settle-time", "0.01"],
        capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "final body angle 10.000000 deg" in proc.stdout
    image = matplotlib.image.imread(output)
    assert image.ndim == 3 and image.shape[0] > 300 and image.std() > 0.01
