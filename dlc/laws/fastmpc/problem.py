"""QP data of the Fast MPC direct-lift problem (thesis §3.3, §4.2).

The thesis' sparse formulation (3.24)–(3.26)::

    z = [u_k, x_{k+1}, u_{k+1}, x_{k+2}, …, u_{k+N-1}, x_{k+N}]
    min  zᵀ H z + gᵀ z     s.t.  P z ≤ h,  C z = b                 (3.25)

with the cost (3.14) on the controlled outputs ``z_out = M x = [θ, γ]``
(γ = θ − α), the reference through ``g = −2 H z_r`` (4.10), a terminal
weight Qf from the discrete algebraic Riccati equation (§4.2.1), and input
constraints only (4.12)–(4.14): amplitude, rate between predicted moves and
the first move's rate against the command applied last.

Rate constraints as a stage constraint
--------------------------------------
A rate constraint ``|u_j − u_{j−1}| ≤ Δu`` couples two stages, which would
break the block-diagonal structure of ``P`` that the structured Newton solve
relies on. We therefore augment the state with the previous input,
``x̃ = [x; u_prev]``::

    x̃_{j+1} = Ã x̃_j + B̃ u_j + w̃,   Ã = [[A, 0], [0, 0]],  B̃ = [[B], [I]],
    w̃ = [d̂; 0]

so that every constraint is a stage constraint ``Fx x̃_j + Fu u_j ≤ f``
(Wang & Boyd's form, (3.22)), with::

    Fu = [ I; −I;  I; −I],  Fx = [0 0; 0 0; 0 −I; 0 I],
    f  = [u_max; −u_min; Δu; Δu]

For the first stage ``x̃_k = [x_k; u_{k−1}]`` is known (``u_{k−1}`` = the
command actually applied last), so its rows become ``Fu u_k ≤ f − Fx x̃_k``:
exactly (4.12d–e); the later stages give (4.12a) with the plain bounds (the
thesis' f₂ of (4.14)). Δu = rate limit × Ts.

Positive definiteness
---------------------
``Mᵀ Q M`` weights only two directions of the three states (q is free) and
``u_prev`` carries no cost. A regularisation ``reg`` (default 1e-6, relative
to the largest diagonal weight) is added on those directions so that every
Φ block is positive definite; the OSQP backend solves the same regularised
QP, so "exact" means exact for this H.

The disturbance estimate ``d̂`` of the Kalman filter (4.18) enters the
prediction as the process-noise mean w̄ of (3.22) (``b = [A x_k + w̄; w̄; …]``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

#: controlled outputs z = M x = [θ, γ] for x = [α, q, θ] (γ = θ − α)
M_THETA_GAMMA = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 1.0]])


@dataclass(frozen=True)
class MPCProblem:
    """Constant data of the Fast MPC QP (augmented-state form, see module doc).

    Attributes
    ----------
    A, B : discrete model x⁺ = A x + B u (nx states, m inputs), sample time ``dt_s``
    M : controlled outputs z = M x (2 × nx), default [θ, γ]
    Q : output weight (2 × 2), cost (3.14)
    R : input weight (m × m), positive definite
    Qx : state weight Mᵀ Q M + regularisation (nx × nx), positive definite
    Qf : terminal weight (nx × nx), DARE solution for (A, B, Qx, R) (§4.2.1)
    At, Bt : augmented model Ã (n × n), B̃ (n × m), n = nx + m
    Qt, Qft : augmented stage / terminal state weights (n × n)
    Fx, Fu, f : stage constraints Fx x̃ + Fu u ≤ f (4m rows)
    u_min, u_max : input amplitude limits (deviation from trim) [rad]
    du_max : rate limit per sample Δu = rate × Ts [rad]
    N : horizon (number of moves)
    dt_s : sample time [s]
    reg : regularisation added to unweighted directions (absolute)
    """

    A: np.ndarray
    B: np.ndarray
    M: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    Qx: np.ndarray
    Qf: np.ndarray
    At: np.ndarray
    Bt: np.ndarray
    Qt: np.ndarray
    Qft: np.ndarray
    Fx: np.ndarray
    Fu: np.ndarray
    f: np.ndarray
    u_min: np.ndarray
    u_max: np.ndarray
    du_max: np.ndarray
    N: int
    dt_s: float
    reg: float

    @property
    def nx(self) -> int:
        return self.A.shape[0]

    @property
    def m(self) -> int:
        return self.B.shape[1]

    @property
    def n(self) -> int:
        """Augmented state dimension nx + m."""
        return self.A.shape[0] + self.B.shape[1]

    @property
    def nc(self) -> int:
        """Constraint rows per stage (4 m)."""
        return 4 * self.B.shape[1]

    @property
    def nz(self) -> int:
        """Length of z = N (n + m)."""
        return self.N * (self.n + self.m)

    def stage_offsets(self):
        """Index of u_j and x̃_{j+1} in z: ``u_j`` at ``j (n+m)``, ``x̃_{j+1}`` at ``j (n+m) + m``."""
        w = self.n + self.m
        return [(j * w, j * w + self.m) for j in range(self.N)]


def _check_matrix(name, a, shape):
    a = np.asarray(a, dtype=float)
    if a.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def build_problem(
    A,
    B,
    Q,
    R,
    N: int,
    dt_s: float,
    u_min,
    u_max,
    rate_max,
    M=None,
    reg: float = 1e-6,
) -> MPCProblem:
    """Build the QP data.

    Parameters
    ----------
    A, B : discrete model (nx × nx, nx × m), sample time ``dt_s``
    Q : weight on z = M x (p × p), positive semi-definite
    R : input weight (m × m), positive definite
    N : horizon, 1 … 60
    dt_s : sample time [s], > 0
    u_min, u_max : amplitude limits on u (m,), u_min < u_max [rad]
    rate_max : rate limit (m,) [rad/s], > 0; Δu = rate_max × dt_s
    M : controlled outputs (p × nx); default [θ, γ] for x = [α, q, θ]
    reg : relative regularisation of unweighted directions, in [1e-12, 1e-2]
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    nx = A.shape[0]
    A = _check_matrix("A", A, (nx, nx))
    B = np.asarray(B, dtype=float).reshape(nx, -1)
    m = B.shape[1]
    B = _check_matrix("B", B, (nx, m))
    M = M_THETA_GAMMA if M is None else M
    M = np.atleast_2d(np.asarray(M, dtype=float))
    p = M.shape[0]
    M = _check_matrix("M", M, (p, nx))
    Q = _check_matrix("Q", np.atleast_2d(Q), (p, p))
    R = _check_matrix("R", np.atleast_2d(R), (m, m))
    if isinstance(N, bool) or not isinstance(N, (int, np.integer)) or not 1 <= N <= 60:
        raise ValueError(f"N must be an integer in 1 … 60, got {N!r}")
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f"dt_s must be a positive sample time [s], got {dt_s!r}")
    if not (np.isfinite(reg) and 1e-12 <= reg <= 1e-2):
        raise ValueError(f"reg must be in [1e-12, 1e-2], got {reg!r}")
    Q = 0.5 * (Q + Q.T)
    R = 0.5 * (R + R.T)
    if np.min(np.linalg.eigvalsh(Q)) < -1e-12 * max(1.0, np.max(np.abs(Q))):
        raise ValueError("Q must be positive semi-definite")
    if np.min(np.linalg.eigvalsh(R)) <= 0:
        raise ValueError("R must be positive definite")
    u_min = _check_matrix("u_min", np.ravel(u_min), (m,))
    u_max = _check_matrix("u_max", np.ravel(u_max), (m,))
    if np.any(u_min >= u_max):
        raise ValueError(f"u_min must be < u_max, got u_min={u_min}, u_max={u_max}")
    rate_max = _check_matrix("rate_max", np.ravel(rate_max), (m,))
    if np.any(rate_max <= 0):
        raise ValueError(f"rate_max must be > 0 [rad/s], got {rate_max}")
    du = rate_max * dt_s

    scale = max(np.max(np.diag(Q)), np.max(np.diag(R)))
    eps = reg * scale
    Qx = M.T @ Q @ M
    Qx = 0.5 * (Qx + Qx.T) + eps * np.eye(nx)  # q (and any unweighted direction) regularised
    Qf = scipy.linalg.solve_discrete_are(A, B, Qx, R)  # §4.2.1 terminal LQ cost
    Qf = 0.5 * (Qf + Qf.T)

    n = nx + m
    At = np.zeros((n, n))
    At[:nx, :nx] = A
    Bt = np.zeros((n, m))
    Bt[:nx, :] = B
    Bt[nx:, :] = np.eye(m)
    Qt = np.zeros((n, n))
    Qt[:nx, :nx] = Qx
    Qt[nx:, nx:] = eps * np.eye(m)  # u_prev carries no cost: regularise
    Qft = np.zeros((n, n))
    Qft[:nx, :nx] = Qf
    Qft[nx:, nx:] = eps * np.eye(m)

    I = np.eye(m)
    Z = np.zeros((m, nx))
    Fu = np.vstack([I, -I, I, -I])
    Fx = np.vstack([np.zeros((2 * m, n)), np.hstack([Z, -I]), np.hstack([Z, I])])
    f = np.concatenate([u_max, -u_min, du, du])
    return MPCProblem(A, B, M, Q, R, Qx, Qf, At, Bt, Qt, Qft, Fx, Fu, f, u_min, u_max, du,
                      int(N), float(dt_s), float(eps))


# ---------------------------------------------------------------------------
# Dense matrices of (3.25) — for tests, the OSQP backend and the reference
# ---------------------------------------------------------------------------


def dense_H(pb: MPCProblem) -> np.ndarray:
    """H of (3.25): blkdiag(R, Q̃, R, …, Q̃, R, Q̃f) on z = [u_0, x̃_1, …, u_{N−1}, x̃_N]."""
    w = pb.n + pb.m
    H = np.zeros((pb.nz, pb.nz))
    for j in range(pb.N):
        iu, ix = j * w, j * w + pb.m
        H[iu:iu + pb.m, iu:iu + pb.m] = pb.R
        H[ix:ix + pb.n, ix:ix + pb.n] = pb.Qft if j == pb.N - 1 else pb.Qt
    return H


def dense_g(pb: MPCProblem, xr_t: np.ndarray, ur: np.ndarray) -> np.ndarray:
    """g = −2 H z_r (4.10) with z_r = [u_r, x̃_r, …, u_r, x̃_r], x̃_r = [x_r; u_r]."""
    zr = np.tile(np.concatenate([ur, xr_t]), pb.N)
    return -2.0 * dense_H(pb) @ zr


def dense_C_b(pb: MPCProblem, x0_t: np.ndarray, w_t: np.ndarray):
    """C, b of (3.25): rows x̃_{j+1} − Ã x̃_j − B̃ u_j = w̃ (b_0 = Ã x̃_0 + w̃)."""
    n, m, N = pb.n, pb.m, pb.N
    w = n + m
    C = np.zeros((N * n, pb.nz))
    b = np.zeros(N * n)
    for j in range(N):
        r = j * n
        C[r:r + n, j * w:j * w + m] = -pb.Bt
        C[r:r + n, j * w + m:j * w + m + n] = np.eye(n)
        if j > 0:
            C[r:r + n, (j - 1) * w + m:(j - 1) * w + m + n] = -pb.At
        b[r:r + n] = w_t
    b[:n] += pb.At @ x0_t
    return C, b


def dense_P_h(pb: MPCProblem, x0_t: np.ndarray):
    """P, h of (3.25): stage rows Fx x̃_j + Fu u_j ≤ f; the first stage uses the known x̃_0."""
    n, m, N, nc = pb.n, pb.m, pb.N, pb.nc
    w = n + m
    P = np.zeros((N * nc, pb.nz))
    h = np.tile(pb.f, N)
    for j in range(N):
        r = j * nc
        P[r:r + nc, j * w:j * w + m] = pb.Fu
        if j > 0:
            P[r:r + nc, (j - 1) * w + m:(j - 1) * w + m + n] = pb.Fx
    h[:nc] -= pb.Fx @ x0_t
    return P, h


class PlanAccess:
    """Read access to a solver's current plan ``self.Z`` (N rows of [u_j, x_{j+1}],
    eq. 3.24) for the solvers of the same problem (Fast MPC and OSQP)."""

    @property
    def u0(self) -> np.ndarray:
        """First move of the current plan (copy)."""
        return self.Z[0, :self.problem.m].copy()

    def plan_u(self) -> np.ndarray:
        """All planned moves (N, m) (copy)."""
        return self.Z[:, :self.problem.m].copy()

    def z_vector(self) -> np.ndarray:
        """z of (3.24) (augmented states) as one vector (copy)."""
        return self.Z.ravel().copy()
