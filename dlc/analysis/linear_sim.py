"""Closed-loop simulation of a pitch law on a linear model (no JSBSim).

The plant is the continuous model x = [Δα, q, Δθ] (eq. 2.4) with the
actuators of ``docs/interface.md``: rate limit and position limit on the
command, then a first-order lag (0.05 s), discretised exactly (zero-order
hold) at the loop rate. The law sees a :class:`~dlc.laws.base.Measurement`
built from the linear state plus the trim values, so any
:class:`~dlc.laws.base.Law` that commands canard/elevator can be flown.
Used by the LQ tests, the anti-windup demo and quick tuning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from dlc.laws.base import Measurement, PilotInput
from dlc.linear_model import LinearModel

#: the actuators' first-order time constant [s] (docs/interface.md)
ACTUATOR_TAU_S = 0.05


@dataclass(frozen=True)
class LinearTrim:
    """Trim values added to the linear deviations to build measurements.

    Attributes
    ----------
    alpha_rad, theta_rad : trimmed α and θ [rad] (γ₀ = θ − α)
    canard_rad, elevator_rad : trimmed surface positions [rad]
    speed_mps, altitude_m : flight case (constant in the linear model)
    throttle_norm : throttle at trim
    """

    alpha_rad: float = math.radians(6.493)
    theta_rad: float = math.radians(6.493)
    canard_rad: float = 0.0
    elevator_rad: float = math.radians(1.348)
    speed_mps: float = 95.0
    altitude_m: float = 600.0
    throttle_norm: float = 0.0975


def measurement_from_linear(t_s: float, x: np.ndarray, surf: np.ndarray, trim: LinearTrim,
                            alpha_trim_rad: float | None = None) -> Measurement:
    """A :class:`Measurement` for the linear state ``x`` = [Δα, q, Δθ] and the
    surface positions ``surf`` = [canard, elevator] (absolute) [rad]."""
    alpha = trim.alpha_rad + x[0]
    theta = trim.theta_rad + x[2]
    return Measurement(
        t_s=float(t_s), alpha_rad=float(alpha), beta_rad=0.0, q_radps=float(x[1]), p_radps=0.0, r_radps=0.0,
        theta_rad=float(theta), phi_rad=0.0, psi_rad=0.0, gamma_rad=float(theta - alpha), track_rad=0.0,
        speed_mps=trim.speed_mps, ground_speed_mps=trim.speed_mps, mach=trim.speed_mps / 337.95,
        qbar_pa=0.5 * 1.1561 * trim.speed_mps**2, altitude_m=trim.altitude_m, altitude_agl_m=trim.altitude_m,
        vertical_speed_mps=float(trim.speed_mps * math.sin(theta - alpha)), north_m=0.0, east_m=0.0, nz_g=1.0,
        alpha_trim_rad=float(trim.alpha_rad if alpha_trim_rad is None else alpha_trim_rad),
        canard_rad=float(surf[0]), elevator_rad=float(surf[1]), throttle_norm=trim.throttle_norm,
        weight_on_wheels=False,
    )


def simulate_linear(model3: LinearModel, law, pilot: Callable[[float], PilotInput] | PilotInput,
                    duration_s: float, *, trim: LinearTrim | None = None, rate_hz: float = 120.0,
                    limits=None, actuator_tau_s: float = ACTUATOR_TAU_S,
                    measurement_hook: Callable[[Measurement], Measurement] | None = None) -> dict:
    """Fly ``law`` on the linear model ``model3`` (states α, q, θ; inputs canard, elevator).

    Parameters
    ----------
    model3 : continuous 3-state model (see :func:`dlc.linear_model.pitch_model`)
    law : a Law commanding ``canard_rad``/``elevator_rad`` (``rate_hz`` dividing ``rate_hz``)
    pilot : a PilotInput, or ``pilot(t_s) -> PilotInput``
    duration_s : simulated time [s] (> 0)
    trim : trim values (default: BUILDUP §12 canard-0 trim)
    limits : :class:`dlc.laws.lq.SurfaceLimits` of the actuators (default thesis limits)
    actuator_tau_s : first-order actuator lag [s]
    measurement_hook : optional ``f(meas) -> meas`` (e.g. inject NaN)

    Returns
    -------
    dict of NumPy arrays: ``t_s``, ``alpha_rad``, ``q_radps``, ``theta_rad``,
    ``gamma_rad``, ``canard_rad``, ``elevator_rad`` (positions),
    ``canard_cmd_rad``, ``elevator_cmd_rad`` (law output), and the law's
    telemetry keys when it has :meth:`telemetry`.
    """
    from dlc.laws.lq import SurfaceLimits, saturate

    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"duration_s must be a positive finite time [s], got {duration_s}")
    trim = trim or LinearTrim()
    limits = limits or SurfaceLimits()
    dt = 1.0 / rate_hz
    n_sub = int(round(rate_hz / law.rate_hz))
    # augmented plant: [x(3), δ(2)], input = limited command
    A = np.zeros((5, 5))
    A[:3, :3] = model3.A
    A[:3, 3:] = model3.B
    A[3:, 3:] = -np.eye(2) / actuator_tau_s
    B = np.zeros((5, 2))
    B[3:] = np.eye(2) / actuator_tau_s
    disc = LinearModel(A, B, tuple(f"x{i}" for i in range(5)), ("canard_rad", "elevator_rad")).discretize(dt)
    Ad, Bd = disc.A, disc.B
    u0 = np.array([trim.canard_rad, trim.elevator_rad])
    z = np.zeros(5)  # deviations
    cmd_lim = u0.copy()
    n = int(round(duration_s * rate_hz))
    rec: dict[str, list] = {k: [] for k in ("t_s", "alpha_rad", "q_radps", "theta_rad", "gamma_rad",
                                             "canard_rad", "elevator_rad", "canard_cmd_rad", "elevator_cmd_rad")}
    cmd = u0.copy()
    for k in range(n + 1):
        t = k * dt
        surf = u0 + z[3:]
        meas = measurement_from_linear(t, z[:3], surf, trim)
        if measurement_hook is not None:
            meas = measurement_hook(meas)
        if k == 0:
            law.reset(meas)
        if k % n_sub == 0:
            p = pilot(t) if callable(pilot) else pilot
            c = law.update(meas, p)
            cmd = np.array([c.canard_rad if c.canard_rad is not None else cmd[0],
                            c.elevator_rad if c.elevator_rad is not None else cmd[1]])
        rec["t_s"].append(t)
        rec["alpha_rad"].append(trim.alpha_rad + z[0])
        rec["q_radps"].append(z[1])
        rec["theta_rad"].append(trim.theta_rad + z[2])
        rec["gamma_rad"].append(trim.theta_rad + z[2] - trim.alpha_rad - z[0])
        rec["canard_rad"].append(surf[0])
        rec["elevator_rad"].append(surf[1])
        rec["canard_cmd_rad"].append(cmd[0])
        rec["elevator_cmd_rad"].append(cmd[1])
        if hasattr(law, "telemetry"):
            for key, v in law.telemetry().items():
                rec.setdefault(key, []).append(v)
        cmd_lim = saturate(cmd, cmd_lim, dt, limits)  # actuator: rate, position, then lag
        z = Ad @ z + Bd @ (cmd_lim - u0)
    return {k: np.asarray(v, dtype=float) for k, v in rec.items()}
