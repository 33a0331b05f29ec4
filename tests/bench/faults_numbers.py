"""Numbers of docs/faults.md §2–§3: monitor detection times and healthy residuals on the
synthetic actuators of tests/monitor_test.py, monitor and allocation cost.

Run from the project root: /work/venv/bin/python tests/bench/faults_numbers.py
"""
import sys, math, time
sys.path[:0] = ['.', 'tests']
import numpy as np
from monitor_test import run, sine, full_stick_steps, turbulence_like, Plant, DT
from dlc.laws.monitor import SurfaceMonitor, NOMINAL_LIMITS
cases = [('stuck', {}, sine), ('stuck-at-trim', {}, lambda t: 0.0 if t < 1.3 else 10.0 * (t - 1.3)),
         ('stuck-at +5', {'angle': 5.0}, lambda t: 0.0), ('runaway', {'direction': 1.0}, sine),
         ('floating', {}, lambda t: 0.0), ('slow (0.3 R)', {'factor': 0.3}, lambda t: 10.0 * math.copysign(1.0, math.sin(math.pi * t))),
         ('slow (0.3 R) flip', {'factor': 0.3}, lambda t: 10.0 * math.copysign(1.0, math.sin(math.pi * (t - 0.3))))]
for tau in (0.05, 0.1):
    for name, kw, cmd in cases:
        kind = name.split()[0]
        kind = 'stuck' if kind == 'stuck-at-trim' else kind
        for s in ('canard-right', 'elevon-left-inner'):
            f, mon = run(s, cmd, 3.0, fault=kind, t_fault=1.3, tau=tau, **kw)
            print(f"plant tau {tau} {name:18s} {s:18s} detected after {f.t_s - 1.3:.3f} s  kind at declaration {f.kind:9s} later {mon.kinds()[s]}")
for tau in (0.05, 0.075, 0.1):
  for lag in (0, 1):
    for s in ('canard-left', 'elevon-right-outer', 'rudder'):
        m = 0.0
        for seed in range(3):
            for cmdf in (full_stick_steps, turbulence_like(seed, 1200)):
                lo, hi, rate = NOMINAL_LIMITS[s]; p = Plant(lo, hi, rate, noise_deg=0.05, seed=seed, tau=tau)
                M = SurfaceMonitor(surfaces=(s,)); M.reset({s: 0.0}); cmds = []
                for k in range(1200):
                    t = (k + 1) * DT; c = cmdf(t) if callable(cmdf) else cmdf[k]; cmds.append(c); y = p.step(t, c)
                    M.update(t, {s: cmds[max(0, len(cmds) - 1 - lag)]}, {s: y}); m = max(m, abs(M.monitors[s].residual_deg))
        print(f"healthy tau {tau} {s:18s} misaligned by {lag} frame: max |residual| {m:.3f} deg")
M = SurfaceMonitor(); M.reset({}); z = {s: 0.0 for s in M.monitors}
t0 = time.perf_counter()
for k in range(12000):
    M.update(k / 120, z, z)
print(f"monitor, 7 surfaces: {(time.perf_counter() - t0) / 12000 * 1e6:.1f} us per frame")
from dlc.airframe.effectiveness import surface_effectiveness
from dlc.laws.allocation import AllocationConfig, ControlAllocator
al = ControlAllocator(AllocationConfig(effectiveness=surface_effectiveness()))
r = math.radians
for label, failed in (("nominal", {}), ("one elevon failed", {"elevon-left-outer": r(5)})):
    ts = []
    for rep in range(5):
        t0 = time.perf_counter()
        for k in range(2000):
            al.allocate(r(-2), r(3), r(1) + 1e-4 * k, failed=failed)
        ts.append((time.perf_counter() - t0) / 2000 * 1e6)
    print(f"allocation {label}: median {np.median(ts):.1f} us per call (min {min(ts):.1f}, max {max(ts):.1f}, 5 x 2000 calls)")
