"""The surface-failure wiring beyond the unit tests of monitor, allocation and reversion:
the monitor's actuator model is JSBSim's actuator (residual ≈ 0 in flight), its up/down
persistence counter, a lost position signal, the allocation's pitch/roll error and the
reversion on a non-finite allocation error."""

from __future__ import annotations

import math
from types import SimpleNamespace as NS

import numpy as np
import pytest

from dlc.laws.monitor import MonitorConfig, SurfaceMonitor


def test_the_monitor_model_is_the_jsbsim_actuator_residual_zero_in_a_full_stick_flight():
    """Healthy actuators, LQ, full aft stick 2–5 s then forward: the monitor's nominal model
    (docs/fcs.md §1, Tustin lag of the rate-limited command) follows JSBSim's actuators to
    rounding. (A backward-Euler lag of the same τ would be off by ≈ 0.1° in the moves.)"""
    from dlc.conditions import InitialConditions
    from dlc.flight import fly
    from dlc.laws.base import PilotInput
    from dlc.surface_stage import SurfaceStage

    class Logged(SurfaceStage):
        def bind(self, sim):
            step = super().bind(sim)
            self.worst = 0.0
            self.moved = 0.0

            def logged():
                ok = step()
                for m in self.monitor.monitors.values():
                    self.worst = max(self.worst, abs(m.residual_deg))
                    self.moved = max(self.moved, abs(m.y - m.hist[-2]) * 120.0)
                return ok
            return logged

    def pilot(trim, t0):
        return lambda m: PilotInput(pitch_stick=1.0 if 2.0 <= m.t_s - t0 < 5.0 else (-1.0 if m.t_s - t0 >= 5.0 else 0.0),
                                    roll_stick=0.5 if 6.0 <= m.t_s - t0 < 7.0 else 0.0)

    st = Logged()
    ic = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False)
    fly(ic, "lq", pilot, 8.0, surface_stage=st)
    assert st.moved > 20.0  # deg/s: the surfaces did move fast (the model was exercised)
    assert st.worst < 1e-6
    assert st.monitor.events == []


def _monitor(**cfg):
    mon = SurfaceMonitor(MonitorConfig(**cfg), surfaces=("elevon-left-inner",))
    mon.reset({"elevon-left-inner": 0.0})
    return mon


def test_persistence_counter_counts_down_under_the_threshold():
    """Up 1 per frame over the threshold, down 1 per frame under (MonitorConfig docs): a
    measurement off by 3° every other frame never reaches 6; two of three frames do (after
    frame 3j + 1 the count is j + 2: 6 at frame 13). ``SurfaceMonitor.update`` returns the
    failures declared in the frame (a list)."""
    mon = _monitor()
    for k in range(600):
        f = mon.update(k / 120.0, {"elevon-left-inner": 0.0}, {"elevon-left-inner": 3.0 if k % 2 else 0.0})
        assert f == [], k
    mon = _monitor()
    declared = None
    for k in range(60):
        f = mon.update(k / 120.0, {"elevon-left-inner": 0.0}, {"elevon-left-inner": 0.0 if k % 3 == 2 else 3.0})
        if f:
            declared = k
            break
    assert declared == 13


def test_a_lost_position_signal_is_declared_after_the_persistence():
    mon = _monitor(persistence_frames=6)
    for k in range(30):
        mon.update(k / 120.0, {"elevon-left-inner": 0.0}, {"elevon-left-inner": 0.0})
    declared = None
    for k in range(30, 60):
        if mon.update(k / 120.0, {"elevon-left-inner": 0.0}, {"elevon-left-inner": math.nan}):
            declared = k
            break
    assert declared == 35  # the sixth frame without a position
    assert math.isfinite(mon.failed_positions_rad()["elevon-left-inner"])  # the last position held


def test_allocation_pitch_roll_error_is_the_pitch_and_roll_rows():
    """``last["pitch_roll_error"]`` = max(|e_Cm|, |e_Cl|) of the normalised virtual error
    e = S·B·(u − u_mix), S = 1/‖row‖, recomputed here from the returned commands; the lift
    row is left out (a lift shortfall alone does not revert)."""
    from dlc.airframe.effectiveness import surface_effectiveness
    from dlc.laws.allocation import SURFACES, AllocationConfig, ControlAllocator

    B = np.array(surface_effectiveness())
    al = ControlAllocator(AllocationConfig(effectiveness=B))
    failed = {"elevon-left-inner": math.radians(20.0), "elevon-left-outer": math.radians(20.0),
              "elevon-right-inner": math.radians(-5.0)}
    demand = (math.radians(-4.0), math.radians(6.0), math.radians(-3.0))
    for _ in range(240):  # let the rate box settle
        u = al.allocate(*demand, failed=failed)
    uu = np.array([u[s] for s in SURFACES])
    e = (B @ (uu - al.mix(*demand))) / np.linalg.norm(B, axis=1)
    assert abs(e[1]) > 1e-3 and abs(abs(e[1]) - abs(e[2])) > 1e-3  # the rows differ: the test can tell them apart
    assert al.last["pitch_roll_error"] == pytest.approx(max(abs(e[0]), abs(e[2])), rel=1e-6, abs=1e-9)
    assert al.last["virtual_error"] == pytest.approx(float(np.linalg.norm(e)), rel=1e-6, abs=1e-9)


def test_a_non_finite_allocation_error_reverts_like_a_large_one():
    from dlc.laws.reversion import ReversionConfig, ReversionPolicy

    pol = ReversionPolicy(ReversionConfig(unabsorbed_time_s=0.5))
    pol.update(0.0, [NS(surface="elevon-right-outer", kind="runaway")], 0.0)
    events = []
    for k in range(1, 121):
        events += pol.update(k / 120.0, [], math.nan)
    assert pol.reverted and [e.action for e in events] == ["revert"]
    assert 0.5 - 1e-9 <= events[0].t_s <= 0.5 + 1.0 / 120.0  # just over 0.5 s (60 or 61 frames: float sum of dt)
