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
from dlc.laws.base import plausible, slots_constructor
from dlc.laws.dlc_front import ENGAGE_TAU_S, WIND_TAU_S, DLCFrontEnd, check_sensor_config, is_sensed
from dlc.laws.monitor import ACTUATOR_TIME_CONSTANT_S
from dlc.laws.nz_wind import NzWindAlpha, nz_alpha_coefficients
from dlc.laws.reference_model import GammaReferenceModel, check_omega, feedforward_gains, theta_assist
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
    sensed_nz_wind : on sensed signals, add the high-frequency wind α the normal accelerometer sees
        to the vane's in the gust feed-forward (complementary, crossover ``sensed_nz_wind_tau_s``:
        :class:`dlc.laws.nz_wind.NzWindAlpha`, the MPC's ``nz_wind``; our addition, issue 14): a
        gust's lift is in n_z at once, so the feed-forward cancels it before it moves the path.
        Outside the feedback loop (margins unchanged). False: the vane − inertial wind α alone.
    sensed_nz_wind_tau_s : with ``sensed_nz_wind``, the time constant of the vane's wind-α low-pass
        [s], [0.02, 2] (the crossover to the accelerometer; without it the front end's
        :data:`dlc.laws.dlc_front.WIND_TAU_S`)
    sensed_nz_wind_lag_s : first-order smoothing of the accelerometer path [s], [0, 0.5] (0 = none)
    sensed_gust_lead_s, sensed_gust_lead_lag_s : on sensed signals, a lead-lag (1 + T s)/(1 + T_f s)
        on the wind α of the gust feed-forward, T in [0, 0.2] s (0 = off), T_f in [0.005, 0.2] s (our
        addition): T = the actuators' time constant puts the surfaces' lift where the quasi-steady
        cancellation wants it, T_f bounds the noise gain at T/T_f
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
    sensed_nz_wind: bool = True
    sensed_nz_wind_tau_s: float = 0.4
    sensed_nz_wind_lag_s: float = 0.09
    sensed_gust_lead_s: float = 0.0
    sensed_gust_lead_lag_s: float = 0.02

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
        if not isinstance(self.sensed_nz_wind, bool):
            raise ValueError(f"sensed_nz_wind must be a bool, got {self.sensed_nz_wind!r}")
        k = self.sensed_nz_wind_tau_s
        if not (isinstance(k, (int, float)) and math.isfinite(k) and 0.02 <= k <= 2.0):
            raise ValueError(f"sensed_nz_wind_tau_s must be in [0.02, 2] s, got {k!r}")
        k = self.sensed_nz_wind_lag_s
        if not (isinstance(k, (int, float)) and math.isfinite(k) and 0.0 <= k <= 0.5):
            raise ValueError(f"sensed_nz_wind_lag_s must be in [0, 0.5] s, got {k!r}")
        k = self.sensed_gust_lead_s
        if not (isinstance(k, (int, float)) and math.isfinite(k) and 0.0 <= k <= 0.2):
            raise ValueError(f"sensed_gust_lead_s must be in [0, 0.2] s, got {k!r}")
        k = self.sensed_gust_lead_lag_s
        if not (isinstance(k, (int, float)) and math.isfinite(k) and 0.005 <= k <= 0.2):
            raise ValueError(f"sensed_gust_lead_lag_s must be in [0.005, 0.2] s, got {k!r}")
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
    nz_coefficients : (Z_α, Z_q, Z_δc, Z_δe, Z_V) of the model's α̇ row
        (:func:`dlc.laws.nz_wind.nz_alpha_coefficients`) for ``sensed_nz_wind``; None on exact
        signals or with it off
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
    nz_coefficients: tuple | None = None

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
    nz = nz_alpha_coefficients(model) if sensed and cfg.sensed_nz_wind else None
    return LQDesign(L, Li, Kaw, Rf, Aa, Ba, E, u_per_gamma, m3, cfg, ff, u_per_speed, nz)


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


_isfinite = math.isfinite
_commands = slots_constructor(Commands)


def _floats(a) -> tuple:
    """A 1-D array as a tuple of Python floats (the scalar state of :class:`LQLaw`)."""
    return tuple(float(v) for v in np.asarray(a, dtype=float).reshape(-1))


def _state_array(name: str, n: int):
    """A public array attribute of :class:`LQLaw` kept as ``n`` floats in ``_<name>``: reading
    it gives a new array, assigning an array (or sequence) sets the floats."""
    key = "_" + name

    def get(self) -> np.ndarray:
        return np.array(getattr(self, key))

    def set_(self, value) -> None:
        v = _floats(value)
        if len(v) != n:
            raise ValueError(f"{name} must have {n} elements, got {len(v)}")
        setattr(self, key, v)
    return property(get, set_, doc=f"{name} (a new array per read; stored as {n} floats)")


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

    The per-step update is scalar code (issue 10): the state is kept as floats, the gains
    (``design.L``, ``Li``, ``Kaw``, ``Rf``, ``u_per_gamma``, ``u_per_speed``, ``reference_ff``,
    the design model's α and q rows) and the limits are bound as floats at construction, and
    the 2×3 / 2×2 products are written out. The array attributes (``xi``, ``u0``,
    ``u_unsat``, ``u_demand``, ``u_sat``, ``x``, ``gamma_model``, ``u_ff``, ``u_transient``,
    ``x_ref_theta``) are properties over those floats. The same law as the NumPy
    formulation to rounding: NumPy's products go through OpenBLAS kernels that fuse
    multiply-adds (and the trajectory's 2×2 solve through LAPACK), which Python's floats do
    not; ``tests/lq_scalar_test.py`` keeps the NumPy formulation and compares.
    """

    xi = _state_array("xi", 2)
    u0 = _state_array("u0", 2)
    u_unsat = _state_array("u_unsat", 2)
    u_demand = _state_array("u_demand", 2)
    u_sat = _state_array("u_sat", 2)
    x = _state_array("x", 3)
    gamma_model = _state_array("gamma_model", 3)
    u_ff = _state_array("u_ff", 2)
    u_transient = _state_array("u_transient", 2)
    x_ref_theta = _state_array("x_ref_theta", 3)

    def __init__(self, design: LQDesign, name: str = "lq", reserve: CanardReserveConfig | None = None):
        if not isinstance(design, LQDesign):
            raise ValueError(f"design must be an LQDesign from design_lq, got {type(design).__name__}")
        self.design = design
        self.config = design.config
        self.name = name
        self.rate_hz = float(self.config.rate_hz)
        self.dt_s = 1.0 / self.rate_hz
        cfg = self.config
        nz_on = design.nz_coefficients is not None and is_sensed(cfg.sensors)
        self.front = DLCFrontEnd(cfg.stick, cfg.trim_alpha_window, cfg.limits, "LQ", sensors=cfg.sensors,
                                 dt_s=self.dt_s, wind_tau_s=cfg.sensed_nz_wind_tau_s if nz_on else WIND_TAU_S)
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
        #: the accelerometer's high-frequency wind α (``sensed_nz_wind``, sensed signals only), or None
        self.nz_wind = None
        if nz_on:
            self.nz_wind = NzWindAlpha(design.nz_coefficients, cfg.sensed_nz_wind_tau_s, self.dt_s,
                                       cfg.sensed_nz_wind_lag_s, cfg.sensors.ins.lag_s)
        self.airspeed_gust0_mps = 0.0
        self._zero_state()
        # canard authority reserve (issue 9 item 4): the one hook is in update(), before saturate()
        if reserve is None:  # with the governor: both keep canard headroom (the demos of saturation turn both off)
            reserve = CanardReserveConfig(enabled=bool(self.config.governor))
        self.reserve = CanardReserve.from_model(design.model, self.config.limits, reserve)
        self._bind()

    def _bind(self) -> None:
        """The design's gains and the limits as floats for the scalar update (from the design
        and config objects, never copied constants)."""
        d, cfg, lim = self.design, self.config, self.config.limits
        dt = self.dt_s
        self._L = tuple(_floats(row) for row in np.asarray(d.L, dtype=float))
        self._Li = tuple(_floats(row) for row in np.asarray(d.Li, dtype=float))
        self._Kaw = tuple(_floats(row) for row in np.asarray(d.Kaw, dtype=float))
        # Rf @ r with r = [rα, 0, 0] (rq = 0, rθ = 0 on both paths): its first column times rα
        self._Rf0 = _floats(np.asarray(d.Rf, dtype=float)[:, 0])
        upg = _floats(d.u_per_gamma)
        self._upg0 = upg[0]
        lo, hi = _floats(lim.lower_rad), _floats(lim.upper_rad)
        self._lo, self._hi = lo, hi
        du = lim.rate_radps * dt
        self._du = (du, du)
        h = math.radians(cfg.canard_headroom_deg)  # the governor's canard headroom
        self._gov_hi, self._gov_lo = hi[0] - h, lo[0] + h
        self._gov_k = dt * cfg.governor_per_s
        h = math.radians(cfg.gust_canard_headroom_deg)  # the gust feed-forward's canard headroom
        self._gust_lo, self._gust_hi = lo[0] + h, hi[0] - h
        gf = cfg.gust_feedforward
        self._gust_ff = gf > 0.0
        self._gust_k = (-gf * upg[0], -gf * upg[1]) if gf > 0.0 else (0.0, 0.0)
        self._ground_alpha = gf > 0.0 or cfg.alpha_over_ground
        self._gust_lag = 1.0 if cfg.gust_lag_s <= 0.0 else min(dt / cfg.gust_lag_s, 1.0)
        self._speed_k = (0.0, 0.0)
        if self.speed_gust is not None:
            kv = cfg.sensed_airspeed_gust_feedforward
            ups = _floats(d.u_per_speed)
            self._speed_k = (-kv * ups[0], -kv * ups[1])
        self._ref_ff = None
        if self.reference is not None:
            ff = np.asarray(d.reference_ff, dtype=float)
            self._ref_ff = tuple(_floats(row) for row in ff)
            # trajectory_surfaces: δ = B_αq⁻¹ (ẋ_ref[α, q] − A_αq x_ref)
            A = np.asarray(d.model.A, dtype=float)
            B = np.asarray(d.model.B, dtype=float)
            self._traj_A = tuple(_floats(row) for row in A[:2])
            self._traj_Binv = tuple(_floats(row) for row in np.linalg.inv(B[:2, :2]))
        self._theta_k = float(cfg.sensed_reference_theta_gain)
        self._theta_w = float(cfg.sensed_reference_theta_washout_radps)
        self._holds = bool(cfg.sensed_reserve_holds_integrators)
        # the wind α's lead-lag (1 + T s)/(1 + T_f s) = T/T_f + (1 − T/T_f)/(1 + T_f s) (sensed only)
        self._lead = self.sensed and cfg.sensed_gust_lead_s > 0.0
        self._lead_k = cfg.sensed_gust_lead_s / cfg.sensed_gust_lead_lag_s
        self._lead_a = math.exp(-dt / cfg.sensed_gust_lead_lag_s)
        self._alpha_over_ground = bool(cfg.alpha_over_ground)
        self._governor = bool(cfg.governor)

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
        self._lead_lp = 0.0  # the lead-lag's low-pass state (sensed_gust_lead_s)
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
        self.u_unsat = self.u0
        self.u_demand = self.u0
        self.u_sat = self.u0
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
        if not plausible(meas):  # NaN or a finite but absurd α, q, θ, γ: held, not integrated
            self.invalid_count += 1
            return self._commands()
        dt = self.dt_s
        a_trim = self.alpha_trim.update(meas.alpha_trim_rad)  # holds on NaN
        self.gamma_ref_rad = self.stick.update(pilot.pitch_stick, dt)
        self.gamma_ref_eff_rad = self._govern(self.gamma_ref_rad - self.gamma0_rad) + self.gamma0_rad
        theta = meas.theta_rad
        # integrators, forward Euler with last step's saturation error (eq. 4.4, 4.9)
        self._integrate(self.theta0_rad - theta, self.gamma_ref_eff_rad - meas.gamma_rad)
        alpha = meas.alpha_rad
        if self._ground_alpha:
            a_gnd = ground_alpha_rad(meas)
            if _isfinite(a_gnd):
                if self._alpha_over_ground:
                    alpha = a_gnd
                self.alpha_wind_rad += self._gust_lag * ((meas.alpha_rad - a_gnd) - self.alpha_wind_rad)
        x0, x1, x2 = self._x = (alpha - a_trim, meas.q_radps, theta - self.theta0_rad)
        r0 = 0.0 - (self.gamma_ref_eff_rad - self.gamma0_rad)  # eq. 4.6: rα = rθ − rγ, rq = 0, rθ = 0
        f0, f1, f2 = self._Rf0
        return self._control(x0 + f0 * r0, x1 + f1 * r0, x2 + f2 * r0, False)

    def _integrate(self, e0: float, e1: float) -> None:
        """xi += dt (e + Kaw (u_unsat − u_sat)) (eq. 4.4, 4.9)."""
        (k00, k01), (k10, k11) = self._Kaw
        uu0, uu1 = self._u_unsat
        us0, us1 = self._u_sat
        d0, d1 = uu0 - us0, uu1 - us1
        xi0, xi1 = self._xi
        dt = self.dt_s
        self._xi = (xi0 + dt * (e0 + (k01 * d1 + k00 * d0)), xi1 + dt * (e1 + (k11 * d1 + k10 * d0)))

    def _update_sensed(self, meas: Measurement, pilot: PilotInput) -> Commands:
        """:meth:`update` on sensed signals: θ̂, γ̂, α̂_ground of the rate-aided INS
        estimator and the complementary wind α (:class:`DLCFrontEnd`), the same law."""
        theta, gamma, a_gnd, a_w = self.front.signals(meas)
        if self.nz_wind is not None and not self.front.vane_failed:  # hook: + the n_z path's high-pass
            a_w = self.nz_wind.update(a_w, meas.nz_g, meas.q_radps, meas.canard_rad, meas.elevator_rad,
                                      meas.speed_mps, a_gnd)
        q = meas.q_radps
        if not (_isfinite(theta) and _isfinite(gamma) and _isfinite(a_gnd) and _isfinite(q)):
            self.invalid_count += 1
            return self._commands()
        dt = self.dt_s
        a_trim = self.alpha_trim.update(meas.alpha_trim_rad)  # holds on NaN
        self.gamma_ref_rad = self.stick.update(pilot.pitch_stick, dt)
        if self.reference is not None:
            # two degrees of freedom: the reference model's trajectory, governed after the model (the
            # governor then acts on the canard at once, through the feedforward's N_γ, as without a model)
            g = self._gamma_model = self.reference.update_scalar(self.gamma_ref_rad - self.gamma0_rad)
            g0, g1, g2 = g
            dgam = self._govern(g0)
            (a00, a01, a02), (a10, a11, a12) = self._ref_ff
            t0, t1 = a02 * g2 + a01 * g1, a12 * g2 + a11 * g1  # reference_ff[:, 1:] @ [γ̇m, γ̈m]
            uf0, uf1 = (a01 * g1 + a00 * dgam) + a02 * g2, (a11 * g1 + a10 * dgam) + a12 * g2  # reference_ff @ [Δγ, γ̇m, γ̈m]
            if self._theta_k > 0.0:  # the θ part of the trajectory (reference_model.theta_assist)
                ww = self._theta_w
                tw = self.theta_washout = self.theta_washout + dt * (g1 - ww * self.theta_washout)  # ẇ = γ̇m − ω_w w
                th_r, thd_r, thdd_r = theta_assist(self._theta_k, ww, tw, g)
                # its part of x_ref: α = θr (− Δγ), q = θ̇r, θ = θr; δ = B_αq⁻¹ (ẋ_ref[α, q] − A_αq x_ref)
                (p00, p01, p02), (p10, p11, p12) = self._traj_A
                b0 = thd_r - (p01 * thd_r + p00 * th_r + p02 * th_r)
                b1 = thdd_r - (p11 * thd_r + p10 * th_r + p12 * th_r)
                (m00, m01), (m10, m11) = self._traj_Binv
                du0, du1 = m01 * b1 + m00 * b0, m11 * b1 + m10 * b0
                uf0, uf1 = uf0 + du0, uf1 + du1
                t0, t1 = t0 + du0, t1 + du1
                self._x_ref_theta = (th_r, thd_r, th_r)
            self._u_ff = (uf0, uf1)
            self._u_transient = (t0, t1)
            self.gamma_ref_eff_rad = dgam + self.gamma0_rad
        else:
            self.gamma_ref_eff_rad = self._govern(self.gamma_ref_rad - self.gamma0_rad) + self.gamma0_rad
        xr0, xr1, xr2 = self._x_ref_theta
        if not (self._holds and self.reserve.active):
            self._integrate(self.theta0_rad + xr2 - theta, self.gamma_ref_eff_rad - gamma)
        # else conditional integration: the integrators hold while the reserve holds the canard (last sample)
        a_w = a_w - self.front.alpha_wind0_rad  # change since engage (the rest is trimmed)
        if self._lead:
            lp = self._lead_lp = self._lead_a * self._lead_lp + (1.0 - self._lead_a) * a_w
            a_w = self._lead_k * a_w + (1.0 - self._lead_k) * lp
        self.alpha_wind_rad = a_w
        if self.speed_gust is not None:
            dv = self.speed_gust.update(meas)
            if not _isfinite(self.airspeed_gust0_mps):
                self.airspeed_gust0_mps = dv  # engaged without pre-engage samples
            if _isfinite(dv):
                self.airspeed_gust_mps = dv - self.airspeed_gust0_mps
        alpha = a_gnd if self._alpha_over_ground else a_gnd + a_w
        x0, x1, x2 = self._x = (alpha - a_trim, q, theta - self.theta0_rad)
        r_gamma = self.gamma_ref_eff_rad - self.gamma0_rad
        if self.reference is not None:  # feedback on x − x_ref, x_ref = [−Δγm, 0, 0]; plus the feedforward
            return self._control((x0 + r_gamma) - xr0, (x1 + 0.0) - xr1, (x2 + 0.0) - xr2, True)
        f0, f1, f2 = self._Rf0  # eq. 4.6 with rθ = 0: r = [−rγ, 0, 0]
        r0 = -r_gamma
        return self._control(x0 + f0 * r0, x1 + f1 * r0, x2 + f2 * r0, False)

    def _control(self, v0: float, v1: float, v2: float, two_dof: bool) -> Commands:
        """The law's output from the feedback vector v (both paths, exact and sensed): eq. 4.5
        (v = x + Rf r; with ``two_dof`` v is the deviation from the model's trajectory and the
        feedforward u_ff is added), the gust feedforward, the canard reserve, then rate and
        position saturation (the anti-windup integrator uses u_unsat − u_sat on the next sample)."""
        (l00, l01, l02), (l10, l11, l12) = self._L
        (n00, n01), (n10, n11) = self._Li
        i0, i1 = self._xi
        c0, c1 = self._u0
        if two_dof:
            f0, f1 = self._u_ff
            c0, c1 = c0 + f0, c1 + f1
        u_c = (c0 - ((l01 * v1 + l00 * v0) + l02 * v2)) - (n01 * i1 + n00 * i0)
        u_e = (c1 - ((l11 * v1 + l10 * v0) + l12 * v2)) - (n11 * i1 + n10 * i0)
        gust = self._gust_ff
        if gust:
            a_w = self.alpha_wind_rad
            k0, k1 = self._gust_k
            ff0, ff1 = k0 * a_w, k1 * a_w
        if self.speed_gust is not None:  # the sensed law's airspeed-gust feed-forward
            dv = self.airspeed_gust_mps
            k0, k1 = self._speed_k
            if gust:
                ff0, ff1 = ff0 + k0 * dv, ff1 + k1 * dv
            else:
                ff0, ff1 = k0 * dv, k1 * dv
            gust = True
        if gust:
            s = self._gust_scale(u_c, ff0)
            if s is not None:
                ff0, ff1 = ff0 * s, ff1 * s
            u_c, u_e = u_c + ff0, u_e + ff1
        if not (_isfinite(u_c) and _isfinite(u_e)):
            self.invalid_count += 1
            return self._commands()
        self._u_demand = (u_c, u_e)  # the total demand, before the reserve (what the governor watches)
        # pitch balance first: canard demand beyond its reserve moved to the elevator
        u_c, u_e = self._u_unsat = self.reserve.apply_scalar(u_c, u_e)
        # rate limit about the last saturated command, then the position limits (saturate())
        p0, p1 = self._u_sat
        r0, r1 = self._du
        lo0, lo1 = self._lo
        hi0, hi1 = self._hi
        a, b = p0 - r0, p0 + r0
        u_c = a if u_c < a else b if u_c > b else u_c
        u_c = lo0 if u_c < lo0 else hi0 if u_c > hi0 else u_c
        a, b = p1 - r1, p1 + r1
        u_e = a if u_e < a else b if u_e > b else u_e
        u_e = lo1 if u_e < lo1 else hi1 if u_e > hi1 else u_e
        self._u_sat = (u_c, u_e)
        return _commands(u_c, u_e, None, None, None)

    def _gust_scale(self, c: float, f: float):
        """The scale s ∈ [0, 1] of the gust feed-forward (None: 1, unscaled) that keeps the canard
        command c + s·f ``gust_canard_headroom_deg`` inside the canard limits (s = 0 when the
        feedback alone is already outside); sets ``gust_ff_scale``."""
        if f > 0.0:
            room = self._gust_hi - c
        elif f < 0.0:
            room = c - self._gust_lo
        else:
            return None
        scale = min(max(room / abs(f), 0.0), 1.0)
        self.gust_ff_scale = scale
        return scale

    def _limit_gust_ff(self, u_fb: np.ndarray, ff: np.ndarray) -> np.ndarray:
        """``ff`` scaled by s ∈ [0, 1] so that the canard command u_fb + s·ff
        stays ``gust_canard_headroom_deg`` inside the canard limits (s = 0 when
        the feedback alone is already outside)."""
        s = self._gust_scale(float(u_fb[0]), float(ff[0]))
        return ff if s is None else ff * s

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
        if not self._governor or dgamma_cmd == 0.0:
            self.governor_rad = 0.0
            return dgamma_cmd
        dirn = math.copysign(1.0, dgamma_cmd)
        if dirn != self._governor_dir:  # a reversal starts ungoverned
            self.governor_rad = 0.0
            self._governor_dir = dirn
        gain = self._upg0
        if gain == 0.0:
            return dgamma_cmd
        canard_dir = math.copysign(1.0, gain) * dirn  # +1: the canard moves TED-positive
        # on the total demand (before the reserve moves part of it); the reference model's transient
        # feedforward (γ̇m, γ̈m terms) is not a steady-state demand: left out
        uc = self._u_demand[0] - self._u_transient[0]
        if canard_dir > 0:
            excess = uc - self._gov_hi
        else:
            excess = self._gov_lo - uc
        g = self.governor_rad + self._gov_k * excess / abs(gain)
        g = min(max(g, 0.0), abs(dgamma_cmd))
        self.governor_rad = g
        return dgamma_cmd - dirn * g

    def _commands(self) -> Commands:
        u_c, u_e = self._u_sat
        return _commands(u_c, u_e, None, None, None)

    def telemetry(self) -> dict:
        """Flat dict for the record: references, unsaturated and saturated
        commands, integrator states, the smoothed α_trim."""
        uu0, uu1 = self._u_unsat
        us0, us1 = self._u_sat
        xi0, xi1 = self._xi
        out = {
            "lq_gamma_ref_rad": float(self.gamma_ref_rad),
            "lq_gamma_ref_governed_rad": float(self.gamma_ref_eff_rad),
            "lq_governor_rad": float(self.governor_rad),
            "lq_theta_ref_rad": float(self.theta0_rad),
            "lq_canard_unsat_rad": uu0,
            "lq_elevator_unsat_rad": uu1,
            "lq_canard_cmd_rad": us0,
            "lq_elevator_cmd_rad": us1,
            "lq_i_theta_rads": xi0,
            "lq_i_gamma_rads": xi1,
            "lq_alpha_trim_smooth_rad": float(self.alpha_trim.value),
            "lq_dalpha_rad": self._x[0],
            "lq_alpha_wind_rad": float(self.alpha_wind_rad),
            "lq_airspeed_gust_mps": float(self.airspeed_gust_mps),
            "lq_gust_ff_scale": float(self.gust_ff_scale),
        }
        if self.reference is not None:  # the reference model's γ and feedforward
            out["lq_gamma_model_rad"] = self.gamma0_rad + self._gamma_model[0]
            out["lq_theta_model_rad"] = self.theta0_rad + self._x_ref_theta[2]
            out["lq_canard_ff_rad"], out["lq_elevator_ff_rad"] = self._u_ff
        out.update(self.front.telemetry("lq"))
        return out

    def _reference_telemetry(self) -> dict:
        """The reference model's γ and feedforward (only when the law has a reference model)."""
        if self.reference is None:
            return {}
        return {"lq_gamma_model_rad": float(self.gamma0_rad + self._gamma_model[0]),
                "lq_theta_model_rad": float(self.theta0_rad + self._x_ref_theta[2]),
                "lq_canard_ff_rad": float(self._u_ff[0]),
                "lq_elevator_ff_rad": float(self._u_ff[1])}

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
