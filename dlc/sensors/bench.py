"""Per-call cost of :meth:`dlc.sensors.Sensors.sense` (``python -m dlc.sensors.bench``).

Interleaved repeats of: the baseline ``Measurement(*values)`` (the loop builds
one Measurement per step already), ``ideal`` (the regression path), ``typical``
and ``degraded`` (with a time-varying truth so that every unit samples at its
rate; the compiled step, :mod:`dlc.sensors.kernel`) and ``typical`` through the
Python channels (``Sensors._sense_python``, the reference of the compiled step). Prints the median and the spread (min … max) of the per-call time and
the ratio to the baseline measured in the same run.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import fields

from dlc.laws.base import Measurement
from dlc.sensors.config import sensor_config
from dlc.sensors.suite import Sensors

_VALUES = (0.0, 0.1, 0.0, 0.01, 0.0, 0.0, 0.05, 0.0, 1.0, -0.05, 1.0, 70.0, 68.0, 0.2, 3000.0, 500.0, 300.0,
           -3.5, 0.0, 0.0, 1.0, 0.1, 0.0, 0.0, 0.5, False)


def _truths(n: int) -> list[Measurement]:
    names = [f.name for f in fields(Measurement)]
    out = []
    for k in range(n):
        v = list(_VALUES)
        v[names.index("t_s")] = k / 120.0
        v[names.index("alpha_rad")] = 0.1 + 1e-4 * (k % 17)
        v[names.index("q_radps")] = 1e-3 * (k % 5)
        out.append(Measurement(*v))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=12000, help="calls per repeat (default 12000 = 100 s of flight)")
    ap.add_argument("--repeats", type=int, default=7, help="interleaved repeats (default 7)")
    args = ap.parse_args(argv)
    truths = _truths(args.calls)
    cases = {"baseline Measurement(*v)": None}
    for name in ("ideal", "typical", "degraded", "typical, Python channels"):
        s = Sensors(sensor_config(name.split(",")[0]), seed=1)
        s.reset(truths[0])
        cases[name] = s
    times: dict[str, list[float]] = {k: [] for k in cases}
    for _ in range(args.repeats):
        for name, s in cases.items():
            t0 = time.perf_counter()
            if s is None:
                for m in truths:
                    Measurement(*_VALUES)
            else:
                sense = s._sense_python if "Python" in name else s.sense
                for m in truths:
                    sense(m)
            times[name].append((time.perf_counter() - t0) / args.calls * 1e6)
    base = statistics.median(times["baseline Measurement(*v)"])
    print(f"{'case':28s} {'median µs/call':>15s} {'min … max':>16s} {'× baseline':>11s}")
    for name, ts in times.items():
        med = statistics.median(ts)
        print(f"{name:28s} {med:15.2f} {min(ts):7.2f} … {max(ts):6.2f} {med / base:11.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
