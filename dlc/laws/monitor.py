"""Actuator monitor: model-matching failure detection for each surface (issue 9, item 2).

Per surface, the monitor runs the nominal actuator model of the FCS generator
(``dlc/airframe/fcs.py`` ``_actuator``; docs/fcs.md §1 "actuators") on the
commanded position and compares it with the measured position. The model is the
exact discrete JSBSim chain at the 120 Hz frame, command held over the frame
(sample-and-hold):

    c_k = clip(u_k, lo, hi)                                  (travel clamp)
    r_k = r_{k−1} + clip(c_k − r_{k−1}, ±R·dt)               (JSBSim rate_limit)
    y_k = a (r_k + r_{k−1}) + b y_{k−1},  a = dt/τ / (2 + dt/τ), b = (2 − dt/τ)/(2 + dt/τ)
                                                             (JSBSim lag: Tustin, τ = 0.05 s)

The servos are ideal (aerodynamic hinge moments do not load them in the model), so
the residual ``|y_k − y_meas,k|`` of a healthy actuator is zero up to rounding,
whatever the turbulence or the stick.

A slower actuator is a parameter uncertainty, not a failure (issue 9: "actuator
time constant", twice as slow): the chain is run twice, with τ and with
``tau_max_factor`` · τ (the same rate-limited input r_k), and the residual is the
distance of the measurement from the envelope [min(y_k, y'_k), max(y_k, y'_k)]
(0 inside it). For a rate-limited move the two lags differ by R·Δτ (2.8° at
56 °/s and Δτ = 0.05 s), more than the threshold; a stuck, runaway or floating
surface leaves both. (For a lag time constant between the two the output is not
exactly inside the envelope — e.g. after a short pulse — but the excess is a
small part of the threshold: tests/monitor_test.py flies τ, 1.5 τ and 2 τ.) The threshold covers what is not modelled
in the comparison itself: a one-frame misalignment of command and measurement
(≤ R·dt per frame, 0.47° for canards/elevons, 0.83° for the rudder) and small
measurement noise. A failure is declared when an up/down counter of frames over
the threshold reaches ``persistence_frames`` (the counter goes up by 1 per frame
over, down by 1 per frame under; latched once declared). The kind is estimated
from the measured motion over the last ``window_frames`` (see :meth:`classify`).

Scalar Python floats only: it runs every 120 Hz frame for the seven surfaces. The surface
stage runs the same update for all seven (and the lock-ins) as one compiled call while no
surface has failed (:mod:`dlc.laws.monitor_kernel`, bit for bit); these objects are the
reference and take over from the first injection or declaration on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from dlc.laws.base import BASE_RATE_HZ, check_fields

_isfinite = math.isfinite

#: the monitored surfaces, by their FCS names (docs/interface.md)
SURFACES = ("canard-left", "canard-right", "elevon-left-inner", "elevon-left-outer",
            "elevon-right-inner", "elevon-right-outer", "rudder")
#: the nominal actuators (docs/interface.md "Surfaces"): min deg, max deg, rate deg/s
NOMINAL_LIMITS = {
    "canard-left": (-50.0, 25.0, 56.0), "canard-right": (-50.0, 25.0, 56.0),
    **{f"elevon-{s}-{p}": (-28.72, 28.72, 56.0) for s in ("left", "right") for p in ("inner", "outer")},
    "rudder": (-30.0, 30.0, 100.0),
}
ACTUATOR_TIME_CONSTANT_S = 0.05
#: the active test's envelope also spans a lag this much faster than nominal (a faster actuator,
#: or a continuous-time actuator against the discrete model, is no failure either)
TEST_TAU_MIN_FACTOR = 0.75
KINDS = ("stuck", "runaway", "floating", "slow")


@dataclass(frozen=True)
class MonitorConfig:
    """Thresholds of the actuator monitor (docs/faults.md "Detection").

    Attributes
    ----------
    threshold_deg : residual (distance of the measurement from the model envelope) that
        counts as a miss [deg], [0.2, 10].
        1.5: three times the worst healthy residual of a one-frame misalignment (R·dt =
        0.47° at 56 °/s) and 1.8 × the rudder's (0.83°).
    persistence_frames : frames over the threshold (up/down counter) before a failure is
        declared, [1, 60]. 6 frames = 50 ms: a floating or runaway surface crosses
        1.5° within about 0.1 s, a stuck one when the command has moved 1.5° away.
    window_frames : frames of measured motion used for the kind estimate, [7, 60] (12 = 0.1 s)
    stuck_rate_dps : below this mean measured rate over the window a failed surface is
        "stuck" [deg/s], [0.01, 10]
    runaway_rate_fraction : a failed surface moving away from its command at least this
        fraction of its nominal rate limit (and not decelerating) is "runaway", [0.3, 1];
        0.6: a runaway's lag output reaches 0.6 R within 2τ = 0.1 s of the fault
    overspeed_fraction : a surface faster than this multiple of its nominal rate limit is
        free ("floating": no powered actuator moves it that fast), [1, 3]
    stop_tolerance_deg : distance from a travel stop that counts as on the stop [deg], [0.01, 2]
    tau_s : nominal actuator time constant [s], (0, 1] (FCS: 0.05)
    tau_max_factor : slowest healthy actuator, as a multiple of ``tau_s``, [1, 4]: a lag
        time constant in [τ, factor · τ] is no failure (2: the issue's "actuators twice
        as slow"; 1: the nominal model only)
    rate_hz : monitor rate [Hz] = the loop's 120 Hz (the model is the 120 Hz discrete chain)
    """

    threshold_deg: float = field(default=1.5, metadata={"range": (0.2, 10.0)})
    persistence_frames: int = field(default=6, metadata={"range": (1, 60)})
    window_frames: int = field(default=12, metadata={"range": (7, 60)})
    stuck_rate_dps: float = field(default=0.5, metadata={"range": (0.01, 10.0)})
    runaway_rate_fraction: float = field(default=0.6, metadata={"range": (0.3, 1.0)})
    overspeed_fraction: float = field(default=1.15, metadata={"range": (1.0, 3.0)})
    stop_tolerance_deg: float = field(default=0.2, metadata={"range": (0.01, 2.0)})
    tau_s: float = field(default=ACTUATOR_TIME_CONSTANT_S, metadata={"range": (1e-3, 1.0)})
    tau_max_factor: float = field(default=2.0, metadata={"range": (1.0, 4.0)})
    rate_hz: float = field(default=BASE_RATE_HZ, metadata={"range": (BASE_RATE_HZ, BASE_RATE_HZ)})

    def __post_init__(self):
        check_fields(self)  # persistence_frames, window_frames: "integer" ranged fields


@dataclass(frozen=True)
class Failure:
    """A declared actuator failure.

    Attributes
    ----------
    surface : FCS surface name
    kind : estimated kind at declaration: ``"stuck"``, ``"runaway"``, ``"floating"`` or ``"slow"``
    t_s : time of declaration [s]
    position_deg : measured position at declaration [deg]
    residual_deg : model envelope − measured at declaration [deg] (the nearer edge of
        [min(y, y'), max(y, y')], the nominal and the slowest healthy model)
    """

    surface: str
    kind: str
    t_s: float
    position_deg: float
    residual_deg: float


class ActuatorMonitor:
    """Monitor of one actuator (nominal model, residual, persistence, kind)."""

    __slots__ = ("surface", "cfg", "lo", "hi", "rate_dps", "dr", "a", "b", "a2", "b2", "r", "y", "y2", "hist", "count",
                 "failure", "kind", "position_deg", "residual_deg", "c", "free", "cand", "cand_n", "lockin", "tcount",
                 "test_residual_deg", "a3", "b3", "y3")

    def __init__(self, surface: str, config: MonitorConfig | None = None, limits: tuple | None = None):
        if surface not in NOMINAL_LIMITS and limits is None:
            raise ValueError(f"surface must be one of {SURFACES}, got {surface!r}")
        self.surface = surface
        self.cfg = config if config is not None else MonitorConfig()
        self.lo, self.hi, self.rate_dps = limits if limits is not None else NOMINAL_LIMITS[surface]
        dt = 1.0 / self.cfg.rate_hz
        self.dr = self.rate_dps * dt
        k = dt / self.cfg.tau_s
        self.a, self.b = k / (2.0 + k), (2.0 - k) / (2.0 + k)
        k2 = dt / (self.cfg.tau_s * self.cfg.tau_max_factor)
        self.a2, self.b2 = k2 / (2.0 + k2), (2.0 - k2) / (2.0 + k2)
        k3 = dt / (self.cfg.tau_s * TEST_TAU_MIN_FACTOR)  # the active test's fastest model
        self.a3, self.b3 = k3 / (2.0 + k3), (2.0 - k3) / (2.0 + k3)
        self.reset(0.0)

    def reset(self, position_deg: float) -> None:
        """Start (after trim, ``run_ic``): model states on the measured position, no failure."""
        p = float(position_deg) if math.isfinite(position_deg) else 0.0
        p = min(max(p, self.lo), self.hi)
        self.r = self.y = self.y2 = self.y3 = p
        self.hist = [p] * (self.cfg.window_frames + 1)
        self.count = 0
        self.failure: Failure | None = None
        self.kind: str | None = None
        self.position_deg = p
        self.residual_deg = 0.0
        self.c = p
        self.free = False  # moved faster than any powered actuator: floating
        self.cand, self.cand_n = None, 0
        self.lockin = None  # the test-signal correlator (:meth:`test`), made on first use
        self.tcount = 0
        self.test_residual_deg = 0.0

    def test(self, t_s: float, d_deg: float, dq_deg: float, cfg: "ActiveTestConfig") -> Failure | None:
        """The active test, after :meth:`update` of the same frame: ``d_deg`` = this
        surface's test command in this frame's command, ``dq_deg`` its quadrature. The
        signed residual to the model envelope is correlated with it (:class:`LockIn`); a
        persistent miss (up/down counter to ``cfg.persistence_frames``) declares the
        failure (kind: :meth:`classify`, else stuck when not moving, floating when it moves)."""
        if self.failure is not None:
            return None
        li = self.lockin
        if li is None:
            li = self.lockin = LockIn(cfg)
        if li.update(self.test_residual_deg, d_deg, dq_deg):
            self.tcount += 1
        elif self.tcount > 0:
            self.tcount -= 1
        if self.tcount < cfg.persistence_frames:
            return None
        return self.declare_by_test(t_s)

    def declare_by_test(self, t_s: float) -> Failure:
        """The lock-in's counter reached its persistence in this frame (:meth:`test`): the failure,
        kind :meth:`classify`, else stuck when not moving, floating when it moves."""
        k = self.classify()
        if k is None or k == "slow":
            h = self.hist
            moving = abs(h[-1] - h[0]) * self.cfg.rate_hz / (len(h) - 1) >= self.cfg.stuck_rate_dps
            k = "floating" if moving else "stuck"
        self.kind = k
        self.failure = Failure(self.surface, k, float(t_s), self.position_deg, self.residual_deg)
        return self.failure

    def declare_by_residual(self, t_s: float) -> Failure:
        """The residual's counter reached its persistence in this frame (:meth:`update`): the failure."""
        self.kind = self.classify() or "floating"
        self.failure = Failure(self.surface, self.kind, float(t_s), self.position_deg, self.residual_deg)
        return self.failure

    def test_pause(self) -> None:
        """No test signal this frame (reverted, conventional law): the correlator restarts."""
        if self.lockin is not None and self.lockin.full:
            self.lockin.reset()
        self.tcount = 0

    def update(self, t_s: float, command_deg: float, measured_deg: float) -> Failure | None:
        """One 120 Hz frame: ``command_deg`` = the surface command written before this
        frame's JSBSim step, ``measured_deg`` = the position read after it. Returns the
        :class:`Failure` in the frame it is declared, else ``None``."""
        if not _isfinite(measured_deg):  # a lost position signal is a failure by itself
            measured_deg = self.position_deg
            miss = True
        else:
            miss = False
        self.position_deg = measured_deg
        h = self.hist
        h.pop(0)
        h.append(measured_deg)
        c = command_deg if _isfinite(command_deg) else self.y
        lo, hi = self.lo, self.hi
        c = lo if c < lo else hi if c > hi else c
        self.c = c
        if self.failure is not None:  # refine the kind: a new estimate must hold for a window
            k = self.classify()
            if k is None or k == self.kind:
                self.cand_n = 0
            else:
                self.cand_n = self.cand_n + 1 if k == self.cand else 1
                self.cand = k
                if self.cand_n >= self.cfg.window_frames:
                    self.kind, self.cand_n = k, 0
            return None
        r0 = self.r
        d = c - r0
        dr = self.dr
        r = r0 + (dr if d > dr else -dr if d < -dr else d)
        yp, y2p = self.y, self.y2
        rs = r + r0
        self.y3 = y3 = self.a3 * rs + self.b3 * self.y3
        self.y = y = self.a * rs + self.b * yp
        self.y2 = y2 = self.a2 * rs + self.b2 * y2p  # the slowest healthy actuator
        self.r = r
        lo_env, hi_env = (y, y2) if y <= y2 else (y2, y)
        self.residual_deg = res = (lo_env - measured_deg if measured_deg < lo_env else
                                   hi_env - measured_deg if measured_deg > hi_env else 0.0)
        # the active test's residual: the envelope also spans the models one frame earlier (a timing
        # misfit of up to one frame between the actuator and its model leaves no residual);
        # min(lo_env, yp, y2p, y3) and max(hi_env, yp, y2p, y3) written out (the builtins' order)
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
        self.test_residual_deg = (lo_t - measured_deg if measured_deg < lo_t else
                                  hi_t - measured_deg if measured_deg > hi_t else 0.0)
        cfg = self.cfg
        if miss or abs(res) > cfg.threshold_deg:
            self.count += 1
        elif self.count > 0:
            self.count -= 1
        if self.count >= cfg.persistence_frames:
            return self.declare_by_residual(t_s)  # self.position_deg is measured_deg
        return None

    def classify(self) -> str | None:
        """Kind of the failure from the measured motion (None if unclear). With the
        command ``c`` (clamped), the measured position ``y``, its velocity ``v`` over the
        last 3 frames (``v0`` over the 3 before) and the rate limit ``R``:

        * a frame faster than ``overspeed_fraction`` R (no powered actuator moves that
          fast; remembered) → ``floating``;
        * on a stop away from the command → ``runaway``;
        * mean |v| over ``window_frames`` < ``stuck_rate_dps`` while the command is more
          than the threshold away → ``stuck`` (not moving *at* the command: keep the estimate);
        * moving away from the command at ≥ ``runaway_rate_fraction`` R and not
          decelerating (|v| ≥ 0.9 |v0|) → ``runaway`` (a hard-over: at a stop or at a
          stuck-at angle it ends ``stuck``; a runaway keeps its kind while it settles);
          moving away otherwise (decelerating onto a trail angle) → ``floating``;
        * moving towards the command → ``slow``.

        After the declaration a different estimate replaces the current one when it has
        held for ``window_frames``. Limits: a short hard-over to a nearby angle looks like
        a surface floating onto a nearby trail angle (both first-order approaches) until
        it stops; a floating surface in a steady flow looks stuck.
        """
        cfg, h = self.cfg, self.hist
        hz, R = cfg.rate_hz, self.rate_dps
        y = h[-1]
        if self.free or abs(h[-1] - h[-2]) * hz > cfg.overspeed_fraction * R:
            self.free = True
            return "floating"
        dc = self.c - y
        tol = cfg.stop_tolerance_deg
        if (y >= self.hi - tol or y <= self.lo + tol) and abs(dc) > cfg.threshold_deg:
            return "runaway"
        n = len(h) - 1
        if abs(h[-1] - h[0]) * hz / n < cfg.stuck_rate_dps:
            return "stuck" if abs(dc) > cfg.threshold_deg else self.kind
        v, v0 = (h[-1] - h[-4]) * hz / 3.0, (h[-4] - h[-7]) * hz / 3.0
        if v * dc < 0.0:
            if self.kind == "runaway" or (abs(v) >= cfg.runaway_rate_fraction * R and abs(v) >= 0.9 * abs(v0)):
                return "runaway"  # a hard-over keeps its kind while it settles
            return "floating"
        return "slow"


class SurfaceMonitor:
    """The monitors of all surfaces (:data:`SURFACES`): one call per 120 Hz frame.

    Attributes
    ----------
    failures : dict surface → :class:`Failure` (declared, latched)
    events : list of :class:`Failure` in the order declared
    """

    def __init__(self, config: MonitorConfig | None = None, surfaces: tuple = SURFACES):
        self.config = config if config is not None else MonitorConfig()
        if not isinstance(self.config, MonitorConfig):
            raise ValueError(f"config must be a MonitorConfig, got {type(self.config).__name__}")
        self._monitors = {s: ActuatorMonitor(s, self.config) for s in surfaces}
        self.failures: dict[str, Failure] = {}
        self.events: list[Failure] = []
        #: a :class:`dlc.laws.monitor_kernel.MonitorBank` holding the monitors' state while the
        #: surface stage runs them as one compiled call (None: the objects hold it)
        self.bank = None
        self.bank_dirty = False  # the bank's state is newer than the objects'

    def _sync(self) -> None:
        """Copy a newer :attr:`bank` state into the objects."""
        if self.bank_dirty:
            self.bank_dirty = False
            self.bank.store()

    @property
    def monitors(self) -> dict:
        """Surface → :class:`ActuatorMonitor` (brought up to date from :attr:`bank` first)."""
        self._sync()
        return self._monitors

    def detach_bank(self) -> None:
        """The objects take over from :attr:`bank` (their state brought up to date first)."""
        self._sync()
        self.bank = None

    def reset(self, positions_deg: dict) -> None:
        """Start on the measured positions (dict surface → deg); clears the failures."""
        self.bank_dirty = False
        for s, m in self._monitors.items():
            m.reset(positions_deg.get(s, 0.0))
        if self.bank is not None:
            self.bank.load()
        self.failures, self.events = {}, []

    def update(self, t_s: float, commands_deg: dict, measured_deg: dict) -> list[Failure]:
        """One frame; returns the failures declared in this frame (usually empty)."""
        new = []
        for s, m in self.monitors.items():
            f = m.update(t_s, commands_deg.get(s, math.nan), measured_deg.get(s, math.nan))
            if f is not None:
                self.failures[s] = f
                self.events.append(f)
                new.append(f)
        return new

    def failed_positions_rad(self) -> dict:
        """Failed surface → its measured position [rad] (for the allocation)."""
        return {s: math.radians(self.monitors[s].position_deg) for s in self.failures}

    def kinds(self) -> dict:
        """Failed surface → current kind estimate (refined after the declaration)."""
        return {s: self.monitors[s].kind for s in self.failures}


# --------------------------------------------------------------------------- active test signal
@dataclass(frozen=True)
class ActiveTestConfig:
    """The active built-in test of the six pitch/roll actuators (docs/faults.md §2b).

    A small sinusoid at ``frequency_hz`` is added to each surface's command in the null
    space of the surfaces' effectiveness (pitch, lift, roll and yaw moments zero to first
    order: :func:`null_space_pattern`), and each surface's monitor correlates its model
    residual with its own test signal (lock-in over ``window_frames``): a surface that
    does not follow its test signal (stuck, floating) is declared failed even when its
    ordinary command stays near the stuck position.

    Attributes
    ----------
    frequency_hz : test frequency [Hz], [1, 10]; 4 Hz: one period in ``window_frames``
        = 30 frames (0.25 s), above the actuator corner 1/(2πτ) = 3.2 Hz (2τ: 1.6 Hz) by
        little so the surfaces still move 62 % (τ) / 37 % (2τ) of the command, well above the
        aircraft's rigid-body modes (the short period near 3 rad/s)
    canard_amplitude_deg : test amplitude of each canard command [deg], [0, 1] (antisymmetric)
    elevon_amplitude_deg : symmetric test amplitude of the outer elevon commands [deg], [0, 1]
        (the inner ones oppose them by the ratio that cancels Cm and CL)
    window_frames : lock-in window [frames], [12, 120]; a whole number of test periods
    lockin_fraction : a residual component at the test frequency above this fraction of
        the surface's commanded test amplitude is a miss, [0.05, 0.9]
    lockin_floor_deg : and above this amplitude [deg], [0, 1] (position-measurement noise
        and quantisation: a 0.01° σ gives 0.0026° of lock-in noise over 30 frames)
    persistence_frames : lock-in misses (up/down counter) before the failure is declared, [1, 60]
    """

    frequency_hz: float = field(default=4.0, metadata={"range": (1.0, 10.0), "unit": "Hz"})
    canard_amplitude_deg: float = field(default=0.1, metadata={"range": (0.0, 1.0), "unit": "deg"})
    elevon_amplitude_deg: float = field(default=0.2, metadata={"range": (0.0, 1.0), "unit": "deg"})
    window_frames: int = field(default=30, metadata={"range": (12, 120)})
    lockin_fraction: float = field(default=0.2, metadata={"range": (0.05, 0.9)})
    lockin_floor_deg: float = field(default=0.01, metadata={"range": (0.0, 1.0), "unit": "deg"})
    persistence_frames: int = field(default=6, metadata={"range": (1, 60)})

    def __post_init__(self):
        check_fields(self)
        periods = self.window_frames * self.frequency_hz / BASE_RATE_HZ
        if abs(periods - round(periods)) > 1e-9 or round(periods) < 1:
            raise ValueError(f"ActiveTestConfig: window_frames {self.window_frames} must hold a whole number of "
                             f"test periods ({periods:g} at {self.frequency_hz:g} Hz and {BASE_RATE_HZ:g} Hz)")


PITCH_ROLL6 = SURFACES[:6]


def null_space_pattern(effectiveness) -> tuple[tuple, tuple]:
    """The test signal's two shapes over the six pitch/roll surfaces (``PITCH_ROLL6`` order)
    from ``effectiveness`` (rows Cm, CL, Cl, Cn; columns the six surfaces; any unit):

    * symmetric (left = right; Cl, Cn cancel by symmetry): canards 0, inner elevons −k,
      outer elevons 1, k the least-squares ratio that cancels Cm and CL (the elevons'
      Cm and CL are nearly collinear: one k cancels both; the canards cannot join a
      symmetric null vector, their Cm/CL ratio has the other sign);
    * antisymmetric (left = −right; Cm, CL cancel by symmetry): canards ±1, inner and outer
      elevons solving Cl = Cn = 0.

    Returns (symmetric, antisymmetric), each a 6-tuple (outer elevon resp. canard = 1)."""
    rows = [list(map(float, r)) for r in effectiveness]
    if len(rows) < 4 or any(len(r) != 6 for r in rows):
        raise ValueError("null_space_pattern: effectiveness must have rows (Cm, CL, Cl, Cn) × 6 surfaces")
    cm, cl_, roll, yaw = rows[:4]
    # symmetric: minimise ‖(−k·inner + outer)‖ over Cm, CL  ->  k = <inner, outer> / <inner, inner>
    ai = (cm[2] + cm[4], cl_[2] + cl_[4])
    ao = (cm[3] + cm[5], cl_[3] + cl_[5])
    k = (ai[0] * ao[0] + ai[1] * ao[1]) / (ai[0] ** 2 + ai[1] ** 2)
    sym = (0.0, 0.0, -k, 1.0, -k, 1.0)
    # antisymmetric: canards +1 / −1, elevons (i, o, −i, −o): Cl and Cn zero
    a11, a12 = roll[2] - roll[4], roll[3] - roll[5]
    a21, a22 = yaw[2] - yaw[4], yaw[3] - yaw[5]
    b1, b2 = -(roll[0] - roll[1]), -(yaw[0] - yaw[1])
    det = a11 * a22 - a12 * a21
    if abs(det) < 1e-15:
        raise ValueError("null_space_pattern: the elevons cannot cancel the canards' roll and yaw")
    i, o = (b1 * a22 - a12 * b2) / det, (a11 * b2 - a21 * b1) / det
    anti = (1.0, -1.0, i, o, -i, -o)
    return sym, anti


class ActiveTestSignal:
    """The per-surface test commands: ``d_i(t) = A_s sym_i sin ωt + A_a anti_i cos ωt`` [deg]
    (the two null-space shapes in quadrature, so every surface moves and each one's
    reference is its own signal), and the quadrature reference ``d̃_i`` (90° ahead)."""

    def __init__(self, config: ActiveTestConfig, effectiveness):
        self.cfg = config
        sym, anti = null_space_pattern(effectiveness)
        self.s = tuple(config.elevon_amplitude_deg * v for v in sym)
        self.c = tuple(config.canard_amplitude_deg * v for v in anti)
        self.amplitude_deg = tuple(math.hypot(a, b) for a, b in zip(self.s, self.c))
        self.w = 2.0 * math.pi * config.frequency_hz / BASE_RATE_HZ  # rad per frame
        self.frame = 0
        self.sn = self.cs = 0.0  # sin and cos of the last frame's phase

    def _advance(self) -> tuple[float, float]:
        """sin and cos of this frame's phase (kept in ``sn``, ``cs``); advances one frame."""
        th = self.w * self.frame
        self.frame += 1
        self.sn = sn = math.sin(th)
        self.cs = cs = math.cos(th)
        return sn, cs

    def next(self) -> tuple[tuple, tuple]:
        """(d, d̃) of the six surfaces for this frame; advances one frame."""
        sn, cs = self._advance()
        s0, s1, s2, s3, s4, s5 = self.s
        c0, c1, c2, c3, c4, c5 = self.c
        d = (s0 * sn + c0 * cs, s1 * sn + c1 * cs, s2 * sn + c2 * cs, s3 * sn + c3 * cs, s4 * sn + c4 * cs,
             s5 * sn + c5 * cs)
        dq = (s0 * cs - c0 * sn, s1 * cs - c1 * sn, s2 * cs - c2 * sn, s3 * cs - c3 * sn, s4 * cs - c4 * sn,
              s5 * cs - c5 * sn)
        return d, dq

    def next_d(self) -> tuple:
        """d of the six surfaces for this frame (as :meth:`next`, without the quadrature); advances one frame."""
        sn, cs = self._advance()
        s0, s1, s2, s3, s4, s5 = self.s
        c0, c1, c2, c3, c4, c5 = self.c
        return (s0 * sn + c0 * cs, s1 * sn + c1 * cs, s2 * sn + c2 * cs, s3 * sn + c3 * cs, s4 * sn + c4 * cs,
                s5 * sn + c5 * cs)


class LockIn:
    """Sliding-window correlation of a monitor's residual with its test signal (one surface).

    ``update(e, d, dq)`` with the signed residual ``e`` [deg], the test command ``d`` and its
    quadrature ``d̃`` [deg]: over the last N frames ``ρ = sqrt((Σ e d)² + (Σ e d̃)²) / Σ d²``,
    the residual's component at the test frequency as a fraction of the test amplitude
    (a healthy actuator: 0 — its residual to the model envelope is 0; a stuck one ≈ the
    envelope's response to the test signal). Returns True for a miss."""

    __slots__ = ("cfg", "n", "buf", "k", "si", "sq", "sd", "full", "amp_deg", "ratio")

    def __init__(self, cfg: ActiveTestConfig):
        self.cfg = cfg
        self.n = int(cfg.window_frames)
        self.reset()

    def reset(self):
        self.buf = [(0.0, 0.0, 0.0)] * self.n
        self.k = 0
        self.si = self.sq = self.sd = 0.0
        self.full = 0
        self.amp_deg = self.ratio = 0.0

    def update(self, e: float, d: float, dq: float) -> bool:
        x = (e * d, e * dq, d * d)
        o = self.buf[self.k]
        self.buf[self.k] = x
        self.k = (self.k + 1) % self.n
        self.si += x[0] - o[0]
        self.sq += x[1] - o[1]
        self.sd += x[2] - o[2]
        if self.full < self.n:
            self.full += 1
            return False
        if self.sd <= 1e-12:
            self.amp_deg = self.ratio = 0.0
            return False
        m = math.sqrt(self.si * self.si + self.sq * self.sq)
        self.ratio = m / self.sd
        self.amp_deg = self.ratio * math.sqrt(2.0 * self.sd / self.n)
        return self.ratio > self.cfg.lockin_fraction and self.amp_deg > self.cfg.lockin_floor_deg
