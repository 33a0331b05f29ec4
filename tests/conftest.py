"""Session fixtures: flights and designs several test files share (each made once per run).

Parallel runs (pytest-xdist, ``-n 2 --dist loadgroup`` in pyproject's addopts): every
test that uses one of this file's session fixtures is put into the xdist group of that
fixture, so the fixture is computed by one worker only (its tests run there). The
controller compiles (or loads from Numba's cache) the Fast MPC kernels once, in a thread
while the workers start, so that on a cold cache the workers mostly find them compiled.
"""

import os
from pathlib import Path

import pytest

#: the session fixtures below (tests using one run in one xdist worker)
SESSION_FIXTURES = ("step_design_model", "antiwindup_nonlinear_runs")


def _numba_cache_dir() -> None:
    """Numba caches next to the sources (dlc/laws/fastmpc/__pycache__); where that folder
    is read-only (an installed package in CI), use .pytest_cache/numba (unless
    NUMBA_CACHE_DIR is set), so that ``cache=True`` still works across runs."""
    src = Path(__file__).resolve().parents[1] / "dlc" / "laws" / "fastmpc"
    if "NUMBA_CACHE_DIR" not in os.environ and not os.access(src, os.W_OK):
        d = Path(__file__).resolve().parents[1] / ".pytest_cache" / "numba"
        d.mkdir(parents=True, exist_ok=True)
        os.environ["NUMBA_CACHE_DIR"] = str(d)


_numba_cache_dir()


def _warm_fast_mpc() -> None:
    """One solve per kernel size the tests use (nx = 3 and 5 states, m = 2 inputs), one call of
    each MPC law step, one call of the compiled actuator monitors, one sensor-suite step."""
    import numpy as np

    from dlc.laws.fastmpc.problem import build_problem
    from dlc.laws.fastmpc.solver import FastMPCSolver

    for nx in (3, 5):
        A = np.eye(nx) + 0.01 * np.eye(nx, k=1)
        B = np.zeros((nx, 2))
        B[-2:, :] = np.eye(2) * 0.1
        M = np.zeros((2, nx))
        M[0, 0] = M[1, 1] = 1.0
        pb = build_problem(A, B, np.eye(2), np.eye(2), 5, 1 / 30, np.full(2, -0.5), np.full(2, 0.5),
                           np.full(2, 1.0), M=M)
        FastMPCSolver(pb).solve(np.zeros(nx), np.zeros(2), np.zeros(nx), np.zeros(nx), np.zeros(2), shift=True)
    # the MPC law's per-sample steps (dlc/laws/mpc_kernel.py; one signature for every size)
    from dlc.laws import mpc_kernel as mk

    nx, ng = 3, 1
    ne, ny = 2 * nx + ng, nx + ng
    P = mk.pack_constants(np.zeros((ne, ny)), np.zeros((ny, ne)), np.zeros((nx + 2, nx + 3)), np.eye(ne),
                          np.zeros((ne, 2)), np.zeros((nx + 1, nx + 3)), np.zeros(nx + 3), np.zeros(nx), np.zeros(nx),
                          np.zeros(nx), -np.ones(2), np.ones(2),
                          np.zeros(2), 0.01, (1.0, 1.0, 1.0, 1.0, -0.5, 0.5, float(ng)))
    W, xe = mk.work_rows(nx, ng), np.zeros(ne)
    mk.measure_target(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, P, xe, W)
    mk.apply_time_update(np.zeros(2), np.zeros(2), P, xe, W)
    mk.all_finite(np.zeros((5, 2)))
    # the surface stage's seven actuator monitors as one compiled call (dlc/laws/monitor_kernel.py)
    from dlc.laws.monitor import SURFACES, ActiveTestConfig, SurfaceMonitor
    from dlc.laws.monitor_kernel import MonitorBank, bank_step

    mon = SurfaceMonitor()
    mon.reset(dict.fromkeys(SURFACES, 0.0))
    bank = MonitorBank([mon.monitors[n] for n in SURFACES], ActiveTestConfig())
    bank.load()
    bank_step(*([0.0] * 14), 0, 0.0, 0.0, bank.S)
    # the sensor suite's compiled step (dlc/sensors/kernel.py)
    from dlc.sensors import Sensors, sensor_config
    from dlc.sensors.bench import _truths

    s = Sensors(sensor_config("typical"), seed=0)
    for m in _truths(2):
        s.sense(m)


def pytest_configure(config):
    if getattr(config.option, "numprocesses", None) and not hasattr(config, "workerinput"):
        # the xdist controller: compile (cold cache, about 15 CPU s) or load (about 1 s) the
        # kernels in a thread while the workers start and collect; a worker that needs a
        # kernel before the cache has it compiles it itself (no wrong result, only CPU)
        import threading

        threading.Thread(target=_warm_fast_mpc, name="warm-fast-mpc", daemon=True).start()


def pytest_collection_modifyitems(config, items):
    for item in items:
        used = [f for f in SESSION_FIXTURES if f in getattr(item, "fixturenames", ())]
        if used:
            item.add_marker(pytest.mark.xdist_group(used[0]))


@pytest.fixture(scope="session")
def step_design_model():
    """(our linearisation, trim) at the step-test condition (600 m, 95 m/s, γ 0, gear up, canard 0)."""
    from dlc.experiments.steps import design_model

    return design_model()


@pytest.fixture(scope="session")
def antiwindup_nonlinear_runs():
    """The anti-windup demo on the nonlinear aircraft, both cases, on and off (default settings)."""
    from dlc.experiments import lq_demos

    return lq_demos.antiwindup_nonlinear()
