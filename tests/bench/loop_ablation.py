"""Ablation of ``Simulator.run``'s step with the bench's trivial law, no surface stage (issue 10).

``PYTHONPATH=. python tests/bench/loop_ablation.py [REPEATS]`` (repository root): from the bench's
trim, levels L0 … L6 each add one piece of the loop to the floor of ``loop_floor.py`` (L0: the 27
reads, the trivial law inline, two writes; L1 ``_meas_values``; L2 ``make_measurement``; L3 the
record appends; L4 ``TrivialLaw.update``; L5 ``_laws_update`` + ``_write_outputs`` in place of L4's
call and the inline writes; L6 the step index and the finite check), 240 steps each, alternating,
best of REPEATS (default 15); prints µs per step and ÷ bare ``fdm.run()``. Not a test (no
assertions); the numbers go to docs/performance.md.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import time, sys, math
from dlc.bench import TrivialLaw, _restart
from dlc.conditions import InitialConditions
from dlc.laws.base import PilotInput
from dlc.record import make_measurement
from dlc.sim import Simulator
sim = Simulator()
ic = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False)
trim = sim.trim(ic, surfaces="canard0")
clock = time.thread_time
N = 240
def start():
    _restart(sim, ic, trim); sim.set_surface_stage(None); sim.set_laws([TrivialLaw(trim)]); sim.set_pilot(PilotInput()); sim.step()
def variant(level):
    start()
    mv, mk, lu, wout, run = sim._meas_values, make_measurement, sim._laws_update, sim._write_outputs, sim.fdm.run
    pilot = sim._pilot
    rows, prow, crow = [], [], []
    app, papp, capp = rows.append, prow.append, crow.append
    law = sim.laws[0]
    getters = sim._meas_getters
    c0, e0, a0 = trim.canard_rad * 57.29577951308232, trim.elevator_rad * 57.29577951308232, trim.alpha_rad
    t0 = clock()
    for i in range(N):
        if level >= 1:
            vals = mv()
        else:
            vals = [g() for g in getters]
        if level >= 2:
            meas = mk(vals)
        if level >= 3:
            app(vals); papp(pilot); capp(sim._merged_rec)
        if level >= 5:
            lu(meas, pilot)
        elif level >= 4:
            law.update(meas, pilot)
        if level >= 5:
            wout(pilot)
        else:
            v = vals
            sim._set_canard_deg(c0); sim._set_elevator_deg(e0 + 57.29577951308232 * ((v[1] - a0) + 0.5 * v[3]))
        run()
        if level >= 6:
            sim._step_index += 1
            if not i % 120 and not math.isfinite(vals[1] + vals[11] + vals[15]):
                raise RuntimeError
    return clock() - t0
def bare():
    start(); run = sim.fdm.run
    t0 = clock()
    for _ in range(N): run()
    return clock() - t0
cases = {"bare": bare, **{f"L{k}": (lambda k=k: variant(k)) for k in range(7)}}
best = dict.fromkeys(cases, 1e9)
for r in range(int(sys.argv[1]) if len(sys.argv) > 1 else 15):
    for k, f in cases.items():
        best[k] = min(best[k], f())
b = best["bare"]
print({k: (round(v / N * 1e6, 2), round(v / b, 3)) for k, v in best.items()})
