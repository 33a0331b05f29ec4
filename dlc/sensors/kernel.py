"""One compiled step of the whole sensor suite (:meth:`dlc.sensors.Sensors.sense`).

:func:`sense_step` does per 120 Hz step what :meth:`dlc.sensors.channel.Channel.sense`
does for each of the 15 channels of :data:`dlc.sensors.suite.CHANNELS`, plus the vane
kinematics and the derived outputs (Mach, q̄, track, γ, the radar altimeter's range), with
the same floating-point operations in the same order (the results are bit for bit those
of the Python channels: ``tests/sensors_test.py`` compares them). The standard normals
are the channels' own streams, pre-drawn into ``W`` (drift) and ``N`` (noise) by
:class:`dlc.sensors.suite.Sensors` and refilled there when :func:`sense_step` reports a
buffer nearly used up.

Array layout (float64 unless noted):

* ``C[c]`` (one row per channel): the parameters a, gain, noise_sd, quant, drift_phi,
  drift_c, wrap (0/1), divisor, then the state y (lag state), hold (held output), left
  (steps to the next sample), drift, bias;
* ``WN[0, c]``, ``WN[1, c]``: the drift and noise normals; ``idx[c]`` (int64): the next
  unused of each;
* ``XO[0]``: the sensed values in :class:`~dlc.laws.base.Measurement` field order but the
  last (``weight_on_wheels``; the pass-through fields copied); ``XO[1, :3]``: α-vane
  lever arm, β-vane lever arm, radar-altimeter maximum height;
* then the truth values (the Measurement fields but the last, in field order) as floats.

Four arrays and floats per call: each array argument costs Numba's dispatcher several
float arguments, and filling an input array from Python costs more than both.
"""

from __future__ import annotations

import math

import numba
import numpy as np

# columns of C: parameters, then state
A, GAIN, NOISE_SD, QUANT, DRIFT_PHI, DRIFT_C, WRAP, DIVISOR = range(8)
Y, HOLD, LEFT, DRIFT, BIAS = range(8, 13)
#: the width of C
N_COLUMNS = 13

_PI = math.pi
_TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, inline="always")
def _wrap(a):
    return (a + _PI) % _TWO_PI - _PI


@numba.njit(cache=True, inline="always")
def _channel(c, x, P, WN, idx):
    """:meth:`Channel.sense` of channel ``c`` (same operations, same order)."""
    S = P
    y = S[c, Y]
    wrap = P[c, WRAP] != 0.0
    if wrap:
        y += P[c, A] * _wrap(x - y)
    else:
        y += P[c, A] * (x - y)
    if y != y:
        y = x
    S[c, Y] = y
    left = S[c, LEFT] - 1.0
    if left > 0.0:
        S[c, LEFT] = left
        return S[c, HOLD]
    S[c, LEFT] = P[c, DIVISOR]
    if P[c, DRIFT_C] > 0.0:
        S[c, DRIFT] = P[c, DRIFT_PHI] * S[c, DRIFT] + P[c, DRIFT_C] * WN[0, c, idx[c, 0]]
        idx[c, 0] += 1
    v = P[c, GAIN] * y + S[c, BIAS] + S[c, DRIFT]
    if P[c, NOISE_SD] > 0.0:
        v += P[c, NOISE_SD] * WN[1, c, idx[c, 1]]
        idx[c, 1] += 1
    q = P[c, QUANT]
    if q > 0.0:
        n = v / q
        if -4.5e15 < n < 4.5e15:
            v = q * round(n)
    if wrap:
        v = x + _wrap(v - x)
    S[c, HOLD] = v
    return v


@numba.njit(cache=True)
def sense_step(XO, C, WN, idx, t_s, alpha_t, beta_t, q_t, p_t, r_t, theta_t, phi_t, psi_t, gamma_t, track_t,
               v_true, gs_true, mach_t, qbar_t, h_sl, h, vs_true, north, east, nz_t, alpha_trim, canard, elevator,
               throttle):
    """One 120 Hz step of the suite (see the module docstring); returns 1 when a normals
    buffer has fewer than two unused values left (the caller refills it), else 0."""
    O, K = XO[0], XO[1]
    # vane kinematics (Sensors._vane_angles)
    ca, sa = math.cos(alpha_t), math.sin(alpha_t)
    cb, sb = math.cos(beta_t), math.sin(beta_t)
    u, v, w = v_true * ca * cb, v_true * sb, v_true * sa * cb
    if v_true < 1.0:
        alpha_v, beta_v = alpha_t, beta_t
    else:
        w_a = w - q_t * K[0]
        w_b = w - q_t * K[1]
        v_b = v + r_t * K[1]
        alpha_v, beta_v = math.atan2(w_a, u), math.atan2(v_b, math.sqrt(u * u + w_b * w_b))
    alpha = _channel(0, alpha_v, C, WN, idx)
    beta = _channel(1, beta_v, C, WN, idx)
    speed = _channel(2, v_true, C, WN, idx)
    if v_true > 0.1:
        ratio = speed / v_true
        mach, qbar = mach_t * ratio, qbar_t * ratio * ratio
    else:
        mach, qbar = mach_t, qbar_t
    altitude = _channel(3, h_sl, C, WN, idx)
    theta = _channel(4, theta_t, C, WN, idx)
    phi = _channel(5, phi_t, C, WN, idx)
    psi = _channel(6, psi_t, C, WN, idx)
    p = _channel(7, p_t, C, WN, idx)
    q = _channel(8, q_t, C, WN, idx)
    r = _channel(9, r_t, C, WN, idx)
    gs = _channel(10, gs_true, C, WN, idx)
    e_cross = _channel(11, 0.0, C, WN, idx)
    vs = _channel(12, vs_true, C, WN, idx)
    track = track_t + math.atan2(e_cross, gs) if gs > 0.1 else track_t
    gamma = gamma_t + math.atan2(vs, gs) - math.atan2(vs_true, gs_true)
    nz = _channel(13, nz_t, C, WN, idx)
    agl = _channel(14, h, C, WN, idx)
    if not h <= K[2]:
        agl = np.nan
    O[0] = t_s
    O[1] = alpha
    O[2] = beta
    O[3] = q
    O[4] = p
    O[5] = r
    O[6] = theta
    O[7] = phi
    O[8] = psi
    O[9] = gamma
    O[10] = track
    O[11] = speed
    O[12] = gs
    O[13] = mach
    O[14] = qbar
    O[15] = altitude
    O[16] = agl
    O[17] = vs
    O[18] = north
    O[19] = east
    O[20] = nz
    O[21] = alpha_trim
    O[22] = canard
    O[23] = elevator
    O[24] = throttle
    n_w = WN.shape[2] - 1
    for c in range(idx.shape[0]):
        if idx[c, 0] >= n_w or idx[c, 1] >= n_w:
            return 1
    return 0
