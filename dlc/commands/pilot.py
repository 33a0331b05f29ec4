"""``dlc pilot``: fly the approach yourself, in real time, with a chosen law (docs/flightgear.md).

``dlc pilot [SCENARIO] [--law lq|mpc|conventional] [--input keyboard|joystick]
[--input-config FILE.toml] [--flightgear-port P] [--realtime F] [--seed N] [--out DIR] [--json]``

The run is scored like a study run and appended to ``<out>/<scenario>/piloted.csv``
(the study's columns, law ``<law>-piloted``). Exit status 0 when it finished "ok",
1 otherwise, 2 for bad arguments or no input device.
"""

from __future__ import annotations

import json
import sys


def register(subparsers) -> None:
    p = subparsers.add_parser("pilot", help="fly the approach yourself (keyboard or joystick), scored like a study run",
                              description=__doc__)
    p.add_argument("scenario", nargs="?", default="landing_essp09", help="landing scenario (default landing_essp09)")
    p.add_argument("--law", default="lq", help="law set: lq, mpc, mpc-osqp or conventional (default lq)")
    p.add_argument("--input", choices=("keyboard", "joystick"), default="keyboard", help="inceptors (default keyboard)")
    p.add_argument("--input-config", default=None, metavar="FILE.toml", help="axis mapping, dead bands, key steps")
    p.add_argument("--flightgear-port", type=int, default=None, help="stream to FlightGear on localhost:PORT")
    p.add_argument("--realtime", type=float, default=1.0, metavar="FACTOR", help="real-time factor (default 1)")
    p.add_argument("--seed", type=int, default=1, help="disturbance seed (default 1)")
    p.add_argument("--out", default="out/study", help="results folder (default out/study, as dlc study)")
    p.add_argument("--json", action="store_true", help="print the row as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from dlc.commands import check_law, output_folder
    from dlc.experiments.piloted import append_row, fly_piloted
    from dlc.pilot.inputs import JoystickInput, load_input_config
    from dlc.realtime import Pacer
    from dlc.study.scenario import load_scenario

    try:
        check_law(args.law)
        sc = load_scenario(args.scenario)
        cfg = load_input_config(args.input_config)
        pacer = Pacer(args.realtime)
        if not 0 <= args.seed <= 2**32 - 1:
            raise ValueError(f"--seed must be in 0 … 4294967295, got {args.seed}")
        if str(args.out).strip() == "":  # the folder itself is checked once the inceptors are open
            raise ValueError("--out: empty path; give a folder (e.g. --out out/study)")
        if args.flightgear_port is not None:
            from dlc.flightgear import fgfs_command_line
            from dlc.study.runway import RunwayGeometry

            print("FlightGear: " + fgfs_command_line(RunwayGeometry.from_scenario(sc), args.flightgear_port),
                  file=sys.stderr)
        if args.input == "joystick":
            src = JoystickInput(cfg)
            status = lambda text: print("\r" + text + "\x1b[K", end="", file=sys.stderr, flush=True)  # noqa: E731
        else:
            from dlc.pilot.keyboard import KeyboardInput

            src = KeyboardInput(cfg)
            status = src.status
    except (ValueError, RuntimeError, FileNotFoundError) as exc:
        print(f"dlc pilot: error: {exc}", file=sys.stderr)
        return 2
    try:  # before the flight: a bad --out must not cost the pilot an approach
        output_folder(args.out, "--out")
    except ValueError as exc:
        src.close()
        print(f"dlc pilot: error: {exc}", file=sys.stderr)
        return 2
    try:
        row = fly_piloted(sc, args.law, src, seed=args.seed, pacer=pacer, flightgear_port=args.flightgear_port,
                          status=status)
    finally:
        src.close()
    path = append_row(args.out, sc, row)
    rt = pacer.summary()
    out = {k: v for k, v in row.items() if not k.startswith("_")}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"dlc pilot: {out['law']} {out['status']} {out['reason']}".rstrip())
        if out.get("touchdown"):
            print(f"  touchdown {out['touchdown_along_m']:+.1f} m past the aim point, {out['touchdown_across_m']:+.1f} m "
                  f"right, sink {out['sink_rate_mps']:.2f} m/s, on runway {bool(out['on_runway'])}")
        print(f"  real time ×{rt['factor']:g}: {rt['overruns']} of {rt['frames']} frames overran")
        print(f"  appended to {path}")
    return 0 if out["status"] == "ok" else 1
