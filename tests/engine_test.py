"""The ADMIRE table engine in JSBSim (Engines/admire-rm12.xml + the FCS throttle lag).

The aircraft state is frozen (FGPropagate disabled) at 600 m, 95 m/s, alpha 0,
so Mach and altitude stay fixed while the engine and its lag run.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

from dlc import paths  # noqa: E402
from dlc import properties as P  # noqa: E402
from dlc.airframe import engine  # noqa: E402

FT = 0.3048
LBF = 4.4482216152605
RATE_HZ = 120


def _frozen(throttle: float):
    f = jsbsim.FGFDMExec(str(paths.jsbsim_root()), None)
    f.set_debug_level(0)
    assert f.load_model("admire")
    f[P.IC_H_SL_FT.name] = 600.0 / FT
    f[P.IC_VT_FPS.name] = 95.0 / FT
    f[P.IC_ALPHA_DEG.name] = 0.0
    f[P.THROTTLE_CMD_NORM.name] = throttle
    f.run_ic()
    f[P.SET_RUNNING.name] = -1
    f[P.PROPAGATE_ENABLED.name] = 0.0
    return f


def _run(f, seconds: float):
    for _ in range(int(round(seconds * RATE_HZ))):
        f.run()


def _thrust_n(f) -> float:
    return f[P.THRUST_LBS.name] * LBF


@pytest.mark.parametrize("tss, kn", [(0.0, 4.0), (0.1, 10.1), (0.5, 37.3), (0.78, 58.2), (1.0, 108.7)])
def test_thrust_matches_the_admire_tables(tss, kn):
    f = _frozen(tss)
    _run(f, 0.5)
    assert f[P.THROTTLE_POS.name] == pytest.approx(tss, abs=1e-9)  # no lag left after run_ic
    mach_x = f[P.ENGINE_MACH_X.name]
    assert mach_x == pytest.approx(95.0 / 337.95, abs=0.002)
    expected = engine.admire_thrust_n(tss, f[P.H_SL_M.name], mach_x)
    assert _thrust_n(f) == pytest.approx(expected, rel=1e-3)
    # BUILDUP.md §9 sample values at 600 m / 95 m/s
    assert _thrust_n(f) / 1000.0 == pytest.approx(kn, rel=0.015)


def test_fuel_flow_matches_the_admire_tables():
    for tss in (0.1, 0.6, 0.9):
        f = _frozen(tss)
        _run(f, 40.0)  # N2 spool and JSBSim's fuel-flow rate limit (1000 lb/h per s) settle
        kgph = f[P.ENGINE_FUEL_FLOW_PPS.name] * 3600.0 * 0.45359237
        expected = engine.admire_fuel_flow_kgph(tss, f[P.H_SL_M.name], f[P.ENGINE_MACH_X.name])
        assert kgph == pytest.approx(expected, rel=0.01), f"tss {tss}"


def test_afterburner_burns_more_fuel_per_thrust():
    sfc = []
    for tss in (0.7, 1.0):
        f = _frozen(tss)
        _run(f, 40.0)
        sfc.append(f[P.ENGINE_FUEL_FLOW_PPS.name] / f[P.THRUST_LBS.name])
    assert sfc[1] > 1.5 * sfc[0]


def test_spool_lag_is_first_order_2_s():
    f = _frozen(0.1)
    _run(f, 1.0)
    t0 = _thrust_n(f)
    f[P.THROTTLE_CMD_NORM.name] = 0.5
    tp, thrust = [], []
    for _ in range(int(10 * RATE_HZ)):
        f.run()
        tp.append(f[P.THROTTLE_POS.name])
        thrust.append(_thrust_n(f))
    tp, thrust = np.asarray(tp), np.asarray(thrust)
    k2 = 2 * RATE_HZ - 1  # t = 2 s
    assert tp[k2] == pytest.approx(0.1 + 0.4 * (1 - math.exp(-1.0)), abs=0.005)
    assert thrust[int(0.2 * RATE_HZ)] < t0 + 0.2 * (thrust[-1] - t0)  # no instant thrust
    assert np.all(np.diff(thrust) >= -1e-6)  # monotonic spool-up
    assert thrust[-1] == pytest.approx(engine.admire_thrust_n(tp[-1], f[P.H_SL_M.name],
                                                              f[P.ENGINE_MACH_X.name]), rel=1e-3)


def test_committed_engine_files_match_generator():
    d = paths.source_data_dir().parent / "Engines"
    assert (d / "admire-rm12.xml").read_text(encoding="utf-8") == engine.engine_xml()
    assert (d / "admire-rm12-nozzle.xml").read_text(encoding="utf-8") == engine.nozzle_xml()


def test_missing_engine_table_is_named(tmp_path, monkeypatch):
    from dlc.airframe import tables

    monkeypatch.setattr(tables, "tables_dir", lambda: tmp_path)
    tables.load_table.cache_clear()
    try:
        with pytest.raises(ValueError, match="THRUST01"):
            engine.engine_xml()
    finally:
        tables.load_table.cache_clear()


def test_python_evaluation_rejects_bad_throttle():
    with pytest.raises(ValueError, match="tss"):
        engine.admire_thrust_n(1.2, 600.0, 0.28)
