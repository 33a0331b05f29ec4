"""Estimation helpers for laws flying on sensed signals (issue 14). Pure Python,
no JSBSim: scalar updates at the law's rate, filters designed with ``scipy.signal``.

* :class:`WindAlphaEstimator` — complementary filter for the wind's angle of
  attack α_w = α_air − α_ground: the *difference* (vane α − inertial α) is
  low-passed, so the estimate of the air-data α, α̂ = α_ground + LP(α_vane − α_ground),
  takes its high frequencies from the inertial α (INS ground velocity and
  attitude, :func:`dlc.laws.base.ground_alpha_rad`) and its low frequencies from
  the vane.
* :class:`EngageReference` — running first-order filters of the engage
  references (γ, θ, airspeed) updated every step while a law is not engaged; a
  law engages on the filtered values, never on one raw sample.
* :class:`ValidityGuard` — a Measurement with a non-finite field gets the last
  valid value of that field (held) and the field is counted and reported, so a
  law's integrators never take a NaN.
* :func:`vane_alpha_at_cg` — removes the vane's lever-arm term q·l/V.
* :class:`RateAidedFilter`, :class:`InertialEstimator` — rate-aided θ̂ and ḣ̂, and
  :class:`BaroInertialFilter` (:func:`baro_inertial_design`) — the baro-inertial vertical
  channel: the INS vertical-speed drift estimated from the barometric altitude;
  :class:`RadarBaroInertialFilter` (:func:`radar_baro_inertial_gain`) — the same with the radar
  altimeter as a second height (terrain offset state, height-dependent noise, valid height) and
  the accelerometer's constant offset, the channel the laws fly.

Filter design
-------------
Both filters are the first-order low-pass H(s) = 1/(τ s + 1), discretised by
``scipy.signal.cont2discrete`` with the bilinear (Tustin) transform (no extra
sample of delay; unity DC gain):  y_k = −a₁ y_{k−1} + b₀ x_k + b₁ x_{k−1}.

Cut-off of the wind-α filter (default τ = 0.1 s, f_c = 1.6 Hz): the difference
vane − inertial carries (i) the wind α, whose part that matters to the aircraft
is below and around its short-period frequency (about 0.3–0.6 Hz on approach)
and (ii) the vane's white noise. A first-order filter passes a white
sequence of sd σ at sample rate f_s with sd ≈ σ·√(π f_c / f_s) (τ ≫ 1/f_s), so
with the ``typical`` vane (0.05°, 60 Hz) about 0.014°; the phase lag it adds to
the wind α at 3 rad/s is atan(3·0.1) ≈ 17°. A shorter τ lets more vane noise into
the gust feed-forward (surface chatter), a longer one lags the gust. The vane's
own lag can be matched (``vane_lag_s``: the inertial α passes the same first-order
lag, in the discretisation the sensor models use, before the difference), so that manoeuvres (α̇ ≠ 0 in still air) do not
appear as wind.
"""

from __future__ import annotations

import math
from functools import lru_cache
from dataclasses import fields as dc_fields
from operator import attrgetter

import numpy as np
from scipy import signal

from dlc.laws.base import Measurement


@lru_cache(maxsize=256)
def first_order_lowpass(tau_s: float, dt_s: float) -> tuple[float, float, float]:
    """(b₀, b₁, a₁) of the Tustin discretisation of 1/(τ s + 1) at step ``dt_s``
    (``scipy.signal.cont2discrete``); τ = 0 gives the identity (1, 0, 0)."""
    if not (isinstance(tau_s, (int, float)) and math.isfinite(tau_s) and tau_s >= 0.0):
        raise ValueError(f"tau_s must be a finite time constant >= 0 [s], got {tau_s!r}")
    if not (isinstance(dt_s, (int, float)) and math.isfinite(dt_s) and dt_s > 0.0):
        raise ValueError(f"dt_s must be a positive time step [s], got {dt_s!r}")
    if tau_s == 0.0:
        return 1.0, 0.0, 0.0
    num, den, _ = signal.cont2discrete(([1.0], [tau_s, 1.0]), dt_s, method="bilinear")
    b = np.ravel(num)
    return float(b[0]), float(b[1]), float(np.ravel(den)[1])


class _Lag:
    """First-order lag y ← y + a (x − y), a from the ZOH discretisation of
    1/(τ s + 1) (``scipy.signal.cont2discrete``), driven by the current sample:
    the form :mod:`dlc.sensors` uses for a unit's lag, so a matched lag matches."""

    __slots__ = ("a", "y")

    def __init__(self, tau_s: float, dt_s: float):
        first_order_lowpass(tau_s, dt_s)  # validates
        if tau_s == 0.0 or dt_s / tau_s > 700.0:
            self.a = 1.0
        else:
            _n, den, _ = signal.cont2discrete(([1.0], [tau_s, 1.0]), dt_s, method="zoh")
            self.a = 1.0 + float(np.ravel(den)[1])
        self.y = math.nan

    def update(self, x: float) -> float:
        y = self.y
        y = x if y != y else y + self.a * (x - y)
        self.y = y
        return y


class _Lowpass:
    """Scalar first-order low-pass (coefficients from :func:`first_order_lowpass`)."""

    __slots__ = ("b0", "b1", "a1", "x", "y")

    def __init__(self, tau_s: float, dt_s: float):
        self.b0, self.b1, self.a1 = first_order_lowpass(tau_s, dt_s)
        self.x = self.y = math.nan

    def reset(self, value: float) -> None:
        self.x = self.y = float(value)

    def update(self, x: float) -> float:
        if self.y != self.y:  # first sample: start in steady state
            self.x = self.y = x
            return x
        y = self.b0 * x + self.b1 * self.x - self.a1 * self.y
        self.x, self.y = x, y
        return y


@lru_cache(maxsize=256)
def butterworth2_lowpass(cutoff_hz: float, dt_s: float) -> tuple[tuple[float, float, float], tuple[float, float]]:
    """((b₀, b₁, b₂), (a₁, a₂)) of the Tustin discretisation (``scipy.signal.cont2discrete``)
    of the second-order Butterworth low-pass ω_c² / (s² + √2 ω_c s + ω_c²), ω_c = 2π ``cutoff_hz``
    (``scipy.signal.butter``, analog): unity DC gain, −40 dB/decade above the cut-off."""
    if not (isinstance(cutoff_hz, (int, float)) and math.isfinite(cutoff_hz) and cutoff_hz > 0.0):
        raise ValueError(f"cutoff_hz must be a positive frequency [Hz], got {cutoff_hz!r}")
    if not (isinstance(dt_s, (int, float)) and math.isfinite(dt_s) and dt_s > 0.0):
        raise ValueError(f"dt_s must be a positive time step [s], got {dt_s!r}")
    if cutoff_hz >= 0.5 / dt_s:
        raise ValueError(f"cutoff_hz must be below the Nyquist frequency {0.5 / dt_s:g} Hz, got {cutoff_hz!r}")
    b, a = signal.butter(2, 2.0 * math.pi * cutoff_hz, btype="low", analog=True)
    num, den, _ = signal.cont2discrete((b, a), dt_s, method="bilinear")
    num, den = np.ravel(num), np.ravel(den)
    return (float(num[0]), float(num[1]), float(num[2])), (float(den[1]), float(den[2]))


class Lowpass2:
    """Scalar second-order Butterworth low-pass (coefficients from :func:`butterworth2_lowpass`),
    direct form I; starts in steady state on its first input (or at :meth:`reset`)."""

    __slots__ = ("b", "a", "x1", "x2", "y1", "y2")

    def __init__(self, cutoff_hz: float, dt_s: float):
        self.b, self.a = butterworth2_lowpass(cutoff_hz, dt_s)
        self.x1 = self.x2 = self.y1 = self.y2 = math.nan

    def reset(self, value: float) -> None:
        self.x1 = self.x2 = self.y1 = self.y2 = float(value)

    def update(self, x: float) -> float:
        if self.y1 != self.y1:  # first sample: start in steady state
            self.reset(x)
            return x
        b0, b1, b2 = self.b
        a1, a2 = self.a
        y = b0 * x + b1 * self.x1 + b2 * self.x2 - a1 * self.y1 - a2 * self.y2
        self.x2, self.x1 = self.x1, x
        self.y2, self.y1 = self.y1, y
        return y


def vane_alpha_at_cg(alpha_vane_rad: float, q_radps: float, speed_mps: float, lever_arm_m: float) -> float:
    """The vane's α referred to the c.g.: α_vane + q·l/V (the vane, ``lever_arm_m``
    ahead of the c.g., sees α − q·l/V in a pitch rate q). NaN for V ≤ 1 m/s."""
    if not speed_mps > 1.0:
        return math.nan
    return alpha_vane_rad + q_radps * lever_arm_m / speed_mps


class WindAlphaEstimator:
    """Complementary filter of the wind's angle of attack.

    α_w = LP_τ(α_vane,cg − LAG_vane(α_inertial)), α̂_air = α_inertial + α_w.

    Parameters
    ----------
    tau_s : low-pass time constant [s] (default 0.1, see the module notes)
    dt_s : update interval [s] (the law's step)
    vane_lag_s : the vane's lag to match on the inertial α [s] (0 = none)
    lever_arm_m : vane station ahead of the c.g. [m] (0 = no correction); needs
        ``q_radps`` and ``speed_mps`` in :meth:`update`

    Attributes
    ----------
    alpha_wind_rad : the last wind-α estimate [rad] (0 before the first valid update)
    alpha_air_rad : the last complementary air-data α estimate [rad]
    invalid_count : updates skipped because an input was not finite
    """

    def __init__(self, tau_s: float = 0.1, dt_s: float = 1.0 / 120.0, vane_lag_s: float = 0.0,
                 lever_arm_m: float = 0.0):
        if not (isinstance(lever_arm_m, (int, float)) and math.isfinite(lever_arm_m)):
            raise ValueError(f"lever_arm_m must be a finite distance [m], got {lever_arm_m!r}")
        self.tau_s, self.dt_s, self.vane_lag_s, self.lever_arm_m = tau_s, dt_s, vane_lag_s, float(lever_arm_m)
        self._lp = _Lowpass(tau_s, dt_s)
        self._vane_lag = _Lag(vane_lag_s, dt_s)
        self.reset()

    def reset(self, alpha_wind_rad: float = 0.0) -> None:
        """Restart with the wind-α estimate ``alpha_wind_rad``; the inertial-α lag
        starts on its first input."""
        self._lp.reset(alpha_wind_rad)
        self._vane_lag.y = math.nan
        self.alpha_wind_rad = float(alpha_wind_rad)
        self.alpha_air_rad = math.nan
        self.invalid_count = 0

    def update(self, alpha_vane_rad: float, alpha_inertial_rad: float, q_radps: float = 0.0,
               speed_mps: float = math.nan) -> float:
        """One step; returns the wind-α estimate [rad] (held when an input is not finite)."""
        a_v = alpha_vane_rad
        if self.lever_arm_m != 0.0:
            a_v = vane_alpha_at_cg(alpha_vane_rad, q_radps, speed_mps, self.lever_arm_m)
        if not (math.isfinite(a_v) and math.isfinite(alpha_inertial_rad)):
            self.invalid_count += 1
            return self.alpha_wind_rad
        a_i = self._vane_lag.update(alpha_inertial_rad)
        self.alpha_wind_rad = self._lp.update(a_v - a_i)
        self.alpha_air_rad = alpha_inertial_rad + self.alpha_wind_rad
        return self.alpha_wind_rad


#: the references a DLC law captures at engage
ENGAGE_FIELDS = ("gamma_rad", "theta_rad", "speed_mps")


class EngageReference:
    """Running first-order filters of engage references, updated every step
    while the law is not engaged; :meth:`values` at engage.

    Parameters
    ----------
    tau_s : filter time constant [s] (default 0.5: a white sequence of sd σ at
        60 Hz comes out with sd ≈ σ·√(Δt_s/(2τ)) ≈ 0.13 σ; slow errors such as
        INS drift are not reduced)
    dt_s : update interval [s]
    names : Measurement fields to filter (not wrapped angles such as ψ)

    Attributes
    ----------
    n_samples : valid samples since :meth:`reset`
    """

    def __init__(self, tau_s: float = 0.5, dt_s: float = 1.0 / 120.0, names: tuple[str, ...] = ENGAGE_FIELDS):
        known = tuple(f.name for f in dc_fields(Measurement))
        for n in names:
            if n not in known or n in ("t_s", "weight_on_wheels"):
                raise ValueError(f"EngageReference field {n!r} unknown; allowed: Measurement float fields {known[1:-1]}")
        self.names = tuple(names)
        self.tau_s, self.dt_s = tau_s, dt_s
        self._get = attrgetter(*self.names)
        self._filters = [_Lowpass(tau_s, dt_s) for _ in self.names]
        self.n_samples = 0

    def reset(self) -> None:
        """Forget the history (the next sample starts the filters)."""
        for f in self._filters:
            f.x = f.y = math.nan
        self.n_samples = 0

    def update(self, meas: Measurement) -> None:
        """Feed one (sensed) sample; non-finite values are skipped per field."""
        vals = self._get(meas)
        if len(self.names) == 1:
            vals = (vals,)
        ok = False
        for f, v in zip(self._filters, vals):
            if math.isfinite(v):
                f.update(v)
                ok = True
        if ok:
            self.n_samples += 1

    @property
    def settled(self) -> bool:
        """True once the filters have run for 3 time constants (95 % of a step)."""
        return self.n_samples * self.dt_s >= 3.0 * self.tau_s

    def values(self) -> dict[str, float]:
        """The filtered references by field name (NaN for a field never valid)."""
        return {n: f.y for n, f in zip(self.names, self._filters)}

    def value(self, name: str) -> float:
        """One filtered reference."""
        return self._filters[self.names.index(name)].y


#: fields of a Measurement the guard checks (every float field)
GUARDED_FIELDS = tuple(f.name for f in dc_fields(Measurement) if f.name != "weight_on_wheels")
_SETTERS = tuple(Measurement.__dict__[n].__set__ for n in Measurement.__slots__)


class ValidityGuard:
    """Hold the last valid value of every non-finite field and count it.

    :meth:`check` returns ``(meas, invalid)``: ``meas`` itself when every field is
    finite (``invalid = ()``), else a copy with the held values and the names of
    the invalid fields. A field never valid since :meth:`reset` stays NaN (and is
    reported): a law must not engage on it.

    Attributes
    ----------
    counts : invalid samples per field since :meth:`reset`
    invalid_total : samples with at least one invalid field
    """

    def __init__(self):
        self._get = attrgetter(*GUARDED_FIELDS)
        self._index = {n: i for i, n in enumerate(Measurement.__slots__)}
        self.reset()

    def reset(self, meas: Measurement | None = None) -> None:
        """Forget the last valid values (or start from the finite fields of ``meas``)."""
        self._last = dict.fromkeys(GUARDED_FIELDS, math.nan)
        self.counts = dict.fromkeys(GUARDED_FIELDS, 0)
        self.invalid_total = 0
        self._last_tuple = None
        #: the fields held in the last :meth:`check`
        self.last_invalid: tuple[str, ...] = ()
        if meas is not None:
            self.check(meas)

    def check(self, meas: Measurement) -> tuple[Measurement, tuple[str, ...]]:
        """``(guarded measurement, names of the invalid fields)``."""
        vals = self._get(meas)
        s = sum(vals)
        if s - s == 0.0:  # every field finite (the sum of finite numbers can only overflow: slow path then)
            self._last_tuple = vals
            self.last_invalid = ()
            return meas, ()
        out = self._slow(meas, vals)
        self.last_invalid = out[1]
        return out

    def _slow(self, meas: Measurement, vals) -> tuple[Measurement, tuple[str, ...]]:
        last = self._last
        if self._last_tuple is not None:  # refresh the held values lazily
            last.update(zip(GUARDED_FIELDS, self._last_tuple))
            self._last_tuple = None
        out = [getattr(meas, n) for n in Measurement.__slots__]
        bad = []
        for n, v in zip(GUARDED_FIELDS, vals):
            if math.isfinite(v):
                last[n] = v
            else:
                bad.append(n)
                self.counts[n] += 1
                out[self._index[n]] = last[n]
        if not bad:
            return meas, ()
        self.invalid_total += 1
        o = object.__new__(Measurement)
        for setter, v in zip(_SETTERS, out):
            setter(o, v)
        return o, tuple(bad)


# ---------------------------------------------------------------------------
# rate-aided (complementary) Kalman filters of the INS signals the laws feed back
# ---------------------------------------------------------------------------

#: standard gravity [m/s²]
G0_MPS2 = 9.80665


@lru_cache(maxsize=256)
def rate_aided_gains(dt_s: float, rate_var: float, bias_rate_var: float, meas_var: float) -> tuple[float, float]:
    """Stationary Kalman gains (k_y, k_b) of the two-state filter

        y⁺ = y + Δt (u − b),  b⁺ = b + w_b,   z = y + v

    (``u`` a measured rate with white noise of variance ``rate_var`` per sample,
    ``b`` its slowly varying bias with increment variance ``bias_rate_var`` per
    sample, ``z`` the measured value with variance ``meas_var``) from the filter
    DARE (:func:`control.dlqe`). The filter is complementary: for a rate and a
    value that agree, its output is the value itself, without lag."""
    import control

    for name, v in (("dt_s", dt_s), ("rate_var", rate_var), ("bias_rate_var", bias_rate_var), ("meas_var", meas_var)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
            raise ValueError(f"{name} must be a positive finite number, got {v!r}")
    A = np.array([[1.0, -dt_s], [0.0, 1.0]])
    G = np.eye(2)
    C = np.array([[1.0, 0.0]])
    Qn = np.diag([rate_var * dt_s * dt_s, bias_rate_var])
    Rn = np.array([[meas_var]])
    M, _P, _E = control.dlqe(A, G, C, Qn, Rn)  # measurement-update gain (current-estimate form)
    M = np.asarray(M, dtype=float).ravel()
    return float(M[0]), float(M[1])


@lru_cache(maxsize=256)
def rate_aided_error_var(dt_s: float, rate_var: float, bias_rate_var: float, meas_var: float) -> float:
    """Stationary error variance of the value estimate of :func:`rate_aided_gains`' filter
    after the measurement update, (I − M C) P [0, 0] (``control.dlqe``'s P is the a-priori one)."""
    import control

    A = np.array([[1.0, -dt_s], [0.0, 1.0]])
    C = np.array([[1.0, 0.0]])
    Qn = np.diag([rate_var * dt_s * dt_s, bias_rate_var])
    M, P, _E = control.dlqe(A, np.eye(2), C, Qn, np.array([[meas_var]]))
    Pp = (np.eye(2) - np.asarray(M) @ C) @ np.asarray(P)
    return float(Pp[0, 0])


class RateAidedFilter:
    """One rate-aided filter: the value integrated from its rate, corrected by the
    measured value with the stationary Kalman gains of :func:`rate_aided_gains`.

    Use: ``update(rate, value) -> estimate`` once per law step (``rate`` in
    value-units per second). A non-finite rate or value: the estimate coasts on
    what is finite (a NaN value: integrate the rate; a NaN rate: take the value),
    counted in :attr:`invalid_count`."""

    __slots__ = ("dt_s", "k_y", "k_b", "y", "b", "invalid_count")

    def __init__(self, dt_s: float, rate_var: float, bias_rate_var: float, meas_var: float):
        self.dt_s = float(dt_s)
        self.k_y, self.k_b = rate_aided_gains(float(dt_s), float(rate_var), float(bias_rate_var), float(meas_var))
        self.reset(math.nan)

    def reset(self, value: float, bias: float = 0.0) -> None:
        self.y, self.b = float(value), float(bias)
        self.invalid_count = 0

    def update(self, rate: float, value: float) -> float:
        y = self.y
        if y != y:  # first sample
            if math.isfinite(value):
                self.y = float(value)
            return self.y
        if math.isfinite(rate):
            y = y + self.dt_s * (rate - self.b)
        else:
            self.invalid_count += 1
        if math.isfinite(value):
            e = value - y
            y = y + self.k_y * e
            self.b += self.k_b * e
        else:
            self.invalid_count += 1
        self.y = y
        return y


#: the states of :class:`BaroInertialFilter`
BARO_INERTIAL_STATES = ("h_m", "vs_mps", "accel_bias_mps2", "vs_drift_mps", "baro_lagged_m")


def stationary_update_gain(A, G, C, Qn, R, states, rows):
    """Stationary Kalman measurement-update gain of the sub-model that keeps ``states`` and the
    measurements ``rows`` (``control.dlqe`` on x⁺ = A x + G w, z = C x + v; var w = Qn, var v = R):
    returns (M, P⁺), M with a row per state of A (0 for the states left out: not corrected) and
    one column per measurement in ``rows``, P⁺ the a-posteriori covariance of ``states``."""
    import control

    As, Gs, Cs, Rs = A[np.ix_(states, states)], G[states], C[np.ix_(rows, states)], R[np.ix_(rows, rows)]
    _L, P, _E = control.dlqe(As, Gs, Cs, Qn, Rs)
    P = np.asarray(P, dtype=float)
    Ms = P @ Cs.T @ np.linalg.inv(Cs @ P @ Cs.T + Rs)
    M = np.zeros((A.shape[0], len(rows)))
    M[states] = Ms
    return M, (np.eye(len(states)) - Ms @ Cs) @ P


@lru_cache(maxsize=64)
def baro_inertial_design(dt_s: float, accel_var: float, accel_error_sd: float, accel_error_time_s: float,
                         vs_var: float, vs_drift_sd: float, vs_drift_time_s: float, baro_var: float,
                         baro_lag_s: float) -> dict:
    """Stationary Kalman design of the baro-inertial vertical channel (:class:`BaroInertialFilter`).

    The model, one law step Δt, state x = [h, ḣ, b, d, h_L]:

        h⁺   = h + Δt ḣ + ½Δt² (u − b + w_a)    (u: the vertical acceleration from n_z)
        ḣ⁺   = ḣ + Δt (u − b + w_a)
        b⁺   = φ_b b + w_b,  φ_b = e^(−Δt/τ_b)    (slow error of u: accelerometer bias and what
                                                  the n_z-only model misses, Gauss-Markov)
        d⁺   = φ_d d + w_d,  φ_d = e^(−Δt/τ_d)    (INS vertical-velocity drift, Gauss-Markov)
        h_L⁺ = h_L + a (h⁺ − h_L),  a = 1 − e^(−Δt/τ_L)   (the static system's lag, as in dlc.sensors)

    measured: z₁ = ḣ + d + v₁ (INS vertical speed), z₂ = h_L + v₂ (barometric altitude;
    its constant per-run bias is absorbed in ĥ and h_L alike and does not reach ḣ̂). This is
    the classical baro-inertial vertical channel (the inertial vertical speed damped by the
    barometric altitude: e.g. Kayton & Fried, *Avionics Navigation Systems*, 2nd ed., Wiley
    1997, ch. 7; Widnall & Sinha, "Optimizing the gains of the baro-inertial vertical channel",
    J. Guidance and Control 3(2), 1980) with the INS's own vertical-speed drift as a state, so
    that it is observable from the barometer; the acceleration error is a shaping filter
    (Gauss-Markov, e.g. Brown & Hwang, *Introduction to Random Signals and Applied Kalman
    Filtering*, ch. 4) so that u is trusted at high frequency and not at low frequency.

    Variances: ``accel_var`` of the white w_a [(m/s²)²], ``accel_error_sd`` [m/s²] and
    ``accel_error_time_s`` [s] of b, ``vs_var`` and ``baro_var`` per law step (the caller scales
    a unit's per-sample variance by the number of law steps it is held), ``vs_drift_sd`` [m/s]
    and ``vs_drift_time_s`` [s] of d, ``baro_lag_s`` [s].

    Returns a dict of read-only arrays: ``A`` (5×5), ``B`` (5, the input column), ``C`` (2×5),
    the measurement-update gains ``M_both`` (5×2, [INS, baro]), ``M_baro`` (5×1, the INS
    invalid), ``M_ins`` (5×1, the baro invalid: ḣ, b, d corrected, h and h_L only predicted),
    ``P`` (the stationary a-posteriori covariance of the full filter) and ``phi_b``, ``phi_d``,
    ``a``. Each gain is M = P⁻ Cᵀ (C P⁻ Cᵀ + R)⁻¹ from the a-priori covariance P⁻ of the
    filter DARE (``control.dlqe``); the update is x̂ ← x̂⁻ + M (z − C x̂⁻)."""
    for name, v in (("dt_s", dt_s), ("accel_var", accel_var), ("accel_error_sd", accel_error_sd),
                    ("accel_error_time_s", accel_error_time_s), ("vs_var", vs_var), ("vs_drift_sd", vs_drift_sd),
                    ("vs_drift_time_s", vs_drift_time_s), ("baro_var", baro_var)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
            raise ValueError(f"{name} must be a positive finite number, got {v!r}")
    if not (isinstance(baro_lag_s, (int, float)) and math.isfinite(baro_lag_s) and baro_lag_s >= 0.0):
        raise ValueError(f"baro_lag_s must be a finite time constant >= 0 [s], got {baro_lag_s!r}")
    dt = float(dt_s)
    a = 1.0 if baro_lag_s == 0.0 else _Lag(float(baro_lag_s), dt).a
    phi_b = math.exp(-dt / accel_error_time_s)
    phi_d = math.exp(-dt / vs_drift_time_s)
    h2 = 0.5 * dt * dt
    A = np.array([[1.0, dt, -h2, 0.0, 0.0],
                  [0.0, 1.0, -dt, 0.0, 0.0],
                  [0.0, 0.0, phi_b, 0.0, 0.0],
                  [0.0, 0.0, 0.0, phi_d, 0.0],
                  [a, a * dt, -a * h2, 0.0, 1.0 - a]])
    B = np.array([h2, dt, 0.0, 0.0, a * h2])
    G = np.column_stack([B, [0, 0, 1.0, 0, 0], [0, 0, 0, 1.0, 0]])
    Qn = np.diag([accel_var, accel_error_sd ** 2 * (1.0 - phi_b * phi_b), vs_drift_sd ** 2 * (1.0 - phi_d * phi_d)])
    C = np.array([[0.0, 1.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 0.0, 1.0]])
    R = np.diag([vs_var, baro_var])

    def gain(states, rows):
        return stationary_update_gain(A, G, C, Qn, R, states, rows)

    everything = [0, 1, 2, 3, 4]
    M_both, P_post = gain(everything, [0, 1])
    M_baro, _ = gain(everything, [1])  # the drift unobservable but stable: detectable
    M_ins, _ = gain([1, 2, 3], [0])  # the heights unobservable (not detectable): predicted only
    out = {"A": A, "B": B, "C": C, "M_both": M_both, "M_baro": M_baro, "M_ins": M_ins, "P": P_post,
           "phi_b": phi_b, "phi_d": phi_d, "a": a}
    for v in out.values():
        if isinstance(v, np.ndarray):
            v.setflags(write=False)
    return out


class _VerticalChannel:
    """What both vertical channels expose: the state ``x`` = [ĥ, ḣ̂, b̂, d̂, ĥ_L, …]."""

    x: list

    @property
    def vs_mps(self) -> float:
        """ḣ̂ [m/s]."""
        return self.x[1]

    @property
    def vs_drift_mps(self) -> float:
        """d̂, the INS vertical-speed drift estimate [m/s]."""
        return self.x[3]


class BaroInertialFilter(_VerticalChannel):
    """The vertical channel of an FCS: vertical speed from the accelerometer, the INS
    vertical speed and the barometric altitude (:func:`baro_inertial_design`).

    The INS vertical speed alone is rate-aided but carries its slow drift (Gauss-Markov,
    a minute): held as γ̂ = atan2(ḣ̂, V_g) it makes the true path drift. The barometric
    altitude makes the drift observable (a constant altitude bias does not bias a rate).
    The filter is complementary: on an acceleration, a vertical speed and a (lagged)
    altitude that agree, its ḣ̂ is the true vertical speed without lag.

    Use: ``reset(vs, h)`` with a first INS vertical speed and barometric altitude, then
    ``update(a_up, vs, h_baro) -> ḣ̂`` once per law step. A NaN ``vs`` or ``h_baro`` leaves
    its measurement out (the update with the other one's gain; both NaN: prediction only),
    a NaN ``a_up`` predicts without acceleration (ḣ̂ held); each counted in
    :attr:`invalid_count`.

    Attributes
    ----------
    x : the state [ĥ, ḣ̂, b̂, d̂, ĥ_L] (:data:`BARO_INERTIAL_STATES`); ĥ carries the baro bias
    vs_mps, vs_drift_mps : ḣ̂ and d̂ [m/s]
    vs_error_var : stationary a-posteriori variance of ḣ̂ [(m/s)²]
    n_updates : updates since :meth:`reset`
    """

    def __init__(self, dt_s: float, accel_var: float, accel_error_sd: float, accel_error_time_s: float, vs_var: float,
                 vs_drift_sd: float, vs_drift_time_s: float, baro_var: float, baro_lag_s: float):
        self.dt_s = float(dt_s)
        d = baro_inertial_design(float(dt_s), float(accel_var), float(accel_error_sd), float(accel_error_time_s),
                                 float(vs_var), float(vs_drift_sd), float(vs_drift_time_s), float(baro_var),
                                 float(baro_lag_s))
        self.design = d
        self._phi_b, self._phi_d, self._a = d["phi_b"], d["phi_d"], d["a"]
        self._m_both = tuple(tuple(float(v) for v in row) for row in d["M_both"])
        self._m_baro = tuple(float(v) for v in d["M_baro"][:, 0])
        self._m_ins = tuple(float(v) for v in d["M_ins"][:, 0])
        self.vs_error_var = float(d["P"][1, 1])
        self.reset(math.nan, math.nan)

    def reset(self, vs_mps: float, h_baro_m: float) -> None:
        """Start at ḣ̂ = ``vs_mps`` and ĥ = ĥ_L = ``h_baro_m`` (bias and drift estimates 0)."""
        self.x = [float(h_baro_m), float(vs_mps), 0.0, 0.0, float(h_baro_m)]
        self.invalid_count = 0
        self.n_updates = 0

    def update(self, a_up_mps2: float, vs_mps: float, h_baro_m: float) -> float:
        """One law step; returns ḣ̂ [m/s]."""
        h, v, b, d, hl = self.x
        if v != v or h != h:  # not started: start on the first finite pair
            if math.isfinite(vs_mps) and math.isfinite(h_baro_m):
                self.reset(vs_mps, h_baro_m)
            return self.x[1]
        dt = self.dt_s
        if math.isfinite(a_up_mps2):
            acc = a_up_mps2 - b
        else:
            acc = 0.0
            self.invalid_count += 1
        h = h + dt * v + 0.5 * dt * dt * acc
        v = v + dt * acc
        b = self._phi_b * b
        d = self._phi_d * d
        hl = hl + self._a * (h - hl)
        ok_v, ok_h = math.isfinite(vs_mps), math.isfinite(h_baro_m)
        x = [h, v, b, d, hl]
        if ok_v and ok_h:
            e1, e2 = vs_mps - (v + d), h_baro_m - hl
            x = [xi + m1 * e1 + m2 * e2 for xi, (m1, m2) in zip(x, self._m_both)]
        elif ok_h:
            e2 = h_baro_m - hl
            x = [xi + m * e2 for xi, m in zip(x, self._m_baro)]
            self.invalid_count += 1
        elif ok_v:
            e1 = vs_mps - (v + d)
            x = [xi + m * e1 for xi, m in zip(x, self._m_ins)]
            self.invalid_count += 1
        else:
            self.invalid_count += 1
        self.x = x
        self.n_updates += 1
        return x[1]


#: radar heights at which the vertical channel's gains are designed [m]: h_k = 2 (2^k − 1), k = 0 … 11
RADAR_HEIGHT_GRID_M = tuple(2.0 * (2.0 ** k - 1.0) for k in range(12))
_N_RADAR_GRID = len(RADAR_HEIGHT_GRID_M)
#: ground speeds at which the terrain walk's variance is designed [m/s] (steps of 10 m/s)
TERRAIN_SPEED_STEP_MPS = 10.0


@lru_cache(maxsize=1024)
def radar_baro_inertial_gain(base: tuple, radar: tuple, rows: tuple[int, ...], height_m: float,
                             ground_speed_mps: float) -> tuple:
    """``(M, A, B, vs_var)``: the stationary Kalman gain M (8 × len(rows), nested tuples; the update
    x̂ ← x̂⁻ + M (z − C x̂⁻), M = P⁻Cᵀ(CP⁻Cᵀ + R)⁻¹ from the a-priori covariance of ``control.dlqe``)
    of :class:`RadarBaroInertialFilter`'s model (A 8 × 8, input column B) for the measurements
    ``rows`` (0 INS vertical speed, 1 barometric altitude, 2 radar height) with the radar's variance
    at ``height_m`` and the terrain walk at ``ground_speed_mps``; ``vs_var`` the a-posteriori
    variance of ḣ̂.

    ``base`` = the arguments of :func:`baro_inertial_design`; ``radar`` = (noise variance at h = 0,
    noise fraction of h, hold count, lag [s], terrain variance per metre [m²/m], accelerometer-offset
    sd [m/s²], its time constant [s]). States a measurement set cannot see and that are not stable are
    left out of the design (not corrected): without the barometer the offset o (held), without a
    radar o and r_L, with the INS alone also h and h_L (as :func:`baro_inertial_design`'s ``M_ins``)."""
    d = baro_inertial_design(*base)
    dt = base[0]
    n0, frac, hold, lag_s, q_t, beta_sd, beta_t = radar
    a_r = 1.0 if lag_s == 0.0 else _Lag(float(lag_s), dt).a
    h2 = 0.5 * dt * dt
    A = np.zeros((8, 8))
    A[:5, :5] = d["A"]
    A[5, 5] = 1.0
    A[6] = a_r * np.array([1.0, dt, -h2, 0.0, 0.0, -1.0, 0.0, -h2])
    A[6, 6] += 1.0 - a_r
    A[:5, 7] = d["A"][:, 2]  # the constant offset β of u enters as b does
    phi_beta = math.exp(-dt / beta_t)
    A[2, 7], A[7, 7] = 0.0, phi_beta
    Bu = np.zeros(8)
    Bu[:5] = d["B"]
    Bu[6] = a_r * h2
    e = np.eye(8)
    g_o = e[5] - a_r * e[6]
    G = np.column_stack([Bu, e[2], e[3], g_o, e[7]])
    accel_var, accel_error_sd, vs_drift_sd = base[1], base[2], base[5]
    Qn = np.diag([accel_var, accel_error_sd ** 2 * (1.0 - d["phi_b"] ** 2), vs_drift_sd ** 2 * (1.0 - d["phi_d"] ** 2),
                  q_t * ground_speed_mps * dt, beta_sd ** 2 * (1.0 - phi_beta ** 2)])
    C = np.zeros((3, 8))
    C[0, 1] = C[0, 3] = 1.0
    C[1, 4] = 1.0
    C[2, 6] = 1.0
    R = np.diag([base[4], base[7], (n0 + frac * frac * height_m * height_m) * hold])
    rows = tuple(rows)
    if 2 in rows:
        states = list(range(8)) if 1 in rows else [0, 1, 2, 3, 4, 6, 7]
    else:
        states = [0, 1, 2, 3, 4, 7] if 1 in rows else [1, 2, 3, 7]
    M, P_post = stationary_update_gain(A, G, C, Qn, R, states, rows)
    return tuple(tuple(float(v) for v in row) for row in M), tuple(tuple(float(v) for v in row) for row in A), \
        tuple(float(v) for v in Bu), float(P_post[states.index(1), states.index(1)])


#: the measurement rows valid, by ok_ins + 2 ok_baro + 4 ok_radar
_ROWS = tuple(tuple(j for j in range(3) if (i >> j) & 1) for i in range(8))

#: state of :class:`RadarBaroInertialFilter`: the baro-inertial states, the radar offset, the lagged
#: radar height and the acceleration's constant offset
RADAR_BARO_INERTIAL_STATES = BARO_INERTIAL_STATES + ("radar_offset_m", "radar_lagged_m", "accel_offset_mps2")


def _gain_key(rows: tuple, radar: bool, height_m: float, ground_speed_mps: float) -> tuple:
    """The schedule of :meth:`RadarBaroInertialFilter.gain`: (rows, grid index of the nearest
    :data:`RADAR_HEIGHT_GRID_M` height, ground speed in :data:`TERRAIN_SPEED_STEP_MPS` steps), the
    height and speed only with the radar among the measurements (else 0, 80 m/s)."""
    if not radar:
        return rows, 0, 80.0
    k = min(_N_RADAR_GRID - 1, max(0, round(math.log2(1.0 + max(height_m, 0.0) / 2.0))))
    vg = (max(1.0, round(ground_speed_mps / TERRAIN_SPEED_STEP_MPS)) * TERRAIN_SPEED_STEP_MPS
          if math.isfinite(ground_speed_mps) else 80.0)
    return rows, k, vg


class RadarBaroInertialFilter(_VerticalChannel):
    """The baro-inertial vertical channel (:class:`BaroInertialFilter`) with the radar
    altimeter as a second height measurement near the ground and a constant offset of the
    vertical acceleration (the accelerometer's bias).

    Three states are added to [h, ḣ, b, d, h_L] (:func:`baro_inertial_design`, whose model and
    variances it keeps):

        o⁺   = o + w_o,  var(w_o) = q_t V_g Δt      (offset between the barometric height h and
                                                   the radar's height above the terrain: the
                                                   terrain's elevation, the baro bias and the
                                                   radar's bias; the terrain a random walk along
                                                   the track, q_t [m²/m])
        r_L⁺ = r_L + a_r (h⁺ − o⁺ − r_L)            (the radar's lag, as in dlc.sensors)
        β⁺   = φ_β β + w_β                         (u's constant part, Gauss-Markov with the n_z
                                                   bias sd and a long time constant; enters h and ḣ
                                                   as b does)

    measured z₃ = r_L + v₃ (the radar height), var(v₃) = (n₀² + (p·h)² + q²/12) × the law steps a
    sample is held, the radar's noise at the height. The gains are stationary Kalman gains
    (:func:`radar_baro_inertial_gain`, ``control.dlqe``) scheduled on the predicted radar height
    (:data:`RADAR_HEIGHT_GRID_M`, nearest in log(1 + h/2)), the ground speed (steps of
    :data:`TERRAIN_SPEED_STEP_MPS`) and the measurements valid this step. The radar is used only
    while its reading is finite and below ``radar_max_height_m``; on its first sample (and after
    a gap of :attr:`RADAR_RESTART_S`) the offset starts at ĥ − z₃.

    Use: ``reset(vs, h_baro)``, then ``update(a_up, vs, h_baro, h_radar, ground_speed) -> ḣ̂``
    once per law step (a NaN INS ḣ, baro or n_z: left out and counted in :attr:`invalid_count`;
    a radar above its valid height is not counted).

    Attributes
    ----------
    x : the state (:data:`RADAR_BARO_INERTIAL_STATES`)
    vs_mps, vs_drift_mps, radar_offset_m : ḣ̂, d̂, ô
    vs_error_var : stationary a-posteriori variance of ḣ̂ without the radar [(m/s)²]
    radar_updates : law steps with a radar update since :meth:`reset`
    design : the baro-inertial design (:func:`baro_inertial_design`)
    """

    #: a radar valid again after this gap restarts its offset [s]
    RADAR_RESTART_S = 5.0

    def __init__(self, dt_s: float, accel_var: float, accel_error_sd: float, accel_error_time_s: float, vs_var: float,
                 vs_drift_sd: float, vs_drift_time_s: float, baro_var: float, baro_lag_s: float,
                 radar_noise_var: float, radar_noise_frac: float, radar_hold: float, radar_lag_s: float,
                 radar_max_height_m: float, terrain_var_per_m: float, accel_offset_sd: float = 1e-6,
                 accel_offset_time_s: float = 600.0):
        for name, v in (("radar_noise_var", radar_noise_var), ("radar_hold", radar_hold),
                        ("radar_max_height_m", radar_max_height_m), ("terrain_var_per_m", terrain_var_per_m),
                        ("accel_offset_sd", accel_offset_sd), ("accel_offset_time_s", accel_offset_time_s)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise ValueError(f"{name} must be a positive finite number, got {v!r}")
        for name, v in (("radar_noise_frac", radar_noise_frac), ("radar_lag_s", radar_lag_s)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        self.dt_s = float(dt_s)
        self._base = (float(dt_s), float(accel_var), float(accel_error_sd), float(accel_error_time_s), float(vs_var),
                      float(vs_drift_sd), float(vs_drift_time_s), float(baro_var), float(baro_lag_s))
        self.design = baro_inertial_design(*self._base)
        self._radar = (float(radar_noise_var), float(radar_noise_frac), float(radar_hold), float(radar_lag_s),
                       float(terrain_var_per_m), float(accel_offset_sd), float(accel_offset_time_s))
        self.radar_max_height_m = float(radar_max_height_m)
        _m, _A, _B, var = radar_baro_inertial_gain(self._base, self._radar, (0, 1), 0.0, 80.0)
        d = self.design
        self._phi_b, self._phi_d, self._a = d["phi_b"], d["phi_d"], d["a"]
        self._a_r = 1.0 if radar_lag_s == 0.0 else _Lag(float(radar_lag_s), self.dt_s).a
        self._phi_beta = math.exp(-self.dt_s / float(accel_offset_time_s))
        self._gains: dict = {}
        self.vs_error_var = var
        self.reset(math.nan, math.nan)

    def reset(self, vs_mps: float, h_baro_m: float) -> None:
        """Start at ḣ̂ = ``vs_mps``, ĥ = ĥ_L = ``h_baro_m``; the radar offset unknown until the
        first radar sample."""
        self.x = [float(h_baro_m), float(vs_mps), 0.0, 0.0, float(h_baro_m), 0.0, 0.0, 0.0]
        self._radar_started = False
        self._radar_gap_s = 0.0
        self.invalid_count = 0
        self.n_updates = 0
        self.radar_updates = 0

    @property
    def radar_offset_m(self) -> float:
        return self.x[5] if self._radar_started else math.nan

    def gain(self, rows: tuple[int, ...], height_m: float, ground_speed_mps: float):
        """The scheduled stationary gain (:func:`radar_baro_inertial_gain`) for these measurements."""
        key = _gain_key(rows, 2 in rows, height_m, ground_speed_mps)
        k, vg = key[1], key[2]
        m = self._gains.get(key)
        if m is None:  # as 8 rows of (INS, baro, radar) gains, 0 for a measurement not in ``rows``
            g = radar_baro_inertial_gain(self._base, self._radar, rows, RADAR_HEIGHT_GRID_M[k], vg)[0]
            m = tuple(tuple(row[rows.index(j)] if j in rows else 0.0 for j in range(3)) for row in g)
            self._gains[key] = m
        return m

    def update(self, a_up_mps2: float, vs_mps: float, h_baro_m: float, h_radar_m: float = math.nan,
               ground_speed_mps: float = math.nan) -> float:
        """One law step; returns ḣ̂ [m/s]."""
        # written out on the eight states (issue 10): the same operations in the same order as the
        # list form x⁺ = [x_i + m_i0 e0 + m_i1 e1 + m_i2 e2] (tests/estimation_test.py keeps it)
        h, v, b, d, hl, o, rl, beta = self.x
        if v != v or h != h:  # not started: start on the first finite pair
            if math.isfinite(vs_mps) and math.isfinite(h_baro_m):
                self.reset(vs_mps, h_baro_m)
            return self.x[1]
        if math.isfinite(a_up_mps2):
            u = a_up_mps2
        else:  # predict without acceleration: ḣ̂ held (as BaroInertialFilter)
            u = b + beta
            self.invalid_count += 1
        dt = self.dt_s
        acc = u - b - beta
        h = h + dt * v + 0.5 * dt * dt * acc
        v = v + dt * acc
        b = self._phi_b * b
        d = self._phi_d * d
        hl = hl + self._a * (h - hl)
        rl = rl + self._a_r * (h - o - rl)
        beta = self._phi_beta * beta
        ok_v, ok_h = math.isfinite(vs_mps), math.isfinite(h_baro_m)
        ok_r = math.isfinite(h_radar_m) and h_radar_m <= self.radar_max_height_m
        if not ok_v:
            self.invalid_count += 1
        if not ok_h:
            self.invalid_count += 1
        if ok_r:
            if not self._radar_started or self._radar_gap_s > self.RADAR_RESTART_S:
                o, rl = h - h_radar_m, h_radar_m  # the offset from this sample (the radar's lag settled)
                self._radar_started = True
            self._radar_gap_s = 0.0
            self.radar_updates += 1
        else:
            self._radar_gap_s += self.dt_s
        rows = _ROWS[ok_v + 2 * ok_h + 4 * ok_r]
        if rows:
            e0 = vs_mps - v - d if ok_v else 0.0
            e1 = h_baro_m - hl if ok_h else 0.0
            e2 = h_radar_m - rl if ok_r else 0.0
            M = self._gains.get(_gain_key(rows, ok_r, rl, ground_speed_mps))
            if M is None:
                M = self.gain(rows, rl if ok_r else 0.0, ground_speed_mps)
            g0, g1, g2, g3, g4, g5, g6, g7 = M
            h = h + g0[0] * e0 + g0[1] * e1 + g0[2] * e2
            v = v + g1[0] * e0 + g1[1] * e1 + g1[2] * e2
            b = b + g2[0] * e0 + g2[1] * e1 + g2[2] * e2
            d = d + g3[0] * e0 + g3[1] * e1 + g3[2] * e2
            hl = hl + g4[0] * e0 + g4[1] * e1 + g4[2] * e2
            o = o + g5[0] * e0 + g5[1] * e1 + g5[2] * e2
            rl = rl + g6[0] * e0 + g6[1] * e1 + g6[2] * e2
            beta = beta + g7[0] * e0 + g7[1] * e1 + g7[2] * e2
        self.x = [h, v, b, d, hl, o, rl, beta]
        self.n_updates += 1
        return v


def ground_alpha_from(theta_rad: float, phi_rad: float, psi_rad: float, track_rad: float,
                      ground_speed_mps: float, vertical_speed_mps: float) -> float:
    """:func:`dlc.laws.base.ground_alpha_rad` from its six inputs (the law's filtered θ
    and vertical speed in place of the raw ones)."""
    vh = ground_speed_mps
    vn, ve, vd = vh * math.cos(track_rad), vh * math.sin(track_rad), -vertical_speed_mps
    cph, sph = math.cos(phi_rad), math.sin(phi_rad)
    cth, sth = math.cos(theta_rad), math.sin(theta_rad)
    cps, sps = math.cos(psi_rad), math.sin(psi_rad)
    u_b = cth * cps * vn + cth * sps * ve - sth * vd
    w_b = (cph * sth * cps + sph * sps) * vn + (cph * sth * sps - sph * cps) * ve + cph * cth * vd
    if not (math.isfinite(u_b) and math.isfinite(w_b)) or u_b <= 0.0:
        return math.nan
    return math.atan2(w_b, u_b)


class InertialEstimator:
    """The flight-path signals a DLC law feeds back, from the sensed INS, filtered
    without lag by rate aiding (issue 14, noise-aware design):

    * θ̂: θ integrated from the gyros (θ̇ = q cos φ − r sin φ), corrected by the INS θ;
    * ḣ̂: the vertical speed integrated from the accelerometer's normal load factor,
      ḧ ≈ g cos θ (n_z cos φ − cos θ) (the body-axis specific force along x taken at
      its steady value g sin θ, no axial accelerometer in the model), corrected by
      the INS vertical speed and, with ``vertical`` (a :class:`BaroInertialFilter`), by
      the barometric altitude, which removes the INS vertical-speed drift; without it a
      two-state rate-aided filter whose bias state absorbs the approximation's and the
      accelerometer's slow errors;
    * γ̂ = atan2(ḣ̂, V_g) and α̂_ground (:func:`ground_alpha_from` with θ̂, ḣ̂).

    Gains: stationary Kalman filters (:func:`rate_aided_gains`, :func:`baro_inertial_design`,
    ``control.dlqe``) from the sensor set's noise (:func:`dlc.sensors.channel_specs`: the
    white variance of the rate and of the value per sample) and a bias random walk. The
    laws use these in place of the raw θ, γ and α_ground.

    Parameters
    ----------
    dt_s : the law's step [s]
    theta_var, q_var : white variance per sample of θ [rad²] and q [(rad/s)²]
    vs_var : of the vertical speed [(m/s)²]; nz_var : of n_z [g²]
    accel_model_sd_mps2 : white process noise of the vertical-acceleration model [m/s²]
        (what the n_z-only model misses: thrust and drag changes, ...)
    bias_sd_per_s : random-walk rate of the bias states, [rad/s per √s] and [m/s² per √s]
    vertical : the baro-inertial vertical channel (None: the INS vertical speed only)
    """

    def __init__(self, dt_s: float, theta_var: float, q_var: float, vs_var: float, nz_var: float,
                 accel_model_sd_mps2: float = 0.05, gyro_bias_walk: float = 1e-5, accel_bias_walk: float = 1e-3,
                 vertical: BaroInertialFilter | RadarBaroInertialFilter | None = None):
        self.dt_s = float(dt_s)
        th_args = (float(dt_s), float(q_var), float(gyro_bias_walk ** 2 * dt_s), float(theta_var))
        vs_args = (float(dt_s), float(nz_var * G0_MPS2 * G0_MPS2 + accel_model_sd_mps2 ** 2), float(accel_bias_walk ** 2 * dt_s),
                   float(vs_var))
        self.theta = RateAidedFilter(*th_args)
        self.vertical = vertical
        self._radar = isinstance(vertical, RadarBaroInertialFilter)
        #: the two-state vertical filter (None with a baro-inertial ``vertical`` channel, which replaces it)
        self.vs = RateAidedFilter(*vs_args) if vertical is None else None
        #: stationary error variances of θ̂ [rad²] and ḣ̂ [(m/s)²] (for a Kalman filter downstream)
        self.theta_error_var = rate_aided_error_var(*th_args)
        self.vs_error_var = rate_aided_error_var(*vs_args) if vertical is None else vertical.vs_error_var
        self.theta_rad = self.vs_mps = self.gamma_rad = self.alpha_ground_rad = math.nan

    def reset(self, meas: Measurement, keep_vertical: bool = False) -> None:
        """Restart at ``meas``; ``keep_vertical``: a baro-inertial channel that has been
        running (:meth:`update` before engage) keeps its state (its drift estimate)."""
        self.theta.reset(meas.theta_rad)
        if self.vertical is None:
            self.vs.reset(meas.vertical_speed_mps)
        elif not (keep_vertical and self.vertical.n_updates > 0 and math.isfinite(self.vertical.vs_mps)):
            self.vertical.reset(meas.vertical_speed_mps, meas.altitude_m)
        self.update(meas, predict=False)

    def update(self, meas: Measurement, predict: bool = True,
               invalid: tuple[str, ...] = ()) -> tuple[float, float, float]:
        """``(θ̂, γ̂, α̂_ground)`` [rad] after this sample. ``invalid``: fields the validity
        guard held this sample (a held barometric altitude or INS vertical speed is left
        out of the vertical channel's update, not taken as a constant)."""
        phi, q, r = meas.phi_rad, meas.q_radps, meas.r_radps
        th = self.theta.y
        if predict:
            cphi = math.cos(phi) if math.isfinite(phi) else 1.0
            sphi = math.sin(phi) if math.isfinite(phi) else 0.0
            th_rate = q * cphi - (r * sphi if math.isfinite(r) else 0.0)
            th = self.theta.update(th_rate, meas.theta_rad)
            c = math.cos(th)
            a_up = G0_MPS2 * c * (meas.nz_g * cphi - c)
            if self.vertical is None:
                vs = self.vs.update(a_up, meas.vertical_speed_mps)
            else:
                vs_in, h_in = meas.vertical_speed_mps, meas.altitude_m
                if invalid:
                    if "vertical_speed_mps" in invalid:
                        vs_in = math.nan
                    if "altitude_m" in invalid:
                        h_in = math.nan
                    if "nz_g" in invalid:
                        a_up = math.nan
                if self._radar:
                    r_in = math.nan if "altitude_agl_m" in invalid else meas.altitude_agl_m
                    vs = self.vertical.update(a_up, vs_in, h_in, r_in, meas.ground_speed_mps)
                else:
                    vs = self.vertical.update(a_up, vs_in, h_in)
        else:
            vs = self.vs.y if self.vertical is None else self.vertical.vs_mps
        gs = meas.ground_speed_mps
        self.theta_rad, self.vs_mps = th, vs
        self.gamma_rad = math.atan2(vs, gs) if gs > 0.1 else meas.gamma_rad
        self.alpha_ground_rad = ground_alpha_from(th, phi, meas.psi_rad, meas.track_rad, gs, vs)
        return self.theta_rad, self.gamma_rad, self.alpha_ground_rad


class GuardedLaw:
    """Any law behind a :class:`ValidityGuard` and, optionally, engage filters
    (:class:`EngageReference` on ``engage_fields``): the auto-throttle and the
    lateral law of the DLC law sets on sensed signals. Attributes not found here
    are the wrapped law's.

    Parameters
    ----------
    law : the law (``name``, ``rate_hz``, ``reset``, ``update``, optional ``telemetry``)
    engage_fields : Measurement fields the law captures at engage (not wrapped angles)
    tau_s : engage-filter time constant [s]
    """

    def __init__(self, law, engage_fields: tuple[str, ...] = (), tau_s: float = 0.5):
        self.law = law
        self.name = law.name
        self.rate_hz = law.rate_hz
        self.guard = ValidityGuard()
        self._ref = EngageReference(tau_s, 1.0 / 120.0, tuple(engage_fields)) if engage_fields else None
        self.engage_history_s = 3.0 * tau_s if engage_fields else 0.0

    def __getattr__(self, item):  # only called for attributes not set here
        return getattr(self.__dict__["law"], item)

    def observe(self, meas: Measurement) -> None:
        m, _bad = self.guard.check(meas)
        if self._ref is not None:
            self._ref.update(m)

    def reset(self, meas: Measurement) -> None:
        m, _bad = self.guard.check(meas)
        if self._ref is not None and self._ref.n_samples:
            vals = {k: v for k, v in self._ref.values().items() if math.isfinite(v)}
            if vals:
                from dataclasses import replace

                m = replace(m, **vals)
        self.law.reset(m)

    def update(self, meas: Measurement, pilot):
        m, _bad = self.guard.check(meas)
        return self.law.update(m, pilot)

    def telemetry(self) -> dict:
        tel = getattr(self.law, "telemetry", None)
        out = dict(tel()) if tel is not None else {}
        out[f"{self.name}_invalid_samples"] = float(self.guard.invalid_total)
        return out
