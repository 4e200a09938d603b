"""``drake-tail --help`` stays fast because building the parser loads no heavy library: checked
by what is imported (in a fresh interpreter), never by timing (benchmarks/bench_cli.py times it)."""

import json
import subprocess
import sys

HEAVY = ("pydrake", "matplotlib", "scipy", "dask", "distributed", "numpy", "yaml")

_PROBE = """
import json, sys
import drake_tail.cli
parser = drake_tail.cli.build_parser()
for command in sys.argv[1:]:
    try:
        parser.parse_args([*command.split(), "--help"])
    except SystemExit as exit_:
        assert exit_.code == 0, command  # the help was printed (not a usage error)
print(json.dumps(sorted({m.split(".")[0] for m in sys.modules})))
"""


def _loaded(*commands) -> set:
    out = subprocess.run([sys.executable, "-c", _PROBE, *commands], capture_output=True,
                         text=True, check=True, timeout=600)
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


def test_building_the_parser_and_every_help_loads_no_heavy_library():
    import drake_tail.cli
    commands = [""] + [m.__name__.rsplit(".", 1)[-1].replace("_", "-")
                       for m in drake_tail.cli.SUBCOMMANDS]
    commands += ["spatial cone", "spatial maneuver", "spatial reorient"]
    loaded = _loaded(*commands)
    assert "drake_tail" in loaded and "argparse" in loaded  # the probe ran
    assert not loaded & set(HEAVY), sorted(loaded & set(HEAVY))


def test_the_probe_sees_a_heavy_import():
    """The check above can fail: importing a runner's module loads pydrake and numpy."""
    out = subprocess.run([sys.executable, "-c", "import sys, drake_tail.apps.maneuver; "
                          "print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))"],
                         capture_output=True, text=True, check=True, timeout=300)
    assert {"pydrake", "numpy"} <= set(out.stdout.split())
