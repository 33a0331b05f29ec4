"""The runtime sensor layer: truth :class:`Measurement` → sensed :class:`Measurement`.

:class:`Sensors` owns one :class:`~dlc.sensors.channel.Channel` per sensed
output (see :data:`~dlc.sensors.config.UNIT_FIELDS`) and is called once per
120 Hz loop step. Fields without a sensor model pass through unchanged:
``t_s``, ``north_m``, ``east_m`` (position: the pilot model and the scoring
need the true position), ``alpha_trim_rad`` (the conventional law's internal
state), ``canard_rad``, ``elevator_rad``, ``throttle_norm`` (surface and
throttle position transducers, taken as exact) and ``weight_on_wheels``.

Seeds: ``SeedSequence([seed, config.stream])`` spawns one child per channel in
the fixed order of :data:`CHANNELS`; each channel spawns its own bias, drift and
noise streams. The same seed gives the same sensed signals; :meth:`Sensors.reset`
restarts every stream.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from dlc.laws.base import Measurement, make_measurement as _make_measurement
from dlc.sensors.kernel import N_COLUMNS as _K_N_COLUMNS, NOISE_SD as _K_NOISE_SD, sense_step as _k_sense_step
from dlc.sensors.channel import Channel, lag_coefficient
from dlc.sensors.config import LOOP_RATE_HZ, SENSED_FIELDS, SensorConfig

_DEG = math.pi / 180.0
_DT_S = 1.0 / LOOP_RATE_HZ
_G = 9.80665

#: channels in seed order (never reorder: it would change every run's noise)
CHANNELS = ("alpha", "beta", "speed", "altitude", "theta", "phi", "psi", "p", "q", "r",
            "ground_speed", "cross_velocity", "vertical_speed", "nz", "height_agl")

_NAN = math.nan
#: standard normals per channel stream in the compiled step's buffers (refilled in place)
BUFFER = 4096
_sense_step = _k_sense_step
_TRUTH = None  # attrgetter of the Measurement's float fields, in field order (set below)
_SETTERS = tuple(Measurement.__dict__[n].__set__ for n in Measurement.__slots__)


def _measurement(values, _new=object.__new__, _M=Measurement, _s=_SETTERS) -> Measurement:
    """``Measurement(*values)`` through the slot descriptors (about twice as fast
    as the frozen dataclass's ``__init__``; an equal, ordinary frozen Measurement)."""
    o = _new(_M)
    for setter, v in zip(_s, values):
        setter(o, v)
    return o


def sensed_column(field_name: str) -> str:
    """Record column of a sensed field: ``alpha_rad`` → ``alpha_sensed_rad``,
    ``mach`` → ``mach_sensed`` (``_sensed`` goes before the unit suffix)."""
    for suffix in ("_radps", "_rad", "_mps", "_pa", "_g", "_m"):
        if field_name.endswith(suffix):
            return field_name[: -len(suffix)] + "_sensed" + suffix
    return field_name + "_sensed"


def _divisor(rate_hz: float) -> int:
    return int(round(LOOP_RATE_HZ / rate_hz))


def _phi(tau_s: float, rate_hz: float) -> float:
    return math.exp(-1.0 / (rate_hz * tau_s))


class Sensors:
    """Sensor layer of one run: ``reset(truth)`` at the start, then
    ``sense(truth) -> Measurement`` once per 120 Hz step.

    Parameters
    ----------
    config : the sensor set (:func:`dlc.sensors.sensor_config`)
    seed : the run's seed, 0 … 2**31−1

    Attributes
    ----------
    config, seed
    exact : True for an exact set (``ideal``): :meth:`sense` returns ``truth`` itself
    """

    def __init__(self, config: SensorConfig, seed: int = 0):
        if not isinstance(config, SensorConfig):
            raise ValueError(f"config must be a SensorConfig, got {type(config).__name__}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed <= 2**31 - 1:
            raise ValueError(f"seed must be an integer 0 … 2147483647, got {seed!r}")
        self.config = config
        self.seed = int(seed)
        self.exact = config.is_exact
        seeds = dict(zip(CHANNELS, np.random.SeedSequence([self.seed, config.stream]).spawn(len(CHANNELS))))
        c = config
        ch: dict[str, Channel] = {}
        for name, vane in (("alpha", c.alpha_vane), ("beta", c.beta_vane)):
            ch[name] = Channel(seeds[name], _divisor(vane.rate_hz), lag_coefficient(vane.lag_s, _DT_S),
                               gain=(1.0 + vane.scale_error) * vane.upwash_factor / vane.upwash_correction,
                               bias=vane.bias_deg * _DEG, bias_sd=vane.bias_sd_deg * _DEG,
                               noise_sd=vane.noise_sd_deg * _DEG, quant=vane.quant_deg * _DEG)
        ps = c.pitot_static
        div = _divisor(ps.rate_hz)
        ch["speed"] = Channel(seeds["speed"], div, lag_coefficient(ps.lag_s, _DT_S), gain=1.0 + ps.speed_scale_error,
                              bias=ps.speed_bias_mps, bias_sd=ps.speed_bias_sd_mps, noise_sd=ps.speed_noise_sd_mps,
                              quant=ps.speed_quant_mps)
        ch["altitude"] = Channel(seeds["altitude"], div, lag_coefficient(ps.altitude_lag_s, _DT_S),
                                 bias=ps.altitude_bias_m, bias_sd=ps.altitude_bias_sd_m,
                                 noise_sd=ps.altitude_noise_sd_m, quant=ps.altitude_quant_m)
        ins = c.ins
        div, a = _divisor(ins.rate_hz), lag_coefficient(ins.lag_s, _DT_S)
        phi_att = _phi(ins.attitude_drift_time_s, ins.rate_hz)
        for name, noise, drift, wrap in (("theta", ins.attitude_noise_sd_deg, ins.attitude_drift_sd_deg, False),
                                         ("phi", ins.attitude_noise_sd_deg, ins.attitude_drift_sd_deg, True),
                                         ("psi", ins.heading_noise_sd_deg, ins.heading_drift_sd_deg, True)):
            ch[name] = Channel(seeds[name], div, a, noise_sd=noise * _DEG, quant=ins.attitude_quant_deg * _DEG,
                               drift_sd=drift * _DEG, drift_phi=phi_att, wrap=wrap)
        phi_rate = _phi(ins.rate_drift_time_s, ins.rate_hz)
        for name in ("p", "q", "r"):
            ch[name] = Channel(seeds[name], div, a, gain=1.0 + ins.rate_scale_error,
                               bias_sd=ins.rate_bias_sd_dph * _DEG / 3600.0, noise_sd=ins.rate_noise_sd_dps * _DEG,
                               quant=ins.rate_quant_dps * _DEG, drift_sd=ins.rate_drift_sd_dps * _DEG,
                               drift_phi=phi_rate)
        phi_vel = _phi(ins.velocity_drift_time_s, ins.rate_hz)
        for name, noise, drift in (("ground_speed", ins.velocity_noise_sd_mps, ins.velocity_drift_sd_mps),
                                   ("cross_velocity", ins.velocity_noise_sd_mps, ins.velocity_drift_sd_mps),
                                   ("vertical_speed", ins.vertical_noise_sd_mps, ins.vertical_drift_sd_mps)):
            ch[name] = Channel(seeds[name], div, a, noise_sd=noise, drift_sd=drift, drift_phi=phi_vel)
        ch["nz"] = Channel(seeds["nz"], div, a, bias_sd=ins.nz_bias_sd_g, noise_sd=ins.nz_noise_sd_g,
                           quant=ins.nz_quant_g)
        ra = c.radar_altimeter
        ch["height_agl"] = Channel(seeds["height_agl"], _divisor(ra.rate_hz), lag_coefficient(ra.lag_s, _DT_S),
                                   bias=ra.bias_m, bias_sd=ra.bias_sd_m, noise_sd=ra.noise_sd_m, quant=ra.quant_m)
        self.channels = ch
        self._sense = tuple(ch[n].sense for n in CHANNELS)  # bound methods, in CHANNELS order
        self._ra = ch["height_agl"]
        self._ra_n0_sq = ra.noise_sd_m ** 2
        self._ra_pct = ra.noise_percent / 100.0
        self._ra_max = ra.max_height_m
        self._l_alpha = c.alpha_vane.lever_arm_m
        self._l_beta = c.beta_vane.lever_arm_m
        # failures: field → (kind, time); several on one field: the earliest wins
        fail: dict[str, tuple[str, float]] = {}
        for f in sorted(c.failures, key=lambda f: f.time_s):
            for name in f.fields:
                fail.setdefault(name, (f.kind, f.time_s))
        self._failures = fail
        self._stuck: dict[str, float] = {}
        self._fields = tuple(Measurement.__slots__)
        self._started = False
        # the compiled step (dlc.sensors.kernel): parameters and state, pre-drawn normals, values
        nc = len(CHANNELS)
        self._C = np.zeros((nc, _K_N_COLUMNS))
        for c, name in enumerate(CHANNELS):
            h = ch[name]
            self._C[c, :8] = (h.a, h.gain, h.noise_sd, h.quant, h.drift_phi, h.drift_c, float(h.wrap), h.divisor)
        self._WN = np.zeros((2, nc, BUFFER))
        self._idx = np.zeros((nc, 2), dtype=np.int64)
        self._rngs: list = []
        self._XO = np.zeros((2, len(self._fields)))
        self._XO[1, :3] = (self._l_alpha, self._l_beta, self._ra_max)
        self._O = self._XO[0]
        self._ra_c = CHANNELS.index("height_agl")

    # ------------------------------------------------------------------
    def reset(self, truth: Measurement) -> None:
        """Start the run at ``truth``: every stream restarts from the seed, the
        per-run biases and initial drifts are drawn, the lags settle on ``truth``."""
        self._stuck = {}
        self._started = True
        if self.exact:
            return
        ch = self.channels
        alpha_v, beta_v = self._vane_angles(truth)
        ch["alpha"].reset(alpha_v)
        ch["beta"].reset(beta_v)
        ch["speed"].reset(truth.speed_mps)
        ch["altitude"].reset(truth.altitude_m)
        ch["theta"].reset(truth.theta_rad)
        ch["phi"].reset(truth.phi_rad)
        ch["psi"].reset(truth.psi_rad)
        ch["p"].reset(truth.p_radps)
        ch["q"].reset(truth.q_radps)
        ch["r"].reset(truth.r_radps)
        ch["ground_speed"].reset(truth.ground_speed_mps)
        ch["cross_velocity"].reset(0.0)
        ch["vertical_speed"].reset(truth.vertical_speed_mps)
        ch["nz"].reset(truth.nz_g)
        ch["height_agl"].reset(truth.altitude_agl_m)
        self._load_kernel_state()

    def _load_kernel_state(self) -> None:
        """Copy the channels' state after their reset (lag state, per-run bias, initial drift)
        into the compiled step's arrays and pre-draw each stream's next normals: the values
        the channel's own ``_Normals`` would give next (its unused block, then its Generator)."""
        C, W, N = self._C, self._WN[0], self._WN[1]
        self._idx[:] = 0
        self._rngs = []
        for c, name in enumerate(CHANNELS):
            h = self.channels[name]
            C[c, 8:] = (h.y, h.hold, h.left, h.drift, h.bias)
            streams = []
            for buf, nrm, used in ((W, h._drift_w, h.drift_c > 0.0),
                                   (N, h._noise, h.noise_sd > 0.0 or (c == self._ra_c and self._ra_pct > 0.0))):
                rest = nrm.buf[nrm.i:]
                if not used:  # this stream is never drawn from
                    buf[c] = 0.0
                    streams.append(None)
                    continue
                # a copy of the stream where the channel's own would go on (the channel's is left
                # as it is: Channel.sense stays usable as the reference)
                rng = np.random.default_rng(nrm.seed) if nrm.rng is None else copy.deepcopy(nrm.rng)
                k = len(rest)
                buf[c, :k] = rest
                buf[c, k:] = rng.standard_normal(BUFFER - k)
                streams.append(rng)
            self._rngs.append(streams)

    def _refill(self) -> None:
        """Move each nearly used-up buffer's unused normals to its front and draw the rest
        from that stream's Generator (the stream goes on unchanged)."""
        for c, (rw, rn) in enumerate(self._rngs):
            for j, (buf, rng) in enumerate(((self._WN[0], rw), (self._WN[1], rn))):
                i = int(self._idx[c, j])
                if rng is None or i < BUFFER // 2:
                    continue
                k = BUFFER - i
                buf[c, :k] = buf[c, i:].copy()
                buf[c, k:] = rng.standard_normal(BUFFER - k)
                self._idx[c, j] = 0

    def _vane_angles(self, m: Measurement) -> tuple[float, float]:
        """The local flow angles at the vanes: body air velocity from V, α, β
        (u = V cos α cos β, v = V sin β, w = V sin α cos β) plus ω × r of the
        vane station r = (l, 0, 0): (0, r·l, −q·l)."""
        v_t = m.speed_mps
        ca, sa = math.cos(m.alpha_rad), math.sin(m.alpha_rad)
        cb, sb = math.cos(m.beta_rad), math.sin(m.beta_rad)
        u, v, w = v_t * ca * cb, v_t * sb, v_t * sa * cb
        if v_t < 1.0:  # no flow: the vanes read the undisturbed angles
            return m.alpha_rad, m.beta_rad
        w_a = w - m.q_radps * self._l_alpha
        w_b = w - m.q_radps * self._l_beta
        v_b = v + m.r_radps * self._l_beta
        return math.atan2(w_a, u), math.atan2(v_b, math.sqrt(u * u + w_b * w_b))

    def sense(self, truth: Measurement) -> Measurement:
        """The sensed Measurement of this 120 Hz step (``truth`` itself for an
        exact set). Failed outputs are held (``stuck``) or NaN from their time on.
        Without a :meth:`reset` before, the first call resets on ``truth``."""
        if self.exact:
            return truth
        if not self._started:
            self.reset(truth)
        if self._ra_pct > 0.0:
            self._C[self._ra_c, _K_NOISE_SD] = math.sqrt(self._ra_n0_sq + (self._ra_pct * truth.altitude_agl_m) ** 2)
        if _sense_step(self._XO, self._C, self._WN, self._idx, *_TRUTH(truth)):
            self._refill()
        values = self._O.tolist()
        values[25] = truth.weight_on_wheels
        if self._failures:
            self._apply_failures(truth.t_s, values)
        return _make_measurement(values)

    def _sense_python(self, truth: Measurement) -> Measurement:
        """:meth:`sense` through the Python channels (the reference of the compiled step,
        ``tests/sensors_test.py``; it advances the channels' own state and streams, not the
        compiled step's: use one or the other for a run)."""
        if self.exact:
            return truth
        (s_alpha, s_beta, s_speed, s_alt, s_theta, s_phi, s_psi, s_p, s_q, s_r, s_gs, s_cross, s_vs, s_nz,
         s_agl) = self._sense
        alpha_v, beta_v = self._vane_angles(truth)
        alpha = s_alpha(alpha_v)
        beta = s_beta(beta_v)
        v_true = truth.speed_mps
        speed = s_speed(v_true)
        if v_true > 0.1:
            ratio = speed / v_true
            mach, qbar = truth.mach * ratio, truth.qbar_pa * ratio * ratio
        else:
            mach, qbar = truth.mach, truth.qbar_pa
        altitude = s_alt(truth.altitude_m)
        theta = s_theta(truth.theta_rad)
        phi = s_phi(truth.phi_rad)
        psi = s_psi(truth.psi_rad)
        p = s_p(truth.p_radps)
        q = s_q(truth.q_radps)
        r = s_r(truth.r_radps)
        gs_true, vs_true = truth.ground_speed_mps, truth.vertical_speed_mps
        gs = s_gs(gs_true)
        e_cross = s_cross(0.0)
        vs = s_vs(vs_true)
        track = truth.track_rad + math.atan2(e_cross, gs) if gs > 0.1 else truth.track_rad
        gamma = truth.gamma_rad + math.atan2(vs, gs) - math.atan2(vs_true, gs_true)
        nz = s_nz(truth.nz_g)
        h = truth.altitude_agl_m
        if self._ra_pct > 0.0:
            self._ra.noise_sd = math.sqrt(self._ra_n0_sq + (self._ra_pct * h) ** 2)
        agl = s_agl(h)
        if not h <= self._ra_max:
            agl = _NAN
        values = [truth.t_s, alpha, beta, q, p, r, theta, phi, psi, gamma, track, speed, gs, mach, qbar, altitude,
                  agl, vs, truth.north_m, truth.east_m, nz, truth.alpha_trim_rad, truth.canard_rad,
                  truth.elevator_rad, truth.throttle_norm, truth.weight_on_wheels]
        if self._failures:
            self._apply_failures(truth.t_s, values)
        return _measurement(values)

    def _apply_failures(self, t_s: float, values: list) -> None:
        index = self._fields.index
        for name, (kind, time_s) in self._failures.items():
            if not t_s >= time_s:
                continue
            i = index(name)
            if kind == "nan":
                values[i] = _NAN
            else:
                values[i] = self._stuck.setdefault(name, values[i])


_EXPECTED_FIELDS = (
    "t_s", "alpha_rad", "beta_rad", "q_radps", "p_radps", "r_radps", "theta_rad", "phi_rad", "psi_rad", "gamma_rad",
    "track_rad", "speed_mps", "ground_speed_mps", "mach", "qbar_pa", "altitude_m", "altitude_agl_m",
    "vertical_speed_mps", "north_m", "east_m", "nz_g", "alpha_trim_rad", "canard_rad", "elevator_rad",
    "throttle_norm", "weight_on_wheels")
from operator import attrgetter as _attrgetter  # noqa: E402

_TRUTH = _attrgetter(*_EXPECTED_FIELDS[:-1])  # the floats of a Measurement
if tuple(Measurement.__slots__) != _EXPECTED_FIELDS or not set(SENSED_FIELDS) <= set(_EXPECTED_FIELDS):
    raise ImportError("dlc.laws.base.Measurement fields changed: update dlc.sensors.suite.Sensors.sense")
