"""The scalar per-step LQ law (issue 10) against its straightforward NumPy formulation.

``ReferenceLQ`` below is ``dlc.laws.lq.LQLaw`` as it was before the scalar rewrite (the NumPy
update on 2- and 3-vectors, ``CanardReserve.apply`` and ``GammaReferenceModel.update`` on arrays,
``trajectory_surfaces`` through ``np.linalg.solve``), kept verbatim as the reference. Both laws
get the same thousands of samples (exact and sensed paths; NaN, infinite and absurd fields,
held samples, a stuck vane, stick extremes and NaN stick, saturations, the canard reserve, the
governor, the reference model) and must give the same commands, telemetry and counters. The sensed
options added after the rewrite (``sensed_nz_wind``'s :class:`NzWindAlpha` hook and the wind α's
lead-lag ``sensed_gust_lead_s``) are added to it in the same form.

Not bit for bit: NumPy's small matrix-vector products run through OpenBLAS kernels that fuse
multiply-adds (on this machine's Haswell kernel: l₁x₁, then fma(l₀, x₀, ·), then fma(l₂, x₂, ·)),
and the trajectory's 2×2 system through LAPACK's LU, which Python 3.11 floats cannot
reproduce (no ``math.fma``); the scalar law uses the same order without the fusing, so the two
differ by rounding (≤ 1 ulp per product). The tolerance below bounds what that gives over the
run: :data:`TOL_RAD` on every command and telemetry value.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dlc.laws.base import Commands, Measurement, PilotInput, ground_alpha_rad, plausible
from dlc.laws.dlc_front import WIND_TAU_S, DLCFrontEnd
from dlc.laws.nz_wind import NzWindAlpha
from dlc.laws.lq import AirspeedGustEstimator, LQConfig, LQDesign, LQLaw, design_lq, saturate
from dlc.laws.reference_model import GammaReferenceModel, theta_assist, trajectory_surfaces
from dlc.laws.reserve import CanardReserve, CanardReserveConfig

#: largest difference allowed between the scalar law and the NumPy formulation [rad, or the
#: telemetry value's unit; relative for values beyond 1]: rounding, accumulated over the run (see the module docstring)
TOL_RAD = 1e-12


class ReferenceLQ:
    """The LQ law of dlc/laws/lq.py before the scalar rewrite (NumPy on 2- and 3-vectors), verbatim.

    Parameters
    ----------
    design : the :class:`LQDesign` from :func:`design_lq`
    name : law name in the record
    reserve : the canard authority reserve (:class:`dlc.laws.reserve.CanardReserveConfig`;
        default: 3°, enabled when ``config.governor`` is)

    Attributes
    ----------
    invalid_count : updates with a non-finite measurement (commands held)
    """

    def __init__(self, design: LQDesign, name: str = "lq", reserve: CanardReserveConfig | None = None):
        if not isinstance(design, LQDesign):
            raise ValueError(f"design must be an LQDesign from design_lq, got {type(design).__name__}")
        self.design = design
        self.config = design.config
        self.name = name
        self.rate_hz = float(self.config.rate_hz)
        self.dt_s = 1.0 / self.rate_hz
        cfg = self.config
        nz_on = design.nz_coefficients is not None and cfg.sensors is not None and not cfg.sensors.is_exact
        self.front = DLCFrontEnd(self.config.stick, self.config.trim_alpha_window, self.config.limits, "LQ",
                                 sensors=self.config.sensors, dt_s=self.dt_s,
                                 wind_tau_s=cfg.sensed_nz_wind_tau_s if nz_on else WIND_TAU_S)
        self.stick, self.alpha_trim = self.front.stick, self.front.alpha_trim
        self.sensed = self.front.sensed
        #: seconds of samples the law wants through :meth:`observe` before engage (sensed)
        self.engage_history_s = self.front.engage_history_s
        self.invalid_count = 0
        self._engaged = False
        self.nz_wind = (NzWindAlpha(design.nz_coefficients, cfg.sensed_nz_wind_tau_s, self.dt_s,
                                    cfg.sensed_nz_wind_lag_s, cfg.sensors.ins.lag_s) if nz_on else None)
        #: the sensed law's flight-path reference model (two degrees of freedom), or None
        self.reference = None
        if design.reference_ff is not None:
            self.reference = GammaReferenceModel(self.config.sensed_reference_omega_radps, self.dt_s,
                                                 self.config.sensed_reference_order)
        #: the airspeed-gust estimator of the sensed law (None: no airspeed-gust feed-forward)
        self.speed_gust = None
        if self.sensed and design.u_per_speed is not None:
            sp = self.config.sensors
            self.speed_gust = AirspeedGustEstimator(self.config.sensed_airspeed_gust_tau_s, self.dt_s,
                                                    max(sp.pitot_static.lag_s - sp.ins.lag_s, 0.0))
        self.airspeed_gust0_mps = 0.0
        self._zero_state()
        # canard authority reserve (issue 9 item 4): the one hook is in update(), before saturate()
        if reserve is None:  # with the governor: both keep canard headroom (the demos of saturation turn both off)
            reserve = CanardReserveConfig(enabled=bool(self.config.governor))
        self.reserve = CanardReserve.from_model(design.model, self.config.limits, reserve)

    def _zero_state(self):
        self.xi = np.zeros(2)
        self.u0 = np.zeros(2)
        self.u_unsat = np.zeros(2)
        self.u_demand = np.zeros(2)
        self.u_sat = np.zeros(2)
        self.theta0_rad = 0.0
        self.gamma0_rad = 0.0
        self.gamma_ref_rad = 0.0
        self.gamma_ref_eff_rad = 0.0
        self.governor_rad = 0.0
        self._governor_dir = 0.0
        self.alpha_wind_rad = 0.0
        self.airspeed_gust_mps = 0.0  # ΔV_w since engage (sensed law's airspeed-gust feed-forward)
        self.gust_ff_scale = 1.0
        self.x = np.zeros(3)
        self.gamma_model = np.zeros(3)  # [Δγm, γ̇m, γ̈m] of the reference model
        self.u_ff = np.zeros(2)  # its model-inverse feedforward
        self.u_transient = np.zeros(2)  # the part of u_ff on γ̇m, γ̈m (not a steady-state demand)
        self.theta_washout = 0.0  # w = Δγm·s/(s + ω_w) of the θ part of the trajectory
        self.x_ref_theta = np.zeros(3)  # that part of x_ref
        self.lead_lp = 0.0
        if getattr(self, "reference", None) is not None:
            self.reference.reset()
        if getattr(self, "nz_wind", None) is not None:
            self.nz_wind.reset()

    # -- Law protocol -------------------------------------------------------
    def observe(self, meas: Measurement) -> None:
        """A sample before engage (feeds the engage filters on sensed signals)."""
        self.front.observe(meas)
        if self.speed_gust is not None:
            self.speed_gust.update(meas)

    def reset(self, meas: Measurement) -> None:
        """Engage at ``meas``: θ₀, γ₀ and the surface positions become the
        reference point; integrators are set for a bumpless engage (on sensed
        signals about the engage-filtered values)."""
        ep = self.front.engage(meas)
        if self.sensed:
            meas = self.front.filtered(meas)
        self._zero_state()
        a_trim = ep.alpha_trim_rad
        self.stick = self.front.stick
        self.theta0_rad = ep.theta0_rad
        self.gamma0_rad = ep.gamma0_rad
        self.gamma_ref_rad = ep.gamma0_rad
        self.gamma_ref_eff_rad = ep.gamma0_rad
        self.u0 = ep.u0
        alpha0 = meas.alpha_rad
        if self.sensed and math.isfinite(self.front.inertial.alpha_ground_rad):
            alpha0 = self.front.inertial.alpha_ground_rad  # the α the sensed path feeds back
        x = np.array([alpha0 - a_trim, meas.q_radps, 0.0])
        # bumpless: −L x − Li xi = 0 at engage
        self.xi = -np.linalg.solve(self.design.Li, self.design.L @ x)
        self.x = x
        self.u_unsat = self.u0.copy()
        self.u_demand = self.u0.copy()
        self.u_sat = self.u0.copy()
        if self.speed_gust is not None:  # the steady wind at engage is trimmed (engage-filtered, never one sample)
            v0 = self.speed_gust.engage_mps
            self.airspeed_gust0_mps = v0 if math.isfinite(v0) else math.nan
        self._engaged = True

    def update(self, meas: Measurement, pilot: PilotInput) -> Commands:
        """One step: stick → γ ref, integrate the errors (with anti-windup),
        ū = u₀ − L (x + Rf r) − Li xi (eq. 4.5), saturate (rate, position)."""
        if not self._engaged:
            self.reset(meas)
        if self.sensed:  # the guard holds a non-finite field's last valid value (counted)
            meas, _bad = self.front.guard.check(meas)
            if not plausible(meas):  # a finite but absurd α, q, θ, γ: held, kept out of the estimator
                self.invalid_count += 1
                return self._commands()
            return self._update_sensed(meas, pilot)
        d = self.design
        if not plausible(meas):  # NaN or a finite but absurd α, q, θ, γ: held, not integrated
            self.invalid_count += 1
            return self._commands()
        a_trim = self.alpha_trim.update(meas.alpha_trim_rad)  # holds on NaN
        self.gamma_ref_rad = self.stick.update(pilot.pitch_stick, self.dt_s)
        self.gamma_ref_eff_rad = self._govern(self.gamma_ref_rad - self.gamma0_rad) + self.gamma0_rad
        # integrators, forward Euler with last step's saturation error (eq. 4.4, 4.9)
        e = np.array([self.theta0_rad - meas.theta_rad, self.gamma_ref_eff_rad - meas.gamma_rad])
        self.xi = self.xi + self.dt_s * (e + d.Kaw @ (self.u_unsat - self.u_sat))
        cfg = self.config
        alpha = meas.alpha_rad
        if cfg.gust_feedforward > 0.0 or cfg.alpha_over_ground:
            a_gnd = ground_alpha_rad(meas)
            if math.isfinite(a_gnd):
                if cfg.alpha_over_ground:
                    alpha = a_gnd
                lag = 1.0 if cfg.gust_lag_s <= 0.0 else min(self.dt_s / cfg.gust_lag_s, 1.0)
                self.alpha_wind_rad += lag * ((meas.alpha_rad - a_gnd) - self.alpha_wind_rad)
        x = np.array([alpha - a_trim, meas.q_radps, meas.theta_rad - self.theta0_rad])
        self.x = x
        r_theta = 0.0
        r_gamma = self.gamma_ref_eff_rad - self.gamma0_rad  # deviation from γ at engage
        r = np.array([r_theta - r_gamma, 0.0, r_theta])  # eq. 4.6: rα = rθ − rγ, rq = 0
        return self._control(x, r)

    def _update_sensed(self, meas: Measurement, pilot: PilotInput) -> Commands:
        """:meth:`update` on sensed signals: θ̂, γ̂, α̂_ground of the rate-aided INS
        estimator and the complementary wind α (:class:`DLCFrontEnd`), the same law."""
        d = self.design
        cfg = self.config
        theta, gamma, a_gnd, a_w = self.front.signals(meas)
        if self.nz_wind is not None and not self.front.vane_failed:
            a_w = self.nz_wind.update(a_w, meas.nz_g, meas.q_radps, meas.canard_rad, meas.elevator_rad,
                                      meas.speed_mps, a_gnd)
        if not all(math.isfinite(v) for v in (theta, gamma, a_gnd, meas.q_radps)):
            self.invalid_count += 1
            return self._commands()
        a_trim = self.alpha_trim.update(meas.alpha_trim_rad)  # holds on NaN
        self.gamma_ref_rad = self.stick.update(pilot.pitch_stick, self.dt_s)
        if self.reference is not None:
            # two degrees of freedom: the reference model's trajectory, governed after the model (the
            # governor then acts on the canard at once, through the feedforward's N_γ, as without a model)
            g = self.gamma_model = _reference_model_update(self.reference, self.gamma_ref_rad - self.gamma0_rad)
            dgam = self._govern(float(g[0]))
            self.u_ff = d.reference_ff @ np.array([dgam, g[1], g[2]])
            self.u_transient = d.reference_ff[:, 1:] @ g[1:]
            if cfg.sensed_reference_theta_gain > 0.0:  # the θ part of the trajectory (reference_model.theta_assist)
                ww = cfg.sensed_reference_theta_washout_radps
                self.theta_washout += self.dt_s * (float(g[1]) - ww * self.theta_washout)  # ẇ = γ̇m − ω_w w
                th_r, thd_r, thdd_r = theta_assist(cfg.sensed_reference_theta_gain, ww, self.theta_washout, g)
                x_th = np.array([th_r, thd_r, th_r])  # its part of x_ref: α = θr (− Δγ), q = θ̇r, θ = θr
                du = trajectory_surfaces(d.model, x_th, np.array([thd_r, thdd_r, thd_r]))
                self.u_ff = self.u_ff + du
                self.u_transient = self.u_transient + du
                self.x_ref_theta = x_th
            self.gamma_ref_eff_rad = dgam + self.gamma0_rad
        else:
            self.gamma_ref_eff_rad = self._govern(self.gamma_ref_rad - self.gamma0_rad) + self.gamma0_rad
        e = np.array([self.theta0_rad + self.x_ref_theta[2] - theta, self.gamma_ref_eff_rad - gamma])
        if not (cfg.sensed_reserve_holds_integrators and self.reserve.active):
            self.xi = self.xi + self.dt_s * (e + d.Kaw @ (self.u_unsat - self.u_sat))
        # else conditional integration: the integrators hold while the reserve holds the canard (last sample)
        self.alpha_wind_rad = a_w - self.front.alpha_wind0_rad  # change since engage (the rest is trimmed)
        if cfg.sensed_gust_lead_s > 0.0:  # (1 + T s)/(1 + T_f s) = T/T_f + (1 − T/T_f)/(1 + T_f s)
            a = math.exp(-self.dt_s / cfg.sensed_gust_lead_lag_s)
            k = cfg.sensed_gust_lead_s / cfg.sensed_gust_lead_lag_s
            self.lead_lp = a * self.lead_lp + (1.0 - a) * self.alpha_wind_rad
            self.alpha_wind_rad = k * self.alpha_wind_rad + (1.0 - k) * self.lead_lp
        if self.speed_gust is not None:
            dv = self.speed_gust.update(meas)
            if not math.isfinite(self.airspeed_gust0_mps):
                self.airspeed_gust0_mps = dv  # engaged without pre-engage samples
            if math.isfinite(dv):
                self.airspeed_gust_mps = dv - self.airspeed_gust0_mps
        alpha = a_gnd if cfg.alpha_over_ground else a_gnd + a_w
        x = np.array([alpha - a_trim, meas.q_radps, theta - self.theta0_rad])
        self.x = x
        r_gamma = self.gamma_ref_eff_rad - self.gamma0_rad
        if self.reference is not None:  # feedback on x − x_ref, x_ref = [−Δγm, 0, 0]; plus the feedforward
            return self._control(x + np.array([r_gamma, 0.0, 0.0]) - self.x_ref_theta, None)
        r = np.array([-r_gamma, 0.0, 0.0])  # eq. 4.6 with rθ = 0
        return self._control(x, r)

    def _control(self, x: np.ndarray, r: np.ndarray) -> Commands:
        """The law's output from the state deviation ``x`` and reference ``r`` (both paths, exact
        and sensed): eq. 4.5, the gust feedforward, the canard reserve, then rate and position
        saturation (the anti-windup integrator uses u_unsat − u_sat on the next sample)."""
        d, cfg = self.design, self.config
        if r is None:  # two degrees of freedom: x is already the deviation from the model's trajectory
            u = self.u0 + self.u_ff - d.L @ x - d.Li @ self.xi
        else:
            u = self.u0 - d.L @ (x + d.Rf @ r) - d.Li @ self.xi  # eq. 4.5
        ff = -cfg.gust_feedforward * d.u_per_gamma * self.alpha_wind_rad if cfg.gust_feedforward > 0.0 else None
        if self.speed_gust is not None:  # the sensed law's airspeed-gust feed-forward
            fv = -cfg.sensed_airspeed_gust_feedforward * d.u_per_speed * self.airspeed_gust_mps
            ff = fv if ff is None else ff + fv
        if ff is not None:
            u = u + self._limit_gust_ff(u, ff)
        if not np.all(np.isfinite(u)):
            self.invalid_count += 1
            return self._commands()
        self.u_demand = u  # the total demand, before the reserve (what the governor watches)
        u = _reserve_apply(self.reserve, u)  # pitch balance first: canard demand beyond its reserve moved to the elevator
        self.u_unsat = u
        self.u_sat = saturate(u, self.u_sat, self.dt_s, cfg.limits)
        return self._commands()

    def _limit_gust_ff(self, u_fb: np.ndarray, ff: np.ndarray) -> np.ndarray:
        """``ff`` scaled by s ∈ [0, 1] so that the canard command u_fb + s·ff
        stays ``gust_canard_headroom_deg`` inside the canard limits (s = 0 when
        the feedback alone is already outside)."""
        lim = self.config.limits
        h = math.radians(self.config.gust_canard_headroom_deg)
        lo, hi = lim.lower_rad[0] + h, lim.upper_rad[0] - h
        c, f = float(u_fb[0]), float(ff[0])
        if f > 0.0:
            room = hi - c
        elif f < 0.0:
            room = c - lo
        else:
            return ff
        scale = min(max(room / abs(f), 0.0), 1.0)
        self.gust_ff_scale = scale
        return ff * scale

    def set_stick_mode(self, mode: str) -> None:
        """Switch the stick mode in flight ("delta" | "setpoint"); set-point →
        delta keeps the γ just set (:meth:`dlc.pilot.stick.StickMapper.set_mode`)."""
        self.stick.set_mode(mode)

    def _govern(self, dgamma_cmd: float) -> float:
        """Canard-headroom reference governor (our addition, see LQConfig.governor).

        The reduction g ≥ 0 of |Δγ| integrates the canard command's excess
        over (limit − headroom) in the direction the command drives it,
        scaled by the steady-state canard per γ (``u_per_gamma``), and
        shrinks again when the canard is back inside: ġ = k (δc − δc_soft) / |∂δc/∂γ|,
        0 ≤ g ≤ |Δγ_cmd|. Returns the governed Δγ reference [rad]."""
        cfg = self.config
        if not cfg.governor or dgamma_cmd == 0.0:
            self.governor_rad = 0.0
            return dgamma_cmd
        dirn = math.copysign(1.0, dgamma_cmd)
        if dirn != self._governor_dir:  # a reversal starts ungoverned
            self.governor_rad = 0.0
            self._governor_dir = dirn
        gain = float(self.design.u_per_gamma[0])
        if gain == 0.0:
            return dgamma_cmd
        canard_dir = math.copysign(1.0, gain) * dirn  # +1: the canard moves TED-positive
        h = math.radians(cfg.canard_headroom_deg)  # on the total demand (before the reserve moves part of it)
        lim = cfg.limits
        # the reference model's transient feedforward (γ̇m, γ̈m terms) is not a steady-state demand: left out
        uc = float(self.u_demand[0]) - float(self.u_transient[0])
        if canard_dir > 0:
            excess = uc - (lim.upper_rad[0] - h)
        else:
            excess = (lim.lower_rad[0] + h) - uc
        self.governor_rad += self.dt_s * cfg.governor_per_s * excess / abs(gain)
        self.governor_rad = min(max(self.governor_rad, 0.0), abs(dgamma_cmd))
        return dgamma_cmd - dirn * self.governor_rad

    def _commands(self) -> Commands:
        return Commands(canard_rad=float(self.u_sat[0]), elevator_rad=float(self.u_sat[1]))

    def telemetry(self) -> dict:
        """Flat dict for the record: references, unsaturated and saturated
        commands, integrator states, the smoothed α_trim."""
        return {
            "lq_gamma_ref_rad": float(self.gamma_ref_rad),
            "lq_gamma_ref_governed_rad": float(self.gamma_ref_eff_rad),
            "lq_governor_rad": float(self.governor_rad),
            "lq_theta_ref_rad": float(self.theta0_rad),
            "lq_canard_unsat_rad": float(self.u_unsat[0]),
            "lq_elevator_unsat_rad": float(self.u_unsat[1]),
            "lq_canard_cmd_rad": float(self.u_sat[0]),
            "lq_elevator_cmd_rad": float(self.u_sat[1]),
            "lq_i_theta_rads": float(self.xi[0]),
            "lq_i_gamma_rads": float(self.xi[1]),
            "lq_alpha_trim_smooth_rad": float(self.alpha_trim.value),
            "lq_dalpha_rad": float(self.x[0]),
            "lq_alpha_wind_rad": float(self.alpha_wind_rad),
            "lq_airspeed_gust_mps": float(self.airspeed_gust_mps),
            "lq_gust_ff_scale": float(self.gust_ff_scale),
            **self._reference_telemetry(),
            **self.front.telemetry("lq"),
        }

    def _reference_telemetry(self) -> dict:
        """The reference model's γ and feedforward (only when the law has a reference model)."""
        if self.reference is None:
            return {}
        return {"lq_gamma_model_rad": float(self.gamma0_rad + self.gamma_model[0]),
                "lq_theta_model_rad": float(self.theta0_rad + self.x_ref_theta[2]),
                "lq_canard_ff_rad": float(self.u_ff[0]),
                "lq_elevator_ff_rad": float(self.u_ff[1])}




def _reserve_apply(self, u):
    """``CanardReserve.apply`` before the scalar rewrite, verbatim."""
    c, e = float(u[0]), float(u[1])
    self.active, self.moved_rad = False, 0.0
    if not self.config.enabled or self.c_lo <= c <= self.c_hi:
        return u
    target = self.c_hi if c > self.c_hi else self.c_lo
    dc = c - target
    e2 = e + self.ratio * dc
    e2 = self.e_lo if e2 < self.e_lo else self.e_hi if e2 > self.e_hi else e2
    rest = dc - (e2 - e) / self.ratio if self.ratio != 0.0 else dc
    c2 = target + rest
    self.active, self.moved_rad = True, c - c2
    return np.array([c2, e2])


def _reference_model_update(self, dgamma_ref_rad):
    """``GammaReferenceModel.update`` (NumPy), verbatim."""
    if math.isfinite(dgamma_ref_rad):
        self._r = float(dgamma_ref_rad)
        self.state = self._A @ self.state + self._B * self._r
    if self.order == 3:
        return self.state.copy()
    acc = float(self._Ac[-1] @ self.state + self._Bc[-1] * self._r)
    return np.array([self.state[0], self.state[1], acc])


# ---------------------------------------------------------------------------------------------
# the sample sequence
# ---------------------------------------------------------------------------------------------

_FIELDS = [f.name for f in dataclasses.fields(Measurement)]
_PLAUSIBLE = ("alpha_rad", "q_radps", "theta_rad", "gamma_rad")


def _samples(n: int, seed: int):
    """``n`` (Measurement, PilotInput) pairs of a synthetic approach at 95 m/s: smooth pitch motion
    with noise, gusts in the vane α and the airspeed, and blocks that break things: a random field
    NaN / ±inf / 1e300, the whole sample repeated (held), the vane α frozen (stuck), q and θ
    excursions that drive the surfaces onto their rate and position limits (and the canard
    reserve), the stick at its stops, NaN, and ramps."""
    rng = np.random.default_rng(seed)
    out = []
    h = 600.0
    prev = None
    vane_hold = None
    for k in range(n):
        t = k / 120.0
        th = 0.12 + 0.03 * math.sin(0.7 * t) + rng.normal(0.0, 2e-4)
        q = 0.021 * math.cos(0.7 * t) + rng.normal(0.0, 2e-3)
        al = 0.12 + 0.01 * math.sin(0.3 * t) + rng.normal(0.0, 5e-4)
        ga = th - al + 0.002 * math.sin(0.2 * t)
        big = (k // 600) % 4 == 2  # excursions: the feedback saturates the surfaces
        if big:
            q += 1.5 * math.sin(9.0 * t)
            th += 0.15 * math.sin(2.0 * t)
        gust = 0.04 * math.sin(1.3 * t) * ((k // 900) % 2)
        v = 95.0 + 3.0 * math.sin(0.5 * t) * ((k // 700) % 2) + rng.normal(0.0, 0.2)
        vs = 95.0 * math.sin(ga)
        h += vs / 120.0
        d = dict.fromkeys(_FIELDS, 0.0)
        d.update(t_s=t, alpha_rad=al + gust, q_radps=q, theta_rad=th, gamma_rad=ga, speed_mps=v,
                 ground_speed_mps=95.0 * math.cos(ga), mach=0.28, qbar_pa=5400.0, altitude_m=h,
                 altitude_agl_m=h - 5.0, vertical_speed_mps=vs, nz_g=1.0 + rng.normal(0.0, 0.01),
                 alpha_trim_rad=0.12 + rng.normal(0.0, 1e-4), canard_rad=0.0, elevator_rad=0.004,
                 throttle_norm=0.2, track_rad=0.01, psi_rad=0.01 + rng.normal(0.0, 1e-3),
                 phi_rad=rng.normal(0.0, 0.01), weight_on_wheels=False)
        if (k // 500) % 7 == 3:  # the vane frozen (stuck: the sensed law gives up the wind α)
            vane_hold = d["alpha_rad"] if vane_hold is None else vane_hold
            d["alpha_rad"] = vane_hold
        else:
            vane_hold = None
        if k % 97 == 13:  # one field broken (absurd finite values only where the law's plausibility check is)
            f = rng.choice(["alpha_rad", "q_radps", "theta_rad", "gamma_rad", "speed_mps", "vertical_speed_mps",
                            "altitude_m", "nz_g", "alpha_trim_rad", "ground_speed_mps", "psi_rad"])
            d[f] = rng.choice([math.nan, math.inf, -math.inf] + ([1e300] if f in _PLAUSIBLE else []))
        m = Measurement(**{f: (v if f == "weight_on_wheels" else float(v)) for f, v in d.items()})
        if prev is not None and k % 151 < 3:  # held: the same sample again
            m = prev
        block = (k // 240) % 6
        stick = (0.0, -1.0, 1.0, float(rng.normal(0.0, 0.4)), math.nan if k % 5 == 0 else -0.3,
                 math.sin(0.05 * k))[block]
        out.append((m, PilotInput(pitch_stick=float(stick))))
        prev = m
    return out


def _close(a, b) -> bool:
    if a is None or b is None:
        return a is b
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= TOL_RAD * max(1.0, abs(b))  # relative beyond 1 (a 1e300 field reaches u_unsat)


def _compare(design: LQDesign, seq, n_observe: int):
    fast, ref = LQLaw(design), ReferenceLQ(design)
    for m, _p in seq[:n_observe]:
        fast.observe(m)
        ref.observe(m)
    worst = 0.0
    stats = {"reserve": 0, "rate": 0, "position": 0, "governor": 0, "gust_scaled": 0}
    lim = design.config.limits
    prev = None
    for k, (m, p) in enumerate(seq[n_observe:]):
        a, b = fast.update(m, p), ref.update(m, p)
        for f in ("canard_rad", "elevator_rad", "aileron_rad", "rudder_rad", "throttle_norm"):
            assert _close(getattr(a, f), getattr(b, f)), (k, f, getattr(a, f), getattr(b, f))
        ta, tb = fast.telemetry(), ref.telemetry()
        assert list(ta) == list(tb), k
        for key in ta:
            assert _close(ta[key], tb[key]), (k, key, ta[key], tb[key])
            if math.isfinite(tb[key]):
                worst = max(worst, abs(ta[key] - tb[key]) / max(1.0, abs(tb[key])))
        assert fast.invalid_count == ref.invalid_count, k
        assert (fast.reserve.active, fast.front.vane_failed) == (ref.reserve.active, ref.front.vane_failed), k
        for name in ("xi", "u_unsat", "u_sat", "u_demand", "x", "u_ff", "u_transient", "x_ref_theta", "gamma_model"):
            assert all(map(_close, getattr(fast, name), getattr(ref, name))), (k, name)
        assert all(type(v) is float for v in ta.values()), k  # the record's values are Python floats
        stats["reserve"] += fast.reserve.active
        stats["governor"] += fast.governor_rad > 0.0
        stats["gust_scaled"] += fast.gust_ff_scale < 1.0
        u = (a.canard_rad, a.elevator_rad)
        stats["position"] += any(v in (float(lo), float(hi)) for v, lo, hi in zip(u, lim.lower_rad, lim.upper_rad))
        if prev is not None:
            du = lim.rate_radps * fast.dt_s
            stats["rate"] += any(abs(abs(v - w) - du) < 1e-12 for v, w in zip(u, prev))
        prev = u
    return fast, worst, stats


def _design(step_design_model, sensors, **changes):
    model, _trim = step_design_model
    return design_lq(model, LQConfig(sensors=sensors, **changes))


def test_scalar_lq_equals_the_numpy_law_on_exact_signals(step_design_model):
    seq = _samples(6000, 1)
    fast, worst, stats = _compare(_design(step_design_model, None), seq, 0)
    # the run went through every branch the comparison is meant to cover
    assert fast.invalid_count > 20 and all(v > 20 for v in stats.values()), stats
    assert worst <= TOL_RAD


@pytest.mark.parametrize("name, changes", [("typical", {}), ("degraded", {}),
                                           ("typical", {"sensed_gust_lead_s": 0.05, "sensed_nz_wind_lag_s": 0.0}),
                                           ("typical", {"sensed_nz_wind": False})])
def test_scalar_lq_equals_the_numpy_law_on_sensed_signals(step_design_model, name, changes):
    from dlc.sensors import sensor_config

    seq = _samples(6000, 2)
    design = _design(step_design_model, sensor_config(name), **changes)
    n_obs = int(LQLaw(design).engage_history_s * 120.0) + 1
    fast, worst, stats = _compare(design, seq, n_obs)
    assert fast.reference is not None and fast.front.vane_failed_steps > 0
    assert fast.front.guard.invalid_total > 20 and fast.invalid_count > 2 and all(v > 20 for v in stats.values()), stats
    assert worst <= TOL_RAD


@pytest.mark.parametrize("order", [2, 3])
def test_reference_model_scalar_update_equals_the_numpy_update(order):
    """``GammaReferenceModel.update_scalar`` (the LQ's per-step form) against the NumPy
    ``update`` over steps, ramps, reversals and NaN references (held)."""
    rng = np.random.default_rng(order)
    a, b = GammaReferenceModel(3.4, 1.0 / 120.0, order), GammaReferenceModel(3.4, 1.0 / 120.0, order)
    worst, moved = 0.0, 0
    for k in range(4000):
        r = (0.05, -0.05, float(rng.normal(0.0, 0.03)), math.nan, 0.01 * math.sin(0.01 * k))[(k // 300) % 5]
        ga = a.update_scalar(r)
        gb = _reference_model_update(b, r)
        assert type(ga) is tuple and len(ga) == 3 and all(type(v) is float for v in ga)
        for x, y in zip(ga, gb):
            assert abs(x - y) <= TOL_RAD, (k, ga, gb)
            worst = max(worst, abs(x - y))
        moved += abs(ga[1]) > 1e-4
        assert np.array_equal(a.state, np.asarray(ga[:order]))
    assert moved > 500 and worst <= TOL_RAD


def test_reserve_scalar_split_equals_the_array_split():
    """``CanardReserve.apply_scalar`` gives the floats ``apply`` gives (bit for bit: the same
    code), with the same ``active`` / ``moved_rad``, inside and beyond both soft limits."""
    from dlc.laws.base import SurfaceLimits

    res = CanardReserve(-20.0, -15.0, SurfaceLimits(), CanardReserveConfig())
    rng = np.random.default_rng(5)
    n_active = 0
    for _ in range(3000):
        c, e = float(rng.uniform(-1.2, 0.6)), float(rng.uniform(-0.6, 0.6))
        out_a = _reserve_apply(res, np.array([c, e]))
        st = (res.active, res.moved_rad)
        out_s = res.apply_scalar(c, e)
        assert (res.active, res.moved_rad) == st and out_s == (float(out_a[0]), float(out_a[1]))
        out_b = res.apply(np.array([c, e]))
        assert (res.active, res.moved_rad) == st and np.array_equal(out_b, out_a)
        n_active += st[0]
    assert 300 < n_active < 2700
