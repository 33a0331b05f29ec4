"""Scenario files: TOML (``tomllib``) → documented, validated, frozen dataclasses.

A scenario file has these tables (every key optional unless said so; the
defaults are the dataclass defaults below)::

    [scenario]      name, kind ("landing" | "steady" | "wind_step"), description,
                    duration_s, laws, seeds
    [initial]       altitude_m, speed_mps, gamma_deg, mass_case, gear_down
    [runway]        airport, runway_id, latitude_deg, longitude_deg, elevation_m,
                    heading_deg, length_m, width_m, aim_point_m, glide_slope_deg,
                    start_distance_m, start_offset_m
    [turbulence]    level, windspeed_20ft_mps, severity
    [wind]          speed_mps, from_deg, crosswind_mps, vertical_mps, step_time_s
    [gust]          amplitude_mps, axis, start_s, ramp_s, hold_s
    [pilot]         any field of :class:`dlc.study.pilot_model.PilotConfig`
    [measure]       start_s (start of the γ statistics window, steady/wind_step)
    [aircraft]      cg_shift_mac_pct, cm_scale, cm_alpha_scale, actuator_tau_scale
                    (the flown aircraft perturbed; :mod:`dlc.study.perturb`)
    [design]        model ("flown" | "nominal"), altitude_m, speed_mps, gamma_deg,
                    gear_down (where a "nominal" design is made: the unperturbed aircraft)
    [[faults]]      surface, kind, time_s, angle_deg, rate_factor, direction
                    (one table per surface fault, :class:`dlc.faults.Fault`)

Unknown tables or keys and out-of-range values raise :class:`ValueError`
naming the key path (``runway.width_m``) and the allowed range or choices.

A run is a pure function of (scenario, law, seed); :func:`scenario_hash`
identifies the scenario content (not its file name) for resumable studies.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dlc.io import check_slug
from dlc.laws.registry import law_names
from dlc.study.pilot_model import PilotConfig
from dlc.study.runway import DEFAULT_AIRFIELD as _AF

#: lowest start height above the runway [m] (gear height + margin)
MIN_HEIGHT_ABOVE_RUNWAY_M = 10.0
_PREFIXES = ("scenario", "initial", "runway", "turbulence", "wind", "gust", "pilot", "measure", "aircraft", "design",
             "faults", "[")

#: law names a scenario may list (every law set of dlc.laws.registry)
KNOWN_LAWS = tuple(law_names())
#: scenario kinds: a landing approach, steady flight in turbulence (Table 5.4),
#: a steady-wind step (figs. 5.4/5.5)
KINDS = ("landing", "steady", "wind_step")
TURBULENCE_LEVELS = ("none", "very_light", "light", "moderate", "custom")
GUST_AXES = ("none", "north", "east", "down", "along", "across")


def _rng(lo: float, hi: float) -> dict:
    return {"range": (lo, hi)}


def _choices(*c: str) -> dict:
    return {"choices": c}


@dataclass(frozen=True)
class InitialSection:
    """Initial (trimmed) flight condition.

    Attributes
    ----------
    altitude_m : pressure altitude at the start [m], 10 … 12000 (thesis 600 m)
    speed_mps : true airspeed [m/s], 60 … 300 (thesis 95 m/s)
    gamma_deg : trimmed flight-path angle [deg], −10 … 10 (approach −3°)
    mass_case : "full" | "nominal" | "light"
    gear_down : gear extended (True for landings)
    """

    altitude_m: float = field(default=600.0, metadata=_rng(10.0, 12000.0))
    speed_mps: float = field(default=95.0, metadata=_rng(60.0, 300.0))
    gamma_deg: float = field(default=-3.0, metadata=_rng(-10.0, 10.0))
    mass_case: str = field(default="nominal", metadata=_choices("full", "nominal", "light"))
    gear_down: bool = True


@dataclass(frozen=True)
class RunwaySection:
    """Runway geometry (see :mod:`dlc.study.runway`) and where the runway is on Earth.

    The defaults are a real runway, Norrköping/Kungsängen (ESSP) runway 09
    (:data:`dlc.study.runway.DEFAULT_AIRFIELD`, values and source in
    ``docs/flightgear.md``): the threshold's latitude/longitude put JSBSim (and so
    FlightGear's scenery) at the runway the study scores on. The study's frame
    stays the flat-earth north/east of the start point.

    Attributes
    ----------
    airport : ICAO code of the airfield ("" = none), 0 or 3 … 4 letters/digits
        (for FlightGear's ``--airport``; does not affect the physics)
    runway_id : runway designator ("" = none), e.g. "09", "29R" (FlightGear's ``--runway``)
    latitude_deg : geodetic (WGS-84) latitude of the landing threshold [deg], −80 … 80
        (0 with longitude 0: the synthetic runway of the measured study tables)
    longitude_deg : longitude of the landing threshold [deg], −180 … 180
    elevation_m : runway (threshold) elevation above mean sea level [m], 0 … 3000
    heading_deg : runway (approach) heading, true [deg], 0 … 360
    length_m : runway length [m], 100 … 5000 (the synthetic study runway: 2000 m)
    width_m : runway width [m], 5 … 100 (the synthetic study runway: 30 m; Gripen road strips ≈ 17 m)
    aim_point_m : touchdown aim point past the threshold [m], 0 … 2000
    glide_slope_deg : glide path angle [deg], 0.5 … 10 (3°)
    start_distance_m : start distance before the aim point [m]; 0 = computed so
        that the glide path from the start altitude passes through the aim point
        (eq. (h0 − elev) / tan γ); 0 or 500 … 50000
    start_offset_m : initial lateral offset from the centreline [m], −500 … 500
        (positive right of the centreline looking along the runway heading)
    """

    airport: str = _AF.airport
    runway_id: str = _AF.runway_id
    latitude_deg: float = field(default=_AF.latitude_deg, metadata=_rng(-80.0, 80.0))
    longitude_deg: float = field(default=_AF.longitude_deg, metadata=_rng(-180.0, 180.0))
    elevation_m: float = field(default=_AF.elevation_m, metadata=_rng(0.0, 3000.0))
    heading_deg: float = field(default=_AF.heading_deg, metadata=_rng(0.0, 360.0))
    length_m: float = field(default=_AF.length_m, metadata=_rng(100.0, 5000.0))
    width_m: float = field(default=_AF.width_m, metadata=_rng(5.0, 100.0))
    aim_point_m: float = field(default=300.0, metadata=_rng(0.0, 2000.0))
    glide_slope_deg: float = field(default=3.0, metadata=_rng(0.5, 10.0))
    start_distance_m: float = field(default=0.0, metadata=_rng(0.0, 50000.0))
    start_offset_m: float = field(default=0.0, metadata=_rng(-500.0, 500.0))

    def __post_init__(self) -> None:
        if self.airport and not (3 <= len(self.airport) <= 4 and self.airport.isascii() and self.airport.isalnum()):
            raise ValueError(f"runway.airport = {self.airport!r}: expected \"\" or an ICAO code of 3 … 4 letters/digits")
        if self.runway_id and not re.fullmatch(r"(0[1-9]|[12][0-9]|3[0-6])[LCR]?", self.runway_id):
            raise ValueError(f"runway.runway_id = {self.runway_id!r}: expected \"\" or 01 … 36 with an optional L, C or R")
        if 0.0 < self.start_distance_m < 500.0:
            raise ValueError(f"runway.start_distance_m = {self.start_distance_m}: allowed 0 (computed) or 500 … 50000")


@dataclass(frozen=True)
class TurbulenceSection:
    """Milspec (Dryden) turbulence; see :mod:`dlc.study.disturbances` for the levels.

    Attributes
    ----------
    level : "none" | "very_light" | "light" | "moderate" | "custom"
    windspeed_20ft_mps : wind speed at 20 ft [m/s], 0 … 40 (only for level "custom")
    severity : probability-of-exceedance index 0 … 7 (only for level "custom")
    """

    level: str = field(default="none", metadata=_choices(*TURBULENCE_LEVELS))
    windspeed_20ft_mps: float = field(default=0.0, metadata=_rng(0.0, 40.0))
    severity: int = field(default=0, metadata=_rng(0, 7))

    def __post_init__(self) -> None:
        if self.level != "custom" and (self.windspeed_20ft_mps != 0.0 or self.severity != 0):
            raise ValueError(
                f"turbulence: windspeed_20ft_mps/severity are only allowed with level = \"custom\" "
                f"(level {self.level!r} defines its own; see dlc.study.disturbances.TURBULENCE_LEVELS)"
            )


@dataclass(frozen=True)
class WindSection:
    """Steady wind.

    Attributes
    ----------
    speed_mps : horizontal wind speed [m/s], 0 … 40
    from_deg : direction the wind blows FROM, true [deg], 0 … 360 (meteorological)
    crosswind_mps : crosswind relative to the runway heading [m/s], −30 … 30,
        positive = from the right; added to (speed_mps, from_deg)
    vertical_mps : vertical wind [m/s], −10 … 10, positive DOWNWARD (thesis)
    step_time_s : time at which the steady wind is switched on (a step) [s],
        0 … 3600; 0 = present from the start
    """

    speed_mps: float = field(default=0.0, metadata=_rng(0.0, 40.0))
    from_deg: float = field(default=0.0, metadata=_rng(0.0, 360.0))
    crosswind_mps: float = field(default=0.0, metadata=_rng(-30.0, 30.0))
    vertical_mps: float = field(default=0.0, metadata=_rng(-10.0, 10.0))
    step_time_s: float = field(default=0.0, metadata=_rng(0.0, 3600.0))


@dataclass(frozen=True)
class GustSection:
    """A 1 − cos gust: ramp up over ``ramp_s``, hold, ramp down over ``ramp_s``.

    Attributes
    ----------
    amplitude_mps : peak gust speed [m/s], −30 … 30
    axis : "none" | "north" | "east" | "down" | "along" | "across" (runway axes,
        "across" positive to the right)
    start_s : gust start time [s], 0 … 3600
    ramp_s : duration of each 1 − cos ramp [s], 0.1 … 60
    hold_s : duration at the peak [s], 0 … 600
    """

    amplitude_mps: float = field(default=0.0, metadata=_rng(-30.0, 30.0))
    axis: str = field(default="none", metadata=_choices(*GUST_AXES))
    start_s: float = field(default=0.0, metadata=_rng(0.0, 3600.0))
    ramp_s: float = field(default=1.0, metadata=_rng(0.1, 60.0))
    hold_s: float = field(default=0.0, metadata=_rng(0.0, 600.0))


@dataclass(frozen=True)
class MeasureSection:
    """Statistics window for the steady / wind-step scenarios.

    Attributes
    ----------
    start_s : start of the window for γ mean and variance [s], 0 … 3600
    """

    start_s: float = field(default=5.0, metadata=_rng(0.0, 3600.0))


@dataclass(frozen=True)
class AircraftSection:
    """The flown aircraft, perturbed (robustness; :mod:`dlc.study.perturb`). Defaults: the aerodata.

    Attributes
    ----------
    cg_shift_mac_pct : c.g. shift aft of the nominal [% MAC], −5 … 5 (moves the aerodynamic
        reference point forward by as much: the aerodynamic moments about the c.g. change)
    cm_scale : factor on the ADMIRE pitching-moment coefficient, 0.5 … 1.5
    cm_alpha_scale : factor on the pitch stiffness Cm_α (about the c.g., approach point), 0.5 … 1.5
    actuator_tau_scale : factor on the actuator time constant (0.05 s) of every surface, 0.5 … 4
    surface_test_signal : the active built-in test of the pitch/roll actuators while DLC flies
        (docs/faults.md §2b; ``dlc.surface_stage.SurfaceStage(test_signal=True)``); on by default, ``false`` switches it off
    """

    cg_shift_mac_pct: float = field(default=0.0, metadata=_rng(-5.0, 5.0))
    cm_scale: float = field(default=1.0, metadata=_rng(0.5, 1.5))
    cm_alpha_scale: float = field(default=1.0, metadata=_rng(0.5, 1.5))
    actuator_tau_scale: float = field(default=1.0, metadata=_rng(0.5, 4.0))
    surface_test_signal: bool = True


@dataclass(frozen=True)
class DesignSection:
    """Where the laws are designed.

    Attributes
    ----------
    model : "flown" (linearise the flown aircraft at the flown trim: today's default) or
        "nominal" (the unperturbed aircraft trimmed at the condition below, nominal mass:
        the laws keep their nominal design while the flown aircraft differs)
    altitude_m, speed_mps, gamma_deg, gear_down : the nominal design condition ("nominal" only)
    """

    model: str = field(default="flown", metadata=_choices("flown", "nominal"))
    altitude_m: float = field(default=600.0, metadata=_rng(10.0, 12000.0))
    speed_mps: float = field(default=95.0, metadata=_rng(60.0, 300.0))
    gamma_deg: float = field(default=-3.0, metadata=_rng(-10.0, 10.0))
    gear_down: bool = True


@dataclass(frozen=True)
class Scenario:
    """One scenario file.

    Attributes
    ----------
    name : identifier (file stem by default)
    kind : "landing" | "steady" | "wind_step"
    description : free text
    duration_s : maximum simulated time [s], 1 … 3600 (landings stop at touchdown)
    laws : laws to fly, subset of ("lq", "mpc", "conventional")
    seeds : seeds (turbulence and pilot remnant), each 0 … 2**31−1
    initial, runway, turbulence, wind, gust, pilot, measure : the sections
    sensors : the :class:`dlc.sensors.SensorConfig` of the ``[sensors]`` table
        (:func:`dlc.sensors.sensor_config_from_table`: a set plus overrides and
        failures; default ``typical``)
    """

    name: str = "scenario"
    kind: str = field(default="landing", metadata=_choices(*KINDS))
    description: str = ""
    duration_s: float = field(default=200.0, metadata=_rng(1.0, 3600.0))
    laws: tuple[str, ...] = KNOWN_LAWS
    seeds: tuple[int, ...] = (1,)
    initial: InitialSection = InitialSection()
    runway: RunwaySection = RunwaySection()
    turbulence: TurbulenceSection = TurbulenceSection()
    wind: WindSection = WindSection()
    gust: GustSection = GustSection()
    pilot: PilotConfig = PilotConfig()
    measure: MeasureSection = MeasureSection()
    # [sensors] (issue 14): the sensor set the laws fly on; default typical
    sensors: Any = field(default_factory=lambda: _sensor_config_from_table(None))
    aircraft: AircraftSection = AircraftSection()
    design: DesignSection = DesignSection()
    faults: tuple = ()

    def __post_init__(self) -> None:
        if not self.laws:
            raise ValueError("scenario.laws: must list at least one of " + ", ".join(KNOWN_LAWS))
        for law in self.laws:
            if law not in KNOWN_LAWS:
                raise ValueError(f"scenario.laws: unknown law {law!r}; allowed {', '.join(KNOWN_LAWS)}")
        if not self.seeds:
            raise ValueError("scenario.seeds: must list at least one seed")
        for s in self.seeds:
            if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s <= 2**31 - 1:
                raise ValueError(
                    f"scenario.seeds: seed {_short(s)} out of range; allowed integers 0 … 2147483647"
                )
        check_slug(self.name, "scenario.name")
        from dlc.faults import Fault, FaultInjector

        for f in self.faults:
            if not isinstance(f, Fault):
                raise ValueError(f"scenario.faults: expected dlc.faults.Fault records, got {_short(f)}")
        FaultInjector(self.faults)  # one fault per surface
        self._check_cross_fields()

    def _check_cross_fields(self) -> None:
        """Checks between sections (each message names both keys)."""
        ic, rw, T = self.initial, self.runway, self.duration_s
        h = ic.altitude_m - rw.elevation_m
        if h < MIN_HEIGHT_ABOVE_RUNWAY_M:
            raise ValueError(
                f"initial.altitude_m = {ic.altitude_m} m is {h:.1f} m above runway.elevation_m = "
                f"{rw.elevation_m} m; the start must be at least {MIN_HEIGHT_ABOVE_RUNWAY_M:g} m above the runway"
            )
        if rw.aim_point_m >= rw.length_m:
            raise ValueError(
                f"runway.aim_point_m = {rw.aim_point_m} m must lie on the runway "
                f"(below runway.length_m = {rw.length_m} m)"
            )
        if self.kind == "landing":
            if not ic.gear_down:
                raise ValueError("initial.gear_down = false: a landing needs the gear down (kind = \"landing\")")
            if rw.start_distance_m == 0.0:
                d0 = h / math.tan(math.radians(rw.glide_slope_deg))
                if not 500.0 <= d0 <= 50000.0:
                    raise ValueError(
                        f"runway.start_distance_m = 0 (computed): the {rw.glide_slope_deg}° glide path from "
                        f"{h:.0f} m above the runway starts {d0:.0f} m out; allowed 500 … 50000 m "
                        f"(change initial.altitude_m or runway.glide_slope_deg, or set runway.start_distance_m)"
                    )
        if self.measure.start_s >= T:
            raise ValueError(
                f"measure.start_s = {self.measure.start_s} s must be below scenario.duration_s = {T} s"
            )
        if self.wind.step_time_s >= T:
            raise ValueError(f"wind.step_time_s = {self.wind.step_time_s} s must be below scenario.duration_s = {T} s")
        g = self.gust
        if (g.axis == "none") != (g.amplitude_mps == 0.0):
            raise ValueError(
                f"gust.axis = {g.axis!r} with gust.amplitude_mps = {g.amplitude_mps} m/s: give both "
                f"(an axis other than \"none\" and a non-zero amplitude) or neither"
            )
        if g.axis != "none" and g.start_s >= T:
            raise ValueError(f"gust.start_s = {g.start_s} s must be below scenario.duration_s = {T} s")

    def replace(self, **changes: Any) -> "Scenario":
        """A copy with top-level fields replaced (sections as dataclasses)."""
        return dataclasses.replace(self, **changes)


#: TOML table name → (Scenario attribute, dataclass)
SECTIONS = {
    "initial": InitialSection,
    "runway": RunwaySection,
    "turbulence": TurbulenceSection,
    "wind": WindSection,
    "gust": GustSection,
    "pilot": PilotConfig,
    "measure": MeasureSection,
    "aircraft": AircraftSection,
    "design": DesignSection,
}


#: unit of a field from its name suffix (for the messages)
_UNITS = (("_mps", "m/s"), ("_deg", "deg"), ("_m", "m"), ("_s", "s"), ("_hz", "Hz"), ("_dps", "deg/s"))


def _unit(path: str) -> str:
    """`` m``, `` m/s`` ... for a key path ending in a unit suffix, else ``""``."""
    name = path.rsplit(".", 1)[-1]
    for suf, unit in _UNITS:
        if name.endswith(suf):
            return f" {unit}"
    return ""


def _check_value(path: str, f: dataclasses.Field, value: Any) -> Any:
    """Type- and range-check one TOML value against a dataclass field."""
    default = f.default
    meta = f.metadata
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f"{path}: expected true/false, got {_short(value)}")
        return value
    if isinstance(default, int) and not isinstance(default, bool):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{path}: expected an integer{_rng_text(path, meta)}, got {_short(value)}")
    elif isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{path}: expected a number{_rng_text(path, meta)}, got {_short(value)}")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{path}: must be finite{_rng_text(path, meta)}, got {value!r}")
    elif isinstance(default, str) or "choices" in meta:
        if not isinstance(value, str):
            raise ValueError(f"{path}: expected a string, got {_short(value)}")
    if "range" in meta:
        lo, hi = meta["range"]
        if not lo <= value <= hi:
            u = _unit(path)
            raise ValueError(f"{path} = {value!r}{u} out of range; allowed {lo} … {hi}{u}")
    if "choices" in meta and value not in meta["choices"]:
        raise ValueError(f"{path} = {value!r} not allowed; choices: {', '.join(meta['choices'])}")
    return value


def _short(value: Any) -> str:
    """``repr`` of a value on one line, at most 60 characters (tables named as such)."""
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "a list"
    r = repr(value).replace("\n", " ")
    return r if len(r) <= 60 else r[:57] + "..."


def _rng_text(path: str, meta) -> str:
    if "range" not in meta:
        return ""
    lo, hi = meta["range"]
    u = _unit(path)
    return f" in {lo} … {hi}{u}"


def _table_kwargs(table: Any, fields: dict, path: str, special: dict | None = None) -> dict:
    """The checked values of a TOML table ``[path]`` whose keys are ``fields`` (name →
    dataclass field): ValueError for a scalar in place of the table, an unknown key, a
    wrong type or an out-of-range value (:func:`_check_value`); ``special[key](value)``
    converts a key that is not a plain ranged field."""
    if not isinstance(table, dict):
        raise ValueError(f"[{path}]: expected a table, got {_short(table)} (write it as a [{path}] section)")
    unknown = sorted(set(table) - set(fields), key=str)
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {', '.join(map(_short, unknown))}; allowed keys: {', '.join(fields)}")
    special = special or {}
    return {k: special[k](v) if k in special else _check_value(f"{path}.{k}", fields[k], v) for k, v in table.items()}


def _laws(v: Any) -> tuple:
    if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
        raise ValueError(f"scenario.laws: expected a list of names from {', '.join(KNOWN_LAWS)}")
    return tuple(v)


def _seeds(v: Any) -> tuple:
    if not isinstance(v, list):
        raise ValueError("scenario.seeds: expected a list of integers 0 … 2147483647")
    return tuple(v)  # each seed is checked by Scenario


def build_section(cls: type, table: Any, path: str):
    """Build the dataclass ``cls`` from a TOML table, rejecting unknown keys.

    Raises
    ------
    ValueError
        Unknown key, wrong type or out-of-range value; the message names the
        key path (``path.key``) and the allowed range or choices.
    """
    kwargs = _table_kwargs(table, {f.name: f for f in dataclasses.fields(cls)}, path)
    try:
        return cls(**kwargs)
    except ValueError as exc:
        msg = str(exc)
        raise ValueError(msg if msg.startswith(path) else f"{path}: {msg}") from None


def scenario_from_dict(data: dict, name: str = "scenario") -> Scenario:
    """Build a :class:`Scenario` from parsed TOML (see the module docstring).

    Raises
    ------
    ValueError
        Empty input (no tables: an empty file is an error, not a default
        study), unknown tables or keys, a scalar where a table is expected or a
        table where a scalar is expected, out-of-range values (message with
        the key path, the unit and the allowed range), cross-field conflicts.
    """
    if not isinstance(data, dict):
        raise ValueError("scenario file: expected tables at the top level")
    if not data:
        raise ValueError(
            "scenario file is empty; give at least a [scenario] table (see scripts/landing_default.toml)"
        )
    unknown = sorted(set(data) - set(SECTIONS) - {"scenario", "sensors", "faults"}, key=str)
    if unknown:
        raise ValueError(
            f"unknown table(s) {', '.join(map(_short, unknown))}; allowed tables: scenario, {', '.join(SECTIONS)}, sensors"
        )
    top_fields = {f.name: f for f in dataclasses.fields(Scenario) if f.name not in SECTIONS and f.name != "sensors"}
    kwargs: dict[str, Any] = {"name": name, **_table_kwargs(data.get("scenario", {}), top_fields, "scenario",
                                                            {"laws": _laws, "seeds": _seeds})}
    for sec, cls in SECTIONS.items():
        if sec in data:
            kwargs[sec] = build_section(cls, data[sec], sec)
    if "sensors" in data:  # [sensors]: validated by dlc.sensors (messages name sensors.<unit>.<field>)
        kwargs["sensors"] = _sensor_config_from_table(data["sensors"])
    if "faults" in data:
        kwargs["faults"] = _faults(data["faults"])
    try:
        return Scenario(**kwargs)
    except ValueError as exc:
        msg = str(exc)
        raise ValueError(msg if msg.startswith(_PREFIXES) else f"scenario: {msg}") from None


_FAULT_KEYS = ("surface", "kind", "time_s", "angle_deg", "rate_factor", "direction")


def _faults(items: Any) -> tuple:
    """``[[faults]]`` tables → :class:`dlc.faults.Fault` records (validated there)."""
    from dlc.faults import Fault

    if not isinstance(items, list) or not all(isinstance(t, dict) for t in items):
        raise ValueError("faults: expected [[faults]] tables (surface, kind, time_s, angle_deg, rate_factor, direction)")
    out = []
    for i, t in enumerate(items):
        bad = sorted(set(t) - set(_FAULT_KEYS), key=str)
        if bad:
            raise ValueError(f"faults[{i}]: unknown key(s) {', '.join(map(_short, bad))}; allowed keys: {', '.join(_FAULT_KEYS)}")
        for k in ("surface", "kind"):
            if k not in t:
                raise ValueError(f"faults[{i}]: missing key {k!r}")
        kw = dict(t)
        for k in ("time_s", "angle_deg", "rate_factor"):
            if k in kw and not isinstance(kw[k], bool) and isinstance(kw[k], int):
                kw[k] = float(kw[k])
        try:
            out.append(Fault(**kw))
        except (ValueError, TypeError) as exc:
            raise ValueError(f"faults[{i}]: {exc}") from None
    return tuple(out)


def load_scenario(path: str | Path) -> Scenario:
    """Load and validate a scenario file; a bare name is looked up in ``scripts/``.

    Raises
    ------
    ValueError
        Invalid content (message names the file and the key path).
    FileNotFoundError
        No such file.
    """
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"{p}: is a folder, expected a scenario file (.toml)")
    if not p.exists() and not p.suffix:
        from dlc.paths import scripts_dir

        p = scripts_dir() / f"{p.name}.toml"
    try:
        raw = p.read_bytes()
    except IsADirectoryError:
        raise ValueError(f"{p}: is a folder, expected a scenario file (.toml)") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise ValueError(f"{p}: not UTF-8 text (byte {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{p}: not valid TOML: {str(exc).splitlines()[0]}") from None
    try:
        return scenario_from_dict(data, name=p.stem)
    except ValueError as exc:
        raise ValueError(f"{p.name}: {exc}") from None


def _sensor_config_from_table(table):
    from dlc.sensors import sensor_config_from_table

    return sensor_config_from_table(table)


def scenario_to_dict(sc: Scenario) -> dict:
    """Plain-data form (JSON-serialisable) of a scenario."""
    return dataclasses.asdict(sc)


def scenario_hash(sc: Scenario) -> str:
    """Short content hash (12 hex digits) of everything that affects a run.

    ``name``, ``description``, ``laws`` and ``seeds`` are excluded: the run
    key combines this hash with the law and the seed.
    """
    d = scenario_to_dict(sc)
    for k in ("name", "description", "laws", "seeds"):
        d.pop(k)
    for k, default in (("aircraft", AircraftSection()), ("design", DesignSection()), ("faults", ())):
        if getattr(sc, k) == default:  # the hash of a scenario without them is unchanged
            d.pop(k)
    blob = json.dumps(d, sort_keys=True, separators=(",", ":")).encode()
    return hashlib.sha256(blob).hexdigest()[:12]
