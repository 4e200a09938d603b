"""``drake-tail reproduce``: the paper's figures, tables, claims and replay into a folder
(:func:`drake_tail.apps.reproduce.reproduce`)."""

from drake_tail.apps.reproduce import reproduce
from drake_tail.cli.common import CliError

__all__ = ["register", "run"]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "reproduce", help="regenerate every result of the paper into a folder",
        description="Regenerate the paper's Fig. 3, Fig. 4, Table I, the design formulas "
                    "(eqs. 12-15), the holonomy classification (III.C), the conclusions of "
                    "section VI (computed) and a self-contained HTML replay.")
    parser.add_argument("--out", default="results", help="output folder (default results/)")
    parser.add_argument("--no-html", action="store_true", help="skip the Meshcat HTML replay")
    parser.add_argument("--quiet", action="store_true", help="no progress messages")
    parser.set_defaults(func=run)


def run(args) -> int:
    try:
        summary = reproduce(args.out, quiet=args.quiet, html=not args.no_html)
    except OSError as err:
        raise CliError(f"--out {args.out}: {err}") from None
    confirmed = sum(c["confirmed"] for c in summary["claims"].values())
    print(f"wrote {args.out}/ ({summary['elapsed_s']:.1f} s): {confirmed} of "
          f"{len(summary['claims'])} conclusions of section VI confirmed; see {args.out}/REPORT.md")
    for cid, claim in summary["claims"].items():
        print(f"  {cid}: {'confirmed' if claim['confirmed'] else 'NOT confirmed'}")
    return 0
