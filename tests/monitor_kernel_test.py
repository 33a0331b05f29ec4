"""The seven monitors as one compiled call (dlc.laws.monitor_kernel.MonitorBank) against the
ActuatorMonitor objects' Python updates: the same state after every frame, the same
declarations in the same frame; and a flight whose fault the compiled bank declares."""

from __future__ import annotations

import math
import random

import pytest

from dlc.laws.monitor import (NOMINAL_LIMITS, SURFACES, ActiveTestConfig, ActiveTestSignal, Failure, MonitorConfig,
                              SurfaceMonitor)
from dlc.laws.monitor_kernel import MonitorBank, bank_step

_E = [  # (Cm, CL, Cl, Cn) × 6: a made-up effectiveness with the signs of the aircraft's
    [0.9, 0.9, -0.5, -0.6, -0.5, -0.6],
    [0.4, 0.4, 0.7, 0.8, 0.7, 0.8],
    [0.05, -0.05, 0.3, 0.45, -0.3, -0.45],
    [0.02, -0.02, -0.03, -0.05, 0.03, 0.05],
]

_SLOTS = ("r", "y", "y2", "y3", "count", "position_deg", "residual_deg", "c", "test_residual_deg", "tcount", "hist",
          "failure", "kind", "free")
_LOCKIN = ("buf", "k", "si", "sq", "sd", "full", "amp_deg", "ratio")


def _actuator(limits, dt=1.0 / 120.0, tau=0.05):
    """An actuator written independently of the monitor: clamp, rate limit, Tustin lag."""
    lo, hi, rate = limits
    st = {"r": 0.0, "y": 0.0}
    a, b = (dt / tau) / (2.0 + dt / tau), (2.0 - dt / tau) / (2.0 + dt / tau)

    def step(u):
        u = min(max(u, lo), hi)
        r0 = st["r"]
        r = r0 + min(max(u - r0, -rate * dt), rate * dt)
        st["y"] = a * (r + r0) + b * st["y"]
        st["r"] = r
        return st["y"]
    return step


def _state(m):
    out = {k: getattr(m, k) for k in _SLOTS}
    out["lockin"] = None if m.lockin is None else {k: getattr(m.lockin, k) for k in _LOCKIN}
    return out


def _same(a, b) -> bool:
    """Equal, NaN equal to NaN, ints and floats by value and type."""
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    return type(a) is type(b) and a == b


def _run(seed, frames, *, fault=None, nan_pos_at=None, nan_cmd_at=None, test_on=lambda k: True, cfg=None, tcfg=None):
    """Fly the seven surfaces through a random command sequence twice: Python objects, compiled
    bank. Returns (declared frame and failures of each; frames compared)."""
    rnd = random.Random(seed)
    cfg = cfg or MonitorConfig()
    tcfg = tcfg or ActiveTestConfig()
    ref, mon = SurfaceMonitor(cfg), SurfaceMonitor(cfg)
    acts = {n: _actuator(NOMINAL_LIMITS[n]) for n in SURFACES}
    ref.reset({n: 0.0 for n in SURFACES})
    mon.reset({n: 0.0 for n in SURFACES})
    bank = MonitorBank([mon.monitors[n] for n in SURFACES], tcfg)
    sig_r, sig_b = ActiveTestSignal(tcfg, _E), ActiveTestSignal(tcfg, _E)
    bank.set_test_signal(sig_b)
    bank.load()
    u = {n: 0.0 for n in SURFACES}
    prev_test = False
    out = {"ref": None, "bank": None}
    for k in range(frames):
        for n in SURFACES:  # a random walk with jumps (rate-limited moves) and stop hits
            u[n] += rnd.gauss(0.0, 0.8) + (rnd.choice((-20.0, 20.0)) if rnd.random() < 0.01 else 0.0)
            lo, hi, _ = NOMINAL_LIMITS[n]
            u[n] = min(max(u[n], lo - 5.0), hi + 5.0)
        on = test_on(k)
        d = dq = None
        if on:
            d, dq = sig_r.next()
            sig_b.next()
        cmd = {n: u[n] + (d[i] if on and i < 6 else 0.0) for i, n in enumerate(SURFACES)}
        pos = {}
        for n in SURFACES:
            y = acts[n](cmd[n])
            if fault is not None and n == fault[0] and k >= fault[1]:
                y = fault[2]
            pos[n] = y + rnd.gauss(0.0, 0.002)
        if nan_pos_at is not None and k >= nan_pos_at[1]:
            pos[nan_pos_at[0]] = math.nan
        if nan_cmd_at is not None and k in nan_cmd_at[1]:
            cmd[nan_cmd_at[0]] = math.nan
        # the Python objects, as SurfaceStage._step calls them
        new_r = []
        for n in SURFACES:
            f = ref.monitors[n].update(0.0, cmd[n], pos[n])
            if f is not None:
                new_r.append(f)
        if on:
            for i, n in enumerate(SURFACES[:6]):
                f = ref.monitors[n].test(0.0, d[i], dq[i], tcfg)
                if f is not None:
                    new_r.append(f)
        elif prev_test:
            for n in SURFACES[:6]:
                ref.monitors[n].test_pause()
        # the compiled bank
        mode = 1 if on else (2 if prev_test else 0)
        args = [v for n in SURFACES for v in (cmd[n], pos[n])]
        hit = bank_step(*args, mode, sig_b.sn if on else 0.0, sig_b.cs if on else 0.0, bank.S)
        bank.store()
        mons = [mon.monitors[n] for n in SURFACES]
        new_b = []
        if hit:
            flags = bank.flags()
            new_b = [mons[i].declare_by_residual(0.0) for i in range(7) if flags[i] == 1]
            new_b += [mons[i].declare_by_test(0.0) for i in range(7) if flags[i] == 2]
        for n in SURFACES:
            assert _same(_state(ref.monitors[n]), _state(mon.monitors[n])), (seed, k, n)
        assert new_r == new_b, (seed, k)
        assert bool(hit) == bool(new_r)
        if new_r:
            out = {"frame": k, "failures": new_r}
            return out
        prev_test = on
    return {"frame": None, "failures": []}


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_healthy_surfaces_the_bank_keeps_the_objects_state_bit_for_bit(seed):
    """1500 frames, the test signal on, off (the lock-ins pause) and on again: no declaration,
    every monitor's state (model, counters, history, lock-in sums and ring) equal after every frame."""
    out = _run(seed, 1500, test_on=lambda k: not 500 <= k < 620)
    assert out["frame"] is None


def test_a_stuck_surface_is_declared_in_the_same_frame_with_the_same_failure():
    out = _run(4, 2000, fault=("elevon-left-outer", 300, 2.0))
    assert out["frame"] is not None and out["frame"] >= 300
    assert [f.surface for f in out["failures"]] == ["elevon-left-outer"]
    assert isinstance(out["failures"][0], Failure)


def test_a_stuck_surface_near_its_command_is_declared_by_the_lock_in():
    """Stuck where the slowly moving command stays: the residual stays small, the lock-in sees it."""
    cfg = MonitorConfig(threshold_deg=10.0)  # the residual path cannot declare it
    rnd_free = _run(5, 3000, fault=("canard-right", 200, 0.0), cfg=cfg)
    assert rnd_free["frame"] is not None
    assert rnd_free["failures"][0].surface == "canard-right"


def test_a_lost_position_signal_and_non_finite_commands():
    out = _run(6, 800, nan_pos_at=("rudder", 250), nan_cmd_at=("elevon-right-inner", {10, 11, 12, 100}))
    assert out["frame"] is not None and 250 <= out["frame"] <= 260
    assert [f.surface for f in out["failures"]] == ["rudder"]


def test_no_test_signal():
    out = _run(7, 600, test_on=lambda k: False)
    assert out["frame"] is None


def test_a_flight_whose_fault_the_compiled_bank_declares_equals_the_python_monitors():
    """A fault written into the FCS behind the stage's back (not through its injector, so the
    compiled bank keeps running until it declares): the same record, the same events, the
    same failures as the stage with the Python monitors."""
    import numpy as np

    from dlc.conditions import InitialConditions
    from dlc.faults import Fault, FaultInjector
    from dlc.flight import fly
    from dlc.laws.base import PilotInput
    from dlc.sim import Simulator
    from dlc.surface_stage import SurfaceStage

    ic = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False)
    runs = {}
    for compiled in (True, False):
        sim = Simulator()  # a fresh aircraft each (the fault stays written into the FCS)

        def pilot(trim, t0, _sim=sim):
            inj = FaultInjector([Fault("elevon-left-outer", "stuck", t0 + 2.0)])

            def p(meas):
                inj.apply(_sim, meas.t_s)
                return PilotInput(pitch_stick=0.3 if meas.t_s - t0 > 1.0 else 0.0)
            return p
        st = SurfaceStage(compiled_monitor=compiled)
        fl = fly(ic, "lq", pilot, 5.0, sim=sim, surface_stage=st)
        assert st._bank is None  # compiled: the objects took over at the declaration
        runs[compiled] = (fl.record.as_dict(), fl.events, st.monitor.events)
        sim.close()
    (ra, ea, fa), (rb, eb, fb) = runs[True], runs[False]
    assert ra.keys() == rb.keys()
    for c in ra:
        assert np.array_equal(ra[c], rb[c], equal_nan=True), c
    assert ea == eb and fa == fb
    assert [f.surface for f in fa] == ["elevon-left-outer"]


def test_next_d_is_next_without_the_quadrature():
    a, b = ActiveTestSignal(ActiveTestConfig(), _E), ActiveTestSignal(ActiveTestConfig(), _E)
    for _ in range(100):
        d, _dq = a.next()
        assert b.next_d() == d and (a.sn, a.cs) == (b.sn, b.cs)
