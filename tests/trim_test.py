"""Trim of the JSBSim aircraft; checks against BUILDUP.md §12."""

import math

import numpy as np
import pytest

from dlc import properties as P
from dlc.laws.base import Commands
from dlc.sim import InitialConditions, Simulator
from dlc.trim import TrimError, TrimPoint

IC = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False, mass_case="nominal")


@pytest.fixture(scope="module")
def sim():
    return Simulator()


def test_canard0_trim_matches_buildup(sim):
    tp = sim.trim(IC, surfaces="canard0")
    assert isinstance(tp, TrimPoint)
    assert tp.alpha_deg == pytest.approx(6.493, abs=0.1)
    assert tp.elevator_deg == pytest.approx(1.348, abs=0.1)
    assert tp.canard_rad == 0.0
    assert tp.thrust_n == pytest.approx(9960.0, rel=0.05)
    assert tp.mass_kg == pytest.approx(9100.0, rel=1e-3)
    assert tp.theta_rad == pytest.approx(tp.alpha_rad, abs=1e-9)
    assert abs(tp.residual_udot_mps2) < 0.01 and abs(tp.residual_wdot_mps2) < 0.01
    assert abs(tp.residual_qdot_radps2) < 1e-3


def test_sim_left_at_trim_holding_surfaces(sim):
    tp = sim.trim(IC)
    assert sim.time_s == 0.0
    assert sim.read(P.EXT_PITCH_ENGAGE) == 1.0
    assert sim.read(P.EXT_ELEVATOR_CMD_DEG) == pytest.approx(tp.elevator_deg)
    m0 = sim.measurement()
    for _ in range(60):  # 0.5 s open loop on the unstable airframe: still at trim
        sim.step()
    m = sim.measurement()
    assert abs(m.alpha_rad - m0.alpha_rad) < math.radians(0.05)
    assert abs(m.speed_mps - 95.0) < 0.05
    assert abs(m.q_radps) < math.radians(0.1)
    assert m.elevator_rad == pytest.approx(tp.elevator_rad, abs=1e-6)


def test_blend_trim_is_on_the_blend_line_and_needs_less_alpha(sim):
    t0 = sim.trim(IC, surfaces="canard0")
    tb = sim.trim(IC, surfaces="blend")
    assert tb.canard_rad == pytest.approx(tb.blend_ratio * tb.elevator_rad, rel=1e-9)
    assert 1.8 < tb.blend_ratio < 2.4  # BUILDUP: 2.083
    assert tb.alpha_rad < t0.alpha_rad - math.radians(1.0)
    assert tb.thrust_n > t0.thrust_n  # the blend adds drag


def test_blend_with_buildup_ratio_reproduces_buildup_row(sim):
    tb = sim.trim(IC, surfaces="blend", blend_ratio=2.083)
    assert tb.alpha_deg == pytest.approx(4.807, abs=0.1)
    assert tb.canard_deg == pytest.approx(11.821, abs=0.25)
    assert tb.elevator_deg == pytest.approx(5.676, abs=0.15)
    assert tb.thrust_n == pytest.approx(13180.0, rel=0.05)


def test_trim_on_glide_slope_with_gear_down(sim):
    ic = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=-3.0, gear_down=True)
    tp = sim.trim(ic)
    m = sim.measurement()
    assert m.gamma_rad == pytest.approx(math.radians(-3.0), abs=1e-6)
    assert tp.theta_rad == pytest.approx(tp.alpha_rad + tp.gamma_rad, abs=1e-6)
    assert sim.read(P.GEAR_POS) == 1.0
    level = sim.trim(InitialConditions(gamma_deg=0.0, gear_down=True))
    assert tp.thrust_n < level.thrust_n  # descending needs less thrust


def test_heavier_needs_more_alpha(sim):
    light = sim.trim(InitialConditions(mass_case="light"))
    full = sim.trim(InitialConditions(mass_case="full"))
    assert light.mass_kg == pytest.approx(8400.0, rel=2e-3) and full.mass_kg == pytest.approx(10000.0, rel=2e-3)
    assert light.alpha_rad < full.alpha_rad


def test_unreachable_trim_names_condition_and_cause(sim):
    with pytest.raises(TrimError) as exc:
        sim.trim(InitialConditions(altitude_m=12000.0, speed_mps=60.0))
    msg = str(exc.value)
    assert "12000 m" in msg and "60 m/s" in msg
    assert sim.read(P.AERO_CHECK_SURFACES_ONLY) == 0.0 and sim.read(P.PROPAGATE_ENABLED) == 1.0
    assert "limit" in msg or "converge" in msg


def test_bad_arguments(sim):
    with pytest.raises(ValueError, match="surfaces"):
        sim.trim(IC, surfaces="canard5")
    with pytest.raises(ValueError, match="blend_ratio"):
        sim.trim(IC, surfaces="blend", blend_ratio=-1.0)
    with pytest.raises(TypeError, match="InitialConditions"):
        sim.trim({"altitude_m": 600.0})


def test_trim_on_the_ground_is_refused(sim):
    with pytest.raises(TrimError, match="above the runway"):
        sim.trim(InitialConditions(altitude_m=102.0, runway_elevation_m=100.0, gear_down=True))
