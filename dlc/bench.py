"""Loop-speed benchmark: ``python -m dlc.bench [--json] [--mpc]`` (also ``dlc bench``).

Measured in the same process, from the same trim (600 m, 95 m/s, canard 0):

* ``jsbsim_steps_per_s``: bare JSBSim flying the aircraft with its XML law
  (``fdm.run()`` in a Python ``for`` loop, nothing else);
* ``loop_steps_per_s``: :meth:`dlc.sim.Simulator.run` with a trivial law
  (:class:`TrivialLaw`, 120 Hz: α/q feedback on the elevons about the trim),
  flown by :func:`dlc.flight.fly` from the trim (timed from its ``on_start``),
  i.e. measurement record, law call, command check, property writes,
  JSBSim step and recording;
* ``loop_cost_ratio`` = jsbsim_steps_per_s / loop_steps_per_s (cost per step
  of the loop relative to bare JSBSim; goal ≤ 1.2, issue 10).

``approach_cost_ratio`` = {``lq``, ``mpc``, ``conventional``} (issue 10, goal
≤ 1.3 each): a short approach (``--approach-s``, 10 s) of the default landing
scenario's geometry (``landing_default``: on the 3° path from 600 m, 95 m/s,
gear down; still air) flown by :func:`dlc.flight.fly` with that law set, the
study's pilot model (:class:`dlc.study.pilot_model.PilotModel`, seed 1) and
the full 120 Hz record (timed from ``fly``'s ``on_start``: pilot, laws,
loop, record), ÷ the same number of bare ``fdm.run()`` steps of the same
aircraft from the same trim, each pair run back to back (interleaved with the
other laws) in this process, thread CPU time. The value is the median of the
per-pair ratios; ``approach_cost_ratio_spread`` gives their min / median /
max over the repeats, ``approach_cost_ratio_best_of`` the best approach time ÷
the best bare time (the loop_cost_ratio's method) and ``approach_us_per_step``
the medians in µs.
``approach_jsbsim_us_per_step`` (a diagnostic, from one more approach per law
with a timer around each ``fdm.run()``): the part of an approach step spent in
JSBSim itself, to compare with ``approach_bare_us_per_step``.

``aircraft_vs_f16_step_ratio`` (goal ≤ 3.3): thread CPU time of a bare
``fdm.run()`` of our aircraft with the external pitch/lateral/throttle
interface engaged (a small α/q and roll damper written through it) ÷ that of
the stock ``f16`` of the jsbsim wheel (its own FCS, trimmed by JSBSim), both at
1/120 s, interleaved; median and spread over repeats. It uses
:func:`dlc.airframe.cost.cpu_ratio` when that module exists, else the same
measurement written here (:func:`f16_step_ratio`).

Each figure is the best of ``repeats`` interleaved runs of ``duration_s``
simulated seconds, started from the trim, timed with the thread's CPU time
(best-of and CPU time reduce the noise of a shared machine; wall-clock
figures are reported as ``wall_*``). ``--mpc`` adds ``dlc.laws.fastmpc.bench.mpc_benchmark()`` if that
module exists.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time

from dlc.laws.base import Commands, Measurement, PilotInput


class TrivialLaw:
    """Elevator = trim + 1.0·Δα + 0.5·q (stabilises the unstable short period); canard at trim."""

    name = "trivial"
    rate_hz = 120.0

    def __init__(self, trim):
        self.trim = trim
        self._c, self._e, self._a = trim.canard_rad, trim.elevator_rad, trim.alpha_rad

    def reset(self, meas: Measurement) -> None:
        pass

    def update(self, meas: Measurement, pilot: PilotInput) -> Commands:
        return Commands(self._c, self._e + (meas.alpha_rad - self._a) + 0.5 * meas.q_radps)


def _restart(sim, ic, trim):
    sim.set_initial_conditions(ic, alpha_deg=trim.alpha_rad * 57.29577951308232)
    sim.hold_trim(trim)


def run_benchmark(duration_s: float = 2.0, repeats: int = 15) -> dict:
    """Measure the three figures (see the module docstring); returns a dict.

    Bare and loop runs are interleaved ``repeats`` times; the best (smallest)
    time of each is kept. Times are the thread's CPU time
    (:func:`time.thread_time`, not disturbed by other processes on a shared
    machine); the wall-clock figures are reported too.
    """
    from dlc.conditions import InitialConditions
    from dlc.flight import fly
    from dlc.sim import Simulator

    sim = Simulator()
    ic = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False)
    trim = sim.trim(ic, surfaces="canard0")
    n = int(round(duration_s * 120))
    fdm_run = sim.fdm.run
    clock, wall = time.thread_time, time.perf_counter

    best = {"bare": float("inf"), "loop": float("inf"), "bare_wall": float("inf"), "loop_wall": float("inf")}
    for _ in range(repeats):
        _restart(sim, ic, trim)
        sim.set_laws([])  # conventional XML law flies
        sim.set_pilot(PilotInput())
        sim.step()
        w0, t0 = wall(), clock()
        for _ in range(n):
            fdm_run()
        t1, w1 = clock(), wall()
        best["bare"] = min(best["bare"], t1 - t0)
        best["bare_wall"] = min(best["bare_wall"], w1 - w0)

        start = {}
        rec = fly(ic, [TrivialLaw(trim)], PilotInput(), n / 120.0, sim=sim, trim=trim,
                  on_start=lambda *_: start.update(w0=wall(), t0=clock())).record
        t1, w1 = clock(), wall()
        best["loop"] = min(best["loop"], t1 - start["t0"])
        best["loop_wall"] = min(best["loop_wall"], w1 - start["w0"])
        assert len(rec) == n
    out = {
        "jsbsim_steps_per_s": n / best["bare"],
        "loop_steps_per_s": n / best["loop"],
        "loop_cost_ratio": best["loop"] / best["bare"],
        "jsbsim_us_per_step": best["bare"] / n * 1e6,
        "loop_us_per_step": best["loop"] / n * 1e6,
        "wall_jsbsim_steps_per_s": n / best["bare_wall"],
        "wall_loop_steps_per_s": n / best["loop_wall"],
        "wall_loop_cost_ratio": best["loop_wall"] / best["bare_wall"],
        "clock": "thread CPU time (time.thread_time), best of repeats",
        "steps": n,
        "repeats": repeats,
        "python": platform.python_version(),
        "machine": platform.machine(),
    }
    sim.close()
    return out


#: the law sets of ``approach_cost_ratio`` (the study's default three-law mix)
APPROACH_LAWS = ("lq", "mpc", "conventional")


def _spread(xs) -> dict:
    return {"min": min(xs), "median": statistics.median(xs), "max": max(xs)}


def _landing_setup(scenario: str = "landing_default"):
    """(scenario, runway geometry, initial conditions) of a landing scenario, still air."""
    from dlc.conditions import InitialConditions
    from dlc.study.runway import RunwayGeometry
    from dlc.study.scenario import load_scenario

    sc = load_scenario(scenario)
    ic = InitialConditions(
        altitude_m=sc.initial.altitude_m, speed_mps=sc.initial.speed_mps, gamma_deg=sc.initial.gamma_deg,
        heading_deg=sc.runway.heading_deg % 360.0, gear_down=sc.initial.gear_down, mass_case=sc.initial.mass_case,
        runway_elevation_m=sc.runway.elevation_m)
    return sc, RunwayGeometry.from_scenario(sc), ic


def approach_cost(duration_s: float = 10.0, repeats: int = 7, laws=APPROACH_LAWS, seed: int = 1) -> dict:
    """``approach_cost_ratio`` per law set (see the module docstring); returns a dict.

    One untimed warm-up approach per law first (Numba kernels, caches). Then
    ``repeats`` rounds; in each, for every law: ``n`` bare JSBSim steps from
    the trim, then the approach of ``n`` steps from the same trim.
    """
    from dlc.flight import fly
    from dlc.laws.registry import get_law
    from dlc.linearize import linearize
    from dlc.sim import Simulator
    from dlc.study.pilot_model import PilotModel

    sc, geom, ic = _landing_setup()
    sim = Simulator()
    trim = sim.trim(ic, surfaces="canard0")
    n = int(round(duration_s * 120))
    fdm_run = sim.fdm.run
    clock = time.thread_time

    def make_pilot_for(law_set):
        kind = "dlc" if law_set.gamma_stick else "conventional"

        def make(tr, t0):
            return PilotModel(sc.pilot, geom, kind, seed, gamma_base_rad=tr.gamma_rad,
                              throttle_lever=float(tr.throttle_norm))
        return make

    models = {}  # our linearisation at the trim, made once per law set (fresh laws are built from it per run)
    for name in laws:
        ls = get_law(name)
        models[name] = (linearize(sim, trim, states=ls.model_states, inputs=ls.model_inputs, actuators=False)
                        if ls.needs_model else None)

    def approach(name, hook=None) -> float:
        ls = get_law(name)
        mark = {}
        build = lambda _sim, tr: ls.build(models[name], tr, ls.config())  # noqa: E731

        def start(*_):
            if hook is not None:
                hook()
            mark.update(t0=clock())
        flight = fly(ic, build, make_pilot_for(ls), n / 120.0, sim=sim, trim=trim, on_start=start)
        t = clock() - mark["t0"]
        if len(flight.record) != n:
            raise RuntimeError(f"bench approach with {name!r} recorded {len(flight.record)} of {n} steps")
        return t

    def bare() -> float:
        _restart(sim, ic, trim)
        sim.set_laws([])  # the XML law flies
        sim.set_pilot(PilotInput(throttle_lever=float(trim.throttle_norm)))
        sim.step()
        t0 = clock()
        for _ in range(n):
            fdm_run()
        return clock() - t0

    for name in laws:  # warm-up (JIT, first-call costs), not timed
        approach(name)
    ratios: dict = {k: [] for k in laws}
    t_app: dict = {k: [] for k in laws}
    t_bare: dict = {k: [] for k in laws}
    for _ in range(repeats):
        for name in laws:
            tb = bare()
            ta = approach(name)
            t_bare[name].append(tb / n * 1e6)
            t_app[name].append(ta / n * 1e6)
            ratios[name].append(ta / tb)
    # diagnostic: the CPU time inside fdm.run() during an approach (the Python work between
    # the steps makes the JSBSim step itself dearer than in the bare loop: caches, predictors)
    inside: dict = {}
    clock_ns = time.thread_time_ns
    for name in laws:
        acc = [0]

        def timed_run(_run=fdm_run, _acc=acc):
            t = clock_ns()
            _run()
            _acc[0] += clock_ns() - t

        def hook(_timed=timed_run):
            # fly() binds the surface stage, whose step calls JSBSim through its own handle
            stage = getattr(sim, "_stage", None)
            if stage is not None:
                stage._fdm_run = _timed
            else:
                sim._run = _timed
        try:
            approach(name, hook)
        finally:
            sim._run = fdm_run
        inside[name] = acc[0] / n / 1e3
    sim.close()
    return {
        "approach_jsbsim_us_per_step": inside,
        "approach_cost_ratio": {k: statistics.median(v) for k, v in ratios.items()},
        "approach_cost_ratio_spread": {k: _spread(v) for k, v in ratios.items()},
        "approach_cost_ratio_best_of": {k: min(t_app[k]) / min(t_bare[k]) for k in laws},
        "approach_us_per_step": {k: statistics.median(v) for k, v in t_app.items()},
        "approach_bare_us_per_step": {k: statistics.median(v) for k, v in t_bare.items()},
        "approach_steps": n,
        "approach_repeats": repeats,
        "approach_setup": f"{sc.name} geometry, still air, pilot model seed {seed}, 120 Hz record",
    }


def _f16_fdm():
    """The stock f16 of the jsbsim wheel at 600 m, 150 m/s, trimmed by JSBSim (its own FCS)."""
    import jsbsim

    from dlc.jsbsim_log import quiet_stdout

    with quiet_stdout():
        f = jsbsim.FGFDMExec(jsbsim.get_default_root_dir(), None)
        f.set_debug_level(0)
        f.set_dt(1.0 / 120.0)
        if not f.load_model("f16"):
            raise RuntimeError("JSBSim could not load the stock 'f16' from the jsbsim package")
    f.disable_output()
    ft = 0.3048
    for k, v in (("ic/h-sl-ft", 600.0 / ft), ("ic/vt-fps", 150.0 / ft), ("ic/gamma-deg", 0.0),
                 ("ic/alpha-deg", 3.0), ("gear/gear-cmd-norm", 0.0), ("gear/gear-pos-norm", 0.0),
                 ("fcs/throttle-cmd-norm", 0.5)):
        f[k] = v
    return f


def _f16_restart(f) -> None:
    f.run_ic()
    f["propulsion/set-running"] = -1
    f["simulation/do_simple_trim"] = 1


def f16_step_ratio(steps: int = 600, repeats: int = 7) -> dict:
    """Thread CPU time of one bare ``fdm.run()`` of our aircraft, external interface
    engaged (trimmed at 600 m, 95 m/s, gear up; an α/q and roll damper written through
    the interface between the steps), ÷ that of the stock f16; the two alternate in
    blocks of ``steps``; median and spread of the per-repeat ratios."""
    from dlc import properties as P
    from dlc.conditions import InitialConditions
    from dlc.sim import Simulator

    sim = Simulator()
    ic = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False)
    trim = sim.trim(ic, surfaces="canard0")
    g = lambda p: sim.node(p).get_double_value  # noqa: E731
    s = lambda p: sim.node(p).set_double_value  # noqa: E731
    alpha, q, p, phi = g(P.ALPHA_RAD), g(P.Q_RADPS), g(P.P_RADPS), g(P.PHI_RAD)
    set_elev, set_ail = s(P.EXT_ELEVATOR_CMD_DEG), s(P.EXT_AILERON_CMD_DEG)
    e0, a0 = math.degrees(trim.elevator_rad), trim.alpha_rad
    d = 180.0 / math.pi
    run_a = sim.fdm.run
    f16 = _f16_fdm()
    run_f = f16.run
    clock = time.thread_time_ns
    per_a, per_f, ratios = [], [], []
    for _ in range(repeats):
        _restart(sim, ic, trim)  # interface engaged, holding the trim surfaces and throttle
        ta = 0
        for _ in range(steps):
            set_elev(e0 + d * (alpha() - a0) + 0.5 * d * q())
            set_ail(-0.5 * d * p() - 1.0 * d * phi())
            t0 = clock()
            run_a()
            ta += clock() - t0
        _f16_restart(f16)
        tf = 0
        for _ in range(steps):
            t0 = clock()
            run_f()
            tf += clock() - t0
        per_a.append(ta / steps / 1e3)
        per_f.append(tf / steps / 1e3)
        ratios.append(ta / tf)
    sim.close()
    return {"admire_us_per_step": statistics.median(per_a), "f16_us_per_step": statistics.median(per_f),
            "ratio": statistics.median(ratios), "ratio_min": min(ratios), "ratio_max": max(ratios),
            "repeats": repeats, "steps": steps, "source": "dlc.bench.f16_step_ratio"}


def aircraft_vs_f16(steps: int = 600, repeats: int = 7) -> dict:
    """:func:`dlc.airframe.cost.cpu_ratio` if that module exists, else :func:`f16_step_ratio`."""
    try:
        from dlc.airframe.cost import cpu_ratio
    except ImportError:
        return f16_step_ratio(steps, repeats)
    out = dict(cpu_ratio(steps=steps, repeats=repeats))
    out.setdefault("source", "dlc.airframe.cost.cpu_ratio")
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m dlc.bench", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(p)
    return run_cli(p.parse_args(argv))


def add_arguments(p) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--mpc", action="store_true", help="also run dlc.laws.fastmpc.bench.mpc_benchmark()")
    p.add_argument("--duration-s", type=float, default=2.0, help="simulated seconds per timed run (default 2)")
    p.add_argument("--repeats", type=int, default=15, help="interleaved timed runs per figure, best kept (default 15)")
    p.add_argument("--approach-s", type=float, default=10.0,
                   help="simulated seconds of each approach of approach_cost_ratio (default 10; 0 skips it)")
    p.add_argument("--approach-repeats", type=int, default=7,
                   help="interleaved rounds of approach_cost_ratio and aircraft_vs_f16_step_ratio (default 7)")
    p.add_argument("--no-f16", action="store_true", help="skip aircraft_vs_f16_step_ratio")


def run_cli(args) -> int:
    if not (0 < args.duration_s <= 600):
        print("dlc bench: error: --duration-s must be in (0, 600]", file=sys.stderr)
        return 2
    if not (1 <= args.repeats <= 50):
        print("dlc bench: error: --repeats must be in [1, 50]", file=sys.stderr)
        return 2
    if not (args.approach_s == 0 or 1.0 <= args.approach_s <= 200):
        print("dlc bench: error: --approach-s must be 0 (skip) or in [1, 200]", file=sys.stderr)
        return 2
    if not (1 <= args.approach_repeats <= 50):
        print("dlc bench: error: --approach-repeats must be in [1, 50]", file=sys.stderr)
        return 2
    load0 = os.getloadavg()[0]
    res = run_benchmark(args.duration_s, args.repeats)
    if args.approach_s:
        res.update(approach_cost(args.approach_s, args.approach_repeats))
    if not args.no_f16:
        f16 = aircraft_vs_f16(repeats=args.approach_repeats)
        res["aircraft_vs_f16_step_ratio"] = f16["ratio"]
        res["aircraft_vs_f16"] = f16
    res["load_avg_1min"] = [round(load0, 2), round(os.getloadavg()[0], 2)]
    res["cpu_count"] = os.cpu_count()
    if args.mpc:
        try:
            from dlc.laws.fastmpc.bench import mpc_benchmark
        except ImportError as exc:
            res["mpc"] = {"error": f"dlc.laws.fastmpc.bench not available: {exc}"}
        else:
            res["mpc"] = mpc_benchmark()
    if args.json:
        print(json.dumps(res))
    else:
        print(f"bare JSBSim (XML law):      {res['jsbsim_steps_per_s']:10.0f} steps/s ({res['jsbsim_us_per_step']:.1f} us/step)")
        print(f"Python loop (trivial law):  {res['loop_steps_per_s']:10.0f} steps/s ({res['loop_us_per_step']:.1f} us/step)")
        print(f"loop cost ratio:            {res['loop_cost_ratio']:10.2f}  (goal <= 1.2)")
        for k, v in res.get("approach_cost_ratio", {}).items():
            sp = res["approach_cost_ratio_spread"][k]
            print(f"approach cost ratio {k:13s} {v:6.2f}  [{sp['min']:.2f} … {sp['max']:.2f}]  "
                  f"({res['approach_us_per_step'][k]:.1f} us/step, of which JSBSim "
                  f"{res['approach_jsbsim_us_per_step'][k]:.1f} vs {res['approach_bare_us_per_step'][k]:.1f} bare; "
                  f"goal <= 1.3)")
        if "aircraft_vs_f16" in res:
            f = res["aircraft_vs_f16"]
            print(f"aircraft vs f16 step ratio: {f['ratio']:10.2f}  [{f['ratio_min']:.2f} … {f['ratio_max']:.2f}]  "
                  f"(admire {f['admire_us_per_step']:.1f} us, f16 {f['f16_us_per_step']:.1f} us; goal <= 3.3)")
        print(f"load average (1 min) before/after: {res['load_avg_1min']}")
        if "mpc" in res:
            print(f"mpc: {json.dumps(res['mpc'])}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
