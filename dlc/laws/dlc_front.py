"""The front end the DLC laws (LQ, MPC) share: the stick mapper, the α_trim
moving average (thesis §4.4.1), the engage point (θ₀, γ₀, the surfaces at
engage clipped into their travel) and, on sensed signals, the law-side
estimation of issue 14 (``docs/sensors.md``).

A law owns one :class:`DLCFrontEnd`; :meth:`DLCFrontEnd.engage` is called from
the law's ``reset`` and returns the :class:`EngagePoint` the law's deviations
are taken about.

Sensed signals (a sensor set with errors, ``sensors`` not exact):

* every sample passes a :class:`~dlc.laws.estimation.ValidityGuard` first (a
  non-finite field holds its last valid value and is counted; the count is in the
  law's telemetry), so nothing non-finite reaches a law's integrators or a surface;
* before engage the law is fed samples (:meth:`DLCFrontEnd.observe`, called by the
  simulator for :attr:`DLCFrontEnd.engage_history_s`) that run an
  :class:`~dlc.laws.estimation.EngageReference`; the engage point is taken from the
  filtered γ, θ, α, q (never from one raw sample);
* :meth:`DLCFrontEnd.signals` gives the law θ̂, γ̂ and α̂ over the ground from the
  rate-aided :class:`~dlc.laws.estimation.InertialEstimator` (gains from the set's
  noise, ``control.dlqe``; ḣ̂ from its vertical channel — baro-inertial, with the radar altimeter
  near the ground —, which also runs before engage, so that γ₀ is taken without the INS
  vertical-speed drift) and the wind's α from a
  :class:`~dlc.laws.estimation.WindAlphaEstimator` (vane α at the c.g. minus the
  inertial α, the vane's extra lag matched, complementary-filtered).

With no sensors or an exact set (``ideal``) the front end does none of this and
the laws fly exactly as on the truth.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from dlc.laws.base import PLAUSIBLE_BOUNDS, Measurement, SurfaceLimits
from dlc.laws.estimation import (G0_MPS2, EngageReference, InertialEstimator,
                                 RadarBaroInertialFilter, ValidityGuard, WindAlphaEstimator)
from dlc.laws.trim_alpha import MovingAverage
from dlc.pilot.stick import StickConfig, StickMapper

#: time constant of the engage-reference filters [s] (EngageReference: white noise σ → ≈ σ √(Δt/2τ))
ENGAGE_TAU_S = 0.5
#: the engage filters run this long before engage (3 τ: a step is 95 % through)
ENGAGE_HISTORY_S = 3.0 * ENGAGE_TAU_S
#: fields captured through the engage filters
ENGAGE_FILTERED = ("gamma_rad", "theta_rad", "alpha_rad", "q_radps", "speed_mps", "vertical_speed_mps")
#: cut-off time constant of the wind-α complementary filter [s] (docs/sensors.md, docs/lq.md: chosen
#: between the still-air surface activity and the gust alleviation's lag)
WIND_TAU_S = 0.07
#: the baro-inertial vertical channel runs this many of its slowest error time constants
#: before engage (its drift estimate has converged: e⁻⁵ of the initial error is left)
VERTICAL_SETTLE_TIME_CONSTANTS = 5.0
#: white process noise of the n_z-only vertical-acceleration model [m/s²]
ACCEL_MODEL_SD_MPS2 = 0.05
#: the slow error of that model (the body-x specific force taken at its steady value g sin θ:
#: speed changes, thrust and drag; accelerometer bias), a Gauss-Markov process: sd [m/s²] and
#: correlation time [s] (docs/sensors.md: its spectrum on a landing run, truth signals)
ACCEL_ERROR_SD_MPS2 = 0.03
ACCEL_ERROR_TIME_S = 2.0
#: the terrain under the approach as the radar offset's process: a random walk along the track,
#: variance per metre flown [m²/m] (docs/sensors.md)
TERRAIN_VAR_PER_M = 1e-3
#: correlation time of the vertical acceleration's constant offset (the n_z bias: sd from the set) [s]
ACCEL_OFFSET_TIME_S = 600.0
#: a vane whose output has not changed for this long is taken as failed (stuck) [s]:
#: with noise on every sample a working vane never repeats its reading for 30 samples
VANE_STUCK_S = 0.5


def check_sensor_config(value, name: str = "sensors") -> None:
    """ValueError unless ``value`` is None or a :class:`dlc.sensors.SensorConfig`."""
    if value is None:
        return
    from dlc.sensors import SensorConfig  # the config type only (no sensor model runs in a law)

    if not isinstance(value, SensorConfig):
        raise ValueError(f"{name} must be a dlc.sensors.SensorConfig or None, got {type(value).__name__}")


def inertial_estimator(sensors, dt_s: float) -> InertialEstimator:
    """The :class:`InertialEstimator` of the law-side estimation for the sensor set ``sensors``
    at the law step ``dt_s``: θ̂ rate-aided on the gyros, ḣ̂ from the vertical channel
    (:class:`RadarBaroInertialFilter`: n_z with its constant offset, INS vertical speed with its
    Gauss-Markov drift, barometric altitude with its lag and the radar altimeter with its terrain
    offset, height-dependent noise and valid height; without a valid radar sample it is the
    :class:`BaroInertialFilter` plus the offset), every variance from :func:`dlc.sensors.channel_specs`.
    A unit sampled slower than the law is seen ``1/(rate·dt)`` times per sample: its
    per-sample variance is scaled by that count (the same information per second)."""
    from dlc.sensors import channel_specs

    sp = channel_specs(sensors)

    def var(name: str) -> float:
        c = sp[name]
        return max(c.white_variance, 1e-14) * max(1.0, 1.0 / (c.rate_hz * dt_s))

    vsp, baro = sp["vertical_speed_mps"], sp["altitude_m"]
    accel_var = max(sp["nz_g"].white_variance, 1e-14) * G0_MPS2 * G0_MPS2 + ACCEL_MODEL_SD_MPS2 ** 2
    args = (dt_s, accel_var, ACCEL_ERROR_SD_MPS2, ACCEL_ERROR_TIME_S, var("vertical_speed_mps"),
            max(vsp.drift_sd, 1e-6), max(vsp.drift_time_s, 1.0), var("altitude_m"), baro.lag_s)
    ra, rc = sensors.radar_altimeter, sp["altitude_agl_m"]
    vertical = RadarBaroInertialFilter(*args, max(rc.white_variance, 1e-6), ra.noise_percent / 100.0,
                                       max(1.0, 1.0 / (rc.rate_hz * dt_s)), rc.lag_s, ra.max_height_m,
                                       TERRAIN_VAR_PER_M, max(sp["nz_g"].bias_sd * G0_MPS2, 1e-6),
                                       ACCEL_OFFSET_TIME_S)
    w = {k: max(v.white_variance, 1e-14) for k, v in sp.items()}
    return InertialEstimator(dt_s, w["theta_rad"], w["q_radps"], w["vertical_speed_mps"], w["nz_g"],
                             accel_model_sd_mps2=ACCEL_MODEL_SD_MPS2, vertical=vertical)


def vertical_settle_time_s(est: InertialEstimator) -> float:
    """:data:`VERTICAL_SETTLE_TIME_CONSTANTS` × the slowest time constant of the vertical
    channel's error dynamics, (I − M C) A of :func:`baro_inertial_design` [s]."""
    d = est.vertical.design
    F = (np.eye(5) - d["M_both"] @ d["C"]) @ d["A"]
    rho = float(np.max(np.abs(np.linalg.eigvals(F))))
    return VERTICAL_SETTLE_TIME_CONSTANTS * est.dt_s / -math.log(rho)


def is_sensed(sensors) -> bool:
    """True for a sensor set with errors (the law-side estimation is used)."""
    return sensors is not None and not sensors.is_exact


@dataclass(frozen=True)
class EngagePoint:
    """The state at engage: θ₀ [rad], γ₀ [rad], the surfaces u₀ = [δc, δe] [rad]
    (clipped into the travel) and the α_trim the moving average starts from [rad]."""

    theta0_rad: float
    gamma0_rad: float
    u0: np.ndarray
    alpha_trim_rad: float


class DLCFrontEnd:
    """Stick mapper, α_trim average, engage point and sensed-signal estimation of a DLC law.

    Parameters
    ----------
    stick, trim_alpha_window, limits, law_name : as the law's config
    sensors : the :class:`dlc.sensors.SensorConfig` the law flies on (None = truth)
    dt_s : the law's step [s] (for the estimators)
    wind_tau_s : time constant of the wind-α filter [s] (:class:`~dlc.laws.estimation.WindAlphaEstimator`;
        default :data:`WIND_TAU_S`)

    Attributes
    ----------
    stick : :class:`dlc.pilot.stick.StickMapper` (a new one at every engage)
    alpha_trim : :class:`dlc.laws.trim_alpha.MovingAverage` of ``Measurement.alpha_trim_rad``
    guard : :class:`ValidityGuard` in front of the law (``invalid_total``, ``counts``)
    sensed : True when the law-side estimation is on
    engage_history_s : how long the law wants to be fed before engage [s]
    """

    def __init__(self, stick: StickConfig, trim_alpha_window: int, limits: SurfaceLimits, law_name: str,
                 sensors=None, dt_s: float = 1.0 / 120.0, wind_tau_s: float | None = None):
        self.stick_config = stick
        self.limits = limits
        self.law_name = law_name
        self.stick = StickMapper(stick)
        # an α_trim beyond the plausible α is held like a NaN (a 1e300 would stay in the average for a window)
        self.alpha_trim = MovingAverage(trim_alpha_window, bound=PLAUSIBLE_BOUNDS["alpha_rad"])
        self.guard = ValidityGuard()
        self.sensors = sensors
        self.sensed = is_sensed(sensors)
        self.dt_s = float(dt_s)
        self.engage_history_s = ENGAGE_HISTORY_S if self.sensed else 0.0
        if self.sensed:
            self.engage_ref = EngageReference(ENGAGE_TAU_S, 1.0 / 120.0, ENGAGE_FILTERED)
            self.inertial = inertial_estimator(sensors, self.dt_s)
            # the vertical channel runs before engage (as an FCS's does from take-off) until its
            # drift estimate has converged; the engage filters see its γ̂ and ḣ̂
            self.engage_history_s = max(ENGAGE_HISTORY_S, vertical_settle_time_s(self.inertial))
            self._observe_every = max(1, int(round(self.dt_s * 120.0)))
            self._observed = 0
            #: time of the vertical channel's last update (the pre-engage samples carry the engage time)
            self._vertical_t_s = math.nan
            vane_lag = max(sensors.alpha_vane.lag_s - sensors.ins.lag_s, 0.0)
            self.wind = WindAlphaEstimator(WIND_TAU_S if wind_tau_s is None else wind_tau_s, self.dt_s,
                                           vane_lag_s=vane_lag, lever_arm_m=sensors.alpha_vane.lever_arm_m)
        self.alpha_wind0_rad = 0.0
        self._reset_vane_monitor()

    def _reset_vane_monitor(self) -> None:
        self._vane_last = math.nan
        self._vane_same_s = 0.0
        #: the α vane is taken as failed (stuck or invalid): the wind α is no longer estimated
        self.vane_failed = False
        #: law steps flown with the vane failed
        self.vane_failed_steps = 0

    # -- before engage ------------------------------------------------------------
    def observe(self, meas: Measurement) -> None:
        """One sample before engage (120 Hz): feeds the engage filters."""
        m, bad = self.guard.check(meas)
        if self.sensed:
            est = self.inertial
            if self._observed % self._observe_every == 0:  # at the law's rate
                est.update(m, invalid=bad)
                self._vertical_t_s = m.t_s
            self._observed += 1
            if math.isfinite(est.vs_mps) and math.isfinite(est.gamma_rad):
                m = dataclasses.replace(m, gamma_rad=est.gamma_rad, vertical_speed_mps=est.vs_mps)
            self.engage_ref.update(m)

    def filtered(self, meas: Measurement) -> Measurement:
        """``meas`` (guarded) with the engage-filtered fields (when they have samples)."""
        m, _bad = self.guard.check(meas)
        if not self.sensed or self.engage_ref.n_samples == 0:
            return m
        vals = {k: v for k, v in self.engage_ref.values().items() if math.isfinite(v)}
        return dataclasses.replace(m, **vals) if vals else m

    # -- engage ---------------------------------------------------------------------
    def engage(self, meas: Measurement) -> EngagePoint:
        """Engage at ``meas`` (sensed: at its engage-filtered values): restart the
        α_trim average (at α_trim, or α when the conventional law's α_trim is not
        finite) and the stick mapper (at γ); on sensed signals also the estimators.

        Raises
        ------
        ValueError
            If α, q, θ, γ or a surface position of ``meas`` is not finite.
        """
        if self.sensed:
            meas = self.filtered(meas)
        vals = (meas.alpha_rad, meas.q_radps, meas.theta_rad, meas.gamma_rad, meas.canard_rad, meas.elevator_rad)
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f"cannot engage the {self.law_name} law on a non-finite measurement: {vals}")
        a_trim = meas.alpha_trim_rad if math.isfinite(meas.alpha_trim_rad) else meas.alpha_rad
        self.alpha_trim.reset(a_trim)
        self.stick = StickMapper(self.stick_config)
        self.stick.reset(meas.gamma_rad)
        lim = self.limits
        u0 = np.clip(np.array([meas.canard_rad, meas.elevator_rad], dtype=float), lim.lower_rad, lim.upper_rad)
        if self.sensed:
            # keep the running vertical channel (its drift estimate) unless it is stale
            keep = abs(meas.t_s - self._vertical_t_s) <= 2.0 * self.dt_s + 1e-9
            self.inertial.reset(meas, keep_vertical=keep)
            self._observed = 0
            self._vertical_t_s = meas.t_s
            a_g = self.inertial.alpha_ground_rad
            a_w0 = meas.alpha_rad - a_g if math.isfinite(a_g) else 0.0
            self.wind.reset(a_w0)
            self.alpha_wind0_rad = a_w0
            self._reset_vane_monitor()
        return EngagePoint(float(meas.theta_rad), float(meas.gamma_rad), u0, a_trim)

    # -- every law step (sensed path) -----------------------------------------------
    def signals(self, meas: Measurement) -> tuple[float, float, float, float]:
        """``(θ̂, γ̂, α̂_ground, α̂_wind)`` [rad] of this (guarded) sample — sensed path only."""
        th, gam, a_g = self.inertial.update(meas, invalid=self.guard.last_invalid)
        self._vertical_t_s = meas.t_s
        a_v = meas.alpha_rad
        if not self.vane_failed:
            if a_v == self._vane_last:
                self._vane_same_s += self.dt_s
                # a vane with noise never repeats its reading for long: stuck (or held by the guard)
                if self._vane_same_s >= VANE_STUCK_S and self.sensors.alpha_vane.noise_sd_deg > 0.0:
                    self.vane_failed = True
            else:
                self._vane_same_s = 0.0
                self._vane_last = a_v
        if self.vane_failed:  # what is left: the inertial α; the wind α is no longer known (gust feed-forward off)
            self.vane_failed_steps += 1
            return th, gam, a_g, self.alpha_wind0_rad
        a_w = self.wind.update(a_v, a_g, meas.q_radps, meas.speed_mps)
        return th, gam, a_g, a_w

    def telemetry(self, prefix: str) -> dict:
        """Counters for the law's telemetry: samples with a non-finite field (held by the
        guard) and, on sensed signals, whether the α vane is taken as failed (0/1)."""
        out = {f"{prefix}_invalid_samples": float(self.guard.invalid_total)}
        if self.sensed:
            out[f"{prefix}_vane_failed"] = 1.0 if self.vane_failed else 0.0
        return out
