"""The study runner: scenarios × laws × seeds, in parallel, resumable.

Each run is a pure function of ``(scenario, law, seed)`` — :func:`run_one`,
which builds its own :class:`dlc.sim.Simulator`, trims, applies the
disturbances, flies and scores, and never raises: any exception becomes a
row with ``status = "failed"`` and the reason; a run stopped by the
divergence guard gets ``status = "diverged"``; a landing without touchdown
within ``duration_s`` gets ``status = "no_touchdown"``.

Executors (one code path)
-------------------------
* ``workers = 0``: in this process, one run after the other (debugging, tests);
* ``workers = N ≥ 1``: a local ``concurrent.futures.ProcessPoolExecutor``;
* ``scheduler = "tcp://host:8786"``: a Dask distributed cluster through
  ``distributed.Client(address).get_executor()``, a
  ``concurrent.futures.Executor`` — the same ``submit`` / ``as_completed``
  loop as the local pool.

Results
-------
One CSV row per finished run, appended and flushed as soon as the run
returns (:data:`COLUMNS`). The key of a run is ``"<scenario hash>:<law>:<seed>"``
(:func:`run_key`); a rerun reads the CSV and skips every key already in it
(``retry_failed=True`` reruns the ones that did not finish "ok"; the last row
of a key wins). Traces for the report figures (10 Hz) go to
``<out>/traces/<key>.npz``.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
import re
import signal
import sys
import threading
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from dlc.io import FolderLock, OutputError, prepare_output_dir
from dlc.study import results as R
from dlc.study.results import COLUMNS, ResultsError, latest_rows  # noqa: F401 - re-exported
from dlc.study.scenario import Scenario, scenario_hash


class StudyAborted(RuntimeError):
    """The study stopped cleanly before its end (results file not writable): exit status 1."""


#: record columns kept in the traces (10 Hz) for the report
TRACE_KEYS = ("t_s", "north_m", "east_m", "altitude_m", "gamma_rad", "theta_rad", "alpha_rad", "speed_mps",
              "phi_rad", "pilot_pitch_stick", "pilot_roll_stick")
TRACE_HZ = 10.0


def law_config_of(law: str):
    """The configuration of the law that flies in a study run (:func:`_fly`: the law set's default);
    None for an unknown law (its run is then recorded as failed by :func:`run_one`)."""
    from dlc.laws.registry import get_law

    try:
        return get_law(law).config()
    except ValueError:
        return None


def run_key(scenario: Scenario, law: str, seed: int, law_config=None) -> str:
    """Resume key of one run (:func:`dlc.study.results.run_key`): the scenario content, the law,
    the configuration of the law that actually flies (default :func:`law_config_of`) and the seed."""
    return R.run_key(scenario, law, seed, law_config_of(law) if law_config is None else law_config)


# ---------------------------------------------------------------------- one run
@dataclass(frozen=True)
class DivergenceLimits:
    """When a run is declared diverged (stopped, recorded with the reason).

    Attributes
    ----------
    alpha_max_deg : |α| limit [deg]
    speed_min_mps, speed_max_mps : airspeed window [m/s]
    bank_max_deg : |φ| limit [deg]
    below_runway_m : altitude below the runway elevation [m] (should never happen with gear)
    """

    alpha_max_deg: float = 30.0
    speed_min_mps: float = 50.0
    speed_max_mps: float = 250.0
    bank_max_deg: float = 75.0
    below_runway_m: float = 20.0


class _Guard:
    """``stop(meas)`` for :meth:`Simulator.run`: timed disturbances, divergence, touchdown."""

    def __init__(self, sim, schedule, elevation_m, stop_on_touchdown, limits=DivergenceLimits(),
                 after_touchdown_s=0.0):
        self.sim, self.schedule, self.elev = sim, schedule, elevation_m
        self.stop_td = stop_on_touchdown
        self.lim = limits
        self.reason = None
        self.t_td = None
        self.after_td = after_touchdown_s

    def __call__(self, m) -> bool:
        self.schedule.update(self.sim, m.t_s)
        lim = self.lim
        if not math.isfinite(m.alpha_rad + m.speed_mps + m.altitude_m + m.gamma_rad):
            self.reason = f"non-finite state at t = {m.t_s:.2f} s"
        elif abs(math.degrees(m.alpha_rad)) > lim.alpha_max_deg and not m.weight_on_wheels:
            self.reason = f"|alpha| = {abs(math.degrees(m.alpha_rad)):.1f} deg > {lim.alpha_max_deg} at t = {m.t_s:.2f} s"
        elif not lim.speed_min_mps <= m.speed_mps <= lim.speed_max_mps:
            self.reason = f"airspeed {m.speed_mps:.1f} m/s outside [{lim.speed_min_mps}, {lim.speed_max_mps}] at t = {m.t_s:.2f} s"
        elif abs(math.degrees(m.phi_rad)) > lim.bank_max_deg:
            self.reason = f"|bank| = {abs(math.degrees(m.phi_rad)):.1f} deg > {lim.bank_max_deg} at t = {m.t_s:.2f} s"
        elif m.altitude_m < self.elev - lim.below_runway_m:
            self.reason = f"altitude {m.altitude_m:.1f} m below the runway at t = {m.t_s:.2f} s"
        if self.reason:
            return True
        if self.stop_td and m.weight_on_wheels:
            if self.t_td is None:
                self.t_td = m.t_s
            return m.t_s - self.t_td >= self.after_td
        return False


def _trace(rec) -> dict:
    t = np.asarray(rec["t_s"])
    if t.size == 0:
        return {}
    step = max(int(round((1.0 / TRACE_HZ) / max(np.median(np.diff(t)) if t.size > 1 else 1.0, 1e-9))), 1)
    idx = np.arange(0, t.size, step)
    if idx[-1] != t.size - 1:
        idx = np.append(idx, t.size - 1)
    return {k: np.asarray(rec[k], dtype=float)[idx] for k in TRACE_KEYS if k in rec}


def _base_row(scenario: Scenario, law: str, seed: int) -> dict:
    return {"key": run_key(scenario, law, seed), "scenario": scenario.name, "scenario_hash": scenario_hash(scenario),
            "kind": scenario.kind, "law": law, "seed": int(seed), "status": "failed", "reason": ""}


def run_one(scenario: Scenario, law: str, seed: int, with_trace: bool = True, pacer=None,
            flightgear_port: int | None = None) -> dict:
    """Fly one run; returns its CSV row (plus ``"_trace"``: 10 Hz arrays). Never raises.

    ``pacer`` (a :class:`dlc.realtime.Pacer`) paces the run against the wall clock and
    ``flightgear_port`` streams it to FlightGear (watching one run; the row is the same)."""
    row = _base_row(scenario, law, seed)
    t0 = time.perf_counter()
    try:
        row.update(_fly(scenario, law, seed, with_trace, pacer, flightgear_port))
    except Exception as exc:  # recorded, the study goes on
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" ({Path(tb[-1].filename).name}:{tb[-1].lineno})" if tb else ""
        row["status"] = "failed"
        row["reason"] = f"{type(exc).__name__}: {exc}{where}".replace("\n", " ")[:500]
    row["wall_s"] = round(time.perf_counter() - t0, 3)
    return row


def _start_latlon(sc: Scenario, geom) -> dict:
    """JSBSim's initial latitude/longitude: the start point that puts the flat frame's
    threshold on the runway's surveyed one (docs/flightgear.md); the runway's own
    position for the runs that are not landings."""
    lat, lon = geom.start_latlon() if geom is not None else (sc.runway.latitude_deg, sc.runway.longitude_deg)
    return {"latitude_deg": lat, "longitude_deg": lon}


def _fly(sc: Scenario, law: str, seed: int, with_trace: bool, pacer=None, flightgear_port=None) -> dict:
    from dlc.conditions import InitialConditions
    from dlc.flight import fly
    from dlc.laws.base import PilotInput
    from dlc.laws.registry import get_law
    from dlc.sim import Simulator
    from dlc.study import scoring
    from dlc.study import perturb
    from dlc.study.disturbances import DisturbanceSchedule
    from dlc.study.fault_metrics import fault_metrics
    from dlc.study.pilot_model import PilotModel
    from dlc.study.runway import RunwayGeometry

    landing = sc.kind == "landing"
    geom = RunwayGeometry.from_scenario(sc) if landing else None
    ic = InitialConditions(
        altitude_m=sc.initial.altitude_m, speed_mps=sc.initial.speed_mps, gamma_deg=sc.initial.gamma_deg,
        heading_deg=sc.runway.heading_deg % 360.0, gear_down=sc.initial.gear_down, mass_case=sc.initial.mass_case,
        runway_elevation_m=sc.runway.elevation_m,
        **_start_latlon(sc, geom),
    )
    law_set = get_law(law)
    sim = Simulator(flightgear_port=flightgear_port)
    if geom is not None:
        sim.frame_latitude_deg = geom.frame_latitude_deg  # the flat frame exact at the runway (dlc.geo)
    perturb.apply_aircraft(sim, sc.aircraft)  # the flown aircraft (nominal: nothing written)
    laws = law_set if sc.design.model == "flown" else perturb.nominal_laws(law_set, sc.design, sensor_config=sc.sensors)
    schedule = DisturbanceSchedule.from_scenario(sc)
    guard = _Guard(sim, schedule, sc.runway.elevation_m, stop_on_touchdown=landing)

    def make_pilot(trim, t0):
        if landing:
            return PilotModel(sc.pilot, geom, "dlc" if law_set.gamma_stick else "conventional", int(seed),
                              gamma_base_rad=trim.gamma_rad, throttle_lever=float(trim.throttle_norm))
        return PilotInput(throttle_lever=float(trim.throttle_norm))  # hands off (thesis' disturbance tests)

    from dlc.realtime import chain

    from dlc.surface_stage import SurfaceStage

    stage = SurfaceStage(sc.faults, test_signal=bool(sc.aircraft.surface_test_signal))
    flight = fly(ic, laws, make_pilot, sc.duration_s, stop=chain(pacer, guard), sim=sim, surface_stage=stage,
                 on_start=lambda sim, trim, t0: schedule.start(sim, int(seed), t0),
                 sensors=sc.sensors, seed=int(seed))  # [sensors], seeded from the run's seed
    rec, trim = flight.record, flight.trim
    out: dict = {"sim_time_s": round(float(rec["t_s"][-1]), 3) if len(rec) else 0.0}
    out.update(_sensor_metrics(sc, rec))
    if landing:
        out.update(scoring.score_landing(rec, geom, t_start_s=sc.measure.start_s))
    else:
        out.update(scoring.gamma_statistics(rec, trim.gamma_rad, t_start_s=sc.measure.start_s))
    out.update(fault_metrics(flight))
    if guard.reason:
        out["status"], out["reason"] = "diverged", guard.reason
    elif landing and not out["touchdown"]:
        out["status"], out["reason"] = "no_touchdown", f"no main-gear contact within {sc.duration_s:g} s"
    else:
        out["status"] = "ok"
    if with_trace:
        out["_trace"] = _trace(rec)
    return out


def _sensor_metrics(sc: Scenario, rec) -> dict:
    """The sensor set's name, the surface activity from the measurement start on and the
    samples the laws' validity guards held (telemetry ``*_invalid_samples``, summed)."""
    from dlc.analysis.activity import surface_activity

    out = {"sensors": getattr(sc.sensors, "name", "")}
    out.update(surface_activity(rec, t_start_s=sc.measure.start_s))
    inv = [k for k in rec.keys() if k.endswith("_invalid_samples")]
    out["invalid_samples"] = int(sum(np.nanmax(rec[k]) for k in inv if np.any(np.isfinite(rec[k])))) if inv else 0
    return out


# ---------------------------------------------------------------------- CSV
def read_rows(path: str | Path) -> list[dict]:
    """Rows of a results CSV (strings as written); [] if the file does not exist.

    :func:`dlc.study.results.read_results`: rows cut short by a crash are dropped (flown
    again); a damaged file raises :class:`ResultsError` (exit status 2 in the CLI)."""
    return R.read_results(path).rows


# ---------------------------------------------------------------------- study
#: ``--scheduler`` form: ``tcp://host:port`` (host name, IPv4 or [IPv6])
SCHEDULER_RE = re.compile(r"^tcp://(?P<host>[A-Za-z0-9](?:[A-Za-z0-9.-]{0,252})|\[[0-9A-Fa-f:.]+\]):(?P<port>[0-9]{1,5})$")
#: seconds to wait for a Dask scheduler before giving up
SCHEDULER_TIMEOUT_S = 10.0


def check_scheduler(address) -> str:
    """``address`` if it has the form ``tcp://host:port`` (port 1 … 65535), else ValueError naming it."""
    m = SCHEDULER_RE.match(address) if isinstance(address, str) else None
    if not m or not 1 <= int(m.group("port")) <= 65535:
        raise ValueError(f"--scheduler {address!r}: expected tcp://host:port (port 1 … 65535), e.g. tcp://127.0.0.1:8786")
    return address


def probe_scheduler(address, timeout_s: float = 5.0) -> str:
    """:func:`check_scheduler`, then a TCP connect to host:port (closed at once): ValueError
    ``"--scheduler ADDR: unreachable (...)"`` before anything is written or flown."""
    import socket

    m = SCHEDULER_RE.match(check_scheduler(address))
    host = m.group("host").strip("[]")
    try:
        socket.create_connection((host, int(m.group("port"))), timeout=timeout_s).close()
    except (OSError, TimeoutError) as exc:
        raise ValueError(f"--scheduler {address}: unreachable ({exc.strerror or exc})") from None
    return address


def _watch_parent(parent_pid: int, first_ppid: int) -> None:
    while True:
        time.sleep(0.5)
        if os.getppid() != first_ppid:
            os._exit(1)
        try:
            os.kill(parent_pid, 0)
        except ProcessLookupError:
            os._exit(1)
        except PermissionError:
            pass


def _worker_init(parent_pid: int) -> None:
    """Pool worker initializer: die with the study process (Linux ``prctl(PR_SET_PDEATHSIG,
    SIGTERM)``, and a thread watching the parent pid as a fallback)."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, int(signal.SIGTERM), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):  # pragma: no cover - no libc prctl
            pass
    if os.getppid() != parent_pid:  # the parent died before the prctl took effect
        os._exit(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    threading.Thread(target=_watch_parent, args=(parent_pid, os.getppid()), daemon=True,
                     name="dlc-parent-watch").start()


def _kill_pool(ex) -> None:
    """Terminate the worker processes of a ProcessPoolExecutor at once (interrupt, SIGTERM)."""
    procs = list(getattr(ex, "_processes", {}).values() or [])
    for pr in procs:
        try:
            pr.terminate()
        except (OSError, AttributeError):
            pass
    ex.shutdown(wait=False, cancel_futures=True)
    for pr in procs:
        try:
            pr.join(2.0)
        except (OSError, AttributeError, AssertionError):
            pass


def make_executor(workers: int = 1, scheduler: str | None = None):
    """(executor or None for in-process, closer(aborted: bool)). ``scheduler`` = Dask address
    ``tcp://host:port`` (checked; an unreachable scheduler is a ValueError after
    :data:`SCHEDULER_TIMEOUT_S`)."""
    if scheduler is not None:
        check_scheduler(scheduler)
        try:
            from distributed import Client
        except ImportError as exc:  # pragma: no cover
            raise RuntimeError("--scheduler needs dask[distributed] (pip install 'dlc[study]')") from exc
        try:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise ValueError(f"--scheduler {scheduler}: unreachable ({' '.join(str(exc).split())[:200]})") from None
        return client.get_executor(), lambda aborted=False: client.close()
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise ValueError(f"workers must be an integer ≥ 0 (0 = in this process), got {workers!r}")
    if workers == 0:
        return None, lambda aborted=False: None
    ex = cf.ProcessPoolExecutor(max_workers=workers, initializer=_worker_init, initargs=(os.getpid(),))

    def close(aborted=False):
        if aborted:
            _kill_pool(ex)
        else:
            ex.shutdown(wait=True, cancel_futures=True)
    return ex, close


class _Terminated(BaseException):
    """SIGTERM in the study process (raised by the handler; the pool is shut down)."""


def _sigterm(signum, frame):
    raise _Terminated()


def plan(scenarios: Iterable[Scenario], laws: Iterable[str] | None = None, seeds: Iterable[int] | None = None):
    """The runs (scenario, law, seed) of a study; laws/seeds default to each scenario's own."""
    out = []
    for sc in scenarios:
        for seed in (seeds if seeds is not None else sc.seeds):
            for law in (laws if laws is not None else sc.laws):
                out.append((sc, law, int(seed)))
    return out


def run_study(runs, out_dir: str | Path, workers: int = 1, scheduler: str | None = None,
              run_fn: Callable = run_one, progress: bool = True, retry_failed: bool = False,
              fresh: bool = False) -> list[dict]:
    """Run ``runs`` = [(scenario, law, seed), ...]; append rows to ``<out_dir>/results.csv``.

    Returns every row of the file for the planned keys (old and new, last row
    per key). ``run_fn(scenario, law, seed)`` must be picklable (module level)
    for a process pool or a cluster.

    The whole study holds :class:`dlc.io.FolderLock` on ``out_dir`` (a second
    study on the same folder gets :class:`dlc.io.OutputError`). ``fresh``:
    start over (``results.csv`` and ``traces/`` of this folder removed, under
    the lock). A damaged ``results.csv`` raises :class:`ResultsError`; a run
    whose trace cannot be stored is recorded as failed with the reason; a
    failed append to ``results.csv`` stops the study (:class:`StudyAborted`).
    SIGTERM (in the main thread) shuts the worker pool down and exits 143;
    the pool workers die with this process (:func:`_worker_init`).
    """
    out = prepare_output_dir(out_dir)
    csv_path = out / "results.csv"
    keys = [run_key(sc, law, seed) for sc, law, seed in runs]  # unknown law: ValueError before anything runs
    if scheduler is not None:
        check_scheduler(scheduler)
    with FolderLock(out):
        if fresh:
            _start_over(out)
        done = R.read_results(csv_path).latest()
        by_key = dict(zip(keys, runs))
        todo = [(k, by_key[k]) for k in R.todo_keys(keys, done, retry_failed)]
        app = R.ResultsAppender(csv_path)
        bar = _progress(len(todo), progress)
        old_term = None
        if threading.current_thread() is threading.main_thread():
            old_term = signal.signal(signal.SIGTERM, _sigterm)
        aborted = True
        try:
            if todo:
                ex, close = make_executor(workers, scheduler)
                try:
                    if ex is None:
                        for k, (sc, law, seed) in todo:
                            _store(out, app, k, sc, law, seed, _call(run_fn, sc, law, seed), done)
                            bar.update(1)
                    else:
                        futs = {ex.submit(run_fn, sc, law, seed): (k, sc, law, seed) for k, (sc, law, seed) in todo}
                        for f in cf.as_completed(futs):
                            k, sc, law, seed = futs[f]
                            try:
                                row = f.result()
                            except Exception as exc:  # worker crash, pickling, cluster loss
                                row = _failed_row(sc, law, seed, exc)
                            _store(out, app, k, sc, law, seed, row, done)
                            bar.update(1)
                    aborted = False
                finally:
                    close(aborted)
            aborted = False
        except _Terminated:
            raise SystemExit(143) from None
        finally:
            if old_term is not None:
                signal.signal(signal.SIGTERM, old_term)
            bar.close()
            app.close()
        final = R.read_results(csv_path).latest()
    return [final[k] for k in dict.fromkeys(keys) if k in final]


def _start_over(out: Path) -> None:
    """``--fresh``: remove this folder's results file and stored traces (nothing else)."""
    try:
        (out / "results.csv").unlink(missing_ok=True)
        tdir = out / "traces"
        if tdir.is_dir():
            for p in tdir.glob("*.npz"):
                p.unlink()
    except OSError as exc:
        raise OutputError(f"--fresh: cannot remove the old results in {out} ({exc.strerror or exc})") from None


def _call(run_fn, sc, law, seed) -> dict:
    try:
        return run_fn(sc, law, seed)
    except Exception as exc:
        return _failed_row(sc, law, seed, exc)


def _failed_row(sc, law, seed, exc) -> dict:
    row = _base_row(sc, law, seed)
    row["reason"] = f"{type(exc).__name__}: {exc}".replace("\n", " ")[:500]
    return row


def _store(out: Path, app: R.ResultsAppender, key, sc, law, seed, row, done) -> None:
    if not isinstance(row, dict):
        row = _failed_row(sc, law, seed, TypeError(f"run function returned {type(row).__name__}, expected dict"))
    row = dict(row)
    base = _base_row(sc, law, seed)
    for k in ("key", "scenario", "scenario_hash", "kind", "law", "seed"):
        row[k] = base[k]
    trace = row.pop("_trace", None)
    if trace:
        try:
            R.write_trace(out, key, trace)
        except (OutputError, ValueError) as exc:  # a full disk: the run is recorded as failed, with the reason
            row["status"] = "failed"
            row["reason"] = f"trace not stored: {exc}"[:500]
    try:
        app.write(row)
    except OutputError as exc:
        raise StudyAborted(f"results not recorded, study stopped: {exc}") from None
    done[key] = row


def trace_path(out_dir: str | Path, key: str) -> Path:
    """Where the trace of run ``key`` is stored (:func:`dlc.study.results.trace_path`); a key
    that is not a run key has no trace: a path inside ``traces/`` that never exists."""
    try:
        return R.trace_path(out_dir, key)
    except ValueError:
        return Path(out_dir) / "traces" / ".no-trace"


class _NoBar:
    def update(self, n=1):
        pass

    def close(self):
        pass


def _progress(total: int, enabled: bool):
    if not enabled:
        return _NoBar()
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return _NoBar()
    return tqdm(total=total, file=sys.stderr, unit="run", dynamic_ncols=True)
