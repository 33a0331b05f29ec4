"""FlightGear view and real-time pacing wiring: the packet's rudder field, the pacer's
resynchronisation and its overrun threshold at a real-time factor."""

from __future__ import annotations

import math

import pytest


def test_the_rudder_field_is_the_rudder_over_its_own_travel():
    """FGNetFDM's rudder = JSBSim's fcs/rudder-pos-norm = rudder / 30° (docs/interface.md:
    rudder ±30°; the elevons' 28.72° is a different travel)."""
    from dlc import properties as P
    from dlc.conditions import InitialConditions
    from dlc.laws.base import PilotInput
    from dlc.sim import Simulator

    sim = Simulator()
    tr = sim.trim(InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False))
    sim.set_laws([])
    sim.set_pilot(PilotInput(pedal=0.8, throttle_lever=tr.throttle_norm))
    sim.run(1.0)
    rudder_deg = sim.read(P.RUDDER_POS_DEG)
    assert abs(rudder_deg) > 2.0
    assert sim.read(P.FG_RUDDER_POS_NORM) == pytest.approx(rudder_deg / 30.0, rel=1e-6)


def _fake_pacer(factor, resync_s=0.5):
    from dlc.realtime import Pacer

    now = [0.0]
    slept = []

    def sleep(s):
        slept.append(s)
        now[0] += s

    return Pacer(factor, resync_s=resync_s, clock=lambda: now[0], sleep=sleep), now, slept


def test_after_a_long_lag_the_schedule_restarts_instead_of_fast_forwarding():
    """1 s behind at real time (> resync 0.5 s): the frame is counted as a resync and the
    next frame is due 1/120 s after it (a sleep), not 1 s in the past (no sleep, catch-up)."""
    p, now, slept = _fake_pacer(1.0)
    p.wait(0.0)
    now[0] += 1.0  # the loop stalled for a second
    p.wait(1.0 / 120.0)
    assert p.resyncs == 1 and p.overruns == 1
    p.wait(2.0 / 120.0)
    assert slept and slept[-1] == pytest.approx(1.0 / 120.0)
    q, now, slept = _fake_pacer(1.0)
    q.wait(0.0)
    now[0] += 0.3  # 0.3 s behind: below the resync threshold, the schedule keeps its origin
    q.wait(1.0 / 120.0)
    q.wait(2.0 / 120.0)
    assert q.resyncs == 0 and slept == []


@pytest.mark.parametrize("factor", [1.0, 4.0])
def test_an_overrun_is_one_frame_of_the_paced_clock(factor):
    """A frame is 1/120 s / factor of wall time: 1.5 frames late is an overrun, 0.5 is not."""
    frame = 1.0 / (120.0 * factor)
    p, now, _ = _fake_pacer(factor)
    p.wait(0.0)
    now[0] = frame + 0.5 * frame  # frame 1 arrives half a frame late
    p.wait(1.0 / 120.0)
    assert p.overruns == 0
    now[0] = 2 * frame + 1.5 * frame  # frame 2 arrives 1.5 frames late
    p.wait(2.0 / 120.0)
    assert p.overruns == 1 and p.max_lag_s == pytest.approx(1.5 * frame)
    assert math.isclose(p.summary()["factor"], factor)
