"""The sensed LQ law's two-degree-of-freedom tracking (dlc/laws/reference_model.py, issue 14 item 4):
the reference model's step response, the model-inverse feedforward flying the model's trajectory
on the linear model, and the multiloop disk margin of the sensed feedback with the INS delay."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dlc.laws.lq import LQConfig, LQLaw, design_lq
from dlc.laws.reference_model import GammaReferenceModel, check_omega, feedforward_gains
from dlc.reference_model import buildup_model
from dlc.linear_model import pitch_model

MODEL = pitch_model(buildup_model())
DT = 1.0 / 120.0


def _typical():
    from dlc.sensors import sensor_config

    return sensor_config("typical")


@pytest.mark.parametrize("omega", [1.0, 3.5])
def test_third_order_step_response_is_the_analytic_one(omega):
    """ω³/(s + ω)³: step response 1 − e^(−ωt)(1 + ωt + (ωt)²/2) and its derivatives (Laplace tables)."""
    m = GammaReferenceModel(omega, DT, order=3)
    t = np.arange(1, 601) * DT
    out = np.array([m.update(1.0) for _ in t])
    x = omega * t
    y = 1.0 - np.exp(-x) * (1.0 + x + x**2 / 2.0)
    yd = omega * np.exp(-x) * x**2 / 2.0
    ydd = omega**2 * np.exp(-x) * (x - x**2 / 2.0)
    assert np.max(np.abs(out[:, 0] - y)) < 1e-9
    assert np.max(np.abs(out[:, 1] - yd)) < 1e-9 * omega
    assert np.max(np.abs(out[:, 2] - ydd)) < 1e-9 * omega**2
    tau = t[np.argmax(out[:, 0] >= 0.63)]
    assert abs(tau - 3.27 / omega) < 0.02 / omega + DT  # 63 % at ωt ≈ 3.27


def test_second_order_step_response_and_hold_on_nan():
    m = GammaReferenceModel(2.0, DT, order=2)
    t = np.arange(1, 241) * DT
    out = np.array([m.update(0.5) for _ in t])
    x = 2.0 * t
    assert np.max(np.abs(out[:, 0] - 0.5 * (1 - np.exp(-x) * (1 + x)))) < 1e-9
    assert np.max(np.abs(out[:, 1] - 0.5 * 2.0 * x * np.exp(-x))) < 1e-9
    assert np.max(np.abs(out[:, 2] - 0.5 * 4.0 * np.exp(-x) * (1 - x))) < 1e-9
    before = m.state.copy()
    m.update(float("nan"))
    assert np.array_equal(m.state, before)
    m.reset()
    assert np.all(m.state == 0.0)


@pytest.mark.parametrize("bad", [-1.0, 0.1, 60.0, float("nan"), True])
def test_omega_validation(bad):
    with pytest.raises(ValueError):
        check_omega(bad)
    with pytest.raises(ValueError):
        LQConfig(sensed_reference_omega_radps=bad)
    with pytest.raises(ValueError):
        LQConfig(sensed_reference_order=4)


def test_feedforward_flies_the_model_trajectory_on_the_linear_model():
    """Open loop (no feedback): the feedforward of the reference model's trajectory, through
    first-order actuators (τa = 0.05 s), makes the linear aircraft fly Δγ = Δγm at constant θ
    (integrated independently with solve_ivp on the analytic model trajectory)."""
    w, tau_a, r = 3.5, 0.05, math.radians(3.0)
    G = feedforward_gains(MODEL, tau_a)
    A, B = MODEL.A, MODEL.B

    def traj(t):
        x = w * t
        e = math.exp(-x)
        return r * np.array([1 - e * (1 + x + x * x / 2), w * e * x * x / 2, w * w * e * (x - x * x / 2)])

    def rhs(t, z):
        u = G @ traj(t)
        x, d = z[:3], z[3:]
        return np.concatenate([A @ x + B @ d, (u - d) / tau_a])

    ts = np.linspace(0.0, 4.0, 401)
    sol = solve_ivp(rhs, (0.0, 4.0), np.zeros(5), t_eval=ts, rtol=1e-10, atol=1e-12)
    gamma = sol.y[2] - sol.y[0]
    gm = np.array([traj(t)[0] for t in ts])
    assert np.max(np.abs(gamma - gm)) < 1e-3 * r
    assert np.max(np.abs(sol.y[2])) < 1e-3 * r  # θ held
    # the steady state is the law's u_per_gamma (thesis Nu): same numbers, two derivations
    des = design_lq(MODEL, LQConfig(sensors=_typical()))
    assert np.allclose(G[:, 0], des.u_per_gamma)


def test_two_dof_only_on_sensed_signals():
    assert design_lq(MODEL, LQConfig()).reference_ff is None
    exact = LQLaw(design_lq(MODEL, LQConfig()))
    assert exact.reference is None and "lq_gamma_model_rad" not in exact.telemetry()
    sensed = design_lq(MODEL, LQConfig(sensors=_typical()))
    assert sensed.reference_ff is not None and sensed.reference_ff.shape == (2, 3)
    law = LQLaw(sensed)
    assert law.reference is not None
    assert "lq_gamma_model_rad" in law.telemetry()
    off = design_lq(MODEL, LQConfig(sensors=_typical(), sensed_reference_omega_radps=0.0))
    assert off.reference_ff is None


def test_sensed_margin_with_the_ins_delay_meets_the_goal():
    """Issue 14 item 4: the sensed LQ feedback keeps ≥ ±6 dB / 36.9° multiloop disk margin with the
    `typical` INS delay plus the 120 Hz sample-hold (what `dlc margins` prints); the design model is
    BUILDUP §12 here (the aircraft's linearisation gives the same margins to ~0.02 dB)."""
    from dlc.analysis import margins as M

    sens = _typical()
    des = design_lq(MODEL, LQConfig(sensors=sens))
    delay = M.sensor_delay_s(sens) + 0.5 / 120.0
    assert abs(delay - 0.0225) < 1e-4
    rep = M.margins(des, omega=np.logspace(-1, 2.5, 400), delay_s=delay)
    assert rep.closed_loop_stable
    assert rep.disk_gain_margin_db >= 6.0
    assert rep.disk_phase_margin_deg >= 36.9
    # and the one-degree-of-freedom weights of before (q_iθ 1000, r 9 / 56) did not
    old = LQConfig(sensors=sens, sensed_q_theta=240.0, sensed_q_i_gamma=2500.0, sensed_r_canard=9.0,
                   sensed_r_elevator=56.0)
    assert M.margins(design_lq(MODEL, old), omega=np.logspace(-1, 2.5, 400), delay_s=delay).disk_gain_margin_db < 5.0


def test_theta_part_of_the_trajectory_is_flown_and_washes_out():
    """With the pitch part θr = kθ·Δγm·s/(s + ω_w) the feedforward flies Δγ = Δγm and θ = θr on
    the linear model (the θ part without actuator compensation: small error); θr → 0."""
    from dlc.laws.reference_model import theta_assist, trajectory_surfaces

    w, tau_a, r, k, ww = 3.4, 0.05, math.radians(3.0), 0.2, 1.0
    G = feedforward_gains(MODEL, tau_a)
    A, B = MODEL.A, MODEL.B

    def traj(t):
        x = w * t
        e = math.exp(-x)
        return r * np.array([1 - e * (1 + x + x * x / 2), w * e * x * x / 2, w * w * e * (x - x * x / 2)])

    def parts(t, wo):
        g = traj(t)
        th, thd, thdd = theta_assist(k, ww, wo, g)
        u = G @ g + trajectory_surfaces(MODEL, np.array([th, thd, th]), np.array([thd, thdd, thd]))
        return g, th, u

    def rhs(t, z):
        g, _th, u = parts(t, z[5])
        x, d = z[:3], z[3:5]
        return np.concatenate([A @ x + B @ d, (u - d) / tau_a, [g[1] - ww * z[5]]])

    ts = np.linspace(0.0, 12.0, 1201)
    sol = solve_ivp(rhs, (0.0, 12.0), np.zeros(6), t_eval=ts, rtol=1e-10, atol=1e-12)
    gamma = sol.y[2] - sol.y[0]
    gm = np.array([traj(t)[0] for t in ts])
    th_r = np.array([parts(t, wo)[1] for t, wo in zip(ts, sol.y[5])])
    assert np.max(th_r) > 0.3 * k * r  # a real pitch part
    assert abs(th_r[-1]) < 0.01 * k * r  # washed out: DLC in steady state
    # the θ part goes through the actuators uncompensated: θ lags θr by ≈ τa·θ̇r (≈ 7 % of the bump here)
    assert np.max(np.abs(sol.y[2] - th_r)) < 0.1 * np.max(th_r)
    assert np.max(np.abs(gamma - gm)) < 0.01 * r


def _height_after_alpha_pulse(cfg, t_end_s=20.0):
    """Closed loop of the sensed feedback on the linear model with first-order actuators (0.05 s):
    a 1-s pulse of 1° in the α column (a wind-α gust the feed-forward missed); returns (t, xi_γ),
    xi_γ = ∫(γ_ref − γ) dt, i.e. the height error over the path divided by the speed."""
    import control

    des = design_lq(MODEL, cfg)
    A3, B3, ta = np.asarray(des.model.A), np.asarray(des.model.B), 0.05
    A = np.zeros((7, 7))
    A[:3, :3], A[:3, 3:5] = A3, B3
    A[3:5, 3:5] = -np.eye(2) / ta
    A[3:5, :3], A[3:5, 5:7] = -des.L / ta, -des.Li / ta
    A[5, 2] = -1.0  # i̇θ = −θ
    A[6, 0], A[6, 2] = 1.0, -1.0  # i̇γ = −γ = α − θ
    Bd = np.zeros((7, 1))
    Bd[:3, 0] = A3[:, 0]
    C = np.zeros((1, 7))
    C[0, 6] = 1.0
    t = np.linspace(0.0, t_end_s, 4001)
    d = np.where(t < 1.0, math.radians(1.0), 0.0)
    return t, control.forced_response(control.ss(A, Bd, C, 0), t, d).outputs.ravel()


def test_the_faster_gamma_integrator_returns_the_height_after_a_gust():
    """Integral action on γ: once a gust has passed, the integrator returns to its value before it
    (the steady surfaces are the same), so ∫(γ_ref − γ) dt — the height error — goes back to 0.
    The sensed defaults (q_iγ 200000) keep less of it than the weights before (q_iγ 10000, r 72 / 448,
    q_q 100) and return it faster: the landing's touchdown point is the path's height in the last
    seconds."""
    sens = _typical()
    old = LQConfig(sensors=sens, sensed_q_q=100.0, sensed_q_i_gamma=10000.0, sensed_r_canard=72.0,
                   sensed_r_elevator=448.0)
    t, h_new = _height_after_alpha_pulse(LQConfig(sensors=sens))
    _, h_old = _height_after_alpha_pulse(old)
    peak_new, peak_old = np.max(np.abs(h_new)), np.max(np.abs(h_old))
    assert peak_new < 0.8 * peak_old
    k5 = np.searchsorted(t, 6.0)  # 5 s after the pulse
    assert abs(h_new[k5]) < 0.02 * peak_new
    assert abs(h_new[k5]) < 0.3 * abs(h_old[k5])
    assert abs(h_new[-1]) < 0.005 * peak_new  # back to the path
