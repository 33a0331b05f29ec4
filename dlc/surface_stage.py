"""The surface stage of the flight loop: fault injection, actuator monitor, control
allocation and reversion between the laws' merged commands and the actuators
(issue 9; docs/faults.md §6 "Wiring").

One :class:`SurfaceStage` per flight, bound to a :class:`dlc.sim.Simulator` with
:meth:`dlc.sim.Simulator.set_surface_stage` (``dlc.flight.fly`` does it). It wraps
the simulator's JSBSim step: per 120 Hz frame, after the simulator has written the
merged law commands to the external interface,

1. *before* ``fdm.run()``: the faults due are written into the FCS
   (:class:`dlc.faults.FaultInjector`); once a pitch/roll surface has been declared
   failed and DLC still flies (not reverted), the laws' symmetric and differential
   commands (``fcs/ext/canard|elevator|aileron-cmd-deg``, what the FCS would mix) are
   allocated over the six surfaces (:class:`dlc.laws.allocation.ControlAllocator`,
   the failed ones fixed at their measured position) and written per surface
   (``fcs/ext/<surface>-cmd-deg``, ``fcs/ext/per-surface`` = 1);
2. ``fdm.run()``;
3. *after* it: the monitor (:class:`dlc.laws.monitor.SurfaceMonitor`) compares each
   surface's command of this frame (``fcs/<surface>-cmd-deg``, before the fault) with
   its measured position (``fcs/<surface>-pos-deg``); new failures go to the
   reversion policy (:class:`dlc.laws.reversion.ReversionPolicy`). On ``revert`` the
   commands are held one frame, then ``fcs/ext/per-surface`` = 0 and
   ``fcs/ext/pitch-engage`` = 0: the FCS hand-back fader starts the conventional law
   where the surfaces are (bumpless); the lateral law keeps the roll axis.

Healthy aircraft (no declared failure): the stage only reads 14 properties and runs the
monitor (until the first fault is injected or declared, the seven monitors and lock-ins as one
compiled call, :class:`dlc.laws.monitor_kernel.MonitorBank`, the same floats); the FCS mixes the
laws' commands as without it (nominal results identical).

The laws see nothing of this (they keep flying their axes); what the pilot is told is
:attr:`SurfaceStage.events` (:class:`dlc.laws.reversion.FaultEvent`), which
:func:`dlc.flight.fly` turns into the record columns ``fault_events`` (events so far)
and ``reverted`` (0/1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from dlc import properties as P
from dlc.faults import Fault, FaultInjector
from dlc.laws.allocation import SURFACES as SIX, AllocationConfig, ControlAllocator
from dlc.laws.monitor import SURFACES as SEVEN, MonitorConfig, SurfaceMonitor, ActiveTestSignal, ActiveTestConfig
from dlc.laws.monitor_kernel import MonitorBank, bank_step
from dlc.laws.reversion import PITCH_ROLL, FaultEvent, ReversionConfig, ReversionPolicy

_DEG = math.pi / 180.0
_CANARDS = ("canard-left", "canard-right")


@dataclass(frozen=True)
class Detection:
    """An injected fault and its detection (``detected_s`` None: never declared)."""

    surface: str
    kind: str
    injected_t_s: float
    declared_t_s: float | None
    declared_kind: str | None
    manifest_t_s: float | None = None

    @property
    def detected_s(self) -> float | None:
        """Declaration − injection [s]."""
        return None if self.declared_t_s is None else self.declared_t_s - self.injected_t_s

    @property
    def latency_s(self) -> float | None:
        """Declaration − the first frame the residual exceeded the threshold [s]: the
        detection delay once the fault is observable (a stuck surface whose command does
        not move is not)."""
        if self.declared_t_s is None or self.manifest_t_s is None:
            return None
        return self.declared_t_s - self.manifest_t_s


class SurfaceStage:
    """Fault injection, monitor, allocation and reversion in the flight loop.

    Parameters
    ----------
    faults : :class:`dlc.faults.Fault` records, ``time_s`` relative to the start of the
        flight (:meth:`start`'s ``t0_s``)
    effectiveness : the allocator's B (3×6, per rad); default
        :func:`dlc.airframe.effectiveness.surface_effectiveness` at the approach point
        (computed once per process)
    accommodate : allocate around failed surfaces and revert (False: monitor only, as
        the conventional law flies)
    monitor_config, reversion_config : thresholds (defaults: the documented ones)
    canard_pair : (study option, default False) with one canard failed, hold the healthy one
        at the failed one's position and fly pitch and roll with the four elevons, DLC
        continuing (``ReversionConfig(revert_on_canard=False)`` unless ``reversion_config``
        is given). Measured on the approach it diverges (docs/faults.md §8): the DLC laws
        need the canard; the default reverts on a canard failure (docs/faults.md §5).
    test_signal : a :class:`dlc.laws.monitor.ActiveTestConfig` (or True: the default one)
        switches on the active test (docs/faults.md §2b): while DLC flies, a small
        null-space sinusoid on the six pitch/roll surfaces (then always per-surface
        commands: today's mix plus the test signal) and a lock-in check per surface, so
        a surface stuck where its command stays is declared too (default: on, the
        default :class:`~dlc.laws.monitor.ActiveTestConfig`). None/False: off, the FCS
        mixes as without the stage.
    test_effectiveness : rows (Cm, CL, Cl, Cn) × 6 for the test signal's null space;
        default :func:`test_effectiveness` (the approach point)
    canard_asymmetry_trim : after a reversion with a canard failed (default True), the
        rolling and yawing moments of the two canards' difference (the stuck one where it
        stuck, the healthy one where the conventional law puts it) are cancelled by
        aileron and rudder added to the lateral law's commands (feed-forward from the
        measured canard positions, :func:`lateral_trim_matrix`; docs/faults.md §5)
    compiled_monitor : (default True) until the first fault is injected or declared, the seven
        monitors and lock-ins run as one compiled call per frame
        (:class:`dlc.laws.monitor_kernel.MonitorBank`, the same floats as the objects' Python
        updates); then, and with False, the :class:`~dlc.laws.monitor.ActuatorMonitor` objects
    """

    def __init__(self, faults=(), *, effectiveness=None, accommodate: bool = True,
                 monitor_config: MonitorConfig | None = None, reversion_config: ReversionConfig | None = None,
                 canard_pair: bool = False, test_signal=True, test_effectiveness=None,
                 canard_asymmetry_trim: bool = True, compiled_monitor: bool = True):
        faults = list(faults or ())
        for f in faults:
            if not isinstance(f, Fault):
                raise TypeError(f"faults must be dlc.faults.Fault records, got {f!r}")
        FaultInjector(faults)  # validates: one fault per surface
        self.faults = tuple(faults)
        self.accommodate = bool(accommodate)
        self._B = effectiveness
        self.monitor = SurfaceMonitor(monitor_config)
        self.canard_pair = bool(canard_pair)
        if reversion_config is None:
            reversion_config = ReversionConfig(revert_on_canard=not self.canard_pair)
        self.policy = ReversionPolicy(reversion_config)
        self.allocator: ControlAllocator | None = None
        self.sim = None
        self.t0_s = 0.0
        self.events: list[FaultEvent] = []
        self.allocating = False
        self.reverted = False
        self._revert_frames = 0
        #: ``fn(FaultEvent)`` called for every event as it happens (the pilot is told:
        #: :func:`dlc.flight.fly` adds the pilot's ``notify`` if it has one)
        self.listeners: list = []
        if test_signal is True:
            test_signal = ActiveTestConfig()
        if test_signal is not None and test_signal is not False and not isinstance(test_signal, ActiveTestConfig):
            raise ValueError(f"test_signal must be a ActiveTestConfig, True or None, got {test_signal!r}")
        self.test_config = test_signal or None
        self._test_E = test_effectiveness
        self.test_signal: ActiveTestSignal | None = None
        self._test_d = None
        self.canard_asymmetry_trim = bool(canard_asymmetry_trim)
        self._trim = None  # (kL, kR) rows: aileron, rudder [deg per deg of each canard] while trimming
        self.compiled_monitor = bool(compiled_monitor)
        self._bank: MonitorBank | None = None  # the monitors as one compiled call (healthy frames)

    # ------------------------------------------------------------------ binding
    def bind(self, sim):
        """Bind to ``sim``; returns the callable that replaces its JSBSim step."""
        self.sim = sim
        g = lambda p: sim.node(p).get_double_value  # noqa: E731
        s = lambda p: sim.node(p).set_double_value  # noqa: E731
        self._get_t = g(P.SIM_TIME_S)
        self._pairs = tuple((self.monitor.monitors[n], g(P.SURFACE_CMD_DEG[n]), g(P.SURFACE_POS_DEG[n])) for n in SEVEN)
        self._getters14 = tuple(f for _, gc, gp in self._pairs for f in (gc, gp))
        self._get_pos6 = tuple(g(P.SURFACE_POS_DEG[n]) for n in SIX)
        self._get_ext = (g(P.EXT_CANARD_CMD_DEG), g(P.EXT_ELEVATOR_CMD_DEG), g(P.EXT_AILERON_CMD_DEG))
        self._get_engage = (g(P.EXT_PITCH_ENGAGE), g(P.EXT_LATERAL_ENGAGE))
        self._set_six = tuple(s(P.EXT_SURFACE_CMD_DEG[n]) for n in SIX)
        self._set_per_surface = s(P.EXT_PER_SURFACE)
        self._set_pitch_engage = s(P.EXT_PITCH_ENGAGE)
        self._lat_cmd = ((g(P.EXT_AILERON_CMD_DEG), s(P.EXT_AILERON_CMD_DEG)),
                         (g(P.EXT_RUDDER_CMD_DEG), s(P.EXT_RUDDER_CMD_DEG)))
        self._fdm_run = sim.fdm.run
        return self._step

    def release(self) -> None:
        """Unbind from the simulator: the FCS mixes again (per-surface command mode off)."""
        if self.sim is not None:
            self._leave_bank()
            self._set_per_surface(0.0)
            self.test_signal = None
        self.sim = None

    def start(self, t0_s: float) -> None:
        """Start of the flight (after the trim, laws set): monitor on the measured
        positions, no failure, faults scheduled at ``t0_s + time_s``."""
        if self.sim is None:
            raise RuntimeError("SurfaceStage.start: bind it to a simulator first (Simulator.set_surface_stage)")
        self.t0_s = float(t0_s)
        self._leave_bank()
        self.monitor.reset({n: gp() for (_, _, gp), n in zip(self._pairs, SEVEN)})
        self.policy.reset()
        self.allocator = None
        self.allocating = False
        self.reverted = False
        self._revert_frames = 0
        self._trim = None
        self.events = []
        self.injector = FaultInjector([replace(f, time_s=f.time_s + self.t0_s) for f in self.faults])
        self._watch = []
        #: surface → time its residual first exceeded the threshold (the fault became visible) [s]
        self.manifest_t_s: dict[str, float] = {}
        self._set_per_surface(0.0)
        if self.test_config is not None:
            if self._test_E is None:
                self._test_E = test_effectiveness()
            self.test_signal = ActiveTestSignal(self.test_config, self._test_E)
        self._test_d = None
        if self.compiled_monitor:
            mon = self.monitor
            self._bank = bank = MonitorBank([mon._monitors[n] for n in SEVEN], self.test_config)
            if self.test_signal is not None:
                bank.set_test_signal(self.test_signal)
            mon.bank = bank
            bank.load()

    def _leave_bank(self) -> None:
        """The monitor objects take over from the compiled bank (their state brought up to date)."""
        if self._bank is not None:
            self.monitor.detach_bank()
            self._bank = None

    def _bank_frame(self, td) -> None:
        """The monitors' frame as one compiled call; when it declares a failure, the objects take
        over (:attr:`_bank` becomes None) and declare it."""
        gc0, gp0, gc1, gp1, gc2, gp2, gc3, gp3, gc4, gp4, gc5, gp5, gc6, gp6 = self._getters14
        if td is not None:
            ts = self.test_signal
            mode, sn, cs = 1, ts.sn, ts.cs
        else:
            mode, sn, cs = (2 if self._test_d is not None else 0), 0.0, 0.0
        bank = self._bank
        declared = bank_step(gc0(), gp0(), gc1(), gp1(), gc2(), gp2(), gc3(), gp3(), gc4(), gp4(), gc5(), gp5(),
                             gc6(), gp6(), mode, sn, cs, bank.S)
        self.monitor.bank_dirty = True
        if not declared:
            self._test_d = td
            return
        flags = bank.flags()
        self._leave_bank()
        mons = [m for m, _, _ in self._pairs]
        new = [mons[i].declare_by_residual(0.0) for i in range(7) if flags[i] == 1]
        new += [mons[i].declare_by_test(0.0) for i in range(7) if flags[i] == 2]
        self._test_d = td
        self._declared(new)

    # ------------------------------------------------------------------ the frame
    def _step(self) -> bool:
        inj = self.injector
        if inj._next < len(inj.faults):
            for f in inj.apply(self.sim, self._get_t()):
                self._leave_bank()  # injected: the objects run the monitors (watch, declarations)
                self._watch.append(self.monitor.monitors[f.surface])
        td = None
        if self.test_signal is not None and not self._revert_frames and self._get_engage[0]() > 0.5 \
                and self._get_engage[1]() > 0.5:
            # the compiled bank recomputes the quadrature from the phase: the commands only
            td = (self.test_signal.next_d(), None) if self._bank is not None else self.test_signal.next()
        if self._revert_frames:
            self._hand_back()
            if self._trim is not None and self._get_engage[1]() > 0.5:
                self._trim_lateral()
        elif self.allocating:
            self._allocate(td[0] if td is not None else None)
        elif td is not None:
            self._mix(td[0])
        elif self._test_d is not None:  # the test stopped (DLC disengaged): the FCS mixes again
            self._set_per_surface(0.0)
        ok = self._fdm_run()
        if self._bank is not None:
            self._bank_frame(td)
            return ok
        new = None
        for m, gc, gp in self._pairs:
            f = m.update(0.0, gc(), gp())
            if f is not None:
                new = [] if new is None else new
                new.append(f)
        if td is not None:
            cfg = self.test_config
            d, dq = td
            for (m, _, _), di, dqi in zip(self._pairs, d, dq):  # the six pitch/roll surfaces (first in SEVEN)
                f = m.test(0.0, di, dqi, cfg)
                if f is not None:
                    new = [] if new is None else new
                    new.append(f)
        elif self._test_d is not None:
            for m, _, _ in self._pairs[:6]:
                m.test_pause()
        self._test_d = td
        if self._watch:  # injected, not yet visible: the first frame its residual crosses the threshold
            th = self.monitor.config.threshold_deg
            for m in [m for m in self._watch if abs(m.residual_deg) > th or m.failure is not None]:
                self._watch.remove(m)
                self.manifest_t_s[m.surface] = self._get_t() - self.t0_s
        if new is not None:
            self._declared(new)
        elif self.allocating and not self.reverted:
            self._events(self.policy.update(self._get_t() - self.t0_s, (), self.allocator.last["pitch_roll_error"]))
        return ok

    def _declared(self, new) -> None:
        t = self._get_t() - self.t0_s
        mon = self.monitor
        new = [replace(f, t_s=t) for f in new]
        for f in new:
            mon.failures[f.surface] = f
            mon.events.append(f)
        dlc_flies = self._get_engage[0]() > 0.5 and self._get_engage[1]() > 0.5
        if not self.accommodate or (not dlc_flies and not self.reverted):
            self._events([FaultEvent(t, f.surface, f.kind, "inform", "conventional law flies: no allocation")
                          for f in new])
            return
        err = self.allocator.last["pitch_roll_error"] if self.allocator is not None else 0.0
        self._events(self.policy.update(t, new, err))
        if not self.reverted and not self.allocating and any(f.surface in PITCH_ROLL for f in new):
            self._start_allocation()

    def _events(self, evs) -> None:
        for ev in evs:
            self.events.append(ev)
            for fn in self.listeners:
                fn(ev)
            if ev.action == "revert" and not self.reverted:
                self.reverted = True
                self._revert_frames = 1  # hold the commands this frame, hand back on the next
                if self.canard_asymmetry_trim and any(n in self.monitor.failures for n in _CANARDS):
                    self._trim = lateral_trim_matrix()

    def _start_allocation(self) -> None:
        if self.allocator is None:
            if self._B is None:
                self._B = default_effectiveness()
            self.allocator = ControlAllocator(AllocationConfig(effectiveness=self._B))
        # the rate box starts from where the surfaces are: no jump at the switch-over
        self.allocator.reset({n: gp() * _DEG for n, gp in zip(SIX, self._get_pos6)})
        self.allocating = True

    def _mix(self, d) -> None:
        """Today's mix (docs/fcs.md §1) plus the test signal, per surface (the actuators clamp the travel)."""
        gc, ge, ga = self._get_ext
        c, e, a = gc(), ge(), ga()
        ep, em = e + a, e - a
        s0, s1, s2, s3, s4, s5 = self._set_six
        d0, d1, d2, d3, d4, d5 = d
        s0(c + d0)
        s1(c + d1)
        s2(ep + d2)
        s3(ep + d3)
        s4(em + d4)
        s5(em + d5)
        self._set_per_surface(1.0)

    def _allocate(self, d=None) -> None:
        c, e, a = (g() * _DEG for g in self._get_ext)
        failed = self.monitor.failed_positions_rad()
        if self.canard_pair:
            fc = [n for n in _CANARDS if n in failed]
            if fc:
                for n in _CANARDS:
                    failed.setdefault(n, failed[fc[0]])
        u = self.allocator.allocate(c, e, a, failed=failed)
        if d is None:
            for n, s in zip(SIX, self._set_six):
                s(u[n] / _DEG)
        else:  # the test signal on the healthy surfaces (their monitors keep testing them)
            for n, s, di in zip(SIX, self._set_six, d):
                s(u[n] / _DEG + (0.0 if n in failed else di))
        self._set_per_surface(1.0)

    def _trim_lateral(self) -> None:
        """Aileron and rudder that cancel the canards' asymmetric Cl and Cn (added to the lateral
        law's commands of this frame, which the simulator writes every frame)."""
        pl, pr = self._get_pos6[0](), self._get_pos6[1]()
        (ka_l, ka_r), (kr_l, kr_r) = self._trim
        (ga, sa), (gr, sr) = self._lat_cmd
        sa(ga() + ka_l * pl + ka_r * pr)
        sr(gr() + kr_l * pl + kr_r * pr)

    def _hand_back(self) -> None:
        # the conventional law takes the pitch axis; the FCS fader starts it at the surfaces
        self._set_per_surface(0.0)
        self._set_pitch_engage(0.0)
        self.allocating = False

    # ------------------------------------------------------------------ results
    def detections(self) -> list[Detection]:
        """One :class:`Detection` per injected fault."""
        out = []
        for t_inj, f in self.injector.injected:
            fl = self.monitor.failures.get(f.surface)
            ok = fl is not None and fl.t_s + self.t0_s >= t_inj - 1e-9
            out.append(Detection(f.surface, f.kind, t_inj - self.t0_s, fl.t_s if ok else None,
                                 fl.kind if ok else None, self.manifest_t_s.get(f.surface)))
        return out

    @property
    def false_alarms(self) -> int:
        """Declared failures of surfaces with no injected fault (or declared before it)."""
        inj = {f.surface: t - self.t0_s for t, f in self.injector.injected}
        return sum(1 for f in self.monitor.events if f.surface not in inj or f.t_s < inj[f.surface] - 1e-9)

    def summary(self) -> dict:
        """JSON-able: events, detections, false alarms, reverted."""
        det = self.detections()
        ds = [d.detected_s for d in det if d.detected_s is not None]
        return {
            "events": [{"t_s": e.t_s, "surface": e.surface, "kind": e.kind, "action": e.action, "reason": e.reason}
                       for e in self.events],
            "faults": [{"surface": d.surface, "kind": d.kind, "t_s": d.injected_t_s, "detected_s": d.detected_s,
                        "latency_s": d.latency_s, "declared_kind": d.declared_kind} for d in det],
            "detected_s": max(ds) if ds and len(ds) == len(det) else None,
            "latency_s": max((d.latency_s for d in det if d.latency_s is not None), default=None),
            "false_alarms": self.false_alarms,
            "reverted": self.reverted,
        }


_B_CACHE: list = []
_T_CACHE: list = []


def lateral_trim_matrix():
    """((aileron per left canard, per right canard), (rudder per left, per right)) [deg/deg]:
    the aileron (left elevons +δa, right −δa) and rudder that cancel the canards' Cl and Cn
    at the approach point (the symmetric part of the canards makes none)."""
    if not _T_CACHE:
        import numpy as np

        from dlc.airframe.effectiveness import rudder_effectiveness

        E = np.asarray(test_effectiveness())
        a = E[2:4, 2] + E[2:4, 3] - E[2:4, 4] - E[2:4, 5]  # (Cl, Cn) per rad of aileron
        M = np.column_stack([a, rudder_effectiveness()])
        K = -np.linalg.solve(M, E[2:4, 0:2])  # rows aileron, rudder; columns left, right canard
        _T_CACHE.append(((float(K[0, 0]), float(K[0, 1])), (float(K[1, 0]), float(K[1, 1]))))
    return _T_CACHE[0]
_E_CACHE: list = []


def test_effectiveness():
    """(Cm, CL, Cl, Cn) × 6 at the approach point (``surface_effectiveness(yaw=True)``), cached."""
    if not _E_CACHE:
        from dlc.airframe.effectiveness import surface_effectiveness

        _E_CACHE.append(surface_effectiveness(yaw=True))
    return _E_CACHE[0]


def default_effectiveness():
    """B at the approach point (:func:`dlc.airframe.effectiveness.surface_effectiveness`), cached."""
    if not _B_CACHE:
        from dlc.airframe.effectiveness import surface_effectiveness

        _B_CACHE.append(surface_effectiveness())
    return _B_CACHE[0]
