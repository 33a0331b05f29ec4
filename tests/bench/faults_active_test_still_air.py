"""Still air, hands off, with / without the active test (docs/faults.md §2b): the symmetric canard and
elevator rate RMS (what tests/bench/sensors_still_air.py reports) and each surface's own rate RMS
(from fcs/<surface>-pos-deg). Not a test; run from the project root::

    PYTHONPATH=. python tests/bench/faults_active_test_still_air.py --law lq|mpc [--set typical] [--seed 1] [--test]
"""
import argparse, numpy as np
from dlc.analysis.activity import surface_activity
from dlc.conditions import InitialConditions
from dlc.flight import fly
from dlc.laws.base import PilotInput
from dlc.surface_stage import SurfaceStage
ap = argparse.ArgumentParser(); ap.add_argument("--law", default="lq"); ap.add_argument("--set", default="typical")
ap.add_argument("--seed", type=int, default=1); ap.add_argument("--test", action="store_true"); ap.add_argument("--duration-s", type=float, default=20.0)
a = ap.parse_args()
st = SurfaceStage((), test_signal=True if a.test else None)
pos = []
orig_bind = st.bind
def bind(sim):
    step = orig_bind(sim)
    def wrapped():
        ok = step(); pos.append([gp() for (_, _, gp) in st._pairs[:6]]); return ok
    return wrapped
st.bind = bind
rec = fly(InitialConditions(gear_down=True), a.law, PilotInput(), a.duration_s, sensors=a.set, seed=a.seed, surface_stage=st).record
act = surface_activity(rec)
P = np.array(pos); rates = np.diff(P, axis=0) * 120.0
rr = np.sqrt(np.mean(rates ** 2, axis=0))
print(f"{a.law} {a.set} seed {a.seed} test={a.test}: canard rate RMS {act['canard_rate_rms_dps']:.2f} deg/s, elevator {act['elevator_rate_rms_dps']:.2f}, "
      f"gamma sd {np.degrees(np.std(rec['gamma_rad'])):.3f} deg, per-surface rate RMS {np.round(rr, 2).tolist()}, false alarms {st.false_alarms}")
