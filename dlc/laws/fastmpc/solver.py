"""Fast MPC solver: primal log barrier, infeasible-start Newton, Riccati step
(thesis §3.3, Wang & Boyd 2010), compiled with Numba.

Algorithm (one call of :meth:`FastMPCSolver.solve`, thesis Alg. 3.2):

1. warm start z from the previous solution shifted one step, the last
   (u, x̃) repeated (3.32)–(3.33); repaired into the strict interior of
   ``P z < h`` where the new first-stage bounds (last applied command) cut
   it; cold start = the input held at the last applied command (clipped to
   the bounds), states simulated, ν = 0;
2. up to ``kmax`` Newton steps on the barrier problem (3.28) with fixed κ:
   residuals (3.29) ``r_d = 2H(z − z_r) + κ Pᵀ(1/(h − Pz)) + Cᵀν``,
   ``r_p = Cz − b``; the step solves (3.30). The amplitude barrier is
   recentred at the target u_r (a constant linear term, Wills & Heath 2004)
   so that the barrier causes no steady-state offset;
3. backtracking line search (Alg. 3.1): the step is first shortened until
   ``h − P(z + sΔz) > 0`` (never leaves the strict interior), then until
   ``‖r(z + sΔz, ν + sΔν)‖ ≤ (1 − α_l s) ‖r(z, ν)‖``;
4. stop when ``‖r‖ < tol`` or after ``kmax`` steps.

The structured solve of (3.30)
-------------------------------
With the augmented state of :mod:`dlc.laws.fastmpc.problem`, Φ = 2H + κ∇²φ
is block diagonal with one (x̃_j, u_j) block per stage (cross term S_j from
the rate rows), and (3.30) is the KKT system of an equality-constrained LQ
problem in (Δx̃, Δu) with affine dynamics ``Δx̃_{j+1} = Ã Δx̃_j + B̃ Δu_j − r_p,j``
and ``Δx̃_0 = 0``. We solve it by a backward Riccati recursion and a forward
sweep (block elimination in stage order), ``O(N (n+m)³)``; the multipliers
come out of the same sweep as ``Δν_j = −(P_{j+1} Δx̃_{j+1} + p_{j+1})``.
No dense factorisation; the only factorisations are m × m Cholesky ones.
The kernels are written for the structure of :class:`MPCProblem` (Ã, B̃
sparse, Fx/Fu the ±1 patterns of (4.13)): only non-zeros are touched;
the dense reference :mod:`dlc.laws.fastmpc.reference` checks them.

Status codes (``STATUS_*``, the values of :class:`~dlc.laws.fastmpc.protocol.QPStatus`,
which :meth:`FastMPCSolver.solve` returns): 0 converged (‖r‖ < tol), 1 iteration
cap reached, 2 no step decreased the residual, 3 no strictly feasible start,
4 non-finite numbers.

The kernels receive the dimensions as tuples ``(0,) * nx`` and ``(0,) * m``:
``len`` of a tuple is part of its Numba type, so every (nx, m) gets its own
compiled (and cached) kernel with constant loop bounds that LLVM unrolls.

The kernels allocate nothing per call: all scratch lives in a workspace
allocated once by :class:`FastMPCSolver`.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit

from dlc.laws.fastmpc.problem import MPCProblem, PlanAccess
from dlc.laws.fastmpc.protocol import STATUSES, QPStats, QPStatus

# the kernels' int codes (= QPStatus values: SOLVED, MAX_ITER, NO_PROGRESS, INFEASIBLE, NUMERICAL_ERROR)
STATUS_CONVERGED = int(QPStatus.SOLVED)
STATUS_MAX_ITER = int(QPStatus.MAX_ITER)
STATUS_NO_STEP = int(QPStatus.NO_PROGRESS)
STATUS_INFEASIBLE_START = int(QPStatus.INFEASIBLE)
STATUS_NONFINITE = int(QPStatus.NUMERICAL_ERROR)
STATUS_NAMES = ("converged", "max_iter", "no_step", "infeasible_start", "nonfinite")

#: LLVM fast-math flags that keep NaN/Inf semantics (the checks must survive). Not "contract":
#: with it, LLVM fuses multiply-adds differently when a kernel is compiled in the running process
#: and when it is loaded from Numba's cache, so the first process on a cold cache solved the QPs
#: to different roundings than every later one (a sensed approach amplifies that to a different
#: touchdown); tests/fastmpc_reproducible_test.py, docs/mpc.md "Reproducible on a cold cache"
_FM = {"reassoc", "nsz", "arcp"}


# ---------------------------------------------------------------------------
# Numba kernels, specialised to the structure of MPCProblem:
#   Ã = [[A, 0], [0, 0]], B̃ = [[B], [I]], Q̃ = blkdiag(Qx, εI), Q̃f = blkdiag(Qf, εI)
#   per input i and stage j four slacks (rows k·m + i of Fx x̃ + Fu u ≤ f):
#   s0 = u_max − u, s1 = u − u_min, s2 = Δu − (u − v), s3 = Δu + (u − v)
#   with v = u_prev (the known u_{k−1} at stage 0).
# Storage: Z row j = [u_j (m), x_{j+1} (nx), v_{j+1} (m)], NU row j = [νx_j, νv_j].
# ---------------------------------------------------------------------------


@njit(cache=True, fastmath=_FM)
def _slacks(Z, x0, lim, N, tnx, tm, s, d):
    """Slacks and inverse slacks of every stage; returns False if one is ≤ 0."""
    nx = len(tnx)
    m = len(tm)
    for j in range(N):
        for i in range(m):
            u = Z[j, i]
            v = x0[nx + i] if j == 0 else Z[j - 1, m + nx + i]
            s0 = lim[1, i] - u
            s1 = u - lim[0, i]
            s2 = lim[2, i] - (u - v)
            s3 = lim[2, i] + (u - v)
            if not (s0 > 0.0 and s1 > 0.0 and s2 > 0.0 and s3 > 0.0):
                return False
            s[j, i] = s0
            s[j, m + i] = s1
            s[j, 2 * m + i] = s2
            s[j, 3 * m + i] = s3
            d[j, i] = 1.0 / s0
            d[j, m + i] = 1.0 / s1
            d[j, 2 * m + i] = 1.0 / s2
            d[j, 3 * m + i] = 1.0 / s3
    return True


@njit(cache=True, fastmath=_FM)
def _residuals(Z, NU, x0, wv, xr, ur, cb, mats, lim, kappa, N, tnx, tm, s, d, rdu, rdx, rp):
    """Slacks and residuals (3.29) at (Z, NU); squared norm, or −1 if not strictly feasible.

    ``cb`` (m,) is the recentring term of the amplitude barrier (see
    :func:`_recentre`), added as κ·cb to every u_j gradient.
    """
    nx = len(tnx)
    m = len(tm)
    if not _slacks(Z, x0, lim, N, tnx, tm, s, d):
        return -1.0
    A = mats[0]
    B = mats[1]
    Qx = mats[2]
    Qf = mats[3]
    R = mats[4]
    eps = lim[3, 0]
    tot = 0.0
    for j in range(N):
        # primal residual r_p,j
        for i in range(nx):
            acc = Z[j, m + i] - wv[i]
            if j == 0:
                for c in range(nx):
                    acc -= A[i, c] * x0[c]
            else:
                for c in range(nx):
                    acc -= A[i, c] * Z[j - 1, m + c]
            for c in range(m):
                acc -= B[i, c] * Z[j, c]
            rp[j, i] = acc
            tot += acc * acc
        for i in range(m):
            acc = Z[j, m + nx + i] - Z[j, i]
            rp[j, nx + i] = acc
            tot += acc * acc
        # dual residual, u_j rows
        for i in range(m):
            acc = kappa * (d[j, i] - d[j, m + i] + d[j, 2 * m + i] - d[j, 3 * m + i] + cb[i]) - NU[j, nx + i]
            for c in range(m):
                acc += 2.0 * R[i, c] * (Z[j, c] - ur[c])
            for r in range(nx):
                acc -= B[r, i] * NU[j, r]
            rdu[j, i] = acc
            tot += acc * acc
        # dual residual, x̃_{j+1} rows
        last = j == N - 1
        for i in range(nx):
            acc = NU[j, i]
            if last:
                for c in range(nx):
                    acc += 2.0 * Qf[i, c] * (Z[j, m + c] - xr[c])
            else:
                for c in range(nx):
                    acc += 2.0 * Qx[i, c] * (Z[j, m + c] - xr[c])
                for r in range(nx):
                    acc -= A[r, i] * NU[j + 1, r]
            rdx[j, i] = acc
            tot += acc * acc
        for i in range(m):
            acc = NU[j, nx + i] + 2.0 * eps * (Z[j, m + nx + i] - ur[i])
            if not last:
                acc += kappa * (d[j + 1, 3 * m + i] - d[j + 1, 2 * m + i])
            rdx[j, nx + i] = acc
            tot += acc * acc
    return tot


@njit(cache=True, fastmath=_FM)
def _recentre(ur, lim, tm, cb):
    """Recentring of the amplitude barrier at the target u_r (Wills & Heath 2004):
    cb = −∇(amplitude barrier)(u_r)/κ = −(1/(u_max − u_r) − 1/(u_r − u_min)), with
    u_r moved 1 % of the range inside the bounds. With it the barrier adds no
    gradient at the steady state u = u_prev = u_r, so the barrier solution has no
    steady-state bias (the rate barrier is symmetric there already)."""
    m = len(tm)
    for i in range(m):
        lo = lim[0, i]
        hi = lim[1, i]
        mg = 0.01 * (hi - lo)
        u = ur[i]
        if not (u > lo + mg):
            u = lo + mg
        if not (u < hi - mg):
            u = hi - mg
        cb[i] = -(1.0 / (hi - u) - 1.0 / (u - lo))


@njit(cache=True, fastmath=_FM)
def _chol(Amat, L, tm):
    """Cholesky factor of an m × m SPD matrix into L; False if not PD."""
    m = len(tm)
    for i in range(m):
        for jj in range(i + 1):
            acc = Amat[i, jj]
            for k in range(jj):
                acc -= L[i, k] * L[jj, k]
            if i == jj:
                if not (acc > 0.0):
                    return False
                L[i, i] = math.sqrt(acc)
            else:
                L[i, jj] = acc / L[jj, jj]
    return True


@njit(cache=True, fastmath=_FM)
def _chol_solve(L, b, x, tm):
    """Solve L Lᵀ x = b."""
    m = len(tm)
    for i in range(m):
        acc = b[i]
        for k in range(i):
            acc -= L[i, k] * x[k]
        x[i] = acc / L[i, i]
    for i in range(m - 1, -1, -1):
        acc = x[i]
        for k in range(i + 1, m):
            acc -= L[k, i] * x[k]
        x[i] = acc / L[i, i]


@njit(cache=True, fastmath=_FM)
def _newton_direction(d, rdu, rdx, rp, mats, lim, kappa, N, tnx, tm, du, dx, dnu, Pn, pn, K, k, W3, vv, pv,
                      tb, tx):
    """Structured solve of (3.30): backward Riccati recursion, forward sweep.

    Φ blocks of stage j ≥ 1 on (x_j, v_j, u_j): ``2Qx`` on x; ``2ε + κ h_vv`` on v;
    ``2R + κ h_uu`` on u; cross ``κ h_uv`` between v and u (diagonal per input),
    with h_uu = d0²+d1²+d2²+d3², h_uv = −(d2²+d3²), h_vv = d2²+d3². Terminal
    ``blkdiag(2Qf, 2ε)``. Returns False if a reduced input Hessian is not PD.
    """
    nx = len(tnx)
    m = len(tm)
    n = nx + m
    A = mats[0]
    B = mats[1]
    Qx = mats[2]
    Qf = mats[3]
    R = mats[4]
    eps = lim[3, 0]
    P = W3[2 * N]
    PAx = W3[2 * N + 1]
    PB = W3[2 * N + 2]
    Re = W3[2 * N + 3]
    Se = W3[2 * N + 4]
    L = W3[2 * N + 5]
    # terminal value function
    for i in range(n):
        for c in range(n):
            P[i, c] = 0.0
        pv[i] = rdx[N - 1, i]
    for i in range(nx):
        for c in range(nx):
            P[i, c] = 2.0 * Qf[i, c]
    for i in range(m):
        P[nx + i, nx + i] = 2.0 * eps
    for j in range(N - 1, -1, -1):
        # vv = p − P r_p,j
        for i in range(n):
            acc = pv[i]
            for c in range(n):
                acc -= P[i, c] * rp[j, c]
            vv[i] = acc
        # PAx = P[:, :nx] A ; PB = P[:, :nx] B + P[:, nx:]
        for i in range(n):
            for c in range(nx):
                acc = 0.0
                for r in range(nx):
                    acc += P[i, r] * A[r, c]
                PAx[i, c] = acc
            for c in range(m):
                acc = P[i, nx + c]
                for r in range(nx):
                    acc += P[i, r] * B[r, c]
                PB[i, c] = acc
        # Re = 2R + κ diag(h_uu) + B'PB[:nx] + PB[nx:] ; re = rdu + B' vv[:nx] + vv[nx:]
        for i in range(m):
            for c in range(m):
                acc = 2.0 * R[i, c] + PB[nx + i, c]
                for r in range(nx):
                    acc += B[r, i] * PB[r, c]
                Re[i, c] = acc
            d2 = d[j, 2 * m + i]
            d3 = d[j, 3 * m + i]
            d0 = d[j, i]
            d1 = d[j, m + i]
            Re[i, i] += kappa * (d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3)
            acc = rdu[j, i] + vv[nx + i]
            for r in range(nx):
                acc += B[r, i] * vv[r]
            tb[i] = -acc
        if not _chol(Re, L, tm):
            return False
        _chol_solve(L, tb, tx, tm)
        for i in range(m):
            k[j, i] = tx[i]
        if j == 0:
            break
        # Se: x columns B'PAx[:nx] + PAx[nx:], v columns κ h_uv (diagonal)
        for i in range(m):
            for c in range(nx):
                acc = PAx[nx + i, c]
                for r in range(nx):
                    acc += B[r, i] * PAx[r, c]
                Se[i, c] = acc
            for c in range(m):
                Se[i, nx + c] = 0.0
            d2 = d[j, 2 * m + i]
            d3 = d[j, 3 * m + i]
            Se[i, nx + i] = -kappa * (d2 * d2 + d3 * d3)
        # K = −Re⁻¹ Se
        for c in range(n):
            for i in range(m):
                tb[i] = -Se[i, c]
            _chol_solve(L, tb, tx, tm)
            for i in range(m):
                K[j, i, c] = tx[i]
        # P = Qe + Seᵀ K (Qe = blkdiag(2Qx + AᵀPAx[:nx], 2ε + κ h_vv)); p = qe + Seᵀ k
        for i in range(n):
            for c in range(i, n):
                acc = 0.0
                for r in range(m):
                    acc += Se[r, i] * K[j, r, c]
                if i < nx and c < nx:
                    acc += 2.0 * Qx[i, c]
                    for r in range(nx):
                        acc += A[r, i] * PAx[r, c]
                P[i, c] = acc
        for i in range(m):
            d2 = d[j, 2 * m + i]
            d3 = d[j, 3 * m + i]
            P[nx + i, nx + i] += 2.0 * eps + kappa * (d2 * d2 + d3 * d3)
        for i in range(n):
            for c in range(i):
                P[i, c] = P[c, i]
        for i in range(n):
            acc = rdx[j - 1, i]
            if i < nx:
                for r in range(nx):
                    acc += A[r, i] * vv[r]
            for r in range(m):
                acc += Se[r, i] * k[j, r]
            pv[i] = acc
    # forward sweep: Δx̃_0 = 0
    for j in range(N):
        for i in range(m):
            acc = k[j, i]
            if j > 0:
                for c in range(n):
                    acc += K[j, i, c] * dx[j - 1, c]
            du[j, i] = acc
        for i in range(nx):
            acc = -rp[j, i]
            if j > 0:
                for c in range(nx):
                    acc += A[i, c] * dx[j - 1, c]
            for c in range(m):
                acc += B[i, c] * du[j, c]
            dx[j, i] = acc
        for i in range(m):
            dx[j, nx + i] = du[j, i] - rp[j, nx + i]
    # multipliers from the stationarity of the x̃_{j+1} rows, backwards:
    # Δν_j = −(r_d,x̃_{j+1} + Φ_{j+1} Δ(x̃_{j+1}, u_{j+1}) − Ãᵀ Δν_{j+1})
    for j in range(N - 1, -1, -1):
        if j == N - 1:
            for i in range(nx):
                acc = rdx[j, i]
                for c in range(nx):
                    acc += 2.0 * Qf[i, c] * dx[j, c]
                dnu[j, i] = -acc
            for i in range(m):
                dnu[j, nx + i] = -(rdx[j, nx + i] + 2.0 * eps * dx[j, nx + i])
        else:
            for i in range(nx):
                acc = rdx[j, i]
                for c in range(nx):
                    acc += 2.0 * Qx[i, c] * dx[j, c] - A[c, i] * dnu[j + 1, c]
                dnu[j, i] = -acc
            for i in range(m):
                d2 = d[j + 1, 2 * m + i]
                d3 = d[j + 1, 3 * m + i]
                h = kappa * (d2 * d2 + d3 * d3)
                dnu[j, nx + i] = -(rdx[j, nx + i] + (2.0 * eps + h) * dx[j, nx + i] - h * du[j + 1, i])
    return True


@njit(cache=True, fastmath=_FM)
def _start(Z, NU, x0, wv, mats, lim, N, tnx, tm, shift, cold):
    """Warm start (3.32)–(3.33) or cold start, repaired into the strict interior.

    Returns False if no strictly feasible start exists.
    """
    nx = len(tnx)
    m = len(tm)
    n = nx + m
    w = n + m
    A = mats[0]
    B = mats[1]
    if cold:
        for j in range(N):
            for i in range(m):
                Z[j, i] = x0[nx + i]  # hold the last applied command
            for i in range(n):
                NU[j, i] = 0.0
    elif shift:
        for j in range(N - 1):
            for i in range(w):
                Z[j, i] = Z[j + 1, i]
            for i in range(n):
                NU[j, i] = NU[j + 1, i]
        # the last (u, x̃) stays in row N−1: repeated (3.33)
    for j in range(N):
        ok = True
        for i in range(m):
            u = Z[j, i]
            v = x0[nx + i] if j == 0 else Z[j - 1, m + nx + i]
            if not (lim[1, i] - u > 0.0 and u - lim[0, i] > 0.0
                    and lim[2, i] - (u - v) > 0.0 and lim[2, i] + (u - v) > 0.0):
                ok = False
        if ok and not cold:
            continue
        for i in range(m):
            if j > 0:
                Z[j - 1, m + nx + i] = Z[j - 1, i]  # v_j := u_{j−1}
            v = x0[nx + i] if j == 0 else Z[j - 1, m + nx + i]
            lo = max(lim[0, i], v - lim[2, i])
            hi = min(lim[1, i], v + lim[2, i])
            if not (hi > lo):
                return False
            mg = 1e-3 * (hi - lo)
            ui = Z[j, i]
            if not (ui > lo + mg):
                ui = lo + mg
            if not (ui < hi - mg):
                ui = hi - mg
            Z[j, i] = ui
    if cold:
        for j in range(N):
            for i in range(nx):
                acc = wv[i]
                for c in range(nx):
                    acc += A[i, c] * (x0[c] if j == 0 else Z[j - 1, m + c])
                for c in range(m):
                    acc += B[i, c] * Z[j, c]
                Z[j, m + i] = acc
            for i in range(m):
                Z[j, m + nx + i] = Z[j, i]
    return True


@njit(cache=True, fastmath=_FM)
def fast_mpc_solve(mats, lim, vecs, par, iw, Z, NU, W2, W3, x_k, u_prev, w_k, x_r, u_r, tnx, tm):
    """One Fast MPC solve (Alg. 3.2). The single Numba entry point of a solve.

    Parameters
    ----------
    mats : (5, p, p) A, B, Qx, Qf, R (top-left blocks), p = max(nx, m)
    lim : (4, m) rows u_min, u_max, Δu, [ε, …]
    vecs : (4, n) scratch, filled here: rows x̃_0 = [x_k; u_{k−1}], w̃ (first nx),
        x̃_r = [x_r; u_r], u_r (first m)
    par : float [κ, tol, α_l, β_l]
    iw : int [N, tnx, tm, kmax, shift, cold]
    Z : (N, n+m) iterate, row j = [u_j, x_{j+1}, v_{j+1}] (in/out)
    NU : (N, n) multipliers (in/out)
    W2 : (17 N + 8, max(n+m, 4m)) scratch; W3 : (2 N + 8, n, n) scratch
    x_k, u_prev, w_k, x_r, u_r : the sample's data (state estimate, last applied
        command, disturbance in the prediction, steady-state target)

    Returns
    -------
    (iterations, status, residual_norm, primal_residual_norm)
    """
    N = iw[0]
    nx = len(tnx)
    m = len(tm)
    kmax = iw[3]
    shift = iw[4] != 0
    cold = iw[5] != 0
    n = nx + m
    w = n + m
    kappa = par[0]
    tol = par[1]
    alpha = par[2]
    beta = par[3]
    for i in range(nx):
        vecs[0, i] = x_k[i]
        vecs[1, i] = w_k[i]
        vecs[2, i] = x_r[i]
    for i in range(m):
        vecs[0, nx + i] = u_prev[i]
        vecs[1, nx + i] = 0.0
        vecs[2, nx + i] = u_r[i]
        vecs[3, i] = u_r[i]
    x0 = vecs[0]
    wv = vecs[1]
    xr = vecs[2]
    ur = vecs[3]
    s = W2[0:N]
    d = W2[N:2 * N]
    rdu = W2[2 * N:3 * N]
    rdx = W2[3 * N:4 * N]
    rp = W2[4 * N:5 * N]
    du = W2[5 * N:6 * N]
    dx = W2[6 * N:7 * N]
    dnu = W2[7 * N:8 * N]
    k = W2[8 * N:9 * N]
    pn = W2[9 * N:10 * N]
    ts = W2[10 * N:11 * N]
    td = W2[11 * N:12 * N]
    trdu = W2[12 * N:13 * N]
    trdx = W2[13 * N:14 * N]
    trp = W2[14 * N:15 * N]
    ZT = W2[15 * N:16 * N]
    NUT = W2[16 * N:17 * N]
    vv = W2[17 * N]
    pv = W2[17 * N + 1]
    tb = W2[17 * N + 2]
    tx = W2[17 * N + 3]
    cb = W2[17 * N + 4]
    Pn = W3[0:N]
    K = W3[N:2 * N]
    _recentre(ur, lim, tm, cb)

    if not _start(Z, NU, x0, wv, mats, lim, N, tnx, tm, shift, cold):
        return 0, STATUS_INFEASIBLE_START, math.inf, math.inf
    r2 = _residuals(Z, NU, x0, wv, xr, ur, cb, mats, lim, kappa, N, tnx, tm, s, d, rdu, rdx, rp)
    if not math.isfinite(r2):
        return 0, STATUS_NONFINITE, math.inf, math.inf
    if r2 < 0.0:
        return 0, STATUS_INFEASIBLE_START, math.inf, math.inf
    it = 0
    status = STATUS_MAX_ITER
    while True:
        rnorm = math.sqrt(r2)
        if rnorm < tol:
            status = STATUS_CONVERGED
            break
        if it >= kmax:
            status = STATUS_MAX_ITER
            break
        if not _newton_direction(d, rdu, rdx, rp, mats, lim, kappa, N, tnx, tm, du, dx, dnu, Pn, pn, K, k, W3,
                                 vv, pv, tb, tx):
            status = STATUS_NONFINITE
            break
        # largest step keeping every slack > 0 (never leave the strict interior)
        tmax = 1e300
        for j in range(N):
            for i in range(m):
                dui = du[j, i]
                ddv = dui - (dx[j - 1, nx + i] if j > 0 else 0.0)
                if dui > 0.0:
                    t = s[j, i] / dui
                    if t < tmax:
                        tmax = t
                elif dui < 0.0:
                    t = -s[j, m + i] / dui
                    if t < tmax:
                        tmax = t
                if ddv > 0.0:
                    t = s[j, 2 * m + i] / ddv
                    if t < tmax:
                        tmax = t
                elif ddv < 0.0:
                    t = -s[j, 3 * m + i] / ddv
                    if t < tmax:
                        tmax = t
        if not math.isfinite(tmax) and tmax != 1e300:
            status = STATUS_NONFINITE
            break
        # start the backtracking at s = min(1, 0.99 s_max): strictly inside
        step = 1.0 if 0.99 * tmax >= 1.0 else 0.99 * tmax
        accepted = False
        r2t = -1.0
        for _ in range(40):
            for j in range(N):
                for i in range(m):
                    ZT[j, i] = Z[j, i] + step * du[j, i]
                for i in range(n):
                    ZT[j, m + i] = Z[j, m + i] + step * dx[j, i]
                    NUT[j, i] = NU[j, i] + step * dnu[j, i]
            r2t = _residuals(ZT, NUT, x0, wv, xr, ur, cb, mats, lim, kappa, N, tnx, tm, ts, td, trdu, trdx, trp)
            if r2t >= 0.0 and math.sqrt(r2t) <= (1.0 - alpha * step) * rnorm:
                accepted = True
                break
            step *= beta
        it += 1
        if not accepted:
            status = STATUS_NO_STEP if math.isfinite(r2t) else STATUS_NONFINITE
            break
        for j in range(N):
            for i in range(w):
                Z[j, i] = ZT[j, i]
            for i in range(n):
                NU[j, i] = NUT[j, i]
                rdx[j, i] = trdx[j, i]
                rp[j, i] = trp[j, i]
            for i in range(4 * m):
                s[j, i] = ts[j, i]
                d[j, i] = td[j, i]
            for i in range(m):
                rdu[j, i] = trdu[j, i]
        r2 = r2t
    rpn = 0.0
    for j in range(N):
        for i in range(n):
            rpn += rp[j, i] * rp[j, i]
    return it, status, math.sqrt(r2), math.sqrt(rpn)


@njit(cache=True, fastmath=_FM)
def start_kernel(mats, lim, vecs, iw, Z, NU, tnx, tm):
    """Test entry: the start point (warm shift or cold) only; returns False if infeasible."""
    return _start(Z, NU, vecs[0], vecs[1], mats, lim, iw[0], tnx, tm, iw[4] != 0, iw[5] != 0)


@njit(cache=True, fastmath=_FM)
def newton_direction_kernel(mats, lim, vecs, par, iw, Z, NU, W2, W3, out_dz, out_dnu, tnx, tm):
    """Test entry: residuals and the structured Newton step at (Z, NU) (no start, no line search).

    Writes Δz (N, n+m) and Δν (N, n); returns the squared residual norm (−1 if infeasible).
    """
    N = iw[0]
    nx = len(tnx)
    m = len(tm)
    n = nx + m
    kappa = par[0]
    s = W2[0:N]
    d = W2[N:2 * N]
    rdu = W2[2 * N:3 * N]
    rdx = W2[3 * N:4 * N]
    rp = W2[4 * N:5 * N]
    du = W2[5 * N:6 * N]
    dx = W2[6 * N:7 * N]
    dnu = W2[7 * N:8 * N]
    k = W2[8 * N:9 * N]
    pn = W2[9 * N:10 * N]
    cb = W2[17 * N + 4]
    _recentre(vecs[3], lim, tm, cb)
    r2 = _residuals(Z, NU, vecs[0], vecs[1], vecs[2], vecs[3], cb, mats, lim, kappa, N, tnx, tm, s, d, rdu, rdx, rp)
    if r2 < 0.0:
        return r2
    if not _newton_direction(d, rdu, rdx, rp, mats, lim, kappa, N, tnx, tm, du, dx, dnu, W3[0:N], pn, W3[N:2 * N],
                             k, W3, W2[17 * N], W2[17 * N + 1], W2[17 * N + 2], W2[17 * N + 3]):
        return -2.0
    for j in range(N):
        for i in range(m):
            out_dz[j, i] = du[j, i]
        for i in range(n):
            out_dz[j, m + i] = dx[j, i]
            out_dnu[j, i] = dnu[j, i]
    return r2


@njit(cache=True, fastmath=_FM)
def _repeat_solve(reps, mats, lim, vecs, par, iw, Z, NU, W2, W3, x_k, u_prev, w_k, x_r, u_r, tnx, tm, Z0, NU0):
    """``reps`` solves of the same sample from the same start (Z0, NU0), in the kernel
    (the benchmark's solver-internal time); returns the last solve's output."""
    out = (0, STATUS_CONVERGED, 0.0, 0.0)
    iw5 = iw[5]
    for _ in range(reps):
        for j in range(Z.shape[0]):
            for i in range(Z.shape[1]):
                Z[j, i] = Z0[j, i]
            for i in range(NU.shape[1]):
                NU[j, i] = NU0[j, i]
        iw[5] = iw5
        out = fast_mpc_solve(mats, lim, vecs, par, iw, Z, NU, W2, W3, x_k, u_prev, w_k, x_r, u_r, tnx, tm)
    return out


# ---------------------------------------------------------------------------
# Python wrapper
# ---------------------------------------------------------------------------


def _check_limits(u_min, u_max, m):
    """(u_min, u_max) as float arrays of shape (m,), finite, u_min < u_max; else ValueError."""
    lo = np.asarray(u_min, dtype=np.float64).ravel()
    hi = np.asarray(u_max, dtype=np.float64).ravel()
    if lo.shape != (m,) or hi.shape != (m,):
        raise ValueError(f"u_min and u_max must have shape ({m},), got {lo.shape} and {hi.shape}")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo < hi)):
        raise ValueError(f"u_min < u_max must be finite, got u_min={lo}, u_max={hi}")
    return lo, hi


class FastMPCSolver(PlanAccess):
    """The Fast MPC solver for one :class:`MPCProblem` (workspaces allocated once).

    Parameters
    ----------
    problem : MPCProblem
    kappa : barrier weight κ (fixed, thesis §3.3.3), > 0
    kmax : iteration cap Kmax (Alg. 3.2), 1 … 100
    tol : stop when ‖(r_d, r_p)‖ < tol (the ε of Alg. 3.2), > 0
    alpha_ls : line-search α_l in (0, 0.5) (Alg. 3.1)
    beta_ls : line-search β_l in (0, 1) (Alg. 3.1)

    Attributes
    ----------
    Z : (N, n+m) current plan, row j = [u_j, x_{j+1}, u_prev,{j+1}] (z of (3.24), augmented)
    NU : (N, n) multipliers ν
    vecs : (4, n) per-solve data rows x̃_0, w̃, x̃_r, u_r (filled by :meth:`solve`)
    """

    def __init__(self, problem: MPCProblem, kappa: float = 1e-3, kmax: int = 5, tol: float = 1e-3,
                 alpha_ls: float = 0.01, beta_ls: float = 0.5):
        if not (isinstance(kappa, (int, float)) and math.isfinite(kappa) and kappa > 0):
            raise ValueError(f"kappa must be a finite number > 0, got {kappa!r}")
        if isinstance(kmax, bool) or not isinstance(kmax, (int, np.integer)) or not 1 <= kmax <= 100:
            raise ValueError(f"kmax must be an integer in 1 … 100, got {kmax!r}")
        if not (isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0):
            raise ValueError(f"tol must be a finite number > 0, got {tol!r}")
        if not 0.0 < alpha_ls < 0.5:
            raise ValueError(f"alpha_ls must be in (0, 0.5), got {alpha_ls!r}")
        if not 0.0 < beta_ls < 1.0:
            raise ValueError(f"beta_ls must be in (0, 1), got {beta_ls!r}")
        pb = problem
        self.problem = pb
        N, n, m, nx = pb.N, pb.n, pb.m, pb.nx
        p = max(nx, m)
        mats = np.zeros((5, p, p))
        mats[0, :nx, :nx] = pb.A
        mats[1, :nx, :m] = pb.B
        mats[2, :nx, :nx] = pb.Qx
        mats[3, :nx, :nx] = pb.Qf
        mats[4, :m, :m] = pb.R
        self._mats = mats
        lim = np.zeros((4, m))
        lim[0], lim[1], lim[2] = pb.u_min, pb.u_max, pb.du_max
        lim[3, 0] = pb.reg
        self._lim = lim
        self.vecs = np.zeros((4, n))
        self.par = np.array([kappa, tol, alpha_ls, beta_ls], dtype=np.float64)
        self._iw = np.array([N, nx, m, kmax, 1, 1], dtype=np.int64)
        # the dimensions as tuple types: the kernels are compiled per (nx, m) with
        # constant loop bounds (len of a UniTuple is a compile-time constant)
        self._tnx = (0,) * nx
        self._tm = (0,) * m
        self.Z = np.zeros((N, n + m))
        self.NU = np.zeros((N, n))
        self._W2 = np.zeros((17 * N + 8, max(n + m, 4 * m)))
        self._W3 = np.zeros((2 * N + 8, n, n))
        self._have_plan = False
        self.kappa = float(kappa)
        self.kmax = int(kmax)
        self._out = (0, STATUS_CONVERGED, 0.0, 0.0)

    def set_kmax(self, kmax: int) -> None:
        """Change the iteration cap Kmax (1 … 100)."""
        if isinstance(kmax, bool) or not isinstance(kmax, (int, np.integer)) or not 1 <= kmax <= 100:
            raise ValueError(f"kmax must be an integer in 1 … 100, got {kmax!r}")
        self._iw[3] = int(kmax)
        self.kmax = int(kmax)

    def reset(self) -> None:
        """Forget the plan: the next solve cold-starts."""
        self._have_plan = False

    def set_amplitude_limits(self, u_min, u_max) -> None:
        """Replace the amplitude limits u_min < u_max (m,) [rad] of every stage (the
        law's deviation limits move with the surface positions at engage); the
        rate limit is unchanged. Forgets the plan."""
        lo, hi = _check_limits(u_min, u_max, self.problem.m)
        self._lim[0] = lo
        self._lim[1] = hi
        self._have_plan = False

    def solve(self, x0, u_prev, w, xr, ur, shift: bool = True) -> QPStatus:
        """Solve the barrier problem of one sample.

        Parameters
        ----------
        x0 : current state estimate (nx,) float64 array
        u_prev : the command applied last (m,) — the first move's rate constraint (4.12d–e)
        w : disturbance / process-noise mean w̄ in the prediction (nx,)
        xr, ur : steady-state target (nx,), (m,)
        (all float64 NumPy arrays; not checked here — the law validates its inputs)
        shift : warm start from the previous plan shifted one step (3.33); False
            re-uses the previous plan unshifted (the same sample solved again)

        Returns
        -------
        status : QPStatus (an IntEnum: its value is the ``STATUS_*`` code); the
            plan is in :attr:`Z` (u_0 = ``Z[0, :m]``)
        """
        iw = self._iw
        iw[4] = shift
        iw[5] = not self._have_plan
        out = fast_mpc_solve(self._mats, self._lim, self.vecs, self.par, iw, self.Z, self.NU, self._W2, self._W3,
                             x0, u_prev, w, xr, ur, self._tnx, self._tm)
        self._out = out
        st = out[1]
        self._have_plan = st <= STATUS_NO_STEP
        return STATUSES[st]

    def kernel_time_us(self, x0, u_prev, w, xr, ur, shift: bool = True, repeats: int = 20) -> float:
        """Solve one sample like :meth:`solve` and return the time per solve inside the
        compiled kernel [µs]: ``repeats`` solves from the same start in one kernel call
        (timed from Python, the one dispatch shared by all), divided by ``repeats``.
        The solver ends in the state one :meth:`solve` would leave."""
        if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
            raise ValueError(f"repeats must be an integer ≥ 1, got {repeats!r}")
        iw = self._iw
        iw[4] = shift
        iw[5] = not self._have_plan
        Z0 = self.Z.copy()
        NU0 = self.NU.copy()
        t0 = time.perf_counter_ns()
        out = _repeat_solve(repeats, self._mats, self._lim, self.vecs, self.par, iw, self.Z, self.NU, self._W2,
                            self._W3, x0, u_prev, w, xr, ur, self._tnx, self._tm, Z0, NU0)
        t1 = time.perf_counter_ns()
        self._out = out
        self._have_plan = out[1] <= STATUS_NO_STEP
        return (t1 - t0) / repeats / 1e3

    @property
    def stats(self) -> QPStats:
        """:class:`QPStats` of the last solve (no solver-internal time: see :meth:`kernel_time_us`)."""
        it, st, res, _rpn = self._out
        return QPStats(STATUSES[st], int(it), float(res), None)

    @property
    def last(self) -> dict:
        """``iterations``, ``status``, ``residual``, ``primal_residual`` of the last solve."""
        it, st, res, rpn = self._out
        return {"iterations": it, "status": st, "residual": res, "primal_residual": rpn}

    def set_plan(self, z, nu) -> None:
        """Set the iterate (z, ν) (vectors); the next solve warm-starts from it."""
        pb = self.problem
        self.Z[:] = np.asarray(z, float).reshape(pb.N, pb.n + pb.m)
        self.NU[:] = np.asarray(nu, float).reshape(pb.N, pb.n)
        self._have_plan = True

    def initial_point(self, x0, u_prev, w, shift: bool = True):
        """The start point the next :meth:`solve` would use (warm start (3.33)
        repaired into the interior, or cold start) — for tests. Returns (z, ν)
        vectors; the solver state is not changed."""
        pb = self.problem
        V = np.zeros((4, pb.n))
        V[0, :pb.nx], V[0, pb.nx:], V[1, :pb.nx] = x0, u_prev, w
        iw = self._iw.copy()
        iw[4] = shift
        iw[5] = not self._have_plan
        Z = self.Z.copy()
        NU = self.NU.copy()
        if not start_kernel(self._mats, self._lim, V, iw, Z, NU, self._tnx, self._tm):
            raise ValueError("no strictly feasible start exists for these bounds")
        return Z.ravel(), NU.ravel()

    def newton_step(self, x0_t, w_t, xr_t, ur, z, nu):
        """Structured Newton step (3.30) at (z, ν) — for tests. Returns (Δz, Δν) as vectors."""
        pb = self.problem
        V = np.zeros((4, pb.n))
        V[0], V[1], V[2] = x0_t, w_t, xr_t
        V[3, :pb.m] = ur
        Z = np.ascontiguousarray(np.asarray(z, float).reshape(pb.N, pb.n + pb.m))
        NU = np.ascontiguousarray(np.asarray(nu, float).reshape(pb.N, pb.n))
        dz = np.zeros_like(Z)
        dnu = np.zeros_like(NU)
        r2 = newton_direction_kernel(self._mats, self._lim, V, self.par, self._iw, Z, NU, self._W2, self._W3, dz, dnu,
                                     self._tnx, self._tm)
        if r2 == -1.0:
            raise ValueError("z is not strictly feasible (P z < h violated)")
        if r2 < 0:
            raise ValueError("a reduced Hessian block is not positive definite")
        return dz.ravel(), dnu.ravel()
