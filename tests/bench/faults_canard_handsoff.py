"""Hands off after a surface failure (docs/faults.md §5): LQ/MPC at 600 m / 95 m/s gear down, still air;
STICK (env, default 1) full aft 2-5 s, the fault at FAULT_T s, T s in all. Not a test; run from the project root::

    STICK=0 PYTHONPATH=. python tests/bench/faults_canard_handsoff.py LAW SURFACE KIND FAULT_T T TRIM(0|1) TEST(0|1) [v|x] [ANGLE]

e.g. ``STICK=0 ... mpc canard-right stuck-at 1 40 1 1 x 5`` (canard stuck at +5°, asymmetry trim on).
"""
import sys, numpy as np
from dlc.conditions import InitialConditions
from dlc.flight import fly
from dlc.faults import Fault
from dlc.laws.base import PilotInput
from dlc.surface_stage import SurfaceStage
law, surface, kind = sys.argv[1], sys.argv[2], sys.argv[3]
ft = float(sys.argv[4]); T = float(sys.argv[5]); trim = sys.argv[6] == "1"; ts = sys.argv[7] == "1"
STICK = float(__import__("os").environ.get("STICK", "1"))
def pilot(t0):
    def p(meas):
        t = meas.t_s - t0
        return PilotInput(pitch_stick=-STICK if 2.0 <= t < 5.0 else 0.0)
    return p
ang = float(sys.argv[9]) if len(sys.argv) > 9 else None
st = SurfaceStage([Fault(surface, kind, time_s=ft, **({"angle_deg": ang} if ang is not None else {}))], canard_asymmetry_trim=trim, test_signal=True if ts else None)
fl = fly(InitialConditions(gear_down=True), law, lambda trim_, t0: pilot(t0), T, surface_stage=st)
rec = fl.record
t = np.asarray(rec["t_s"]) - rec["t_s"][0]; phi = np.degrees(np.asarray(rec["phi_rad"]))
m = t >= ft + 5.0
print(f"{law} {surface} {kind} fault {ft} trim={trim} test={ts}: events {[(round(e.t_s,3), e.surface, e.kind, e.action) for e in st.events]}; "
      f"max|phi| all {np.max(np.abs(phi)):.2f}, after fault+5 s {np.max(np.abs(phi[m])):.2f}, last 10 s {np.max(np.abs(phi[t > T - 10])):.2f}, final {phi[-1]:.2f}")
if len(sys.argv) > 8:
    print(" ".join(f"{a:.0f}:{b:.1f}" for a, b in zip(t[::120], phi[::120])))
    for k in ("beta_rad", "canard_rad", "r_radps", "p_radps", "gamma_rad", "alpha_rad", "speed_mps"):
        if k in rec.columns if hasattr(rec, "columns") else True:
            try:
                v = np.degrees(np.asarray(rec[k])); print(k, " ".join(f"{b:.2f}" for b in v[::120]))
            except Exception as e:
                print(k, "n/a")
