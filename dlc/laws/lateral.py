"""Lateral law: roll-rate command, wings level and track/heading hold (120 Hz).

Inner loops (the ADMIRE lateral CAS structure and its approach-case gains,
``docs/FCS.md`` §3 and §7, M 0.28 at 600 m, not scheduled)::

    p_ref = p_cmd / (0.25 s + 1)                         (roll-mode model)
    u_p   = groll (p_ref − p) − fg p_cmd + I_p           (groll 0.4167, fg −0.241)
    İ_p   = k_i (p_ref − p)                              (ours: roll-rate integral, anti-windup)
    aileron = 0.5 u_p                                    (left elevons +, right −)
    β̇_est = p sin α − r cos α + (g/V) sin φ,  washed out 5 s/(5 s + 1)
    u_β   = gbeta (β_cmd − β) − dgbeta WO(β̇_est) + gari u_p   (6.882, 4.335, −0.2255)
    rudder = 0.5 u_β,   β_cmd = −5° · pedal

Outer loops (ours):

* roll stick deflected (|stick| > ``stick_deadband``): p_cmd = stick ·
  ``roll_rate_max_dps``;
* stick released: first wings level (φ_cmd = 0) until |φ| < ``capture_bank_deg``
  and |p| < ``capture_rate_dps``; then the track (ground track,
  ``Measurement.track_rad``) or the heading at that moment is captured and held:
  φ_cmd = clip(K_χ · wrap(χ_ref − χ), ±``bank_max_deg``),
  p_cmd = clip(K_φ (φ_cmd − φ), ±``roll_rate_max_dps``).
  Holding the ground-track angle needs no integrator in a steady crosswind:
  χ̇ = g tan φ / V_g, so zero track error means zero bank and the aircraft
  crabs into the wind (the rudder holds β ≈ 0). :meth:`LateralLaw.set_track`
  sets the held track (e.g. the runway heading).

The roll-rate integral ``I_p`` (ours, issue 9) makes the roll-rate loop type 1: a
constant rolling-moment disturbance (one elevon pair stuck while DLC moves the
others) is trimmed out instead of leaving p_ref − p ≠ 0, which the bank loop turned
into a standing bank of φ = −p_cmd/K_φ (the wings-level capture then never happened).
It integrates only with the stick released (wings level and track hold: there the
pilot does not close the loop; during a commanded roll the pilot does, and the
roll response stays today's). Anti-windup: it holds while the aileron command is on
its limit in the direction the error would drive it, on the ground (weight on
wheels) and on invalid measurements; |I_p| ≤ 2 · ``roll_integral_max_deg`` (u_p units: aileron = u_p/2).

The law never imports JSBSim; it commands ``aileron_rad`` and ``rudder_rad``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from dlc.laws.base import Commands, Measurement, PilotInput, check_number, check_rate_hz, slots_constructor

G_MPS2 = 9.80665
HOLD_MODES = ("track", "heading")
_MODE_CODE = {"roll": 0.0, "level": 1.0, "hold": 2.0}
#: Commands(None, None, aileron, rudder, None) through its slots (hot path)
_commands = slots_constructor(Commands)
_sin, _cos, _atan2, _degrees, _isfinite = math.sin, math.cos, math.atan2, math.degrees, math.isfinite


def wrap_pi(a: float) -> float:
    """Angle wrapped to (−π, π]."""
    return math.atan2(math.sin(a), math.cos(a))


@dataclass(frozen=True)
class LateralConfig:
    """Lateral law tuning.

    Attributes
    ----------
    roll_rate_max_dps : roll rate at full roll stick [deg/s], (0, 180] (ours 90;
        ADMIRE's CAS gives 180 at 80 N)
    stick_deadband : |roll stick| below this counts as released, [0, 0.5]
    hold : ``"track"`` (ground track, default) or ``"heading"``
    k_track_per_s : bank per track error K_χ [rad bank / rad error], (0, 20];
        2.5 gives a track time constant of about V/(g K_χ) = 3.9 s at 95 m/s
    k_bank_per_s : roll rate per bank error K_φ [1/s], (0, 20]
    bank_max_deg : bank limit of the track hold [deg], (0, 60]
    capture_bank_deg, capture_rate_dps : wings-level capture window
    groll, fg, gbeta, dgbeta, gari : ADMIRE CAS gains at the approach case
    pedal_beta_deg : β command at full pedal [deg] (sign: pedal right → β negative)
    rate_hz : update rate [Hz] dividing 120
    aileron_max_deg, rudder_max_deg : command limits [deg]
    roll_integral_gain_per_s : k_i of the roll-rate integral [rad u_p per rad], [0, 5];
        0 switches it off (today's law). 0.1: integral time groll/k_i ≈ 4 s, ten times
        the roll-mode time constant of the CAS model (0.25 s), so rolls are unchanged
    roll_integral_max_deg : limit of the integral's aileron share [deg], [0, 30]
    """

    roll_rate_max_dps: float = 90.0
    stick_deadband: float = 0.02
    hold: str = "track"
    k_track_per_s: float = 2.5
    k_bank_per_s: float = 1.5
    bank_max_deg: float = 25.0
    capture_bank_deg: float = 3.0
    capture_rate_dps: float = 3.0
    groll: float = 0.4167
    fg: float = -0.2410
    gbeta: float = 6.882
    dgbeta: float = 4.335
    gari: float = -0.2255
    pedal_beta_deg: float = 5.0
    rate_hz: float = 120.0
    aileron_max_deg: float = 28.72
    rudder_max_deg: float = 30.0
    roll_integral_gain_per_s: float = 0.1
    roll_integral_max_deg: float = 15.0

    def __post_init__(self):
        def chk(name, lo, hi, lo_open=False):
            check_number(name, getattr(self, name), lo, hi, lo_open)

        chk("roll_rate_max_dps", 0.0, 180.0, True)
        chk("stick_deadband", 0.0, 0.5)
        if self.hold not in HOLD_MODES:
            raise ValueError(f"hold must be one of {HOLD_MODES}, got {self.hold!r}")
        chk("k_track_per_s", 0.0, 20.0, True)
        chk("k_bank_per_s", 0.0, 20.0, True)
        chk("bank_max_deg", 0.0, 60.0, True)
        chk("capture_bank_deg", 0.0, 30.0, True)
        chk("capture_rate_dps", 0.0, 30.0, True)
        for n in ("groll", "fg", "gbeta", "dgbeta", "gari"):
            chk(n, -50.0, 50.0)
        chk("pedal_beta_deg", 0.0, 15.0)
        chk("aileron_max_deg", 0.0, 30.0, True)
        chk("rudder_max_deg", 0.0, 30.0, True)
        chk("roll_integral_gain_per_s", 0.0, 5.0)
        chk("roll_integral_max_deg", 0.0, 30.0)
        check_rate_hz(self.rate_hz)


class LateralLaw:
    """Roll-rate command / wings level / track hold (a :class:`dlc.laws.base.Law`).

    Attributes
    ----------
    mode : ``"roll"`` (stick deflected), ``"level"`` (rolling wings level),
        ``"hold"`` (track/heading hold)
    track_ref_rad : the held track (or heading) [rad]
    invalid_count : updates with a non-finite measurement (commands held)
    """

    def __init__(self, config: LateralConfig | None = None, name: str = "lateral"):
        self.config = config if config is not None else LateralConfig()
        if not isinstance(self.config, LateralConfig):
            raise ValueError(f"config must be a LateralConfig, got {type(self.config).__name__}")
        self.name = name
        self.rate_hz = float(self.config.rate_hz)
        self.dt_s = 1.0 / self.rate_hz
        self.invalid_count = 0
        self._engaged = False
        self._bind()
        self._zero()

    def _bind(self) -> None:
        """The per-update constants of :attr:`config` and the rate (the same floats the
        update used to compute on every call)."""
        cfg = self.config
        a = math.exp(-self.dt_s / 0.25)
        aw = math.exp(-self.dt_s / 5.0)
        self._c = (cfg.hold == "track", cfg.stick_deadband, math.radians(cfg.roll_rate_max_dps),
                   cfg.capture_bank_deg, cfg.capture_rate_dps, cfg.k_track_per_s, math.radians(cfg.bank_max_deg),
                   cfg.k_bank_per_s, a, 1 - a, cfg.groll, cfg.fg, aw, 1 - aw, -math.radians(cfg.pedal_beta_deg),
                   cfg.gbeta, cfg.dgbeta, cfg.gari, math.radians(cfg.aileron_max_deg),
                   math.radians(cfg.rudder_max_deg), cfg.roll_integral_gain_per_s,
                   2.0 * math.radians(cfg.roll_integral_max_deg), self.dt_s)

    def _zero(self):
        self.mode = "hold"
        self.track_ref_rad = 0.0
        self.p_ref = 0.0
        self.wo_state = 0.0  # washout filter state (low-passed β̇_est)
        self.p_cmd = 0.0
        self.phi_cmd = 0.0
        self.aileron = 0.0
        self.rudder = 0.0
        self.roll_integral = 0.0  # I_p [rad, u_p units]

    def _chi(self, meas: Measurement) -> float:
        return meas.track_rad if self.config.hold == "track" else meas.psi_rad

    def set_track(self, track_rad: float) -> None:
        """Hold this track (or heading) [rad] from now on (switches to hold)."""
        if not math.isfinite(track_rad):
            raise ValueError(f"track_rad must be finite, got {track_rad!r}")
        self.track_ref_rad = wrap_pi(float(track_rad))
        self.mode = "hold"

    def reset(self, meas: Measurement) -> None:
        """Engage: hold the current track (wings level first if banked)."""
        self._bind()
        self._zero()
        chi = self._chi(meas)
        if not math.isfinite(chi):
            raise ValueError(f"cannot engage the lateral law on a non-finite {self.config.hold}")
        self.track_ref_rad = wrap_pi(chi)
        phi = meas.phi_rad if math.isfinite(meas.phi_rad) else 0.0
        self.mode = "hold" if abs(math.degrees(phi)) < self.config.capture_bank_deg else "level"
        self.wo_state = self._beta_dot_est(meas) if math.isfinite(self._beta_dot_est(meas)) else 0.0
        self._engaged = True

    @staticmethod
    def _beta_dot_est(m: Measurement) -> float:
        V = max(m.speed_mps, 1.0)
        return m.p_radps * math.sin(m.alpha_rad) - m.r_radps * math.cos(m.alpha_rad) + G_MPS2 / V * math.sin(m.phi_rad)

    def update(self, meas: Measurement, pilot: PilotInput) -> Commands:
        if not self._engaged:
            self.reset(meas)
        (track_hold, deadband, pmax, cap_bank, cap_rate, k_track, bmax, k_bank, a, a1, groll, fg, aw, aw1,
         beta_per_pedal, gbeta, dgbeta, gari, amax, rmax, k_i, imax, dt) = self._c
        p, r, phi, beta, alpha, V = (meas.p_radps, meas.r_radps, meas.phi_rad, meas.beta_rad, meas.alpha_rad,
                                     meas.speed_mps)
        chi = meas.track_rad if track_hold else meas.psi_rad
        if not (_isfinite(p) and _isfinite(r) and _isfinite(phi) and _isfinite(beta) and _isfinite(alpha)
                and _isfinite(V) and _isfinite(chi)):
            self.invalid_count += 1
            return self._commands()
        stick = pilot.roll_stick
        if not _isfinite(stick):
            stick = 0.0
        stick = -1.0 if -1.0 > stick else stick  # min(max(stick, -1), 1)
        stick = 1.0 if 1.0 < stick else stick
        if abs(stick) > deadband:
            self.mode = "roll"
            p_cmd = stick * pmax
        else:
            mode = self.mode
            if mode == "roll":
                mode = self.mode = "level"
            if mode == "level":
                self.phi_cmd = 0.0
                if abs(_degrees(phi)) < cap_bank and abs(_degrees(p)) < cap_rate:
                    mode = self.mode = "hold"
                    self.track_ref_rad = _atan2(_sin(chi), _cos(chi))
            if mode == "hold":
                e = self.track_ref_rad - chi
                x = k_track * _atan2(_sin(e), _cos(e))
                x = -bmax if -bmax > x else x
                self.phi_cmd = bmax if bmax < x else x
            x = k_bank * (self.phi_cmd - phi)
            x = -pmax if -pmax > x else x
            p_cmd = pmax if pmax < x else x
        self.p_cmd = p_cmd
        # roll CAS (FCS.md §3): command lag 0.25 s, exact discretisation
        p_ref = self.p_ref = a * self.p_ref + a1 * p_cmd
        e_p = p_ref - p
        u_p = groll * e_p - fg * p_cmd + self.roll_integral
        # yaw: β loop, washed-out β̇ damper, aileron-rudder interconnect (β̇_est as _beta_dot_est)
        bd = p * _sin(alpha) - r * _cos(alpha) + G_MPS2 / (V if V > 1.0 else 1.0) * _sin(phi)
        wo = self.wo_state = aw * self.wo_state + aw1 * bd
        bd_wo = bd - wo  # 5s/(5s+1)
        pedal = pilot.pedal
        if not _isfinite(pedal):
            pedal = 0.0
        pedal = -1.0 if -1.0 > pedal else pedal
        beta_cmd = beta_per_pedal * (1.0 if 1.0 < pedal else pedal)
        u_b = gbeta * (beta_cmd - beta) - dgbeta * bd_wo + gari * u_p
        x = 0.5 * u_p
        x = -amax if -amax > x else x
        self.aileron = amax if amax < x else x
        x = 0.5 * u_b
        x = -rmax if -rmax > x else x
        self.rudder = rmax if rmax < x else x
        # roll-rate integral, for the next update (anti-windup: hold on the aileron limit
        # in the direction of the error, and with weight on wheels)
        if k_i > 0.0 and not meas.weight_on_wheels and self.mode != "roll":
            pushing = (0.5 * u_p >= amax and e_p > 0.0) or (0.5 * u_p <= -amax and e_p < 0.0)
            if not pushing:
                x = self.roll_integral + dt * k_i * e_p
                x = -imax if -imax > x else x
                self.roll_integral = imax if imax < x else x
        return _commands(None, None, float(self.aileron), float(self.rudder), None)

    def _commands(self) -> Commands:
        return _commands(None, None, float(self.aileron), float(self.rudder), None)

    def telemetry(self) -> dict:
        return {
            "lat_track_ref_rad": self.track_ref_rad,
            "lat_phi_cmd_rad": self.phi_cmd,
            "lat_p_cmd_radps": self.p_cmd,
            "lat_mode_code": _MODE_CODE[self.mode],
            "lat_roll_integral_rad": self.roll_integral,
        }
