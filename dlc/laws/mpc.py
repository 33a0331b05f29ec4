"""Fast MPC direct lift control (thesis §3.2–3.3, §4.2).

The law predicts with the discrete short-period model plus pitch attitude,
x = [Δα, q, Δθ], u = [Δδc, Δδe] (eq. 2.4, zero-order hold at the law's
sample time Ts), and minimises (3.14) on the controlled outputs
z = [θ, γ] (γ = θ − α) with the input constraints (4.12)–(4.14), solved each
sample by :class:`dlc.laws.fastmpc.solver.FastMPCSolver` (or OSQP).

Integral action (§4.2.3): a stationary Kalman filter on the model augmented
with a constant disturbance d (4.17)::

    [x; d]⁺ = [A I; 0 I] [x; d] + [B; 0] u,   y = [I 0] [x; d]   (all three states measured)

with the gain from the filter DARE (diagonal Qn, Rn, Nn = 0). Our extension
(``measure_gamma``, default on): the measured flight-path angle (relative to
the ground, the pilot's γ) is a fourth measurement with its own constant output
disturbance, γ_meas = θ − α + d_γ (d_γ⁺ = d_γ). Under a vertical wind the
ground-relative γ differs from the model's air-relative θ − α by w/V; the
thesis' filter holds θ − α and so leaves that whole difference as a γ error.
With d̂_γ the target aims θ − α at γ_r − d̂_γ, so the law is offset-free in the
measured γ (as the LQ law, whose integrator acts on the measured γ). We use the
filter in its current-estimate form (measurement update with
M = P Cᵀ (C P Cᵀ + Rn)⁻¹, then the prediction of (4.18); the predictor gain of
(4.18) is K = A_e M — the same filter, without the one-sample delay). The
estimate d̂ enters the prediction as the process-noise mean w̄ (3.22).

Gust model (our addition, ``gust_model``, default on): the state α is the
angle of attack over the ground (:func:`ground_alpha_rad`) and the wind's
angle of attack α_w = α_air − α_ground is a measured disturbance that acts
through the α column of the model, x⁺ = A x + B u + E α_w; the prediction,
the target and the Kalman time update use d̂ + E α_w (α_w held over the
horizon), so the law cancels a gust's lift and moment before it moves the path.
The measured airspeed change acts the same way through the speed column of the
design model (``speed_model``: x⁺ = A x + B u + E α_w + E_V ΔV). On sensed signals α_w is
the vane's (:class:`dlc.laws.dlc_front.DLCFrontEnd`) below ``wind_tau_s``'s crossover and the
normal accelerometer's above it (``nz_wind``, :class:`dlc.laws.nz_wind.NzWindAlpha`).

Steady-state target (3.18)/(4.11): each sample, with r = [θ_r, γ_r] given as
a state reference [α_r, q_r, θ_r] = [θ_r − γ_r + d̂_γ, 0, θ_r] (4.11; d̂_γ = 0
without ``measure_gamma``)::

    [A − I  B] [x_r; u_r] = −d̂            (3 rows)
    [I      0] [x_r; u_r] = [α_r; 0; θ_r]  (3 rows)

6 equations, 5 unknowns: solved in the weighted least-squares sense (one
precomputed 5 × 6 matrix) with weight ``target_dyn_weight`` (1e4, practically
hard) on the dynamics rows and (1, ``target_q_weight``, 1) on the reference
rows. q is not a controlled output, so ``target_q_weight`` is small (1e-4):
the target then tracks θ and γ (practically) exactly, which is what makes the
law offset-free; with ``target_q_weight = 1`` the inconsistent system is
split evenly and a θ/γ offset remains when d̂ has a θ component.

Deviations (as the LQ law, :mod:`dlc.laws.lq`): the surfaces move about their
positions at engage, Δθ = θ − θ₀, Δα = α − ᾱ_trim − b with ᾱ_trim the
conventional law's α_trim smoothed over ``trim_alpha_window`` samples
(§4.4.1) and b chosen so that Δα = 0 at engage. The θ reference is θ₀; the
γ reference comes from the stick (:class:`dlc.pilot.stick.StickMapper`) as a
change from γ at engage, Δγ_r = γ_ref − γ₀, and the model's γ is Δθ − Δα.

Failed solves (non-finite numbers, no strictly feasible start, no step that
decreases the residual, residual above ``residual_fail`` at Kmax) never reach
the surfaces: the law applies the next move of the last good plan (shifted
previous plan), and once that plan is used up the LQ law
(:mod:`dlc.laws.lq`, imported lazily) flies until a solve succeeds again.
Every event is counted. The applied command is always clipped to the rate
limit (against the command applied last) and then the position limits.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from dlc.laws.base import Commands, Measurement, PilotInput, SurfaceLimits, check_number, check_rate_hz, ground_alpha_rad
from dlc.laws.base import slots_constructor
from dlc.laws.fastmpc.problem import M_THETA_GAMMA, build_problem
from dlc.laws.fastmpc.solver import STATUS_MAX_ITER, STATUS_NAMES, FastMPCSolver
from dlc.laws.dlc_front import DLCFrontEnd, check_sensor_config, is_sensed
from dlc.laws import mpc_kernel as _mk
from dlc.laws.mpc_kernel import NOT_FINITE_ESTIMATE as _NOT_FINITE_ESTIMATE
from dlc.laws.mpc_kernel import RESERVE as _RESERVE
from dlc.laws.mpc_kernel import all_finite as _all_finite
from dlc.laws.mpc_kernel import apply_time_update as _mk_apply_time_update
from dlc.laws.mpc_kernel import measure_target as _mk_measure_target
from dlc.laws.mpc_reserve import TargetReserve, target_system
from dlc.laws.reserve import CanardReserveConfig
from dlc.laws.estimation import Lowpass2
from dlc.laws.nz_wind import GroundAlphaLowpass, NzWindAlpha, nz_alpha_coefficients
from dlc.laws.trim_alpha import DEFAULT_WINDOW, check_window
from dlc.linear_model import LinearModel, pitch_model
from dlc.pilot.stick import StickConfig

_isfinite = math.isfinite
_commands = slots_constructor(Commands)

#: state names of the prediction model (eq. 2.4)
STATES = ("alpha_rad", "q_radps", "theta_rad")
#: input names of the prediction model
INPUTS = ("canard_rad", "elevator_rad")
#: states of the design model the law set asks for (:mod:`dlc.laws.registry`): the prediction
#: model's and the airspeed, whose column of A is the effect of a measured airspeed change
#: (``speed_model``)
MODEL_STATES = STATES + ("speed_mps",)
SOLVERS = ("fast", "osqp")


_finite = check_number


def _diag(name, v, n, allow_zero=False):
    if not (isinstance(v, tuple) and len(v) == n):
        raise ValueError(f"{name} must be a tuple of {n} numbers, got {v!r}")
    for i, x in enumerate(v):
        _finite(f"{name}[{i}]", x, 0.0, 1e10, lo_open=not allow_zero)


@dataclass(frozen=True)
class MPCConfig:
    """Tuning of the Fast MPC DLC law (thesis §4.2.4; our values chosen on the
    linear model and checked on the aircraft, see ``docs/mpc.md``).

    Attributes
    ----------
    horizon : prediction horizon N, 2 … 30 (thesis 5)
    rate_hz : update rate [Hz]; in [5, 120] and a divisor of 120 (thesis 30; default 60, the
        ``typical`` vane and INS rate; on slower sensors :func:`build_mpc_laws` flies
        :data:`SLOW_SENSOR_RATE_HZ`)
    q_theta, q_gamma : Q weights on θ and γ [1/rad²] (cost 3.14); large θ
        weight = DLC behaviour
    r_canard, r_elevator : R weights on the surfaces [1/rad²]
    sensed_r_scale : factor on both R weights when the law flies on sensed signals
        (``sensors`` with errors), 1 … 100; 3: with ``typical`` sensors the unscaled weights
        let a pitch oscillation grow below ≈ 25 m in severe turbulence (the sensors' lags
        leave the loop too little margin there) and the aircraft departed; exact signals
        keep the thesis' R (docs/faults.md §10, docs/mpc.md)
    slow_sensor_r_scale : in place of ``sensed_r_scale`` when the law flies
        :data:`SLOW_SENSOR_RATE_HZ` because its α vane or INS is slower than ``rate_hz``
        (:func:`rate_for_sensors`; the ``degraded`` set), 0 (off: ``sensed_r_scale``) or 1 … 100.
        Opt-in: with ``degraded`` sensors the default weights depart in severe turbulence
        (docs/mpc.md, "The `degraded` landing"); ``typical`` and exact signals are not affected
    kappa : barrier weight κ (fixed, §3.3.3), > 0
    kmax : Newton iteration cap Kmax (Alg. 3.2), 1 … 100 (6: the smallest cap whose closed-loop cost
        on the Fast MPC benchmark stays within the issue-10 bound, see docs/mpc.md)
    tol : residual tolerance ε of Alg. 3.2, > 0
    alpha_ls, beta_ls : backtracking line-search parameters (Alg. 3.1)
    reg : relative regularisation of the unweighted directions of H
    residual_fail : a solve that stops at Kmax with ‖r‖ above this is a
        failure (fallback), > 0. The dual residual scales with the cost gradient
        (‖r‖ of a few hundred right after a full-stick step at the default Kmax is
        normal and its u_0 is good), so only gross failures are caught here
    qn : Kalman process-noise variances, 6 values for [α, q, θ, d1, d2, d3] (Qn),
        per sample at 30 Hz; at another rate Qn = qn · (Ts · 30 Hz) (sampled
        continuous noise). The disturbance variances are small: a fast
        disturbance estimate destabilises the loop on the nonlinear aircraft
        (canard near its limit, unmodelled actuator lag); see docs/mpc.md
    rn : Kalman measurement-noise variances, 3 values for [α, q, θ] (Rn), at
        30 Hz; at another rate Rn = rn / (Ts · 30 Hz)
    gust_model : the state α is the angle of attack of the velocity over the
        ground (:func:`ground_alpha_rad`, so that θ − α is the ground-relative γ)
        and the wind's part of the angle of attack, α_w = α_air − α_ground, is a
        measured disturbance of the prediction (it acts through the α column of
        the model, held constant over the horizon) and of the target (our
        addition; docs/mpc.md). False = the thesis' air-data α
    gust_lag_s : first-order lag on the measured α_w [s], 0 … 2 (stands in for the
        filtering of a real air-data/inertial α_w estimate; JSBSim's are exact)
    speed_model : the airspeed change since engage is a measured disturbance too, acting
        through the speed column of the design model (lift and moment ∝ V²; zero when the
        model has no ``speed_mps`` state), held over the horizon like α_w (our addition, issue 14)
    speed_cutoff_hz : cut-off of the second-order Butterworth low-pass on that airspeed
        change [Hz], 0.05 … 0.4 × rate_hz (the pitot noise; docs/mpc.md)
    gust_rate_model : the wind's pitch rate is a measured disturbance too (our addition, issue 14):
        in a frozen gust field the air's pitch rate is q_g = α̇_w, filtered by the span,
        q_g = s / (1 + τ_q s) α_w with τ_q = 4 b / (π V) (MIL-F-8785C; JSBSim's Milspec model),
        and the aerodynamics see q − q_g (JSBSim's ``velocities/q-aero-rad_sec``); it acts
        through the aerodynamic part of the model's q column (the α̇ row without its kinematic
        1, the q̇ row: pitch damping), held over the horizon like α_w
    gust_rate_span_m : the span b of that filter [m], 1 … 100 (ADMIRE: 10 m)
    gust_lead_s, gust_lead_tau_s : a lead on the measured wind α (our addition, issue 14):
        α_w + T_lead · s / (1 + τ_lead s) α_w enters the prediction and the target in place of
        α_w; it makes up for the lag of the α_w estimate (vane lag, the wind-α filter, the
        actuators) at the frequencies of the light-turbulence γ variance, and its high-frequency
        gain 1 + T_lead / τ_lead bounds what it adds to the sensor noise. T_lead 0 … 0.5 s
        (0 = off), τ_lead > 0 … 2 s
    nz_wind : on sensed signals, add the high-frequency wind α the normal accelerometer sees to the
        vane's (complementary, crossover ``wind_tau_s``: :class:`dlc.laws.nz_wind.NzWindAlpha`,
        coefficients from the design model's α̇ row; our addition, issue 14, docs/mpc.md)
    nz_wind_lag_s : first-order smoothing of that accelerometer path [s], 0 … 0.5 (0 = none)
    nz_wind_ground_tau_s : first-order low-pass of the ground α̂ that accelerometer path subtracts
        [s], 0 (off: the raw α̂_ground) … 2 (:class:`dlc.laws.nz_wind.GroundAlphaLowpass`: the
        vertical channel's noise in γ̂ is not taken for wind; docs/mpc.md)
    nz_wind_cutoff_hz : a second-order Butterworth smoothing of that path at this cut-off in place of
        the first-order lag [Hz], 0 (off) or 0.2 … 0.4 × rate_hz
    sensed_gust_lead_tau_s : ``gust_lead_tau_s`` on sensed signals [s], > 0 … 2 (exact signals keep
        ``gust_lead_tau_s``)
    wind_tau_s : on sensed signals, time constant of the MPC's complementary wind-α filter [s],
        (0, 2] (:class:`dlc.laws.estimation.WindAlphaEstimator`; the LQ keeps
        :data:`dlc.laws.dlc_front.WIND_TAU_S`); with ``nz_wind`` also the crossover to the
        accelerometer's wind α
    measure_gamma : also measure the flight-path angle γ (``Measurement.gamma_rad``,
        relative to the ground) with its own constant output disturbance,
        γ_meas = θ − α + d_γ, so that the law is offset-free in the *measured*
        γ (the pilot's and the LQ law's γ), not only in the model's air-relative
        θ − α (our extension of (4.17); see docs/mpc.md). False = the thesis' filter
    qn_gamma : Kalman process-noise variance of d_γ [rad²] per sample at 30 Hz
        (scaled with Ts as ``qn``)
    rn_gamma : Kalman measurement-noise variance of the γ measurement [rad²] at
        30 Hz (scaled with 1/Ts as ``rn``)
    model_actuators : predict with the first-order actuators too (states
        [α, q, θ, δc, δe], inputs the commands, surface positions measured);
        the thesis' model has no actuators (False). Default True: without it the
        unmodelled 0.05 s lag costs the margin that severe turbulence needs
        (docs/mpc.md); above 30 Hz it is a large part of a sample too
    actuator_tau_s : actuator time constant [s] of that model (interface.md: 0.05)
    target_dyn_weight : least-squares weight of the dynamics rows of the target system
    target_q_weight : least-squares weight of the q_r = 0 row
    solver : ``"fast"`` (hand-written barrier solver) or ``"osqp"``
    trim_alpha_window : samples of the α_trim moving average (thesis 2000 at
        120 Hz; the filter runs at the law's rate, so the default 1000 at 60 Hz
        is the same 16.66 s)
    stick : pilot stick mapping (delta / set-point)
    limits : surface travel and rate limit (:class:`dlc.laws.base.SurfaceLimits`:
        canard −50 … 25°, elevator ±28.72°, 56 °/s); Δu = rate × Ts
    sensors : the :class:`dlc.sensors.SensorConfig` the law flies on (None: the truth;
        set by :func:`dlc.flight.build_laws`). A set with errors switches on the
        law-side estimation of :class:`dlc.laws.dlc_front.DLCFrontEnd` (guard, engage
        filters, rate-aided θ̂/γ̂/α̂_ground, complementary wind α in place of
        ``gust_lag_s``) and the Kalman filter's measurement covariance from the set's
        noise (:func:`sensed_measurement_variances`) in place of ``rn``/``rn_gamma``;
        ``ideal`` (exact) changes nothing
    reserve : canard authority reserve of the steady-state target
        (:class:`dlc.laws.reserve.CanardReserveConfig`, the LQ law's, 3°): the target's
        canard is kept inside the travel less ``reserve_deg`` by a prioritised target
        (:mod:`dlc.laws.mpc_reserve`); the QP keeps the full travel as its hard
        constraint. (5° would cost the full-stick +3° γ step: its steady canard is
        above +20°; docs/faults.md §9.) ``enabled=False``: the target clipped into the
        travel (the law before)
    """

    horizon: int = 5
    rate_hz: float = 60.0
    q_theta: float = 400.0
    q_gamma: float = 100.0
    r_canard: float = 1.0
    r_elevator: float = 2.0
    sensed_r_scale: float = 3.0
    slow_sensor_r_scale: float = 0.0
    kappa: float = 1e-4
    kmax: int = 6
    tol: float = 1e-3
    alpha_ls: float = 0.01
    beta_ls: float = 0.5
    reg: float = 1e-6
    residual_fail: float = 1e4
    qn: tuple = (1e-6, 1e-6, 1e-6, 1e-8, 1e-8, 1e-9)
    rn: tuple = (1e-6, 1e-6, 1e-6)
    gust_model: bool = True
    gust_lag_s: float = 0.05
    speed_model: bool = True
    speed_cutoff_hz: float = 2.0
    gust_rate_model: bool = False
    gust_lead_s: float = 0.3
    gust_lead_tau_s: float = 0.6
    gust_rate_span_m: float = 10.0
    wind_tau_s: float = 0.4
    nz_wind: bool = True
    nz_wind_lag_s: float = 0.075
    nz_wind_ground_tau_s: float = 0.6
    nz_wind_cutoff_hz: float = 0.0
    sensed_gust_lead_tau_s: float = 0.8
    measure_gamma: bool = True
    qn_gamma: float = 1e-7
    rn_gamma: float = 1e-6
    model_actuators: bool = True
    actuator_tau_s: float = 0.05
    target_dyn_weight: float = 1e4
    target_q_weight: float = 1e-4
    solver: str = "fast"
    trim_alpha_window: int = DEFAULT_WINDOW // 2  # 2000 samples at 120 Hz = 1000 at 60 Hz (16.66 s)
    stick: StickConfig = field(default_factory=StickConfig)
    limits: SurfaceLimits = field(default_factory=SurfaceLimits)
    sensors: object = None
    reserve: CanardReserveConfig = field(default_factory=CanardReserveConfig)

    def __post_init__(self):
        N = self.horizon
        if isinstance(N, bool) or not isinstance(N, (int, np.integer)) or not 2 <= N <= 30:
            raise ValueError(f"horizon must be an integer in 2 … 30, got {N!r}")
        check_rate_hz(self.rate_hz)
        _finite("rate_hz", self.rate_hz, 5.0, 120.0)  # a real range: 5 … 120 Hz (and a divisor of 120)
        for name in ("q_theta", "q_gamma"):
            _finite(name, getattr(self, name), 0.0, 1e8)
        for name in ("r_canard", "r_elevator"):
            _finite(name, getattr(self, name), 0.0, 1e8, lo_open=True)
        _finite("sensed_r_scale", self.sensed_r_scale, 1.0, 100.0)
        if self.slow_sensor_r_scale != 0.0:
            _finite("slow_sensor_r_scale", self.slow_sensor_r_scale, 1.0, 100.0)
        _finite("kappa", self.kappa, 0.0, 1.0, lo_open=True)
        if isinstance(self.kmax, bool) or not isinstance(self.kmax, (int, np.integer)) or not 1 <= self.kmax <= 100:
            raise ValueError(f"kmax must be an integer in 1 … 100, got {self.kmax!r}")
        _finite("tol", self.tol, 0.0, 1.0, lo_open=True)
        if not (isinstance(self.alpha_ls, float) and 0.0 < self.alpha_ls < 0.5):
            raise ValueError(f"alpha_ls must be in (0, 0.5), got {self.alpha_ls!r}")
        if not (isinstance(self.beta_ls, float) and 0.0 < self.beta_ls < 1.0):
            raise ValueError(f"beta_ls must be in (0, 1), got {self.beta_ls!r}")
        _finite("reg", self.reg, 1e-12, 1e-2)
        _finite("residual_fail", self.residual_fail, 0.0, 1e12, lo_open=True)
        _diag("qn", self.qn, 6)
        _diag("rn", self.rn, 3)
        if not isinstance(self.gust_model, bool):
            raise ValueError(f"gust_model must be a bool, got {self.gust_model!r}")
        _finite("gust_lag_s", self.gust_lag_s, 0.0, 2.0)
        if not isinstance(self.speed_model, bool):
            raise ValueError(f"speed_model must be a bool, got {self.speed_model!r}")
        _finite("speed_cutoff_hz", self.speed_cutoff_hz, 0.05, 0.4 * float(self.rate_hz))
        _finite("wind_tau_s", self.wind_tau_s, 0.0, 2.0, lo_open=True)
        if not isinstance(self.nz_wind, bool):
            raise ValueError(f"nz_wind must be a bool, got {self.nz_wind!r}")
        _finite("nz_wind_lag_s", self.nz_wind_lag_s, 0.0, 0.5)
        _finite("nz_wind_ground_tau_s", self.nz_wind_ground_tau_s, 0.0, 2.0)
        if self.nz_wind_cutoff_hz != 0.0:
            _finite("nz_wind_cutoff_hz", self.nz_wind_cutoff_hz, 0.2, 0.4 * float(self.rate_hz))
        _finite("sensed_gust_lead_tau_s", self.sensed_gust_lead_tau_s, 0.0, 2.0, lo_open=True)
        if not isinstance(self.gust_rate_model, bool):
            raise ValueError(f"gust_rate_model must be a bool, got {self.gust_rate_model!r}")
        _finite("gust_rate_span_m", self.gust_rate_span_m, 1.0, 100.0)
        _finite("gust_lead_s", self.gust_lead_s, 0.0, 0.5)
        _finite("gust_lead_tau_s", self.gust_lead_tau_s, 0.0, 2.0, lo_open=True)
        if not isinstance(self.measure_gamma, bool):
            raise ValueError(f"measure_gamma must be a bool, got {self.measure_gamma!r}")
        _finite("qn_gamma", self.qn_gamma, 0.0, 1e10, lo_open=True)
        _finite("rn_gamma", self.rn_gamma, 0.0, 1e10, lo_open=True)
        if not isinstance(self.model_actuators, bool):
            raise ValueError(f"model_actuators must be a bool, got {self.model_actuators!r}")
        _finite("actuator_tau_s", self.actuator_tau_s, 0.0, 1.0, lo_open=True)
        _finite("target_dyn_weight", self.target_dyn_weight, 1.0, 1e8)
        _finite("target_q_weight", self.target_q_weight, 0.0, 1e4)
        if self.solver not in SOLVERS:
            raise ValueError(f"solver must be one of {SOLVERS}, got {self.solver!r}")
        check_window(self.trim_alpha_window)
        if not isinstance(self.stick, StickConfig):
            raise ValueError(f"stick must be a StickConfig, got {type(self.stick).__name__}")
        if not isinstance(self.limits, SurfaceLimits):
            raise ValueError(f"limits must be a SurfaceLimits, got {type(self.limits).__name__}")
        check_sensor_config(self.sensors)
        if not isinstance(self.reserve, CanardReserveConfig):
            raise ValueError(f"reserve must be a CanardReserveConfig, got {type(self.reserve).__name__}")

    @property
    def dt_s(self) -> float:
        return 1.0 / float(self.rate_hz)



@dataclass(frozen=True)
class MPCDesign:
    """Everything the law precomputes from the model and the configuration.

    Attributes
    ----------
    model : continuous 3-state model; discrete : the prediction model (3 states, or
        5 with the actuators) discretised (ZOH) at Ts
    problem : the QP data (:class:`dlc.laws.fastmpc.problem.MPCProblem`)
    Ae, Be, Ce : the disturbance-augmented model (4.17), state [x; d; d_γ] (d_γ and the
        γ output row only with ``measure_gamma``)
    M_kf : Kalman measurement-update gain ((2 nx + 1) × (nx + 1), or 2 nx × nx); K_kf = Ae M_kf is (4.18)'s gain
    T_target : least-squares target map, [x_r; u_r] = T_target @ [−d̂; α_r; 0; θ_r]
    config : MPCConfig
    E_gust : discrete effect (nx,) of a constant wind angle of attack α_w over one
        sample, x⁺ = A x + B u + E_gust α_w (used with ``gust_model``)
    E_speed : the same for the airspeed change (``speed_model``)
    E_gust_rate : the same for the wind's pitch rate q_g (``gust_rate_model``)
    gust_rate_tau_s : τ_q = 4 b / (π V) of the q_g filter at the design speed
    nz_coefficients : (Z_α, Z_q, Z_δc, Z_δe, Z_V) of the design model's α̇ row
        (:func:`dlc.laws.nz_wind.nz_alpha_coefficients`, for ``nz_wind``)
    """

    model: LinearModel
    discrete: LinearModel
    problem: object
    Ae: np.ndarray
    Be: np.ndarray
    Ce: np.ndarray
    M_kf: np.ndarray
    K_kf: np.ndarray
    T_target: np.ndarray
    config: MPCConfig
    E_gust: np.ndarray = None
    E_speed: np.ndarray = None
    E_gust_rate: np.ndarray = None
    gust_rate_tau_s: float = 0.0
    nz_coefficients: tuple = None


def design_mpc(model: LinearModel, config: MPCConfig | None = None) -> MPCDesign:
    """Discretise, build the QP data, the Kalman filter and the target map.

    Parameters
    ----------
    model : continuous model with states ``alpha_rad``, ``q_radps`` (``theta_rad``
        optional) and inputs ``canard_rad``, ``elevator_rad``; in flight from
        :func:`dlc.linearize.linearize`.
    config : MPCConfig (default tuning)
    """
    cfg = config if config is not None else MPCConfig()
    if not isinstance(cfg, MPCConfig):
        raise ValueError(f"config must be an MPCConfig, got {type(cfg).__name__}")
    m3 = pitch_model(model)
    dt = cfg.dt_s
    M = M_THETA_GAMMA
    qn, rn = list(cfg.qn), list(cfg.rn)
    if cfg.model_actuators:  # x = [α, q, θ, δc, δe], δ̇ = (u − δ)/τ
        tau = cfg.actuator_tau_s
        A5 = np.zeros((5, 5))
        A5[:3, :3] = m3.A
        A5[:3, 3:] = m3.B
        A5[3:, 3:] = -np.eye(2) / tau
        B5 = np.zeros((5, 2))
        B5[3:, :] = np.eye(2) / tau
        pm = LinearModel(A5, B5, STATES + ("canard_pos_rad", "elevator_pos_rad"), INPUTS, None,
                         dict(m3.operating_point))
        M = np.hstack([M_THETA_GAMMA, np.zeros((2, 2))])
        qn = qn[:3] + [ACT_QN, ACT_QN] + qn[3:] + [ACT_QN_D, ACT_QN_D]
        rn = rn + [ACT_RN, ACT_RN]
    else:
        pm = m3
    # the wind's angle of attack α_w acts on the forces and moment like α (the α column of
    # the continuous model, without the kinematic θ̇ = q row): one more ZOH input
    e_c = np.zeros(pm.A.shape[0])
    e_c[:2] = m3.A[:2, 0]
    # the airspeed change acts on the α̇ and q̇ rows through the speed column of the model
    # (lift and moment ∝ V²); zero when the design model has no speed state
    s_c = np.zeros(pm.A.shape[0])
    if "speed_mps" in model.state_names:
        iv = model.state_names.index("speed_mps")
        s_c[:2] = model.A[[model.state_names.index("alpha_rad"), model.state_names.index("q_radps")], iv]
    # the wind's pitch rate q_g: the aerodynamics see q − q_g, so it acts through the
    # aerodynamic part of the q column with the opposite sign (α̇ row without the kinematic
    # q, q̇ row = pitch damping; not the θ̇ = q row)
    r_c = np.zeros(pm.A.shape[0])
    r_c[0] = -(m3.A[0, 1] - 1.0)
    r_c[1] = -m3.A[1, 1]
    pme = LinearModel(pm.A, np.column_stack([pm.B, e_c, s_c, r_c]), pm.state_names,
                      pm.input_names + ("alpha_wind_rad", "speed_mps", "gust_rate_radps"), None,
                      dict(pm.operating_point))
    dme = pme.discretize(dt)
    dm = LinearModel(dme.A, dme.B[:, :2], pm.state_names, pm.input_names, dt, dict(pm.operating_point))
    E_gust = dme.B[:, 2].copy()
    E_speed = dme.B[:, 3].copy()
    E_rate = dme.B[:, 4].copy()
    v_design = float(m3.operating_point.get("speed_mps", 95.0))
    tau_q = 4.0 * cfg.gust_rate_span_m / (math.pi * max(v_design, 1.0))
    A, B = dm.A, dm.B
    nx, m = A.shape[0], 2
    r_scale = cfg.sensed_r_scale if is_sensed(cfg.sensors) else 1.0
    pb = build_problem(A, B, np.diag([cfg.q_theta, cfg.q_gamma]), r_scale * np.diag([cfg.r_canard, cfg.r_elevator]),
                       int(cfg.horizon), dt, cfg.limits.lower_rad, cfg.limits.upper_rad, np.full(2, cfg.limits.rate_radps), M=M,
                       reg=cfg.reg)
    # Kalman filter on the disturbance-augmented model (4.17), DARE (3.21) with Nn = 0;
    # with measure_gamma one more state d_γ (constant) and one more output
    # γ_meas = θ − α + d_γ (our extension, docs/mpc.md)
    ng = 1 if cfg.measure_gamma else 0
    ne = 2 * nx + ng
    Ae = np.eye(ne)
    Ae[:nx, :nx] = A
    Ae[:nx, nx:2 * nx] = np.eye(nx)
    Be = np.vstack([B, np.zeros((nx + ng, m))])
    Ce = np.zeros((nx + ng, ne))
    Ce[:nx, :nx] = np.eye(nx)
    if ng:
        Ce[nx, :nx] = M[1]  # γ = θ − α
        Ce[nx, 2 * nx] = 1.0  # + d_γ
        qn = qn + [cfg.qn_gamma]
        rn = rn + [cfg.rn_gamma]
    scale = dt * 30.0  # qn, rn are given at 30 Hz: sampled continuous noise, Qn ∝ Ts, Rn ∝ 1/Ts
    Qn = np.diag(qn) * scale
    Rn = np.diag(rn) / scale
    if is_sensed(cfg.sensors):  # measurement covariance from the sensor set's noise
        var = sensed_measurement_variances(cfg.sensors, dt, float(m3.operating_point.get("speed_mps", 95.0)))
        rs = [var["alpha"], var["q"], var["theta"]] + ([ACT_RN / scale] * 2 if nx == 5 else []) + \
             ([var["gamma"]] if ng else [])
        Rn = np.diag(rs)
    P = scipy.linalg.solve_discrete_are(Ae.T, Ce.T, Qn, Rn)
    M_kf = P @ Ce.T @ np.linalg.inv(Ce @ P @ Ce.T + Rn)
    K_kf = Ae @ M_kf
    # least-squares target (3.18)/(4.11)
    Ms, W = target_system(A, B, cfg.target_dyn_weight, cfg.target_q_weight)
    T = np.linalg.pinv(W @ Ms) @ W
    return MPCDesign(m3, dm, pb, Ae, Be, Ce, M_kf, K_kf, T, cfg, E_gust, E_speed, E_rate, tau_q,
                     nz_alpha_coefficients(model))


def sensed_measurement_variances(sensors, dt_s: float, speed_mps: float) -> dict[str, float]:
    """Variances per law sample of the MPC's measurements on sensed signals [rad², (rad/s)²]:
    the stationary error variances of the rate-aided θ̂ and ḣ̂ of
    :class:`dlc.laws.estimation.InertialEstimator` (``control.dlqe`` on the white
    variances of :func:`dlc.sensors.channel_specs`), α̂_ground = θ̂ − γ̂ and
    γ̂ = ḣ̂ / V (their sum: the two errors are independent), q the gyro's white variance."""
    from dlc.laws.estimation import InertialEstimator
    from dlc.sensors import channel_specs

    sp = channel_specs(sensors)
    v = {k: max(c.white_variance, 1e-14) for k, c in sp.items()}
    est = InertialEstimator(dt_s, v["theta_rad"], v["q_radps"], v["vertical_speed_mps"], v["nz_g"])
    g = est.vs_error_var / (speed_mps * speed_mps)
    return {"theta": est.theta_error_var, "gamma": g, "alpha": est.theta_error_var + g, "q": v["q_radps"]}


#: Kalman variances (at 30 Hz) of the actuator states when ``model_actuators``
ACT_QN = 1e-6
ACT_QN_D = 1e-10
ACT_RN = 1e-6


def _make_solver(design: MPCDesign):
    cfg = design.config
    if cfg.solver == "fast":
        return FastMPCSolver(design.problem, kappa=cfg.kappa, kmax=int(cfg.kmax), tol=cfg.tol,
                             alpha_ls=cfg.alpha_ls, beta_ls=cfg.beta_ls)
    from dlc.laws.fastmpc.osqp_backend import OSQPBackend

    return OSQPBackend(design.problem)


class MPCLaw:
    """The Fast MPC DLC law as a :class:`dlc.laws.base.Law`.

    Parameters
    ----------
    design : :class:`MPCDesign` from :func:`design_mpc`, or a continuous
        :class:`LinearModel` (then designed with ``config``)
    config : used when ``design`` is a model
    name : law name in the record

    Attributes
    ----------
    fallback_count : samples whose solve failed (a fallback flew instead)
    plan_fallback_count, lq_fallback_count, hold_fallback_count : by kind
    invalid_count : updates with a non-finite measurement (commands held)
    status : last solver status name
    """

    def __init__(self, design, config: MPCConfig | None = None, name: str = "mpc"):
        if isinstance(design, LinearModel):
            design = design_mpc(design, config)
        if not isinstance(design, MPCDesign):
            raise ValueError(f"design must be an MPCDesign or a LinearModel, got {type(design).__name__}")
        self.design = design
        self.config = design.config
        self.name = name
        self.rate_hz = float(self.config.rate_hz)
        self.dt_s = self.config.dt_s
        self.solver = _make_solver(design)
        self.reserve = TargetReserve.from_design(design, self.config.reserve)  # issue 9: canard reserve of the target
        self.front = DLCFrontEnd(self.config.stick, self.config.trim_alpha_window, self.config.limits, "MPC",
                                 sensors=self.config.sensors, dt_s=self.dt_s, wind_tau_s=self.config.wind_tau_s)
        self.stick, self.alpha_trim = self.front.stick, self.front.alpha_trim
        self.sensed = self.front.sensed
        #: seconds of samples the law wants through :meth:`observe` before engage (sensed)
        self.engage_history_s = self.front.engage_history_s
        self.fallback_count = 0
        self.plan_fallback_count = 0
        self.lq_fallback_count = 0
        self.hold_fallback_count = 0
        self.invalid_count = 0
        self._lq = None
        self._lq_engaged = False
        self._fail_next = 0  # test hook: force this many failed solves
        self._engaged = False
        # per-step coefficients of the q_g and wind-α lead low-passes (constants of the design)
        self._a_gust_rate = math.exp(-self.dt_s / design.gust_rate_tau_s) if design.gust_rate_tau_s > 0.0 else 0.0
        tau_lead = self.config.sensed_gust_lead_tau_s if self.sensed else self.config.gust_lead_tau_s
        self._a_gust_lead = math.exp(-self.dt_s / tau_lead)
        #: the accelerometer's high-frequency wind α (``nz_wind``, sensed signals only)
        self.nz_wind = (NzWindAlpha(design.nz_coefficients, self.config.wind_tau_s, self.dt_s,
                                    self.config.nz_wind_lag_s, self.config.sensors.ins.lag_s,
                                    self.config.nz_wind_cutoff_hz)
                        if self.config.nz_wind and self.sensed and design.nz_coefficients is not None else None)
        #: the low-pass of the ground α̂ that path subtracts (``nz_wind_ground_tau_s``; None: off)
        self.nz_ground = (GroundAlphaLowpass(self.config.nz_wind_ground_tau_s, self.dt_s)
                          if self.nz_wind is not None and self.config.nz_wind_ground_tau_s > 0.0 else None)
        self._zero()

    def _zero(self):
        self.nx = self.design.discrete.A.shape[0]
        self.ng = 1 if self.config.measure_gamma else 0
        self.xe = np.zeros(2 * self.nx + self.ng)  # [x̂; d̂; d̂_γ]
        self.u_dev = np.zeros(2)  # applied command, deviation from u0
        self.u0 = np.zeros(2)
        self._lo_dev, self._hi_dev = self._limits_dev()
        self.theta0_rad = 0.0
        self.gamma0_rad = 0.0
        self.alpha_bias_rad = 0.0
        self.gamma_ref_rad = 0.0
        self.xr = np.zeros(self.nx)
        self.ur = np.zeros(2)
        self.x_meas = np.zeros(self.nx)
        self._plan = np.zeros((self.config.horizon, 2))
        self._plan_next = self.config.horizon  # index of the next unused move (none)
        self.status = "none"
        self.iterations = 0
        self.residual = 0.0
        self.solve_us = 0.0
        self.source = 0  # 0 mpc, 1 shifted plan, 2 lq, 3 hold
        self.alpha_wind0_rad = 0.0  # α_air − α_ground at engage
        self.alpha_wind_rad = 0.0  # lagged α_w − α_w0 (gust_model)
        self.speed0_mps = math.nan  # airspeed at engage (speed_model)
        self.dspeed_mps = 0.0  # airspeed change since engage, low-passed (speed_model)
        self.gust_rate_radps = 0.0  # the wind's pitch rate q_g estimated from α_w (gust_rate_model)
        self._alpha_wind_prev_rad = 0.0
        self.gust_lead_rate_radps = 0.0  # α̇_w low-passed at gust_lead_tau_s (gust_lead_s)
        self._speed_lp = Lowpass2(self.config.speed_cutoff_hz, self.dt_s)
        # the work array of the compiled per-sample steps (dlc.laws.mpc_kernel), its rows as views;
        # the constants are packed at reset (_bind_kernel_constants)
        nx = self.nx
        W = _mk.work_rows(nx, self.ng)
        self._W = W
        self._y = W[_mk.W_Y, :nx + self.ng]
        self._w_known, self._d_hat = W[_mk.W_KNOWN, :nx], W[_mk.W_DHAT, :nx]
        self._rhs = W[_mk.W_RHS, :nx + 3]
        self._xr, self._ur = W[_mk.W_XR, :nx], W[_mk.W_UR, :2]
        self._P = None

    def set_stick_mode(self, mode: str) -> None:
        """Switch the stick mode in flight ("delta" | "setpoint"); set-point →
        delta keeps the γ just set (:meth:`dlc.pilot.stick.StickMapper.set_mode`)."""
        self.stick.set_mode(mode)
        if self._lq not in (None, False):
            self._lq.stick.set_mode(mode)

    def force_failures(self, count: int) -> None:
        """Test hook: treat the next ``count`` solves as failed."""
        if isinstance(count, bool) or not isinstance(count, int) or count < 0:
            raise ValueError(f"count must be an integer ≥ 0, got {count!r}")
        self._fail_next = count

    # -- Law protocol ---------------------------------------------------------
    def observe(self, meas: Measurement) -> None:
        """A sample before engage (feeds the engage filters on sensed signals)."""
        self.front.observe(meas)

    def reset(self, meas: Measurement) -> None:
        """Engage at ``meas``: θ₀, γ₀, the surface positions and Δα = 0 become the
        reference point; the filter starts at steady state (bumpless; on sensed
        signals about the engage-filtered values)."""
        ep = self.front.engage(meas)
        self._zero()
        if self.nz_wind is not None:
            self.nz_wind.reset()
        if self.nz_ground is not None:
            self.nz_ground.reset()
        a_trim = ep.alpha_trim_rad
        if self.sensed:
            meas = self.front.filtered(meas)
            a_g = self.front.inertial.alpha_ground_rad
            # the sensed path's α state is α̂_ground + α_w0 (α_w0 = vane − inertial at engage)
            self.alpha_wind0_rad = self.front.alpha_wind0_rad if math.isfinite(a_g) else 0.0
        elif self.config.gust_model:
            a_gnd = ground_alpha_rad(meas)
            if math.isfinite(a_gnd):
                self.alpha_wind0_rad = float(meas.alpha_rad - a_gnd)  # the state α is α_ground + α_w0
        self.alpha_bias_rad = float(meas.alpha_rad - a_trim)
        if math.isfinite(meas.speed_mps):
            self.speed0_mps = float(meas.speed_mps)
            self._speed_lp.reset(0.0)
        self.stick = self.front.stick
        self.theta0_rad = ep.theta0_rad
        self.gamma0_rad = ep.gamma0_rad
        self.gamma_ref_rad = ep.gamma0_rad
        self.u0 = ep.u0
        x = np.zeros(self.nx)
        x[1] = meas.q_radps  # Δα = Δθ = 0, surfaces at u0 (Δδ = 0)
        A = self.design.discrete.A
        self.xe[:self.nx] = x
        self.xe[self.nx:2 * self.nx] = x - A @ x  # x is a steady state with u = 0; d̂_γ = 0
        self.x_meas = x
        self.solver.reset()
        # the QP works in deviations from u0: its amplitude limits are the surface
        # travel about the positions at engage (not the absolute travel)
        self._lo_dev, self._hi_dev = self._limits_dev()  # constant while engaged (u0 is)
        self.solver.set_amplitude_limits(self._lo_dev, self._hi_dev)
        self._bind_kernel_constants()
        self._lq_engaged = False
        self._engaged = True

    def _bind_kernel_constants(self) -> None:
        """The engagement's constants of :mod:`dlc.laws.mpc_kernel` (from the design, the config,
        u₀ and the amplitude limits, which are constant while engaged) as one flat array."""
        cfg, d = self.config, self.design
        use_gust = bool(cfg.gust_model)
        use_rate = bool(cfg.gust_model and cfg.gust_rate_model)
        use_speed = bool(cfg.speed_model and d.E_speed is not None)
        reserve_on = bool(self.reserve.config.enabled)
        c_lo, c_hi = self.reserve.soft_limits(self._lo_dev, self._hi_dev) if reserve_on else (0.0, 0.0)
        z = np.zeros(self.nx)
        res = self.reserve
        self._P = _mk.pack_constants(d.M_kf, d.Ce, d.T_target, d.Ae, d.Be, res._T_c, res._col_c,
                                     d.E_gust if use_gust else z,
                                     d.E_gust_rate if use_rate else z, d.E_speed if use_speed else z,
                                     self._lo_dev, self._hi_dev, self.u0, cfg.limits.rate_radps * self.dt_s,
                                     (float(use_gust), float(use_rate), float(use_speed), float(reserve_on),
                                      c_lo, c_hi, float(self.ng)))

    def _limits_dev(self):
        cfg = self.config
        return cfg.limits.lower_rad - self.u0, cfg.limits.upper_rad - self.u0

    def update(self, meas: Measurement, pilot: PilotInput) -> Commands:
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
        if not (_isfinite(meas.alpha_rad) and _isfinite(meas.q_radps) and _isfinite(theta)
                and (not self.ng or _isfinite(gamma))):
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
        y0 = alpha - a_trim - self.alpha_bias_rad
        y1 = meas.q_radps
        y2 = theta - self.theta0_rad
        y3 = y4 = y5 = 0.0
        if self.nx == 5:
            u0 = self.u0
            y3, y4 = meas.canard_rad - u0[0], meas.elevator_rad - u0[1]
            if self.ng:
                y5 = gamma - self.gamma0_rad  # measured Δγ (relative to the ground)
                ok = (_isfinite(y0) and _isfinite(y1) and _isfinite(y2) and _isfinite(y3) and _isfinite(y4)
                      and _isfinite(y5))
            else:
                ok = _isfinite(y0) and _isfinite(y1) and _isfinite(y2) and _isfinite(y3) and _isfinite(y4)
        elif self.ng:
            y3 = gamma - self.gamma0_rad
            ok = _isfinite(y0) and _isfinite(y1) and _isfinite(y2) and _isfinite(y3)
        else:
            ok = _isfinite(y0) and _isfinite(y1) and _isfinite(y2)
        if not ok:
            self.invalid_count += 1
            return self._commands()
        nx = self.nx
        self.x_meas = self._y[:nx]
        # the reference Δγ of the target (3.18)/(4.11); with the γ measurement the model's
        # γ = θ − α is aimed at γ_r − d̂_γ (in the kernel), so that the measured γ reaches γ_r
        r_gamma = self.gamma_ref_rad - self.gamma0_rad
        if cfg.speed_model and d.E_speed is not None:
            v = meas.speed_mps - self.speed0_mps
            if math.isfinite(v):  # held otherwise
                self.dspeed_mps = self._speed_lp.update(v)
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
        # Kalman measurement update of the prediction made last sample (4.18), the measured
        # disturbances w_known held over the horizon (E_gust (α_w + lead), E_gust_rate q_g,
        # E_speed ΔV), d̂ + w_known, the least-squares target (3.18)/(4.11), its canard reserve
        # and its clip into the amplitude limits: one compiled call (dlc.laws.mpc_kernel), in place
        xe = self.xe
        code = _mk_measure_target(y0, y1, y2, y3, y4, y5, r_gamma,
                                  self.alpha_wind_rad + cfg.gust_lead_s * self.gust_lead_rate_radps,
                                  self.gust_rate_radps, self.dspeed_mps, self._P, xe, self._W)
        xr, ur = self._xr, self._ur
        if code & _NOT_FINITE_ESTIMATE:
            self.invalid_count += 1
        # the target's canard kept inside its reserve (pitch balance first, the reference gives way;
        # TargetReserve.apply, in the kernel), then clipped into the amplitude limits
        self.reserve.active = bool(code & _RESERVE)
        self.xr, self.ur = xr, ur
        u_prev = self.u_dev
        t0 = time.perf_counter()
        st = self.solver.solve(xe[:nx], u_prev, self._d_hat, xr, ur, shift=True)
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
            if _all_finite(plan):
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
        # the applied command always meets the rate (vs last applied) and position limits; the
        # Kalman time update with the applied command (4.18) and the measured gust: one compiled call
        c, e = _mk_apply_time_update(u_new, u_prev, self._P, xe, self._W)
        return _commands(c, e, None, None, None)

    def _fallback(self, meas, pilot) -> np.ndarray:
        self.fallback_count += 1
        if self._plan_next < self.config.horizon:
            u = self._plan[self._plan_next].copy()
            self._plan_next += 1
            self.plan_fallback_count += 1
            self.source = 1
            self.solver.reset()
            return u
        try:
            lq = self._lq_law()
            if not self._lq_engaged:
                if self.sensed:  # engage the fallback on this law's filtered estimates, not on a raw sample
                    est = self.front.inertial
                    if all(math.isfinite(v) for v in (est.theta_rad, est.gamma_rad, est.vs_mps)):
                        meas = dataclasses.replace(meas, theta_rad=est.theta_rad, gamma_rad=est.gamma_rad,
                                                   vertical_speed_mps=est.vs_mps)
                lq.reset(meas)
                # the pilot's reference carries over (mode, γ set in set-point mode)
                lq.stick.mode = self.stick.mode
                lq.stick.gamma_base_rad = self.stick.gamma_base_rad
                lq.stick.gamma_ref_rad = self.stick.gamma_ref_rad
                lq.stick.stick = self.stick.stick
                self._lq_engaged = True
            cmd = lq.update(meas, pilot)
            u = np.array([cmd.canard_rad, cmd.elevator_rad]) - self.u0
            if np.all(np.isfinite(u)):
                self.lq_fallback_count += 1
                self.source = 2
                self.solver.reset()
                return u
        except Exception:  # noqa: BLE001 - the LQ law unavailable: hold
            self._lq = False
        self.hold_fallback_count += 1
        self.source = 3
        self.solver.reset()
        return self.u_dev.copy()

    def _lq_law(self):
        if self._lq is None:
            from dlc.laws.lq import LQConfig, LQLaw, design_lq  # lazily: the LQ law is only a fallback

            self._lq = LQLaw(design_lq(self.design.model, LQConfig(rate_hz=self.rate_hz, stick=self.config.stick,
                                                                   sensors=self.config.sensors)),
                             name="mpc_fallback_lq")
        if self._lq is False:
            raise RuntimeError("LQ fallback unavailable")
        return self._lq

    def _commands(self) -> Commands:
        u0, ud = self.u0, self.u_dev
        return _commands(float(u0[0] + ud[0]), float(u0[1] + ud[1]), None, None, None)

    def telemetry(self) -> dict:
        """Flat dict for the record."""
        return {
            "mpc_gamma_ref_rad": float(self.gamma_ref_rad),
            "mpc_theta_ref_rad": float(self.theta0_rad),
            "mpc_canard_cmd_rad": float(self.u0[0] + self.u_dev[0]),
            "mpc_elevator_cmd_rad": float(self.u0[1] + self.u_dev[1]),
            "mpc_dalpha_rad": float(self.x_meas[0]),
            "mpc_dhat_alpha": float(self.xe[self.nx]),
            "mpc_dhat_q": float(self.xe[self.nx + 1]),
            "mpc_dhat_theta": float(self.xe[self.nx + 2]),
            "mpc_alpha_wind_rad": float(self.alpha_wind_rad),
            "mpc_dhat_gamma": float(self.xe[2 * self.nx]) if self.ng else 0.0,
            "mpc_status": float(STATUS_NAMES.index(self.status)) if self.status in STATUS_NAMES else -1.0,
            "mpc_iterations": float(self.iterations),
            "mpc_residual": float(self.residual),
            "mpc_solve_us": float(self.solve_us),
            "mpc_source": float(self.source),
            "mpc_reserve_active": float(self.reserve.active),
            "mpc_fallback_count": float(self.fallback_count),
            "mpc_lq_fallback_count": float(self.lq_fallback_count),
            "mpc_alpha_trim_smooth_rad": float(self.alpha_trim.value),
            **self.front.telemetry("mpc"),
        }


# ---------------------------------------------------------------------------
# law sets "mpc" and "mpc-osqp" (dlc.laws.registry): [MPCLaw, AutoThrottle, LateralLaw]
# ---------------------------------------------------------------------------


#: the MPC's rate when its sensors are slower than ``MPCConfig.rate_hz`` (the thesis' 30 Hz): at 60 Hz on
#: the 40 Hz ``degraded`` vane and INS one landing of 36 departed from its path (docs/mpc.md)
SLOW_SENSOR_RATE_HZ = 30.0


def rate_for_sensors(cfg: MPCConfig) -> MPCConfig:
    """``cfg`` unchanged when its sensor set (if sensed) delivers the α vane and the INS at least at
    ``cfg.rate_hz``; else at :data:`SLOW_SENSOR_RATE_HZ` (``trim_alpha_window`` scaled to keep its time,
    ``sensed_r_scale`` replaced by ``slow_sensor_r_scale`` when that is set)."""
    sens = cfg.sensors
    if not is_sensed(sens) or cfg.rate_hz <= SLOW_SENSOR_RATE_HZ:
        return cfg
    if min(sens.alpha_vane.rate_hz, sens.ins.rate_hz) >= cfg.rate_hz:
        return cfg
    window = max(1, round(cfg.trim_alpha_window * SLOW_SENSOR_RATE_HZ / cfg.rate_hz))
    r_scale = cfg.slow_sensor_r_scale if cfg.slow_sensor_r_scale > 0.0 else cfg.sensed_r_scale
    return dataclasses.replace(cfg, rate_hz=SLOW_SENSOR_RATE_HZ, trim_alpha_window=window, sensed_r_scale=r_scale)


def build_mpc_laws(model: LinearModel, trim=None, config: MPCConfig | None = None) -> list:
    """[MPCLaw, AutoThrottle, LateralLaw], the MPC law designed from ``model`` (our
    linearisation at the trim, states :data:`STATES`, inputs :data:`INPUTS`; made
    by the caller, :func:`dlc.flight.build_laws`). On sensors slower than ``rate_hz``
    the law runs at :data:`SLOW_SENSOR_RATE_HZ` (:func:`rate_for_sensors`)."""
    from dlc.laws.lq import _companions

    cfg = rate_for_sensors(config if config is not None else MPCConfig())
    return [MPCLaw(design_mpc(model, cfg), name="mpc" if cfg.solver == "fast" else "mpc-osqp")] + \
        _companions(cfg.sensors)
