"""Canard reserve of the MPC's steady-state target (dlc.laws.mpc_reserve; issue 9 item 4)."""

import math

import numpy as np
import pytest

import mpc_test
from dlc.laws.mpc import MPCConfig, MPCLaw, design_mpc
from dlc.laws.mpc_reserve import TargetReserve
from dlc.laws.reserve import CanardReserveConfig

MODEL = mpc_test.MODEL
RES = math.radians(3.0)  # MPCConfig's default reserve


def _target(design, d_hat, r_gamma=0.0):
    nx = design.discrete.A.shape[0]
    rhs = np.concatenate([-d_hat, [0.0 - r_gamma, 0.0, 0.0]])
    t = design.T_target @ rhs
    return t[:nx], t[nx:], rhs


def _lims(design, canard0_rad=0.0):
    lim = design.config.limits
    u0 = np.array([canard0_rad, 0.0])
    return lim.lower_rad - u0, lim.upper_rad - u0


@pytest.mark.parametrize("actuators", [True, False])
def test_target_inside_the_soft_limits_is_the_clipped_target(actuators):
    d = design_mpc(MODEL, MPCConfig(model_actuators=actuators))
    res = TargetReserve.from_design(d)
    lo, hi = _lims(d)
    rng = np.random.default_rng(3)
    for _ in range(50):
        d_hat = rng.normal(0.0, 2e-4, d.discrete.A.shape[0])
        xr, ur, rhs = _target(d, d_hat, math.radians(rng.uniform(-3, 3)))
        assert lo[0] + RES < ur[0] < hi[0] - RES
        xr2, ur2 = res.apply(xr, ur, rhs, lo, hi)
        assert not res.active
        assert np.array_equal(xr2, xr) and np.array_equal(ur2, np.clip(ur, lo, hi))


@pytest.mark.parametrize("actuators", [True, False])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_beyond_the_soft_limit_the_target_is_an_equilibrium_at_the_reserve(actuators, sign):
    d = design_mpc(MODEL, MPCConfig(model_actuators=actuators))
    A, B = d.discrete.A, d.discrete.B
    nx = A.shape[0]
    res = TargetReserve.from_design(d)
    # engaged 15° below the +25° stop, or 20° above the −50° stop (deviations)
    canard0 = math.radians(10.0 if sign > 0 else -30.0)
    lo, hi = _lims(d, canard0)
    # a disturbance whose steady canard demand is beyond the soft limit (lift lost: a downdraft)
    # scaled (the target is linear in d̂) so that its canard is 30 % beyond the stop
    d_hat = np.zeros(nx)
    d_hat[0] = -1e-3
    ur1 = _target(d, d_hat)[1]
    stop = hi[0] if sign > 0 else lo[0]
    d_hat *= 1.3 * stop / ur1[0]
    xr, ur, rhs = _target(d, d_hat)
    assert ur[0] == pytest.approx(1.3 * stop)
    xr2, ur2 = res.apply(xr, ur, rhs, lo, hi)
    assert res.active
    edge = hi[0] - RES if sign > 0 else lo[0] + RES
    assert ur2[0] == pytest.approx(edge, abs=1e-12)
    # an equilibrium of the model with the disturbance (3.18): pitch balance kept
    scale = np.max(np.abs(B)) * abs(edge)
    assert np.max(np.abs(A @ xr2 + B @ ur2 + d_hat - xr2)) < 1e-3 * scale
    assert abs(xr2[1]) < 1e-4  # q_r = 0 (0.006 °/s: the dynamics rows weigh 1e4, not ∞)
    assert abs(xr2[2]) < 1e-4  # θ_r = θ₀ (the DLC attitude hold)
    # the plainly clipped target (the law before) is not an equilibrium: the check can fail
    uc = np.clip(ur, lo, hi)
    assert np.max(np.abs(A @ xr + B @ uc + d_hat - xr)) > 1e-2 * scale


def _fly_downdraft(reserve_enabled, alpha_wind_deg=-3.0, canard0_deg=10.0, duration_s=20.0):
    old = mpc_test.CANARD0
    mpc_test.CANARD0 = math.radians(canard0_deg)
    try:
        cfg = MPCConfig() if reserve_enabled else MPCConfig(reserve=CanardReserveConfig(enabled=False))
        law = MPCLaw(MODEL, cfg)
        n, k_wind = round(duration_s * law.rate_hz), round(1.0 * law.rate_hz)  # the downdraft from 1 s
        cmds = []
        orig = law.update

        def update(meas, pilot):
            c = orig(meas, pilot)
            cmds.append((c.canard_rad, c.elevator_rad))
            return c

        law.update = update
        g = mpc_test._fly_gust(law, n, lambda k: math.radians(alpha_wind_deg) if k >= k_wind else 0.0)
    finally:
        mpc_test.CANARD0 = old
    return law, np.degrees(np.array(cmds)), np.degrees(g)


def test_a_long_downdraft_keeps_the_canard_off_its_stop():
    """Linear model, a steady −3° wind angle of attack (a 5 m/s downdraft) that needs more
    than the canard has: with the reserve the canard settles at the soft limit (+22°),
    without it on the +25° stop; θ is held and q returns to 0 either way."""
    on, c_on, g_on = _fly_downdraft(True)
    off, c_off, g_off = _fly_downdraft(False)
    assert abs(c_off[-1, 0] - 25.0) < 0.1  # the law before rides the stop
    assert np.sum(c_off[:, 0] > 24.5) / on.rate_hz > 10.0
    assert abs(c_on[-1, 0] - 22.0) < 0.1
    assert np.max(c_on[round(6.67 * on.rate_hz):, 0]) < 22.5  # after the transient (6.7 s): 2.5° or more off the stop
    assert np.sum(c_on[:, 0] > 24.5) / on.rate_hz < 1.0
    for law in (on, off):
        assert abs(math.degrees(law.x_meas[1])) < 0.05 and abs(math.degrees(law.x_meas[2])) < 0.3
        assert law.fallback_count == 0
    # the price: the part of γ the lost canard travel held
    assert g_on[-1] < g_off[-1] < 0.0


def test_reserve_config_is_checked():
    with pytest.raises(ValueError, match="reserve"):
        MPCConfig(reserve=3.0)
    with pytest.raises(ValueError, match="reserve_deg"):
        CanardReserveConfig(reserve_deg=20.0)
    with pytest.raises(ValueError, match="config"):
        TargetReserve(np.zeros((8, 7)), np.eye(8), config="x")
