"""The LQ's gust feed-forward with the accelerometer's wind α (``LQConfig.sensed_nz_wind``, issue 14).

A short closed loop on the BUILDUP §12 short-period model (no JSBSim): the wind α enters the forces
(α_air = α_ground + α_w), the vane reads α_air at the nose through its lag, the accelerometer the
kinematic n_z = 1 + (V/g)(q − α̇_ground) (independent of the law's own n_z model)."""

import dataclasses
import math

import numpy as np
import pytest

from dlc.analysis.linear_sim import LinearTrim, measurement_from_linear
from dlc.laws.base import PilotInput
from dlc.laws.lq import LQConfig, LQLaw, design_lq
from dlc.reference_model import buildup_model
from dlc.sensors import sensor_config

MODEL = buildup_model()
G = 9.80665


def _fly_gust(cfg, amp_deg=0.5, t_gust=3.0, width_s=1.0, duration=9.0, vane_lag_s=None):
    """The law in the loop for ``duration`` s at 120 Hz with a 1 − cos wind-α pulse of ``amp_deg``
    from ``t_gust``: returns (t, wind α estimate of the law, true wind α, height error [m])."""
    d = design_lq(MODEL, cfg)
    law = LQLaw(d)
    trim = LinearTrim()
    sens = cfg.sensors
    V = trim.speed_mps
    A, B = np.asarray(d.model.A, float), np.asarray(d.model.B, float)
    lag_v = sens.alpha_vane.lag_s if sens is not None else 0.0
    lever = sens.alpha_vane.lever_arm_m if sens is not None else 0.0
    tau_a, sub = 0.05, 10
    dt = law.dt_s
    h = dt / sub
    x = np.zeros(3)  # α_ground, q, θ (deviations)
    surf = np.array([trim.canard_rad, trim.elevator_rad])
    cmd = surf.copy()
    vane = 0.0
    nz = 1.0
    hgt = 0.0

    def wind(t):
        s = t - t_gust
        return math.radians(amp_deg) * 0.5 * (1 - math.cos(2 * math.pi * s / width_s)) if 0 <= s <= width_s else 0.0

    def meas(t):
        m = measurement_from_linear(t, x, surf, trim)
        gam = m.gamma_rad
        return dataclasses.replace(m, alpha_rad=trim.alpha_rad + vane, nz_g=nz, vertical_speed_mps=V * math.sin(gam),
                                   ground_speed_mps=V * math.cos(gam), track_rad=0.0)

    t = 0.0
    for k in range(int(1.5 * 120)):  # pre-engage samples (the engage filters), still air
        law.observe(meas(k * dt))
    out_t, out_est, out_true, out_h = [], [], [], []
    law.reset(meas(t))
    for _ in range(int(duration * 120)):
        c = law.update(meas(t), PilotInput())
        cmd = np.array([c.canard_rad, c.elevator_rad])
        for _ in range(sub):
            aw = wind(t)
            a_air = x[0] + aw
            du = surf - np.array([trim.canard_rad, trim.elevator_rad])
            ad = A[0, 0] * a_air + A[0, 1] * x[1] + B[0] @ du
            qd = A[1, 0] * a_air + A[1, 1] * x[1] + B[1] @ du
            nz = 1.0 + (V / G) * (x[1] - ad)  # kinematic: V γ̇ = V (θ̇ − α̇_ground)
            x = x + h * np.array([ad, qd, x[1]])
            surf = surf + h * (cmd - surf) / tau_a
            hgt += h * V * (x[2] - x[0])
            a_vane_true = x[0] + aw + x[1] * lever / V
            vane = vane + (h / lag_v) * (a_vane_true - vane) if lag_v > 0 else a_vane_true
            t += h
        out_t.append(t)
        out_est.append(law.alpha_wind_rad)
        out_true.append(wind(t))
        out_h.append(hgt)
    return np.array(out_t), np.array(out_est), np.array(out_true), np.array(out_h), law


def _typical():
    return sensor_config("typical")


def test_nz_wind_alpha_follows_the_gust_sooner_and_the_path_moves_less():
    """With the accelerometer's wind α the feed-forward's α_w follows a 1-s 1 − cos gust with less
    lag (the vane's 0.03 s lag and its low-pass are bypassed above the crossover), so the path's
    height error over the gust is smaller than with the vane − inertial estimate alone."""
    base = LQConfig(sensors=_typical(), sensed_nz_wind=False)
    t, est0, true, h0, law0 = _fly_gust(base)
    g = (t >= 3.0) & (t <= 4.0)
    after = t >= 3.0
    i0 = np.searchsorted(t, 3.0)
    e0 = np.sqrt(np.mean((est0[g] - true[g]) ** 2))
    peak0 = np.max(np.abs(h0[after] - h0[i0]))
    assert law0.nz_wind is None
    for lag_s, ratio in ((0.09, 0.92), (0.03, 0.5)):
        on = dataclasses.replace(base, sensed_nz_wind=True, sensed_nz_wind_lag_s=lag_s)
        _, est1, _, h1, law1 = _fly_gust(on)
        assert law1.nz_wind is not None
        e1 = np.sqrt(np.mean((est1[g] - true[g]) ** 2))
        assert e1 < ratio * e0  # the estimate's error during the gust
        assert np.max(np.abs(h1[after] - h1[i0])) < 0.95 * peak0


def test_nz_wind_changes_nothing_on_exact_signals():
    """``sensed_nz_wind`` is a sensed-path option: on exact signals no estimator is built and the
    commands are bit for bit those of the default law."""
    t, est0, _, h0, law0 = _fly_gust(LQConfig(), duration=5.0)
    _, est1, _, h1, law1 = _fly_gust(LQConfig(sensed_nz_wind=True, sensed_gust_lead_s=0.05), duration=5.0)
    assert law1.nz_wind is None and law1.design.nz_coefficients is None
    assert np.array_equal(est0, est1) and np.array_equal(h0, h1)


def test_gust_lead_speeds_the_feedforward():
    """The lead-lag (1 + T s)/(1 + T_f s) on the wind α (T = the actuators' 0.05 s): the estimate's peak
    comes sooner and its error over the gust is smaller than without it."""
    t, est0, true, _, _ = _fly_gust(LQConfig(sensors=_typical()))
    _, est1, _, _, law = _fly_gust(LQConfig(sensors=_typical(), sensed_gust_lead_s=0.05, sensed_gust_lead_lag_s=0.02))
    assert law._lead
    g = (t >= 3.0) & (t <= 4.0)
    e0 = np.sqrt(np.mean((est0[g] - true[g]) ** 2))
    e1 = np.sqrt(np.mean((est1[g] - true[g]) ** 2))
    assert e1 < 0.85 * e0
    assert t[np.argmax(est1)] < t[np.argmax(est0)]


@pytest.mark.parametrize("kw", [dict(sensed_nz_wind=1), dict(sensed_nz_wind_tau_s=0.01),
                                dict(sensed_nz_wind_tau_s=float("nan")), dict(sensed_nz_wind_lag_s=-0.1),
                                dict(sensed_nz_wind_lag_s=0.6), dict(sensed_gust_lead_s=0.3),
                                dict(sensed_gust_lead_s=-0.01), dict(sensed_gust_lead_lag_s=0.001)])
def test_nz_wind_config_validation(kw):
    with pytest.raises(ValueError) as e:
        LQConfig(**kw)
    assert next(iter(kw)) in str(e.value)
