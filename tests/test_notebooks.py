"""The teaching notebooks in notebooks/: each one runs top to bottom without an error in a fresh
Jupyter kernel of *this* interpreter (the venv the tests run in), with the short-horizon switch
DRAKE_TAIL_NOTEBOOK_SHORT=1 and a headless matplotlib, in a temporary working folder; notebooks
01-05, 07 and 09 also run with a user's own infeasible or edge-case numbers (their parameters cell
overridden through DRAKE_TAIL_NOTEBOOK_PARAMETERS, a JSON object) and then say why in words; one
notebook runs from the command line (``jupyter execute``); and the committed notebooks carry no
outputs.

The kernel is started from a kernelspec written into a temporary folder whose argv is
``[sys.executable, "-m", "ipykernel_launcher", ...]``, read by a KernelSpecManager that looks only
there, so neither PATH nor a user-level ``python3`` kernelspec can substitute another Python. The
notebook's environment variables come from that kernelspec (the test process's environment is not
changed). Set DRAKE_TAIL_NOTEBOOK_SHORT=0 to run the full-length notebooks instead.
"""

import ast
import json
import os
import shutil
import subprocess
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
            "04_design.ipynb", "05_cheetah_flight.ipynb", "06_falling_cat.ipynb",
            "07_your_robot.ipynb",
            "08_from_your_urdf_to_a_tail.ipynb", "09_does_the_tail_help_it_land.ipynb",
            "10_robust_codesign.ipynb", "11_the_full_robot_lands.ipynb")
PARAMETRIZED = [NOTEBOOK_DIR / name for name in EXPECTED]
CELL_TIMEOUT = 600  # s, per cell: a hang bound (short runs take seconds; a loaded machine more)
SHORT_SWITCH = "DRAKE_TAIL_NOTEBOOK_SHORT"
PARAMETERS_SWITCH = "DRAKE_TAIL_NOTEBOOK_PARAMETERS"
EXECUTED_SWITCH = "DRAKE_TAIL_EXECUTED_NOTEBOOKS"

# A user's own numbers that used to crash a notebook or that a reader must have explained:
# (notebook, case, parameter overrides, words the outputs must contain).
EDGE_CASES = [
    ("04_design", "infeasible_wheel", {"wheel_mass_budget": 0.3},
     ["No wheel meets", "mass budget"]),
    ("04_design", "infeasible_tail", {"tail_q_range_deg": 12.0},
     ["No tail meets", "Nothing to simulate for the tail"]),
    ("04_design", "nothing_feasible", {"motor": {"torque_limit": 5.0, "speed_limit": 60.0}},
     ["No tail meets", "No wheel meets", "torque limit"]),
    ("01_template_and_momentum", "hinge_at_com_at_rest",
     {"tail_design": {"m1": 0.5, "l": 0.5, "r": 0.0}, "body_rate": 0.0},
     ["h0 = 0"]),
    ("01_template_and_momentum", "singular_tail",
     {"tail_design": {"m1": 0.5, "l": 0.2, "r": 0.4}, "body_rate": 0.5},
     ["cannot do this maneuver"]),
    # 02_holonomy with h0 = 0 runs in test_runs_from_the_command_line
    ("03_tail_vs_wheel", "singular_and_light_tails",
     {"interactive": False, "settings": [[0.6, 0.2], [0.0, 0.15]]},
     ["cannot do this maneuver", "swings"]),
    ("05_cheetah_flight", "short_drift_horizon", {"drift_horizon": 0.005},
     ["does not reach the hinge limit"]),
    # The shipped 12 kg robot with a motor of 0.05 N m (0.75 N m at the hinge, the rotation needs
    # ~5.7 N m): every step says the motor is too weak and the landing fails.
    ("07_your_robot", "motor_too_weak", {"robot_overrides": {"motor.stall_torque": 0.05}},
     ["too weak for this maneuver", "The motor envelope was exceeded", "Landing verdict: FAILED",
      "the motor envelope was exceeded (the torque asked for was clipped)"]),
]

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


@pytest.mark.parametrize("path", PARAMETRIZED, ids=_ids(PARAMETRIZED))
def test_notebook_has_a_parameters_cell(path):
    """One code cell tagged ``parameters`` (the papermill convention), followed by the cell that
    applies DRAKE_TAIL_NOTEBOOK_PARAMETERS and refuses unknown names."""
    nb = nbformat.read(path, as_version=4)
    code_cells = [c for c in nb.cells if c.cell_type == "code"]
    tagged = [i for i, c in enumerate(code_cells) if "parameters" in c.metadata.get("tags", [])]
    assert len(tagged) == 1, "exactly one cell tagged 'parameters'"
    following = code_cells[tagged[0] + 1].source
    assert f'os.environ.get("{PARAMETERS_SWITCH}")' in following
    # PARAMETERS lists exactly the names the cell assigns (what the override accepts).
    tree = ast.parse(code_cells[tagged[0]].source)
    assigned, listed = set(), None
    for node in tree.body:
        assert isinstance(node, ast.Assign), "the parameters cell only assigns values"
        for target in node.targets:
            if target.id == "PARAMETERS":
                listed = ast.literal_eval(node.value)
            else:
                assigned.add(target.id)
    assert listed is not None and set(listed) == assigned and len(listed) == len(assigned)
    for _, case, overrides, _ in (c for c in EDGE_CASES if c[0] == path.stem):
        assert set(overrides) <= assigned, case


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


def _environment(tmp_path, parameters=None) -> dict:
    env = {
        SHORT_SWITCH: os.environ.get(SHORT_SWITCH, "1"),
        "MPLBACKEND": "Agg",
        "IPYTHONDIR": str(tmp_path / "ipython"),  # no history or profile in the user's home
        "PYDEVD_DISABLE_FILE_VALIDATION": "1",
    }
    if parameters is not None:
        env[PARAMETERS_SWITCH] = json.dumps(parameters)
    return env


def _run(path, tmp_path, parameters=None):
    """Execute ``path`` (a copy in memory, with PROBE appended) in a fresh kernel in
    ``tmp_path/work``; checks the interpreter, the working folder, no error output, nothing
    written into the checkout and a figure or replay in the last cell. Returns the executed
    notebook."""
    work = tmp_path / "work"
    work.mkdir()
    env = _environment(tmp_path, parameters)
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
    return nb


def _text(nb) -> str:
    """Everything the notebook printed or displayed as text or Markdown."""
    parts = []
    for cell in nb.cells:
        for output in cell.get("outputs", []):
            if output.get("output_type") == "stream":
                parts.append(output.get("text", ""))
            data = output.get("data", {})
            for kind in ("text/plain", "text/markdown"):
                if kind in data:
                    parts.append(data[kind])
    return "\n".join(parts)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_notebook_runs(path, tmp_path):
    nb = _run(path, tmp_path)
    _keep_executed(nb, path, tmp_path / "work")


def _keep_executed(nb, path, work) -> None:
    """With DRAKE_TAIL_EXECUTED_NOTEBOOKS set (CI), save the executed notebook (without the
    probe cell) there, and the files it wrote into a folder named after it: the documentation
    build shows these outputs instead of executing the notebooks a second time
    (docs/_ext/drake_tail_docs.py checks that the code is the same)."""
    folder = os.environ.get(EXECUTED_SWITCH)
    if not folder:
        return
    nb.cells = nb.cells[:-1]
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = [p for p in work.iterdir() if p.is_file()]
    if written:
        (folder / path.stem).mkdir(exist_ok=True)
        for file in written:
            shutil.copy2(file, folder / path.stem / file.name)
    nbformat.write(nb, folder / path.name)


@pytest.mark.parametrize("stem, case, parameters, words", EDGE_CASES,
                         ids=[f"{c[0][:2]}-{c[1]}" for c in EDGE_CASES])
def test_notebook_explains_edge_cases(stem, case, parameters, words, tmp_path):
    """The notebook runs to the end with the user's numbers and says why in words."""
    nb = _run(NOTEBOOK_DIR / f"{stem}.ipynb", tmp_path, parameters)
    text = _text(nb)
    for word in words:
        assert word in text, f"{stem} [{case}]: {word!r} not in the outputs"


def test_unknown_parameter_is_refused(tmp_path):
    """A misspelt override fails at once, naming it and the accepted names."""
    with pytest.raises(nbclient.exceptions.CellExecutionError,
                       match="wheel_mass_budgt.*accepted"):
        _run(NOTEBOOK_DIR / "04_design.ipynb", tmp_path, {"wheel_mass_budgt": 0.3})


def test_runs_from_the_command_line(tmp_path):
    """``jupyter execute`` (nbclient's command line, in the notebooks extra) runs a copy of a
    notebook with parameters from the environment and saves it with its outputs."""
    copy = tmp_path / "02_holonomy.ipynb"
    copy.write_bytes((NOTEBOOK_DIR / "02_holonomy.ipynb").read_bytes())
    env = {**os.environ, **_environment(tmp_path, {"h0": 0.0})}
    run = subprocess.run(
        [sys.executable, "-m", "jupyter", "execute", "--inplace", "--timeout=600", str(copy)],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    executed = nbformat.read(copy, as_version=4)
    assert "parameters from DRAKE_TAIL_NOTEBOOK_PARAMETERS" in _text(executed)
    assert "same final body angle" in _text(executed) and "h0 = 0" in _text(executed)


@pytest.mark.parametrize("stem, text, words", [
    ("02_holonomy", "{not json", "DRAKE_TAIL_NOTEBOOK_PARAMETERS: not valid JSON"),
    ("02_holonomy", '{"h0": NaN}',
     "DRAKE_TAIL_NOTEBOOK_PARAMETERS: h0: nan is not a finite number"),
    ("06_falling_cat", '{"cone_angles_deg": [30.0, 89.0]}',
     "DRAKE_TAIL_NOTEBOOK_PARAMETERS: cone_angles_deg[1] = 89: accepted range 0 < value <= 88"),
    ("06_falling_cat", '{"tail": {"m1": 1e300}}',
     "DRAKE_TAIL_NOTEBOOK_PARAMETERS: tail.m1 = 1e+300: accepted range"),
    ("07_your_robot", '{"robot_overrides": {"appendage.m1": 1e-300}}',
     "DRAKE_TAIL_NOTEBOOK_PARAMETERS: robot_overrides.appendage.m1: appendage.m1: m1 / m0"),
], ids=["malformed", "nan", "06-cone-89-deg", "06-tail-1e300", "07-tiny-tail"])
def test_bad_parameter_is_one_line_and_stops_the_notebook(stem, text, words, tmp_path):
    """A bad DRAKE_TAIL_NOTEBOOK_PARAMETERS value: the cell that reads it shows one line naming
    the variable and the parameter (no traceback), and no later cell runs."""
    work = tmp_path / "work"
    work.mkdir()
    env = {**_environment(tmp_path), PARAMETERS_SWITCH: text}
    nb = nbformat.read(NOTEBOOK_DIR / f"{stem}.ipynb", as_version=4)
    km = _kernel_manager(tmp_path, env)
    client = nbclient.NotebookClient(nb, km=km, timeout=CELL_TIMEOUT, kernel_name="python3",
                                     resources={"metadata": {"path": str(work)}})
    try:
        with pytest.raises(nbclient.exceptions.CellExecutionError):
            client.execute(cleanup_kc=True)
    finally:
        if km.has_kernel:
            km.shutdown_kernel(now=True)
    code = [c for c in nb.cells if c.cell_type == "code"]
    failing = [i for i, c in enumerate(code)
               if any(o.get("output_type") == "error" for o in c.get("outputs", []))]
    assert len(failing) == 1
    error = [o for o in code[failing[0]].outputs if o.get("output_type") == "error"][0]
    shown = "\n".join(error["traceback"])
    assert words in shown and len(error["traceback"]) == 1, shown
    assert 'os.environ.get("DRAKE_TAIL_NOTEBOOK_PARAMETERS")' in code[failing[0]].source
    assert all(c.get("execution_count") is None for c in code[failing[0] + 1:])
