"""The design-sweep job: :func:`drake_tail.analysis.sweeps.run_sweep`, then its tables, plots and
summary written to a folder (``drake-tail sweep``)."""

import math
from pathlib import Path

from drake_tail.analysis.sweeps import SWEEP_APPENDAGES, SweepResult, run_sweep
from drake_tail.io.files import write_json
from drake_tail.io.tables import write_table
from drake_tail.model.formulas import PAPER_DTHETA
from drake_tail.model.params import paper_tail
from drake_tail.viz.design import plot_sweep

__all__ = ["design_sweep"]

_PAPER_TAIL = paper_tail()


def design_sweep(*, samples=None, grid=None, seed=0, appendages=SWEEP_APPENDAGES,
                 m0=_PAPER_TAIL.m0, I0=_PAPER_TAIL.I0, dtheta=PAPER_DTHETA, q0=math.pi / 2,
                 ranges=None, torque_limit=math.inf, speed_limit=math.inf, q_range=None,
                 verify=0, scheduler=None, processes=None, progress=True, out=None,
                 n_steps=500) -> SweepResult:
    """A design sweep: screening of every design, closed-loop verification of a subset, tables
    and plots.

    The study is :func:`drake_tail.analysis.sweeps.run_sweep` (same arguments, see there). With
    ``out`` (a folder, created if needed) it writes, each file atomically: ``screening.csv`` and
    ``verification.csv`` (:func:`drake_tail.io.tables.write_table`, every input and output, floats
    exact; the latter only when designs were verified), ``sweep_torque_speed.png`` and
    ``sweep_feasible.png`` (:func:`drake_tail.viz.design.plot_sweep`), ``sweep_verification.png``
    when verified, and ``summary.json`` (:meth:`SweepResult.summary`).

    Returns:
        :class:`~drake_tail.analysis.sweeps.SweepResult`, with ``files`` naming what was written.
    """
    result = run_sweep(samples=samples, grid=grid, seed=seed, appendages=appendages, m0=m0,
                       I0=I0, dtheta=dtheta, q0=q0, ranges=ranges, torque_limit=torque_limit,
                       speed_limit=speed_limit, q_range=q_range, verify=verify,
                       scheduler=scheduler, processes=processes, progress=progress,
                       n_steps=n_steps)
    if out is None:
        return result
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows, verified = result.screening, result.verification
    result.files["screening"] = write_table(rows, out / "screening.csv")
    if verified:
        result.files["verification"] = write_table(verified, out / "verification.csv")
    result.files.update(plot_sweep(rows, out, torque_limit=torque_limit, speed_limit=speed_limit,
                                   verification=verified))
    result.files["summary"] = out / "summary.json"
    write_json(out / "summary.json", result.summary())
    return result
