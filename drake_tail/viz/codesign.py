"""The co-design's figure: appendage (design) mass against success rate for every evaluated
candidate, the Pareto front, the target, the best and the nominal design
(:func:`drake_tail.analysis.codesign.codesign`)."""

from drake_tail.viz import style

__all__ = ["plot_pareto"]


def plot_pareto(result, path=None):
    """Design mass [kg] (x) against the success rate with its 95 % Wilson interval (y): every
    evaluated candidate (grey), the Pareto front (line), the target (dashed), the best design
    and the nominal (eq. 14) design.

    Args:
        result: a :class:`~drake_tail.analysis.codesign.CodesignResult`.
        path: write the figure there (format from the suffix); None: do not write.

    Returns:
        The :class:`matplotlib.figure.Figure`.
    """
    figure, axes = style.new_figure(1, 1, panel=(6.4, 4.0))
    ax = axes[0, 0]
    ax.scatter([r["design_mass"] for r in result.candidates],
               [r["success_rate"] for r in result.candidates], s=10, color="0.65",
               label=f"candidates ({len(result.candidates)})")
    front = result.pareto
    ax.plot([r["design_mass"] for r in front], [r["success_rate"] for r in front], "-o",
            color="C0", ms=4, label="Pareto front")
    ax.axhline(result.target, color="C3", ls="--",
               label=f"target {result.target:g} (95 % lower bound)")
    for record, name, color, marker in ((result.nominal, "nominal (eq. 14)", "C1", "s"),
                                        (result.best, "best", "C2", "*")):
        if record is None:
            continue
        rate = record["success_rate"]
        ax.errorbar([record["design_mass"]], [rate],
                    yerr=[[rate - record["ci_low"]], [record["ci_high"] - rate]], fmt=marker,
                    color=color, ms=10, capsize=3,
                    label=f"{name}: {record['design_mass']:.3g} kg, "
                          f"{record['success_rate']:.3f} [{record['ci_low']:.3f}, "
                          f"{record['ci_high']:.3f}]")
    ax.set_xlabel(style.label("design mass (appendage + catalog motor)", "kg"))
    ax.set_ylabel(style.label("success rate", "-"))
    ax.set_ylim(-0.02, 1.02)
    ax.set_title("robust co-design: mass against success")
    style.legend(ax, loc="lower right", fontsize=7)
    style.save(figure, path)
    return figure
