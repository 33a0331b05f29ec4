"""The high-frequency part of the wind's angle of attack from the normal accelerometer
(issue 14, the MPC on sensed signals; ``MPCConfig.nz_wind``, docs/mpc.md).

The vane's wind α (:class:`dlc.laws.estimation.WindAlphaEstimator`, α_vane − α̂_ground
low-passed with τ) arrives late: the vane's lag and the low-pass. The accelerometer sees a
gust's lift at once: linearised about the engage point, the normal load factor at the c.g.
is the aerodynamic (and thrust) normal force over the weight,

    Δn_z = −(V/g) (Z_α Δα_air + Z_q q + Z_δ Δδ + Z_V ΔV),

with Z the aerodynamic coefficients of the model's α̇ row (α̇ = q + Z_α α + Z_q q + Z_δ δ +
Z_V V + gravity; Stevens & Lewis, *Aircraft Control and Simulation*, 3rd ed., §2.4 / §4.5:
n_z = (V/g)(q − α̇) + cos γ in the short period), so

    α_air,nz = −(g Δn_z / V + Z_q q + Z_δ Δδ + Z_V ΔV) / Z_α,   α_w,nz = α_air,nz − α̂_ground.

The blend is complementary with the vane's low-pass LP_τ (the same τ):

    α̂_w = LP_τ(α_vane − α̂_ground) + (1 − LP_τ) LP_n(α_w,nz),

the vane below 1/(2πτ), the accelerometer above it (LP_n: a short smoothing of the
accelerometer's noise, ``lag_s``). Constants of α_w,nz (the engage offsets, an n_z bias) do
not pass the high-pass, so only the changes since the first sample are used.
"""

from __future__ import annotations

import math

from dlc.laws.estimation import G0_MPS2, Lowpass2, first_order_lowpass


def nz_alpha_coefficients(model) -> tuple[float, float, float, float, float]:
    """(Z_α, Z_q, Z_δc, Z_δe, Z_V) of the continuous design ``model`` (a
    :class:`dlc.linear_model.LinearModel` with states ``alpha_rad``, ``q_radps`` and inputs
    ``canard_rad``, ``elevator_rad``; ``speed_mps`` optional): the α̇ row's aerodynamic part
    [1/s, -, 1/s, 1/s, 1/m]. Z_q is the α̇ row's q entry less the kinematic 1; Z_V the speed entry
    less the gravity term ∂(g cos γ / V)/∂V = −g cos γ / V² (the accelerometer does not see gravity)."""
    s, u = model.state_names, model.input_names
    ia, iq = s.index("alpha_rad"), s.index("q_radps")
    row, brow = model.A[ia], model.B[ia]
    z_v = 0.0
    if "speed_mps" in s:
        op = dict(model.operating_point)
        v = float(op.get("speed_mps", 95.0))
        gam = float(op.get("gamma_rad", 0.0))
        z_v = float(row[s.index("speed_mps")]) + G0_MPS2 * math.cos(gam) / (v * v)
    return (float(row[ia]), float(row[iq]) - 1.0, float(brow[u.index("canard_rad")]),
            float(brow[u.index("elevator_rad")]), z_v)


class NzWindAlpha:
    """Complementary high-frequency wind α from n_z (module notes).

    Parameters
    ----------
    coefficients : (Z_α, Z_q, Z_δc, Z_δe, Z_V) from :func:`nz_alpha_coefficients` (Z_α < 0)
    tau_s : the vane low-pass' time constant [s] (the crossover; the
        :class:`~dlc.laws.estimation.WindAlphaEstimator`'s τ)
    dt_s : update interval [s]
    lag_s : first-order smoothing of the n_z path [s] (0 = none)
    cutoff_hz : in place of ``lag_s``, a second-order Butterworth smoothing of the n_z path at this
        cut-off [Hz] (0 = the first-order ``lag_s``): the same low-frequency delay as a first-order
        lag of √2/(2π f_c), with the noise above f_c cut at 40 dB/decade instead of 20
    surface_lag_s : the accelerometer's own lag [s] (the INS ``lag_s``), put on the measured
        surface positions so that their lift term matches the n_z it is taken from (0 = none)

    Attributes
    ----------
    alpha_wind_hf_rad : the last high-frequency part added to the vane's estimate [rad]
    """

    def __init__(self, coefficients, tau_s: float, dt_s: float, lag_s: float = 0.0, surface_lag_s: float = 0.0,
                 cutoff_hz: float = 0.0):
        z = tuple(float(c) for c in coefficients)
        if len(z) != 5 or not all(math.isfinite(c) for c in z) or not z[0] < 0.0:
            raise ValueError(f"coefficients must be 5 finite values with Z_alpha < 0, got {coefficients!r}")
        if not (math.isfinite(tau_s) and tau_s > 0.0 and math.isfinite(dt_s) and dt_s > 0.0):
            raise ValueError(f"tau_s and dt_s must be > 0, got {tau_s!r}, {dt_s!r}")
        for name, v in (("lag_s", lag_s), ("surface_lag_s", surface_lag_s), ("cutoff_hz", cutoff_hz)):
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"{name} must be >= 0, got {v!r}")
        self.z_alpha, self.z_q, self.z_dc, self.z_de, self.z_v = z
        # the vane's low-pass (Tustin, dlc.laws.estimation.first_order_lowpass): 1 − LP is its complement
        self._b0, self._b1, self._a1 = first_order_lowpass(float(tau_s), float(dt_s))
        self._a_n = math.exp(-dt_s / lag_s) if lag_s > 0.0 else 0.0
        self.cutoff_hz, self.dt_s = float(cutoff_hz), float(dt_s)
        self._a_s = math.exp(-dt_s / surface_lag_s) if surface_lag_s > 0.0 else 0.0
        self.reset()

    def reset(self) -> None:
        """Restart: the next sample is the reference (its high-frequency part is 0)."""
        self._ref = None
        self._dc = self._de = 0.0
        self._x_n = 0.0
        self._lp2 = Lowpass2(self.cutoff_hz, self.dt_s) if self.cutoff_hz > 0.0 else None
        self._lp = 0.0
        self._lp_in = 0.0
        self.alpha_wind_hf_rad = 0.0

    def update(self, alpha_wind_lp_rad: float, nz_g: float, q_radps: float, canard_rad: float,
               elevator_rad: float, speed_mps: float, alpha_ground_rad: float) -> float:
        """One step: the vane's low-passed wind α plus the n_z path's high-pass [rad]. A
        non-finite input holds the last high-frequency part."""
        fin = math.isfinite
        if not (fin(nz_g) and fin(q_radps) and fin(canard_rad) and fin(elevator_rad) and fin(speed_mps)
                and fin(alpha_ground_rad)) or speed_mps <= 1.0:
            return alpha_wind_lp_rad + self.alpha_wind_hf_rad
        if self._ref is None:
            self._ref = (nz_g, q_radps, canard_rad, elevator_rad, speed_mps, alpha_ground_rad)
        n0, _q0, c0, e0, v0, g0 = self._ref
        a = self._a_s  # the surfaces through the accelerometer's lag
        self._dc = a * self._dc + (1.0 - a) * (canard_rad - c0)
        self._de = a * self._de + (1.0 - a) * (elevator_rad - e0)
        # α_air change from n_z, minus the ground α change: the wind α change the accelerometer sees
        a_air = -(G0_MPS2 * (nz_g - n0) / speed_mps + self.z_q * q_radps + self.z_dc * self._dc
                  + self.z_de * self._de + self.z_v * (speed_mps - v0)) / self.z_alpha
        x = a_air - (alpha_ground_rad - g0)
        if self._lp2 is not None:
            self._x_n = self._lp2.update(x)
        else:
            self._x_n = self._a_n * self._x_n + (1.0 - self._a_n) * x
        self._lp = self._b0 * self._x_n + self._b1 * self._lp_in - self._a1 * self._lp
        self._lp_in = self._x_n
        self.alpha_wind_hf_rad = self._x_n - self._lp
        return alpha_wind_lp_rad + self.alpha_wind_hf_rad


class GroundAlphaLowpass:
    """First-order low-pass of the ground α̂ the accelerometer path subtracts
    (``MPCConfig.nz_wind_ground_tau_s``; issue 14, docs/mpc.md).

    α̂_ground = θ̂ − γ̂ carries the vertical channel's noise (γ̂ = ḣ̂/V) in the band the
    accelerometer's wind α is taken from, while the ground α itself moves little there (the
    law holds the path through a gust: α_w is the air's change, not the aircraft's). Its change
    enters :class:`NzWindAlpha` only through the high-pass, so a low-pass here takes that noise
    out of the feed-forward and leaves the vane's and the accelerometer's parts as they are.
    Exact discretisation of 1/(τ s + 1) at ``dt_s``; starts on its first finite input; a
    non-finite input passes through (:class:`NzWindAlpha` holds on it).
    """

    def __init__(self, tau_s: float, dt_s: float):
        if not (math.isfinite(tau_s) and tau_s > 0.0 and math.isfinite(dt_s) and dt_s > 0.0):
            raise ValueError(f"tau_s and dt_s must be > 0, got {tau_s!r}, {dt_s!r}")
        self._a = math.exp(-float(dt_s) / float(tau_s))
        self.reset()

    def reset(self) -> None:
        """Restart: the next finite input is the filter's state."""
        self._x = math.nan

    def update(self, alpha_ground_rad: float) -> float:
        """One step: the low-passed ground α [rad]."""
        if not math.isfinite(alpha_ground_rad):
            return alpha_ground_rad
        if not math.isfinite(self._x):
            self._x = float(alpha_ground_rad)
        else:
            self._x = self._a * self._x + (1.0 - self._a) * alpha_ground_rad
        return self._x
