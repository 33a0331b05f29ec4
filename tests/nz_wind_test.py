"""The accelerometer's high-frequency wind α (dlc.laws.nz_wind, MPCConfig.nz_wind; issue 14)."""

import math

import numpy as np
import pytest

from dlc.laws.estimation import G0_MPS2, first_order_lowpass
from dlc.laws.mpc import MPCConfig, MPCLaw, design_mpc
from dlc.laws.nz_wind import GroundAlphaLowpass, NzWindAlpha, nz_alpha_coefficients
from dlc.linear_model import LinearModel

V = 95.0
#: a 4-state model with an α̇ row of known parts: Z_α −0.84, q entry 1 − 0.02 (kinematic 1 + Z_q),
#: gravity-free θ entry, speed entry −2 g/V² (lift −g/V² and gravity −g/V²), Z_δ (−0.03, −0.12)
A = np.array([[-0.84, 0.98, 0.0, -2.0 * G0_MPS2 / V ** 2],
              [1.2, -0.9, 0.0, 0.0008],
              [0.0, 1.0, 0.0, 0.0],
              [-3.0, 0.0, -G0_MPS2, -0.02]])
B = np.array([[-0.03, -0.12], [0.9, -2.1], [0.0, 0.0], [0.0, 0.0]])
MODEL4 = LinearModel(A, B, ("alpha_rad", "q_radps", "theta_rad", "speed_mps"), ("canard_rad", "elevator_rad"),
                     None, {"speed_mps": V, "gamma_rad": 0.0})


def test_coefficients_are_the_aerodynamic_part_of_the_alpha_dot_row():
    za, zq, zc, ze, zv = nz_alpha_coefficients(MODEL4)
    assert (za, zc, ze) == (-0.84, -0.03, -0.12)
    assert zq == pytest.approx(-0.02, abs=1e-15)  # less the kinematic 1
    assert zv == pytest.approx(-G0_MPS2 / V ** 2, rel=1e-12)  # less the gravity term −g/V²


def _nz(za, zq, zc, ze, zv, a_air, q, dc, de, dv):
    """n_z from the short-period relation Δn_z = −(V/g)(Z_α α + Z_q q + Z_δ δ + Z_V ΔV) (independent form)."""
    return 1.0 - ((V + dv) / G0_MPS2) * (za * a_air + zq * q + zc * dc + ze * de + zv * dv)


def test_blend_with_the_vane_low_pass_returns_the_wind_alpha_without_lag():
    """A wind-α sine at 1.5 Hz (above the 0.4 s crossover) with the surfaces, q and V moving: the vane
    path low-passed as the front end does (Tustin, same τ) plus the accelerometer's high-pass is the
    wind α itself (complementary, no smoothing), where the low-pass alone is far off."""
    z = nz_alpha_coefficients(MODEL4)
    dt, tau = 1.0 / 60.0, 0.4
    est = NzWindAlpha(z, tau, dt)
    b0, b1, a1 = first_order_lowpass(tau, dt)
    x_prev = y = 0.0
    err_blend, err_lp = [], []
    for k in range(600):
        t = k * dt
        a_w = math.radians(1.0) * math.sin(2 * math.pi * 1.5 * t)
        a_g = math.radians(0.3) * math.sin(2 * math.pi * 0.4 * t)  # the aircraft's own α over the ground
        dc, de = math.radians(2.0) * math.sin(3.0 * t), math.radians(-1.0) * math.sin(5.0 * t)
        q, dv = 0.02 * math.sin(2.0 * t), 1.5 * math.sin(0.7 * t)
        x = a_w  # vane at the c.g. minus α_ground: the wind α
        y = x if k == 0 else b0 * x + b1 * x_prev - a1 * y
        x_prev = x
        nz = _nz(*z, a_g + a_w, q, dc, de, dv)
        out = est.update(y, nz, q, dc, de, V + dv, a_g)
        if k > 60:
            err_blend.append(out - a_w)
            err_lp.append(y - a_w)
    assert np.max(np.abs(err_blend)) < 1e-9
    assert np.max(np.abs(err_lp)) > math.radians(0.5)


def test_surface_lift_is_not_taken_for_wind():
    """No wind, the surfaces stepping: their lift in n_z (through the accelerometer's lag) is
    removed by the model's Z_δ, so nothing is added to the vane's estimate."""
    z = nz_alpha_coefficients(MODEL4)
    dt, lag = 1.0 / 60.0, 0.01
    est = NzWindAlpha(z, 0.4, dt, surface_lag_s=lag)
    a = math.exp(-dt / lag)
    nz_lagged = 1.0
    for k in range(120):
        dc = math.radians(3.0) if k >= 10 else 0.0
        nz_lagged = a * nz_lagged + (1 - a) * _nz(*z, 0.0, 0.0, dc, 0.0, 0.0)
        out = est.update(0.0, nz_lagged, 0.0, dc, 0.0, V, 0.0)
        assert abs(out) < 1e-9
    # a wrong sign of the surface term would leave the step's lift as wind
    bad = NzWindAlpha(z[:2] + (-z[2], z[3], z[4]), 0.4, dt)
    bad.update(0.0, 1.0, 0.0, 0.0, 0.0, V, 0.0)
    assert abs(bad.update(0.0, _nz(*z, 0.0, 0.0, 0.05, 0.0, 0.0), 0.0, 0.05, 0.0, V, 0.0)) > 1e-3


def test_nz_wind_only_on_sensed_signals_and_validated():
    from dlc.sensors import sensor_config

    assert MPCConfig().nz_wind
    assert MPCLaw(MODEL4, MPCConfig()).nz_wind is None  # exact signals: unchanged law
    assert MPCLaw(MODEL4, MPCConfig(sensors=sensor_config("ideal"))).nz_wind is None
    assert MPCLaw(MODEL4, MPCConfig(sensors=sensor_config("typical"))).nz_wind is not None
    assert MPCLaw(MODEL4, MPCConfig(sensors=sensor_config("typical"), nz_wind=False)).nz_wind is None
    assert design_mpc(MODEL4, MPCConfig()).nz_coefficients == nz_alpha_coefficients(MODEL4)
    for bad in ({"nz_wind": 1}, {"nz_wind_lag_s": -0.01}, {"nz_wind_lag_s": 0.6}, {"sensed_gust_lead_tau_s": 0.0}):
        with pytest.raises(ValueError):
            MPCConfig(**bad)
    with pytest.raises(ValueError):
        NzWindAlpha((0.84, 0.0, 0.0, 0.0, 0.0), 0.4, 1 / 60)  # Z_α must be < 0


def test_ground_alpha_lowpass_is_the_first_order_step_response():
    """Step of the ground α̂ after a first sample of 0: 1 − exp(−t/τ) at the samples (exact
    discretisation, independent closed form); a non-finite input passes through, reset restarts."""
    dt, tau = 1.0 / 60.0, 0.6
    lp = GroundAlphaLowpass(tau, dt)
    assert lp.update(0.0) == 0.0  # starts on its first input
    for k in range(1, 121):
        assert lp.update(1.0) == pytest.approx(1.0 - math.exp(-k * dt / tau), abs=1e-12)
    assert math.isnan(lp.update(math.nan))
    lp.reset()
    assert lp.update(0.25) == 0.25
    for bad in ((0.0, dt), (tau, 0.0), (math.inf, dt)):
        with pytest.raises(ValueError):
            GroundAlphaLowpass(*bad)


def test_ground_alpha_noise_is_not_taken_for_wind_but_the_gust_is():
    """White noise on α̂_ground (the vertical channel's γ̂ noise), no wind: the accelerometer path
    passes it (the high-pass of −α̂_ground); with the ground α low-passed at 0.6 s its variance is
    below the low-pass' own white-noise ratio dt / (2 τ). A 1.5 Hz wind α with the ground α
    still (the law holds the path) is returned as before, within 2 % of its amplitude."""
    z = nz_alpha_coefficients(MODEL4)
    dt, tau = 1.0 / 60.0, 0.4
    rng = np.random.default_rng(3)
    noise = rng.normal(0.0, math.radians(0.01), 1200)
    out = {}
    for name, lp in (("raw", None), ("lp", GroundAlphaLowpass(0.6, dt))):
        est = NzWindAlpha(z, tau, dt)
        y = []
        for k in range(1200):
            a_g = noise[k] if lp is None else lp.update(noise[k])
            y.append(est.update(0.0, 1.0, 0.0, 0.0, 0.0, V, a_g))
        out[name] = np.var(y[120:])
    assert out["raw"] > 0.5 * np.var(noise)
    assert out["lp"] < 0.014 * out["raw"]  # the low-pass alone: dt / (2 τ) = 0.014 of white noise
    est, lp = NzWindAlpha(z, tau, dt), GroundAlphaLowpass(0.6, dt)
    b0, b1, a1 = first_order_lowpass(tau, dt)
    x_prev = yv = 0.0
    err = []
    for k in range(600):
        a_w = math.radians(1.0) * math.sin(2 * math.pi * 1.5 * k * dt)
        yv = a_w if k == 0 else b0 * a_w + b1 * x_prev - a1 * yv
        x_prev = a_w
        o = est.update(yv, _nz(*z, a_w, 0.0, 0.0, 0.0, 0.0), 0.0, 0.0, 0.0, V, lp.update(0.0))
        if k > 60:
            err.append(o - a_w)
    assert np.max(np.abs(err)) < 0.02 * math.radians(1.0)


def test_ground_alpha_lowpass_only_with_the_accelerometer_path_and_validated():
    from dlc.sensors import sensor_config

    typ = sensor_config("typical")
    assert MPCConfig().nz_wind_ground_tau_s > 0.0
    assert MPCLaw(MODEL4, MPCConfig()).nz_ground is None  # exact signals: unchanged law
    assert MPCLaw(MODEL4, MPCConfig(sensors=typ)).nz_ground is not None
    assert MPCLaw(MODEL4, MPCConfig(sensors=typ, nz_wind=False)).nz_ground is None
    assert MPCLaw(MODEL4, MPCConfig(sensors=typ, nz_wind_ground_tau_s=0.0)).nz_ground is None
    for bad in (-0.1, 2.5, math.nan):
        with pytest.raises(ValueError):
            MPCConfig(nz_wind_ground_tau_s=bad)
