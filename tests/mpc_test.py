"""Tests of the MPC DLC law (dlc.laws.mpc): Kalman integral action, target,
fallback, limits, registry, and one closed loop on the nonlinear aircraft."""

import dataclasses
import math
from dataclasses import fields

import numpy as np
import pytest

from dlc.laws.base import Measurement, PilotInput
from dlc.laws.base import ground_alpha_rad
from dlc.laws.mpc import MPCConfig, MPCLaw, design_mpc

from dlc.reference_model import BUILDUP_A as A2, BUILDUP_B as B2, buildup_model  # noqa: E402

MODEL = buildup_model()
ALPHA0 = 0.06
THETA0 = 0.06
CANARD0 = 0.0
ELEV0 = math.radians(-2.0)


def _meas(t, x, u, alpha_trim=ALPHA0, gamma_offset=0.0):
    """Measurement of the model state x = [Δα, q, Δθ] (surfaces at u), or of the
    actuator model's x = [Δα, q, Δθ, Δδc, Δδe] (surfaces at trim + x[3:])."""
    if len(x) == 5:
        u = (CANARD0 + x[3], ELEV0 + x[4])
    f = {fl.name: 0.0 for fl in fields(Measurement)}
    f.update(t_s=t, alpha_rad=ALPHA0 + x[0], q_radps=x[1], theta_rad=THETA0 + x[2],
             gamma_rad=x[2] - x[0] + gamma_offset,
             alpha_trim_rad=alpha_trim, canard_rad=u[0], elevator_rad=u[1], weight_on_wheels=False,
             speed_mps=95.0)
    return Measurement(**f)


def _fly(law, n, stick, disturbance=None, plant=None, gamma_offset=None):
    """Fly ``law`` on its own discrete model (or ``plant`` (A, B)) for n samples.

    stick(k) -> pitch stick; disturbance(k) -> additive state disturbance per sample;
    gamma_offset(k) -> measured γ minus θ + α [rad] (a vertical wind: the ground-relative
    γ differs from the air-relative θ − α). Returns arrays of the measured Δγ, Δθ [rad]
    and the commands [rad].
    """
    d = law.design.discrete
    A, B = (d.A, d.B) if plant is None else plant
    x = np.zeros(A.shape[0])
    u0 = np.array([CANARD0, ELEV0])
    u = u0.copy()
    law.reset(_meas(0.0, x, u))
    g, th, cmds = [], [], []
    go = gamma_offset if gamma_offset else (lambda k: 0.0)
    for k in range(n):
        c = law.update(_meas(k * law.dt_s, x, u, gamma_offset=go(k)), PilotInput(pitch_stick=stick(k)))
        u = np.array([c.canard_rad, c.elevator_rad])
        w = np.zeros(len(x))
        if disturbance:
            w[:3] = disturbance(k)
        x = A @ x + B @ (u - u0) + w
        g.append(x[2] - x[0] + go(k + 1))
        th.append(x[2])
        cmds.append(u)
    return np.array(g), np.array(th), np.array(cmds)


def test_offset_free_tracking_with_a_constant_disturbance():
    law = MPCLaw(MODEL, MPCConfig())
    n = law.rate_hz / 30.0  # samples per 30 Hz sample (the times below are in 30 Hz samples)
    dist = np.array([0.0005, 0.003, 0.0]) / n  # constant α and q disturbance per sample (the same per second)
    g, th, u = _fly(law, int(900 * n), lambda k: 1.0 if k >= 15 * n else 0.0, lambda k: dist if k >= 120 * n else 0.0)
    # Δγ reference 3°, Δθ reference 0: reached before the disturbance (3.67 s), and again after it
    assert abs(math.degrees(g[int(110 * n)]) - 3.0) < 0.1
    assert abs(math.degrees(th[int(110 * n)])) < 0.1
    assert abs(math.degrees(g[-1]) - 3.0) < 0.01
    assert abs(math.degrees(th[-1])) < 0.01
    # the disturbance estimate took the constant disturbance
    assert np.allclose(law.xe[law.nx:law.nx + 3], dist, atol=1e-6)
    assert law.fallback_count == 0


@pytest.mark.parametrize("measure_gamma", [True, False])
def test_offset_free_in_the_measured_gamma_under_a_vertical_wind(measure_gamma):
    # a steady downdraft: the measured (ground-relative) γ is the model's θ − α minus w/V
    off = -math.atan2(3.0, 95.0)
    law = MPCLaw(MODEL, MPCConfig(measure_gamma=measure_gamma))
    n = round(law.rate_hz)  # samples per second
    g, th, u = _fly(law, 20 * n, lambda k: 0.0, gamma_offset=lambda k: off if k >= n else 0.0)
    if measure_gamma:
        # the filter finds the offset (d_γ) and the target moves α so that the measured γ returns
        assert abs(law.xe[2 * law.nx] - off) < 1e-6
        assert abs(math.degrees(g[-1])) < 0.01
        assert abs(math.degrees(g[n - 1 + 3 * n])) < 0.5 * abs(math.degrees(off))  # half recovered within 3 s
    else:
        # the thesis' filter holds θ − α: the measured γ keeps the whole offset
        assert abs(math.degrees(g[-1]) - math.degrees(off)) < 0.01
    assert abs(math.degrees(th[-1])) < 0.01  # θ held (DLC) either way
    assert law.fallback_count == 0


def test_least_squares_target_is_a_steady_state_on_the_reference():
    d = design_mpc(MODEL, MPCConfig(model_actuators=False))  # the thesis' 3-state model
    dm = d.discrete
    d_hat = np.array([1e-3, -2e-3, 5e-4])
    r_gamma, r_theta = math.radians(2.0), 0.0
    t = d.T_target @ np.concatenate([-d_hat, [r_theta - r_gamma, 0.0, r_theta]])
    xr, ur = t[:3], t[3:]
    assert np.allclose(dm.A @ xr + dm.B @ ur + d_hat, xr, atol=1e-6)  # steady state (3.18)
    assert abs(xr[2] - r_theta) < 1e-5 and abs((xr[2] - xr[0]) - r_gamma) < 1e-5


def test_forced_failures_fall_back_to_the_plan_then_lq_and_limits_hold():
    cfg = MPCConfig()
    law = MPCLaw(MODEL, cfg)
    d = law.design.discrete
    x = np.zeros(d.A.shape[0])
    u0 = np.array([CANARD0, ELEV0])
    u = u0.copy()
    law.reset(_meas(0.0, x, u))
    du_max = math.radians(cfg.limits.rate_dps) * cfg.dt_s
    sources = []
    prev = u.copy()
    for k in range(60):
        if k == 20:
            law.force_failures(cfg.horizon + 6)  # longer than the plan: the LQ law must take over
        c = law.update(_meas(k * law.dt_s, x, u), PilotInput(pitch_stick=1.0 if k >= 10 else 0.0))
        u = np.array([c.canard_rad, c.elevator_rad])
        assert np.all(np.isfinite(u))
        assert np.all(np.abs(u - prev) <= du_max + 1e-12)
        assert cfg.limits.lower_rad[0] - 1e-12 <= u[0] <= cfg.limits.upper_rad[0] + 1e-12
        assert cfg.limits.lower_rad[1] - 1e-12 <= u[1] <= cfg.limits.upper_rad[1] + 1e-12
        sources.append(law.source)
        prev = u
        x = d.A @ x + d.B @ (u - u0)
    assert law.fallback_count == cfg.horizon + 6
    assert law.plan_fallback_count == cfg.horizon - 1  # moves 1 … N−1 of the last good plan
    assert law.lq_fallback_count == 7
    assert sources[20] == 1 and sources[20 + cfg.horizon] == 2
    assert sources[-1] == 0  # back on the MPC
    tel = law.telemetry()
    assert tel["mpc_fallback_count"] == cfg.horizon + 6 and all(math.isfinite(v) for v in tel.values())


def test_commands_stay_within_limits_for_wild_stick_and_solver_osqp():
    for solver in ("fast", "osqp"):
        cfg = MPCConfig(solver=solver, horizon=4)
        law = MPCLaw(MODEL, cfg)
        rng = np.random.default_rng(1)
        sticks = rng.choice([-1.0, 7.0 / 6.0, 0.0, float("nan"), 5.0], size=90)
        _g, _t, u = _fly(law, 90, lambda k: sticks[k])
        du = np.abs(np.diff(u, axis=0))
        assert np.all(du <= math.radians(cfg.limits.rate_dps) * cfg.dt_s + 1e-12)
        assert np.all(u >= cfg.limits.lower_rad - 1e-12) and np.all(u <= cfg.limits.upper_rad + 1e-12)
        assert law.stick.invalid_count > 0 and law.stick.clipped_count > 0


def test_model_mismatch_non_finite_measurement_and_rates():
    law = MPCLaw(MODEL, MPCConfig(rate_hz=60.0, horizon=8))
    assert law.dt_s == pytest.approx(1 / 60)
    plant = (law.design.discrete.A * 1.0, law.design.discrete.B * 0.8)  # 20 % less control power
    g, th, _u = _fly(law, 600, lambda k: -1.0 if k >= 30 else 0.0, plant=plant)
    assert abs(math.degrees(g[-1]) + 3.0) < 0.02 and abs(math.degrees(th[-1])) < 0.02
    c0 = law.update(_meas(0.0, np.full(3, np.nan), np.zeros(2)), PilotInput())
    assert law.invalid_count == 1 and math.isfinite(c0.canard_rad)


def test_config_validation_names_the_field():
    with pytest.raises(ValueError, match="horizon"):
        MPCConfig(horizon=1)
    with pytest.raises(ValueError, match="horizon"):
        MPCConfig(horizon=31)
    with pytest.raises(ValueError, match="rate_hz"):
        MPCConfig(rate_hz=50.0)
    with pytest.raises(ValueError, match="rate_hz"):
        MPCConfig(rate_hz=240.0)
    for slow_hz in (1.0, 2.0, 4.0):  # divide 120 Hz but are far below the 5 Hz a pitch law needs
        with pytest.raises(ValueError, match="rate_hz"):
            MPCConfig(rate_hz=slow_hz)
    assert MPCConfig(rate_hz=5.0).rate_hz == 5.0
    with pytest.raises(ValueError, match="solver"):
        MPCConfig(solver="cvx")
    with pytest.raises(ValueError, match="qn"):
        MPCConfig(qn=(1.0, 1.0))
    with pytest.raises(ValueError, match="model must be continuous"):
        MPCLaw(MODEL.discretize(0.01))


def test_registry_offers_mpc_and_mpc_osqp():
    from dlc.laws.registry import law_names

    names = law_names()
    assert "mpc" in names and "mpc-osqp" in names


def _nonlinear_step(config=None, stick=1.0):
    """Fly the MPC (+ auto-throttle, lateral) on the JSBSim aircraft: full stick
    (Δγ = ±3°, delta mode) at t = 1 s from a trimmed γ = 0 at 600 m, 95 m/s."""
    from dlc.conditions import InitialConditions
    from dlc.flight import fly

    ic = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0)
    flight = fly(ic, "mpc", lambda trim, t0: (lambda m: PilotInput(pitch_stick=stick if m.t_s - t0 >= 1.0 else 0.0)),
                 7.0, config=config)
    rec, laws = flight.record, flight.laws
    t = rec["t_s"]
    g = np.degrees(rec["gamma_rad"] - rec["gamma_rad"][0])
    th = np.degrees(rec["theta_rad"] - rec["theta_rad"][0])
    return t, g, th, laws[0]


@pytest.mark.parametrize("config, stick", [(None, 1.0),
                                           # the thesis' 3-state model at the thesis' 30 Hz (it loses margin above)
                                           (MPCConfig(model_actuators=False, rate_hz=30.0, trim_alpha_window=500), -1.0),
                                           (MPCConfig(rate_hz=120.0, trim_alpha_window=2000), -1.0)])
def test_nonlinear_aircraft_tracks_a_gamma_step_with_small_theta_change(config, stick):
    t, g, th, law = _nonlinear_step(config, stick)
    sgn = np.sign(stick)
    after = t >= 5.0
    assert np.all(np.abs(g[after] - 3.0 * sgn) < 0.35), g[after]
    # DLC: the attitude stays nearly constant while γ moves 3°
    assert np.max(np.abs(th)) < 0.5
    # 63 % of the step within 2 s of the stick input
    i63 = np.argmax(sgn * g >= 0.63 * 3.0)
    assert sgn * g[i63] >= 1.89 and t[i63] - 1.0 < 2.0
    assert law.fallback_count == 0


def test_a_non_finite_solve_never_reaches_the_surfaces():
    from dlc.laws.fastmpc.solver import STATUS_NONFINITE

    law = MPCLaw(MODEL, MPCConfig())
    x = np.zeros(3)
    u = np.array([CANARD0, ELEV0])
    law.reset(_meas(0.0, x, u))
    for k in range(10):
        law.update(_meas(k * law.dt_s, x, u), PilotInput(pitch_stick=1.0))
    good = law.solver.solve

    def broken(*a, **kw):
        good(*a, **kw)
        law.solver.Z[:] = np.nan
        law.solver._out = (5, STATUS_NONFINITE, float("nan"), float("nan"))
        return STATUS_NONFINITE

    law.solver.solve = broken
    prev = np.array([law.u0[0] + law.u_dev[0], law.u0[1] + law.u_dev[1]])
    for k in range(10, 20):
        c = law.update(_meas(k * law.dt_s, x, u), PilotInput(pitch_stick=1.0))
        cmd = np.array([c.canard_rad, c.elevator_rad])
        assert np.all(np.isfinite(cmd))
        assert np.all(np.abs(cmd - prev) <= math.radians(56.0) / 30.0 + 1e-12)
        prev = cmd
    assert law.fallback_count == 10 and law.status == "nonfinite"
    assert law.plan_fallback_count == law.config.horizon - 1 and law.lq_fallback_count == 10 - (law.config.horizon - 1)


def test_a_large_residual_at_kmax_counts_as_a_failure():
    # residual_fail tiny: every solve stopped by Kmax (after the reference step) is a failure
    law = MPCLaw(MODEL, MPCConfig(kmax=1, residual_fail=1e-9))
    _g, _t, u = _fly(law, 40, lambda k: 1.0 if k >= 5 else 0.0)
    assert law.fallback_count > 0
    assert np.all(np.abs(np.diff(u, axis=0)) <= math.radians(56.0) / 30.0 + 1e-12)


@pytest.mark.parametrize("horizon, rate_hz", [(30, 120.0), (2, 30.0), (12, 40.0)])
def test_horizon_and_rate_extremes_track_on_the_linear_model(horizon, rate_hz):
    law = MPCLaw(MODEL, MPCConfig(horizon=horizon, rate_hz=rate_hz))
    assert law.design.problem.N == horizon and law.design.discrete.dt_s == pytest.approx(1.0 / rate_hz)
    n = int(12 * rate_hz)
    g, th, u = _fly(law, n, lambda k: 1.0 if k >= 10 else 0.0)
    assert abs(math.degrees(g[-1]) - 3.0) < 0.05 and abs(math.degrees(th[-1])) < 0.05
    assert law.fallback_count == 0


@pytest.mark.parametrize("phi_deg", [0.0, 30.0])
def test_ground_alpha_is_the_angle_of_the_ground_velocity_in_body_axes(phi_deg):
    f = {fl.name: 0.0 for fl in fields(Measurement)}
    th, gam, phi, psi = math.radians(5.0), math.radians(-3.0), math.radians(phi_deg), math.radians(40.0)
    f.update(theta_rad=th, phi_rad=phi, psi_rad=psi, track_rad=psi, ground_speed_mps=95.0 * math.cos(gam),
             vertical_speed_mps=95.0 * math.sin(gam), weight_on_wheels=False)
    a = ground_alpha_rad(Measurement(**f))
    # wings level: α = θ − γ; banked: the body z axis tilts away from the vertical plane of the path
    u_b = math.cos(th) * math.cos(gam) + math.sin(th) * math.sin(gam)
    w_b = math.cos(phi) * (math.sin(th) * math.cos(gam) - math.cos(th) * math.sin(gam))
    assert a == pytest.approx(math.atan2(w_b, u_b), abs=1e-12)
    if phi_deg == 0.0:
        assert a == pytest.approx(th - gam, abs=1e-12)
    f.update(ground_speed_mps=0.0, vertical_speed_mps=0.0)
    assert math.isnan(ground_alpha_rad(Measurement(**f)))


def _fly_gust(law, n, alpha_wind):
    """The law's discrete model flown over the ground (x = [α_ground, q, θ]) with the
    wind's angle of attack alpha_wind(k) acting through the α column; measured: air-data
    α = α_ground + α_w, ground velocity and γ = θ − α_ground. Returns the measured Δγ [rad]."""
    d = law.design.discrete
    A, B, E = d.A, d.B, law.design.E_gust
    x = np.zeros(A.shape[0])
    u0 = np.array([CANARD0, ELEV0])
    u = u0.copy()

    def meas(k, x, u):
        f = {fl.name: 0.0 for fl in fields(Measurement)}
        th, a_g = THETA0 + x[2], ALPHA0 + x[0]
        gam = th - a_g
        if len(x) == 5:
            u = (CANARD0 + x[3], ELEV0 + x[4])
        f.update(t_s=k * law.dt_s, alpha_rad=a_g + alpha_wind(k), q_radps=x[1], theta_rad=th, gamma_rad=gam,
                 alpha_trim_rad=ALPHA0, canard_rad=u[0], elevator_rad=u[1], weight_on_wheels=False, speed_mps=95.0,
                 ground_speed_mps=95.0 * math.cos(gam), vertical_speed_mps=95.0 * math.sin(gam))
        return Measurement(**f)

    law.reset(meas(0, x, u))
    g = []
    for k in range(n):
        c = law.update(meas(k, x, u), PilotInput())
        u = np.array([c.canard_rad, c.elevator_rad])
        x = A @ x + B @ (u - u0) + E * alpha_wind(k)
        g.append(x[2] - x[0])
    return np.array(g)


def test_gust_model_rejects_a_vertical_wind_through_the_prediction():
    # a 3 m/s downdraft at 95 m/s from sample 30: the wind's α_w = −1.8°
    aw = -math.atan2(3.0, 95.0)
    peaks = {}
    for gust in (True, False):
        law = MPCLaw(MODEL, MPCConfig(gust_model=gust))
        g = _fly_gust(law, 450, lambda k: aw if k >= 30 else 0.0)
        peaks[gust] = np.max(np.abs(np.degrees(g)))
        assert abs(math.degrees(g[-1])) < 0.02  # offset-free in the measured γ either way (d_γ)
        assert law.fallback_count == 0
    # the measured disturbance is compensated before it moves the path: a far smaller excursion
    assert peaks[True] < 0.25 * peaks[False], peaks


@pytest.mark.parametrize("solver", ["fast", "osqp"])
def test_qp_amplitude_limits_are_the_travel_about_the_engage_positions(solver):
    # engaged with the canard 5° below its +25° stop: the QP's plan (deviations from
    # the engage positions) must respect the real travel, not the absolute ±limits.
    # The target's canard reserve (dlc.laws.mpc_reserve) is off: with it the step's canard
    # peaks at 23.4–23.6°, and this test needs the QP's own limit active
    from dlc.laws.reserve import CanardReserveConfig

    cfg = MPCConfig(solver=solver, reserve=CanardReserveConfig(enabled=False))
    law = MPCLaw(MODEL, cfg)
    d = law.design.discrete
    u0 = np.array([math.radians(20.0), ELEV0])
    x = np.zeros(d.A.shape[0])
    u = u0.copy()
    law.reset(_meas(0.0, x[:3], u))
    assert np.allclose(law.u0, u0)
    lo, hi = cfg.limits.lower_rad - u0, cfg.limits.upper_rad - u0
    peak = -np.inf
    for k in range(90):
        stick = 1.0 if k >= 5 else 0.0
        surf = u0 + x[3:] if len(x) == 5 else u  # the actuator model's positions are states
        c = law.update(_meas(k * law.dt_s, x[:3], surf), PilotInput(pitch_stick=stick))
        u = np.array([c.canard_rad, c.elevator_rad])
        assert law.source == 0 and law.fallback_count == 0
        plan = law.solver.plan_u()
        assert np.all(plan >= lo - 1e-9) and np.all(plan <= hi + 1e-9), (k, np.degrees(plan + u0))
        peak = max(peak, u[0])
        x = d.A @ x + d.B @ (u - u0)
    assert peak > math.radians(24.0)  # the canard limit was active (the test tests something)


# ------------------------------------------------------------------ the airspeed as a measured disturbance
#: lift ∝ V²: a +1 m/s airspeed change adds 2 g/V² [1/s] to −α̇ (level flight, small angles;
#: the classical Z_u term), and nothing to the moment here
V_TRIM = 95.0
Z_V = -2.0 * 9.80665 / V_TRIM ** 2


def _speed_model():
    from dlc.linear_model import LinearModel

    m3 = buildup_model(with_theta=True)
    A = np.zeros((4, 4))
    A[:3, :3] = m3.A
    A[0, 3] = Z_V
    B = np.zeros((4, 2))
    B[:3] = m3.B
    return LinearModel(A, B, m3.state_names + ("speed_mps",), m3.input_names)


def test_speed_column_is_discretised_with_the_model():
    """E_speed = ∫₀^Ts e^{Aτ} dτ · a_V (ZOH of the speed column), against scipy's expm of the augmented
    matrix; zero when the design model has no speed state."""
    import scipy.linalg

    cfg = MPCConfig(model_actuators=False)
    d = design_mpc(_speed_model(), cfg)
    A3 = buildup_model(with_theta=True).A
    aug = np.zeros((4, 4))
    aug[:3, :3] = A3
    aug[:3, 3] = [Z_V, 0.0, 0.0]
    e = scipy.linalg.expm(aug * cfg.dt_s)[:3, 3]
    assert np.allclose(d.E_speed, e, rtol=1e-9, atol=1e-15)
    assert d.E_speed[0] < 0.0
    assert not np.any(design_mpc(MODEL, cfg).E_speed)


def _fly_speed_step(config, dv=lambda t: 5.0 if t >= 1.0 else 0.0):
    """The law on its own 3-state discrete model, the plant also driven by the true speed effect
    E_speed ΔV; the measured airspeed changes by ``dv(t)`` [m/s]. Returns the measured Δγ [rad]."""
    law = MPCLaw(design_mpc(_speed_model(), config))
    d = law.design
    E = design_mpc(_speed_model(), dataclasses.replace(config, speed_model=True)).E_speed
    A, B = d.discrete.A, d.discrete.B
    x = np.zeros(A.shape[0])
    u0 = np.array([CANARD0, ELEV0])
    u = u0.copy()
    law.reset(_meas(0.0, x, u))
    n = round(law.rate_hz)
    g = []
    for k in range(12 * n):
        dv_k = dv(k * law.dt_s)
        m = dataclasses.replace(_meas(k * law.dt_s, x, u), speed_mps=V_TRIM + dv_k)
        c = law.update(m, PilotInput(pitch_stick=0.0))
        u = np.array([c.canard_rad, c.elevator_rad])
        x = A @ x + B @ (u - u0) + E * dv_k
        g.append(x[2] - x[0])
    return np.array(g), law


def test_measured_airspeed_change_is_cancelled_by_the_feedforward():
    """A slow airspeed oscillation (a headwind gust's extra lift, 3 m/s at 0.2 Hz, the band where the
    light-turbulence γ variance sits): with the speed model the law moves the surfaces with the measured
    airspeed and γ hardly moves; without it the slow disturbance estimate and the γ feedback have to
    find the lift first. After a speed step both end offset-free."""
    cfg = MPCConfig(model_actuators=False)
    wave = lambda t: 3.0 * math.sin(2.0 * math.pi * 0.2 * t) if t >= 1.0 else 0.0  # noqa: E731
    g_on, law = _fly_speed_step(cfg, wave)
    g_off, _ = _fly_speed_step(dataclasses.replace(cfg, speed_model=False), wave)
    rms_on, rms_off = np.sqrt(np.mean(np.degrees(g_on) ** 2)), np.sqrt(np.mean(np.degrees(g_off) ** 2))
    assert rms_off > 0.01  # the unmodelled lift moves γ
    assert rms_on < 0.3 * rms_off  # measured 0.21: the 2 Hz low-pass on the airspeed lags the lift by ≈ 8° here
    assert law.fallback_count == 0
    g_step, law = _fly_speed_step(cfg)
    assert abs(math.degrees(g_step[-1])) < 0.01
    assert law.dspeed_mps == pytest.approx(5.0, abs=1e-6)  # the low-passed change settled


def test_a_non_finite_airspeed_holds_the_speed_disturbance():
    cfg = MPCConfig(model_actuators=False)
    law = MPCLaw(design_mpc(_speed_model(), cfg))
    x, u = np.zeros(3), np.array([CANARD0, ELEV0])
    law.reset(_meas(0.0, x, u))
    for k in range(1, 120):
        law.update(dataclasses.replace(_meas(k * law.dt_s, x, u), speed_mps=V_TRIM + 2.0), PilotInput())
    held = law.dspeed_mps
    assert held == pytest.approx(2.0, abs=1e-3)
    c = law.update(dataclasses.replace(_meas(1.0, x, u), speed_mps=math.nan), PilotInput())
    assert law.dspeed_mps == held and math.isfinite(c.canard_rad) and math.isfinite(c.elevator_rad)


def test_the_mpc_flies_its_own_wind_filter_on_sensed_signals():
    """The MPC's front end low-passes the wind α with ``MPCConfig.wind_tau_s``; the LQ keeps the shared default
    without its accelerometer blend (with it, its own crossover ``sensed_nz_wind_tau_s``)."""
    from dlc.laws.dlc_front import WIND_TAU_S
    from dlc.laws.lq import LQConfig, LQLaw, design_lq
    from dlc.sensors import sensor_config

    typ = sensor_config("typical")
    law = MPCLaw(MODEL, MPCConfig(sensors=typ, wind_tau_s=0.045))
    assert law.front.wind.tau_s == 0.045
    lq = LQLaw(design_lq(MODEL, LQConfig(sensors=typ, sensed_nz_wind=False)))
    assert lq.front.wind.tau_s == WIND_TAU_S
    assert LQLaw(design_lq(MODEL, LQConfig(sensors=typ, sensed_nz_wind_tau_s=0.3))).front.wind.tau_s == 0.3
    with pytest.raises(ValueError, match="wind_tau_s"):
        MPCConfig(wind_tau_s=0.0)
    with pytest.raises(ValueError, match="speed_cutoff_hz"):
        MPCConfig(speed_cutoff_hz=50.0)


def test_the_law_rate_is_not_faster_than_its_sensors():
    """60 Hz on exact signals and on `typical` (vane and INS at 60 Hz); the 40 Hz `degraded` set
    flies the thesis' 30 Hz, with the α_trim window scaled to the same 16.66 s."""
    from dlc.laws.mpc import build_mpc_laws
    from dlc.sensors import sensor_config

    for sens, hz in ((None, 60.0), (sensor_config("ideal"), 60.0), (sensor_config("typical"), 60.0),
                     (sensor_config("degraded"), 30.0)):
        law = build_mpc_laws(MODEL, None, MPCConfig(sensors=sens))[0]
        assert law.rate_hz == hz, sens
        assert law.config.trim_alpha_window / law.rate_hz == pytest.approx(1000 / 60.0)


def test_gust_rate_column_is_the_aerodynamic_q_column_discretised():
    """The wind's pitch rate q_g enters as the aerodynamics see it, q − q_g: E_gust_rate is the ZOH
    of minus the q column without its kinematic part (α̇ = … + q, θ̇ = q), against scipy's expm."""
    import scipy.linalg

    cfg = MPCConfig(model_actuators=False)
    d = design_mpc(MODEL, cfg)
    A3 = buildup_model(with_theta=True).A
    aug = np.zeros((4, 4))
    aug[:3, :3] = A3
    aug[:3, 3] = [-(A3[0, 1] - 1.0), -A3[1, 1], 0.0]
    e = scipy.linalg.expm(aug * cfg.dt_s)[:3, 3]
    assert np.allclose(d.E_gust_rate, e, rtol=1e-9, atol=1e-15)
    assert d.E_gust_rate[1] > 0.0  # pitch damping: a rising wind α (q_g > 0) pitches the nose up
    # MIL-F-8785C's span filter τ_q = 4 b / (π V), b = 10 m (ADMIRE), V = 95 m/s (no operating point here)
    assert d.gust_rate_tau_s == pytest.approx(4.0 * 10.0 / (math.pi * 95.0), rel=1e-12)


def test_gust_rate_estimate_follows_the_wind_alpha_rate():
    """A wind α ramp of 0.5°/s: the law's q_g estimate settles on the ramp's rate (frozen field,
    q_g = α̇_w after the span filter); it is only computed with gust_rate_model (default off)."""
    rate = math.radians(0.5)
    on = MPCLaw(MODEL, MPCConfig(gust_rate_model=True, gust_lag_s=0.0))
    _fly_gust(on, 120, lambda k: rate * k * on.dt_s)  # 2 s ≈ 15 τ_q
    assert on.gust_rate_radps == pytest.approx(rate, rel=1e-3)
    assert on.fallback_count == 0
    off = MPCLaw(MODEL, MPCConfig(gust_lag_s=0.0, gust_lead_s=0.0))
    _fly_gust(off, 120, lambda k: rate * k * off.dt_s)
    assert off.gust_rate_radps == 0.0 and not MPCConfig().gust_rate_model


def test_gust_rate_and_lead_settings_are_validated():
    for bad in ({"gust_rate_model": 1}, {"gust_rate_span_m": 0.5}, {"gust_rate_span_m": math.nan},
                {"gust_lead_s": -0.01}, {"gust_lead_s": 0.6}, {"gust_lead_tau_s": 0.0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            MPCConfig(**bad)


def test_the_wind_alpha_lead_cuts_the_gamma_response_to_a_slow_gust():
    """A 1° wind-α sine at 0.3 Hz (the band of the light-turbulence γ variance) on the law's own
    model: the prediction holds α_w over the horizon, so without the lead the surfaces follow the
    gust one lag late; the lead (default) predicts it and the measured γ moves far less."""
    rms = {}
    for lead in (0.0, MPCConfig().gust_lead_s):
        law = MPCLaw(MODEL, MPCConfig(gust_lead_s=lead))
        n = round(law.rate_hz)
        g = _fly_gust(law, 20 * n, lambda k: math.radians(1.0) * math.sin(2.0 * math.pi * 0.3 * k / n))
        rms[lead] = float(np.sqrt(np.mean(np.degrees(g[2 * n:]) ** 2)))
        assert law.fallback_count == 0
    assert MPCConfig().gust_lead_s > 0.0
    assert rms[MPCConfig().gust_lead_s] < 0.5 * rms[0.0], rms  # measured 0.009° against 0.030°


def test_sensed_signals_scale_the_input_weights_exact_ones_keep_the_thesis_r():
    """On sensed signals R is ``sensed_r_scale`` × (r_canard, r_elevator); on exact signals (no set, or
    ``ideal``) the thesis' R = diag(1, 2) (eq. 3.14) stays; the scale is validated."""
    from dlc.sensors import sensor_config

    thesis_r = np.diag([1.0, 2.0])
    for sens in (None, sensor_config("ideal")):
        assert np.array_equal(design_mpc(MODEL, MPCConfig(sensors=sens)).problem.R, thesis_r)
    for name, scale in (("typical", 3.0), ("degraded", 5.0)):
        d = design_mpc(MODEL, MPCConfig(sensors=sensor_config(name), sensed_r_scale=scale))
        assert np.allclose(d.problem.R, scale * thesis_r, rtol=0, atol=1e-15)
    assert np.allclose(design_mpc(MODEL, MPCConfig(sensors=sensor_config("typical"))).problem.R,
                       MPCConfig().sensed_r_scale * thesis_r)
    for bad in (0.5, math.nan, 101.0):
        with pytest.raises(ValueError, match="sensed_r_scale"):
            MPCConfig(sensed_r_scale=bad)


def test_slow_sensor_r_scale_applies_only_where_the_law_flies_the_slow_rate():
    """``slow_sensor_r_scale`` (opt-in) replaces ``sensed_r_scale`` only when :func:`rate_for_sensors`
    drops the law to 30 Hz (`degraded`: 40 Hz vane and INS); `typical` (60 Hz) and exact signals keep
    their R; 0 = off; validated."""
    from dlc.laws.mpc import SLOW_SENSOR_RATE_HZ, rate_for_sensors
    from dlc.sensors import sensor_config

    thesis_r = np.diag([1.0, 2.0])
    deg = rate_for_sensors(MPCConfig(sensors=sensor_config("degraded"), slow_sensor_r_scale=6.0))
    assert deg.rate_hz == SLOW_SENSOR_RATE_HZ and deg.sensed_r_scale == 6.0
    assert np.allclose(design_mpc(MODEL, deg).problem.R, 6.0 * thesis_r, rtol=0, atol=1e-15)
    assert rate_for_sensors(MPCConfig(sensors=sensor_config("degraded"))).sensed_r_scale == MPCConfig().sensed_r_scale
    for sens in (sensor_config("typical"), sensor_config("ideal"), None):
        cfg = MPCConfig(sensors=sens, slow_sensor_r_scale=6.0)
        assert rate_for_sensors(cfg) is cfg
    for bad in (0.5, -1.0, math.nan, 101.0):
        with pytest.raises(ValueError, match="slow_sensor_r_scale"):
            MPCConfig(slow_sensor_r_scale=bad)
