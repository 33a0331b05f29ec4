import math

import numpy as np
import pytest

from dlc.pilot.stick import HARD_STOP, StickConfig, StickMapper

DT = 1.0 / 120.0


def test_delta_mapping_endpoints_and_linear():
    m = StickMapper(StickConfig(mode="delta"))
    m.reset(math.radians(1.0))
    assert math.degrees(m.update(0.0, DT)) == pytest.approx(1.0)
    assert math.degrees(m.update(-1.0, DT)) == pytest.approx(1.0 - 3.0)
    assert math.degrees(m.update(1.0, DT)) == pytest.approx(1.0 + 3.0)
    assert math.degrees(m.update(HARD_STOP, DT)) == pytest.approx(1.0 + 3.5)
    assert math.degrees(m.update(0.5, DT)) == pytest.approx(1.0 + 1.5)
    assert math.degrees(m.update(-0.25, DT)) == pytest.approx(1.0 - 0.75)
    # between soft and hard stop: linear from 3 to 3.5
    mid = (1.0 + HARD_STOP) / 2
    assert math.degrees(m.update(mid, DT)) == pytest.approx(1.0 + 3.25)
    assert m.clipped_count == 0 and m.invalid_count == 0


def test_delta_monotonic():
    m = StickMapper()
    m.reset(0.0)
    vals = [m.update(s, DT) for s in np.linspace(-1, HARD_STOP, 50)]
    assert np.all(np.diff(vals) > 0)


def test_setpoint_rate_and_hold():
    m = StickMapper(StickConfig(mode="setpoint", setpoint_rate_dps=1.5))
    m.reset(0.0)
    for _ in range(240):  # 2 s full aft
        g = m.update(1.0, DT)
    assert math.degrees(g) == pytest.approx(3.0, rel=1e-9)
    for _ in range(120):  # neutral holds
        g2 = m.update(0.0, DT)
    assert g2 == pytest.approx(g)
    # hard stop is not used in set-point mode: same rate as the soft stop
    g3 = m.update(HARD_STOP, DT)
    assert math.degrees(g3 - g2) == pytest.approx(1.5 * DT)


def test_setpoint_to_delta_keeps_gamma():
    m = StickMapper(StickConfig(mode="setpoint"))
    m.reset(0.0)
    for _ in range(120):
        m.update(-1.0, DT)
    g_set = m.update(0.0, DT)
    assert g_set < 0
    m.set_mode("delta")
    assert m.update(0.0, DT) == pytest.approx(g_set)
    assert math.degrees(m.update(1.0, DT) - g_set) == pytest.approx(3.0)
    # delta -> setpoint continues from the current reference
    m.set_mode("setpoint")
    assert m.update(0.0, DT) == pytest.approx(g_set + math.radians(3.0))


def test_nonfinite_holds_last_valid_and_counts():
    m = StickMapper()
    m.reset(0.0)
    g = m.update(0.5, DT)
    assert m.update(float("nan"), DT) == pytest.approx(g)
    assert m.update(float("inf"), DT) == pytest.approx(g)
    assert m.update(None, DT) == pytest.approx(g)
    assert m.invalid_count == 3
    assert m.clipped_count == 0


def test_out_of_travel_clipped_and_counted():
    m = StickMapper()
    m.reset(0.0)
    assert math.degrees(m.update(5.0, DT)) == pytest.approx(3.5)
    assert math.degrees(m.update(-2.0, DT)) == pytest.approx(-3.0)
    assert m.clipped_count == 2
    assert m.invalid_count == 0


@pytest.mark.parametrize(
    "kw",
    [dict(mode="rate"), dict(delta_forward_deg=1.0), dict(delta_aft_deg=-1.0), dict(delta_aft_deg=float("nan")),
     dict(delta_hard_stop_deg=2.0), dict(setpoint_rate_dps=0.0), dict(setpoint_rate_dps=50.0),
     dict(setpoint_rate_dps=True)],
)
def test_config_validation(kw):
    with pytest.raises(ValueError) as e:
        StickConfig(**kw)
    assert next(iter(kw)) in str(e.value)


def test_bad_dt_and_mode():
    m = StickMapper()
    with pytest.raises(ValueError, match="dt_s"):
        m.update(0.0, 0.0)
    with pytest.raises(ValueError, match="dt_s"):
        m.update(0.0, True)
    with pytest.raises(ValueError, match="mode"):
        m.set_mode("rate")
