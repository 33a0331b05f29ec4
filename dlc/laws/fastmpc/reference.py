"""Plain NumPy reference of the Fast MPC algorithm (dense KKT), for tests.

Same algorithm as :mod:`dlc.laws.fastmpc.solver` — barrier (3.27)–(3.28),
infeasible-start Newton (3.29)–(3.30), line search (Alg. 3.1), warm start
(3.33), iteration cap (Alg. 3.2) — but on the dense matrices of (3.25) with
``numpy.linalg.solve`` of the full KKT matrix. Slow (interpreter bound); not
used in flight.
"""

from __future__ import annotations

import numpy as np

from dlc.laws.fastmpc.problem import MPCProblem, dense_C_b, dense_H, dense_P_h
from dlc.laws.fastmpc.solver import (STATUS_CONVERGED, STATUS_INFEASIBLE_START, STATUS_MAX_ITER,
                                     STATUS_NO_STEP)


class DenseBarrierQP:
    """The barrier problem of one sample in dense form.

    Parameters
    ----------
    pb : MPCProblem
    x0_t : augmented initial state [x_k; u_{k−1}]
    w_t : augmented disturbance [w̄; 0]
    xr_t : augmented target [x_r; u_r]
    ur : input target
    kappa : barrier weight
    """

    def __init__(self, pb: MPCProblem, x0_t, w_t, xr_t, ur, kappa):
        self.pb = pb
        self.H = dense_H(pb)
        zr = np.tile(np.concatenate([ur, xr_t]), pb.N)
        self.g = -2.0 * self.H @ zr
        # recentred amplitude barrier (solver._recentre): κ cb on every u_j
        lo, hi = pb.u_min, pb.u_max
        mg = 0.01 * (hi - lo)
        uc = np.minimum(np.maximum(np.asarray(ur, float), lo + mg), hi - mg)
        cb = -(1.0 / (hi - uc) - 1.0 / (uc - lo))
        w = pb.n + pb.m
        for j in range(pb.N):
            self.g[j * w:j * w + pb.m] += kappa * cb
        self.C, self.b = dense_C_b(pb, np.asarray(x0_t, float), np.asarray(w_t, float))
        self.P, self.h = dense_P_h(pb, np.asarray(x0_t, float))
        self.kappa = float(kappa)

    def residual(self, z, nu):
        """(r_d, r_p) of (3.29), or None if z is not strictly feasible."""
        s = self.h - self.P @ z
        if np.any(s <= 0):
            return None
        rd = 2 * self.H @ z + self.g + self.kappa * self.P.T @ (1.0 / s) + self.C.T @ nu
        rp = self.C @ z - self.b
        return rd, rp

    def kkt(self, z):
        """KKT matrix of (3.30) at z."""
        s = self.h - self.P @ z
        Phi = 2 * self.H + self.kappa * self.P.T @ np.diag(1.0 / s**2) @ self.P
        nz, ne = self.H.shape[0], self.C.shape[0]
        Kk = np.zeros((nz + ne, nz + ne))
        Kk[:nz, :nz] = Phi
        Kk[:nz, nz:] = self.C.T
        Kk[nz:, :nz] = self.C
        return Kk

    def newton_step(self, z, nu):
        """Dense solve of (3.30): returns (Δz, Δν)."""
        rd, rp = self.residual(z, nu)
        sol = np.linalg.solve(self.kkt(z), -np.concatenate([rd, rp]))
        nz = self.H.shape[0]
        return sol[:nz], sol[nz:]


def reference_solve(pb: MPCProblem, x0_t, w_t, xr_t, ur, z, nu, kappa, kmax, tol=1e-8,
                    alpha_ls=0.01, beta_ls=0.5):
    """Newton iterations from a strictly feasible (z, ν); returns (z, ν, iterations, status)."""
    qp = DenseBarrierQP(pb, x0_t, w_t, xr_t, ur, kappa)
    z = np.array(z, float)
    nu = np.array(nu, float)
    r = qp.residual(z, nu)
    if r is None:
        return z, nu, 0, STATUS_INFEASIBLE_START
    rn = np.linalg.norm(np.concatenate(r))
    it = 0
    while True:
        if rn < tol:
            return z, nu, it, STATUS_CONVERGED
        if it >= kmax:
            return z, nu, it, STATUS_MAX_ITER
        dz, dnu = qp.newton_step(z, nu)
        ds = -qp.P @ dz
        s = qp.h - qp.P @ z
        neg = ds < 0
        tmax = np.min(-s[neg] / ds[neg]) if np.any(neg) else np.inf
        step = min(1.0, 0.99 * tmax)  # strictly inside, then Alg. 3.1
        it += 1
        for _ in range(40):
            r = qp.residual(z + step * dz, nu + step * dnu)
            if r is not None and np.linalg.norm(np.concatenate(r)) <= (1 - alpha_ls * step) * rn:
                break
            step *= beta_ls
        else:
            return z, nu, it, STATUS_NO_STEP
        z = z + step * dz
        nu = nu + step * dnu
        rn = np.linalg.norm(np.concatenate(r))


def shift_warm_start(z, nu, pb: MPCProblem):
    """Shift (3.32) → (3.33): drop the first (u, x̃), repeat the last (NumPy reference)."""
    w = pb.n + pb.m
    Z = np.asarray(z, float).reshape(pb.N, w)
    NU = np.asarray(nu, float).reshape(pb.N, pb.n)
    Zs = np.vstack([Z[1:], Z[-1:]])
    NUs = np.vstack([NU[1:], NU[-1:]])
    return Zs.ravel(), NUs.ravel()
