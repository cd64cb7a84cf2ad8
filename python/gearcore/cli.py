"""Command line: ``gearcore demo --out DIR`` (``python -m gearcore ...``)."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="gearcore", description="Gear-train vibration simulation.")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="simulate the demo driveline; write PNG, CSV and a summary")
    demo.add_argument("--out", default="out/demo", help="output folder (default: out/demo)")
    args = parser.parse_args(argv)

    if args.command == "demo":
        from gearcore.demo import run_demo

        try:
            summary = run_demo(args.out)
        except (ValueError, OSError) as exc:
            print(f"gearcore: error: {exc}", file=sys.stderr)
            return 2
        freqs = ", ".join(f"{f:.2f}" for f in summary["natural_frequencies_hz"])
        print(f"wrote {args.out}/demo.csv, demo.png, demo.md (natural frequencies {freqs} Hz)")
    return 0
