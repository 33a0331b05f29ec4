"""Step metrics on synthetic signals with known answers (computed analytically)."""

import math

import numpy as np
import pytest

from dlc.analysis.step_metrics import saturation_time, step_metrics, with_saturation
from dlc.laws.base import SurfaceLimits


def first_order(T=1.5, t_step=2.0, amp=3.0, dt=0.001, t_end=30.0):
    t = np.arange(0.0, t_end, dt)
    y = np.where(t >= t_step, amp * (1 - np.exp(-(t - t_step) / T)), 0.0)
    return t, y


def test_first_order_exact_values():
    T = 1.5
    t, y = first_order(T)
    m = step_metrics(t, y, 2.0, final=3.0)
    assert m.tau_s == pytest.approx(-T * math.log(1 - 0.63), abs=2e-3)
    assert m.rise_time_s == pytest.approx(T * math.log(9.0), abs=2e-3)  # 10-90 %: T ln 9
    assert m.overshoot_pct == pytest.approx(0.0)
    assert m.settling_time_s == pytest.approx(-T * math.log(0.05), abs=2e-3)


def test_default_final_value_from_tail_and_negative_step():
    t, y = first_order(amp=-2.0)
    m = step_metrics(t, y + 1.0, 2.0)  # offset start, final from the tail
    assert m.final_value == pytest.approx(-2.0, rel=1e-4)
    assert m.tau_s == pytest.approx(-1.5 * math.log(0.37), abs=2e-3)


def test_second_order_overshoot():
    zeta, wn = 0.5, 2.0
    t = np.arange(0.0, 20.0, 0.0005)
    wd = wn * math.sqrt(1 - zeta**2)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t))
    m = step_metrics(t, y, 0.0, final=1.0)
    assert m.overshoot_pct == pytest.approx(100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)), abs=0.05)
    # settled: after Ts the signal stays in the 5 % band, just before it does not
    i = np.searchsorted(t, m.settling_time_s)
    assert np.all(np.abs(y[i:] - 1) <= 0.05 + 1e-9)
    assert abs(y[i - 2] - 1) > 0.05


def test_dtheta_and_not_reached():
    t = np.linspace(0, 10, 1001)
    y = np.where(t > 1, 0.5 * (t - 1) / 9, 0.0)  # reaches only half the final value
    th = np.radians(0.2 * np.sin(t))
    m = step_metrics(t, y, 1.0, final=1.0, theta_rad=th)
    assert math.isnan(m.tau_s) and math.isnan(m.settling_time_s)
    assert m.max_abs_dtheta_deg == pytest.approx(np.max(np.abs(0.2 * np.sin(t[t >= 1]) - 0.2 * np.sin(1.0))), abs=1e-3)
    assert m.to_dict()["tau_s"] is None


def test_saturation_time():
    lim = SurfaceLimits()
    t = np.arange(0, 10, 0.01)
    c = np.where(t < 3, 0.0, np.radians(25.0))  # at the upper limit from 3 s
    c = np.minimum(np.radians(56.0) * np.maximum(t - 2.0, 0), np.radians(25.0))  # ramps at the rate limit, then holds
    e = np.zeros_like(t)
    ts = saturation_time(t, c, lim.lower_rad[0], lim.upper_rad[0], lim.rate_radps)
    assert ts == pytest.approx(8.0, abs=0.05)  # ramp from 2 s (rate-saturated) then position-saturated
    m = with_saturation(step_metrics(t, c, 1.0, final=float(c[-1])), t, c, e, lim, 1.0)
    assert m.canard_saturation_time_s == pytest.approx(8.0, abs=0.05)
    assert m.elevator_saturation_time_s == pytest.approx(0.0)
    assert m.saturation_time_s == pytest.approx(8.0, abs=0.05)


def test_validation():
    t, y = first_order()
    with pytest.raises(ValueError, match="t_step_s"):
        step_metrics(t, y, 100.0)
    with pytest.raises(ValueError, match="final"):
        step_metrics(t, y, 2.0, final=0.0)
    with pytest.raises(ValueError, match="same length"):
        step_metrics(t, y[:-1], 2.0)
