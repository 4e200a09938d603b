"""Tests of drake_tail.apps.sweep: the sweep on a local pool and on a Dask cluster, the tables,
plots and summary it writes. ``pytest -s`` prints the measured numbers."""

import math

import matplotlib.image
import pytest

from drake_tail.apps.sweep import design_sweep
from drake_tail.io.tables import read_table

SWEEP = dict(samples=2, seed=5, verify=2, torque_limit=40.0, speed_limit=60.0, progress=False)


def _same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert x.keys() == y.keys()
        for key in x:
            vx, vy = x[key], y[key]
            if isinstance(vx, float) and math.isnan(vx):
                assert isinstance(vy, float) and math.isnan(vy), key
            else:
                assert vx == vy and type(vx) is type(vy), (key, vx, vy)


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep_local")
    return design_sweep(**SWEEP, processes=2, out=out), out


def test_sweep_on_local_pool_writes_tables_and_plots(local_sweep):
    result, out = local_sweep
    assert len(result.screening) == 4 and len(result.verification) == 2
    names = sorted(p.name for p in out.iterdir())
    assert names == ["MANIFEST.json", "screening.csv", "summary.json", "sweep_feasible.png",
                     "sweep_torque_speed.png", "sweep_verification.png", "verification.csv"]
    table = read_table(out / "verification.csv")
    for written, row in zip(table, result.verification):
        for key in ("m1", "r", "duration", "sim_peak_torque", "screen_peak_torque",
                    "err_peak_speed"):
            assert written[key] == row[key]        # exact round trip
    for name in ("sweep_feasible.png", "sweep_torque_speed.png", "sweep_verification.png"):
        assert matplotlib.image.imread(out / name).ndim == 3
    summary = result.summary()
    worst = summary["worst_relative_difference"]
    print(f"\nsweep: screening {summary['timing']['screening']:.3f} s, verification "
          f"{summary['timing']['verification']:.2f} s (2 simulations, 2 processes); worst "
          f"|sim/screen - 1| torque {worst['peak_torque']:.1e}, speed {worst['peak_speed']:.1e}")
    assert worst["peak_torque"] < 5e-3 and worst["peak_speed"] < 5e-3
    assert summary["failed_simulations"] == 0
    # the same study in this process gives the same table
    serial = design_sweep(**SWEEP, processes=1)
    _same(serial.verification, result.verification)


def test_sweep_on_dask_cluster_gives_the_same_table(local_sweep, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    result, out = local_sweep
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, host="127.0.0.1") as cluster:
        on_dask = design_sweep(**SWEEP, scheduler=cluster.scheduler_address,
                                      out=tmp_path)
    _same(on_dask.screening, result.screening)
    _same(on_dask.verification, result.verification)
    for name in ("screening.csv", "verification.csv"):
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes()
