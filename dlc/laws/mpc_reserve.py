"""Canard authority reserve of the MPC law: a prioritised steady-state target
(issue 9 item 4; docs/faults.md §9).

The MPC's QP has the canard travel as a hard constraint, but nothing keeps the
*steady* demand away from it: the target (3.18)/(4.11) is solved for the reference
and the estimated disturbance d̂ (Kalman) plus the measured gust E α_w, and when the
lift that holds γ against a long downdraft needs more canard than there is, the
target's canard is clipped to the stop while its states are not (an inconsistent
target). The QP then parks the canard on the stop for as long as the disturbance
lasts, and the next gust finds no canard left for pitch balance.

:class:`TargetReserve` keeps the target's canard inside the travel less
``reserve_deg`` (the margin the QP's feedback has for the disturbance it does not
predict). When the unconstrained target's canard is beyond the soft limit, the
canard is fixed there and the target is solved again for the states and the elevator
with the same weighted least squares (dynamics rows practically hard, so the target
is still an equilibrium of the model with the estimated disturbance: pitch balance
first). With the canard fixed, the dynamics rows fix α_r and the elevator; θ_r stays
θ₀ (the DLC law's attitude hold) and the part of the γ reference the remaining
direct lift cannot hold is given up while the disturbance lasts (as the LQ law's
reserve loses the lift of the part it moves to the elevator). The QP keeps the full
travel as its hard constraint: the reserve is for its transients.
This is the constrained target calculation of offset-free MPC (Muske & Rawlings
1993; Pannocchia & Rawlings 2003) with the canard bound tightened, solved for the one
active bound in closed form (one precomputed matrix per bound).
"""

from __future__ import annotations

import math

import numpy as np

from dlc.laws.reserve import CanardReserveConfig


def target_system(A: np.ndarray, B: np.ndarray, dyn_weight: float, q_weight: float) -> tuple[np.ndarray, np.ndarray]:
    """The steady-state target's least-squares system (3.18)/(4.11): ``Ms`` =
    [[A − I, B], [C_r, 0]] (unknowns [x_r; u_r], C_r picks [α, q, θ]) and the row weights
    ``W`` = diag(``dyn_weight`` on the dynamics rows, 1, ``q_weight``, 1) — the MPC's
    target ``pinv(W Ms) W`` and the reserve's canard-fixed variant use the same system."""
    nx, m = A.shape[0], B.shape[1]
    Cr = np.zeros((3, nx))
    Cr[:, :3] = np.eye(3)  # the state reference is on [α, q, θ] only
    Ms = np.block([[A - np.eye(nx), B], [Cr, np.zeros((3, m))]])
    W = np.diag([dyn_weight] * nx + [1.0, q_weight, 1.0])
    return Ms, W


class TargetReserve:
    """Reserve-aware target: :meth:`apply` replaces the clipping of the target.

    Parameters
    ----------
    Ms : (nx + 3) × (nx + 2) target system [[A − I, B], [C_r, 0]] (unknowns [x_r; u_r],
        u_r = [canard, elevator])
    W : (nx + 3) row weights of the least squares (the MPC's ``target_dyn_weight`` and
        reference-row weights)
    config : :class:`dlc.laws.reserve.CanardReserveConfig` (the LQ law's: ``enabled``,
        ``reserve_deg``)

    Attributes
    ----------
    active : the last :meth:`apply` fixed the canard at a soft limit
    """

    def __init__(self, Ms: np.ndarray, W: np.ndarray, config: CanardReserveConfig | None = None):
        self.config = config if config is not None else CanardReserveConfig()
        if not isinstance(self.config, CanardReserveConfig):
            raise ValueError(f"config must be a CanardReserveConfig, got {type(self.config).__name__}")
        Ms = np.asarray(Ms, dtype=float)
        W = np.asarray(W, dtype=float)
        nr, nu = Ms.shape
        if W.shape != (nr, nr) or nu < 3:
            raise ValueError(f"Ms must be (nx + 3) × (nx + 2) and W (nx + 3) × (nx + 3), got {Ms.shape}, {W.shape}")
        self.nx = nu - 2
        self.ic = self.nx  # the canard's column
        keep = [j for j in range(nu) if j != self.ic]
        self._keep = np.array(keep)
        self._col_c = Ms[:, self.ic].copy()
        # the least squares with the canard fixed: [x_r; u_e] = T_c (rhs − col_c · u_c)
        self._T_c = np.linalg.pinv(W @ Ms[:, keep]) @ W
        self.reserve_rad = math.radians(self.config.reserve_deg)
        self.active = False

    @classmethod
    def from_design(cls, design, config: CanardReserveConfig | None = None) -> "TargetReserve":
        """From an :class:`dlc.laws.mpc.MPCDesign` (its discrete model, target weights and,
        unless ``config`` is given, its ``MPCConfig.reserve``)."""
        cfg = design.config
        if config is None:
            config = cfg.reserve
        Ms, W = target_system(design.discrete.A, design.discrete.B, cfg.target_dyn_weight, cfg.target_q_weight)
        return cls(Ms, W, config)

    def soft_limits(self, lo: np.ndarray, hi: np.ndarray) -> tuple[float, float]:
        """The canard's target range [lo + reserve, hi − reserve] (deviations) [rad]; the
        middle of the travel when the travel is narrower than two reserves."""
        c_lo, c_hi = float(lo[0]) + self.reserve_rad, float(hi[0]) - self.reserve_rad
        if c_lo > c_hi:
            c_lo = c_hi = 0.5 * (float(lo[0]) + float(hi[0]))
        return c_lo, c_hi

    def apply(self, xr: np.ndarray, ur: np.ndarray, rhs: np.ndarray, lo: np.ndarray, hi: np.ndarray):
        """The target ``(xr, ur)`` of the unconstrained least squares on ``rhs`` →
        the target with the canard inside its soft limits, then clipped into the
        amplitude limits ``lo``, ``hi`` (deviations) as before (an elevator target
        beyond its travel, with the canard already at its soft limit, is clipped: no
        equilibrium exists within the travel then)."""
        self.active = False
        if self.config.enabled:
            c_lo, c_hi = self.soft_limits(lo, hi)
            c = float(ur[0])
            if c > c_hi or c < c_lo:
                uc = c_hi if c > c_hi else c_lo
                t = self._T_c @ (rhs - self._col_c * uc)
                if np.isfinite(t).all():
                    xr = t[:self.nx]
                    ur = np.array([uc, t[self.nx]])
                    self.active = True
        return xr, np.clip(ur, lo, hi)
