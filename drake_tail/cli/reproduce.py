"""``drake-tail reproduce``: the paper's figures, tables, claims and replay into a folder
(:func:`drake_tail.apps.reproduce.reproduce`). The folder is replaced as a whole: after any
interruption it holds the previous complete set or the new one (``MANIFEST.json`` names the
run).

Exit codes: 0 every conclusion of section VI confirmed, 1 one or more not confirmed, 2 bad input,
130/143 interrupted."""

from drake_tail.cli.common import print_json
from drake_tail.cli.inputs import Inputs, finish
from drake_tail.cli.lazy import lazy

reproduce = lazy("drake_tail.apps.reproduce", "reproduce")

__all__ = ["register", "run"]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "reproduce", help="regenerate every result of the paper into a folder",
        description="Regenerate the paper's Fig. 3, Fig. 4, Table I, the design formulas "
                    "(eqs. 12-15), the holonomy classification (III.C), the conclusions of "
                    "section VI (computed) and a self-contained HTML replay.")
    parser.add_argument("--out", default="results",
                        help="output folder, replaced as a whole by the new set (default "
                             "results/)")
    parser.add_argument("--no-html", action="store_true", help="skip the Meshcat HTML replay")
    parser.add_argument("--quiet", action="store_true", help="no progress messages")
    parser.add_argument("--json", action="store_true",
                        help="print the run's summary as JSON (implies --quiet)")
    parser.set_defaults(func=run)


def run(args) -> int:
    summary = reproduce(args.out, quiet=args.quiet or args.json, html=not args.no_html)
    confirmed = sum(c["confirmed"] for c in summary["claims"].values())
    status = 0 if confirmed == len(summary["claims"]) else 1
    inputs = Inputs(args)
    inputs.add("out", args.out, "", "flag" if args.out != "results" else "default")
    inputs.add("html", not args.no_html, "", "flag" if args.no_html else "default")
    inputs.add("design", "the paper's tail and wheel, m0 = 40 kg, I0 = 2 kg m^2", "", "default")
    if args.json:
        out = {"out": str(args.out), **summary,
               "units": {"elapsed_s": "s"}}
        print_json(finish("reproduce", out, inputs))
        return status
    print(f"wrote {args.out}/ ({summary['elapsed_s']:.1f} s): {confirmed} of "
          f"{len(summary['claims'])} conclusions of section VI confirmed; see {args.out}/REPORT.md")
    for cid, claim in summary["claims"].items():
        print(f"  {cid}: {'confirmed' if claim['confirmed'] else 'NOT confirmed'}")
    return status
