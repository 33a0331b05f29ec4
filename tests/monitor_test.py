"""Actuator monitor (dlc.laws.monitor) on synthetic actuators: pure, no JSBSim."""

import math

import numpy as np
import pytest

from dlc.laws.monitor import MonitorConfig, SurfaceMonitor

DT = 1.0 / 120.0
TAU = 0.05


class Plant:
    """A synthetic actuator written independently of the monitor: the rate limit and the
    first-order lag integrated in continuous time (20 Euler sub-steps per frame, command
    held), with optional faults from ``t_fault``."""

    def __init__(self, lo, hi, rate, pos=0.0, fault=None, t_fault=0.0, angle=0.0, factor=0.5,
                 direction=1.0, trail=lambda t: -6.6, noise_deg=0.0, seed=0, tau=TAU):
        self.lo, self.hi, self.rate, self.y, self.r = lo, hi, rate, pos, pos
        self.fault, self.t_fault, self.angle, self.factor, self.dir, self.trail = fault, t_fault, angle, factor, direction, trail
        self.noise, self.rng = noise_deg, np.random.default_rng(seed)
        self.tau = tau

    def step(self, t, cmd):
        active = self.fault is not None and t >= self.t_fault
        kind = self.fault if active else None
        c = min(max(cmd, self.lo), self.hi)
        rate, tau = self.rate, self.tau
        if kind == "stuck":
            return self.y + self.noise * self.rng.standard_normal()
        if kind == "stuck-at":
            c = self.angle
        elif kind == "runaway":
            c = self.hi if self.dir > 0 else self.lo
        elif kind == "slow":
            rate = self.rate * self.factor
        elif kind == "floating":
            c, rate, tau = self.trail(t), 1000.0, 0.1
        n = 20
        h = DT / n
        for _ in range(n):
            self.r += min(max(c - self.r, -rate * h), rate * h)
            self.y += h / tau * (self.r - self.y)
        self.y = min(max(self.y, self.lo), self.hi)
        return self.y + self.noise * self.rng.standard_normal()


def full_stick_steps(t):
    """Full-travel command steps every 0.6 s (−25 … +25°), rate-limited by the actuator."""
    return 25.0 if int(t / 0.6) % 2 else -25.0


def turbulence_like(seed, n):
    """Random commands: low-passed white noise (σ ≈ 8°) plus random steps."""
    rng = np.random.default_rng(seed)
    x, out = 0.0, []
    for k in range(n):
        x += DT / 0.3 * (-x + 20.0 * rng.standard_normal())
        out.append(x + (5.0 if rng.random() < 0.02 else 0.0))
    return out


def run(surface, cmd_of_t, duration_s, lag_frames=0, config=None, **plant_kw):
    from dlc.laws.monitor import NOMINAL_LIMITS
    lo, hi, rate = NOMINAL_LIMITS[surface]
    p = Plant(lo, hi, rate, **plant_kw)
    mon = SurfaceMonitor(config, surfaces=(surface,))
    mon.reset({surface: p.y})
    cmds = []
    for k in range(int(round(duration_s / DT))):
        t = (k + 1) * DT
        c = cmd_of_t(t) if callable(cmd_of_t) else cmd_of_t[k]
        cmds.append(c)
        y = p.step(t, c)
        c_seen = cmds[max(0, len(cmds) - 1 - lag_frames)]  # a mis-paired command (sample-and-hold offset)
        mon.update(t, {surface: c_seen}, {surface: y})
    return mon.failures.get(surface), mon


@pytest.mark.parametrize("surface", ["canard-left", "elevon-right-outer", "rudder"])
@pytest.mark.parametrize("lag_frames", [0, 1])
def test_no_false_alarm_full_stick_and_random(surface, lag_frames):
    f, _ = run(surface, full_stick_steps, 6.0, lag_frames=lag_frames, noise_deg=0.05)
    assert f is None
    for seed in range(3):
        f, _ = run(surface, turbulence_like(seed, 1200), 10.0, lag_frames=lag_frames, noise_deg=0.05, seed=seed)
        assert f is None


def sine(t):
    return 8.0 * math.sin(2 * math.pi * 0.5 * t)


@pytest.mark.parametrize("kind,expected,plant_kw,cmd", [
    ("stuck", "stuck", {}, sine),
    ("stuck-at", "stuck", {"angle": 5.0}, lambda t: 0.0),
    ("runaway", "runaway", {"direction": 1.0}, sine),
    ("runaway", "runaway", {"direction": -1.0}, lambda t: 0.0),
    ("floating", "floating", {"trail": lambda t: -6.6 + 2.0 * math.sin(3 * t)}, lambda t: 0.0),
    # reduced rate: detectable when the command asks for a fast move (a ±10° square wave
    # that flips at the fault; the slow-actuator envelope covers the tail of a move begun
    # before it)
    ("slow", "slow", {"factor": 0.3}, lambda t: 10.0 * math.copysign(1.0, math.sin(2 * math.pi * 0.5 * (t - 0.3)))),
])
@pytest.mark.parametrize("surface", ["canard-right", "elevon-left-inner"])
def test_detects_each_kind_within_half_a_second(kind, expected, plant_kw, cmd, surface):
    t_fault = 1.3
    f, mon = run(surface, cmd, 3.0, fault=kind, t_fault=t_fault, **plant_kw)
    assert f is not None, kind
    assert t_fault <= f.t_s <= t_fault + 0.5
    final_kind = mon.kinds()[surface]
    assert expected in (f.kind, final_kind), (f.kind, final_kind)
    # the position estimate is the measured position
    assert mon.failed_positions_rad()[surface] == pytest.approx(math.radians(mon.monitors[surface].position_deg))


@pytest.mark.parametrize("surface", ["canard-left", "elevon-right-outer", "rudder"])
@pytest.mark.parametrize("tau_s", [1.5 * TAU, 2.0 * TAU])
@pytest.mark.parametrize("lag_frames", [0, 1])
def test_no_false_alarm_slower_actuator(surface, tau_s, lag_frames):
    """Issue 9: an actuator twice as slow (time constant 2τ, or between) is a parameter
    uncertainty the laws fly on, not a failure."""
    f, _ = run(surface, full_stick_steps, 6.0, lag_frames=lag_frames, noise_deg=0.05, tau=tau_s)
    assert f is None
    for seed in range(3):
        f, _ = run(surface, turbulence_like(seed, 1200), 10.0, lag_frames=lag_frames, noise_deg=0.05, seed=seed,
                   tau=tau_s)
        assert f is None


def test_nominal_only_model_declares_the_slow_actuator_failed():
    """The check above can fail: with the nominal model alone (tau_max_factor 1, the first
    monitor) a 2τ actuator lags a rate-limited step by R·τ = 2.8° and is declared failed."""
    f, _ = run("elevon-right-outer", full_stick_steps, 6.0, tau=2.0 * TAU, config=MonitorConfig(tau_max_factor=1.0))
    assert f is not None


def test_envelope_excess_small_for_intermediate_tau():
    """Between τ and 2τ the output may leave the envelope (a short pulse); by little."""
    from dlc.laws.monitor import NOMINAL_LIMITS
    worst = 0.0
    for seed in range(3):
        p = Plant(*NOMINAL_LIMITS["elevon-left-inner"], tau=1.5 * TAU)
        mon = SurfaceMonitor(surfaces=("elevon-left-inner",))
        mon.reset({"elevon-left-inner": 0.0})
        for k, c in enumerate(turbulence_like(seed, 1200)):
            t = (k + 1) * DT
            mon.update(t, {"elevon-left-inner": c}, {"elevon-left-inner": p.step(t, c)})
            worst = max(worst, abs(mon.monitors["elevon-left-inner"].residual_deg))
    assert worst < 0.5 * MonitorConfig().threshold_deg


def ramp_from(t0, rate_dps):
    return lambda t: 0.0 if t < t0 else rate_dps * (t - t0)


@pytest.mark.parametrize("kind,plant_kw,cmd", [
    ("stuck", {}, ramp_from(1.3, 10.0)),  # stuck at trim, then the command moves at 10 °/s
    ("stuck", {}, sine),
    ("stuck-at", {"angle": 5.0}, lambda t: 0.0),
    ("runaway", {"direction": 1.0}, lambda t: 0.0),
    ("floating", {"trail": lambda t: -6.6 + 2.0 * math.sin(3 * t)}, lambda t: 0.0),
])
@pytest.mark.parametrize("tau_s", [TAU, 2.0 * TAU])
def test_detection_within_half_a_second_with_the_envelope(kind, plant_kw, cmd, tau_s):
    """Detection ≤ 0.5 s with the slow-actuator envelope, on a nominal and on a 2τ actuator."""
    t_fault = 1.3
    f, _ = run("elevon-left-inner", cmd, 3.0, fault=kind, t_fault=t_fault, tau=tau_s, **plant_kw)
    assert f is not None, kind
    assert t_fault <= f.t_s <= t_fault + 0.5, f.t_s - t_fault


def test_stuck_at_five_kind_settles_to_stuck():
    f, mon = run("elevon-left-outer", lambda t: 0.0, 2.0, fault="stuck-at", t_fault=0.5, angle=5.0)
    assert f is not None and mon.kinds()["elevon-left-outer"] == "stuck"
    assert math.degrees(mon.failed_positions_rad()["elevon-left-outer"]) == pytest.approx(5.0, abs=0.05)


def test_config_ranges():
    with pytest.raises(ValueError, match="threshold_deg"):
        MonitorConfig(threshold_deg=0.0)
    with pytest.raises(ValueError, match="tau_max_factor"):
        MonitorConfig(tau_max_factor=0.5)
    with pytest.raises(ValueError, match="persistence_frames"):
        MonitorConfig(persistence_frames=2.5)
