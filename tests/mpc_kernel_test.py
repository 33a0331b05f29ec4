"""The MPC law's compiled per-sample steps (dlc/laws/mpc_kernel.py, issue 10) against the NumPy form.

``ReferenceMPC.update`` below is ``dlc.laws.mpc.MPCLaw.update`` as it was before the kernels
(main fab86fa: the Kalman measurement and time updates, the measured disturbances, the target
and the clips as NumPy expressions on new arrays), kept verbatim as the reference. Both laws get
the same thousands of samples (tests/lq_scalar_test.py's generator: NaN, infinite and absurd
fields, held samples, a stuck vane, stick extremes and NaN stick, excursions that saturate rate
and position; plus forced solver failures for the plan and LQ fallbacks) on exact and sensed
paths and several model sizes, and must give the same commands, telemetry, counters and arrays.

Bit for bit: the kernels' matrix-vector products are ``np.dot`` into preallocated outputs, which
Numba hands to BLAS ``dgemv`` like NumPy's ``@``; the element-wise work is written in NumPy's order.
That holds while Numba's BLAS (SciPy's OpenBLAS) and NumPy's round alike:
:func:`_blas_alike` checks it on random data of the law's shapes; where they did not, the
comparison falls back to :data:`TOL` (rounding only).
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pytest
from numba import njit

from dlc.laws.base import ground_alpha_rad
from dlc.laws.fastmpc.solver import STATUS_MAX_ITER, STATUS_NAMES
from dlc.laws.mpc import MPCConfig, MPCLaw, _isfinite, design_mpc
from lq_scalar_test import _FIELDS, _samples

# the reference's NumPy products overflow on the injected infinite estimate (as on main)
pytestmark = pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning",
                                        "ignore:invalid value encountered:RuntimeWarning")

#: the fallback tolerance when the two BLAS builds round differently (relative beyond 1)
TOL = 1e-12


class ReferenceMPC(MPCLaw):
    """MPCLaw with the update of main fab86fa (NumPy on new arrays), verbatim."""

    def update(self, meas, pilot):
        """One sample: filter, target, solve, fallback, limits."""
        if not self._engaged:
            self.reset(meas)
        theta, gamma = meas.theta_rad, meas.gamma_rad
        if self.sensed:  # the guard holds a non-finite field's last valid value (counted)
            meas, _bad = self.front.guard.check(meas)
            theta, gamma, a_gnd_s, a_w_s = self.front.signals(meas)
            if self.nz_wind is not None and not self.front.vane_failed:  # hook: + the n_z path's high-pass
                a_g_nz = a_gnd_s if self.nz_ground is None else self.nz_ground.update(a_gnd_s)  # hook 2
                a_w_s = self.nz_wind.update(a_w_s, meas.nz_g, meas.q_radps, meas.canard_rad, meas.elevator_rad,
                                            meas.speed_mps, a_g_nz)
        vals = (meas.alpha_rad, meas.q_radps, theta) + ((gamma,) if self.ng else ())
        if not all(math.isfinite(v) for v in vals):
            self.invalid_count += 1
            return self._commands()
        d = self.design
        a_trim = self.alpha_trim.update(meas.alpha_trim_rad)  # holds on NaN
        self.gamma_ref_rad = self.stick.update(pilot.pitch_stick, self.dt_s)
        alpha = meas.alpha_rad
        cfg = self.config
        if self.sensed:
            # state α over the ground (+ α_w0 as at engage); the wind's α (complementary
            # filter, change since engage) is the measured disturbance
            self.alpha_wind_rad = (a_w_s - self.alpha_wind0_rad) if cfg.gust_model else 0.0
            alpha = (a_gnd_s + self.alpha_wind0_rad) if cfg.gust_model else (a_gnd_s + a_w_s)
            if not math.isfinite(alpha):
                self.invalid_count += 1
                return self._commands()
        elif cfg.gust_model:
            # state α over the ground; the wind's α_w (change since engage, lagged) is a
            # measured disturbance (held when the ground α is not available)
            a_gnd = ground_alpha_rad(meas)
            if math.isfinite(a_gnd):
                alpha = a_gnd + self.alpha_wind0_rad
                a_w = meas.alpha_rad - a_gnd - self.alpha_wind0_rad
                lag = 1.0 if cfg.gust_lag_s <= 0.0 else min(self.dt_s / cfg.gust_lag_s, 1.0)
                self.alpha_wind_rad += lag * (a_w - self.alpha_wind_rad)
            else:
                alpha = meas.alpha_rad - self.alpha_wind_rad
        y = [alpha - a_trim - self.alpha_bias_rad, meas.q_radps, theta - self.theta0_rad]
        if self.nx == 5:
            y += [meas.canard_rad - self.u0[0], meas.elevator_rad - self.u0[1]]
        if self.ng:
            y.append(gamma - self.gamma0_rad)  # measured Δγ (relative to the ground)
        if not all(map(_isfinite, y)):
            self.invalid_count += 1
            return self._commands()
        y = np.array(y)
        nx = self.nx
        self.x_meas = y[:nx]
        # Kalman: measurement update of the prediction made last sample (4.18)
        xe = self.xe + d.M_kf @ (y - d.Ce @ self.xe)
        if not np.isfinite(xe).all():
            self.invalid_count += 1
            xe = np.concatenate([y[:nx], np.zeros(nx + self.ng)])
        self.xe = xe
        x_hat = xe[:nx]
        d_hat = xe[nx:2 * nx]
        # target (3.18)/(4.11), least squares; with the γ measurement the model's
        # γ = θ − α is aimed at γ_r − d̂_γ, so that the measured γ reaches γ_r
        r_theta = 0.0
        r_gamma = self.gamma_ref_rad - self.gamma0_rad
        if self.ng:
            r_gamma -= xe[2 * nx]
        if cfg.speed_model and d.E_speed is not None:
            v = meas.speed_mps - self.speed0_mps
            if math.isfinite(v):  # held otherwise
                self.dspeed_mps = self._speed_lp.update(v)
        w_known = np.zeros(nx)  # the measured disturbances, held over the horizon
        if self.sensed and self.front.vane_failed:
            # the wind α is no longer known (feed-forward off): no rate from its last step either
            self.gust_rate_radps = self.gust_lead_rate_radps = 0.0
            self._alpha_wind_prev_rad = self.alpha_wind_rad
        if cfg.gust_model and (cfg.gust_rate_model or cfg.gust_lead_s > 0.0):
            # q_g = s / (1 + τ_q s) α_w (frozen field), discretised as a first-order low-pass
            # of the α_w difference quotient; the lead's rate the same with its own τ
            rate = (self.alpha_wind_rad - self._alpha_wind_prev_rad) / self.dt_s
            a = self._a_gust_rate
            self.gust_rate_radps = a * self.gust_rate_radps + (1.0 - a) * rate
            a = self._a_gust_lead
            self.gust_lead_rate_radps = a * self.gust_lead_rate_radps + (1.0 - a) * rate
        self._alpha_wind_prev_rad = self.alpha_wind_rad
        if cfg.gust_model:
            w_known += d.E_gust * (self.alpha_wind_rad + cfg.gust_lead_s * self.gust_lead_rate_radps)
            if cfg.gust_rate_model:
                w_known += d.E_gust_rate * self.gust_rate_radps
        if cfg.speed_model and d.E_speed is not None:
            w_known += d.E_speed * self.dspeed_mps
        d_hat = d_hat + w_known
        rhs = np.concatenate([-d_hat, [r_theta - r_gamma, 0.0, r_theta]])
        t = d.T_target @ rhs
        xr, ur = t[:nx], t[nx:]
        lo, hi = self._lo_dev, self._hi_dev  # self._limits_dev(), made at reset
        # the target's canard kept inside its reserve (pitch balance first, the reference
        # gives way; dlc.laws.mpc_reserve), then clipped into the amplitude limits
        xr, ur = self.reserve.apply(xr, ur, rhs, lo, hi)
        self.xr, self.ur = xr, ur
        u_prev = self.u_dev
        t0 = time.perf_counter()
        st = self.solver.solve(x_hat, u_prev, d_hat, xr, ur, shift=True)
        self.solve_us = (time.perf_counter() - t0) * 1e6
        info = self.solver.last
        self.status = STATUS_NAMES[st]
        self.iterations = int(info["iterations"])
        self.residual = float(info["residual"])
        ok = st <= STATUS_MAX_ITER and math.isfinite(self.residual)
        if st == STATUS_MAX_ITER and self.residual > self.config.residual_fail:
            ok = False
        if self._fail_next > 0:
            self._fail_next -= 1
            ok = False
            self.status = "forced_failure"
        u_new = None
        if ok:
            plan = self.solver.plan_u()
            if np.isfinite(plan).all():
                u_new = plan[0]
                self._plan = plan
                self._plan_next = 1
                self.source = 0
            else:
                ok = False
        if not ok:
            u_new = self._fallback(meas, pilot)
        else:
            self._lq_engaged = False
        # the applied command always meets the rate (vs last applied) and position limits
        du = self.config.limits.rate_radps * self.dt_s
        u = np.clip(u_new, u_prev - du, u_prev + du)
        u = np.clip(u, lo, hi)
        self.u_dev = u
        # Kalman time update with the applied command (4.18) (and the measured gust)
        self.xe = d.Ae @ self.xe + d.Be @ u
        self.xe[:nx] += w_known
        return self._commands()


    def _commands(self):
        u = self.u0 + self.u_dev
        return _ref_commands(float(u[0]), float(u[1]), None, None, None)


from dlc.laws.mpc import _commands as _ref_commands  # noqa: E402


@njit
def _nb_dot(A, x, out):
    np.dot(A, x, out)
    return out


def _blas_alike() -> bool:
    """Numba's np.dot equals NumPy's @ bit for bit on the law's shapes (11×6, 6×11, 7×8, 11×11, 11×2, …)."""
    rng = np.random.default_rng(0)
    for m, n in ((11, 6), (6, 11), (7, 8), (11, 11), (11, 2), (6, 3), (3, 6), (5, 6), (6, 6), (6, 2)):
        for _ in range(200):
            A, x = rng.standard_normal((m, n)), rng.standard_normal(n)
            if not np.array_equal(A @ x, _nb_dot(A, x, np.zeros(m))):
                return False
    return True


def _mpc_samples(n: int, seed: int, stuck_from: int = 1250):
    """tests/lq_scalar_test.py's samples for the MPC: its absurd finite fields (1e300, which the
    LQ's plausibility check holds) become NaN, since the MPC's estimate, fed open loop, would stay
    at such a value (the estimate's own non-finite path is driven in :func:`_compare`)."""
    out = []
    stuck = None
    for k, (m, p) in enumerate(_samples(n, seed)):
        bad = {f: math.nan for f in _FIELDS if f != "weight_on_wheels" and abs(getattr(m, f)) == 1e300}
        if (k // 200) % 5 == 4:  # θ steps of ±8.6°: the commands run onto their rate and position limits
            bad["theta_rad"] = m.theta_rad + (0.15 if (k // 1000) % 2 else -0.15)
        if stuck_from <= k < stuck_from + 200:  # the vane stuck (the sensed law gives up the wind α)
            stuck = m.alpha_rad if stuck is None else stuck
            bad["alpha_rad"] = stuck
        out.append((dataclasses.replace(m, **bad) if bad else m, p))
    return out


def _same(a, b, exact: bool) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if exact:
        return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)
    return abs(a - b) <= TOL * max(1.0, abs(b))


def _compare(design, seq, n_observe: int, exact: bool, fail_every: int = 241):
    fast, ref = MPCLaw(design), ReferenceMPC(design)
    for m, _p in seq[:n_observe]:
        fast.observe(m)
        ref.observe(m)
    stats = dict.fromkeys(("reserve", "rate", "position", "plan_fallback", "lq_fallback", "invalid"), 0)
    lim = design.config.limits
    prev = None
    for k, (m, p) in enumerate(seq[n_observe:]):
        if k % fail_every == fail_every - 1:  # forced failed solves: the shifted plan, then the LQ law
            n = 3 if (k // fail_every) % 2 else design.config.horizon + 4
            fast.force_failures(n)
            ref.force_failures(n)
        if k % 397 == 200:  # a non-finite estimate: the Kalman update restarts at the measurement (counted)
            fast.xe[0] = ref.xe[0] = math.inf
        if prev is not None:  # the surfaces follow the commands one sample late (else the open-loop
            # estimate runs away from the constant positions of the synthetic samples)
            m = dataclasses.replace(m, canard_rad=prev[0], elevator_rad=prev[1])
        a, b = fast.update(m, p), ref.update(m, p)
        for f in ("canard_rad", "elevator_rad", "aileron_rad", "rudder_rad", "throttle_norm"):
            va, vb = getattr(a, f), getattr(b, f)
            assert (va is None and vb is None) or _same(va, vb, exact), (k, f, va, vb)
        ta, tb = fast.telemetry(), ref.telemetry()
        assert list(ta) == list(tb), k
        for key in ta:
            if key != "mpc_solve_us":  # wall clock
                assert _same(ta[key], tb[key], exact), (k, key, ta[key], tb[key])
        for name in ("xe", "u_dev", "xr", "ur", "x_meas"):
            va, vb = getattr(fast, name), getattr(ref, name)
            assert va.shape == vb.shape and all(_same(x, y, exact) for x, y in zip(va, vb)), (k, name, va, vb)
        for name in ("invalid_count", "fallback_count", "plan_fallback_count", "lq_fallback_count",
                     "hold_fallback_count", "source", "status", "iterations", "alpha_wind_rad", "dspeed_mps",
                     "gust_rate_radps", "gust_lead_rate_radps"):
            assert getattr(fast, name) == getattr(ref, name) or _same(getattr(fast, name), getattr(ref, name), exact), \
                (k, name)
        assert fast.reserve.active == ref.reserve.active, k
        stats["reserve"] += fast.reserve.active
        u = (a.canard_rad, a.elevator_rad)
        lo, hi = fast.u0 + fast._lo_dev, fast.u0 + fast._hi_dev
        stats["position"] += any(abs(v - l) < 1e-12 or abs(v - h) < 1e-12 for v, l, h in zip(u, lo, hi))
        if prev is not None:
            du = lim.rate_radps * fast.dt_s
            stats["rate"] += any(abs(abs(v - w) - du) < 1e-12 for v, w in zip(u, prev))
        prev = u
    stats["plan_fallback"] = fast.plan_fallback_count
    stats["lq_fallback"] = fast.lq_fallback_count
    stats["invalid"] = fast.invalid_count
    return fast, stats


@pytest.fixture(scope="module")
def blas_alike():
    return _blas_alike()


@pytest.mark.parametrize("overrides", [{}, {"gust_rate_model": True, "measure_gamma": False},
                                       {"model_actuators": False}, {"model_actuators": False, "measure_gamma": False}],
                         ids=["default", "gust_rate-no_gamma", "no_actuators", "nx3-no_gamma"])
def test_compiled_mpc_update_equals_the_numpy_update_on_exact_signals(step_design_model, blas_alike, overrides):
    model, _trim = step_design_model
    design = design_mpc(model, MPCConfig(**overrides))
    fast, stats = _compare(design, _mpc_samples(2000, 1), 0, blas_alike)
    # the run went through every branch the comparison is meant to cover
    assert stats["invalid"] > 5 and stats["plan_fallback"] > 5 and stats["lq_fallback"] > 5, stats
    # the QP keeps its plan inside the limits (barrier): the clips act on the fallbacks' commands
    assert stats["rate"] >= 5 and stats["position"] >= 5 and 100 < stats["reserve"] < 1900, stats


@pytest.mark.parametrize("name", ["typical", "degraded"])
def test_compiled_mpc_update_equals_the_numpy_update_on_sensed_signals(step_design_model, blas_alike, name):
    from dlc.sensors import sensor_config

    model, _trim = step_design_model
    design = design_mpc(model, MPCConfig(sensors=sensor_config(name)))
    n_obs = int(MPCLaw(design).engage_history_s * 120.0) + 1
    fast, stats = _compare(design, _mpc_samples(n_obs + 2000, 2, stuck_from=n_obs + 1000), n_obs, blas_alike)
    assert fast.front.vane_failed_steps > 0 and fast.front.guard.invalid_total > 20 and stats["invalid"] > 2, stats
    assert stats["plan_fallback"] > 10 and stats["lq_fallback"] > 10, stats
    assert stats["rate"] >= 5 and stats["position"] >= 5 and 100 < stats["reserve"] < 1900, stats


def test_numba_blas_rounds_like_numpy(blas_alike):
    """The premise of the bit-for-bit comparison on this machine (see the module docstring)."""
    assert blas_alike
