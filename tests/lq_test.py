"""LQ DLC law on the linear model of BUILDUP §12 (no JSBSim), and one short
nonlinear run for the gust feedforward (the 1 − cos gust scenario)."""

import dataclasses
import math

import numpy as np

from dlc.laws.reserve import CanardReserveConfig
import pytest

from dlc.analysis.linear_sim import LinearTrim, measurement_from_linear, simulate_linear
from dlc.analysis.step_metrics import step_metrics
from dlc.laws.base import Commands, Law, PilotInput
from dlc.laws.base import ground_alpha_rad
from dlc.laws.lq import LQConfig, LQLaw, SurfaceLimits, design_lq, saturate
from dlc.linear_model import pitch_model
from dlc.linear_model import LinearModel
from dlc.pilot.stick import StickConfig

from dlc.reference_model import BUILDUP_A as A, BUILDUP_B as B, buildup_model  # noqa: E402

MODEL = buildup_model()


def fly(cfg=None, stick=1.0, t_on=1.0, t_off=None, duration=12.0, reserve=None, **kw):
    cfg = cfg or LQConfig()
    d = design_lq(MODEL, cfg)
    law = LQLaw(d, reserve=reserve)

    def pilot(t):
        on = t >= t_on and (t_off is None or t < t_off)
        return PilotInput(pitch_stick=stick if on else 0.0)

    return d, law, simulate_linear(d.model, law, pilot, duration, limits=cfg.limits, **kw)


def test_law_protocol_and_design_shapes():
    d = design_lq(MODEL)
    law = LQLaw(d)
    assert isinstance(law, Law)
    assert law.rate_hz == 120.0
    assert d.L.shape == (2, 3) and d.Li.shape == (2, 2) and d.Kaw.shape == (2, 2)
    # θ appended as θ̇ = q when the model has only α, q
    m3 = pitch_model(MODEL)
    assert m3.state_names == ("alpha_rad", "q_radps", "theta_rad")
    assert m3.A[2, 1] == 1.0 and np.all(m3.B[2] == 0)


def test_closed_loop_stable_and_open_loop_unstable():
    d = design_lq(MODEL)
    assert np.max(MODEL.eigenvalues().real) > 0  # statically unstable airframe
    assert np.max(d.closed_loop_poles.real) < 0
    Acl = d.A_aug - d.B_aug @ d.K
    assert np.allclose(np.sort_complex(np.linalg.eigvals(Acl)), np.sort_complex(d.closed_loop_poles), atol=1e-6)


def test_integrators_remove_steady_error_and_hold_theta():
    d, law, r = fly(duration=15.0)
    g = np.degrees(r["gamma_rad"] - r["gamma_rad"][0])
    dth = np.degrees(r["theta_rad"] - r["theta_rad"][0])
    assert abs(g[-1] - 3.0) < 0.01  # integrators: no steady error in γ
    assert abs(dth[-1]) < 0.01  # nor in θ
    # DLC: γ moves by α, θ (nearly) constant
    assert np.max(np.abs(dth)) < 0.5


def test_integrators_carry_the_steady_state():
    """At the new steady state the surfaces sit off trim (direct lift at
    constant θ) and the integrators hold them there (eq. 4.1)."""
    _, law, r = fly(duration=15.0)
    assert abs(r["canard_rad"][-1] - r["canard_rad"][0]) > math.radians(1.0)
    assert abs(r["lq_i_gamma_rads"][-1] - r["lq_i_gamma_rads"][0]) > 1e-3


def test_feedforward_speeds_up():
    base = LQConfig()
    _, _, r_ff = fly(base)
    _, _, r_no = fly(dataclasses.replace(base, feedforward_a=0.0))
    m_ff = step_metrics(r_ff["t_s"], np.degrees(r_ff["gamma_rad"]), 1.0, final=3.0)
    m_no = step_metrics(r_no["t_s"], np.degrees(r_no["gamma_rad"]), 1.0, final=3.0)
    assert m_ff.tau_s < m_no.tau_s


def test_antiwindup_sign_command_follows_saturation():
    """A canard-saturating step (canard limited to ±18°, the full step needs
    about 22°): with anti-windup the unsaturated command stays near the
    saturated one; without, it winds up and γ overshoots (thesis fig. 5.28 vs 5.29)."""
    lim = SurfaceLimits(canard_min_deg=-18.0, canard_max_deg=18.0)
    cfg = LQConfig(limits=lim, governor=False)  # the governor would keep the canard off its limit
    off = CanardReserveConfig(enabled=False)  # and so would the canard reserve
    d, _, r_aw = fly(cfg, t_on=1.0, t_off=6.0, duration=12.0, reserve=off)
    # Li Kaw is positive definite: the feedback drives ū towards ū_sat
    assert np.all(np.linalg.eigvals(d.Li @ d.Kaw).real > 0)
    _, _, r_no = fly(dataclasses.replace(cfg, antiwindup=False), t_on=1.0, t_off=6.0, duration=12.0, reserve=off)
    t = r_aw["t_s"]
    held = (t > 2.0) & (t < 6.0)  # after the rate-limited transient, stick held

    def gap(r):
        return np.mean(np.abs(r["lq_canard_unsat_rad"] - r["lq_canard_cmd_rad"])[held])

    assert gap(r_no) > 5 * gap(r_aw)
    assert np.max(r_aw["canard_cmd_rad"]) <= math.radians(18.0) + 1e-12
    assert np.max(r_aw["canard_cmd_rad"]) >= math.radians(18.0) - 1e-9  # it did saturate
    g_aw = np.degrees(r_aw["gamma_rad"] - r_aw["gamma_rad"][0])
    g_no = np.degrees(r_no["gamma_rad"] - r_no["gamma_rad"][0])
    assert np.max(g_no) > 3.0 + 1.0  # windup: overshoot past the 3° reference
    assert np.max(g_aw) < np.max(g_no) - 1.0


def test_commands_within_limits_and_rate():
    cfg = LQConfig()
    for stick in (7 / 6, -1.0):
        _, _, r = fly(cfg, stick=stick, duration=6.0)
        c, e = r["canard_cmd_rad"], r["elevator_cmd_rad"]
        lo, hi = cfg.limits.lower_rad, cfg.limits.upper_rad
        assert np.all((c >= lo[0]) & (c <= hi[0])) and np.all((e >= lo[1]) & (e <= hi[1]))
        rate = np.abs(np.diff(c)) * 120.0
        assert np.max(rate) <= cfg.limits.rate_radps * (1 + 1e-9)


def test_saturate_rate_then_position():
    lim = SurfaceLimits()
    u = saturate(np.array([1.0, -1.0]), np.zeros(2), 0.1, lim)
    assert u == pytest.approx([math.radians(5.6), -math.radians(5.6)])
    u = saturate(np.array([1.0, 0.0]), np.array([math.radians(24.0), 0.0]), 1.0, lim)
    assert u[0] == pytest.approx(math.radians(25.0))


def test_nan_measurement_holds_finite_commands():
    d = design_lq(MODEL)
    law = LQLaw(d)
    trim = LinearTrim()
    m0 = measurement_from_linear(0.0, np.zeros(3), np.array([0.0, trim.elevator_rad]), trim)
    law.reset(m0)
    c1 = law.update(m0, PilotInput(pitch_stick=1.0))
    bad = dataclasses.replace(m0, alpha_rad=float("nan"), t_s=1 / 120)
    c2 = law.update(bad, PilotInput(pitch_stick=1.0))
    assert isinstance(c2, Commands)
    assert c2 == c1 and math.isfinite(c2.canard_rad) and math.isfinite(c2.elevator_rad)
    assert law.invalid_count == 1
    # NaN α_trim is held by the moving average; NaN stick held by the stick mapper
    c3 = law.update(dataclasses.replace(m0, alpha_trim_rad=float("nan")), PilotInput(pitch_stick=float("nan")))
    assert math.isfinite(c3.canard_rad) and law.stick.invalid_count == 1
    tel = law.telemetry()
    assert all(math.isfinite(v) for v in tel.values())


def test_bumpless_engage():
    d = design_lq(MODEL)
    law = LQLaw(d)
    trim = LinearTrim()
    surf = np.array([0.0, trim.elevator_rad])
    # α_trim schedule 1° off the actual trim α: still no jump at engage
    m0 = measurement_from_linear(0.0, np.zeros(3), surf, trim, alpha_trim_rad=trim.alpha_rad + math.radians(1.0))
    law.reset(m0)
    c = law.update(m0, PilotInput())
    assert c.canard_rad == pytest.approx(surf[0], abs=1e-6)
    assert c.elevator_rad == pytest.approx(surf[1], abs=1e-6)


def test_setpoint_mode_overshoot_small():
    cfg = LQConfig(stick=StickConfig(mode="setpoint"))
    _, _, r = fly(cfg, t_on=1.0, t_off=3.0, duration=12.0)
    m = step_metrics(r["t_s"], np.degrees(r["gamma_rad"]), 1.0, final=3.0)
    assert m.overshoot_pct < 10.0
    assert abs(np.degrees(r["gamma_rad"][-1] - r["gamma_rad"][0]) - 3.0) < 0.02


@pytest.mark.parametrize(
    "kw",
    [dict(q_theta=-1.0), dict(r_canard=0.0), dict(feedforward_a=1.5), dict(kaw_per_s=-1.0),
     dict(rate_hz=50.0), dict(trim_alpha_window=0), dict(q_alpha=float("nan")), dict(gust_feedforward=2.5),
     dict(gust_lag_s=-0.1)],
)
def test_config_validation(kw):
    with pytest.raises(ValueError) as e:
        LQConfig(**kw)
    assert next(iter(kw)) in str(e.value)


def test_design_rejects_bad_model():
    with pytest.raises(ValueError, match="canard_rad"):
        design_lq(LinearModel(A, B, ("alpha_rad", "q_radps"), ("a", "b")))
    with pytest.raises(ValueError, match="continuous"):
        design_lq(MODEL.discretize(0.01))


def test_bench_lq_update(benchmark):
    """Cost of one 120 Hz LQ update (benchmark; disabled by default: runs once)."""
    law = LQLaw(design_lq(MODEL))
    trim = LinearTrim()
    m0 = measurement_from_linear(0.0, np.zeros(3), np.array([0.0, trim.elevator_rad]), trim)
    law.reset(m0)
    p = PilotInput(pitch_stick=0.5)
    c = benchmark(law.update, m0, p)
    assert math.isfinite(c.canard_rad)


def test_governor_keeps_canard_headroom_and_stability():
    """Canard limited to ±14° (the full-aft step needs 17° in steady state
    and 22° in the transient): with the governor the canard stays off its
    limit after the transient, the loop stays stable, and γ settles below the
    commanded 3° (θ held); without the governor and anti-windup the same step
    diverges on this unstable airframe."""
    lim = SurfaceLimits(canard_min_deg=-14.0, canard_max_deg=14.0)
    cfg = LQConfig(limits=lim)
    _, law, r = fly(cfg, t_on=1.0, duration=20.0)
    t = r["t_s"]
    late = t > 6.0
    assert np.max(r["lq_canard_unsat_rad"][late]) < math.radians(14.0)
    g = np.degrees(r["gamma_rad"] - r["gamma_rad"][0])
    assert 1.0 < g[-1] < 2.9
    assert np.max(np.abs(np.degrees(r["theta_rad"] - r["theta_rad"][0]))[late]) < 0.5
    assert r["lq_governor_rad"][-1] > 0
    _, _, r_free = fly(dataclasses.replace(cfg, governor=False, antiwindup=False), t_on=1.0, duration=20.0)
    assert np.max(np.abs(np.degrees(r_free["gamma_rad"] - r_free["gamma_rad"][0]))) > 10.0


def test_alpha_trim_is_smoothed_by_the_window():
    """A 1° jump of the conventional law's α_trim reaches the law only through
    the moving average: after k samples it has moved by k/window of the jump."""
    for window in (2000, 50):
        law = LQLaw(design_lq(MODEL, LQConfig(trim_alpha_window=window)))
        trim = LinearTrim()
        m0 = measurement_from_linear(0.0, np.zeros(3), np.array([0.0, trim.elevator_rad]), trim)
        law.reset(m0)
        jumped = dataclasses.replace(m0, alpha_trim_rad=m0.alpha_trim_rad + math.radians(1.0))
        for _ in range(40):
            law.update(jumped, PilotInput())
        moved = math.degrees(law.telemetry()["lq_alpha_trim_smooth_rad"] - m0.alpha_trim_rad)
        assert moved == pytest.approx(40 / window, rel=1e-6)


def test_setpoint_to_delta_switch_in_flight_keeps_gamma():
    cfg = LQConfig(stick=StickConfig(mode="setpoint"))
    d = design_lq(MODEL, cfg)
    law = LQLaw(d)

    def pilot(t):
        if abs(t - 6.0) < 1e-9:
            law.set_stick_mode("delta")
        return PilotInput(pitch_stick=-1.0 if 1.0 <= t < 2.0 else 0.0)

    r = simulate_linear(d.model, law, pilot, 12.0)
    g = np.degrees(r["gamma_rad"] - r["gamma_rad"][0])
    assert law.stick.mode == "delta"
    assert g[-1] == pytest.approx(-1.5, abs=0.02)  # 1 s at 1.5 °/s, kept after the switch


def _meas_from_body_velocity(alpha, theta, phi, psi, speed=95.0, beta=0.0, wind_alpha=0.0):
    """A consistent Measurement: ground velocity from body (α, β, φ, θ, ψ);
    the air-data α differs from it by ``wind_alpha``."""
    vb = speed * np.array([math.cos(alpha) * math.cos(beta), math.sin(beta), math.sin(alpha) * math.cos(beta)])
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                              math.cos(psi), math.sin(psi))
    # body -> NED (transpose of the NED -> body DCM)
    dcm = np.array([[ct * cp, ct * sp, -st],
                    [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
                    [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct]])
    vn, ve, vd = dcm.T @ vb
    vh = math.hypot(vn, ve)
    trim = LinearTrim()
    m = measurement_from_linear(0.0, np.zeros(3), np.array([0.0, trim.elevator_rad]), trim)
    return dataclasses.replace(m, alpha_rad=alpha + wind_alpha, theta_rad=theta, phi_rad=phi, psi_rad=psi,
                               beta_rad=beta, ground_speed_mps=vh, track_rad=math.atan2(ve, vn),
                               vertical_speed_mps=-vd, gamma_rad=math.atan2(-vd, vh))


@pytest.mark.parametrize("phi_deg,psi_deg,beta_deg", [(0, 0, 0), (15, 40, 0), (-25, 200, 2)])
def test_ground_alpha_is_the_air_alpha_in_still_air(phi_deg, psi_deg, beta_deg):
    a, th = math.radians(6.5), math.radians(3.5)
    m = _meas_from_body_velocity(a, th, math.radians(phi_deg), math.radians(psi_deg), beta=math.radians(beta_deg))
    assert ground_alpha_rad(m) == pytest.approx(a, abs=1e-9)
    # an up-gust raises the air-data α only
    m2 = dataclasses.replace(m, alpha_rad=m.alpha_rad + 0.01)
    assert ground_alpha_rad(m2) == pytest.approx(a, abs=1e-9)


def _first_command(cfg, wind_alpha):
    d = design_lq(MODEL, cfg)
    law = LQLaw(d)
    trim = LinearTrim()
    m0 = measurement_from_linear(0.0, np.zeros(3), np.array([0.0, trim.elevator_rad]), trim)
    law.reset(m0)
    law.update(dataclasses.replace(m0, alpha_rad=m0.alpha_rad + wind_alpha), PilotInput())
    return d, law.u_unsat.copy()


def test_gust_feedforward_cancels_the_wind_alpha_quasi_steadily():
    """An up-gust (air-data α up, motion unchanged): with the defaults the
    command moves by −u_per_gamma·α_w (the deflection that cancels the gust's
    force and moment, eq. 2.4 steady state); fed the air-data α instead, the
    α gain of L would add lift (the up-gust read as a loss of γ)."""
    aw = math.radians(0.1)
    cfg = LQConfig(gust_lag_s=0.0)
    d, u_gust = _first_command(cfg, aw)
    _, u_calm = _first_command(cfg, 0.0)
    assert np.allclose(u_gust - u_calm, -d.u_per_gamma * aw, rtol=1e-6, atol=1e-12)
    # the deflection cancels the gust's α̇ and q̇ terms of the design model
    A2, B2 = d.model.A[:2], d.model.B[:2]
    assert np.allclose(A2[:, 0] * aw + B2 @ (u_gust - u_calm), 0.0, atol=1e-12)
    off = dataclasses.replace(cfg, gust_feedforward=0.0, alpha_over_ground=False)
    d0, u0_gust = _first_command(off, aw)
    _, u0_calm = _first_command(off, 0.0)
    du = u0_gust - u0_calm
    assert np.allclose(du, -d0.L[:, 0] * aw, rtol=1e-6)
    # lift-adding direction: the same side as the steady deflection for +Δγ
    assert float(du @ d0.u_per_gamma) > 0.0


def test_gust_lag_filters_the_wind_alpha():
    cfg = LQConfig(gust_lag_s=0.5)
    d = design_lq(MODEL, cfg)
    law = LQLaw(d)
    trim = LinearTrim()
    m0 = measurement_from_linear(0.0, np.zeros(3), np.array([0.0, trim.elevator_rad]), trim)
    law.reset(m0)
    aw = math.radians(0.2)
    for _ in range(60):  # 0.5 s = one time constant
        law.update(dataclasses.replace(m0, alpha_rad=m0.alpha_rad + aw), PilotInput())
    assert law.alpha_wind_rad == pytest.approx(aw * (1 - (1 - 1 / 60) ** 60), rel=1e-6)
    assert law.telemetry()["lq_alpha_wind_rad"] == pytest.approx(law.alpha_wind_rad)


def test_gust_alleviation_on_the_nonlinear_aircraft(monkeypatch):
    """1 − cos vertical gust, 3 m/s down (scripts/gust_vertical.toml), hands
    off: with the gust feedforward and α over the ground the path deviates
    much less than with the thesis' law fed the air-data α."""
    from pathlib import Path

    import dataclasses

    from dlc.laws import registry
    from dlc.study.runner import run_one
    from dlc.study.scenario import load_scenario

    sc = load_scenario(Path(__file__).resolve().parents[1] / "scripts" / "gust_vertical.toml")
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._registry()))  # the test law stays local
    off = LQConfig(gust_feedforward=0.0, alpha_over_ground=False)
    lq = registry.get_law("lq")
    registry.register_law(dataclasses.replace(lq, name="lq_test_no_gust_ff",
                                              build=lambda model, trim, cfg: lq.build(model, trim, off)))
    on = run_one(sc, "lq", 1, with_trace=False)
    no = run_one(sc, "lq_test_no_gust_ff", 1, with_trace=False)
    assert on["status"] == "ok" and no["status"] == "ok", (on.get("reason"), no.get("reason"))
    assert on["gamma_peak_deg"] < 0.5 * no["gamma_peak_deg"]


def test_gust_feedforward_keeps_canard_headroom():
    """A strong down-gust: the feedforward is scaled so that it does not take
    the canard closer than gust_canard_headroom_deg to its +25° stop."""
    cfg = LQConfig(gust_lag_s=0.0, gust_canard_headroom_deg=8.0)
    d = design_lq(MODEL, cfg)
    aw = -math.radians(10.0)  # −u_per_gamma·α_w would ask ≈ +57° of canard
    assert float(-d.u_per_gamma[0] * aw) > math.radians(25.0)
    d_, u = _first_command(cfg, aw)
    assert u[0] == pytest.approx(math.radians(25.0 - 8.0), abs=1e-9)
    # both surfaces scaled together: the deflection stays along u_per_gamma
    _, u_calm = _first_command(cfg, 0.0)
    du = u - u_calm
    assert du[0] * d.u_per_gamma[1] == pytest.approx(du[1] * d.u_per_gamma[0], rel=1e-6)
    # a small gust is not scaled
    _, u_small = _first_command(cfg, -math.radians(0.1))
    assert np.allclose(u_small - u_calm, d.u_per_gamma * math.radians(0.1), rtol=1e-6)


def test_gust_headroom_validation():
    with pytest.raises(ValueError, match="gust_canard_headroom_deg"):
        LQConfig(gust_canard_headroom_deg=40.0)


# -- airspeed-gust feed-forward of the sensed law (issue 14) -------------------------------------------
G_MPS2, V_MPS = 9.80665, 95.0
#: the speed column of the α̇ and q̇ rows from lift ∝ V² at trim (L = m g): ∂α̇/∂V = −2 g / V²; the
#: moment at trim is zero, so ∂q̇/∂V = 0 (an independent source, not the code's linearisation)
SPEED_COLUMN = np.array([-2.0 * G_MPS2 / V_MPS ** 2, 0.0])


def _speed_model():
    m3 = pitch_model(MODEL)
    A = np.zeros((4, 4))
    A[:3, :3] = m3.A
    A[:2, 3] = SPEED_COLUMN
    B = np.vstack([m3.B, np.zeros((1, 2))])
    return LinearModel(A, B, m3.state_names + ("speed_mps",), m3.input_names)


def _typical_sensors(**overrides):
    from dlc.sensors import sensor_config

    return sensor_config("typical", overrides or None)


def _sensed_commands(cfg, airspeed_gust_mps, ground_speed_change_mps=0.0, steps=240):
    """The sensed law on constant (noise-free) samples for ``steps``, then the pitot airspeed up by
    ``airspeed_gust_mps`` and the INS ground speed by ``ground_speed_change_mps`` for ``steps``:
    the unsaturated command before and after."""
    d = design_lq(_speed_model(), cfg)
    law = LQLaw(d)
    trim = LinearTrim()
    m0 = measurement_from_linear(0.0, np.zeros(3), np.array([0.0, trim.elevator_rad]), trim)
    m0 = dataclasses.replace(m0, ground_speed_mps=m0.speed_mps, vertical_speed_mps=0.0, gamma_rad=0.0,
                             theta_rad=m0.alpha_rad, track_rad=0.0, psi_rad=0.0, phi_rad=0.0)
    dt = law.dt_s
    for k in range(int(law.engage_history_s / dt) + 1):
        law.observe(dataclasses.replace(m0, t_s=k * dt))
    t = int(law.engage_history_s / dt) * dt
    law.reset(dataclasses.replace(m0, t_s=t))
    for _ in range(steps):
        t += dt
        law.update(dataclasses.replace(m0, t_s=t), PilotInput())
    u_calm = law.u_unsat.copy()
    xi_calm = law.xi.copy()
    for _ in range(steps):
        t += dt
        law.update(dataclasses.replace(m0, t_s=t, speed_mps=m0.speed_mps + airspeed_gust_mps,
                                       ground_speed_mps=m0.ground_speed_mps + ground_speed_change_mps), PilotInput())
    return d, law, u_calm, law.u_unsat.copy(), xi_calm


def test_airspeed_gust_feedforward_cancels_the_lift_of_the_wind_along_the_path():
    """A head gust (pitot airspeed +1 m/s, INS ground speed unchanged): the sensed law's command moves
    by −u_per_speed·ΔV_w, the deflection whose force and moment cancel the speed column of the α̇ and
    q̇ rows (lift ∝ V²); the same speed change seen by the INS too (the aircraft's own speed) moves
    nothing (the complementary filter passes only the wind's part)."""
    cfg = LQConfig(sensors=_typical_sensors(), sensed_reference_theta_gain=0.0)
    d, law, u_calm, u_gust, xi_calm = _sensed_commands(cfg, 1.0)
    B2 = d.model.B[:2]
    assert np.allclose(B2 @ d.u_per_speed, SPEED_COLUMN, atol=1e-12)
    # α̇ per m/s −2 g / V² = −2.2e-3 1/s: a head gust adds lift, so its feed-forward −u_per_speed·ΔV_w
    # moves the surfaces the way of a γ reduction (against the steady deflection per +Δγ)
    assert float(-d.u_per_speed @ d.u_per_gamma) < 0.0
    # after 2 s (20 τ of the filter) the feed-forward is through; the integrators have moved little
    du = u_gust - u_calm
    du_int = -d.Li @ (law.xi - xi_calm)
    assert np.allclose(du - du_int, -d.u_per_speed * 1.0, rtol=0.02, atol=1e-6)
    assert law.telemetry()["lq_airspeed_gust_mps"] == pytest.approx(1.0, rel=1e-3)
    # the aircraft's own speed change (pitot and INS alike): no feed-forward
    _, law2, u_calm2, u_same, xi2 = _sensed_commands(cfg, 1.0, ground_speed_change_mps=1.0)
    assert law2.telemetry()["lq_airspeed_gust_mps"] == pytest.approx(0.0, abs=1e-6)
    # (what moves is the integrators and the estimators' transient: < 1 % of the head gust's deflection)
    assert np.all(np.abs(u_same - u_calm2 + d.Li @ (law2.xi - xi2)) < 0.01 * np.abs(d.u_per_speed))


def test_airspeed_gust_feedforward_only_on_sensed_signals_and_switchable():
    assert design_lq(_speed_model(), LQConfig()).u_per_speed is None  # exact signals: unchanged law
    assert design_lq(_speed_model(), LQConfig(sensors=_typical_sensors(),
                                              sensed_airspeed_gust_feedforward=0.0)).u_per_speed is None
    assert design_lq(MODEL, LQConfig(sensors=_typical_sensors())).u_per_speed is None  # no speed state
    law = LQLaw(design_lq(_speed_model(), LQConfig(sensors=_typical_sensors())))
    assert law.speed_gust is not None and law.speed_gust._lag.a < 1.0  # the pitot's extra lag matched


@pytest.mark.parametrize("kw", [dict(sensed_airspeed_gust_feedforward=2.5), dict(sensed_airspeed_gust_feedforward=-0.1),
                                dict(sensed_airspeed_gust_tau_s=0.0), dict(sensed_airspeed_gust_tau_s=float("nan"))])
def test_airspeed_gust_config_validation(kw):
    with pytest.raises(ValueError) as e:
        LQConfig(**kw)
    assert next(iter(kw)) in str(e.value)


def _reserve_run(hold: bool, steps=600):
    """The sensed law on constant samples (the aircraft does not respond) with the stick full aft: the
    integrated γ error drives the canard demand into the reserve. Returns [(reserve active before the
    step, Δxi of the step)]."""
    cfg = LQConfig(sensors=_typical_sensors(), sensed_reserve_holds_integrators=hold, governor=False)
    law = LQLaw(design_lq(_speed_model(), cfg), reserve=CanardReserveConfig(enabled=True))
    trim = LinearTrim()
    m0 = measurement_from_linear(0.0, np.zeros(3), np.array([0.0, trim.elevator_rad]), trim)
    m0 = dataclasses.replace(m0, ground_speed_mps=m0.speed_mps, vertical_speed_mps=0.0, gamma_rad=0.0,
                             theta_rad=m0.alpha_rad, track_rad=0.0, psi_rad=0.0, phi_rad=0.0)
    law.reset(m0)
    out, t = [], 0.0
    for _ in range(steps):
        t += law.dt_s
        active, xi = law.reserve.active, law.xi.copy()
        law.update(dataclasses.replace(m0, t_s=t), PilotInput(pitch_stick=1.0))
        out.append((active, law.xi - xi))
    return out


def test_integrators_hold_while_the_canard_reserve_holds_the_canard():
    """Conditional integration of the sensed law: while the reserve keeps the canard inside its travel
    (its pitching moment moved to the elevator, its lift lost) the θ and γ integrators do not move;
    without the option they go on integrating the γ error."""
    held = _reserve_run(True)
    assert sum(a for a, _ in held) > 50  # the reserve was reached
    assert all(np.all(dxi == 0.0) for a, dxi in held if a)
    assert any(np.any(dxi != 0.0) for a, dxi in held if not a)
    free = _reserve_run(False)
    assert sum(a for a, _ in free) > 50
    assert all(np.any(dxi != 0.0) for a, dxi in free if a)


def test_reserve_hold_validation():
    with pytest.raises(ValueError, match="sensed_reserve_holds_integrators"):
        LQConfig(sensed_reserve_holds_integrators=1)
