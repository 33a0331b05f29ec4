"""Sensor channel angles and the guarded auxiliary laws: an angle output stays within π of
the input (ψ = 270° reads 270°, not −90°), and a GuardedLaw engages on its filtered references."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dlc.sensors.channel import Channel
from estimation_test import meas  # the shared sample Measurement


@pytest.mark.parametrize("x", [0.5, math.pi - 0.01, 1.5 * math.pi, 2 * math.pi - 0.01, -1.5 * math.pi])
def test_an_angle_channel_returns_a_value_within_pi_of_its_input(x):
    ch = Channel(np.random.SeedSequence(1), bias=0.01, noise_sd=0.001, wrap=True)
    ch.reset(x)
    for _ in range(20):
        v = ch.sense(x)
        assert abs(v - x) < 0.05  # the bias plus a few noise sd, no 2π jump
    assert v - x == pytest.approx(0.01, abs=0.005)


class _Law:
    name, rate_hz = "aux", 120.0

    def reset(self, meas):
        self.engaged_on = meas

    def update(self, meas, pilot):
        return None


def test_a_guarded_law_engages_on_the_filtered_reference_not_on_the_last_raw_sample():
    """Airspeed 70 m/s ± 1 m/s noise for 3 s (6 τ), then one sample 10 m/s off at engage:
    the law starts on ≈ 70 m/s (the filter: sd ≈ σ·√(Δt/2τ) ≈ 0.09 m/s), the other fields as measured."""
    from dlc.laws.estimation import GuardedLaw

    g = GuardedLaw(_Law(), engage_fields=("speed_mps",), tau_s=0.5)
    rng = np.random.default_rng(3)
    for k in range(360):
        g.observe(meas(t_s=k / 120.0, speed_mps=70.0 + float(rng.standard_normal())))
    g.reset(meas(t_s=3.0, speed_mps=80.0, theta_rad=0.07))
    assert g.law.engaged_on.speed_mps == pytest.approx(70.0, abs=0.5)
    assert g.law.engaged_on.theta_rad == 0.07
    h = GuardedLaw(_Law())  # no engage fields: the sample itself
    h.reset(meas(speed_mps=80.0))
    assert h.law.engaged_on.speed_mps == 80.0
    assert dataclasses.is_dataclass(g.law.engaged_on)
