"""The runway's place on Earth: the flat frame ↔ latitude/longitude (dlc.geo, RunwayGeometry).

Expected values from an independent geodesic: pyproj's WGS-84 geodesic (Karney), not dlc.geo."""

from __future__ import annotations

import dataclasses
import math

import pytest

from dlc.geo import latlon_to_offset, offset_to_latlon, origin_for
from dlc.study.runway import DEFAULT_AIRFIELD, RunwayGeometry
from dlc.study.scenario import RunwaySection, Scenario

pyproj = pytest.importorskip("pyproj")  # listed in the test extra of pyproject.toml
GEOD = pyproj.Geod(ellps="WGS84")


def _geometry(**rw) -> RunwayGeometry:
    return RunwayGeometry.from_scenario(Scenario(runway=RunwaySection(**rw)))


def _metres(lat1, lon1, lat2, lon2) -> float:
    return GEOD.inv(lon1, lat1, lon2, lat2)[2]


def test_the_default_runway_is_essp_09_of_flightgears_airport_database():
    """DEFAULT_AIRFIELD against ESSP's lines of FlightGear's apt.dat (tests/fixtures/essp_apt_dat.txt,
    copied from fgdata 2020.3.16): threshold 09, true heading and length = pyproj's geodesic from
    threshold 09 to threshold 27, width, elevation = the airport's (feet)."""
    from pathlib import Path

    lines = (Path(__file__).parent / "fixtures" / "essp_apt_dat.txt").read_text().splitlines()
    airport = next(ln.split() for ln in lines if ln.startswith("1 "))
    assert airport[4] == DEFAULT_AIRFIELD.airport
    runway = next(ln.split() for ln in lines if ln.startswith("100 ") and ln.split()[8] == DEFAULT_AIRFIELD.runway_id)
    width_m, lat1, lon1, displaced1 = float(runway[1]), float(runway[9]), float(runway[10]), float(runway[11])
    lat2, lon2 = float(runway[18]), float(runway[19])
    assert displaced1 == 0.0  # the landing threshold is the runway end
    az, _, length_m = GEOD.inv(lon1, lat1, lon2, lat2)
    assert _metres(lat1, lon1, DEFAULT_AIRFIELD.latitude_deg, DEFAULT_AIRFIELD.longitude_deg) < 0.1
    assert DEFAULT_AIRFIELD.heading_deg == pytest.approx(az % 360.0, abs=0.001)
    assert DEFAULT_AIRFIELD.length_m == pytest.approx(length_m, abs=0.1)
    assert DEFAULT_AIRFIELD.width_m == pytest.approx(width_m, abs=0.01)
    assert DEFAULT_AIRFIELD.elevation_m == pytest.approx(float(airport[1]) * 0.3048, abs=0.01)
    # and the study's default [runway] is that airfield
    rw = RunwaySection()
    assert (rw.latitude_deg, rw.longitude_deg, rw.heading_deg) == (
        DEFAULT_AIRFIELD.latitude_deg, DEFAULT_AIRFIELD.longitude_deg, DEFAULT_AIRFIELD.heading_deg)


@pytest.mark.parametrize("heading_deg", [DEFAULT_AIRFIELD.heading_deg, 0.0, 225.0, 333.0])
@pytest.mark.parametrize("d_m", [0.0, 300.0, 1000.0, 2200.0])
def test_a_centre_line_point_lies_d_along_the_true_heading_within_a_metre(heading_deg, d_m):
    g = _geometry(heading_deg=heading_deg)
    lat, lon = g.to_latlon(g.threshold_along_m + d_m, 0.0)
    lon_ref, lat_ref, _ = GEOD.fwd(g.longitude_deg, g.latitude_deg, heading_deg, d_m)
    assert _metres(lat, lon, lat_ref, lon_ref) < 1.0


def test_the_threshold_is_the_surveyed_point_and_the_start_is_on_the_extended_centre_line():
    g = _geometry()
    lat, lon = g.to_latlon(g.threshold_along_m, 0.0)
    assert _metres(lat, lon, DEFAULT_AIRFIELD.latitude_deg, DEFAULT_AIRFIELD.longitude_deg) < 0.01
    lat0, lon0 = g.start_latlon()
    d = g.start_distance_m - g.threshold_to_aim_m  # the start is short of the aim point, the threshold too
    az, _, dist = GEOD.inv(lon0, lat0, g.longitude_deg, g.latitude_deg)
    assert dist == pytest.approx(d, rel=2e-3)          # 11 km as a rhumb line about the threshold latitude
    assert az % 360 == pytest.approx(g.heading_deg, abs=0.2)


def test_the_synthetic_runway_starts_at_zero_zero():
    g = _geometry(latitude_deg=0.0, longitude_deg=0.0, heading_deg=0.0, elevation_m=50.0)
    assert not g.located and g.start_latlon() == (0.0, 0.0)


def test_origin_for_inverts_the_flat_map():
    lat0, lon0 = origin_for(58.5, 16.2, -8000.0, 3000.0, 600.0)
    n, e = latlon_to_offset(lat0, lon0, 58.5, 16.2, 600.0)
    assert (n, e) == pytest.approx((-8000.0, 3000.0), abs=1e-6)
    assert offset_to_latlon(lat0, lon0, n, e, 600.0) == pytest.approx((58.5, 16.2), abs=1e-12)


def test_dlc_geo_is_the_simulators_flat_map():
    from dlc.conditions import InitialConditions
    from dlc.sim import Simulator

    sim = Simulator()
    lat0, lon0 = 58.5, 16.2
    sim.set_initial_conditions(InitialConditions(altitude_m=600.0, latitude_deg=lat0, longitude_deg=lon0,
                                                 runway_elevation_m=9.8), alpha_deg=5.0)
    m, n = sim._m_north, sim._m_east  # the simulator's own radii (per radian)
    lat0_s = math.degrees(sim._lat0)
    assert lat0_s == pytest.approx(lat0, abs=1e-9)
    dn, de = latlon_to_offset(lat0_s, math.degrees(sim._lon0), lat0_s + 0.01, math.degrees(sim._lon0) + 0.01,
                              sim.measurement().altitude_m)
    assert dn == pytest.approx(math.radians(0.01) * m, rel=1e-9)
    assert de == pytest.approx(math.radians(0.01) * n, rel=1e-9)


def test_bad_runway_names_are_refused():
    with pytest.raises(ValueError, match="runway.airport"):
        RunwaySection(airport="ES SP")
    with pytest.raises(ValueError, match="runway.runway_id"):
        RunwaySection(runway_id="37")


@pytest.mark.slow
def test_placing_the_flat_study_on_earth_changes_only_what_earth_rotation_changes():
    """No turbulence, 2 km final: the synthetic runway (0°/0°, heading 0) against the same
    flat geometry at ESSP (58.6° N, heading 90.9°). Along the runway the touchdown moves by
    less than 0.1 m; across it moves right in the northern hemisphere and left in the southern
    (Earth rotation, 2Ω sin φ V ≈ 0.012 m/s² on 95 m/s), by the same amount."""
    from dlc.study import runner
    from dlc.study.scenario import load_scenario

    sc = load_scenario("landing_quick")
    sc = sc.replace(turbulence=dataclasses.replace(sc.turbulence, level="none"))

    def fly(lat, lon, hdg):
        rw = dataclasses.replace(sc.runway, latitude_deg=lat, longitude_deg=lon, heading_deg=hdg)
        row = runner.run_one(sc.replace(runway=rw), "lq", 1, with_trace=False)
        assert row["status"] == "ok", row["reason"]
        return row

    a = fly(0.0, 0.0, 0.0)
    b = fly(DEFAULT_AIRFIELD.latitude_deg, DEFAULT_AIRFIELD.longitude_deg, DEFAULT_AIRFIELD.heading_deg)
    s = fly(-DEFAULT_AIRFIELD.latitude_deg, DEFAULT_AIRFIELD.longitude_deg, DEFAULT_AIRFIELD.heading_deg)
    assert abs(b["touchdown_along_m"] - a["touchdown_along_m"]) < 0.1
    assert abs(b["touchdown_theta_deg"] - a["touchdown_theta_deg"]) < 0.05
    right = b["touchdown_across_m"] - a["touchdown_across_m"]
    left = s["touchdown_across_m"] - a["touchdown_across_m"]
    assert 0.3 < right < 2.0 and -2.0 < left < -0.3
    assert right == pytest.approx(-left, abs=0.2)
