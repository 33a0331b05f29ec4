"""Landing geometry: runway, aim point, glide path, and the start point.

Frames
------
The simulator's ``north_m`` / ``east_m`` are measured from the *initial*
position of the aircraft (flat earth). The runway is placed relative to that
start point: the aircraft starts ``start_distance_m`` before the aim point,
on the extended centreline (plus ``start_offset_m`` to the right), flying the
runway heading. Runway coordinates:

* ``along_m`` : distance past the aim point along the runway heading [m]
  (negative before the aim point, i.e. short);
* ``across_m`` : distance right of the centreline looking along the runway
  heading [m];
* height above the runway = altitude above mean sea level − runway elevation.

Where on Earth
--------------
The runway carries the geodetic (WGS-84) latitude/longitude of its landing
threshold (``latitude_deg``, ``longitude_deg``). The start point's
latitude/longitude (:meth:`RunwayGeometry.start_latlon`, JSBSim's
``ic/lat-geod-deg`` / ``ic/long-gc-deg``) is solved so that the simulator's
flat frame (:mod:`dlc.geo`, the linear map about the start point) puts the
threshold exactly at the surveyed point, with the frame's radii taken at the
threshold's latitude (:attr:`RunwayGeometry.frame_latitude_deg`); the runway, the aim point and every
scored touchdown then sit where FlightGear's scenery has them (within a metre
over the runway, ``tests/geo_test.py``). Latitude 0 with longitude 0 is the
synthetic runway of the measured study tables: the start is then at 0°/0°
(as before the runway had a location).

Start distance
--------------
``start_distance_m = 0`` in the scenario means "computed": the distance that
puts a glide path of ``glide_slope_deg`` from the start altitude through the
aim point on the runway surface::

    d0 = (h0 − h_rwy) / tan(γ_gs)

(600 m start, 50 m elevation, 3° → 10 495 m). The thesis' set-up ("roughly
4 km" out at 600 m, §5.2.2) is not a 3° path (550 m at 4 km is 7.8°); it is
available as ``start_distance_m = 4000`` — the pilot then first has to
capture the 3° path from far above it (see :mod:`dlc.study.pilot_model`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Airfield:
    """A real runway's landing threshold (the default of a scenario's ``[runway]``).

    Attributes
    ----------
    airport, runway_id : ICAO code and runway designator
    latitude_deg, longitude_deg : WGS-84 position of the threshold [deg]
    elevation_m : threshold elevation above mean sea level [m]
    heading_deg : true bearing of the runway [deg]
    length_m, width_m : runway dimensions [m]
    source : where the values come from (and how exact they are)
    """

    airport: str
    runway_id: str
    latitude_deg: float
    longitude_deg: float
    elevation_m: float
    heading_deg: float
    length_m: float
    width_m: float
    source: str


#: Norrköping/Kungsängen (ESSP) runway 09, from FlightGear's airport database (fgdata 2020.3.16,
#: ``Airports/apt.dat.gz``, X-Plane apt.dat 1000, GPL; docs/flightgear.md): threshold 09 of the
#: runway line ``100`` (58.58611400 N, 016.23169200 E, no displaced threshold), true heading = the
#: WGS-84 geodesic azimuth from threshold 09 to threshold 27 (58.58581400 N, 016.26955800 E),
#: length = that geodesic distance, width 45.11 m, elevation = the airport's 32 ft (line ``1``;
#: apt.dat gives no threshold elevation).
DEFAULT_AIRFIELD = Airfield(
    airport="ESSP", runway_id="09", latitude_deg=58.586114, longitude_deg=16.231692, elevation_m=32 * 0.3048,
    heading_deg=90.853, length_m=2202.7, width_m=45.11,
    source="FlightGear fgdata 2020.3.16 Airports/apt.dat.gz (X-Plane apt.dat 1000, data cycle 2013.10, GPL): "
           "ESSP runway 09/27 thresholds 58.58611400 016.23169200 / 58.58581400 016.26955800, width 45.11 m, "
           "airport elevation 32 ft; heading and length the WGS-84 geodesic between the thresholds",
)


@dataclass(frozen=True)
class RunwayGeometry:
    """Runway and approach geometry (all derived values are computed once).

    Attributes
    ----------
    elevation_m : runway elevation above mean sea level [m]
    heading_deg : runway heading, true [deg] (the approach direction)
    length_m, width_m : runway dimensions [m]
    threshold_to_aim_m : aim point distance past the threshold [m]
    glide_slope_deg : glide path angle [deg], positive (descending path)
    start_distance_m : start distance before the aim point, along the runway axis [m]
    start_offset_m : start offset right of the centreline [m]
    start_altitude_m : start altitude above mean sea level [m]
    latitude_deg, longitude_deg : geodetic latitude / longitude of the threshold [deg]
        (both 0: synthetic runway, start at 0°/0°)
    airport, runway_id : ICAO code and runway designator (FlightGear's ``--airport``/``--runway``)
    """

    elevation_m: float
    heading_deg: float
    length_m: float
    width_m: float
    threshold_to_aim_m: float
    glide_slope_deg: float
    start_distance_m: float
    start_offset_m: float
    start_altitude_m: float
    latitude_deg: float = 0.0
    longitude_deg: float = 0.0
    airport: str = ""
    runway_id: str = ""

    @classmethod
    def from_scenario(cls, scenario) -> "RunwayGeometry":
        """Build from a :class:`dlc.study.scenario.Scenario` (runway + initial sections).

        Raises
        ------
        ValueError
            If the start altitude is not above the runway.
        """
        rw, ic = scenario.runway, scenario.initial
        h = ic.altitude_m - rw.elevation_m
        if h <= 0:
            raise ValueError(
                f"initial.altitude_m = {ic.altitude_m} must be above runway.elevation_m = {rw.elevation_m}"
            )
        d0 = rw.start_distance_m
        if d0 == 0.0:
            d0 = h / math.tan(math.radians(rw.glide_slope_deg))
        return cls(
            elevation_m=rw.elevation_m,
            heading_deg=rw.heading_deg % 360.0,
            length_m=rw.length_m,
            width_m=rw.width_m,
            threshold_to_aim_m=rw.aim_point_m,
            glide_slope_deg=rw.glide_slope_deg,
            start_distance_m=d0,
            start_offset_m=rw.start_offset_m,
            start_altitude_m=ic.altitude_m,
            latitude_deg=rw.latitude_deg,
            longitude_deg=rw.longitude_deg,
            airport=rw.airport,
            runway_id=rw.runway_id,
        )

    # ------------------------------------------------------------------ frames
    def to_runway(self, north_m, east_m):
        """Start-relative (north, east) [m] → (along past the aim point, across right) [m].

        Works on floats or NumPy arrays.
        """
        psi = math.radians(self.heading_deg)
        c, s = math.cos(psi), math.sin(psi)
        n = np.asarray(north_m, dtype=float)
        e = np.asarray(east_m, dtype=float)
        along = n * c + e * s - self.start_distance_m
        across = -n * s + e * c + self.start_offset_m
        if along.ndim == 0:
            return float(along), float(across)
        return along, across

    def to_north_east(self, along_m, across_m):
        """(along past the aim point, across right) [m] → start-relative (north, east) [m] (inverse of :meth:`to_runway`)."""
        psi = math.radians(self.heading_deg)
        c, s = math.cos(psi), math.sin(psi)
        a = np.asarray(along_m, dtype=float) + self.start_distance_m
        x = np.asarray(across_m, dtype=float) - self.start_offset_m
        n = a * c - x * s
        e = a * s + x * c
        if n.ndim == 0:
            return float(n), float(e)
        return n, e

    @property
    def located(self) -> bool:
        """True when the runway has a place on Earth (not the synthetic 0°/0°)."""
        return not (self.latitude_deg == 0.0 and self.longitude_deg == 0.0)

    def start_latlon(self) -> tuple[float, float]:
        """Latitude, longitude [deg] of the start point: the flat frame about it puts the
        threshold at (``latitude_deg``, ``longitude_deg``); (0, 0) for the synthetic runway."""
        if not self.located:
            return 0.0, 0.0
        from dlc.geo import origin_for

        n, e = self.to_north_east(self.threshold_along_m, 0.0)
        return origin_for(self.latitude_deg, self.longitude_deg, n, e, self.start_altitude_m, self.frame_latitude_deg)

    @property
    def frame_latitude_deg(self) -> float | None:
        """The latitude the simulator's flat-frame radii are taken at
        (:attr:`dlc.sim.Simulator.frame_latitude_deg`): the threshold's; None for the synthetic runway."""
        return self.latitude_deg if self.located else None

    def to_latlon(self, along_m: float, across_m: float = 0.0) -> tuple[float, float]:
        """Latitude, longitude [deg] of a runway-frame point, through the simulator's flat frame."""
        from dlc.geo import offset_to_latlon

        lat0, lon0 = self.start_latlon()
        n, e = self.to_north_east(along_m, across_m)
        return offset_to_latlon(lat0, lon0, n, e, self.start_altitude_m, self.frame_latitude_deg)

    def path_height_m(self, along_m):
        """Height of the glide path above the runway at ``along_m`` [m] (negative past the aim point)."""
        return -np.asarray(along_m, dtype=float) * math.tan(math.radians(self.glide_slope_deg))

    def height_m(self, altitude_m):
        """Height above the runway [m] from the altitude above mean sea level [m]."""
        return np.asarray(altitude_m, dtype=float) - self.elevation_m

    @property
    def threshold_along_m(self) -> float:
        """The threshold in ``along`` coordinates [m] (−aim-point distance)."""
        return -self.threshold_to_aim_m

    @property
    def path_start_height_m(self) -> float:
        """Glide-path height at the start point [m]."""
        return float(self.path_height_m(-self.start_distance_m))

    def runway_outline(self) -> tuple[np.ndarray, np.ndarray]:
        """Closed outline (along, across) [m] of the runway rectangle, for plots."""
        a0 = self.threshold_along_m
        a1 = a0 + self.length_m
        w = self.width_m / 2.0
        return np.array([a0, a1, a1, a0, a0]), np.array([-w, -w, w, w, -w])

    def describe(self) -> str:
        """One paragraph stating the geometry (printed with every study)."""
        where = ""
        if self.located:
            name = " ".join(x for x in (self.airport, self.runway_id) if x)
            where = (f"{name + ' ' if name else ''}threshold {self.latitude_deg:.5f}° N, "
                     f"{self.longitude_deg:.5f}° E; ")
        return (
            f"runway: {where}elevation {self.elevation_m:.1f} m, heading {self.heading_deg:.1f}° true, "
            f"{self.length_m:.0f} m × {self.width_m:.0f} m; aim point {self.threshold_to_aim_m:.0f} m past "
            f"the threshold; glide path {self.glide_slope_deg:.2f}° through the aim point; start "
            f"{self.start_distance_m:.0f} m before the aim point, {self.start_offset_m:+.0f} m right of the "
            f"centreline, at {self.start_altitude_m:.0f} m pressure altitude "
            f"({self.start_altitude_m - self.elevation_m:.0f} m above the runway; the glide path there is "
            f"{self.path_start_height_m:.0f} m above the runway)"
        )

    def as_dict(self) -> dict:
        """Plain-data form (JSON)."""
        return {
            "elevation_m": self.elevation_m,
            "heading_deg": self.heading_deg,
            "length_m": self.length_m,
            "width_m": self.width_m,
            "threshold_to_aim_m": self.threshold_to_aim_m,
            "glide_slope_deg": self.glide_slope_deg,
            "start_distance_m": self.start_distance_m,
            "start_offset_m": self.start_offset_m,
            "start_altitude_m": self.start_altitude_m,
            "latitude_deg": self.latitude_deg,
            "longitude_deg": self.longitude_deg,
            "airport": self.airport,
            "runway_id": self.runway_id,
        }
