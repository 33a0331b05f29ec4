"""``dlc robustness``: the robustness campaign of issue 9 (laws at their nominal design).

The campaign is :mod:`dlc.study.robustness` (cases, runner, table); this command parses,
calls and prints. Results (resumable) in ``<out>/results.csv``; the table in
``<out>/robustness.{md,json,csv}`` and ``robustness.png``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from dlc.commands import WORKERS, int_option, output_folder


def register(subparsers) -> None:
    from dlc.study import robustness

    p = subparsers.add_parser("robustness", help="robustness campaign: parameters, off-design, air, surface faults",
                              description=__doc__ + "\n" + robustness.__doc__.split("\n\n", 1)[1],
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="six stuck surfaces, one floating, severe turbulence; one seed")
    p.add_argument("--json", action="store_true", help="print the table as one JSON object")
    p.add_argument("--workers", type=WORKERS, default=None, help="local worker processes (default: number of CPUs; 0 = in this process)")
    p.add_argument("--scheduler", metavar="ADDR", default=None, help="Dask scheduler address (tcp://host:8786) instead of local workers")
    p.add_argument("--seeds", type=int_option("--seeds", 1, 1000), default=None, metavar="N", help="seeds 1 … N (default 12; --quick 1)")
    p.add_argument("--out", metavar="DIR", default="out/robustness", help="output folder (default out/robustness; resumable)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args) -> int:
    from dlc.study.robustness import markdown, run_campaign

    try:
        if args.scheduler is not None:  # before anything is written
            from dlc.study.runner import probe_scheduler

            probe_scheduler(args.scheduler)
        out = output_folder(args.out, "--out")  # "" is refused here (not turned into "/quick")
        if args.quick:
            out = output_folder(out / "quick", "--out")
        workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
        table = run_campaign(out, quick=args.quick, workers=workers, scheduler=args.scheduler,
                             seeds=range(1, args.seeds + 1) if args.seeds else None,
                             progress=not args.no_progress and not args.json)
    except ValueError as exc:
        print(f"dlc robustness: error: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:
        print(f"dlc robustness: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(table))
    else:
        print(markdown(table), end="")
        print(f"wrote {out}/robustness.md, .json, .csv, .png")
    return 0
