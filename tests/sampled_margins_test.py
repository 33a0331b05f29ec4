"""The sampled-data margin model (dlc.analysis.margins.sampled_loop_*): the sensor channel's
discrete lag and hold as the simulator runs them, checked against their derivation."""

import math

import numpy as np
import pytest

from dlc.analysis import margins as M
from dlc.laws.lq import LQConfig, design_lq
from dlc.reference_model import buildup_model
from dlc.sensors import sensor_config
from dlc.sensors.channel import Channel

MODEL = buildup_model()
T = 1.0 / 120.0
OMEGA = np.logspace(-1, math.log10(0.999 * math.pi * 120.0), 500)


def test_typical_sensor_terms_and_equivalent_delay():
    """typical INS: lag 10 ms, 60 Hz → a = 1 − e^(−Δt/τ), d = 2; delay Δt (½ + (1 − a)/a + ½)."""
    a, d = M.sampled_sensor_terms(sensor_config("typical"))
    a_ref = 1.0 - math.exp(-T / 0.01)
    assert a == pytest.approx(a_ref, rel=1e-12) and d == 2
    assert M.sampled_equivalent_delay_s(a, d) == pytest.approx(T * (1.0 + (1.0 - a_ref) / a_ref), rel=1e-12)
    assert 0.0145 < M.sampled_equivalent_delay_s(a, d) < 0.0150  # not the 22.5 ms of the Padé model
    assert M.sampled_sensor_terms(sensor_config("ideal")) == (1.0, 1)


def test_sensor_transfer_matches_the_simulated_channel():
    """The LTI part of the channel model in the margins (lag · averaged hold) against a sine run
    through the simulator's own Channel (no noise): the fundamental's phase agrees."""
    sens = sensor_config("typical")
    a, d = M.sampled_sensor_terms(sens)
    w = 8.8  # near the worst-margin frequency
    ch = Channel(np.random.SeedSequence(0), divisor=d, a=a)
    n = 120 * 40
    t = np.arange(n) * T
    x = np.sin(w * t)
    ch.reset(0.0)
    y = np.array([ch.sense(v) for v in x])
    k = slice(120 * 10, n)  # after the start
    c = np.exp(-1j * w * t[k])
    ratio = np.sum(y[k] * c) / np.sum(x[k] * c)
    zi = np.exp(-1j * w * T)
    model = a / (1.0 - (1.0 - a) * zi) * np.mean([zi**i for i in range(d)])
    assert abs(np.angle(ratio) - np.angle(model)) < math.radians(0.3)
    assert abs(abs(ratio) - abs(model)) < 0.01
    # and that phase is the one of the equivalent delay minus the command's half step
    assert -np.angle(model) / w == pytest.approx(M.sampled_equivalent_delay_s(a, d) - T / 2, rel=0.03)


def test_exact_signals_sampled_loop_equals_the_half_step_pade_model():
    """Two independent models of the ideal 120 Hz loop: the ZOH-discretised loop with the law's
    backward-Euler integrators, and the continuous loop with half a step of Padé delay."""
    des = design_lq(MODEL, LQConfig())
    s = M.sampled_loop_margins(des, None, omega=OMEGA)
    c = M.margins(des, omega=np.logspace(-1, 2.5, 500), delay_s=T / 2)
    assert s["closed_loop_stable"]
    assert s["gain_margin_db"] == pytest.approx(c.disk_gain_margin_db, abs=0.05)
    assert s["phase_margin_deg"] == pytest.approx(c.disk_phase_margin_deg, abs=0.3)


def test_typical_sampled_loop_is_the_equivalent_delay_and_above_the_pade_model():
    sens = sensor_config("typical")
    des = design_lq(MODEL, LQConfig(sensors=sens))
    s = M.sampled_loop_margins(des, sens, omega=OMEGA)
    eq = M.margins(des, omega=np.logspace(-1, 2.5, 500), delay_s=s["equivalent_delay_s"])
    old = M.margins(des, omega=np.logspace(-1, 2.5, 500), delay_s=M.sensor_delay_s(sens) + T / 2)
    assert s["closed_loop_stable"]
    assert s["gain_margin_db"] == pytest.approx(eq.disk_gain_margin_db, abs=0.1)
    assert s["gain_margin_db"] > old.disk_gain_margin_db + 0.3
