"""``dlc fly``: a scripted approach, plotted and written as CSV.

The script, its pilot and the summary are :mod:`dlc.experiments.approach`
(see there for the script); this command parses, calls and prints.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from dlc.commands import add_law_options, add_sensor_options, check_law_options, law_config, output_folder, sensor_name
from dlc.experiments.approach import ApproachScript, fly
from dlc.record import check_record_format, record_step


def _approach_doc() -> str:
    from dlc.experiments import approach

    return __doc__ + "\n" + approach.__doc__.split("\n\n", 1)[1]


def register(subparsers) -> None:
    p = subparsers.add_parser("fly", help="fly the scripted approach; write approach.png and approach.csv",
                              description=_approach_doc(), formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="dlc-out", help="output folder (default ./dlc-out)")
    p.add_argument("--duration-s", type=float, default=200.0, help="longest run time after the trim [s] (default 200; touchdown ends it earlier)")
    p.add_argument("--surfaces", choices=("canard0", "blend"), default="canard0", help="trim surface relation")
    p.add_argument("--gear-up", action="store_true", help="fly the approach with the gear up (a ground contact is then a crash: exit 1)")
    p.add_argument("--flightgear-port", type=int, default=None, help="send FlightGear native UDP output to localhost:PORT")
    p.add_argument("--flightgear", action="store_true",
                   help="watch in FlightGear: fly at the default real runway (ESSP 09), stream to "
                        "--flightgear-port (default 5550), pace in real time; prints the fgfs command")
    p.add_argument("--realtime", type=float, nargs="?", const=1.0, default=None, metavar="FACTOR",
                   help="pace against the wall clock (1 = real time, the default FACTOR); the record is unchanged")
    p.add_argument("--no-plot", action="store_true", help="skip approach.png")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--fault", action="append", default=[], metavar="SURFACE:KIND:TIME_S[:ANGLE_DEG]",
                   help="inject a surface fault (repeatable), e.g. elevon-left-inner:stuck:20 or canard-left:stuck-at:30:5 "
                        "(kinds stuck, stuck-at, floating, runaway; time from the start)")
    p.add_argument("--record-hz", type=float, default=120.0,
                   help="rows per second written to the record file, dividing 120 (default 120: every step)")
    p.add_argument("--record-format", choices=("csv", "npz", "parquet"), default="csv",
                   help="record file: csv (readable, default), npz (float32) or parquet (float32, needs pyarrow)")
    p.add_argument("--pilot-invalid", choices=("hold", "error"), default="hold",
                   help="a non-finite pilot input: hold the last valid value (a warning, counted in "
                        "pilot_invalid_count; default) or stop with an error (exit 1)")
    add_law_options(p, default="lq")
    add_sensor_options(p)
    p.add_argument("--seed", type=int, default=1, help="seed of the sensors' noise (default 1)")
    p.set_defaults(func=run)


def _human(s: dict) -> str:
    lines = [f"dlc fly: law {s['law']}" + (f" (requested {s['law_requested']})" if s["law_requested"] != s["law"] else "")
             + f", sensors {s.get('sensors', 'truth')}"]
    tr = s["trim"]
    lines.append(f"  trim ({tr['surfaces']}): alpha {tr['alpha_deg']:.2f} deg, canard {tr['canard_deg']:.2f} deg, "
                 f"elevons {tr['elevator_deg']:.2f} deg, throttle {tr['throttle_norm']:.3f}, thrust {tr['thrust_n'] / 1000:.1f} kN")
    lines.append(f"  flown {s['duration_s']:.1f} s; final altitude {s['final_altitude_m']:.1f} m "
                 f"(AGL {s['final_altitude_agl_m']:.1f} m), gamma {s['final_gamma_deg']:.2f} deg, speed {s['final_speed_mps']:.1f} m/s")
    lines.append(f"  max |theta - theta_trim| {s['max_abs_dtheta_deg']:.2f} deg, max alpha {s['max_alpha_deg']:.2f} deg")
    if "canard_rate_rms_dps" in s:
        lines.append(f"  surface rate RMS: canard {s['canard_rate_rms_dps']:.2f} deg/s, elevator "
                     f"{s['elevator_rate_rms_dps']:.2f} deg/s")
    td = s["touchdown"]
    if s["departed"]:
        d = s["departed"]
        lines.append(f"  DEPARTED at {d['t_s']:.1f} s: alpha {d['alpha_deg']:.1f} deg ({d['reason']})")
    elif td:
        lines.append(f"  touchdown at {td['t_s']:.1f} s, {td['north_m']:.0f} m north, sink rate {td['sink_rate_mps']:.2f} m/s")
    else:
        lines.append("  no touchdown")
    if "realtime" in s:
        rt = s["realtime"]
        lines.append(f"  real time ×{rt['factor']:g}: {rt['frames']} frames, {rt['overruns']} overran "
                     f"(max lag {rt['max_lag_s'] * 1000:.0f} ms)")
    if td and "along_m" in td:
        rw = s["runway"]
        lines.append(f"  at {rw['airport']} {rw['runway_id']}: touchdown {td['along_m']:+.0f} m past the aim point, "
                     f"{td['across_m']:+.1f} m right ({td['latitude_deg']:.5f}° N, {td['longitude_deg']:.5f}° E)")
    if "record" in s:
        r = s["record"]
        lines.append(f"  wrote {r['path']} ({r['format']}, {r['rows']} rows x {r['columns']} columns at "
                     f"{r['record_hz']:g} Hz, {r['bytes']} bytes)")
    if "png" in s:
        lines.append(f"  wrote {s['png']}")
    if s.get("pilot_invalid_count"):
        lines.append(f"  warning: {s['pilot_invalid_count']} non-finite pilot inputs held at the last valid value")
    if s.get("outcome_reason"):
        lines.append(f"  exit 1: {s['outcome_reason']}")
    for e in s.get("surfaces", {}).get("events", []):
        lines.append(f"  SURFACE {e['action'].upper()} at {e['t_s']:.2f} s: {e['surface'] or '-'} {e['kind']} ({e['reason']})")
    if s.get("surfaces", {}).get("false_alarms"):
        lines.append(f"  monitor false alarms: {s['surfaces']['false_alarms']}")
    if "warning" in s:
        lines.append(f"  warning: {s['warning']}")
    return "\n".join(lines)


def _view_options(args) -> dict:
    """--flightgear / --realtime / --flightgear-port → port, airfield, pacer and the fgfs command
    (``fgfs``, None without ``--flightgear``); ValueError for a bad port or factor (nothing printed)."""
    from dlc.flightgear import DEFAULT_PORT, fgfs_command_line
    from dlc.realtime import Pacer
    from dlc.study.runway import DEFAULT_AIRFIELD

    port, airfield, factor, fgfs = args.flightgear_port, None, args.realtime, None
    if args.flightgear:
        port = DEFAULT_PORT if port is None else port
        airfield = DEFAULT_AIRFIELD
        factor = 1.0 if factor is None else factor
        fgfs = fgfs_command_line(airfield, port)
    pacer = None if factor is None else Pacer(factor)
    return {"port": port, "airfield": airfield, "pacer": pacer, "fgfs": fgfs}


def _fault(text: str):
    from dlc.faults import Fault

    parts = text.split(":")
    if not 3 <= len(parts) <= 4:
        raise ValueError(f"--fault {text!r}: expected SURFACE:KIND:TIME_S[:ANGLE_DEG]")
    try:
        t = float(parts[2])
        angle = float(parts[3]) if len(parts) == 4 else None
    except ValueError:
        raise ValueError(f"--fault {text!r}: TIME_S and ANGLE_DEG must be numbers") from None
    try:
        return Fault(parts[0], parts[1], time_s=t, angle_deg=angle)
    except ValueError as exc:
        raise ValueError(f"--fault {text!r}: {exc}") from None


def departure(summary: dict, gear_down: bool = True) -> str | None:
    """Why a flight counts as departed (exit status 1), or None: the summary's status
    "departed" (α outside the aerodata range), a ground contact with the gear up
    (structure on the runway), or a non-finite final state."""
    if summary.get("status") == "departed" or summary.get("departed"):
        d = summary.get("departed") or {}
        return f"departed: {d.get('reason', 'alpha out of range')}"
    if not gear_down and summary.get("touchdown"):
        return "ground contact with the gear up (structural contact)"
    finals = [summary.get(k) for k in ("final_altitude_m", "final_gamma_deg", "final_speed_mps")]
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in finals):
        return "non-finite final state"
    return None


def run(args) -> int:
    """Exit status: 0 touchdown or normal flight, 1 departed / law or simulation error, 2 bad input."""
    check_law_options(args.law, args)  # every input checked before anything is created or flown
    config = law_config(args.law, args)
    if not (math.isfinite(args.duration_s) and 0 < args.duration_s <= 3600):
        raise ValueError(f"--duration-s must be in (0, 3600] s, got {args.duration_s}")
    if not 0 <= args.seed <= 2**32 - 1:
        raise ValueError(f"--seed must be in 0 … 4294967295, got {args.seed}")
    if args.flightgear_port is not None and not 1024 <= args.flightgear_port <= 65535:
        raise ValueError(f"--flightgear-port must be an integer in [1024, 65535], got {args.flightgear_port}")
    record_step(args.record_hz, "--record-hz")
    check_record_format(args.record_format)
    faults = [_fault(x) for x in args.fault]
    if len({f.surface for f in faults}) < len(faults):
        raise ValueError("--fault: more than one fault for one surface (one --fault per surface)")
    view = _view_options(args)  # --realtime, --flightgear
    out = output_folder(args.out, "--out")  # before the flight, so that a bad folder fails at once
    if view["fgfs"]:
        print("dlc fly: start FlightGear first (docs/flightgear.md), then this flight streams to it:\n  "
              + view["fgfs"], file=sys.stderr, flush=True)
    try:
        summary, _ = fly(law=args.law, faults=faults, duration_s=args.duration_s, out=out, surfaces=args.surfaces,
                         script=ApproachScript(gear_down=not args.gear_up), flightgear_port=view["port"],
                         plot=not args.no_plot, config=config, sensors=sensor_name(args), seed=args.seed,
                         pilot_invalid=args.pilot_invalid, record_hz=args.record_hz,
                         record_format=args.record_format, airfield=view["airfield"], pacer=view["pacer"])
    except RuntimeError as exc:  # dlc.trim.TrimError, dlc.sim.CommandError, PilotInputError, SimulationError
        print(f"dlc fly: error: {type(exc).__name__}: {' '.join(str(exc).split())}", file=sys.stderr)
        return 1
    why = departure(summary, gear_down=not args.gear_up)
    summary["outcome_reason"] = why
    if args.json:
        print(json.dumps(summary))
    else:
        print(_human(summary))
    return 1 if why else 0
