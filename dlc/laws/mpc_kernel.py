"""The MPC law's per-sample array work outside the QP as two compiled calls (issue 10).

:class:`dlc.laws.mpc.MPCLaw.update` calls :func:`measure_target` before ``solver.solve``
(the Kalman measurement update (4.18), the measured disturbances held over the horizon,
the least-squares target (3.18)/(4.11), its canard reserve (:class:`dlc.laws.mpc_reserve.TargetReserve`)
and the clip of its input into the amplitude limits) and :func:`apply_time_update` after it (the rate and position clips of the applied
command and the Kalman time update (4.18) with the measured disturbances). Both write
into arrays the law allocates once per engage (:func:`pack_constants`, :func:`work_rows`): one
flat array of the engagement's constants and one 2-d work array, so that a call passes three
arrays and a few floats (Numba's dispatch costs about 80 ns per array argument).

Same floats as the NumPy expressions they replace: the matrix-vector products are
``np.dot`` into a preallocated output, which Numba hands to the same BLAS ``dgemv`` as
NumPy's ``@``; the element-wise sums, differences and clips are written out in NumPy's
order (``np.clip``: ``min(max(x, lo), hi)`` with NaN passed through); no ``fastmath``
(no contraction into fused multiply-adds; docs/mpc.md "Reproducible on a cold cache").
``tests/mpc_kernel_test.py`` keeps the NumPy form and compares.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: :func:`measure_target` return flags
MEASURED = 0  #: the estimate updated, the target clipped into the limits
NOT_FINITE_ESTIMATE = 1  #: the updated estimate was not finite: restarted at the measurement (counted)
RESERVE = 2  #: (added) the target's canard was fixed at a soft limit of its reserve (TargetReserve.active)

#: rows of the work array (:func:`work_rows`)
W_INNOV, W_CE, W_RES, W_KNOWN, W_DHAT, W_RHS, W_T, W_XR, W_UR, W_A1, W_A2, W_Y = range(12)
#: the engagement flags at the end of the constants (:func:`pack_constants`)
N_FLAGS = 7


def pack_constants(M_kf, Ce, T_target, Ae, Be, T_c, col_c, E_gust, E_gust_rate, E_speed, lo, hi, u0, du,
                   flags) -> np.ndarray:
    """The flat float64 array of an engagement's constants, in the order the kernels read them:
    M_kf, Ce, T_target, Ae, Be, the reserve's T_c and col_c (:class:`dlc.laws.mpc_reserve.TargetReserve`)
    (row-major), E_gust, E_gust_rate, E_speed, lo, hi, u0, du and the :data:`N_FLAGS` flags
    (use_gust, use_rate, use_speed, reserve_on, c_lo, c_hi, ng)."""
    parts = [np.ascontiguousarray(a, dtype=np.float64).ravel() for a in
             (M_kf, Ce, T_target, Ae, Be, T_c, col_c, E_gust, E_gust_rate, E_speed, lo, hi, u0)]
    return np.concatenate(parts + [np.array([du], dtype=np.float64), np.asarray(flags, dtype=np.float64)])


def work_rows(nx: int, ng: int) -> np.ndarray:
    """The zeroed work array (12 rows, see ``W_*``) for nx states and ng γ outputs."""
    return np.zeros((12, max(2 * nx + ng, nx + 3)))


@njit(cache=True, inline="always")
def _clip1(x, lo, hi):
    # np.clip on float64: _NPY_MIN(_NPY_MAX(x, lo), hi), NaN passed through
    m = x if (math.isnan(x) or x > lo) else lo
    return m if (math.isnan(m) or m < hi) else hi


@njit(cache=True, inline="always")
def _views(P, ne):
    ng = int(P[P.shape[0] - 1])
    nx = (ne - ng) // 2
    ny = nx + ng
    o = 0
    M_kf = P[o:o + ne * ny].reshape((ne, ny))
    o += ne * ny
    Ce = P[o:o + ny * ne].reshape((ny, ne))
    o += ny * ne
    T = P[o:o + (nx + 2) * (nx + 3)].reshape((nx + 2, nx + 3))
    o += (nx + 2) * (nx + 3)
    Ae = P[o:o + ne * ne].reshape((ne, ne))
    o += ne * ne
    Be = P[o:o + ne * 2].reshape((ne, 2))
    o += ne * 2
    T_c = P[o:o + (nx + 1) * (nx + 3)].reshape((nx + 1, nx + 3))
    o += (nx + 1) * (nx + 3)
    col_c = P[o:o + nx + 3]
    o += nx + 3
    return nx, ny, o, M_kf, Ce, T, Ae, Be, T_c, col_c


@njit(cache=True)
def measure_target(y0, y1, y2, y3, y4, y5, r_gamma, s_gust, s_rate, s_speed, P, xe, W):
    """One sample before the QP.

    Parameters
    ----------
    y0 … y5 : the measurement deviations (Δα, q, Δθ, [Δδc, Δδe,] [Δγ]; the first ny used), finite
        (checked by the caller); written to ``W[W_Y, :ny]``
    r_gamma : the reference Δγ before the d̂_γ correction [rad]
    s_gust, s_rate, s_speed : the factors of E_gust, E_gust_rate and E_speed this sample
    P : :func:`pack_constants`
    xe : the estimate [x̂; d̂; d̂_γ] (ne,), predicted last sample → updated (in place)
    W : :func:`work_rows`; out: the known disturbance ``W[W_KNOWN, :nx]``, d̂ + w_known
        ``W[W_DHAT, :nx]``, the target's right-hand side ``W[W_RHS, :nx + 3]``, the target
        ``W[W_XR, :nx]``, ``W[W_UR, :2]``

    Returns
    -------
    flags : MEASURED (0), plus NOT_FINITE_ESTIMATE (1: the estimate restarted at [y_x; 0], the caller
        counts it), plus RESERVE (2: the target's canard fixed at a soft limit of its reserve, as
        :meth:`dlc.laws.mpc_reserve.TargetReserve.apply` does; then the clip)
    """
    ne = xe.shape[0]
    nx, ny, o, M_kf, Ce, T_target, _Ae, _Be, T_c, col_c = _views(P, ne)
    E_gust = P[o:o + nx]
    E_rate = P[o + nx:o + 2 * nx]
    E_speed = P[o + 2 * nx:o + 3 * nx]
    o += 3 * nx
    lo0, lo1, hi0, hi1 = P[o], P[o + 1], P[o + 2], P[o + 3]
    k = P[P.shape[0] - N_FLAGS:]
    y = W[W_Y][:ny]
    y[0], y[1], y[2] = y0, y1, y2
    if ny > 3:
        y[3] = y3
    if ny > 4:
        y[4] = y4
    if ny > 5:
        y[5] = y5
    # xe + M_kf @ (y - Ce @ xe)
    r_ce = W[W_CE][:ny]
    r_m = W[W_RES][:ny]
    ws = W[W_INNOV][:ne]
    np.dot(Ce, xe, r_ce)
    for i in range(ny):
        r_m[i] = y[i] - r_ce[i]
    np.dot(M_kf, r_m, ws)
    finite = True
    for i in range(ne):
        v = xe[i] + ws[i]
        ws[i] = v
        if not math.isfinite(v):
            finite = False
    code = MEASURED
    if finite:
        for i in range(ne):
            xe[i] = ws[i]
    else:  # np.concatenate([y[:nx], np.zeros(nx + ng)])
        code = NOT_FINITE_ESTIMATE
        for i in range(ne):
            xe[i] = y[i] if i < nx else 0.0
    if k[6] != 0.0:
        r_gamma -= xe[2 * nx]
    # w_known = np.zeros(nx); += E_gust * s_gust; += E_gust_rate * s_rate; += E_speed * s_speed
    w_known = W[W_KNOWN][:nx]
    for i in range(nx):
        w_known[i] = 0.0
    if k[0] != 0.0:
        for i in range(nx):
            w_known[i] += E_gust[i] * s_gust
        if k[1] != 0.0:
            for i in range(nx):
                w_known[i] += E_rate[i] * s_rate
    if k[2] != 0.0:
        for i in range(nx):
            w_known[i] += E_speed[i] * s_speed
    # d_hat = xe[nx:2nx] + w_known; rhs = [-d_hat, r_theta - r_gamma, 0, r_theta] with r_theta = 0
    d_hat = W[W_DHAT][:nx]
    rhs = W[W_RHS][:nx + 3]
    for i in range(nx):
        d_hat[i] = xe[nx + i] + w_known[i]
        rhs[i] = -d_hat[i]
    rhs[nx] = 0.0 - r_gamma
    rhs[nx + 1] = 0.0
    rhs[nx + 2] = 0.0
    t = W[W_T][:nx + 2]
    np.dot(T_target, rhs, t)
    xr = W[W_XR]
    ur = W[W_UR]
    for i in range(nx):
        xr[i] = t[i]
    ur[0] = t[nx]
    ur[1] = t[nx + 1]
    if k[3] != 0.0:  # TargetReserve.apply: the canard kept inside its reserve (pitch balance first)
        c = t[nx]
        c_lo, c_hi = k[4], k[5]
        if c > c_hi or c < c_lo:
            uc = c_hi if c > c_hi else c_lo
            r2 = W[W_A1][:nx + 3]
            for i in range(nx + 3):
                r2[i] = rhs[i] - col_c[i] * uc
            tc = W[W_A2][:nx + 1]
            np.dot(T_c, r2, tc)  # [x_r; u_e] = T_c (rhs − col_c · u_c)
            ok = True
            for i in range(nx + 1):
                if not math.isfinite(tc[i]):
                    ok = False
            if ok:
                for i in range(nx):
                    xr[i] = tc[i]
                ur[0] = uc
                ur[1] = tc[nx]
                code += RESERVE
    ur[0] = _clip1(ur[0], lo0, hi0)
    ur[1] = _clip1(ur[1], lo1, hi1)
    return code


@njit(cache=True)
def all_finite(a):
    """``np.isfinite(a).all()`` of a 2-d array."""
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            if not math.isfinite(a[i, j]):
                return False
    return True


@njit(cache=True)
def apply_time_update(u_new, u_prev, P, xe, W):
    """One sample after the QP: ``u = clip(clip(u_new, u_prev − du, u_prev + du), lo, hi)`` into
    ``u_prev`` (2,) (in place), then ``xe = Ae @ xe + Be @ u; xe[:nx] += W[W_KNOWN, :nx]`` (in
    place). Returns the absolute commands ``(u0[0] + u[0], u0[1] + u[1])`` [rad]."""
    ne = xe.shape[0]
    nx, _ny, o, _M, _C, _T, Ae, Be, _Tc, _cc = _views(P, ne)
    o += 3 * nx
    lo0, lo1, hi0, hi1, c0, e0, du = P[o], P[o + 1], P[o + 2], P[o + 3], P[o + 4], P[o + 5], P[o + 6]
    c = _clip1(u_new[0], u_prev[0] - du, u_prev[0] + du)
    e = _clip1(u_new[1], u_prev[1] - du, u_prev[1] + du)
    u_prev[0] = _clip1(c, lo0, hi0)
    u_prev[1] = _clip1(e, lo1, hi1)
    a1 = W[W_A1][:ne]
    a2 = W[W_A2][:ne]
    np.dot(Ae, xe, a1)
    np.dot(Be, u_prev, a2)
    w_known = W[W_KNOWN]
    for i in range(ne):
        v = a1[i] + a2[i]
        if i < nx:
            v += w_known[i]
        xe[i] = v
    return c0 + u_prev[0], e0 + u_prev[1]
