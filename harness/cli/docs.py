"""The documentation commands: docs (the generated pages) and pictures (their images)."""

from __future__ import annotations

import argparse
from pathlib import Path


def cmd_docs(args: argparse.Namespace) -> int:
    from harness.docs_pages import docs_command

    lines, code = docs_command(
        Path(args.root) if args.root else None, Path(args.figures) if args.figures else None, args.check
    )
    for line in lines:
        print(line)
    return code


def cmd_pictures(args: argparse.Namespace) -> int:
    from harness.doc_pictures import draw_all
    from harness.docs_pages import ROOT, require_checkout

    if not args.out:
        require_checkout(ROOT)
    for path in draw_all(Path(args.out) if args.out else None, compare_dir=Path(args.compare)):
        print(f"wrote {path}")
    return 0


def add_commands(sub) -> None:
    p = sub.add_parser("docs", help="rewrite the generated documentation pages (a checkout's docs/)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="list the stale pages and exit 1; write nothing")
    p.add_argument("--root", default=None, help="the checkout whose pages to write (default: this one)")
    mode.add_argument(
        "--figures",
        metavar="DIR",
        help="first copy a figures run's claims.json, fit.json and figures into docs/paper/",
    )
    p.set_defaults(func=cmd_docs)
    p = sub.add_parser("pictures", help="draw the documentation's pictures into a checkout's docs/img/")
    p.add_argument("--out", default=None, help="output folder (default docs/img/ of the checkout)")
    p.add_argument(
        "--compare", default="results/compare", help="a compare run's folder (its showcase figure is copied)"
    )
    p.set_defaults(func=cmd_pictures)


__all__ = ["add_commands"]
