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
