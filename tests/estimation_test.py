"""Laws-side estimation helpers (dlc.laws.estimation): complementary wind-α filter,
engage-reference capture, validity guard."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dlc.laws.base import Measurement
from dlc.laws.estimation import (
    GUARDED_FIELDS,
    EngageReference,
    ValidityGuard,
    WindAlphaEstimator,
    first_order_lowpass,
    vane_alpha_at_cg,
)

DT = 1.0 / 120.0
DEG = math.pi / 180.0


def meas(**kw) -> Measurement:
    base = dict(t_s=0.0, alpha_rad=0.1, beta_rad=0.0, q_radps=0.0, p_radps=0.0, r_radps=0.0, theta_rad=0.05,
                phi_rad=0.0, psi_rad=1.0, gamma_rad=-0.05, track_rad=1.0, speed_mps=70.0, ground_speed_mps=68.0,
                mach=0.2, qbar_pa=3000.0, altitude_m=500.0, altitude_agl_m=300.0, vertical_speed_mps=-3.5,
                north_m=0.0, east_m=0.0, nz_g=1.0, alpha_trim_rad=0.1, canard_rad=0.0, elevator_rad=0.0,
                throttle_norm=0.5, weight_on_wheels=False)
    base.update(kw)
    return Measurement(**base)


def test_lowpass_design_cutoff_and_step():
    tau = 0.1
    b0, b1, a1 = first_order_lowpass(tau, DT)
    assert (b0 + b1) / (1 + a1) == pytest.approx(1.0)  # unity DC gain
    # −3 dB at 1/τ rad/s (bilinear warping at 10 rad/s, 120 Hz: < 0.1 %)
    z = np.exp(1j * DT / tau)
    gain = abs((b0 + b1 / z) / (1 + a1 / z))
    assert gain == pytest.approx(1 / math.sqrt(2), rel=1e-3)
    y, x_prev, out = 0.0, 0.0, []
    for _ in range(60):
        y = b0 * 1.0 + b1 * x_prev - a1 * y
        x_prev = 1.0
        out.append(y)
    t63 = (np.argmax(np.array(out) >= 1 - math.exp(-1)) + 1) * DT
    assert t63 == pytest.approx(tau, abs=DT)
    with pytest.raises(ValueError, match="tau_s"):
        first_order_lowpass(-1.0, DT)


def test_vane_lever_arm_correction():
    # vane 6.7 m ahead of the c.g. at q = 0.2 rad/s, V = 70 m/s reads 0.01914 rad low
    assert vane_alpha_at_cg(0.1 - 0.2 * 6.7 / 70.0, 0.2, 70.0, 6.7) == pytest.approx(0.1)
    assert math.isnan(vane_alpha_at_cg(0.1, 0.2, 0.0, 6.7))


def test_wind_alpha_noise_reduction_in_still_air():
    """Vane = inertial α + white noise σ: the estimate's sd is ≈ σ·√(Δt/(2τ))."""
    tau, sigma = 0.1, 0.05 * DEG
    est = WindAlphaEstimator(tau_s=tau, dt_s=DT)
    rng = np.random.default_rng(1)
    noise = sigma * rng.standard_normal(30000)
    out = np.array([est.update(0.1 + e, 0.1) for e in noise])[200:]
    assert np.std(out) == pytest.approx(sigma * math.sqrt(DT / (2 * tau)), rel=0.1)
    assert abs(np.mean(out)) < 3 * sigma * math.sqrt(DT / (2 * tau)) / math.sqrt(len(out) / 25)


def test_wind_alpha_step_and_complementary_air_alpha():
    tau = 0.1
    est = WindAlphaEstimator(tau_s=tau, dt_s=DT)
    out = np.array([est.update(0.1 + 0.02, 0.1) for _ in range(120)])
    t63 = (np.argmax(out >= 0.02 * (1 - math.exp(-1))) + 1) * DT
    assert t63 == pytest.approx(tau, abs=DT)
    assert out[-1] == pytest.approx(0.02, rel=1e-3)
    assert est.alpha_air_rad == pytest.approx(0.12, rel=1e-3)


def test_manoeuvre_in_still_air_is_not_wind_when_the_vane_lag_is_matched():
    """α oscillates at 1 Hz, the vane lags by 0.03 s (exact first-order response),
    the inertial α is instantaneous: matched, the spurious wind is a few % of what
    it is unmatched."""
    tau_v = 0.03
    a_v = 1 - math.exp(-DT / tau_v)
    alpha = 0.1 + 0.02 * np.sin(2 * math.pi * 1.0 * np.arange(600) * DT)
    vane = np.empty_like(alpha)
    y = alpha[0]
    for k, a in enumerate(alpha):
        y += a_v * (a - y)
        vane[k] = y
    matched = WindAlphaEstimator(tau_s=0.1, dt_s=DT, vane_lag_s=tau_v)
    plain = WindAlphaEstimator(tau_s=0.1, dt_s=DT)
    w_m = np.array([matched.update(v, a) for v, a in zip(vane, alpha)])[240:]
    w_p = np.array([plain.update(v, a) for v, a in zip(vane, alpha)])[240:]
    assert np.max(np.abs(w_p)) > 0.002  # ≈ 0.02·2π·1 Hz·0.03 s, filtered
    assert np.max(np.abs(w_m)) < 0.1 * np.max(np.abs(w_p))


def test_wind_alpha_holds_on_non_finite_input():
    est = WindAlphaEstimator(tau_s=0.1, dt_s=DT, lever_arm_m=6.7)
    w = est.update(0.12, 0.1, 0.0, 70.0)
    assert est.update(math.nan, 0.1, 0.0, 70.0) == w
    assert est.update(0.12, 0.1, 0.0, math.nan) == w
    assert est.invalid_count == 2


def test_engage_reference_filters_noise_and_ignores_one_outlier():
    tau, sigma = 0.5, 0.1 * DEG
    ref = EngageReference(tau_s=tau, dt_s=DT)
    rng = np.random.default_rng(2)
    g = -3 * DEG + sigma * rng.standard_normal(40000)
    vals = []
    for k, gk in enumerate(g):
        ref.update(meas(gamma_rad=float(gk)))
        vals.append(ref.value("gamma_rad"))
    assert ref.settled and ref.n_samples == len(g)
    vals = np.array(vals[500:])
    assert np.std(vals) == pytest.approx(sigma * math.sqrt(DT / (2 * tau)), rel=0.15)
    before = ref.values()["gamma_rad"]
    ref.update(meas(gamma_rad=-3 * DEG + 1 * DEG))  # one raw outlier just before engage
    assert abs(ref.values()["gamma_rad"] - before) < 0.01 * DEG
    assert ref.value("speed_mps") == pytest.approx(70.0)


def test_engage_reference_skips_nan_and_validates_names():
    ref = EngageReference(tau_s=0.5, dt_s=DT)
    assert not ref.settled
    ref.update(meas(gamma_rad=-0.05))
    ref.update(meas(gamma_rad=math.nan))
    assert ref.value("gamma_rad") == -0.05
    ref.reset()
    assert math.isnan(ref.value("theta_rad"))
    with pytest.raises(ValueError, match="'gama_rad'"):
        EngageReference(names=("gama_rad",))


def test_validity_guard_holds_counts_and_reports():
    guard = ValidityGuard()
    m0 = meas()
    out, bad = guard.check(m0)
    assert out is m0 and bad == ()
    out, bad = guard.check(meas(alpha_rad=math.nan, q_radps=math.inf, theta_rad=0.07))
    assert bad == ("alpha_rad", "q_radps")
    assert out.alpha_rad == 0.1 and out.q_radps == 0.0 and out.theta_rad == 0.07
    out, bad = guard.check(meas(alpha_rad=0.2))
    out, bad = guard.check(meas(alpha_rad=-math.inf))
    assert out.alpha_rad == 0.2 and bad == ("alpha_rad",)
    assert guard.counts["alpha_rad"] == 2 and guard.counts["q_radps"] == 1 and guard.invalid_total == 2
    fresh = ValidityGuard()
    out, bad = fresh.check(meas(nz_g=math.nan))  # never valid: stays NaN, reported
    assert bad == ("nz_g",) and math.isnan(out.nz_g)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(GUARDED_FIELDS), st.sampled_from([math.nan, math.inf, -math.inf])),
                max_size=8))
def test_validity_guard_output_is_finite_after_one_valid_sample(corruptions):
    guard = ValidityGuard()
    guard.reset(meas())
    bad_m = dataclasses.replace(meas(), **{f: v for f, v in corruptions})
    out, bad = guard.check(bad_m)
    assert set(bad) == {f for f, _ in corruptions}
    for f in GUARDED_FIELDS:
        assert math.isfinite(getattr(out, f))


# ---------------------------------------------------------------- baro-inertial vertical channel
from dlc.laws.estimation import BaroInertialFilter, baro_inertial_design  # noqa: E402
from dlc.sensors.channel import Channel, lag_coefficient  # noqa: E402

# a typical-like set at the LQ's 120 Hz: n_z white 0.03 m/s², model error GM 0.03 m/s² / 2 s,
# INS ḣ noise 0.02 m/s (60 Hz: seen twice) with a 0.05 m/s / 60 s drift, baro 0.5 m (30 Hz: 4×), lag 0.2 s
VERT = dict(dt_s=DT, accel_var=0.03 ** 2 + 0.05 ** 2, accel_error_sd=0.03, accel_error_time_s=2.0,
            vs_var=2 * 0.02 ** 2, vs_drift_sd=0.05, vs_drift_time_s=60.0, baro_var=4 * 0.5 ** 2, baro_lag_s=0.2)


def _vertical_truth(n: int, seed: int = 0):
    """A manoeuvring descent at 120 Hz from h = 500 m, ḣ = −5 m/s: vertical acceleration a sum of
    sines (0.05–1 Hz), ḣ = ∫a, h = ∫ḣ (the same discretisation as the filter's prediction)."""
    t = np.arange(n) * DT
    rng = np.random.default_rng(seed)
    acc = sum(0.3 * rng.uniform(0.5, 1.0) * np.sin(2 * np.pi * f * t + rng.uniform(0, 6.3)) for f in (0.05, 0.2, 1.0))
    v, h = np.empty(n), np.empty(n)
    v0, h0 = -5.0, 500.0
    for k in range(n):
        h0 = h0 + DT * v0 + 0.5 * DT * DT * acc[k]
        v0 = v0 + DT * acc[k]
        v[k], h[k] = v0, h0
    return t, acc, v, h


def _baro_lagged(h, lag_s=0.2, h_start=500.0):
    """The barometric altitude through the sensor model's own first-order lag (dlc.sensors.Channel, 120 Hz,
    no other error), settled on the height before the first sample."""
    ch = Channel(np.random.SeedSequence(1), 1, lag_coefficient(lag_s, DT))
    ch.reset(h_start)
    return np.array([ch.sense(x) for x in h])


def test_baro_inertial_gains_are_the_kalman_gains_of_the_documented_model():
    """The gains are M = P⁻Cᵀ(CP⁻Cᵀ + R)⁻¹ with P⁻ the filter DARE's solution: recomputed here
    with SciPy's solver from the model written out in the docstring."""
    from scipy.linalg import solve_discrete_are

    d = baro_inertial_design(*VERT.values())
    dt, a = DT, 1 - math.exp(-DT / 0.2)
    pb, pd = math.exp(-dt / 2.0), math.exp(-dt / 60.0)
    A = np.array([[1, dt, -dt * dt / 2, 0, 0], [0, 1, -dt, 0, 0], [0, 0, pb, 0, 0], [0, 0, 0, pd, 0],
                  [a, a * dt, -a * dt * dt / 2, 0, 1 - a]])
    g = np.array([dt * dt / 2, dt, 0, 0, a * dt * dt / 2])
    Q = (VERT["accel_var"] * np.outer(g, g) + np.diag([0, 0, 0.03 ** 2 * (1 - pb * pb), 0.05 ** 2 * (1 - pd * pd), 0]))
    C = np.array([[0, 1, 0, 1, 0], [0, 0, 0, 0, 1.0]])
    R = np.diag([VERT["vs_var"], VERT["baro_var"]])
    P = solve_discrete_are(A.T, C.T, Q, R)
    M = P @ C.T @ np.linalg.inv(C @ P @ C.T + R)
    assert np.allclose(d["A"], A) and np.allclose(d["M_both"], M, rtol=1e-6, atol=1e-12)
    assert d["M_ins"][0, 0] == 0.0 and d["M_ins"][4, 0] == 0.0  # no baro: the heights are only predicted


def test_baro_inertial_filter_is_complementary_without_lag():
    """An acceleration, a vertical speed and a lagged barometric altitude that agree (with a
    constant 3 m altitude bias): ḣ̂ is the true vertical speed through a manoeuvre, no lag."""
    t, acc, v, h = _vertical_truth(6000)
    baro = _baro_lagged(h) + 3.0
    f = BaroInertialFilter(*VERT.values())
    f.reset(-5.0, 500.0 + 3.0)
    est = np.array([f.update(acc[k], v[k], baro[k]) for k in range(len(t))])
    assert np.max(np.abs(est - v)) < 1e-9  # a low-pass of the INS ḣ would lag the 1 Hz part by tens of ms
    assert f.invalid_count == 0


def _noisy_run(seed: int, n: int = 24000):
    """120 Hz, 200 s: the truth plus the errors of the model (INS ḣ drift and noise, baro lag,
    bias and noise, the acceleration's slow and white error), each as the docstring states."""
    t, acc, v, h = _vertical_truth(n, seed)
    rng = np.random.default_rng(seed + 100)
    pd, pb = math.exp(-DT / 60.0), math.exp(-DT / 2.0)
    drift, aerr = np.empty(n), np.empty(n)
    d, b = 0.05 * rng.standard_normal(), 0.03 * rng.standard_normal()
    for k in range(n):
        d = pd * d + 0.05 * math.sqrt(1 - pd * pd) * rng.standard_normal()
        b = pb * b + 0.03 * math.sqrt(1 - pb * pb) * rng.standard_normal()
        drift[k], aerr[k] = d, b
    ins = v + drift + 0.02 * rng.standard_normal(n)
    baro = _baro_lagged(h) + 3.0 * rng.standard_normal() + 0.5 * rng.standard_normal(n)
    u = acc + aerr + math.sqrt(VERT["accel_var"]) * rng.standard_normal(n)
    return t, u, ins, baro, v, drift


def test_baro_inertial_filter_removes_the_ins_vertical_speed_drift():
    f = BaroInertialFilter(*VERT.values())
    errs, raw = [], []
    for seed in range(3):
        t, u, ins, baro, v, drift = _noisy_run(seed)
        f.reset(ins[0], baro[0])
        est = np.array([f.update(u[k], ins[k], baro[k]) for k in range(len(t))])
        k0 = len(t) // 4  # after the start transient
        lp = np.ones(240) / 240  # the 2 s average: what moves the flight path
        errs.append(np.convolve(est - v, lp, "valid")[k0:])
        raw.append(np.convolve(ins - v, lp, "valid")[k0:])
    e, r = np.concatenate(errs), np.concatenate(raw)
    assert np.sqrt(np.mean(r ** 2)) > 0.03  # the drift is there in the raw INS ḣ (sd 0.05 m/s)
    assert np.sqrt(np.mean(e ** 2)) < 0.4 * np.sqrt(np.mean(r ** 2))  # and removed from ḣ̂
    assert abs(np.mean(e)) < 0.01
    predicted = math.sqrt(f.vs_error_var)  # the stationary Kalman error (white part included)
    assert np.sqrt(np.mean(e ** 2)) < predicted


def test_baro_inertial_filter_handles_nan_inputs():
    t, u, ins, baro, v, _ = _noisy_run(5, 12000)
    f = BaroInertialFilter(*VERT.values())
    assert math.isnan(f.update(u[0], math.nan, baro[0]))  # not started without both measurements
    f.update(u[0], ins[0], baro[0])
    out = []
    for k in range(1, len(t)):
        b = baro[k] if not 4000 <= k < 6000 else math.nan  # barometer lost for 16.7 s
        s = ins[k] if not 8000 <= k < 8600 else math.nan  # INS vertical speed lost for 5 s
        a = u[k] if not 10000 <= k < 10060 else math.nan
        out.append(f.update(a, s, b))
    out = np.array(out)
    assert np.all(np.isfinite(out)) and all(math.isfinite(x) for x in f.x)
    assert f.invalid_count == 2000 + 600 + 60
    e = out - v[1:]
    assert np.max(np.abs(e[4000:6000])) < 0.2  # on the INS alone: its drift, not a divergence
    assert np.max(np.abs(e[8000:8600])) < 0.3  # on the barometer and n_z alone
    assert np.sqrt(np.mean(e[-2000:] ** 2)) < 0.05  # and back after


def test_butterworth2_lowpass_matches_the_analytic_magnitude():
    """|H| of the discrete second-order Butterworth low-pass against the analytic Butterworth
    magnitude 1/√(1 + (f_a/f_c)⁴) at the bilinear transform's warped frequency
    f_a = tan(π f Δt)/(π Δt): unity DC gain, −3 dB near f_c, −40 dB/decade above it."""
    from dlc.laws.estimation import Lowpass2, butterworth2_lowpass

    dt, fc = 1.0 / 60.0, 2.0
    (b0, b1, b2), (a1, a2) = butterworth2_lowpass(fc, dt)
    for f in (0.0, 0.5, 2.0, 6.0):
        z = np.exp(-2j * math.pi * f * dt)
        h = abs((b0 + b1 * z + b2 * z * z) / (1 + a1 * z + a2 * z * z))
        fa = math.tan(math.pi * f * dt) / (math.pi * dt)
        assert h == pytest.approx(1.0 / math.sqrt(1.0 + (fa / fc) ** 4), rel=1e-9), f
    lp = Lowpass2(fc, dt)
    assert lp.update(0.3) == 0.3  # starts in steady state
    ys = [lp.update(1.3) for _ in range(200)]
    assert ys[-1] == pytest.approx(1.3, abs=1e-9)
    assert max(ys) == pytest.approx(1.3 + 0.0432, abs=0.005)  # the Butterworth step overshoot, 4.3 %
    for bad in ((0.0, dt), (fc, 0.0), (30.0, dt), (math.nan, dt)):
        with pytest.raises(ValueError):
            butterworth2_lowpass(*bad)


# -- the radar altimeter in the vertical channel (RadarBaroInertialFilter) ------------------------
#: the radar of the `typical` set per law step at 120 Hz (0.3 m + 1 % of h, 20 Hz: held 6 steps, 0.05 s lag)
RADAR = dict(radar_noise_var=0.3 ** 2, radar_noise_frac=0.01, radar_hold=6.0, radar_lag_s=0.05,
             radar_max_height_m=1500.0, terrain_var_per_m=1e-3)


def _radar_lagged(agl, lag_s=0.05):
    ch = Channel(np.random.SeedSequence(2), 1, lag_coefficient(lag_s, DT))
    ch.reset(agl[0])
    return np.array([ch.sense(x) for x in agl])


def test_radar_channel_without_a_radar_is_the_baro_inertial_channel():
    """The radar invalid throughout (NaN, or above its valid height): the time-varying filter,
    started from the stationary covariance, gives the stationary baro-inertial filter's ḣ̂."""
    from dlc.laws.estimation import RadarBaroInertialFilter

    t, u, ins, baro, v, _ = _noisy_run(3, 6000)
    ref = BaroInertialFilter(*VERT.values())
    ref.reset(ins[0], baro[0])
    a = np.array([ref.update(u[k], ins[k], baro[k]) for k in range(1, len(t))])
    for radar in (math.nan, 2000.0):  # no reading; a reading above max_height_m
        f = RadarBaroInertialFilter(*VERT.values(), **RADAR)
        f.reset(ins[0], baro[0])
        b = np.array([f.update(u[k], ins[k], baro[k], radar, 80.0) for k in range(1, len(t))])
        assert np.max(np.abs(a - b)) < 1e-9
        assert f.radar_updates == 0 and math.isnan(f.radar_offset_m) and f.invalid_count == 0


def test_radar_channel_is_complementary_and_finds_the_terrain_offset():
    """Consistent signals through a manoeuvre with the runway 50 m above sea level, a 3 m baro
    bias and a 0.4 m radar bias: ḣ̂ is the true vertical speed (no lag) and the offset state
    settles on baro bias + terrain elevation − radar bias."""
    from dlc.laws.estimation import RadarBaroInertialFilter

    t, acc, v, h = _vertical_truth(6000)
    baro = _baro_lagged(h) + 3.0
    radar = _radar_lagged(h - 50.0) + 0.4
    f = RadarBaroInertialFilter(*VERT.values(), **RADAR)
    f.reset(-5.0, 503.0)
    est = np.array([f.update(acc[k], v[k], baro[k], radar[k], 80.0) for k in range(len(t))])
    assert np.max(np.abs(est - v)) < 1e-6
    assert f.radar_offset_m == pytest.approx(3.0 + 50.0 - 0.4, abs=1e-3)
    assert f.radar_updates == len(t)


def test_radar_channel_estimates_a_constant_accelerometer_offset():
    """Consistent INS ḣ and barometric altitude, the acceleration off by a constant 0.05 m/s² (an
    n_z bias of 5 mg): the offset state takes it up and ḣ̂ stays on the truth; the stationary
    baro-inertial filter, whose Gauss-Markov error state (0.03 m/s², 2 s) cannot hold a constant,
    keeps a steady ḣ̂ error."""
    from dlc.laws.estimation import RadarBaroInertialFilter

    t, acc, v, h = _vertical_truth(18000)
    baro = _baro_lagged(h) + 3.0
    u = acc + 0.05
    ref = BaroInertialFilter(*VERT.values())
    f = RadarBaroInertialFilter(*VERT.values(), **RADAR, accel_offset_sd=0.05)
    ref.reset(-5.0, 503.0)
    f.reset(-5.0, 503.0)
    a = np.array([ref.update(u[k], v[k], baro[k]) for k in range(len(t))])
    b = np.array([f.update(u[k], v[k], baro[k], math.nan, 80.0) for k in range(len(t))])
    late = slice(12000, None)
    assert np.min(np.abs(a[late] - v[late])) > 0.005  # the offset biases the baro-inertial ḣ̂
    assert np.max(np.abs(b[late] - v[late])) < 0.05 * np.min(np.abs(a[late] - v[late]))
    assert f.x[7] == pytest.approx(0.05, abs=0.002)


def test_radar_channel_falls_back_when_the_radar_fails_and_restarts_its_offset():
    """The radar NaN for 20 s, then back with a 5 m jump (another terrain): every estimate stays
    finite, ḣ̂ within the baro-inertial error while it is lost, and the offset restarts on
    the new reading (no 5 m step into ĥ)."""
    from dlc.laws.estimation import RadarBaroInertialFilter

    t, u, ins, baro, v, _ = _noisy_run(6, 12000)
    _t, _a, _v, h = _vertical_truth(12000, 6)
    radar = _radar_lagged(h - 50.0) + 0.3 * np.random.default_rng(7).standard_normal(len(t))
    radar[6000:] += 5.0
    f = RadarBaroInertialFilter(*VERT.values(), **RADAR)
    f.reset(ins[0], baro[0])
    out = []
    for k in range(len(t)):
        r = radar[k] if not 3600 <= k < 6000 else math.nan
        out.append(f.update(u[k], ins[k], baro[k], r, 80.0))
        if k == 5999:
            off_before = f.radar_offset_m
    e = np.array(out) - v
    assert np.all(np.isfinite(out)) and np.all(np.isfinite(f.x))
    assert f.radar_updates == len(t) - 2400
    assert np.max(np.abs(e[3600:6000])) < 0.2
    assert f.radar_offset_m == pytest.approx(off_before - 5.0, abs=1.0)
    assert np.max(np.abs(e[6000:])) < 0.2


def test_the_laws_vertical_channel_uses_the_radar_only_while_it_is_valid():
    """`inertial_estimator` (the laws' front end) flies the radar channel with the set's radar: a
    reading the guard held (NaN from the unit) or above the set's valid height is not used, and
    the ḣ̂ stays on the baro-inertial estimate."""
    from dlc.laws.dlc_front import inertial_estimator
    from dlc.laws.estimation import RadarBaroInertialFilter
    from dlc.sensors import sensor_config

    cfg = sensor_config("degraded")  # radar valid below 750 m
    est = inertial_estimator(cfg, DT)
    assert isinstance(est.vertical, RadarBaroInertialFilter)
    assert est.vertical.radar_max_height_m == cfg.radar_altimeter.max_height_m
    m = meas(nz_g=math.cos(0.05))  # level acceleration: the steady descent
    est.reset(m)
    for k in range(1, 121):
        h = 500.0 - 3.5 * k * DT
        est.update(meas(t_s=k * DT, altitude_m=h, altitude_agl_m=h - 200.0, nz_g=math.cos(0.05)))
    n = est.vertical.radar_updates
    assert n == 120
    for k in range(121, 241):
        h = 500.0 - 3.5 * k * DT
        est.update(meas(t_s=k * DT, altitude_m=h, altitude_agl_m=h - 200.0, nz_g=math.cos(0.05)),
                   invalid=("altitude_agl_m",))
        est.update(meas(t_s=k * DT, altitude_m=h, altitude_agl_m=800.0, nz_g=math.cos(0.05)))
    assert est.vertical.radar_updates == n
    assert est.vs_mps == pytest.approx(-3.5, abs=0.05)


def test_radar_channel_gains_are_the_kalman_gains_of_the_documented_model():
    """All three measurements valid: M = P⁻Cᵀ(CP⁻Cᵀ + R)⁻¹, P⁻ recomputed with SciPy's DARE solver
    from the model written out in the class docstring (8 states, the radar at 20 m, V_g 80 m/s)."""
    from scipy.linalg import solve_discrete_are

    from dlc.laws.estimation import radar_baro_inertial_gain

    base = tuple(VERT.values())
    radar = (RADAR["radar_noise_var"], RADAR["radar_noise_frac"], RADAR["radar_hold"], RADAR["radar_lag_s"],
             RADAR["terrain_var_per_m"], 0.05, 600.0)
    M, _A, _B, _v = radar_baro_inertial_gain(base, radar, (0, 1, 2), 20.0, 80.0)
    dt, a, ar = DT, 1 - math.exp(-DT / 0.2), 1 - math.exp(-DT / 0.05)
    pb, pd, pbeta, h2 = math.exp(-dt / 2.0), math.exp(-dt / 60.0), math.exp(-dt / 600.0), dt * dt / 2
    A = np.array([[1, dt, -h2, 0, 0, 0, 0, -h2], [0, 1, -dt, 0, 0, 0, 0, -dt], [0, 0, pb, 0, 0, 0, 0, 0],
                  [0, 0, 0, pd, 0, 0, 0, 0], [a, a * dt, -a * h2, 0, 1 - a, 0, 0, -a * h2], [0, 0, 0, 0, 0, 1, 0, 0],
                  [ar, ar * dt, -ar * h2, 0, 0, -ar, 1 - ar, -ar * h2], [0, 0, 0, 0, 0, 0, 0, pbeta]])
    g = np.array([h2, dt, 0, 0, a * h2, 0, ar * h2, 0])
    go = np.array([0, 0, 0, 0, 0, 1, -ar, 0])
    Q = (VERT["accel_var"] * np.outer(g, g) + 1e-3 * 80.0 * dt * np.outer(go, go)
         + np.diag([0, 0, 0.03 ** 2 * (1 - pb * pb), 0.05 ** 2 * (1 - pd * pd), 0, 0, 0, 0.05 ** 2 * (1 - pbeta ** 2)]))
    C = np.zeros((3, 8))
    C[0, 1] = C[0, 3] = C[1, 4] = C[2, 6] = 1.0
    R = np.diag([VERT["vs_var"], VERT["baro_var"], (0.3 ** 2 + (0.01 * 20.0) ** 2) * 6.0])
    P = solve_discrete_are(A.T, C.T, Q, R)
    ref = P @ C.T @ np.linalg.inv(C @ P @ C.T + R)
    assert np.allclose(np.array(M), ref, rtol=1e-5, atol=1e-10)


# -- the written-out radar/baro-inertial update (issue 10) against the list form -----------------
import dlc.laws.estimation as _est  # noqa: E402


class _ListFormRadarBaroInertial(_est.RadarBaroInertialFilter):
    """RadarBaroInertialFilter with its update of main fab86fa (the states as a list, the correction
    as a comprehension over the gain rows), verbatim: the reference of the written-out update."""

    def update(self, a_up_mps2: float, vs_mps: float, h_baro_m: float, h_radar_m: float = math.nan,
               ground_speed_mps: float = math.nan) -> float:
        """One law step; returns ḣ̂ [m/s]."""
        x = self.x
        if x[1] != x[1] or x[0] != x[0]:  # not started: start on the first finite pair
            if math.isfinite(vs_mps) and math.isfinite(h_baro_m):
                self.reset(vs_mps, h_baro_m)
            return self.x[1]
        if math.isfinite(a_up_mps2):
            u = a_up_mps2
        else:  # predict without acceleration: ḣ̂ held (as BaroInertialFilter)
            u = x[2] + x[7]
            self.invalid_count += 1
        h, v, b, d, hl, o, rl, beta = x
        dt = self.dt_s
        acc = u - b - beta
        h = h + dt * v + 0.5 * dt * dt * acc
        x = [h, v + dt * acc, self._phi_b * b, self._phi_d * d, hl + self._a * (h - hl), o,
             rl + self._a_r * (h - o - rl), self._phi_beta * beta]
        ok_v, ok_h = math.isfinite(vs_mps), math.isfinite(h_baro_m)
        ok_r = math.isfinite(h_radar_m) and h_radar_m <= self.radar_max_height_m
        if not ok_v:
            self.invalid_count += 1
        if not ok_h:
            self.invalid_count += 1
        if ok_r:
            if not self._radar_started or self._radar_gap_s > self.RADAR_RESTART_S:
                x[5], x[6] = x[0] - h_radar_m, h_radar_m  # the offset from this sample (the radar's lag settled)
                self._radar_started = True
            self._radar_gap_s = 0.0
            self.radar_updates += 1
        else:
            self._radar_gap_s += self.dt_s
        rows = _est._ROWS[ok_v + 2 * ok_h + 4 * ok_r]
        if rows:
            e0 = vs_mps - x[1] - x[3] if ok_v else 0.0
            e1 = h_baro_m - x[4] if ok_h else 0.0
            e2 = h_radar_m - x[6] if ok_r else 0.0
            M = self.gain(rows, x[6] if ok_r else 0.0, ground_speed_mps)
            x = [xi + m0 * e0 + m1 * e1 + m2 * e2 for xi, (m0, m1, m2) in zip(x, M)]
        self.x = x
        self.n_updates += 1
        return x[1]



def test_written_out_radar_update_equals_the_list_form_bit_for_bit():
    """8000 steps of a descent through the radar's valid height with noise, NaN n_z / INS ḣ / baro /
    radar samples, radar gaps longer than the restart time, a radar above its valid height and
    speed changes across the schedule's steps: the written-out update gives the same floats
    (same operations in the same order) and the same counters and gains as the list form."""
    rng = np.random.default_rng(7)
    n = 8000
    t, acc, v, h = _vertical_truth(n, seed=4)
    h = h - 480.0 * t / t[-1] * 1.02 + 1000.0  # from 1500 m down through the radar's valid height
    fast = _est.RadarBaroInertialFilter(*VERT.values(), **RADAR)
    ref = _ListFormRadarBaroInertial(*VERT.values(), **RADAR)
    for f in (fast, ref):
        f.reset(v[0], h[0])
    for k in range(n):
        a = acc[k] + rng.normal(0.0, 0.05)
        vs = v[k] + rng.normal(0.0, 0.02)
        hb = h[k] + rng.normal(0.0, 0.5)
        hr = h[k] - 20.0 + rng.normal(0.0, 0.3)
        gs = 60.0 + 40.0 * math.sin(k / 900.0)
        if k % 53 == 7:
            a = math.nan
        if k % 71 == 11:
            vs = math.nan
        if k % 89 == 5:
            hb = math.nan
        if k % 37 == 3 or 3000 <= k < 3800:  # radar NaN, and a gap (6.7 s) longer than RADAR_RESTART_S
            hr = math.nan
        if k < 1500:  # above the radar's valid height
            hr = RADAR["radar_max_height_m"] + 100.0
        if k % 601 == 17:
            gs = math.nan
        x_a, x_b = fast.update(a, vs, hb, hr, gs), ref.update(a, vs, hb, hr, gs)
        assert x_a == x_b and fast.x == ref.x, (k, fast.x, ref.x)
        assert (fast.invalid_count, fast.radar_updates, fast.n_updates, fast._radar_gap_s, fast._radar_started) == \
            (ref.invalid_count, ref.radar_updates, ref.n_updates, ref._radar_gap_s, ref._radar_started), k
    assert fast._gains.keys() == ref._gains.keys() and len(fast._gains) > 20
    assert 1000 < fast.radar_updates < n - 2000 and fast.invalid_count > 200
