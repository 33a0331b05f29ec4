"""``dlc margins``: stability margins of the LQ DLC law (thesis §3.1.1, §5).

Designs the LQ law (default :class:`dlc.laws.lq.LQConfig`) from our
linearisation of the aircraft at 600 m / 95 m/s (canard-0 trim), closes the
loop with the first-order actuators (0.05 s) and breaks it at the plant
input: multiloop symmetric disk margins (python-control ``disk_margins``,
skew 0, Slycot's μ bound) and loop-at-a-time classical margins per input
channel (``stability_margins``, the other channel closed), see
:mod:`dlc.analysis.margins`, printed beside the thesis' ±5.35 dB / 33.26°.
``--plot DIR`` writes Nyquist plots per channel.

``--sensors SET`` (default typical): the law is designed for that sensor set
(:class:`dlc.laws.lq.LQConfig` ``sensors``: the sensed weights) and the loop
gets the set's INS delay (lag + half a sample period,
:func:`dlc.sensors.channel_specs` ``delay_s`` of θ, q and the INS velocities the
α over the ground and γ come from) as a Padé delay, plus the 120 Hz loop's
sample-hold (half a step). The law's rate-aided filters
(:class:`dlc.laws.estimation.InertialEstimator`) are complementary: on signals
that agree (θ and q of the same INS, with the same delay) their output is the
delayed θ itself, so in the linear loop they add no dynamics beyond that delay;
the wind-α filter acts on α_w, which is zero in the linear (still-air) loop.
``--sensors ideal`` gives the margins without sensors (today's numbers).

For comparison the JSON has ``sampled_loop``: the margin of the 120 Hz sampled-data loop with
the sensor's discrete lag and hold as the simulator runs them
(:func:`dlc.analysis.margins.sampled_loop_margins`; the 22.5 ms above counts the loop's half
step inside the 60 Hz hold a second time and the lag as 10 ms where its discrete form has 6.4 ms,
docs/sensors.md "Measured").
"""

from __future__ import annotations

import json
import math
import sys


def register(subparsers) -> None:
    p = subparsers.add_parser("margins", help="disk and loop-at-a-time margins of the LQ law (linear model with actuators)",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true", help="print the margins as JSON")
    p.add_argument("--plot", metavar="DIR", help="write Nyquist plots per input channel to DIR")
    p.add_argument("--delay-s", type=float, default=0.0,
                   help="extra input delay in the loop [s] (1st-order Padé), e.g. 0.0042 for the 120 Hz sample-hold")
    p.add_argument("--reference-model", action="store_true",
                   help="use the BUILDUP §12 reference A, B instead of linearising the aircraft")
    from dlc.commands import add_sensor_options

    add_sensor_options(p)
    p.set_defaults(func=run)


def reference_model():
    """BUILDUP §12 canard-0 short-period model (docs/api-contract.md)."""
    from dlc.reference_model import buildup_model

    return buildup_model()


def aircraft_model():
    """Our linearisation at the approach trim (600 m, 95 m/s, canard 0, gear up)."""
    from dlc.experiments.steps import design_model

    return design_model()[0]


def _f(v, nd=2):
    return "inf" if isinstance(v, float) and math.isinf(v) else (f"{v:.{nd}f}" if isinstance(v, (int, float)) else str(v))


def format_report(rep) -> str:
    from dlc.analysis import margins as M

    lines = [
        "LQ DLC law, loop broken at the plant input, actuators 1/(0.05 s + 1), saturations omitted",
        "(loop-at-a-time GM < 0 dB: the loop goes unstable when its gain drops by that much)",
        f"{'':<34}{'ours':>10}{'thesis':>10}{'goal':>8}",
        f"{'multiloop disk gain margin [dB]':<34}{'±' + _f(rep.disk_gain_margin_db):>10}"
        f"{'±' + _f(M.THESIS_DISK_GAIN_MARGIN_DB):>10}{'±' + _f(M.GOAL_DISK_GAIN_MARGIN_DB, 1):>8}",
        f"{'multiloop disk phase margin [deg]':<34}{_f(rep.disk_phase_margin_deg):>10}"
        f"{_f(M.THESIS_DISK_PHASE_MARGIN_DEG):>10}{_f(M.GOAL_DISK_PHASE_MARGIN_DEG, 1):>8}",
        f"(worst at {rep.disk_omega_radps:.2f} rad/s; {rep.method})",
        "loop at a time (other channel closed):",
        f"{'channel':<10}{'GM [dB]':>10}{'PM [deg]':>10}{'wc [rad/s]':>12}{'disk GM [dB]':>14}{'disk PM [deg]':>15}",
    ]
    for ch, m in rep.channels.items():
        gm = m["gain_margin_db"]
        gm_s = _f(gm)
        wc = m["gain_crossover_radps"]
        lines.append(f"{ch:<10}{gm_s:>10}{_f(m['phase_margin_deg'], 1):>10}{_f(wc) if wc else '—':>12}"
                     f"{_f(m['disk_gain_margin_db']):>14}{_f(m['disk_phase_margin_deg'], 1):>15}")
    lines.append(f"closed loop stable: {rep.closed_loop_stable}")
    return "\n".join(lines)


def run(args) -> int:
    from dlc.analysis import margins as M
    from dlc.laws.lq import LQConfig, design_lq

    if not (math.isfinite(args.delay_s) and 0.0 <= args.delay_s <= 0.2):
        print(f"dlc margins: --delay-s must be in [0, 0.2] s, got {args.delay_s}", file=sys.stderr)
        return 2
    if args.plot is not None:  # --plot "" is refused, not ignored
        from dlc.commands import output_folder

        try:
            output_folder(args.plot, "--plot")
        except ValueError as exc:
            print(f"dlc margins: {exc}", file=sys.stderr)
            return 2
    from dlc.commands import sensor_name
    from dlc.sensors import sensor_config

    sens = sensor_config(sensor_name(args))
    model = reference_model() if args.reference_model else aircraft_model()
    design = design_lq(model, LQConfig(sensors=None if sens.is_exact else sens))
    sensor_delay = M.sensor_delay_s(sens)
    rep = M.margins(design, delay_s=args.delay_s + sensor_delay)
    out = rep.to_dict()
    out["delay_s"] = args.delay_s
    out["sensors"] = sens.name
    out["sensor_delay_s"] = sensor_delay
    # the 120 Hz sample-and-hold costs about half a sample of delay: report it too
    zoh = M.margins(design, delay_s=args.delay_s + sensor_delay + 0.5 / 120.0)
    out["with_sample_hold"] = {"delay_s": args.delay_s + sensor_delay + 0.5 / 120.0,
                               "disk_gain_margin_db": zoh.disk_gain_margin_db,
                               "disk_phase_margin_deg": zoh.disk_phase_margin_deg}
    # for comparison: the 120 Hz sampled-data loop with the sensor lag and hold as the simulator runs them
    samp = M.sampled_loop_margins(design, None if sens.is_exact else sens)
    out["sampled_loop"] = {k: samp[k] for k in ("gain_margin_db", "phase_margin_deg", "omega_radps", "closed_loop_stable",
                                                "equivalent_delay_s", "lag_coefficient", "hold_steps")}
    out["model"] = "BUILDUP §12 reference" if args.reference_model else "dlc.linearize of the aircraft"
    if args.plot:
        out["nyquist_plots"] = M.nyquist_plots(design, args.plot)
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"sensors: {sens.name} (INS delay {1000 * sensor_delay:.1f} ms in the loop)")
        print(format_report(rep))
        print(f"with the 120 Hz sample-hold too, {1000 * (args.delay_s + sensor_delay + 0.5 / 120.0):.1f} ms "
              f"of delay: ±{zoh.disk_gain_margin_db:.2f} dB / {zoh.disk_phase_margin_deg:.2f} deg")
        print(f"sampled-data loop at 120 Hz (sensor lag and hold as simulated, ≈ {1000 * samp['equivalent_delay_s']:.1f} ms; "
              f"estimators as identity): ±{samp['gain_margin_db']:.2f} dB / {samp['phase_margin_deg']:.2f} deg")
        if args.plot:
            print("wrote " + ", ".join(out["nyquist_plots"]))
    return 0 if rep.closed_loop_stable else 1
