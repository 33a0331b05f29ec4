"""Atmospheric disturbances on the JSBSim model: turbulence, steady wind, gusts.

Everything is written through ``sim.write(prop, value)`` with the property
table of :mod:`dlc.properties` (SI in, JSBSim ft/s out). ``sim`` is anything
with that method (:class:`dlc.sim.Simulator`, or :class:`FDMWriter` around a
bare ``jsbsim.FGFDMExec``).

Turbulence levels (JSBSim ``atmosphere/turb-type`` = 3, Milspec / Dryden, MIL-F-8785C)
---------------------------------------------------------------------------------------
=============  ===================  =========  ===================================
level          wind at 20 ft        severity   source
=============  ===================  =========  ===================================
none           –                    0          turbulence off
very_light     7.5 kt (3.86 m/s)    1          project definition (see below)
light          15 kt (7.72 m/s)     3          MIL-F-8785C "light" (POE 10⁻²)
moderate       30 kt (15.4 m/s)     4          MIL-F-8785C "moderate" (POE 10⁻³)
=============  ===================  =========  ===================================

"very light" is not a MIL-F-8785C category. We take half the light wind speed
and the lowest probability-of-exceedance curve (index 1, POE 2·10⁻¹).
Why severity 1 and not 2: at the thesis' test point (600 m = 1969 ft ASL)
JSBSim's σ is almost entirely the severity curve (see quirk 3): by the
MIL-F-8785C table severity 1 gives σ ≈ 0.66 m/s and light (3) ≈ 2.08 m/s —
an intensity ratio of 3.1, a variance ratio of ≈ 10, which is what the
thesis' Table 5.4 shows between its very-light and light γ variances (LQ
0.0166 → 0.1866, ×11; MPC 0.0004 → 0.0037, ×9). Severity 2 (σ ≈ 1.08 m/s)
would give a variance ratio ≈ 3.7. Measured in JSBSim 1.3.3 (altitude held at
1969 ft, 235 s, seed 3; σ north/east/down m/s): very light 0.47/0.67/0.55,
severity-2 variant 0.79/1.11/0.91, light 1.54/2.17/1.77.

JSBSim quirks (checked on JSBSim 1.3.3, ``FGWinds``)
----------------------------------------------------
1. **Wind direction.** ``atmosphere/psiw-rad`` is the direction the wind blows
   *towards* (not the meteorological "from"). We write the steady wind as
   NED components (``atmosphere/wind-north-fps`` … ; a north component is a
   wind blowing towards north) from a meteorological "from" direction.
   ``wind-down-fps`` is positive downward, as the thesis' vertical wind.
2. **Turbulence axes follow the wind direction.** The Dryden u/v components
   are rotated by psiw into north/east: u lies along the mean wind. JSBSim
   only updates psiw when the *north* wind component is non-zero, so a pure
   east/west wind leaves the axes at the previous direction. We therefore
   nudge a zero north component to 1e-9 ft/s; and with no steady wind at all
   we write a 1e-9 ft/s headwind so that u lies along the runway (without
   it psiw stays 0: u along north). With a crosswind the u axis is across
   the runway — that is the model, not a bug.
3. **Altitude is above sea level.** The Milspec scale lengths and
   intensities are evaluated at the altitude *above sea level* (not above the
   ground): over a 50 m runway the "low-altitude" model sees 164 ft at
   touchdown. Below 1000 ft ASL σ_w = 0.1·W20 and **the severity has no
   effect**; between 1000 and 2000 ft it blends linearly into the
   severity table; above 2000 ft only the severity matters. 600 m (1969 ft)
   is 97 % in the severity regime.
4. **Seeds.** ``simulation/randomseed`` reseeds JSBSim's generator and
   ``atmosphere/randomseed`` gives the winds model its own generator; we write
   both with the run seed, after trim, before the first turbulent step.
   Same seed → identical turbulence; verified in ``tests/disturbances_test.py``.
5. The cosine-gust properties are write-only; the gust starts when
   ``atmosphere/cosine-gust/start`` is written 1 and runs ramp-up
   (1 − cos)/2, hold, ramp-down; frame 3 = local NED.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from dlc import properties as props

KT_TO_MPS = props.KTS_TO_MPS

#: named turbulence level → (wind speed at 20 ft [m/s], MIL-F-8785C severity index)
TURBULENCE_LEVELS: dict[str, tuple[float, int]] = {
    "none": (0.0, 0),
    "very_light": (7.5 * KT_TO_MPS, 1),
    "light": (15.0 * KT_TO_MPS, 3),
    "moderate": (30.0 * KT_TO_MPS, 4),
}

#: JSBSim ``atmosphere/turb-type`` value of the Milspec (Dryden) model
TURB_TYPE_MILSPEC = 3
#: what we write instead of an exact-zero north wind component [ft/s] (quirk 2)
_NUDGE_FPS = 1e-9


def turbulence_settings(level: str, windspeed_20ft_mps: float = 0.0, severity: int = 0) -> tuple[float, int]:
    """(wind speed at 20 ft [m/s], severity) for a level name.

    ``level`` is one of :data:`TURBULENCE_LEVELS` (a space is accepted for the
    underscore: "very light") or ``"custom"`` (then the other two arguments
    are used: windspeed 0 … 40 m/s, severity 0 … 7).
    """
    key = str(level).replace(" ", "_")
    if key == "custom":
        if not (0.0 <= windspeed_20ft_mps <= 40.0):
            raise ValueError(f"turbulence.windspeed_20ft_mps = {windspeed_20ft_mps} out of range; allowed 0 … 40")
        if not (isinstance(severity, int) and 0 <= severity <= 7):
            raise ValueError(f"turbulence.severity = {severity!r} out of range; allowed integers 0 … 7")
        return float(windspeed_20ft_mps), int(severity)
    if key not in TURBULENCE_LEVELS:
        raise ValueError(f"turbulence.level = {level!r}; choices: {', '.join(TURBULENCE_LEVELS)}, custom")
    return TURBULENCE_LEVELS[key]


def wind_ned_mps(speed_mps: float = 0.0, from_deg: float = 0.0, crosswind_mps: float = 0.0,
                 runway_heading_deg: float = 0.0, vertical_mps: float = 0.0) -> tuple[float, float, float]:
    """Steady wind as NED velocity components [m/s] (the air moves towards +N, +E, +D).

    Parameters
    ----------
    speed_mps, from_deg : horizontal wind and the direction it blows FROM (true, meteorological)
    crosswind_mps : extra crosswind relative to the runway, positive = from the right
        of the approach (from runway heading + 90°)
    runway_heading_deg : runway heading, true [deg]
    vertical_mps : vertical wind, positive DOWNWARD (thesis convention)
    """
    fr = math.radians(from_deg)
    n = -speed_mps * math.cos(fr)
    e = -speed_mps * math.sin(fr)
    cr = math.radians(runway_heading_deg + 90.0)
    n -= crosswind_mps * math.cos(cr)
    e -= crosswind_mps * math.sin(cr)
    return n, e, float(vertical_mps)


def set_seed(sim, seed: int) -> None:
    """Seed JSBSim's random generators (turbulence) with ``seed`` (0 … 2**31−1)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= 2**31 - 1:
        raise ValueError(f"seed must be an integer 0 … 2147483647, got {seed!r}")
    sim.write(props.RANDOM_SEED, seed)
    sim.write(props.ATMOS_RANDOM_SEED, seed)


def set_turbulence(sim, windspeed_20ft_mps: float, severity: int) -> None:
    """Switch the Milspec (Dryden) model on with the given parameters (severity 0 = off)."""
    sim.write(props.TURB_TYPE, TURB_TYPE_MILSPEC if severity > 0 else 0)
    sim.write(props.TURB_WIND20_FPS, windspeed_20ft_mps / props.FT_TO_M)
    sim.write(props.TURB_SEVERITY, int(severity))


def set_wind(sim, north_mps: float, east_mps: float, down_mps: float, axis_heading_deg: float = 0.0) -> None:
    """Write the steady wind (NED, m/s), working around quirk 2.

    ``axis_heading_deg``: with no horizontal wind, a 1e-9 ft/s headwind along
    this heading is written so that the turbulence u axis lies along it.
    """
    n_fps = north_mps / props.FT_TO_M
    e_fps = east_mps / props.FT_TO_M
    if n_fps == 0.0 and e_fps == 0.0:
        h = math.radians(axis_heading_deg)
        n_fps, e_fps = -_NUDGE_FPS * math.cos(h), -_NUDGE_FPS * math.sin(h)
    if n_fps == 0.0:
        n_fps = _NUDGE_FPS
    sim.write(props.WIND_NORTH_FPS, n_fps)
    sim.write(props.WIND_EAST_FPS, e_fps)
    sim.write(props.WIND_DOWN_FPS, down_mps / props.FT_TO_M)


def gust_direction(axis: str, runway_heading_deg: float = 0.0) -> tuple[float, float, float]:
    """Unit NED vector of a gust axis: north, east, down, along (runway heading,
    i.e. a tailwind on the approach), across (to the right of the approach)."""
    h = math.radians(runway_heading_deg)
    table = {
        "north": (1.0, 0.0, 0.0),
        "east": (0.0, 1.0, 0.0),
        "down": (0.0, 0.0, 1.0),
        "along": (math.cos(h), math.sin(h), 0.0),
        "across": (-math.sin(h), math.cos(h), 0.0),
    }
    if axis not in table:
        raise ValueError(f"gust.axis = {axis!r}; choices: {', '.join(table)}")
    return table[axis]


def start_cosine_gust(sim, amplitude_mps: float, direction_ned, ramp_s: float, hold_s: float) -> None:
    """Start a 1 − cos gust now (JSBSim cosine gust, local NED frame)."""
    if not (ramp_s > 0 and hold_s >= 0):
        raise ValueError(f"gust ramp_s must be > 0 and hold_s ≥ 0, got {ramp_s}, {hold_s}")
    n, e, d = direction_ned
    sim.write(props.GUST_FRAME, 3)
    sim.write(props.GUST_X_FPS, n)
    sim.write(props.GUST_Y_FPS, e)
    sim.write(props.GUST_Z_FPS, d)
    sim.write(props.GUST_STARTUP_S, ramp_s)
    sim.write(props.GUST_STEADY_S, hold_s)
    sim.write(props.GUST_END_S, ramp_s)
    sim.write(props.GUST_MAG_FPS, amplitude_mps / props.FT_TO_M)
    sim.write(props.GUST_START, 1)


@dataclass
class DisturbanceSchedule:
    """The disturbances of one scenario, applied over a run.

    Call :meth:`start` once after trim (seeds, turbulence, the steady wind if
    it is present from t = 0), then :meth:`update` each step with the
    simulation time; it switches the wind step on at ``step_time_s`` and
    starts the gust at ``gust_start_s``.

    Attributes
    ----------
    turbulence : (wind at 20 ft [m/s], severity)
    wind_ned_mps : steady wind once on (NED, m/s)
    step_time_s : when the steady wind switches on (0 = from the start) [s]
    runway_heading_deg : for the turbulence axes with no wind, and gust axes
    gust_amplitude_mps, gust_direction, gust_start_s, gust_ramp_s, gust_hold_s : 1 − cos gust
    """

    turbulence: tuple[float, int] = (0.0, 0)
    wind_ned_mps: tuple[float, float, float] = (0.0, 0.0, 0.0)
    step_time_s: float = 0.0
    runway_heading_deg: float = 0.0
    gust_amplitude_mps: float = 0.0
    gust_direction: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gust_start_s: float = 0.0
    gust_ramp_s: float = 1.0
    gust_hold_s: float = 0.0

    def __post_init__(self):
        self.wind_on = False
        self.gust_started = False
        self.t0_s = None

    @classmethod
    def from_scenario(cls, scenario) -> "DisturbanceSchedule":
        t, w, g = scenario.turbulence, scenario.wind, scenario.gust
        hdg = scenario.runway.heading_deg
        has_gust = g.axis != "none" and g.amplitude_mps != 0.0
        return cls(
            turbulence=turbulence_settings(t.level, t.windspeed_20ft_mps, t.severity),
            wind_ned_mps=wind_ned_mps(w.speed_mps, w.from_deg, w.crosswind_mps, hdg, w.vertical_mps),
            step_time_s=w.step_time_s,
            runway_heading_deg=hdg,
            gust_amplitude_mps=g.amplitude_mps if has_gust else 0.0,
            gust_direction=gust_direction(g.axis, hdg) if has_gust else (0.0, 0.0, 0.0),
            gust_start_s=g.start_s,
            gust_ramp_s=g.ramp_s,
            gust_hold_s=g.hold_s,
        )

    def start(self, sim, seed: int, t_s: float = 0.0) -> None:
        """Seeds, turbulence and the initial wind. ``t_s`` = simulation time now
        (schedule times are relative to it)."""
        self.t0_s = float(t_s)
        set_seed(sim, seed)
        set_turbulence(sim, *self.turbulence)
        self.wind_on = self.step_time_s <= 0.0
        set_wind(sim, *(self.wind_ned_mps if self.wind_on else (0.0, 0.0, 0.0)), axis_heading_deg=self.runway_heading_deg)
        self.gust_started = self.gust_amplitude_mps == 0.0
        self.update(sim, t_s)

    def update(self, sim, t_s: float) -> None:
        """Apply the timed events due at simulation time ``t_s``."""
        if self.t0_s is None:
            raise RuntimeError("DisturbanceSchedule.update before start")
        t = t_s - self.t0_s
        if not self.wind_on and t >= self.step_time_s:
            set_wind(sim, *self.wind_ned_mps, axis_heading_deg=self.runway_heading_deg)
            self.wind_on = True
        if not self.gust_started and t >= self.gust_start_s:
            start_cosine_gust(sim, self.gust_amplitude_mps, self.gust_direction, self.gust_ramp_s, self.gust_hold_s)
            self.gust_started = True

    def describe(self) -> str:
        w20, sev = self.turbulence
        n, e, d = self.wind_ned_mps
        spd = math.hypot(n, e)
        frm = (math.degrees(math.atan2(-e, -n)) % 360.0) if spd > 0 else 0.0
        s = f"turbulence: W20 {w20:.2f} m/s, severity {sev}; steady wind {spd:.2f} m/s from {frm:.0f}°, vertical {d:+.2f} m/s (down +)"
        if self.step_time_s > 0:
            s += f", switched on at t = {self.step_time_s:.1f} s"
        if self.gust_amplitude_mps:
            s += f"; 1−cos gust {self.gust_amplitude_mps:+.1f} m/s at t = {self.gust_start_s:.1f} s"
        return s


class FDMWriter:
    """Minimal ``sim.write``/``sim.read`` adapter around a bare ``jsbsim.FGFDMExec`` (tests, tools)."""

    def __init__(self, fdm):
        self.fdm = fdm

    def write(self, prop, value) -> None:
        self.fdm[prop.name] = value

    def read(self, prop):
        return self.fdm[prop.name]
