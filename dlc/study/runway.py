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
        return (
            f"runway: elevation {self.elevation_m:.1f} m, heading {self.heading_deg:.1f}° true, "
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
        }
