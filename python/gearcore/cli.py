"""Command line: ``gearcore demo --out DIR`` (``python -m gearcore ...``)."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="gearcore", description="Gear-train vibration simulation.")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="simulate the idle-rattle benchmark cases; write PNG, CSV, Markdown")
    demo.add_argument("--out", default="out/demo", help="output folder (default: out/demo)")
    args = parser.parse_args(argv)

    if args.command == "demo":
        from gearcore.demo import run_demo

        try:
            rows = run_demo(args.out)
        except (ValueError, OSError) as exc:
            print(f"gearcore: error: {exc}", file=sys.stderr)
            return 2
        ri = ", ".join(f"{case} RI {r['rattle_index']:.3g}" for case, r in rows.items())
        print(f"wrote {args.out}/rattle.png, rattle.md, rattle_R1.csv, rattle_R2.csv ({ri})")
    return 0
