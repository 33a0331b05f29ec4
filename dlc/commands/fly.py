"""``dlc fly``: a scripted approach, plotted and written as CSV.

The script (:class:`ApproachScript`, all times from the trim):

1. trim in level flight at 600 m, 95 m/s (canard 0, gear down by default);
2. ``level_s`` (5 s) of level flight, stick neutral;
3. glide-slope capture: the flight-path reference ramps from 0 to the glide
   slope (−3°) in ``capture_s`` (4 s) and is held;
4. flare: below ``flare_agl_m`` (15 m above the runway) the reference
   becomes ``flare_gamma_deg`` (−1°);
5. the run ends at touchdown (weight on the main wheels; with the gear up
   the first ground contact of a structural point — tail, wing tip, nose —
   or the c.g. at ``0.5`` m above the runway), when α leaves the aerodata
   range −10 … 30° (status "departed"), or after ``--duration-s``.

Who holds the stick: with a DLC law (any law of the registry other than
``conventional``; the laws use the thesis' delta stick mode, full forward =
Δγ −3°), the pilot puts the stick at γ_ref/3° (open loop: full forward
during the glide, a third of it in the flare). With the conventional law
(pitch-rate command) a simple pilot closes the γ loop:
``stick = 0.035/deg·(γ_ref − γ) − 0.02/(deg/s)·q``, clipped to [−1, 1].
The pilot also holds the trim speed with the throttle (like ADMIRE's speed
hold, FCS.md §2.7): ``throttle = throttle_trim + 0.05/(m/s)·(V_trim − V)``,
clipped to [0, 1]; a law that commands the throttle overrides it.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from dlc import properties as P
from dlc.commands import add_mpc_options, output_folder
from dlc.commands.steps import parse_horizon
from dlc.laws.base import Measurement, PilotInput

_R2D = 180.0 / math.pi

#: the run stops (status "departed") when alpha leaves the aerodata's range [rad]
ALPHA_ENVELOPE_RAD = (math.radians(-10.0), math.radians(30.0))

#: law names that may appear in the registry once their modules exist
EXPECTED_LAWS = ("conventional", "lq", "mpc", "fastmpc")


@dataclass(frozen=True)
class ApproachScript:
    """The scripted approach of ``dlc fly``.

    Attributes
    ----------
    altitude_m : trim altitude [m] (runway at 0 m)
    speed_mps : trim true airspeed [m/s]
    gear_down : gear extended
    level_s : level flight before the capture [s]
    capture_s : duration of the γ ramp to the glide slope [s]
    glide_deg : glide-slope flight-path angle [deg]
    flare_agl_m : height above the runway where the flare starts [m]
    flare_gamma_deg : flight-path reference in the flare [deg]
    """

    altitude_m: float = 600.0
    speed_mps: float = 95.0
    gear_down: bool = True
    level_s: float = 5.0
    capture_s: float = 4.0
    glide_deg: float = -3.0
    flare_agl_m: float = 15.0
    flare_gamma_deg: float = -1.0

    def gamma_ref_deg(self, t_s: float, agl_m: float) -> float:
        """The flight-path reference [deg] at time ``t_s`` and height ``agl_m``."""
        if t_s < self.level_s:
            return 0.0
        if agl_m < self.flare_agl_m:
            return self.flare_gamma_deg
        return self.glide_deg * min(1.0, (t_s - self.level_s) / self.capture_s)


class ScriptedPilot:
    """The stick of the approach script (see the module docstring).

    ``dlc_law`` : True for a γ-command (delta-mode) DLC law, False for the
    conventional pitch-rate law.
    """

    def __init__(self, script: ApproachScript, dlc_law: bool, t0_s: float = 0.0, throttle_trim: float = 0.1,
                 k_gamma_per_deg: float = 0.035, k_q_per_dps: float = 0.02, delta_full_deg: float = 3.0,
                 k_speed_per_mps: float = 0.05):
        self.script = script
        self.dlc_law = dlc_law
        self.t0_s = t0_s
        self.k_gamma = k_gamma_per_deg
        self.k_q = k_q_per_dps
        self.delta_full_deg = delta_full_deg
        self.throttle_trim = throttle_trim
        self.k_speed = k_speed_per_mps

    def __call__(self, meas: Measurement) -> PilotInput:
        gref = self.script.gamma_ref_deg(meas.t_s - self.t0_s, meas.altitude_agl_m)
        if self.dlc_law:
            stick = gref / self.delta_full_deg
        else:
            stick = self.k_gamma * (gref - meas.gamma_rad * _R2D) - self.k_q * meas.q_radps * _R2D
        thr = self.throttle_trim + self.k_speed * (self.script.speed_mps - meas.speed_mps)
        return PilotInput(pitch_stick=max(-1.0, min(1.0, stick)), throttle_lever=max(0.0, min(1.0, thr)))


def register(subparsers) -> None:
    p = subparsers.add_parser("fly", help="fly the scripted approach; write approach.png and approach.csv",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--law", default="lq",
                   help="control law (default lq): lq, mpc, mpc-osqp, or conventional (the JSBSim FCS)")
    p.add_argument("--out", default="dlc-out", help="output folder (default ./dlc-out)")
    p.add_argument("--duration-s", type=float, default=200.0, help="longest run time after the trim [s] (default 200; touchdown ends it earlier)")
    p.add_argument("--surfaces", choices=("canard0", "blend"), default="canard0", help="trim surface relation")
    p.add_argument("--gear-up", action="store_true", help="fly the approach with the gear up")
    p.add_argument("--flightgear-port", type=int, default=None, help="send FlightGear native UDP output to localhost:PORT")
    p.add_argument("--no-plot", action="store_true", help="skip approach.png")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--horizon", type=parse_horizon, metavar="N", help="MPC prediction horizon N (2 … 30; default 5)")
    add_mpc_options(p)
    p.set_defaults(func=run)


def _resolve_law(name: str):
    """(factory or None, name flown, warning or None)."""
    from dlc.laws import registry

    names = registry.law_names()
    if name in names:
        return registry.get_law(name), name, None
    if name == "conventional":
        return None, "conventional", None
    if name in EXPECTED_LAWS:
        return None, "conventional", f"law {name!r} is not available yet (registered: {', '.join(names) or 'none'}); flying the conventional law"
    raise ValueError(f"unknown law {name!r}; choose from: {', '.join(sorted(set(names) | {'conventional'}))}")


def summarize(rec, trim, law: str, touchdown_agl_m: float = 0.5, contact_last: bool = False) -> dict:
    """The summary of an approach record (floats in SI units / degrees).

    ``contact_last``: the run stopped at a ground contact of the structure
    (gear up); its last sample is then a touchdown too."""
    t = rec["t_s"]
    dtheta = (rec["theta_rad"] - trim.theta_rad) * _R2D
    wow = rec["weight_on_wheels"]
    agl = rec["altitude_agl_m"]
    td_idx = None
    touched = wow | (agl <= touchdown_agl_m)
    if contact_last and len(touched):
        touched = touched.copy()
        touched[-1] = True
    hit = np.nonzero(touched)[0]
    if len(hit):
        td_idx = int(hit[0])
    alpha = rec["alpha_rad"]
    out_idx = np.nonzero((alpha < ALPHA_ENVELOPE_RAD[0]) | (alpha > ALPHA_ENVELOPE_RAD[1]))[0]
    departed = None
    if len(out_idx) and (td_idx is None or out_idx[0] <= td_idx):
        i = int(out_idx[0])
        departed = {"t_s": float(t[i] - t[0]), "alpha_deg": float(alpha[i] * _R2D),
                    "reason": "alpha outside the aerodata range -10 ... 30 deg"}
        td_idx = None
    touchdown = None
    if td_idx is not None:
        touchdown = {
            "t_s": float(t[td_idx] - t[0]),
            "sink_rate_mps": float(-rec["vertical_speed_mps"][td_idx]),
            "north_m": float(rec["north_m"][td_idx]),
            "east_m": float(rec["east_m"][td_idx]),
            "speed_mps": float(rec["speed_mps"][td_idx]),
            "theta_deg": float(rec["theta_rad"][td_idx] * _R2D),
        }
    return {
        "law": law,
        "status": "departed" if departed else ("touchdown" if touchdown else "airborne"),
        "departed": departed,
        "duration_s": float(t[-1] - t[0] + (t[1] - t[0] if len(t) > 1 else 0.0)),
        "final_altitude_m": float(rec["altitude_m"][-1]),
        "final_altitude_agl_m": float(agl[-1]),
        "final_gamma_deg": float(rec["gamma_rad"][-1] * _R2D),
        "final_speed_mps": float(rec["speed_mps"][-1]),
        "max_abs_dtheta_deg": float(np.max(np.abs(dtheta))),
        "max_alpha_deg": float(np.max(rec["alpha_rad"]) * _R2D),
        "touchdown": touchdown,
        "trim": {"alpha_deg": trim.alpha_rad * _R2D, "canard_deg": trim.canard_rad * _R2D,
                 "elevator_deg": trim.elevator_rad * _R2D, "throttle_norm": trim.throttle_norm,
                 "thrust_n": trim.thrust_n, "surfaces": trim.surfaces},
    }


def fly(law: str = "conventional", duration_s: float = 200.0, out=None, surfaces: str = "canard0",
        script: ApproachScript = ApproachScript(), flightgear_port=None, plot: bool = True, args=None):
    """Trim, fly the script, write ``approach.csv``/``approach.png`` into ``out``; return (summary, record)."""
    from dlc.sim import InitialConditions, Simulator

    if not (math.isfinite(duration_s) and 0 < duration_s <= 3600):
        raise ValueError(f"--duration-s must be in (0, 3600] s, got {duration_s}")
    factory, flown, warning = _resolve_law(law)
    if out is not None:  # before the flight, so that a bad folder fails at once
        out = output_folder(out, "--out")
    sim = Simulator(flightgear_port=flightgear_port)
    ic = InitialConditions(altitude_m=script.altitude_m, speed_mps=script.speed_mps, gamma_deg=0.0,
                           gear_down=script.gear_down, mass_case="nominal")
    trim = sim.trim(ic, surfaces=surfaces)
    laws = list(factory(sim, trim, args)) if factory is not None else []
    sim.set_laws(laws)
    dlc_law = flown != "conventional" and bool(laws)
    sim.set_pilot(ScriptedPilot(script, dlc_law=dlc_law, t0_s=sim.time_s, throttle_trim=trim.throttle_norm),
                  use_throttle=True)
    touchdown_agl = 0.5
    # gear up: the belly, tail or a wing tip meets the runway before the c.g. is down to 0.5 m
    structure = tuple(p for p in P.STRUCTURE_WOW if sim.has(p)) if not script.gear_down else ()
    contact = []

    def stop(m: Measurement) -> bool:
        if structure and any(sim.read(p) > 0.5 for p in structure):
            contact.append(m.t_s)
            return True
        return (m.weight_on_wheels or (not script.gear_down and m.altitude_agl_m <= touchdown_agl)
                or not ALPHA_ENVELOPE_RAD[0] <= m.alpha_rad <= ALPHA_ENVELOPE_RAD[1])

    rec = sim.run(duration_s, stop=stop)
    summary = summarize(rec, trim, flown, touchdown_agl, contact_last=bool(contact))
    if warning:
        summary["warning"] = warning
    summary["law_requested"] = law
    summary["script"] = asdict(script)
    if out is not None:
        rec.to_csv(out / "approach.csv")
        summary["csv"] = str(out / "approach.csv")
        if plot:
            from dlc.analysis.plots import plot_approach

            plot_approach(rec, out / "approach.png", title=f"dlc fly --law {flown}")
            summary["png"] = str(out / "approach.png")
    sim.close()
    return summary, rec


def _human(s: dict) -> str:
    lines = [f"dlc fly: law {s['law']}" + (f" (requested {s['law_requested']})" if s["law_requested"] != s["law"] else "")]
    tr = s["trim"]
    lines.append(f"  trim ({tr['surfaces']}): alpha {tr['alpha_deg']:.2f} deg, canard {tr['canard_deg']:.2f} deg, "
                 f"elevons {tr['elevator_deg']:.2f} deg, throttle {tr['throttle_norm']:.3f}, thrust {tr['thrust_n'] / 1000:.1f} kN")
    lines.append(f"  flown {s['duration_s']:.1f} s; final altitude {s['final_altitude_m']:.1f} m "
                 f"(AGL {s['final_altitude_agl_m']:.1f} m), gamma {s['final_gamma_deg']:.2f} deg, speed {s['final_speed_mps']:.1f} m/s")
    lines.append(f"  max |theta - theta_trim| {s['max_abs_dtheta_deg']:.2f} deg, max alpha {s['max_alpha_deg']:.2f} deg")
    td = s["touchdown"]
    if s["departed"]:
        d = s["departed"]
        lines.append(f"  DEPARTED at {d['t_s']:.1f} s: alpha {d['alpha_deg']:.1f} deg ({d['reason']})")
    elif td:
        lines.append(f"  touchdown at {td['t_s']:.1f} s, {td['north_m']:.0f} m north, sink rate {td['sink_rate_mps']:.2f} m/s")
    else:
        lines.append("  no touchdown")
    for k in ("csv", "png"):
        if k in s:
            lines.append(f"  wrote {s[k]}")
    if "warning" in s:
        lines.append(f"  warning: {s['warning']}")
    return "\n".join(lines)


def run(args) -> int:
    try:
        summary, _ = fly(law=args.law, duration_s=args.duration_s, out=args.out, surfaces=args.surfaces,
                         script=ApproachScript(gear_down=not args.gear_up), flightgear_port=args.flightgear_port,
                         plot=not args.no_plot, args=args)
    except ValueError as exc:
        print(f"dlc fly: error: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:  # dlc.trim.TrimError, dlc.sim.CommandError, dlc.sim.SimulationError
        print(f"dlc fly: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(summary))
    else:
        print(_human(summary))
    return 0
