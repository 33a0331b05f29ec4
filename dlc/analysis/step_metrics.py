"""Step-response metrics of the thesis' tables 5.1–5.3.

Definitions (thesis §5.1; Tr is cut from the dump, we use 10–90 %):

* τ: time from the step start to the first time the response reaches 63 %
  of the final value;
* Tr: time between the first crossings of 10 % and 90 % of the final value;
* overshoot: (peak beyond the final value) / |final value| in percent
  (0 when the response never passes the final value);
* Ts: time from the step start after which the response stays within ±5 %
  of the final value (5 % of |final value|);
* peak |Δθ|: the largest |θ − θ(step start)| after the step start;
* saturation time: total time a surface is at a position limit or moving at
  its rate limit (per surface and either).

The final value is the commanded change of the reference (``final``) when
given, else the mean of the response over the last ``tail_s`` seconds.
All times are relative to ``t_step_s``. A metric that the response never
reaches is NaN.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class StepMetrics:
    """Metrics of one step response (see the module docstring).

    Attributes
    ----------
    final_value : the final value used (same unit as the response)
    tau_s : time to 63 % [s]
    rise_time_s : 10–90 % rise time [s]
    overshoot_pct : overshoot [%]
    settling_time_s : 5 % settling time [s]
    max_abs_dtheta_deg : peak |Δθ| after the step [deg] (NaN without θ)
    saturation_time_s : time any surface is position- or rate-saturated [s]
    canard_saturation_time_s, elevator_saturation_time_s : per surface [s]
    """

    final_value: float
    tau_s: float
    rise_time_s: float
    overshoot_pct: float
    settling_time_s: float
    max_abs_dtheta_deg: float = float("nan")
    saturation_time_s: float = float("nan")
    canard_saturation_time_s: float = float("nan")
    elevator_saturation_time_s: float = float("nan")

    def to_dict(self) -> dict:
        """JSON-ready dict (NaN → None)."""
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in asdict(self).items()}


def _first_crossing(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time ``y`` (normalised, starting near 0) reaches ``level``, linearly interpolated."""
    idx = np.nonzero(y >= level)[0]
    if idx.size == 0:
        return float("nan")
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    y0, y1 = y[i - 1], y[i]
    frac = (level - y0) / (y1 - y0) if y1 != y0 else 0.0
    return float(t[i - 1] + frac * (t[i] - t[i - 1]))


def step_metrics(t_s, y, t_step_s: float, *, final: float | None = None, theta_rad=None,
                 tail_s: float = 2.0, settle_band: float = 0.05) -> StepMetrics:
    """Metrics of the response ``y(t)`` to a step (or ramp) starting at ``t_step_s``.

    Parameters
    ----------
    t_s, y : time [s] and response (e.g. γ in deg), same length, t increasing
    t_step_s : time of the step start [s], inside ``t_s``
    final : the final value of the change ``y − y(t_step)``; default: mean
        over the last ``tail_s`` of the record
    theta_rad : optional θ [rad] for the peak |Δθ|
    tail_s : averaging window for the default final value [s]
    settle_band : settling band, fraction of |final| (0.05 = 5 %)

    Raises
    ------
    ValueError
        Mismatched or too short arrays, ``t_step_s`` outside the record, a
        zero final value.
    """
    t = np.asarray(t_s, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or t.shape != y.shape or t.size < 3:
        raise ValueError(f"t_s and y must be 1-D of the same length >= 3, got {t.shape} and {y.shape}")
    if not (t[0] <= t_step_s < t[-1]):
        raise ValueError(f"t_step_s must be inside the record [{t[0]}, {t[-1]}), got {t_step_s}")
    if not 0 < settle_band < 1:
        raise ValueError(f"settle_band must be in (0, 1), got {settle_band}")
    i0 = int(np.searchsorted(t, t_step_s, side="left"))
    i0 = min(i0, t.size - 2)
    y_ref = float(np.interp(t_step_s, t, y))
    tt = t[i0:] - t_step_s
    dy = y[i0:] - y_ref
    if final is None:
        tail = tt >= tt[-1] - tail_s
        final = float(np.mean(dy[tail]))
    final = float(final)
    if not math.isfinite(final) or final == 0.0:
        raise ValueError(f"final value must be finite and non-zero, got {final}")
    yn = dy / final  # normalised: 0 → 1
    tau = _first_crossing(tt, yn, 0.63)
    t10, t90 = _first_crossing(tt, yn, 0.10), _first_crossing(tt, yn, 0.90)
    rise = t90 - t10 if math.isfinite(t10) and math.isfinite(t90) else float("nan")
    overshoot = max(0.0, float(np.max(yn)) - 1.0) * 100.0
    outside = np.nonzero(np.abs(yn - 1.0) > settle_band)[0]
    if outside.size == 0:
        settle = 0.0
    elif outside[-1] == yn.size - 1:
        settle = float("nan")  # not settled within the record
    else:
        settle = float(tt[outside[-1] + 1])
    dtheta = float("nan")
    if theta_rad is not None:
        th = np.asarray(theta_rad, dtype=float)
        if th.shape != t.shape:
            raise ValueError(f"theta_rad must have the shape of t_s {t.shape}, got {th.shape}")
        th0 = float(np.interp(t_step_s, t, th))
        dtheta = float(np.degrees(np.max(np.abs(th[i0:] - th0))))
    return StepMetrics(final, tau, rise, overshoot, settle, dtheta)


def saturation_time(t_s, position_rad, lower_rad: float, upper_rad: float, rate_limit_radps: float,
                    *, t_start_s: float | None = None, pos_tol_rad: float = math.radians(0.05),
                    rate_frac: float = 0.97) -> float:
    """Total time [s] a surface is at a position limit (within ``pos_tol_rad``)
    or moving at ≥ ``rate_frac`` of its rate limit, from ``t_start_s`` on."""
    t = np.asarray(t_s, dtype=float)
    p = np.asarray(position_rad, dtype=float)
    if t.shape != p.shape or t.size < 2:
        raise ValueError(f"t_s and position_rad must have the same length >= 2, got {t.shape} and {p.shape}")
    rate = np.gradient(p, t)
    sat = (p <= lower_rad + pos_tol_rad) | (p >= upper_rad - pos_tol_rad) | (np.abs(rate) >= rate_frac * rate_limit_radps)
    dt = np.diff(t, append=t[-1])
    m = np.ones_like(t, dtype=bool) if t_start_s is None else t >= t_start_s
    return float(np.sum(dt[sat & m]))


def with_saturation(m: StepMetrics, t_s, canard_rad, elevator_rad, limits, t_start_s: float) -> StepMetrics:
    """``m`` with the saturation times filled from the surface positions
    (``limits`` a :class:`dlc.laws.lq.SurfaceLimits`)."""
    lo, hi = limits.lower_rad, limits.upper_rad
    t = np.asarray(t_s, dtype=float)
    c, e = np.asarray(canard_rad, dtype=float), np.asarray(elevator_rad, dtype=float)
    tc = saturation_time(t, c, lo[0], hi[0], limits.rate_radps, t_start_s=t_start_s)
    te = saturation_time(t, e, lo[1], hi[1], limits.rate_radps, t_start_s=t_start_s)
    rate = np.abs(np.gradient(c, t)), np.abs(np.gradient(e, t))
    tol = math.radians(0.05)
    sat_c = (c <= lo[0] + tol) | (c >= hi[0] - tol) | (rate[0] >= 0.97 * limits.rate_radps)
    sat_e = (e <= lo[1] + tol) | (e >= hi[1] - tol) | (rate[1] >= 0.97 * limits.rate_radps)
    dt = np.diff(t, append=t[-1])
    both = float(np.sum(dt[(sat_c | sat_e) & (t >= t_start_s)]))
    d = asdict(m)
    d.update(saturation_time_s=both, canard_saturation_time_s=tc, elevator_saturation_time_s=te)
    return StepMetrics(**d)
