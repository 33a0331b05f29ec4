"""Per-call CPU cost of the per-step pieces of an approach (issue 10, item 2).

``python tests/bench/per_call.py [--json]`` (from the repository root): records
the measurements and pilot inputs of a 10 s LQ approach of the default landing
geometry (still air, pilot model seed 1), then times each piece over that
sequence with ``timeit`` (best of 7, thread CPU time) and prints µs per call.
Not a test (no assertions); the numbers go to docs/performance.md.
"""

from __future__ import annotations

import json
import sys
import time
import timeit
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))


def capture(seconds: float = 10.0):
    from dlc import bench
    from dlc.flight import fly
    from dlc.laws.registry import get_law
    from dlc.sim import Simulator
    from dlc.study.pilot_model import PilotModel

    sc, geom, ic = bench._landing_setup()
    sim = Simulator()
    trim = sim.trim(ic)
    seq = []

    def make(tr, t0):
        pm = PilotModel(sc.pilot, geom, "dlc", 1, gamma_base_rad=tr.gamma_rad, throttle_lever=float(tr.throttle_norm))

        def pilot(m):
            p = pm(m)
            seq.append((m, p))
            return p
        return pilot

    fly(ic, get_law("lq"), make, seconds, sim=sim, trim=trim)
    return sc, geom, sim, trim, seq


def main() -> int:
    from dlc.flight import build_laws
    from dlc.laws.autothrottle import AutoThrottle
    from dlc.laws.lateral import LateralLaw
    from dlc.laws.base import Measurement
    from dlc.pilot.stick import StickMapper
    from dlc.record import make_measurement
    from dlc.study.pilot_model import PilotModel

    sc, geom, sim, trim, seq = capture()
    ms = [m for m, _ in seq]
    ps = [p for _, p in seq]
    vals = [tuple(getattr(m, f) for f in Measurement.__dataclass_fields__) for m in ms]
    n = len(seq)
    lq, mpc = build_laws("lq", sim, trim)[0], build_laws("mpc", sim, trim)[0]
    from dlc.sensors import sensor_config

    lq_s = build_laws("lq", sim, trim, sensor_config=sensor_config("typical"))[0]
    mpc_s = build_laws("mpc", sim, trim, sensor_config=sensor_config("typical"))[0]
    dt = 1 / 120

    def t_pilot():
        pm = PilotModel(sc.pilot, geom, "dlc", 1, gamma_base_rad=trim.gamma_rad, throttle_lever=0.1)
        for m in ms:
            pm(m)

    def t_pilot_conv():
        pm = PilotModel(sc.pilot, geom, "conventional", 1, throttle_lever=0.1)
        for m in ms:
            pm(m)

    def t_stick():
        s = StickMapper()
        s.reset(-0.05)
        u = s.update
        for p in ps:
            u(p.pitch_stick, dt)

    def t_at():
        a = AutoThrottle()
        a.reset(ms[0])
        for m, p in seq:
            a.update(m, p)

    def t_lat():
        a = LateralLaw()
        a.reset(ms[0])
        for m, p in seq:
            a.update(m, p)

    def t_law(law):
        def f():
            law.reset(ms[0])
            for m, p in seq:
                law.update(m, p)
        return f

    def t_tel(law):
        def f():
            tel = law.telemetry
            for _ in range(n):
                tel()
        return f

    def t_mk():
        for v in vals:
            make_measurement(v)

    def t_meas_values():
        mv = sim._meas_values
        for _ in range(n):
            mv()

    cases = {"pilot_model (dlc)": t_pilot, "pilot_model (conventional)": t_pilot_conv, "stick_map": t_stick,
             "autothrottle.update": t_at, "lateral.update": t_lat, "lq.update": t_law(lq), "lq.update (typical sensors)": t_law(lq_s),
             "mpc.update (typical sensors)": t_law(mpc_s),
             "mpc.update (every call a solve)": t_law(mpc), "lq.telemetry": t_tel(lq), "mpc.telemetry": t_tel(mpc),
             "make_measurement": t_mk, "Simulator._meas_values": t_meas_values}
    out = {}
    for name, f in cases.items():
        f()  # warm-up
        best = min(timeit.repeat(f, number=1, repeat=7, timer=time.thread_time))
        out[name] = round(best / n * 1e6, 2)
    if "--json" in sys.argv:
        print(json.dumps({"us_per_call": out, "calls": n}))
    else:
        for k, v in out.items():
            print(f"{k:34s} {v:8.2f} us/call")
    return 0


if __name__ == "__main__":
    sys.exit(main())
