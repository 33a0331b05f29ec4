"""``dlc bench``: loop-speed benchmark (same as ``python -m dlc.bench``)."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    from dlc import bench

    p = subparsers.add_parser("bench", help="steps/s of bare JSBSim and of the Python loop, and their ratio",
                              description=bench.__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    bench.add_arguments(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from dlc import bench

    return bench.run_cli(args)
