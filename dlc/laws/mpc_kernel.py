"""The MPC law's per-sample array work outside the QP as two compiled calls (issue 10).

:class:`dlc.laws.mpc.MPCLaw.update` calls :func:`measure_target` before ``solver.solve``
(the Kalman measurement update (4.18), the measured disturbances held over the horizon,
the least-squares target (3.18)/(4.11) and the clip of its input into the amplitude
limits) and :func:`apply_time_update` after it (the rate and position clips of the applied
command and the Kalman time update (4.18) with the measured disturbances). Both write
into arrays the law allocates once (:meth:`MPCLaw._zero`).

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

#: :func:`measure_target` return codes
MEASURED = 0  #: the estimate updated, the target clipped into the limits
NOT_FINITE_ESTIMATE = 1  #: the updated estimate was not finite: restarted at the measurement (counted)
RESERVE = 2  #: (added) as MEASURED but the target's canard is outside its reserve: the caller applies the reserve


@njit(cache=True, inline="always")
def _clip1(x, lo, hi):
    # np.clip on float64: _NPY_MIN(_NPY_MAX(x, lo), hi), NaN passed through
    m = x if (math.isnan(x) or x > lo) else lo
    return m if (math.isnan(m) or m < hi) else hi


@njit(cache=True)
def measure_target(y, r_gamma, s_gust, s_rate, s_speed, xe, M_kf, Ce, T_target, E_gust, E_gust_rate, E_speed,
                   lo, hi, k, ws, r_ce, r_m, w_known, d_hat, rhs, t, xr, ur):
    """One sample before the QP.

    Parameters
    ----------
    y : the measurement deviations (ny,) (finite, checked by the caller)
    xe : the estimate [x̂; d̂; d̂_γ] (ne,), predicted last sample → updated (in place)
    M_kf, Ce, T_target, E_gust, E_gust_rate, E_speed : the design's arrays
    lo, hi : the amplitude limits (deviations) (2,)
    r_gamma : the reference Δγ before the d̂_γ correction [rad]
    s_gust, s_rate, s_speed : the factors of E_gust, E_gust_rate and E_speed this sample
    k : the constants of the engagement (use_gust, use_rate, use_speed, reserve_on, c_lo, c_hi, ng):
        whether each disturbance term is used (1.0/0.0), whether the canard reserve is on, its soft
        limits (deviations), whether d̂_γ is estimated
    ws : work (ne,) for the innovation product
    r_ce, r_m : work (ny,) for C_e x̂e and the innovation
    w_known, d_hat, rhs, t, xr, ur : outputs (nx,), (nx,), (nx + 3,), (nx + 2,), (nx,), (2,)

    Returns
    -------
    code : MEASURED (0) plus NOT_FINITE_ESTIMATE (1: the estimate restarted at [y_x; 0], the caller
        counts it) plus RESERVE (2: xr, ur unclipped, the caller applies
        :class:`dlc.laws.mpc_reserve.TargetReserve`)
    """
    nx = w_known.shape[0]
    ne = xe.shape[0]
    ny = y.shape[0]
    # xe + M_kf @ (y - Ce @ xe)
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
    for i in range(nx):
        w_known[i] = 0.0
    if k[0] != 0.0:
        for i in range(nx):
            w_known[i] += E_gust[i] * s_gust
        if k[1] != 0.0:
            for i in range(nx):
                w_known[i] += E_gust_rate[i] * s_rate
    if k[2] != 0.0:
        for i in range(nx):
            w_known[i] += E_speed[i] * s_speed
    # d_hat = xe[nx:2nx] + w_known; rhs = [-d_hat, r_theta - r_gamma, 0, r_theta] with r_theta = 0
    for i in range(nx):
        d_hat[i] = xe[nx + i] + w_known[i]
        rhs[i] = -d_hat[i]
    rhs[nx] = 0.0 - r_gamma
    rhs[nx + 1] = 0.0
    rhs[nx + 2] = 0.0
    np.dot(T_target, rhs, t)
    for i in range(nx):
        xr[i] = t[i]
    ur[0] = t[nx]
    ur[1] = t[nx + 1]
    if k[3] != 0.0:
        c = t[nx]
        if c > k[5] or c < k[4]:
            return code + RESERVE
    ur[0] = _clip1(ur[0], lo[0], hi[0])
    ur[1] = _clip1(ur[1], lo[1], hi[1])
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
def apply_time_update(u_new, u_prev, du, lo, hi, Ae, Be, w_known, xe, a1, a2, u_out, u0):
    """One sample after the QP: ``u = clip(clip(u_new, u_prev − du, u_prev + du), lo, hi)`` into
    ``u_out`` (2,) (``u_out`` may be ``u_prev``), then ``xe = Ae @ xe + Be @ u; xe[:nx] += w_known``
    (in place; a1, a2 work (ne,)). Returns the absolute commands ``(u0[0] + u[0], u0[1] + u[1])``."""
    c = _clip1(u_new[0], u_prev[0] - du, u_prev[0] + du)
    e = _clip1(u_new[1], u_prev[1] - du, u_prev[1] + du)
    u_out[0] = _clip1(c, lo[0], hi[0])
    u_out[1] = _clip1(e, lo[1], hi[1])
    np.dot(Ae, xe, a1)
    np.dot(Be, u_out, a2)
    nx = w_known.shape[0]
    for i in range(xe.shape[0]):
        v = a1[i] + a2[i]
        if i < nx:
            v += w_known[i]
        xe[i] = v
    return u0[0] + u_out[0], u0[1] + u_out[1]
