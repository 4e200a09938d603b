"""The teaching notebooks in notebooks/: each one runs top to bottom without an error in a fresh
Jupyter kernel of *this* interpreter (the venv the tests run in), with the short-horizon switch
DRAKE_TAIL_NOTEBOOK_SHORT=1 and a headless matplotlib, in a temporary working folder; and the
committed notebooks carry no outputs.

The kernel is started from a kernelspec written into a temporary folder whose argv is
``[sys.executable, "-m", "ipykernel_launcher", ...]``, read by a KernelSpecManager that looks only
there, so neither PATH nor a user-level ``python3`` kernelspec can substitute another Python. The
notebook's environment variables come from that kernelspec (the test process's environment is not
changed). Set DRAKE_TAIL_NOTEBOOK_SHORT=0 to run the full-length notebooks instead.
"""

import json
import os
import sys
import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
EXPECTED = ("01_template_and_momentum.ipynb", "02_holonomy.ipynb", "03_tail_vs_wheel.ipynb",
            "04_design.ipynb", "05_cheetah_flight.ipynb")
CELL_TIMEOUT = 600  # s, per cell (the short runs take a few seconds per notebook)
SHORT_SWITCH = "DRAKE_TAIL_NOTEBOOK_SHORT"

# Appended to the in-memory copy of each notebook: which interpreter ran it and where.
PROBE = "import json, os, sys\nprint(json.dumps([sys.executable, sys.prefix, os.getcwd()]))"


def _ids(paths):
    return [p.stem for p in paths]


def test_every_notebook_is_present():
    assert set(EXPECTED) <= {p.name for p in NOTEBOOKS}, f"notebooks in {NOTEBOOK_DIR}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_committed_notebook_has_no_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code_cells = [c for c in nb.cells if c.cell_type == "code"]
    assert code_cells, "a notebook without code"
    for i, cell in enumerate(code_cells):
        assert cell.outputs == [], f"code cell {i} has outputs"
        assert cell.execution_count is None, f"code cell {i} has an execution count"
        assert "execution" not in cell.metadata, f"code cell {i} carries execution timing"
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3"
    # The short-horizon switch is read in the first code cell.
    assert f'os.environ.get("{SHORT_SWITCH}") == "1"' in code_cells[0].source
    assert "widgets" not in nb.metadata  # no saved widget state


def _kernel_manager(tmp_path, env):
    """A KernelManager for a ``python3`` kernel that is exactly ``sys.executable``."""
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import KernelManager
    kernels = tmp_path / "kernels"
    spec_dir = kernels / "python3"
    spec_dir.mkdir(parents=True)
    (spec_dir / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "Python 3 (drake-tail tests)",
        "language": "python",
        "env": env,
    }))
    specs = KernelSpecManager(kernel_dirs=[str(kernels)], ensure_native_kernel=False)
    return KernelManager(kernel_name="python3", kernel_spec_manager=specs)


def _cell_seconds(cell) -> float:
    timing = cell.metadata.get("execution", {})
    try:
        from datetime import datetime
        start, end = (datetime.fromisoformat(timing[k].replace("Z", "+00:00"))
                      for k in ("iopub.execute_input", "shell.execute_reply"))
    except (KeyError, ValueError):
        return float("nan")
    return (end - start).total_seconds()


def _snapshot(folder: Path):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*")
                  if ".ipynb_checkpoints" not in p.parts)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_notebook_runs(path, tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    env = {
        SHORT_SWITCH: os.environ.get(SHORT_SWITCH, "1"),
        "MPLBACKEND": "Agg",
        "IPYTHONDIR": str(tmp_path / "ipython"),  # no history or profile in the user's home
        "PYDEVD_DISABLE_FILE_VALIDATION": "1",
    }
    nb = nbformat.read(path, as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell(PROBE))
    before = _snapshot(NOTEBOOK_DIR)
    km = _kernel_manager(tmp_path, env)
    client = nbclient.NotebookClient(
        nb, km=km, timeout=CELL_TIMEOUT, kernel_name="python3", allow_errors=False,
        resources={"metadata": {"path": str(work)}})
    start = time.perf_counter()
    try:
        # Raises CellExecutionError (naming the cell, with its traceback) on any error.
        client.execute(cleanup_kc=True)
    finally:
        if km.has_kernel:
            km.shutdown_kernel(now=True)
    elapsed = time.perf_counter() - start
    print(f"{path.name}: {elapsed:.1f} s ({SHORT_SWITCH}={env[SHORT_SWITCH]}); cells: "
          + ", ".join(f"{_cell_seconds(c):.1f}" for c in nb.cells if c.cell_type == "code"))

    probe = [o for o in nb.cells[-1].outputs if o.get("name") == "stdout"]
    assert probe, nb.cells[-1].outputs
    executable, prefix, cwd = json.loads(probe[0]["text"])
    assert os.path.realpath(executable) == os.path.realpath(sys.executable)
    assert os.path.realpath(prefix) == os.path.realpath(sys.prefix)
    assert os.path.realpath(cwd) == os.path.realpath(work)
    for cell in nb.cells:
        for output in cell.get("outputs", []):
            assert output.get("output_type") != "error", output
    # Files go to the working folder, never into the checkout.
    assert _snapshot(NOTEBOOK_DIR) == before
    # Every notebook ends with a figure or a replay a reader wants to see.
    last = [c for c in nb.cells[:-1] if c.cell_type == "code"][-1]
    kinds = {key for o in last.outputs for key in o.get("data", {})}
    assert kinds & {"image/png", "text/html"}, f"last code cell shows {kinds or 'nothing'}"
