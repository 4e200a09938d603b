"""A script without an ``if __name__ == "__main__":`` guard that starts the spawn pool gets a
message saying so (not a bare BrokenProcessPool); the guarded script runs."""

import subprocess
import sys
import textwrap

SCRIPT = """
import math
from drake_tail.analysis.parallel import run_tasks
{guard}print(run_tasks(math.sqrt, [1.0, 4.0, 9.0], processes=2, progress=False))
"""


def _run(tmp_path, guard: str):
    path = tmp_path / "study.py"
    path.write_text(textwrap.dedent(SCRIPT.format(guard=guard)))
    return subprocess.run([sys.executable, str(path)], capture_output=True, text=True,
                          timeout=600, cwd=tmp_path)


def test_unguarded_script_is_told_about_the_guard(tmp_path):
    run = _run(tmp_path, "")
    assert run.returncode != 0
    last = run.stderr.strip().splitlines()[-1]
    assert last.startswith("drake_tail.model.errors.DrakeTailError")
    assert 'if __name__ == "__main__":' in last


def test_guarded_script_runs(tmp_path):
    run = _run(tmp_path, 'if __name__ == "__main__":\n    ')
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[1.0, 2.0, 3.0]"
