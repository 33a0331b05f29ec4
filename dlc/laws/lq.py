"""LQ direct lift control (thesis §3.1, §4.1).

The law controls the short-period states plus pitch attitude,
x = [Δα, q, Δθ] (eq. 2.4), augmented with the integrators of the θ and γ
errors (eq. 4.1), with a continuous LQR gain ``[L  Li]`` (eq. 4.2, Riccati
from python-control). Two extensions of the thesis are included:

* reference feedforward (eq. 4.5–4.7): ū = −L (x + Rf r) − Li xi with
  r = [rα, 0, rθ], rα = rθ − rγ and Rf = a·diag(−1, 0, −1);
* anti-windup (eq. 4.8–4.9): the integrators integrate
  e + Kaw (ū − ū_sat), where ū_sat is the command after the rate limit and
  then the position limits of the actuators.

Deviations. Everything is about the state at engage (:meth:`LQLaw.reset`):
Δθ = θ − θ₀, the surfaces move about their positions at engage, and
Δα = α − ᾱ_trim where ᾱ_trim is the conventional law's α_trim
(``Measurement.alpha_trim_rad``) smoothed by a moving average of
``trim_alpha_window`` samples (thesis §4.4.1). The θ reference is θ₀ (DLC
holds the attitude); the γ reference comes from the stick
(:class:`dlc.pilot.stick.StickMapper`). The γ error uses the measured
flight-path angle (``Measurement.gamma_rad``, relative to the ground), so
in wind the law holds the path over the ground; the design model uses
γ = θ − α. At engage the integrators are initialised so that the command
equals the surface positions (bumpless engage).

The law never imports JSBSim: it is designed from a
:class:`dlc.linear_model.LinearModel` (in flight, from
:func:`dlc.linearize.linearize` of our aircraft).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dlc.laws.base import Commands, Measurement, PilotInput, SurfaceLimits, check_rate_hz, ground_alpha_rad
from dlc.laws.base import plausible
from dlc.laws.dlc_front import ENGAGE_TAU_S, DLCFrontEnd, check_sensor_config, is_sensed
from dlc.laws.monitor import ACTUATOR_TIME_CONSTANT_S
from dlc.laws.reference_model import GammaReferenceModel, check_omega, feedforward_gains, theta_assist, trajectory_surfaces
from dlc.laws.reserve import CanardReserve, CanardReserveConfig
from dlc.laws.trim_alpha import DEFAULT_WINDOW, check_window
from dlc.linear_model import LinearModel, pitch_model
from dlc.pilot.stick import StickConfig

#: state names of the design model (eq. 2.4)
STATES = ("alpha_rad", "q_radps", "theta_rad")
#: input names of the design model
INPUTS = ("canard_rad", "elevator_rad")
#: states of the linearisation the law set asks for (:mod:`dlc.laws.registry`): the design
#: model's plus the airspeed, whose column gives the airspeed-gust feed-forward of the sensed law
#: (``LQConfig.sensed_airspeed_gust_feedforward``; the design itself uses :data:`STATES` only)
MODEL_STATES = STATES + ("speed_mps",)


@dataclass(frozen=True)
class LQConfig:
    """Tuning of the LQ DLC law. Values chosen on the linear model with
    actuators (``dlc margins``) and checked on the nonlinear aircraft
    (``dlc steps``); see ``docs/lq.md`` for the trade-off.

    Attributes
    ----------
    q_alpha : Q weight on Δα [1/rad²]. Small: α is free to move (it is how
        DLC changes γ).
    q_q : Q weight on q [s²/rad²]. Damps the pitch rate.
    q_theta : Q weight on Δθ [1/rad²]. Large: holding θ is what produces DLC
        behaviour (thesis §4).
    q_i_theta : Q weight on the θ-error integrator [1/(rad² s²)].
    q_i_gamma : Q weight on the γ-error integrator [1/(rad² s²)]; with
        ``feedforward_a`` it sets the speed of the γ response.
    r_canard, r_elevator : R weights on the canard and elevator [1/rad²].
    feedforward_a : reference feedforward gain a of eq. 4.7, in [0, 1]
        (0 disables the feedforward).
    antiwindup : use the anti-windup feedback of eq. 4.9.
    kaw_per_s : anti-windup gain [1/s]. Kaw = kaw_per_s · Li⁻¹, so that the
        integrator feedback drives the commanded control towards the
        saturated one with the time constant 1/kaw_per_s
        (d/dt(−Li xi) = −kaw_per_s (ū − ū_sat) while saturated). The
        structure of Li⁻¹ decides how much a saturated canard bleeds iθ
        versus iγ (thesis §4.1.3 chooses those splits by hand).
    governor : limit the γ reference so the canard keeps ``canard_headroom_deg``
        to its limit (see :class:`LQLaw`). Our addition: the statically
        unstable airframe needs the canard for pitch balance; when the canard
        saturates the law loses θ and, for long, the aircraft (thesis §2.2:
        "the desired reference might not be possible to reach if Δθ = 0").
    canard_headroom_deg : canard margin kept by the governor [deg], [0, 20].
    governor_per_s : integral gain of the governor [1/s], (0, 100].
    gust_feedforward : gain k of the gust feedforward u_ff = −k·u_per_gamma·α_w,
        [0, 2] (1: the quasi-steady surface deflection that cancels the
        force and moment of the wind's angle of attack α_w = α − α_ground,
        see :func:`ground_alpha_rad`; 0 disables it). Our addition.
    alpha_over_ground : feed back Δα over the ground (α_ground) instead of the
        air-data α. The design model is inertial (γ = θ − α); fed the air-data
        α, the α column of L reads an up-gust as a γ loss and adds lift.
        Our addition; in still air α_w = 0 and nothing changes (so neither
        option changes the margins of the linear loop).
    gust_lag_s : first-order lag on the α_w of the feedforward [s], [0, 2]
        (0.05: stands in for the air-data filtering a real α_w estimate
        has; JSBSim's measurements are exact).
    gust_canard_headroom_deg : the feedforward is scaled down (both surfaces
        together) so that it never takes the canard command closer than this
        to a canard limit [deg], [0, 30]: the canard balances the unstable
        airframe, and a strong down-gust (moderate turbulence) otherwise
        drove it onto the +25° stop and the law lost the aircraft.
    rate_hz : update rate [Hz], must divide 120 (thesis: 120 Hz).
    trim_alpha_window : samples of the α_trim moving average (thesis 2000 =
        16.66 s at 120 Hz).
    stick : pilot stick mapping (delta / set-point mode).
    limits : the actuators' position and rate limits applied to the command.
    sensors : the :class:`dlc.sensors.SensorConfig` the law flies on (None: the
        truth; set by :func:`dlc.flight.build_laws` from the sensors flown). A set
        with errors switches on the law-side estimation of
        :class:`dlc.laws.dlc_front.DLCFrontEnd` (guard, engage filters, rate-aided
        θ̂/γ̂/α̂_ground, complementary wind α in place of ``gust_lag_s``) and the
        weights below; ``ideal`` (exact) changes nothing.
    sensed_q_alpha, sensed_q_q, sensed_q_theta, sensed_q_i_theta, sensed_q_i_gamma,
    sensed_r_canard, sensed_r_elevator : the weights used in place of ``q_alpha`` …
        ``r_elevator`` when the sensors have errors (and lags): a lower-bandwidth
        feedback (margin with the sensor lags in the loop, ``dlc margins --sensors
        typical``); the speed of the γ response then comes from the reference model
        below (docs/lq.md). ``sensed_q_i_gamma`` is large: ∫(γ_ref − γ) dt is the height
        error over the path divided by the speed, and the γ integrator is what returns it
        after a gust (integral action: the integrator comes back to its value before it),
        so its speed sets how much of the last seconds' gusts the touchdown point keeps.
    sensed_reference_order : order n of the reference model ωⁿ/(s + ω)ⁿ, 2 or 3.
    sensed_reference_theta_gain, sensed_reference_theta_washout_radps : kθ in [0, 1] and
        ω_w [rad/s] in [0.05, 20] of the trajectory's pitch part θr = kθ·Δγm·s/(s + ω_w)
        (:func:`dlc.laws.reference_model.theta_assist`): 0 in steady state (DLC), during the
        rise part of the Δγ comes from θ, so the trajectory needs less canard (the aft step is
        canard-limited). 0 = pure DLC trajectory.
    sensed_airspeed_gust_feedforward : on sensed signals, gain k_V in [0, 2] of the airspeed-gust
        feed-forward u_ff,V = −k_V·u_per_speed·ΔV_w (our addition, issue 14): ΔV_w is the wind's part
        of the airspeed (pitot airspeed minus the INS ground speed, complementary-filtered, change
        since engage, :class:`AirspeedGustEstimator`); u_per_speed = B_αq⁻¹ A_αq[:, V] is the
        quasi-steady surface deflection that cancels its lift and moment (the speed column of the
        longitudinal model, which eq. 2.4 holds constant). 0 = off; needs a design model with the
        ``speed_mps`` state (:data:`MODEL_STATES`), else it is 0.
    sensed_airspeed_gust_tau_s : time constant of the low-pass on the pitot − INS difference [s],
        (0, 2] (the pitot noise; the pitot's lag beyond the INS's is matched on the INS side).
    sensed_reserve_holds_integrators : on sensed signals the integrators (eq. 4.4) hold while the
        canard reserve (:mod:`dlc.laws.reserve`) holds the canard (conditional integration, our
        addition): the direct lift of the demand beyond the reserve is lost while the reserve moves its
        pitching moment to the elevator, so integrating the γ and θ errors then only winds up and
        pitches the aircraft for the missing lift (the canard-limited aft step). False: integrate.
    sensed_reference_omega_radps : ω [rad/s] of the flight-path reference model
        ω³/(s + ω)³ of the sensed law (:mod:`dlc.laws.reference_model`): the stick's
        Δγ goes through it, the model-inverse feedforward of its trajectory commands
        the surfaces, and the feedback acts on the deviation from the trajectory
        (a two-degree-of-freedom law; replaces the ``feedforward_a`` feedforward on
        that path). 0 or [0.2, 50]; 0 = off (the one-degree-of-freedom law with
        ``feedforward_a``).
    """

    q_alpha: float = 0.5
    q_q: float = 45.0
    q_theta: float = 240.0
    q_i_theta: float = 120.0
    q_i_gamma: float = 2500.0
    r_canard: float = 4.5
    r_elevator: float = 14.0
    feedforward_a: float = 0.7
    antiwindup: bool = True
    kaw_per_s: float = 10.0
    governor: bool = True
    canard_headroom_deg: float = 1.0
    governor_per_s: float = 10.0
    gust_feedforward: float = 1.0
    alpha_over_ground: bool = True
    gust_lag_s: float = 0.05
    gust_canard_headroom_deg: float = 8.0
    rate_hz: float = 120.0
    trim_alpha_window: int = DEFAULT_WINDOW
    stick: StickConfig = field(default_factory=StickConfig)
    limits: SurfaceLimits = field(default_factory=SurfaceLimits)
    sensors: object = None
    sensed_q_alpha: float = 0.5
    sensed_q_q: float = 800.0
    sensed_q_theta: float = 240.0
    sensed_q_i_theta: float = 1000.0
    sensed_q_i_gamma: float = 200000.0
    sensed_r_canard: float = 432.0
    sensed_r_elevator: float = 2688.0
    sensed_reference_omega_radps: float = 3.8
    sensed_reference_order: int = 3
    sensed_reference_theta_gain: float = 0.05
    sensed_reference_theta_washout_radps: float = 1.0
    sensed_airspeed_gust_feedforward: float = 1.0
    sensed_airspeed_gust_tau_s: float = 0.1
    sensed_reserve_holds_integrators: bool = True

    def __post_init__(self):
        for name in ("q_alpha", "q_q", "q_theta", "q_i_theta", "q_i_gamma"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0.0 <= v <= 1e8):
                raise ValueError(f"{name} must be a finite weight in [0, 1e8], got {v!r}")
        for name in ("r_canard", "r_elevator"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0.0 < v <= 1e8):
                raise ValueError(f"{name} must be a finite weight in (0, 1e8], got {v!r}")
        if not (isinstance(self.feedforward_a, (int, float)) and 0.0 <= self.feedforward_a <= 1.0):
            raise ValueError(f"feedforward_a must be in [0, 1], got {self.feedforward_a!r}")
        if not (isinstance(self.kaw_per_s, (int, float)) and 0.0 <= self.kaw_per_s <= 1000.0):
            raise ValueError(f"kaw_per_s must be in [0, 1000] 1/s, got {self.kaw_per_s!r}")
        if not (isinstance(self.canard_headroom_deg, (int, float)) and 0.0 <= self.canard_headroom_deg <= 20.0):
            raise ValueError(f"canard_headroom_deg must be in [0, 20] deg, got {self.canard_headroom_deg!r}")
        if not (isinstance(self.governor_per_s, (int, float)) and 0.0 < self.governor_per_s <= 100.0):
            raise ValueError(f"governor_per_s must be in (0, 100] 1/s, got {self.governor_per_s!r}")
        if not (isinstance(self.gust_feedforward, (int, float)) and 0.0 <= self.gust_feedforward <= 2.0):
            raise ValueError(f"gust_feedforward must be in [0, 2], got {self.gust_feedforward!r}")
        if not (isinstance(self.gust_lag_s, (int, float)) and 0.0 <= self.gust_lag_s <= 2.0):
            raise ValueError(f"gust_lag_s must be in [0, 2] s, got {self.gust_lag_s!r}")
        h = self.gust_canard_headroom_deg
        if not (isinstance(h, (int, float)) and 0.0 <= h <= 30.0):
            raise ValueError(f"gust_canard_headroom_deg must be in [0, 30] deg, got {h!r}")
        check_rate_hz(self.rate_hz)
        check_window(self.trim_alpha_window)
        check_sensor_config(self.sensors)
        for name in ("sensed_q_alpha", "sensed_q_q", "sensed_q_theta", "sensed_q_i_theta", "sensed_q_i_gamma"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0.0 <= v <= 1e8):
                raise ValueError(f"{name} must be a finite weight in [0, 1e8], got {v!r}")
        check_omega(self.sensed_reference_omega_radps, "sensed_reference_omega_radps")
        k = self.sensed_reference_theta_gain
        if not (isinstance(k, (int, float)) and math.isfinite(k) and 0.0 <= k <= 1.0):
            raise ValueError(f"sensed_reference_theta_gain must be in [0, 1], got {k!r}")
        k = self.sensed_reference_theta_washout_radps
        if not (isinstance(k, (int, float)) and math.isfinite(k) and 0.05 <= k <= 20.0):
            raise ValueError(f"sensed_reference_theta_washout_radps must be in [0.05, 20] rad/s, got {k!r}")
        k = self.sensed_airspeed_gust_feedforward
        if not (isinstance(k, (int, float)) and math.isfinite(k) and 0.0 <= k <= 2.0):
            raise ValueError(f"sensed_airspeed_gust_feedforward must be in [0, 2], got {k!r}")
        k = self.sensed_airspeed_gust_tau_s
        if not (isinstance(k, (int, float)) and math.isfinite(k) and 0.0 < k <= 2.0):
            raise ValueError(f"sensed_airspeed_gust_tau_s must be in (0, 2] s, got {k!r}")
        if not isinstance(self.sensed_reserve_holds_integrators, bool):
            raise ValueError("sensed_reserve_holds_integrators must be a bool, got "
                             f"{self.sensed_reserve_holds_integrators!r}")
        if self.sensed_reference_order not in (2, 3) or isinstance(self.sensed_reference_order, bool):
            raise ValueError(f"sensed_reference_order must be 2 or 3, got {self.sensed_reference_order!r}")
        for name in ("sensed_r_canard", "sensed_r_elevator"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0.0 < v <= 1e8):
                raise ValueError(f"{name} must be a finite weight in (0, 1e8], got {v!r}")
        if not isinstance(self.stick, StickConfig):
            raise ValueError(f"stick must be a StickConfig, got {type(self.stick).__name__}")
        if not isinstance(self.limits, SurfaceLimits):
            raise ValueError(f"limits must be a SurfaceLimits, got {type(self.limits).__name__}")


@dataclass(frozen=True)
class LQDesign:
    """Result of :func:`design_lq`.

    Attributes
    ----------
    L : state feedback [2×3] on [Δα, q, Δθ] (eq. 4.2)
    Li : integrator feedback [2×2] on [iθ, iγ] (eq. 4.2)
    Kaw : anti-windup gain [2×2] (eq. 4.9); zeros when anti-windup is off
    Rf : feedforward matrix [3×3] (eq. 4.7)
    A_aug, B_aug : the augmented design model (eq. 4.1)
    closed_loop_poles : eigenvalues of A_aug − B_aug [L Li] [1/s]
    u_per_gamma : steady-state [canard, elevator] change per rad of Δγ at
        constant θ (B_αq⁻¹ A_αq[:, α], from Δα = −Δγ, q = 0) [rad/rad]
    model : the 3-state design model
    config : the configuration used
    reference_ff : the model-inverse feedforward [2×3] on [Δγm, γ̇m, γ̈m] of the sensed
        law's reference model (:func:`dlc.laws.reference_model.feedforward_gains`), or
        None when the law has no reference model (exact signals, or
        ``sensed_reference_omega_radps = 0``)
    u_per_speed : quasi-steady [canard, elevator] per m/s of airspeed at constant α, q
        (B_αq⁻¹ A_αq[:, V] of the linearisation's speed column) [rad/(m/s)], for the sensed
        law's airspeed-gust feed-forward; None on exact signals, with the feed-forward off or
        without a ``speed_mps`` state in the model
    """

    L: np.ndarray
    Li: np.ndarray
    Kaw: np.ndarray
    Rf: np.ndarray
    A_aug: np.ndarray
    B_aug: np.ndarray
    closed_loop_poles: np.ndarray
    u_per_gamma: np.ndarray
    model: LinearModel
    config: LQConfig
    reference_ff: np.ndarray | None = None
    u_per_speed: np.ndarray | None = None

    @property
    def K(self) -> np.ndarray:
        """The full gain [L Li] [2×5]."""
        return np.hstack([self.L, self.Li])


def augment(model3: LinearModel) -> tuple[np.ndarray, np.ndarray]:
    """The augmented model of eq. 4.1: states [α, q, θ, iθ, iγ] with
    i̇θ = rθ − θ and i̇γ = rγ − γ = rγ − θ + α (references as exogenous inputs)."""
    A = np.zeros((5, 5))
    A[:3, :3] = model3.A
    A[3, 2] = -1.0  # i̇θ = −θ (+ rθ)
    A[4, 0] = 1.0  # i̇γ = α − θ (+ rγ), eq. 4.1 with γ = θ − α
    A[4, 2] = -1.0
    B = np.zeros((5, 2))
    B[:3] = model3.B
    return A, B


def design_lq(model: LinearModel, config: LQConfig | None = None) -> LQDesign:
    """Design the LQ DLC law (eq. 4.1–4.2, 4.7, 4.9) on ``model``.

    Parameters
    ----------
    model : continuous linear model with at least the states ``alpha_rad``,
        ``q_radps`` (``theta_rad`` optional) and the inputs ``canard_rad``,
        ``elevator_rad`` — in flight from :func:`dlc.linearize.linearize`.
    config : tuning; default :class:`LQConfig`.

    Raises
    ------
    ValueError
        Bad model or configuration, or a Riccati equation without a
        stabilising solution.
    """
    import control  # python-control; imported here to keep the law module light

    cfg = config if config is not None else LQConfig()
    if not isinstance(cfg, LQConfig):
        raise ValueError(f"config must be an LQConfig, got {type(cfg).__name__}")
    m3 = pitch_model(model)
    Aa, Ba = augment(m3)
    sensed = is_sensed(cfg.sensors)
    if sensed:  # a slower loop for the sensor lags (LQConfig.sensed_*)
        Q = np.diag([cfg.sensed_q_alpha, cfg.sensed_q_q, cfg.sensed_q_theta, cfg.sensed_q_i_theta,
                     cfg.sensed_q_i_gamma])
        R = np.diag([cfg.sensed_r_canard, cfg.sensed_r_elevator])
    else:
        Q = np.diag([cfg.q_alpha, cfg.q_q, cfg.q_theta, cfg.q_i_theta, cfg.q_i_gamma])
        R = np.diag([cfg.r_canard, cfg.r_elevator])
    try:
        K, _S, E = control.lqr(Aa, Ba, Q, R)  # CARE, eq. 3.2–3.4
    except Exception as exc:  # noqa: BLE001 - re-raised with context
        raise ValueError(f"LQR design failed for this model and weights: {exc}") from exc
    K = np.asarray(K, dtype=float)
    E = np.asarray(E)
    if not np.all(np.isfinite(K)) or np.max(E.real) >= 0:
        raise ValueError(f"LQR design is not stabilising (closed-loop poles {E})")
    L, Li = K[:, :3], K[:, 3:]
    if cfg.antiwindup and cfg.kaw_per_s > 0:
        Kaw = cfg.kaw_per_s * np.linalg.inv(Li)  # Li Kaw = kaw_per_s I (eq. 4.9, sign: command follows saturation)
    else:
        Kaw = np.zeros((2, 2))
    Rf = cfg.feedforward_a * np.diag([-1.0, 0.0, -1.0])  # eq. 4.7
    # steady state at constant θ: A_αq [Δα; 0] + B_αq u = 0 with Δα = −Δγ
    u_per_gamma = np.linalg.solve(m3.B[:2], m3.A[:2, 0])
    ff = None
    if sensed and cfg.sensed_reference_omega_radps > 0.0:  # two degrees of freedom (dlc.laws.reference_model)
        ff = feedforward_gains(m3, ACTUATOR_TIME_CONSTANT_S)
    u_per_speed = None
    if sensed and cfg.sensed_airspeed_gust_feedforward > 0.0 and "speed_mps" in model.state_names:
        # the speed column of the α̇ and q̇ rows (lift and moment ∝ V²), held constant by eq. 2.4:
        # B_αq u = −A_αq[:, V] ΔV cancels an airspeed change's force and moment (quasi-steady)
        names = model.state_names
        rows = [names.index("alpha_rad"), names.index("q_radps")]
        u_per_speed = np.linalg.solve(m3.B[:2], np.asarray(model.A, dtype=float)[rows, names.index("speed_mps")])
    return LQDesign(L, Li, Kaw, Rf, Aa, Ba, E, u_per_gamma, m3, cfg, ff, u_per_speed)


class AirspeedGustEstimator:
    """The wind's part of the airspeed from the pitot and the INS (complementary filter).

    ΔV_w = LP_τ(V_pitot − LAG(|V_g|)), |V_g| = √(V_h² + ḣ²) of the INS ground velocity (the
    aircraft's own speed changes, fast and clean); LAG matches the pitot's lag beyond the INS's,
    so the difference is the wind along the flight path (plus the pitot's noise, which the
    low-pass τ takes out). Our addition (issue 14; the LQ's counterpart of the MPC's speed model).

    Parameters
    ----------
    tau_s : low-pass time constant [s]
    dt_s : update interval [s]
    lag_s : the pitot's lag to match on the INS speed [s] (0 = none)
    """

    def __init__(self, tau_s: float, dt_s: float, lag_s: float = 0.0):
        from dlc.laws.estimation import _Lag, _Lowpass

        self._lp = _Lowpass(tau_s, dt_s)
        self._lag = _Lag(lag_s, dt_s)
        self._engage = _Lowpass(ENGAGE_TAU_S, dt_s)
        self.value_mps = math.nan
        self.engage_mps = math.nan

    def update(self, meas: Measurement) -> float:
        """One step; returns ΔV_w [m/s] (held when an input is not finite)."""
        vg = math.hypot(meas.ground_speed_mps, meas.vertical_speed_mps)
        if math.isfinite(vg) and math.isfinite(meas.speed_mps):
            self.value_mps = self._lp.update(meas.speed_mps - self._lag.update(vg))
            self.engage_mps = self._engage.update(self.value_mps)
        return self.value_mps


def saturate(u_cmd: np.ndarray, u_prev: np.ndarray, dt_s: float, limits: SurfaceLimits) -> np.ndarray:
    """Apply the rate limit (relative to the previous saturated command
    ``u_prev``, over ``dt_s``) and then the position limits to ``u_cmd`` [rad]."""
    du = limits.rate_radps * dt_s
    u = np.clip(u_cmd, u_prev - du, u_prev + du)
    return np.clip(u, limits.lower_rad, limits.upper_rad)


class LQLaw:
    """The LQ DLC law as a :class:`dlc.laws.base.Law`.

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
        self.front = DLCFrontEnd(self.config.stick, self.config.trim_alpha_window, self.config.limits, "LQ",
                                 sensors=self.config.sensors, dt_s=self.dt_s)
        self.stick, self.alpha_trim = self.front.stick, self.front.alpha_trim
        self.sensed = self.front.sensed
        #: seconds of samples the law wants through :meth:`observe` before engage (sensed)
        self.engage_history_s = self.front.engage_history_s
        self.invalid_count = 0
        self._engaged = False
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
        if getattr(self, "reference", None) is not None:
            self.reference.reset()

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
        if not all(math.isfinite(v) for v in (theta, gamma, a_gnd, meas.q_radps)):
            self.invalid_count += 1
            return self._commands()
        a_trim = self.alpha_trim.update(meas.alpha_trim_rad)  # holds on NaN
        self.gamma_ref_rad = self.stick.update(pilot.pitch_stick, self.dt_s)
        if self.reference is not None:
            # two degrees of freedom: the reference model's trajectory, governed after the model (the
            # governor then acts on the canard at once, through the feedforward's N_γ, as without a model)
            g = self.gamma_model = self.reference.update(self.gamma_ref_rad - self.gamma0_rad)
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
        u = self.reserve.apply(u)  # pitch balance first: canard demand beyond its reserve moved to the elevator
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


# ---------------------------------------------------------------------------
# law set "lq" (dlc.laws.registry): [LQLaw, AutoThrottle, LateralLaw]
# ---------------------------------------------------------------------------


def build_lq_laws(model: LinearModel, trim=None, config: LQConfig | None = None) -> list:
    """[LQLaw, AutoThrottle, LateralLaw], the LQ law designed from ``model`` (our
    linearisation at the trim, states :data:`STATES`, inputs :data:`INPUTS`; made
    by the caller, :func:`dlc.flight.build_laws`)."""
    cfg = config if config is not None else LQConfig()
    return [LQLaw(design_lq(model, cfg))] + _companions(cfg.sensors)


def _companions(sensors) -> list:
    """The auto-throttle and the lateral law of a DLC law set; on sensed signals behind a
    :class:`dlc.laws.estimation.GuardedLaw` (guard; the auto-throttle engages on the
    filtered airspeed and γ)."""
    from dlc.laws.autothrottle import AutoThrottle
    from dlc.laws.estimation import GuardedLaw
    from dlc.laws.lateral import LateralLaw

    if not is_sensed(sensors):
        return [AutoThrottle(), LateralLaw()]
    return [GuardedLaw(AutoThrottle(), ("speed_mps", "gamma_rad")), GuardedLaw(LateralLaw())]
