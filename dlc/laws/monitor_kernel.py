"""The seven actuator monitors of the surface stage as one compiled call per frame (issue 10).

:class:`MonitorBank` holds the state of the :class:`~dlc.laws.monitor.ActuatorMonitor` objects
of a :class:`~dlc.laws.monitor.SurfaceMonitor` in one preallocated array (one row per surface)
and :func:`bank_step` runs, for all of them at once, what :meth:`ActuatorMonitor.update` and
:meth:`ActuatorMonitor.test` (with its :class:`~dlc.laws.monitor.LockIn`) or
:meth:`ActuatorMonitor.test_pause` do while **no surface has failed**: the same operations in
the same order on IEEE doubles (``@njit`` without fast-math: no reassociation, no fused
multiply-adds), so the states are bit for bit those of the Python objects.

What is left to Python: building a :class:`~dlc.laws.monitor.Failure` (the kind estimate,
:meth:`ActuatorMonitor.classify`) and everything after a declaration. The kernel flags a
surface whose persistence counter (of the residual or of the lock-in) reaches its limit in
this frame; the caller then copies the state back into the objects (:meth:`MonitorBank.store`)
and declares the failure there, as the Python path would have in the same frame
(``dlc.surface_stage.SurfaceStage`` then stays on the Python path for the rest of the flight).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# per-surface row: parameters, state, the lock-in's sums, the position history (ring) and the
# lock-in's ring of (e d, e d~, d^2)
LO, HI, DR, A, B, A2, B2, A3, B3 = range(9)
R, Y, Y2, Y3, COUNT, POS, RES, C, TRES, TCOUNT = range(9, 19)
LK, LSI, LSQ, LSD, LFULL, LAMP, LRATIO, LEXISTS = range(19, 27)
FLAG, HSTART = 27, 28
HIST = 29
# global row (index = number of surfaces): thresholds and the test signal's coefficients
G_TH, G_PERS, G_TPERS, G_FRAC, G_FLOOR, G_N, G_H = range(7)
G_S, G_C = 8, 14  # six sine and six cosine coefficients (ActiveTestSignal.s, .c)


@njit(cache=True)
def bank_step(c0, p0, c1, p1, c2, p2, c3, p3, c4, p4, c5, p5, c6, p6, mode, sn, cs, S):  # pragma: no cover - compiled
    """One frame of the seven monitors: ``c_i``/``p_i`` command and measured position [deg] of
    surface i (``SURFACES`` order); ``mode`` 1: the active test ran this frame (``sn``, ``cs``:
    sin and cos of its phase), 2: it stopped this frame (the lock-ins pause), 0: neither.
    Returns 1 if a surface's counter reached its persistence (row ``FLAG``: 1 by the residual,
    2 by the lock-in), else 0."""
    g = S.shape[0] - 1
    th = S[g, G_TH]
    pers = S[g, G_PERS]
    H = int(S[g, G_H])
    out = 0
    for i in range(7):
        if i == 0:
            cmd, meas = c0, p0
        elif i == 1:
            cmd, meas = c1, p1
        elif i == 2:
            cmd, meas = c2, p2
        elif i == 3:
            cmd, meas = c3, p3
        elif i == 4:
            cmd, meas = c4, p4
        elif i == 5:
            cmd, meas = c5, p5
        else:
            cmd, meas = c6, p6
        row = S[i]
        if not math.isfinite(meas):
            meas = row[POS]
            miss = True
        else:
            miss = False
        row[POS] = meas
        hs = int(row[HSTART])  # the oldest sample; pop(0) + append = overwrite it, advance
        row[HIST + hs] = meas
        row[HSTART] = (hs + 1) % H
        c = cmd if math.isfinite(cmd) else row[Y]
        lo = row[LO]
        hi = row[HI]
        c = lo if c < lo else hi if c > hi else c
        row[C] = c
        r0 = row[R]
        d = c - r0
        dr = row[DR]
        r = r0 + (dr if d > dr else -dr if d < -dr else d)
        yp = row[Y]
        y2p = row[Y2]
        rs = r + r0
        y3 = row[A3] * rs + row[B3] * row[Y3]
        row[Y3] = y3
        y = row[A] * rs + row[B] * yp
        row[Y] = y
        y2 = row[A2] * rs + row[B2] * y2p
        row[Y2] = y2
        row[R] = r
        if y <= y2:
            lo_env, hi_env = y, y2
        else:
            lo_env, hi_env = y2, y
        res = lo_env - meas if meas < lo_env else hi_env - meas if meas > hi_env else 0.0
        row[RES] = res
        lo_t = lo_env
        if yp < lo_t:
            lo_t = yp
        if y2p < lo_t:
            lo_t = y2p
        if y3 < lo_t:
            lo_t = y3
        hi_t = hi_env
        if yp > hi_t:
            hi_t = yp
        if y2p > hi_t:
            hi_t = y2p
        if y3 > hi_t:
            hi_t = y3
        row[TRES] = lo_t - meas if meas < lo_t else hi_t - meas if meas > hi_t else 0.0
        if miss or abs(res) > th:
            row[COUNT] += 1.0
        elif row[COUNT] > 0.0:
            row[COUNT] -= 1.0
        if row[COUNT] >= pers:
            row[FLAG] = 1.0
            out = 1
    if mode == 1:
        n = int(S[g, G_N])
        base = HIST + H
        for i in range(6):
            row = S[i]
            if row[FLAG] != 0.0:  # declared by its residual in this frame: ActuatorMonitor.test returns
                continue
            row[LEXISTS] = 1.0
            e = row[TRES]
            si = S[g, G_S + i]
            ci = S[g, G_C + i]
            d = si * sn + ci * cs
            dq = si * cs - ci * sn
            x0 = e * d
            x1 = e * dq
            x2 = d * d
            k = int(row[LK])
            j = base + 3 * k
            o0 = row[j]
            o1 = row[j + 1]
            o2 = row[j + 2]
            row[j] = x0
            row[j + 1] = x1
            row[j + 2] = x2
            row[LK] = (k + 1) % n
            row[LSI] += x0 - o0
            row[LSQ] += x1 - o1
            row[LSD] += x2 - o2
            if row[LFULL] < n:
                row[LFULL] += 1.0
                lmiss = False
            elif row[LSD] <= 1e-12:
                row[LAMP] = 0.0
                row[LRATIO] = 0.0
                lmiss = False
            else:
                m = math.sqrt(row[LSI] * row[LSI] + row[LSQ] * row[LSQ])
                ratio = m / row[LSD]
                row[LRATIO] = ratio
                amp = ratio * math.sqrt(2.0 * row[LSD] / n)
                row[LAMP] = amp
                lmiss = ratio > S[g, G_FRAC] and amp > S[g, G_FLOOR]
            if lmiss:
                row[TCOUNT] += 1.0
            elif row[TCOUNT] > 0.0:
                row[TCOUNT] -= 1.0
            if row[TCOUNT] >= S[g, G_TPERS]:
                row[FLAG] = 2.0
                out = 1
    elif mode == 2:
        n = int(S[g, G_N])
        base = HIST + H
        for i in range(6):
            row = S[i]
            if row[LFULL] != 0.0:  # LockIn.reset
                for j in range(base, base + 3 * n):
                    row[j] = 0.0
                row[LK] = 0.0
                row[LSI] = 0.0
                row[LSQ] = 0.0
                row[LSD] = 0.0
                row[LFULL] = 0.0
                row[LAMP] = 0.0
                row[LRATIO] = 0.0
            row[TCOUNT] = 0.0
    return out


class MonitorBank:
    """The state of seven healthy :class:`~dlc.laws.monitor.ActuatorMonitor` objects in one array.

    ``monitors``: the seven monitors in ``SURFACES`` order (one :class:`MonitorConfig`);
    ``test_config``: the :class:`~dlc.laws.monitor.ActiveTestConfig` of the lock-ins (None: no
    test). :meth:`load` copies the objects' state in, :meth:`store` copies it back out (the
    objects are then as :meth:`ActuatorMonitor.update` / ``test`` would have left them)."""

    def __init__(self, monitors, test_config=None):
        self.monitors = tuple(monitors)
        if len(self.monitors) != 7:
            raise ValueError("MonitorBank: seven monitors (dlc.laws.monitor.SURFACES)")
        cfg = self.monitors[0].cfg
        self.H = int(cfg.window_frames) + 1
        self.test_config = test_config
        self.n = int(test_config.window_frames) if test_config is not None else 1
        self.S = np.zeros((8, HIST + self.H + 3 * self.n))
        gr = self.S[7]
        gr[G_TH], gr[G_PERS] = cfg.threshold_deg, cfg.persistence_frames
        if test_config is not None:
            gr[G_TPERS], gr[G_FRAC] = test_config.persistence_frames, test_config.lockin_fraction
            gr[G_FLOOR] = test_config.lockin_floor_deg
        gr[G_N], gr[G_H] = self.n, self.H

    def set_test_signal(self, signal) -> None:
        """The six sine and cosine coefficients of an :class:`~dlc.laws.monitor.ActiveTestSignal`."""
        self.S[7, G_S:G_S + 6] = signal.s
        self.S[7, G_C:G_C + 6] = signal.c

    def load(self) -> None:
        """Copy the monitors' state (healthy, after ``reset``) into the array."""
        for i, m in enumerate(self.monitors):
            row = self.S[i]
            if m.cfg is not self.monitors[0].cfg and m.cfg != self.monitors[0].cfg:
                raise ValueError("MonitorBank: the monitors must share one MonitorConfig")
            row[LO:B3 + 1] = (m.lo, m.hi, m.dr, m.a, m.b, m.a2, m.b2, m.a3, m.b3)
            row[R:TCOUNT + 1] = (m.r, m.y, m.y2, m.y3, m.count, m.position_deg, m.residual_deg, m.c,
                                 m.test_residual_deg, m.tcount)
            row[FLAG], row[HSTART] = 0.0, 0.0
            row[HIST:HIST + self.H] = m.hist
            li = m.lockin
            base = HIST + self.H
            if li is None:
                row[LK:LEXISTS + 1] = 0.0
                row[base:] = 0.0
            else:
                if li.n != self.n:
                    raise ValueError("MonitorBank: the lock-in window differs from the test config's")
                row[LK:LEXISTS + 1] = (li.k, li.si, li.sq, li.sd, li.full, li.amp_deg, li.ratio, 1.0)
                row[base:base + 3 * self.n] = [v for x in li.buf for v in x]

    def store(self) -> None:
        """Copy the array's state back into the monitor objects."""
        from dlc.laws.monitor import LockIn

        S = self.S.tolist()
        H, n = self.H, self.n
        base = HIST + H
        for i, m in enumerate(self.monitors):
            row = S[i]
            m.r, m.y, m.y2, m.y3 = row[R], row[Y], row[Y2], row[Y3]
            m.count, m.tcount = int(row[COUNT]), int(row[TCOUNT])
            m.position_deg, m.residual_deg, m.c, m.test_residual_deg = row[POS], row[RES], row[C], row[TRES]
            hs = int(row[HSTART])
            m.hist = row[HIST + hs:HIST + H] + row[HIST:HIST + hs]
            if row[LEXISTS]:
                li = m.lockin
                if li is None:
                    li = m.lockin = LockIn(self.test_config)
                li.buf = [(row[j], row[j + 1], row[j + 2]) for j in range(base, base + 3 * n, 3)]
                li.k, li.full = int(row[LK]), int(row[LFULL])
                li.si, li.sq, li.sd, li.amp_deg, li.ratio = row[LSI], row[LSQ], row[LSD], row[LAMP], row[LRATIO]

    def flags(self) -> tuple:
        """Per surface: 0, 1 (declared by the residual) or 2 (by the lock-in) in the last frame."""
        return tuple(int(v) for v in self.S[:7, FLAG])
