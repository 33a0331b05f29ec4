"""``dlc steps``: the thesis' step tests (Tables 5.1–5.3, figs. 5.1/5.2).

From a trimmed γ = 0 at 600 m / 95 m/s (canard-0 trim, gear up, nominal
mass), the pilot puts the stick at t = 10 s:

* ``delta_aft`` / ``delta_fwd``: delta mode, full aft (soft stop, Δγ +3°) /
  full forward (−3°) held to the end (Table 5.1);
* ``setpoint_aft`` / ``setpoint_fwd``: set-point mode, full aft / forward for
  2 s, then released (Tables 5.2, 5.3); with the default 1.5 °/s this sets
  ±3°.

Metrics (:mod:`dlc.analysis.step_metrics`) of γ − γ(10 s) against the
commanded change (±3°): τ (63 %), Tr (10–90 %), overshoot, Ts (5 %), peak
|Δθ| and surface saturation time, printed beside the thesis' numbers.

The runner is law-agnostic: any law of :mod:`dlc.laws.registry` is flown;
the stick mode reaches the factory as ``args.stick_mode`` (and ``--horizon`` as
``args.horizon``). ``--compare LAWS`` flies other laws through the same tests
and prints their columns beside the chosen law's (default for an MPC law:
``lq``, so ``dlc steps --law mpc`` gives the MPC, the LQ and the thesis side
by side); ``--out`` then draws all laws on the same axes. ``--horizons
2,5,8`` runs the MPC horizon study instead (thesis §4.2.4,
:mod:`dlc.laws.fastmpc.horizon`). Demos:
``--demo-antiwindup`` (thesis figs. 5.28/5.29, anti-windup on/off on the
nonlinear aircraft with a canard rate-saturating step and with the canard
limited to ±``--canard-limit-deg`` in the law's saturation model,
:mod:`dlc.analysis.lq_demos`; ``--linear``: the earlier demo on our linear
model) and ``--demo-feedforward`` (fig. 5.27, on the nonlinear aircraft,
a = 0 against the default, delta_fwd and delta_aft).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

from dlc.commands import add_mpc_options

#: test name -> (stick mode, stick position, hold time [s] or None = to the end)
STEP_TESTS = {
    "delta_aft": ("delta", 1.0, None),
    "delta_fwd": ("delta", -1.0, None),
    "setpoint_aft": ("setpoint", 1.0, 2.0),
    "setpoint_fwd": ("setpoint", -1.0, 2.0),
}
T_STEP_S = 10.0
DURATION_S = 35.0

#: thesis Tables 5.1–5.3 (Tr is 10–90 % by our reading; None = not given)
THESIS = {
    "lq": {
        "delta_aft": {"tau_s": 1.40, "rise_time_s": 2.00},
        "delta_fwd": {"tau_s": 1.43, "rise_time_s": 1.97},
        "setpoint_aft": {"tau_s": 1.58, "rise_time_s": 1.03, "overshoot_pct": 18.6, "settling_time_s": 4.55},
        "setpoint_fwd": {"tau_s": 1.97, "rise_time_s": 1.38, "overshoot_pct": 17.45, "settling_time_s": 4.22},
    },
    "mpc": {
        "delta_aft": {"tau_s": 1.23, "rise_time_s": 2.29},
        "delta_fwd": {"tau_s": 1.21, "rise_time_s": 2.20},
        "setpoint_aft": {"tau_s": 2.28, "rise_time_s": 2.42, "overshoot_pct": 0.0, "settling_time_s": 3.72},
        "setpoint_fwd": {"tau_s": 2.20, "rise_time_s": 2.53, "overshoot_pct": 0.0, "settling_time_s": 4.10},
    },
}
METRIC_KEYS = ("tau_s", "rise_time_s", "overshoot_pct", "settling_time_s", "max_abs_dtheta_deg", "saturation_time_s")
#: allowed MPC horizons N (thesis §4.2.4; ``MPCConfig.horizon``)
HORIZON_MIN, HORIZON_MAX = 2, 30


def parse_horizon(text) -> int:
    """One MPC horizon N from the command line; ``argparse.ArgumentTypeError``
    naming the allowed range when it is not an integer in 2 … 30."""
    try:
        n = int(str(text).strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"horizon must be an integer in {HORIZON_MIN} … {HORIZON_MAX}, got {text!r}") from None
    if not HORIZON_MIN <= n <= HORIZON_MAX:
        raise argparse.ArgumentTypeError(f"horizon N must be in {HORIZON_MIN} … {HORIZON_MAX}, got {n}")
    return n


def parse_horizons(text) -> tuple:
    """``"2,5,8"`` → ``(2, 5, 8)`` (order kept, duplicates dropped); ``argparse.ArgumentTypeError``
    for an empty list, a non-integer or an N outside 2 … 30."""
    parts = [p for p in str(text).split(",") if p.strip()]
    if not parts:
        raise argparse.ArgumentTypeError(
            f"--horizons must be comma-separated integers in {HORIZON_MIN} … {HORIZON_MAX}, got {text!r}")
    out = []
    for p in parts:
        try:
            n = parse_horizon(p)
        except argparse.ArgumentTypeError as exc:
            raise argparse.ArgumentTypeError(f"--horizons {text!r}: {exc}") from None
        if n not in out:
            out.append(n)
    return tuple(out)


def compare_laws(law: str, compare=None) -> list:
    """The laws flown beside ``law``: ``compare`` is ``None`` (default: ``["lq"]`` for an
    MPC law, none otherwise), ``"none"``, or comma-separated registry names."""
    if compare is None:
        return ["lq"] if law.startswith("mpc") else []
    names = [c.strip() for c in str(compare).split(",") if c.strip()]
    if names == ["none"]:
        return []
    return [c for c in dict.fromkeys(names) if c != law]


def commanded_change_deg(test: str, stick_config=None) -> float:
    """The Δγ [deg] that test ``test`` commands with the stick mapping ``stick_config``."""
    from dlc.pilot.stick import StickConfig, delta_gamma_deg

    cfg = stick_config or StickConfig()
    mode, stick, hold = STEP_TESTS[test]
    if mode == "delta":
        return delta_gamma_deg(stick, cfg)
    return stick * cfg.setpoint_rate_dps * hold


def _law_args(base, mode: str):
    ns = argparse.Namespace(**(vars(base) if base is not None else {}))
    ns.stick_mode = mode
    return ns


def run_step(law: str, test: str, *, law_args=None, duration_s: float = DURATION_S, t_step_s: float = T_STEP_S,
             laws_factory=None, ic=None):
    """Fly one step test on the nonlinear aircraft.

    Parameters
    ----------
    law : registry name (``"lq"``, ``"mpc"``, ...)
    test : a key of :data:`STEP_TESTS`
    law_args : argparse namespace handed to the law factory (``stick_mode`` is set here)
    duration_s : run time after the trim [s] (> ``t_step_s`` + 5)
    t_step_s : stick input time [s]
    laws_factory : optional ``factory(sim, trim, args)`` instead of the registry's
    ic : optional :class:`dlc.sim.InitialConditions` (default: the thesis' case,
        600 m, 95 m/s, γ 0, gear up, nominal mass)

    Returns
    -------
    (StepMetrics, dict of NumPy arrays with time ``t_s`` from the trim)
    """
    from dlc.analysis.step_metrics import step_metrics, with_saturation
    from dlc.laws.base import PilotInput
    from dlc.laws.base import SurfaceLimits
    from dlc.laws.registry import get_law
    from dlc.sim import InitialConditions, Simulator

    if test not in STEP_TESTS:
        raise ValueError(f"test must be one of {', '.join(STEP_TESTS)}, got {test!r}")
    if not (duration_s > t_step_s + 5.0):
        raise ValueError(f"duration_s must exceed t_step_s + 5 s = {t_step_s + 5.0}, got {duration_s}")
    mode, stick, hold = STEP_TESTS[test]
    factory = laws_factory if laws_factory is not None else get_law(law)
    sim = Simulator()
    if ic is None:
        ic = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, heading_deg=0.0, gear_down=False,
                               mass_case="nominal")
    trim = sim.trim(ic, surfaces="canard0")
    laws = list(factory(sim, trim, _law_args(law_args, mode)))
    sim.set_laws(laws)
    t0 = sim.time_s

    def pilot(meas):
        t = meas.t_s - t0
        on = t >= t_step_s and (hold is None or t < t_step_s + hold)
        return PilotInput(pitch_stick=stick if on else 0.0, throttle_lever=float(trim.throttle_norm))

    sim.set_pilot(pilot)
    rec = sim.run(duration_s)
    d = {k: np.asarray(rec[k]) for k in rec.keys()}
    d["t_s"] = d["t_s"] - t0
    final = commanded_change_deg(test)
    m = step_metrics(d["t_s"], np.degrees(d["gamma_rad"]), t_step_s, final=final, theta_rad=d["theta_rad"])
    m = with_saturation(m, d["t_s"], d["canard_rad"], d["elevator_rad"], SurfaceLimits(), t_step_s)
    return m, d


def run_all(law: str, tests=None, law_args=None, duration_s: float = DURATION_S):
    """All (or the named) step tests: ``{test: (metrics, record)}``."""
    tests = list(tests) if tests else list(STEP_TESTS)
    return {t: run_step(law, t, law_args=law_args, duration_s=duration_s) for t in tests}


def _fmt(v, nd=2):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return f"{v:.{nd}f}"


def format_table(results: dict, law: str, compare: dict | None = None) -> str:
    """Our metrics beside the thesis' (LQ and MPC) as a text table.

    ``compare`` (optional) is ``{other_law: results}`` of :func:`run_all` for the same
    tests; each law then gets its own column (thesis Tables 5.1–5.3 side by side)."""
    compare = compare or {}
    cols = [("ours" if not compare else law, results)] + list(compare.items())
    w = max([9] + [len(c) + 2 for c, _r in cols])
    lines = [f"dlc steps --law {law}: nonlinear aircraft, 600 m / 95 m/s, step at t = {T_STEP_S:g} s "
             "(final value = commanded Δγ ±3°)",
             f"{'test':<14}{'metric':<22}" + "".join(f"{c:>{w}}" for c, _r in cols) + f"{'thesis LQ':>11}{'thesis MPC':>12}"]
    names = {"tau_s": "tau 63 % [s]", "rise_time_s": "Tr 10-90 % [s]", "overshoot_pct": "overshoot [%]",
             "settling_time_s": "Ts 5 % [s]", "max_abs_dtheta_deg": "peak |dtheta| [deg]",
             "saturation_time_s": "saturated [s]"}
    for test, (m, _rec) in results.items():
        for k in METRIC_KEYS:
            vals = [getattr(m, k)] + [getattr(r[test][0], k) if test in r else None for _c, r in cols[1:]]
            lines.append(f"{test:<14}{names[k]:<22}" + "".join(f"{_fmt(v):>{w}}" for v in vals) +
                         f"{_fmt(THESIS['lq'][test].get(k)):>11}{_fmt(THESIS['mpc'][test].get(k)):>12}")
    lines.append("goals: delta tau <= 1.4 s with |dtheta| <= 0.5 deg; set-point overshoot <= 10 %")
    return "\n".join(lines)


def to_json(results: dict, law: str, compare: dict | None = None) -> dict:
    """``{test: metrics}`` for every test, plus ``law`` and the thesis' numbers; with
    ``compare`` (``{other_law: results}``) also ``"compare": {other_law: {test: metrics}}``."""
    out = {test: m.to_dict() for test, (m, _rec) in results.items()}
    out["law"] = law
    out["thesis"] = THESIS
    if compare:
        out["compare"] = {other: {test: m.to_dict() for test, (m, _rec) in res.items()}
                          for other, res in compare.items()}
    return out


def plot_steps(results: dict, out_dir, law: str, compare: dict | None = None) -> list:
    """Traces like thesis figs. 5.1/5.2: γ (with the commanded change), Δθ, α,
    canard and elevator, one figure per stick mode; with ``compare``
    (``{other_law: results}``) the other laws' traces on the same axes (one
    colour per law). Returns the file paths (``steps_<law>_<mode>.png``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    runs = [(law, results)] + list((compare or {}).items())
    paths = []
    for mode in ("delta", "setpoint"):
        tests = [t for t in results if STEP_TESTS[t][0] == mode]
        if not tests:
            continue
        fig, axes = plt.subplots(4, len(tests), figsize=(5.5 * len(tests), 9), sharex=True, squeeze=False)
        for j, test in enumerate(tests):
            taus = []
            for c, (name, res) in enumerate(runs):
                if test not in res:
                    continue
                m, r = res[test]
                col = f"C{c}"
                t = r["t_s"]
                i0 = int(np.searchsorted(t, T_STEP_S))
                axes[0, j].plot(t, np.degrees(r["gamma_rad"]), color=col, label=f"γ {name}")
                ref = [k for k in r if k.endswith("gamma_ref_rad")]
                if ref:  # the law's own γ reference (telemetry), e.g. the set-point ramp
                    axes[0, j].plot(t, np.degrees(r[ref[0]]), color=col, lw=0.8, ls="--", label=f"{name}'s γ ref")
                if c == 0:
                    g0 = np.degrees(r["gamma_rad"][i0])
                    axes[0, j].axhline(g0 + commanded_change_deg(test), color="k", ls=":", lw=0.8, label="commanded")
                axes[1, j].plot(t, np.degrees(r["theta_rad"] - r["theta_rad"][i0]), color=col, label=name)
                axes[2, j].plot(t, np.degrees(r["alpha_rad"]), color=col, label=name)
                axes[3, j].plot(t, np.degrees(r["canard_rad"]), color=col, label=f"canard {name}")
                axes[3, j].plot(t, np.degrees(r["elevator_rad"]), color=col, ls="-.", label=f"elevator {name}")
                taus.append(f"{name} {_fmt(m.tau_s)}")
            axes[0, j].set_ylabel("γ [deg]")
            axes[0, j].set_title(f"{test}  (τ [s]: {', '.join(taus)})" if len(runs) > 1
                                 else f"{law}: {test}  (τ {_fmt(results[test][0].tau_s)} s)")
            axes[1, j].set_ylabel("Δθ [deg]")
            axes[2, j].set_ylabel("α [deg]")
            axes[3, j].set_ylabel("surface [deg]")
            axes[3, j].set_xlabel("t [s]")
            for a in axes[:, j]:
                a.grid(True, lw=0.3)
                a.legend(fontsize=7)
        fig.tight_layout()
        p = out / f"steps_{law}_{mode}.png"
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths.append(str(p))
    return paths


# ---------------------------------------------------------------------------
# demos (thesis figs. 5.27–5.29)
# ---------------------------------------------------------------------------


def _design_model():
    """Our linearisation at the step-test trim (3-state design model)."""
    from dlc.laws.lq import INPUTS, STATES
    from dlc.linearize import linearize
    from dlc.sim import InitialConditions, Simulator

    sim = Simulator()
    ic = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False)
    trim = sim.trim(ic, surfaces="canard0")
    return linearize(sim, trim, states=STATES, inputs=INPUTS, actuators=False), trim


def antiwindup_demo(model=None, trim=None, canard_limit_deg: float = 20.0, t_on_s: float = 10.0,
                    t_off_s: float = 20.0, duration_s: float = 30.0) -> dict:
    """Anti-windup on/off (thesis figs. 5.28/5.29) on the linear model with
    actuators: a full-aft delta step at ``t_on_s`` removed at ``t_off_s`` with
    the canard limited to ±``canard_limit_deg`` (so the step saturates it) and
    the reference governor off. Returns ``{"on": record, "off": record}``
    (records of :func:`dlc.analysis.linear_sim.simulate_linear`)."""
    from dlc.analysis.linear_sim import LinearTrim, simulate_linear
    from dlc.laws.base import PilotInput
    from dlc.laws.lq import LQConfig, LQLaw, SurfaceLimits, design_lq

    if model is None:
        model, trim = _design_model()
    lt = LinearTrim()
    if trim is not None:
        lt = LinearTrim(alpha_rad=trim.alpha_rad, theta_rad=trim.theta_rad, canard_rad=trim.canard_rad,
                        elevator_rad=trim.elevator_rad, speed_mps=trim.speed_mps, altitude_m=trim.altitude_m,
                        throttle_norm=trim.throttle_norm)
    lim = SurfaceLimits(canard_min_deg=-canard_limit_deg, canard_max_deg=canard_limit_deg)
    out = {}
    for key, aw in (("on", True), ("off", False)):
        cfg = LQConfig(limits=lim, antiwindup=aw, governor=False)
        d = design_lq(model, cfg)
        law = LQLaw(d)
        pilot = lambda t: PilotInput(pitch_stick=1.0 if t_on_s <= t < t_off_s else 0.0)  # noqa: E731
        out[key] = simulate_linear(d.model, law, pilot, duration_s, trim=lt, limits=lim)
    return out


def plot_antiwindup(demo: dict, out_dir) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    for j, key in enumerate(("off", "on")):
        r = demo[key]
        t = r["t_s"]
        axes[0, j].plot(t, np.degrees(r["lq_canard_unsat_rad"]), label="canard commanded ū")
        axes[0, j].plot(t, np.degrees(r["lq_canard_cmd_rad"]), "--", label="canard saturated")
        axes[0, j].set_title(f"anti-windup {key}")
        axes[1, j].plot(t, np.degrees(r["lq_elevator_unsat_rad"]), label="elevator commanded ū")
        axes[1, j].plot(t, np.degrees(r["lq_elevator_cmd_rad"]), "--", label="elevator saturated")
        axes[2, j].plot(t, np.degrees(r["gamma_rad"] - r["gamma_rad"][0]), label="Δγ")
        axes[2, j].plot(t, np.degrees(r["theta_rad"] - r["theta_rad"][0]), label="Δθ")
        axes[2, j].set_xlabel("t [s]")
        for a in axes[:, j]:
            a.grid(True, lw=0.3)
            a.legend(fontsize=7)
            a.set_ylabel("deg")
    fig.tight_layout()
    p = out / "antiwindup_demo.png"
    fig.savefig(p, dpi=100)
    plt.close(fig)
    return str(p)


def feedforward_demo(duration_s: float = 25.0) -> dict:
    """Feedforward on/off (thesis fig. 5.27) on the nonlinear aircraft:
    ``delta_aft`` with the default a and with a = 0. Returns
    ``{"on": (metrics, record), "off": (metrics, record)}``."""
    out = {}
    for key, a in (("on", None), ("off", 0.0)):
        ns = argparse.Namespace(feedforward_a=a)
        out[key] = run_step("lq", "delta_fwd", law_args=ns, duration_s=duration_s)
    return out


# ---------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------


def register(subparsers) -> None:
    p = subparsers.add_parser("steps", help="the thesis' step tests (Tables 5.1-5.3) on the nonlinear aircraft",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("--law", default="lq", help="law of the registry (lq, mpc, ...); default lq")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")
    p.add_argument("--out", metavar="DIR", help="write plots (figs. 5.1/5.2 style) and CSVs to DIR")
    p.add_argument("--tests", nargs="+", choices=list(STEP_TESTS), help="run only these tests")
    p.add_argument("--duration-s", type=float, default=DURATION_S, help=f"run time per test [s] (default {DURATION_S:g})")
    p.add_argument("--demo-antiwindup", action="store_true",
                   help="anti-windup on/off demo (figs. 5.28/5.29, nonlinear aircraft unless --linear) instead of "
                        "the step tests")
    p.add_argument("--demo-feedforward", action="store_true",
                   help="feedforward on/off demo (fig. 5.27, nonlinear aircraft, LQ) instead of the step tests")
    model = p.add_mutually_exclusive_group()
    model.add_argument("--nonlinear", dest="linear", action="store_false", default=False,
                       help="--demo-antiwindup on the nonlinear aircraft (the default)")
    model.add_argument("--linear", dest="linear", action="store_true",
                       help="--demo-antiwindup on our linear model (canard ±20°, held saturated) instead")
    p.add_argument("--canard-limit-deg", type=float, default=20.0, metavar="DEG",
                   help="--demo-antiwindup: canard limit ±DEG (0 < DEG <= 25) in the law's saturation model for "
                        "the position case (default 20)")
    p.add_argument("--compare", metavar="LAWS",
                   help="comma-separated laws flown beside --law, columns side by side and traces on the same axes, "
                        "or 'none' (default: lq for an MPC law, none otherwise)")
    p.add_argument("--horizon", type=parse_horizon, metavar="N",
                   help=f"MPC prediction horizon N ({HORIZON_MIN} … {HORIZON_MAX}; default the law's, 5)")
    add_mpc_options(p)
    p.add_argument("--horizons", type=parse_horizons, metavar="N,N,...",
                   help="MPC horizon study instead of the step tests (thesis §4.2.4), e.g. 2,5,8: per N the step "
                        "metrics, elevator travel, peak |dtheta| and the in-loop solve time vs N = 5 (added if "
                        "missing); delta-mode tests unless --tests")
    p.set_defaults(func=run)


def run(args) -> int:
    from dlc.commands import output_folder
    from dlc.laws.registry import law_names

    if args.out:
        try:
            output_folder(args.out, "--out")
        except ValueError as exc:
            print(f"dlc steps: {exc}", file=sys.stderr)
            return 2
    if args.demo_antiwindup or args.demo_feedforward:
        return _run_demos(args)
    if args.law not in law_names():
        print(f"dlc steps: unknown law {args.law!r}; known laws: {', '.join(law_names())}", file=sys.stderr)
        return 2
    if args.law == "conventional":
        print("dlc steps: the step tests need a DLC law (the conventional law has no γ stick modes)", file=sys.stderr)
        return 2
    if not (args.duration_s > T_STEP_S + 5):
        print(f"dlc steps: --duration-s must exceed {T_STEP_S + 5:g} s", file=sys.stderr)
        return 2
    if getattr(args, "horizons", None):
        return _run_horizons(args)
    others = compare_laws(args.law, getattr(args, "compare", None))
    bad = [c for c in others if c not in law_names() or c == "conventional"]
    if bad:
        print(f"dlc steps: --compare: unknown or non-DLC law(s) {', '.join(bad)}; known DLC laws: "
              f"{', '.join(n for n in law_names() if n != 'conventional')}", file=sys.stderr)
        return 2
    law_args = argparse.Namespace()
    if getattr(args, "horizon", None) is not None:
        law_args.horizon = args.horizon
    results = run_all(args.law, args.tests, law_args=law_args, duration_s=args.duration_s)
    compare = {c: run_all(c, args.tests, law_args=law_args, duration_s=args.duration_s) for c in others}
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        paths = plot_steps(results, out, args.law, compare=compare)
        for name, res in [(args.law, results)] + list(compare.items()):
            for test, (_m, r) in res.items():
                cols = {k: v for k, v in r.items() if np.ndim(v) == 1}
                np.savetxt(out / f"steps_{name}_{test}.csv", np.column_stack(list(cols.values())), delimiter=",",
                           fmt="%.7g", header=",".join(cols), comments="")
        (out / f"steps_{args.law}.json").write_text(json.dumps(to_json(results, args.law, compare), indent=2))
        if not args.json:
            print("wrote " + ", ".join(paths))
    if args.json:
        print(json.dumps(to_json(results, args.law, compare), indent=2))
    else:
        print(format_table(results, args.law, compare))
    return 0


def _run_horizons(args) -> int:
    """``--horizons``: the MPC horizon study (:mod:`dlc.laws.fastmpc.horizon`)."""
    from dlc.laws.fastmpc.horizon import TESTS, format_table as horizon_table, horizon_study

    if not args.law.startswith("mpc"):
        print(f"dlc steps: --horizons needs an MPC law (mpc, mpc-osqp), got --law {args.law}", file=sys.stderr)
        return 2
    hs = tuple(sorted(set(args.horizons) | {5}))
    res = horizon_study(hs, tests=tuple(args.tests) if args.tests else TESTS, duration_s=args.duration_s,
                        law=args.law)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"dlc steps --law {args.law} --horizons {','.join(map(str, hs))}: nonlinear aircraft, 600 m / 95 m/s, "
              f"stick at t = {T_STEP_S:g} s; elevator TV = total travel of the elevator command after the step; "
              "solve time = median in-loop mpc_solve_us")
        print(horizon_table(res))
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / f"horizons_{args.law}.json").write_text(json.dumps(res, indent=2))
    return 0


def _run_demos(args) -> int:
    out = Path(args.out) if args.out else None
    if args.law != "lq":
        print(f"dlc steps: the demos are of the LQ law's extensions (--law lq), got --law {args.law}", file=sys.stderr)
        return 2
    lim = getattr(args, "canard_limit_deg", 20.0)
    if not (math.isfinite(lim) and 0.0 < lim <= 25.0):
        print(f"dlc steps: --canard-limit-deg must be in (0, 25] deg, got {lim}", file=sys.stderr)
        return 2
    if not getattr(args, "linear", False):
        return _run_nonlinear_demos(args, out, lim)
    summary = {}
    if args.demo_antiwindup:
        demo = antiwindup_demo()
        for key, r in demo.items():
            t = r["t_s"]
            held = (t > 11.0) & (t < 20.0)
            gap = np.degrees(np.mean(np.abs(r["lq_canard_unsat_rad"] - r["lq_canard_cmd_rad"])[held]))
            late = t > 20.0
            g = np.degrees(r["gamma_rad"] - r["gamma_rad"][0])
            summary[f"antiwindup_{key}"] = {"mean_canard_gap_deg": float(gap),
                                            "max_gamma_deg": float(np.max(g)),
                                            "gamma_at_25s_deg": float(np.interp(25.0, t, g)),
                                            "max_abs_gamma_after_release_deg": float(np.max(np.abs(g[late])))}
        if out:
            summary["antiwindup_plot"] = plot_antiwindup(demo, out)
    if args.demo_feedforward:
        demo = feedforward_demo()
        for key, (m, _r) in demo.items():
            summary[f"feedforward_{key}"] = m.to_dict()
        if out:
            summary["feedforward_plots"] = plot_steps({f"delta_fwd": demo["on"]}, out / "ff_on", "lq") + \
                plot_steps({f"delta_fwd": demo["off"]}, out / "ff_off", "lq")
    print(json.dumps(summary, indent=2))
    return 0


def _run_nonlinear_demos(args, out, canard_limit_deg: float) -> int:
    """``--demo-antiwindup`` / ``--demo-feedforward`` on the nonlinear aircraft
    (:mod:`dlc.analysis.lq_demos`): tables, or JSON with ``--json``; plots and
    ``demos_lq.json`` into ``--out``."""
    from dlc.analysis import lq_demos as D
    from dlc.laws.lq import LQConfig

    summary, texts = {}, []
    if args.demo_antiwindup:
        demo = D.antiwindup_nonlinear(canard_limit_deg=canard_limit_deg)
        aw = {case: {key: D.antiwindup_metrics(r) for key, r in runs.items()} for case, runs in demo.items()}
        summary["antiwindup_nonlinear"] = aw
        summary["canard_limit_deg"] = canard_limit_deg
        texts.append(D.format_antiwindup(aw, canard_limit_deg))
        if out:
            summary["antiwindup_plots"] = D.plot_antiwindup_nonlinear(demo, out, canard_limit_deg)
    if args.demo_feedforward:
        a_on = LQConfig().feedforward_a
        demo = D.feedforward_nonlinear(a_on=a_on)
        summary["feedforward_nonlinear"] = D.feedforward_summary(demo)
        summary["feedforward_a"] = a_on
        texts.append(D.format_feedforward(summary["feedforward_nonlinear"], a_on))
        if out:
            summary["feedforward_plot"] = D.plot_feedforward_nonlinear(demo, out, a_on)
    if out:
        out.mkdir(parents=True, exist_ok=True)
        (out / "demos_lq.json").write_text(json.dumps(summary, indent=2))
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print("\n\n".join(texts))
        if out:
            print(f"wrote {out}")
    return 0
