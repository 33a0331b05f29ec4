"""The floor of a Python law loop at 120 Hz, and where the trivial loop's time goes (issue 10).

``PYTHONPATH=. python tests/bench/loop_floor.py [--json]`` (repository root). From the bench's
trim (600 m, 95 m/s, gear up, canard 0), alternating ``--repeats`` times (thread CPU time, best
of the repeats, ``--steps`` steps each):

* ``bare``: ``fdm.run()`` only (the denominator of ``loop_cost_ratio``);
* ``floor``: a minimal Python loop — per step the 27 cached-node property reads the
  :class:`~dlc.laws.base.Measurement` needs (the simulator's own getters), a trivial law on two
  of them, the two surface-command writes, ``fdm.run()``; no Measurement object, no law object,
  no record, no surface stage;
* ``loop_no_stage``: ``dlc.flight.fly`` with the bench's trivial law and ``surface_stage=False``;
* ``loop``: the same with the default surface stage (what ``loop_cost_ratio`` measures).

Each is reported ÷ ``bare``. Not a test (no assertions); the numbers go to docs/performance.md.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))


def main() -> int:
    from dlc.bench import TrivialLaw, _restart
    from dlc.conditions import InitialConditions
    from dlc.flight import fly
    from dlc.laws.base import PilotInput
    from dlc.sim import Simulator

    steps = int(sys.argv[sys.argv.index("--steps") + 1]) if "--steps" in sys.argv else 240
    repeats = int(sys.argv[sys.argv.index("--repeats") + 1]) if "--repeats" in sys.argv else 15
    sim = Simulator()
    ic = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False)
    trim = sim.trim(ic, surfaces="canard0")
    clock = time.thread_time
    fdm_run = sim.fdm.run
    getters = sim._meas_getters
    set_c, set_e = sim._set_canard_deg, sim._set_elevator_deg
    c0, e0, a0 = trim.canard_rad * 57.29577951308232, trim.elevator_rad * 57.29577951308232, trim.alpha_rad

    def start():
        _restart(sim, ic, trim)
        sim.set_surface_stage(None)
        sim.set_laws([])
        sim.set_pilot(PilotInput())
        sim.step()

    def bare():
        start()
        t0 = clock()
        for _ in range(steps):
            fdm_run()
        return clock() - t0

    def floor():
        start()
        sim.set_laws([TrivialLaw(trim)])  # engages the external pitch interface
        sim.step()
        t0 = clock()
        for _ in range(steps):
            v = [g() for g in getters]
            set_c(c0)
            set_e(e0 + 57.29577951308232 * ((v[1] - a0) + 0.5 * v[3]))
            fdm_run()
        return clock() - t0

    def loop(stage):
        mark = {}
        fly(ic, [TrivialLaw(trim)], PilotInput(), steps / 120.0, sim=sim, trim=trim, surface_stage=stage,
            on_start=lambda *_: mark.update(t0=clock()))
        return clock() - mark["t0"]

    cases = {"bare": bare, "floor": floor, "loop_no_stage": lambda: loop(False), "loop": lambda: loop(True)}
    best = dict.fromkeys(cases, float("inf"))
    for f in cases.values():
        f()  # warm-up
    for _ in range(repeats):
        for k, f in cases.items():
            best[k] = min(best[k], f())
    out = {k + "_us_per_step": round(v / steps * 1e6, 2) for k, v in best.items()}
    out.update({k + "_ratio": round(best[k] / best["bare"], 3) for k in cases if k != "bare"})
    out.update(steps=steps, repeats=repeats)
    print(json.dumps(out) if "--json" in sys.argv else "\n".join(f"{k:28s} {v}" for k, v in out.items()))
    sim.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
