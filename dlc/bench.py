"""Loop-speed benchmark: ``python -m dlc.bench [--json] [--mpc]`` (also ``dlc bench``).

Measured in the same process, from the same trim (600 m, 95 m/s, canard 0):

* ``jsbsim_steps_per_s``: bare JSBSim flying the aircraft with its XML law
  (``fdm.run()`` in a Python ``for`` loop, nothing else);
* ``loop_steps_per_s``: :meth:`dlc.sim.Simulator.run` with a trivial law
  (:class:`TrivialLaw`, 120 Hz: α/q feedback on the elevons about the trim),
  i.e. measurement record, law call, command check, property writes,
  JSBSim step and recording;
* ``loop_cost_ratio`` = jsbsim_steps_per_s / loop_steps_per_s (cost per step
  of the loop relative to bare JSBSim; goal ≤ 1.5).

Each figure is the best of ``repeats`` runs of ``duration_s`` simulated
seconds, started from the trim (best-of reduces the noise of a shared
machine). ``--mpc`` adds ``dlc.laws.fastmpc.bench.mpc_benchmark()`` if that
module exists.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time

from dlc.laws.base import Commands, Measurement, PilotInput


class TrivialLaw:
    """Elevator = trim + 1.0·Δα + 0.5·q (stabilises the unstable short period); canard at trim."""

    name = "trivial"
    rate_hz = 120.0

    def __init__(self, trim):
        self.trim = trim

    def reset(self, meas: Measurement) -> None:
        pass

    def update(self, meas: Measurement, pilot: PilotInput) -> Commands:
        tr = self.trim
        return Commands(canard_rad=tr.canard_rad,
                        elevator_rad=tr.elevator_rad + 1.0 * (meas.alpha_rad - tr.alpha_rad) + 0.5 * meas.q_radps)


def _restart(sim, ic, trim):
    sim.set_initial_conditions(ic, alpha_deg=trim.alpha_rad * 57.29577951308232)
    sim.hold_trim(trim)


def run_benchmark(duration_s: float = 10.0, repeats: int = 5) -> dict:
    """Measure the three figures (see the module docstring); returns a dict."""
    from dlc.sim import InitialConditions, Simulator

    sim = Simulator()
    ic = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False)
    trim = sim.trim(ic, surfaces="canard0")
    n = int(round(duration_s * 120))
    fdm_run = sim.fdm.run

    best_bare = float("inf")
    best_loop = float("inf")
    for _ in range(repeats):
        _restart(sim, ic, trim)
        sim.set_laws([])  # conventional XML law flies
        sim.set_pilot(PilotInput())
        sim.step()
        t0 = time.perf_counter()
        for _ in range(n):
            fdm_run()
        best_bare = min(best_bare, time.perf_counter() - t0)

        _restart(sim, ic, trim)
        sim.set_laws([TrivialLaw(trim)])
        sim.set_pilot(PilotInput())
        t0 = time.perf_counter()
        rec = sim.run(n / 120.0)
        best_loop = min(best_loop, time.perf_counter() - t0)
        assert len(rec) == n
    out = {
        "jsbsim_steps_per_s": n / best_bare,
        "loop_steps_per_s": n / best_loop,
        "loop_cost_ratio": best_loop / best_bare,
        "jsbsim_us_per_step": best_bare / n * 1e6,
        "loop_us_per_step": best_loop / n * 1e6,
        "steps": n,
        "repeats": repeats,
        "python": platform.python_version(),
        "machine": platform.machine(),
    }
    sim.close()
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m dlc.bench", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(p)
    return run_cli(p.parse_args(argv))


def add_arguments(p) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--mpc", action="store_true", help="also run dlc.laws.fastmpc.bench.mpc_benchmark()")
    p.add_argument("--duration-s", type=float, default=10.0, help="simulated seconds per timed run (default 10)")
    p.add_argument("--repeats", type=int, default=5, help="timed runs per figure, best kept (default 5)")


def run_cli(args) -> int:
    if not (0 < args.duration_s <= 600):
        print("dlc bench: error: --duration-s must be in (0, 600]", file=sys.stderr)
        return 2
    if not (1 <= args.repeats <= 50):
        print("dlc bench: error: --repeats must be in [1, 50]", file=sys.stderr)
        return 2
    res = run_benchmark(args.duration_s, args.repeats)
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
        print(f"loop cost ratio:            {res['loop_cost_ratio']:10.2f}  (goal <= 1.5)")
        if "mpc" in res:
            print(f"mpc: {json.dumps(res['mpc'])}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
