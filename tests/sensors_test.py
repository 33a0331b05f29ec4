"""Sensor layer (dlc.sensors): every error term has the configured statistics,
seeding is reproducible, the vane kinematics follow the geometry, configs are validated."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dlc.laws.base import Measurement
from dlc.sensors import (
    SENSED_FIELDS,
    SENSOR_SETS,
    InsConfig,
    PitotStaticConfig,
    RadarAltimeterConfig,
    SensorConfig,
    Sensors,
    VaneConfig,
    sensed_column,
    sensor_config,
    sensor_config_from_table,
)
from dlc.sensors.channel import Channel, lag_coefficient

DT = 1.0 / 120.0
DEG = math.pi / 180.0


def truth(**kw) -> Measurement:
    base = dict(t_s=0.0, alpha_rad=0.1, beta_rad=0.0, q_radps=0.0, p_radps=0.0, r_radps=0.0, theta_rad=0.05,
                phi_rad=0.0, psi_rad=1.0, gamma_rad=math.atan2(-3.5, 68.0), track_rad=1.0, speed_mps=70.0,
                ground_speed_mps=68.0, mach=0.2, qbar_pa=3000.0, altitude_m=500.0, altitude_agl_m=300.0,
                vertical_speed_mps=-3.5, north_m=10.0, east_m=-2.0, nz_g=1.0, alpha_trim_rad=0.1, canard_rad=0.01,
                elevator_rad=-0.02, throttle_norm=0.5, weight_on_wheels=False)
    base.update(kw)
    return Measurement(**base)


def only(**units) -> SensorConfig:
    """The ideal set with some units replaced (no other error anywhere)."""
    return dataclasses.replace(SENSOR_SETS["ideal"], name="test", **units)


def run(sensors: Sensors, n: int, m: Measurement | None = None, **vary):
    m = m or truth()
    sensors.reset(m)
    out = []
    for k in range(n):
        mk = dataclasses.replace(m, t_s=k * DT, **{f: g(k) for f, g in vary.items()}) if vary else m
        out.append(sensors.sense(mk))
    return out


# -- sets and reproducibility -------------------------------------------------

def test_ideal_returns_the_truth_object():
    s = Sensors(sensor_config("ideal"), seed=5)
    m = truth()
    s.reset(m)
    assert s.exact
    assert s.sense(m) is m


def test_typical_and_degraded_are_not_exact_and_pass_through_unmodelled_fields():
    m = truth()
    for name in ("typical", "degraded"):
        s = Sensors(sensor_config(name), seed=1)
        s.reset(m)
        out = s.sense(m)
        assert not s.exact
        for f in ("t_s", "north_m", "east_m", "alpha_trim_rad", "canard_rad", "elevator_rad", "throttle_norm",
                  "weight_on_wheels"):
            assert getattr(out, f) == getattr(m, f), f
        assert out.alpha_rad != m.alpha_rad and out.q_radps != m.q_radps


def test_same_seed_same_signals_other_seed_other_signals_reset_restarts():
    cfg = sensor_config("typical")
    a = [x.alpha_rad for x in run(Sensors(cfg, seed=7), 200)]
    s = Sensors(cfg, seed=7)
    b = [x.alpha_rad for x in run(s, 200)]
    c = [x.alpha_rad for x in run(Sensors(cfg, seed=8), 200)]
    again = [x.alpha_rad for x in run(s, 200)]  # reset() restarts every stream
    assert a == b == again
    assert a != c


def test_first_sense_without_reset_starts_on_the_truth():
    cfg = only(alpha_vane=VaneConfig(lag_s=0.5))
    m = truth()
    assert Sensors(cfg, seed=0).sense(m).alpha_rad == pytest.approx(m.alpha_rad)


def test_streams_are_independent_per_sensor():
    """Changing the vane's noise does not change the INS's signals (own streams)."""
    base = sensor_config("typical")
    other = sensor_config("typical", {"alpha_vane": {"noise_sd_deg": 0.5}})
    x = run(Sensors(base, seed=3), 300)
    y = run(Sensors(other, seed=3), 300)
    assert [m.q_radps for m in x] == [m.q_radps for m in y]
    assert [m.alpha_rad for m in x] != [m.alpha_rad for m in y]
    a = np.array([m.alpha_rad for m in y])
    b = np.array([m.beta_rad for m in y])
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.2


# -- error terms ---------------------------------------------------------------

def test_white_noise_sd_from_a_long_sample():
    cfg = only(alpha_vane=VaneConfig(noise_sd_deg=0.1), ins=InsConfig(rate_noise_sd_dps=0.05))
    out = run(Sensors(cfg, seed=11), 12000)
    err_a = np.array([o.alpha_rad for o in out]) - 0.1
    err_q = np.array([o.q_radps for o in out])
    # sd of a 12000-sample sd estimate: 0.65 % → 3 % is about 4.6 sigma
    assert np.std(err_a) == pytest.approx(0.1 * DEG, rel=0.03)
    assert np.std(err_q) == pytest.approx(0.05 * DEG, rel=0.03)
    assert abs(np.mean(err_a)) < 4 * 0.1 * DEG / math.sqrt(12000)


def test_fixed_bias_and_random_per_run_bias_statistics():
    cfg = only(alpha_vane=VaneConfig(bias_deg=0.4))
    assert run(Sensors(cfg, seed=0), 3)[-1].alpha_rad - 0.1 == pytest.approx(0.4 * DEG, abs=1e-12)
    cfg = only(pitot_static=PitotStaticConfig(speed_bias_sd_mps=0.5), ins=InsConfig(rate_bias_sd_dph=10.0))
    m = truth()
    bias_v, bias_q = [], []
    for seed in range(400):
        s = Sensors(cfg, seed=seed)
        s.reset(m)
        o = s.sense(m)
        bias_v.append(o.speed_mps - m.speed_mps)
        bias_q.append(o.q_radps)
    # sd of a 400-sample sd: 3.5 % → 12 %
    assert np.std(bias_v) == pytest.approx(0.5, rel=0.12)
    assert np.std(bias_q) == pytest.approx(10.0 * DEG / 3600.0, rel=0.12)


def test_lag_time_constant_from_the_step_response():
    tau = 0.2
    cfg = only(alpha_vane=VaneConfig(lag_s=tau), radar_altimeter=RadarAltimeterConfig(lag_s=0.5))
    m0 = truth(alpha_rad=0.0, altitude_agl_m=100.0)
    out = run(Sensors(cfg, seed=0), 200, m0, alpha_rad=lambda k: 0.1, altitude_agl_m=lambda k: 110.0)
    a = np.array([o.alpha_rad for o in out]) / 0.1
    h = (np.array([o.altitude_agl_m for o in out]) - 100.0) / 10.0
    t63_a = (np.argmax(a >= 1 - math.exp(-1)) + 1) * DT
    t63_h = (np.argmax(h >= 1 - math.exp(-1)) + 1) * DT
    assert t63_a == pytest.approx(tau, abs=DT)
    assert t63_h == pytest.approx(0.5, abs=DT)
    assert lag_coefficient(tau, DT) == pytest.approx(1 - math.exp(-DT / tau), rel=1e-12)


def test_quantisation_step():
    q = 0.5
    cfg = only(alpha_vane=VaneConfig(quant_deg=q))
    out = run(Sensors(cfg, seed=0), 240, truth(alpha_rad=0.0), alpha_rad=lambda k: k * 0.02 * DEG)
    a_deg = np.array([o.alpha_rad for o in out]) / DEG
    true_deg = np.arange(240) * 0.02
    steps = a_deg / q
    assert np.allclose(steps, np.round(steps), atol=1e-9)
    assert np.max(np.abs(a_deg - true_deg)) <= q / 2 + 1e-9
    assert len(np.unique(np.round(steps))) == pytest.approx(240 * 0.02 / q, abs=1.5)


@pytest.mark.parametrize("rate_hz", [20.0, 40.0, 60.0])
def test_sample_and_hold_at_the_unit_rate(rate_hz):
    n_hold = int(120 / rate_hz)
    cfg = only(ins=InsConfig(rate_hz=rate_hz))
    out = run(Sensors(cfg, seed=0), 120, truth(theta_rad=0.0), theta_rad=lambda k: 0.001 * k)
    th = np.array([o.theta_rad for o in out])
    changes = np.flatnonzero(np.diff(th) != 0.0) + 1
    assert list(changes) == list(range(n_hold, 120, n_hold))
    assert np.allclose(th, 0.001 * (np.arange(120) // n_hold) * n_hold)


def test_vane_lever_arm_and_upwash_from_geometry():
    """Vane 6.7 m ahead of the c.g. (structural frame: c.g. x = 8.20 m, vane x = 1.50 m):
    its air velocity is the c.g.'s plus ω × r (checked here with numpy's cross product),
    small-angle α − q·l/V and β + r·l/V."""
    l_m, v, alpha, beta, q, r = 8.20 - 1.50, 70.0, 0.1, 0.02, 0.2, 0.1
    cfg = only(alpha_vane=VaneConfig(lever_arm_m=l_m), beta_vane=VaneConfig(lever_arm_m=l_m))
    m = truth(alpha_rad=alpha, beta_rad=beta, q_radps=q, r_radps=r, speed_mps=v)
    s = Sensors(cfg, seed=0)
    s.reset(m)
    o = s.sense(m)
    vel = v * np.array([math.cos(alpha) * math.cos(beta), math.sin(beta), math.sin(alpha) * math.cos(beta)])
    vel_vane = vel + np.cross([0.0, q, 0.0 + r], [l_m, 0.0, 0.0])
    assert o.alpha_rad == pytest.approx(math.atan2(vel_vane[2], vel_vane[0]), abs=1e-12)
    assert o.beta_rad == pytest.approx(math.asin(vel_vane[1] / np.linalg.norm(vel_vane)), abs=1e-12)
    assert o.alpha_rad - alpha == pytest.approx(-q * l_m / v, rel=0.01)  # −0.01914 rad
    assert o.beta_rad - beta == pytest.approx(r * l_m / v, rel=0.01)
    cfg = only(alpha_vane=VaneConfig(upwash_factor=1.2, upwash_correction=1.0, scale_error=0.05))
    s = Sensors(cfg, seed=0)
    s.reset(m)
    assert s.sense(m).alpha_rad == pytest.approx(1.2 * 1.05 * alpha, rel=1e-12)


def test_air_data_mach_and_qbar_follow_the_sensed_airspeed():
    cfg = only(pitot_static=PitotStaticConfig(speed_bias_mps=3.5))
    m = truth()
    o = run(Sensors(cfg, seed=0), 2)[-1]
    ratio = (70.0 + 3.5) / 70.0
    assert o.speed_mps == pytest.approx(73.5)
    assert o.mach == pytest.approx(0.2 * ratio)
    assert o.qbar_pa == pytest.approx(3000.0 * ratio**2)
    assert o.altitude_m == m.altitude_m


def test_ins_gamma_and_track_follow_the_sensed_velocity():
    cfg = only(ins=InsConfig(velocity_noise_sd_mps=0.5, vertical_noise_sd_mps=0.5))
    m = truth()
    for o in run(Sensors(cfg, seed=4), 50):
        assert o.gamma_rad - m.gamma_rad == pytest.approx(
            math.atan2(o.vertical_speed_mps, o.ground_speed_mps) - math.atan2(-3.5, 68.0), abs=1e-12)
    track_err = np.array([o.track_rad - m.track_rad for o in run(Sensors(cfg, seed=4), 6000)])
    assert np.std(track_err) == pytest.approx(0.5 / 68.0, rel=0.05)


def test_gauss_markov_drift_statistics():
    n_corr = 50.0  # correlation time in samples
    phi = math.exp(-1.0 / n_corr)
    ch = Channel(np.random.SeedSequence(9), drift_sd=1.0, drift_phi=phi)
    x = np.array([ch.sense(0.0) for _ in range(60000)])
    # AR(1) coefficient by least squares; its sd ≈ √((1−φ²)/N) = 0.0008
    assert np.dot(x[1:], x[:-1]) / np.dot(x[:-1], x[:-1]) == pytest.approx(phi, abs=0.005)
    # stationary sd: ≈ N/(2·n_corr) = 600 effective samples → sd of sd ≈ 3 %
    assert np.std(x) == pytest.approx(1.0, rel=0.12)


def test_radar_altimeter_invalid_above_its_height_and_noise_grows_with_height():
    cfg = only(radar_altimeter=RadarAltimeterConfig(max_height_m=1500.0, noise_sd_m=0.2, noise_percent=2.0))
    s = Sensors(cfg, seed=0)
    assert math.isnan(run(s, 3, truth(altitude_agl_m=1600.0))[-1].altitude_agl_m)
    low = np.array([o.altitude_agl_m for o in run(s, 6000, truth(altitude_agl_m=10.0))]) - 10.0
    high = np.array([o.altitude_agl_m for o in run(s, 6000, truth(altitude_agl_m=1000.0))]) - 1000.0
    assert np.std(low) == pytest.approx(math.hypot(0.2, 0.2), rel=0.05)
    assert np.std(high) == pytest.approx(math.hypot(0.2, 20.0), rel=0.05)


def test_heading_lag_across_north_does_not_swing_through_south():
    cfg = only(ins=InsConfig(lag_s=0.2))
    out = run(Sensors(cfg, seed=0), 60, truth(psi_rad=2 * math.pi - 0.01), psi_rad=lambda k: 0.01)
    for o in out:
        err = (o.psi_rad - 0.01 + math.pi) % (2 * math.pi) - math.pi
        assert abs(err) <= 0.02 + 1e-12


# -- failures --------------------------------------------------------------

def test_stuck_and_nan_failures_from_their_time():
    cfg = sensor_config("ideal", {"failures": [{"sensor": "alpha_vane", "kind": "stuck", "time_s": 0.5},
                                               {"sensor": "q_radps", "kind": "nan", "time_s": 0.25}]})
    out = run(Sensors(cfg, seed=0), 120, truth(alpha_rad=0.0), alpha_rad=lambda k: 0.001 * k,
              q_radps=lambda k: 0.01)
    t = np.array([o.t_s for o in out])
    a = np.array([o.alpha_rad for o in out])
    q = np.array([o.q_radps for o in out])
    k_fail = int(np.argmax(t >= 0.5))
    assert np.allclose(a[:k_fail], 0.001 * np.arange(k_fail))
    assert np.all(a[k_fail:] == 0.001 * k_fail)
    assert np.all(np.isnan(q[t >= 0.25])) and np.all(q[t < 0.25] == 0.01)
    assert all(math.isfinite(o.p_radps) and math.isfinite(o.theta_rad) for o in out)


def test_unit_failure_covers_all_its_fields():
    cfg = sensor_config("typical", {"failures": [{"sensor": "ins", "kind": "nan", "time_s": 0.0}]})
    o = run(Sensors(cfg, seed=0), 2)[-1]
    for f in ("theta_rad", "q_radps", "gamma_rad", "track_rad", "nz_g", "vertical_speed_mps"):
        assert math.isnan(getattr(o, f)), f
    assert math.isfinite(o.alpha_rad) and math.isfinite(o.speed_mps)


# -- configuration -----------------------------------------------------------

def test_overrides_nested_and_dotted_and_table():
    a = sensor_config("typical", {"ins": {"rate_hz": 40.0}, "alpha_vane.noise_sd_deg": 0.2})
    assert a.ins.rate_hz == 40.0 and a.alpha_vane.noise_sd_deg == 0.2
    assert a.ins.lag_s == SENSOR_SETS["typical"].ins.lag_s
    b = sensor_config_from_table({"set": "degraded", "radar_altimeter": {"max_height_m": 500.0},
                                  "failures": [{"sensor": "beta_vane", "kind": "nan", "time_s": 3.0}]})
    assert b.name == "degraded" and b.radar_altimeter.max_height_m == 500.0
    assert b.failures[0].fields == ("beta_rad",)
    assert sensor_config_from_table(None) == SENSOR_SETS["typical"]


@pytest.mark.parametrize("overrides, words", [
    ({"alpha_vane": {"noise_sd_deg": 5.0}}, ["sensors.alpha_vane.noise_sd_deg", "0 … 2", "deg"]),
    ({"ins.rate_hz": 50.0}, ["sensors.ins.rate_hz", "divide"]),
    ({"radar_altimeter": {"max_height_m": float("nan")}}, ["sensors.radar_altimeter.max_height_m", "[m]"]),
    ({"pitot_static": {"speed_lag": 0.1}}, ["unknown key sensors.pitot_static.speed_lag", "lag_s"]),
    ({"gps": {}}, ["unknown key sensors.gps", "alpha_vane", "failures"]),
    ({"failures": [{"sensor": "gyro", "kind": "nan"}]}, ["sensors.failures.sensor", "'gyro'", "alpha_vane"]),
    ({"failures": [{"sensor": "ins", "kind": "frozen"}]}, ["sensors.failures.kind", "stuck"]),
    ({"failures": [{"sensor": "ins", "kind": "nan", "time_s": -1}]}, ["sensors.failures.time_s", "[s]"]),
    ({"failures": [{"sensor": "ins", "kind": "nan", "when": 3}]}, ["unknown key sensors.failures[0].when"]),
    ({"stream": 1.5}, ["sensors.stream"]),
])
def test_validation_errors_name_the_key_and_range(overrides, words):
    with pytest.raises(ValueError) as exc:
        sensor_config("typical", overrides)
    msg = str(exc.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)


def test_unknown_set_names_the_sets():
    with pytest.raises(ValueError, match="ideal, typical, degraded"):
        sensor_config("perfect")


def test_every_named_set_in_range_and_sensed_columns():
    for cfg in SENSOR_SETS.values():
        SensorConfig(**{f.name: getattr(cfg, f.name) for f in dataclasses.fields(cfg)})
    assert sensed_column("alpha_rad") == "alpha_sensed_rad"
    assert sensed_column("q_radps") == "q_sensed_radps"
    assert sensed_column("mach") == "mach_sensed"
    assert sensed_column("altitude_agl_m") == "altitude_agl_sensed_m"
    assert "alpha_rad" in SENSED_FIELDS and "canard_rad" not in SENSED_FIELDS


# -- property test -------------------------------------------------------------

_ANGLE = st.floats(-3.1, 3.1)
_UNITS = {"alpha_vane": VaneConfig, "beta_vane": VaneConfig, "pitot_static": PitotStaticConfig, "ins": InsConfig,
          "radar_altimeter": RadarAltimeterConfig}


@st.composite
def in_range_config(draw):
    base = SENSOR_SETS[draw(st.sampled_from(list(SENSOR_SETS)))]
    changes = {}
    for unit, typ in _UNITS.items():
        values = {}
        for f in dataclasses.fields(typ):
            if draw(st.booleans()):
                continue
            lo, hi = f.metadata["range"]
            if f.name == "rate_hz":
                values[f.name] = draw(st.sampled_from([120.0, 60.0, 40.0, 30.0, 24.0, 20.0, 10.0, 1.0]))
            else:
                values[f.name] = draw(st.floats(lo, hi, allow_nan=False))
        changes[unit] = values
    return sensor_config(base.name, changes)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cfg=in_range_config(), seed=st.integers(0, 2**31 - 1), alpha=_ANGLE, beta=st.floats(-1.5, 1.5),
       rates=st.tuples(*[st.floats(-10, 10)] * 3), att=st.tuples(st.floats(-1.5, 1.5), _ANGLE, st.floats(0, 6.28)),
       speeds=st.tuples(st.floats(0, 1000), st.floats(0, 1000), st.floats(-300, 300)),
       h=st.floats(-10, 2e4), nz=st.floats(-10, 10))
def test_any_finite_truth_gives_finite_or_declared_invalid_output(cfg, seed, alpha, beta, rates, att, speeds, h, nz):
    p, q, r = rates
    theta, phi, psi = att
    v, gs, vs = speeds
    m = truth(alpha_rad=alpha, beta_rad=beta, p_radps=p, q_radps=q, r_radps=r, theta_rad=theta, phi_rad=phi,
              psi_rad=psi, speed_mps=v, mach=v / 340.0, qbar_pa=0.6 * v * v, ground_speed_mps=gs,
              vertical_speed_mps=vs, gamma_rad=math.atan2(vs, gs), altitude_agl_m=h, altitude_m=h + 50.0, nz_g=nz)
    s = Sensors(cfg, seed=seed)
    s.reset(m)
    for _ in range(13):
        o = s.sense(m)
        for f in SENSED_FIELDS:
            val = getattr(o, f)
            if f == "altitude_agl_m" and h > cfg.radar_altimeter.max_height_m:
                assert math.isnan(val)
            else:
                assert math.isfinite(val), (f, val)


def test_channel_specs_match_the_measured_white_noise_of_every_field():
    """For every directly measured field of the typical set, the white noise seen in
    a constant-truth run (sd of the differences of consecutive samples / √2: the
    per-run bias cancels, the slow drift nearly does) matches the spec's white
    variance (noise + q²/12)."""
    from dlc.sensors import channel_specs

    cfg = sensor_config("typical")
    specs = channel_specs(cfg)
    m = truth(altitude_agl_m=0.0)
    out = run(Sensors(cfg, seed=21), 12000, m)
    for name, spec in specs.items():
        step = int(120 / spec.rate_hz)
        x = np.array([getattr(o, name) for o in out])[::step]
        measured = np.std(np.diff(x)) / math.sqrt(2)
        assert measured == pytest.approx(math.sqrt(spec.white_variance), rel=0.08), name
        assert spec.delay_s == pytest.approx(spec.lag_s + 0.5 / spec.rate_hz)


# -- the compiled step -----------------------------------------------------------

_ALL_ON = sensor_config("degraded", {"alpha_vane": {"rate_hz": 120.0}, "ins": {"rate_hz": 120.0},
                                     "radar_altimeter": {"max_height_m": 400.0},
                                     "failures": [{"sensor": "pitot_static", "kind": "stuck", "time_s": 30.0}]})


@pytest.mark.parametrize("cfg", [sensor_config("typical"), sensor_config("degraded"), _ALL_ON],
                         ids=["typical", "degraded", "120Hz-stuck"])
def test_compiled_step_equals_the_python_channels_bit_for_bit(cfg):
    """Sensors.sense (one compiled step, dlc.sensors.kernel) against the Python channels
    (Channel.sense per output) over 5000 steps of a varied truth: attitude across ±π, the
    radar altimeter above its range, a NaN input, speeds below the vane and pitot
    thresholds; 120 Hz units use more than a buffer of normals (refills). Every field
    equal, NaN where NaN."""
    def m(k):
        return truth(t_s=k * DT, alpha_rad=0.1 + 0.2 * math.sin(k / 50.0), beta_rad=0.03 * math.cos(k / 30.0),
                     q_radps=0.1 * math.sin(k / 9.0), r_radps=0.05 * math.cos(k / 7.0), p_radps=0.3 * math.sin(k / 5.0),
                     phi_rad=math.pi * math.sin(k / 400.0), psi_rad=(0.01 * k) % (2 * math.pi),
                     speed_mps=0.5 if 3000 <= k < 3010 else 70.0 + 5 * math.sin(k / 80.0),
                     altitude_agl_m=math.nan if k == 1234 else 500.0 * (1 + math.sin(k / 700.0)),
                     vertical_speed_mps=-3.5 + math.sin(k / 60.0), ground_speed_mps=0.05 if k == 77 else 68.0,
                     nz_g=1.0 + 0.1 * math.sin(k / 11.0), weight_on_wheels=k % 2 == 0)

    fast, ref = Sensors(cfg, seed=11), Sensors(cfg, seed=11)
    fast.reset(m(0))
    ref.reset(m(0))
    fields = [f.name for f in dataclasses.fields(Measurement)]
    for k in range(5000):
        t = m(k)
        a, b = fast.sense(t), ref._sense_python(t)
        for f in fields:
            x, y = getattr(a, f), getattr(b, f)
            assert (x == y and type(x) is type(y)) or (x != x and y != y), (k, f, x, y)
    assert fast._idx.max() < 4096 and k > 4096  # the 120 Hz noise streams were refilled
