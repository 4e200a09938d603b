"""The design-sweep job: :func:`drake_tail.analysis.sweeps.run_sweep`, then its tables, plots and
summary written to a folder (``drake-tail sweep``)."""

import math

from drake_tail.analysis.sweeps import SWEEP_APPENDAGES, SweepResult, run_sweep
from drake_tail.io.files import atomic_result_set, check_output_place, write_json
from drake_tail.io.tables import write_table
from drake_tail.model.formulas import PAPER_DTHETA
from drake_tail.model.params import paper_tail
from drake_tail.viz.design import plot_sweep

__all__ = ["OUTPUT_FILES", "design_sweep"]

OUTPUT_FILES = ("screening.csv", "verification.csv", "sweep_torque_speed.png",
                "sweep_feasible.png", "sweep_verification.png", "summary.json")

_PAPER_TAIL = paper_tail()


def design_sweep(*, samples=None, grid=None, seed=0, appendages=SWEEP_APPENDAGES,
                 m0=_PAPER_TAIL.m0, I0=_PAPER_TAIL.I0, dtheta=PAPER_DTHETA, q0=math.pi / 2,
                 ranges=None, torque_limit=math.inf, speed_limit=math.inf, q_range=None,
                 verify=0, scheduler=None, processes=None, progress=True, out=None,
                 n_steps=500, engine="drake") -> SweepResult:
    """A design sweep: screening of every design, closed-loop verification of a subset, tables
    and plots.

    The study is :func:`drake_tail.analysis.sweeps.run_sweep` (same arguments, see there). With
    ``out`` (a folder, created if needed) it writes, each file atomically: ``screening.csv`` and
    ``verification.csv`` (:func:`drake_tail.io.tables.write_table`, every input and output, floats
    exact; the latter only when designs were verified), ``sweep_torque_speed.png`` and
    ``sweep_feasible.png`` (:func:`drake_tail.viz.design.plot_sweep`), ``sweep_verification.png``
    when verified, and ``summary.json`` (:meth:`SweepResult.summary`). The place is checked
    before any work and the set replaces the folder as a whole
    (:func:`drake_tail.io.files.atomic_result_set`: a previous set stays intact if the run is
    interrupted or the disk is full).

    Returns:
        :class:`~drake_tail.analysis.sweeps.SweepResult`, with ``files`` naming what was written.
    """
    if out is not None:
        check_output_place(out, "out", known=OUTPUT_FILES)
    result = run_sweep(samples=samples, grid=grid, seed=seed, appendages=appendages, m0=m0,
                       I0=I0, dtheta=dtheta, q0=q0, ranges=ranges, torque_limit=torque_limit,
                       speed_limit=speed_limit, q_range=q_range, verify=verify,
                       scheduler=scheduler, processes=processes, progress=progress,
                       n_steps=n_steps, engine=engine)
    if out is None:
        return result
    rows, verified = result.screening, result.verification
    with atomic_result_set(out, known=OUTPUT_FILES, run={"command": "drake-tail sweep"}) as staged:
        stage = staged.path
        result.files["screening"] = write_table(rows, stage / "screening.csv")
        if verified:
            result.files["verification"] = write_table(verified, stage / "verification.csv")
        result.files.update(plot_sweep(rows, stage, torque_limit=torque_limit,
                                       speed_limit=speed_limit, verification=verified))
        result.files = {key: staged.final(path) for key, path in result.files.items()}
        result.files["summary"] = staged.final(stage / "summary.json")
        write_json(stage / "summary.json", result.summary())
    return result
