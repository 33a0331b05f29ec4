"""The simulation loop: Python laws flying the JSBSim aircraft at 120 Hz.

:class:`Simulator` is the only owner of the ``jsbsim.FGFDMExec``. One base step
(:meth:`Simulator.step`): read the state into a :class:`~dlc.laws.base.Measurement`;
evaluate the pilot; give the laws the sensed measurement (:meth:`Simulator.set_sensors`;
the pilot and the record keep the truth) and update every law that is due, holding its
output until its next update; check the commands (:mod:`dlc.command_check`, before
anything is written), merge them in list order, engage the external-law interface
(``docs/interface.md``) for the commanded channels and write them in degrees; write the
pilot inceptors; ``fdm.run()`` (or the surface stage's step, :meth:`set_surface_stage`).
The full contract (engagement, throttle hold, sign conventions, what a :class:`Record`
row holds) is in ``docs/structure.md`` ("The loop").
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from dlc import paths
from dlc import properties as P
from dlc.conditions import (  # noqa: F401 - re-exported: the simulator's public names
    FUEL_KG, MACH_MAX, MASS_CASES, InitialConditions, check_range, isa_speed_of_sound_mps,
)
from dlc.jsbsim_log import quiet_stdout, install_jsbsim_logger
from dlc.laws.base import BASE_RATE_HZ, Commands, Measurement, PilotInput  # noqa: F401 - BASE_RATE_HZ re-exported
from dlc.command_check import CMD_LIMIT, CommandError, bad_command  # noqa: F401 - CommandError re-exported
from dlc.pilot.inceptors import LivePilotGuard, PilotInputError, PilotInputWarning, check_pilot  # noqa: F401
from dlc.record import (  # noqa: F401 - re-exported
    CMD_COLUMNS, CMD_FIELDS, MEAS_FIELDS, PILOT_COLUMNS, PILOT_FIELDS, Record, column_unit, make_measurement,
    make_record, telemetry_columns, telemetry_state, with_sensed,
)

#: base step of the loop [s]
DT_S = 1.0 / BASE_RATE_HZ

_DEG = math.pi / 180.0
_RAD2DEG = 180.0 / math.pi
_FT = P.FT_TO_M

#: the JSBSim properties the loop reads per step, in the order of :meth:`Simulator._meas_values`
_MEAS_SOURCES = (
    P.SIM_TIME_S, P.ALPHA_RAD, P.BETA_RAD, P.Q_RADPS, P.P_RADPS, P.R_RADPS, P.THETA_RAD, P.PHI_RAD,
    P.PSI_RAD, P.GAMMA_RAD, P.TRACK_RAD, P.VT_FPS, P.VG_FPS, P.MACH, P.QBAR_PSF, P.H_SL_M, P.H_AGL_FT,
    P.H_DOT_FPS, P.LAT_GEOD_RAD, P.LON_RAD, P.NZ, P.CONV_ALPHA_TRIM_DEG, P.CANARD_POS_DEG,
    P.ELEVATOR_POS_DEG, P.THROTTLE_POS, P.MAIN_GEAR_WOW[0], P.MAIN_GEAR_WOW[1],
)


class SimulationError(RuntimeError):
    """The JSBSim state became invalid (non-finite) during a run."""


_NONE5 = (None, None, None, None, None)
_NAN = float("nan")
_NAN5 = (_NAN,) * 5


class Simulator:
    """The ADMIRE aircraft in JSBSim with Python laws in the loop.

    Parameters
    ----------
    root : folder holding ``aircraft/admire`` (default :func:`dlc.paths.jsbsim_root`)
    flightgear_port : if given (1024 … 65535), JSBSim's FlightGear native
        output is sent over UDP to ``localhost:<port>`` at
        ``flightgear_rate_hz``
    flightgear_rate_hz : FlightGear output rate [Hz], 1 … 120
    check_properties : compare :data:`dlc.properties.REQUIRED` with the
        model's property catalogue (raises
        :class:`dlc.properties.PropertyCatalogError`)

    Notes
    -----
    JSBSim's console output is suppressed (debug level 0, no output files).
    The fuel burn is frozen (``propulsion/fuel_freeze``): the mass stays that
    of the mass case, as in ADMIRE (BUILDUP.md §7).
    """

    #: latitude [deg] the flat frame's radii are taken at (None: the initial position's);
    #: a study sets its runway threshold's, so that the frame is exact where touchdowns are scored
    frame_latitude_deg: float | None = None

    def __init__(self, root=None, flightgear_port: int | None = None, flightgear_rate_hz: float = 30.0,
                 check_properties: bool = True):
        import jsbsim  # only this module imports JSBSim

        if flightgear_port is not None:
            if isinstance(flightgear_port, bool) or not isinstance(flightgear_port, (int, np.integer)) or not 1024 <= int(flightgear_port) <= 65535:
                raise ValueError(f"flightgear_port must be an integer in [1024, 65535], got {flightgear_port!r}")
            check_range("flightgear_rate_hz", flightgear_rate_hz, 1.0, 120.0)
        self.root = Path(root) if root is not None else paths.jsbsim_root()
        self.dt_s = DT_S
        os.environ.setdefault("JSBSIM_DEBUG", "0")
        try:
            jsbsim.FGJSBBase().debug_lvl = 0
        except Exception:  # pragma: no cover - older bindings
            pass
        install_jsbsim_logger()
        with quiet_stdout():
            fdm = jsbsim.FGFDMExec(str(self.root), None)
            fdm.set_debug_level(0)
            fdm.set_dt(self.dt_s)
            ok = fdm.load_model(paths.AIRCRAFT_NAME)
        if not ok:
            raise RuntimeError(f"JSBSim could not load aircraft {paths.AIRCRAFT_NAME!r} from {self.root}")
        self.fdm = fdm
        self._fg_file = None
        self.flightgear_port = None
        if flightgear_port is not None:
            self._enable_flightgear(int(flightgear_port), float(flightgear_rate_hz))
        else:
            fdm.disable_output()
        self.catalog = tuple(fdm.get_property_catalog())
        self._catalog_names = frozenset(P._norm(k) for k in P.parse_catalog(self.catalog))
        if check_properties:
            P.check_catalog(self.catalog)
        self._pm = fdm.get_property_manager()
        self._nodes: dict[str, object] = {}
        self._bind_hot_path()
        self.write(P.FUEL_FREEZE, 1.0)  # constant mass (ADMIRE does not integrate the fuel burn, BUILDUP §7)

        self.laws: list = []
        self._periods: list[int] = []
        self._held: list[tuple] = []
        self._merged: tuple = _NONE5
        self._merged_rec: tuple = _NAN5
        self._want = (False, False, False)
        self._tel_funcs: list = []
        self._schedule: tuple = ()
        self._last_pilot = None
        #: a live pilot's input made safe (:class:`dlc.pilot.inceptors.LivePilotGuard`): see
        #: :attr:`pilot_invalid`, :attr:`pilot_invalid_count`, :attr:`pilot_clipped_count`
        self._pilot_guard = LivePilotGuard()
        self._pilot_dirty = True
        self._telemetry: dict[str, float] = {}  # the held telemetry before the updates in _tlog
        self._telemetry_keys: list[list[tuple[str, str]]] = []
        self._telemetry_ks: list[tuple] = []  # per law: its last key tuple ...
        self._telemetry_cols: list[tuple] = []  # ... and the columns of those keys
        self._tlog: list[tuple] = []  # telemetry updates (step index, columns, values)
        self._step_index = 0
        self._pilot: PilotInput | Callable = PilotInput()
        self._pilot_throttle = False
        self._sensors = None
        self._sensor_obj = None
        self.throttle_hold_norm = 0.0
        self._engaged = [None, None, None]  # pitch, lateral, throttle
        self._lat0 = 0.0
        self._lon0 = 0.0
        self._m_north = 6335439.0
        self._m_east = 6378137.0
        self.ic: InitialConditions | None = None
        self.trim_point = None

    # ------------------------------------------------------------------ live-pilot guard
    @property
    def pilot_invalid(self) -> str:
        """A non-finite / None live-pilot input: "hold" (last valid value, a warning once per
        Simulator, counted) or "error" (:class:`PilotInputError`)."""
        return self._pilot_guard.mode

    @pilot_invalid.setter
    def pilot_invalid(self, mode: str) -> None:
        self._pilot_guard.mode = mode

    @property
    def pilot_invalid_count(self) -> int:
        """Live-pilot inputs that were non-finite (held at the last valid value)."""
        return self._pilot_guard.invalid_count

    @pilot_invalid_count.setter
    def pilot_invalid_count(self, n: int) -> None:
        self._pilot_guard.invalid_count = n

    @property
    def pilot_clipped_count(self) -> int:
        """Live-pilot inputs beyond the travel (clipped to the stop)."""
        return self._pilot_guard.clipped_count

    # ------------------------------------------------------------------ properties
    def node(self, prop: P.Prop):
        """The cached JSBSim property node of ``prop`` (checked against the table)."""
        n = self._nodes.get(prop.name)
        if n is None:
            if not isinstance(prop, P.Prop):
                raise TypeError(f"expected a dlc.properties.Prop, got {prop!r}")
            if P._norm(prop.name) not in self._catalog_names and not self._pm.hasNode(prop.name):
                raise P.PropertyCatalogError(f"property {prop.name!r} is not in the aircraft's property catalogue")
            n = self._pm.get_node(prop.name)
            if n is None:
                raise P.PropertyCatalogError(f"property {prop.name!r} is not in the aircraft's property catalogue")
            self._nodes[prop.name] = n
        return n

    def has(self, prop: P.Prop) -> bool:
        """True if the loaded model has ``prop``."""
        return P._norm(prop.name) in self._catalog_names or bool(self._pm.hasNode(prop.name))

    def write(self, prop: P.Prop, value: float) -> None:
        """Write a property of :mod:`dlc.properties` (must be writable; value finite)."""
        if not isinstance(prop, P.Prop):
            raise TypeError(f"write() takes a dlc.properties.Prop, got {prop!r}")
        if "w" not in prop.access:
            raise ValueError(f"property {prop.name!r} is read-only in dlc.properties (access {prop.access!r})")
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"refusing to write non-finite value {value!r} to {prop.name!r}")
        self.node(prop).set_double_value(v)

    def read(self, prop: P.Prop) -> float:
        """Read a property of :mod:`dlc.properties`."""
        if not isinstance(prop, P.Prop):
            raise TypeError(f"read() takes a dlc.properties.Prop, got {prop!r}")
        return self.node(prop).get_double_value()

    def _bind_hot_path(self):
        g = lambda p: self.node(p).get_double_value  # noqa: E731
        s = lambda p: self.node(p).set_double_value  # noqa: E731
        #: bound getters of _MEAS_SOURCES (unpacked into named locals in _meas_values)
        self._meas_getters = tuple(g(p) for p in _MEAS_SOURCES)
        self._get_time_s = g(P.SIM_TIME_S)
        self._get_lat_rad, self._get_lon_rad, self._get_h_sl_m = g(P.LAT_GEOD_RAD), g(P.LON_RAD), g(P.H_SL_M)
        self._get_canard_deg, self._get_elevator_deg = g(P.CANARD_POS_DEG), g(P.ELEVATOR_POS_DEG)
        self._get_throttle_pos = g(P.THROTTLE_POS)
        # named setters of the pilot inceptors and of the external-law interface commands
        self._set_pitch_norm, self._set_roll_norm = s(P.ELEVATOR_CMD_NORM), s(P.AILERON_CMD_NORM)
        self._set_yaw_norm, self._set_throttle_lever_norm = s(P.RUDDER_CMD_NORM), s(P.THROTTLE_CMD_NORM)
        self._set_canard_deg, self._set_elevator_deg = s(P.EXT_CANARD_CMD_DEG), s(P.EXT_ELEVATOR_CMD_DEG)
        self._set_aileron_deg, self._set_rudder_deg = s(P.EXT_AILERON_CMD_DEG), s(P.EXT_RUDDER_CMD_DEG)
        self._set_throttle_norm = s(P.EXT_THROTTLE_CMD_NORM)
        self._s_engage = (s(P.EXT_PITCH_ENGAGE), s(P.EXT_LATERAL_ENGAGE), s(P.EXT_THROTTLE_ENGAGE))
        self._run = self.fdm.run

    def _enable_flightgear(self, port: int, rate_hz: float):
        fd, name = tempfile.mkstemp(prefix="dlc-fg-", suffix=".xml")
        with os.fdopen(fd, "w") as fh:
            fh.write(f'<?xml version="1.0"?>\n<output name="127.0.0.1" type="FLIGHTGEAR" port="{port}" '
                     f'protocol="UDP" rate="{rate_hz:g}"/>\n')
        self._fg_file = name
        if not self.fdm.set_output_directive(name):
            raise RuntimeError(f"JSBSim rejected the FlightGear output directive for port {port}")
        self.fdm.enable_output()
        self.flightgear_port = port

    def close(self):
        """Remove temporary files (the FDM itself is freed with the object)."""
        if self._fg_file:
            try:
                os.unlink(self._fg_file)
            except OSError:
                pass
            self._fg_file = None

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    # ------------------------------------------------------------------ initial conditions
    def set_initial_conditions(self, ic: InitialConditions, alpha_deg: float = 0.0, run_ic: bool = True) -> None:
        """Set ``ic`` (with the given α, θ = α + γ, wings level) and run JSBSim's IC.

        Applies the mass case and gear; does not trim (see :meth:`trim`).
        """
        if not isinstance(ic, InitialConditions):
            raise TypeError(f"ic must be an InitialConditions, got {type(ic).__name__}")
        check_range("alpha_deg", alpha_deg, -30.0, 40.0)
        self.ic = ic
        w = self.write
        w(P.IC_TERRAIN_FT, ic.runway_elevation_m / _FT)
        w(P.IC_H_SL_FT, ic.altitude_m / _FT)
        w(P.IC_LAT_DEG, ic.latitude_deg)
        w(P.IC_LON_DEG, ic.longitude_deg)
        w(P.IC_PSI_DEG, ic.heading_deg)
        w(P.IC_BETA_DEG, 0.0)
        w(P.IC_PHI_DEG, 0.0)
        w(P.IC_P, 0.0)
        w(P.IC_Q, 0.0)
        w(P.IC_R, 0.0)
        w(P.IC_VT_FPS, ic.speed_mps / _FT)
        w(P.IC_ALPHA_DEG, alpha_deg)
        w(P.IC_GAMMA_DEG, ic.gamma_deg)
        self._apply_mass_case(ic.mass_case)
        w(P.GEAR_CMD_NORM, 1.0 if ic.gear_down else 0.0)
        if run_ic:
            self.run_ic()

    def _apply_mass_case(self, case: str) -> None:
        """Fill the four equal fuel tanks for the mass case (aircraft/admire/admire.xml)."""
        per_tank_lb = FUEL_KG[case] / len(P.TANK_CONTENTS) / P.LB_TO_KG
        for p in P.TANK_CONTENTS:
            self.write(p, per_tank_lb)

    def run_ic(self) -> None:
        """JSBSim ``run_ic`` and reset the flat-earth position origin."""
        if not self.fdm.run_ic():
            raise SimulationError("JSBSim run_ic failed")
        self.reset_origin()

    def reset_origin(self) -> None:
        """Make the current position the origin of ``north_m``/``east_m``."""
        lat = self._get_lat_rad()
        self._lat0 = lat
        self._lon0 = self._get_lon_rad()
        a, e2 = 6378137.0, 6.69437999014e-3
        if self.frame_latitude_deg is not None:  # dlc.geo: radii at the reference latitude
            lat = math.radians(self.frame_latitude_deg)
        s2 = math.sin(lat) ** 2
        h = self._get_h_sl_m()
        self._m_north = a * (1 - e2) / (1 - e2 * s2) ** 1.5 + h
        self._m_east = (a / math.sqrt(1 - e2 * s2) + h) * math.cos(lat)

    def trim(self, ic: InitialConditions, surfaces: str = "canard0", **kw):
        """Trim at ``ic`` (see :func:`dlc.trim.trim`); returns a :class:`dlc.trim.TrimPoint`."""
        from dlc.trim import trim as _trim

        return _trim(self, ic, surfaces=surfaces, **kw)

    def hold_trim(self, trim) -> None:
        """Engage the external interface holding the trim surfaces and throttle.

        The hold lasts until :meth:`set_laws` is called (``[]`` hands the
        aircraft to the conventional law, a list of laws to those laws); the
        laws' held outputs are cleared so that every law is updated on the
        next step.
        """
        self.throttle_hold_norm = float(trim.throttle_norm)
        self._fold_telemetry()  # the logged updates carry step indices: fold before they restart
        self._held = [_NONE5 for _ in self.laws]
        self._merged = _NONE5
        self._merged_rec = _NAN5
        self._want = (True, True, True)
        self._step_index = 0
        self._set_canard_deg(trim.canard_rad * _RAD2DEG)
        self._set_elevator_deg(trim.elevator_rad * _RAD2DEG)
        self._set_aileron_deg(0.0)
        self._set_rudder_deg(0.0)
        self._set_throttle_norm(trim.throttle_norm)
        for i in range(3):
            self._s_engage[i](1.0)
        self._engaged = [True, True, True]
        self._set_throttle_lever_norm(trim.throttle_norm)
        self._pilot_dirty = True
        self.trim_point = trim

    def forget_interface_state(self) -> None:
        """Forget the engage state of the external interface (pitch, lateral, throttle).

        For code that wrote the engage properties itself (the trim): the next
        engagement change rewrites every flag instead of trusting the cached one.
        """
        self._engaged = [None, None, None]

    # ------------------------------------------------------------------ laws and pilot
    def set_laws(self, laws: Iterable) -> None:
        """Fly with ``laws`` (list order = merge order; ``[]`` = conventional FCS).

        Each law needs ``name``, ``rate_hz`` (dividing 120), ``reset(meas)``
        and ``update(meas, pilot)``; ``reset`` is called here with the
        current measurement.
        """
        laws = list(laws)
        periods = []
        for law in laws:
            name = getattr(law, "name", type(law).__name__)
            for attr in ("rate_hz", "update", "reset"):
                if not hasattr(law, attr):
                    raise TypeError(f"law {name!r} has no attribute {attr!r} (see dlc.laws.base.Law)")
            rate = law.rate_hz
            try:
                rate = float(rate)
            except (TypeError, ValueError):
                raise ValueError(f"law {name!r}: rate_hz must be a number dividing {BASE_RATE_HZ:g}, got {law.rate_hz!r}") from None
            per = BASE_RATE_HZ / rate if rate > 0 and math.isfinite(rate) else float("nan")
            if not (math.isfinite(per) and per >= 1 and abs(per - round(per)) < 1e-9):
                raise ValueError(f"law {name!r}: rate_hz = {law.rate_hz!r} must divide the {BASE_RATE_HZ:g} Hz base rate "
                                 f"(120, 60, 40, 30, 24, 20, ...)")
            periods.append(int(round(per)))
        meas = self.measurement()
        sensors = self._sensors
        if sensors is not None:  # the laws engage on sensed values, after their engage filters ran
            meas = self._preengage(laws, meas, sensors)
        for law in laws:
            law.reset(meas)
        self.laws = laws
        self._periods = periods
        self._held = [_NONE5 for _ in laws]
        self._merged = _NONE5
        self._merged_rec = _NAN5
        self._want = (False, False, False)
        self._tel_funcs = [getattr(law, "telemetry", None) for law in laws]
        self._schedule = tuple(zip(range(len(laws)), laws, periods, self._tel_funcs))
        self._pilot_dirty = True
        self._telemetry = {}
        self._telemetry_keys = [[] for _ in laws]
        self._telemetry_ks = [None for _ in laws]
        self._telemetry_cols = [() for _ in laws]
        self._tlog = []
        self._step_index = 0
        if not laws:
            self._set_engage(False, False, False)

    def set_sensors(self, sensors) -> None:
        """Put ``sensors(truth: Measurement) -> Measurement`` between the state and the
        laws (None: the laws see the true state). The pilot and the record keep the truth.

        ``sensors`` may be a :class:`dlc.sensors.Sensors` (its ``sense`` is used and
        :meth:`run` records the sensed values beside the truth, columns
        :func:`dlc.sensors.sensed_column`) or any callable. Call it before
        :meth:`set_laws`: the laws then engage on sensed values (see :meth:`_preengage`)."""
        if sensors is not None and not callable(sensors) and not callable(getattr(sensors, "sense", None)):
            raise TypeError(f"sensors must be a callable(Measurement) -> Measurement or None, got {sensors!r}")
        self._sensor_obj = sensors if callable(getattr(sensors, "sense", None)) else None
        if self._sensor_obj is not None:
            sensors = None if self._sensor_obj.exact else self._sensor_obj.sense
        self._sensors = sensors

    def set_surface_stage(self, stage) -> None:
        """Put ``stage`` (a :class:`dlc.surface_stage.SurfaceStage`: fault injection,
        actuator monitor, allocation, reversion) around the JSBSim step, after the merged
        commands are written (None: the bare ``fdm.run()``). The one hook of the surface
        stage in the loop: ``stage.bind(self)`` returns the step that replaces ``fdm.run``.
        The stage it replaces is released first (its per-surface command mode off), so that
        the next ``run_ic`` does not start from the last flight's per-surface commands."""
        old = getattr(self, "_stage", None)
        if old is not None and old is not stage and callable(getattr(old, "release", None)):
            old.release()
        self._stage = stage
        self._run = self.fdm.run if stage is None else stage.bind(self)

    def _preengage(self, laws, truth: Measurement, sensors) -> Measurement:
        """The sensed measurement the laws engage on. A law with ``observe(meas)`` and
        ``engage_history_s`` (its engage filters, :class:`dlc.laws.estimation.EngageReference`)
        is first fed that many seconds of sensed samples of the current (trimmed,
        steady) state at 120 Hz: the aircraft is taken to have flown steadily at the
        trim before the law was engaged, so that the law captures its references from
        filtered values, never from one raw sample. The sensor streams advance
        accordingly (the pilot and JSBSim do not: no simulated time passes). In a climb
        or descent the heights of those samples move with the trim's vertical speed (the
        laws' baro-inertial vertical channel compares the barometric altitude with the INS
        vertical speed), and a :class:`dlc.sensors.Sensors` restarts on the first of them."""
        obs = [law.observe for law in laws if callable(getattr(law, "observe", None))]
        hist = max([float(getattr(law, "engage_history_s", 0.0)) for law in laws] + [0.0])
        n = int(round(hist * BASE_RATE_HZ)) if obs else 0
        vs = truth.vertical_speed_mps
        if n == 0 or vs == 0.0 or not math.isfinite(vs):
            meas = sensors(truth)
            for _ in range(n):
                for f in obs:
                    f(meas)
                meas = sensors(truth)
            return meas
        # steady flight at the trim: the heights move with the vertical speed (the barometric
        # altitude the laws' vertical channel reads must agree with the INS vertical speed); a
        # dlc.sensors.Sensors restarts on the first of these states (its lags settle there; the
        # same seeded streams as its reset on the trimmed state)
        h0, agl0 = truth.altitude_m, truth.altitude_agl_m
        vals = [getattr(truth, f) for f in MEAS_FIELDS]  # as dataclasses.replace, through the slots
        i_h, i_agl = MEAS_FIELDS.index("altitude_m"), MEAS_FIELDS.index("altitude_agl_m")

        def at(k: int) -> Measurement:
            dh = vs * (k - n) / BASE_RATE_HZ
            vals[i_h], vals[i_agl] = h0 + dh, agl0 + dh
            return make_measurement(vals)

        obj = self._sensor_obj
        if obj is not None and callable(getattr(obj, "reset", None)):
            obj.reset(at(0))
        for k in range(n):
            meas = sensors(at(k))
            for f in obs:
                f(meas)
        return sensors(truth)

    def set_pilot(self, pilot, use_throttle: bool = False) -> None:
        """Set the pilot: a :class:`PilotInput` or ``callable(meas) -> PilotInput``.

        ``use_throttle`` : the pilot's ``throttle_lever`` drives the throttle
        (otherwise it is held at :attr:`throttle_hold_norm`, the trim value).
        """
        if not (isinstance(pilot, PilotInput) or callable(pilot)):
            raise TypeError(f"pilot must be a PilotInput or a callable(meas) -> PilotInput, got {pilot!r}")
        if isinstance(pilot, PilotInput):
            check_pilot(pilot, 0.0)
        self._pilot = pilot
        self._pilot_throttle = bool(use_throttle)
        self._pilot_dirty = True

    def _set_engage(self, pitch: bool, lateral: bool, throttle: bool) -> None:
        want = (pitch, lateral, throttle)
        for i in range(3):
            if self._engaged[i] is not want[i]:
                if want[i] and not self._engaged[i]:
                    # bumpless: non-commanded channels of the group start at the current surface
                    if i == 0:
                        self._set_canard_deg(self._get_canard_deg())
                        self._set_elevator_deg(self._get_elevator_deg())
                    elif i == 1:
                        self._set_aileron_deg(0.0)
                        self._set_rudder_deg(0.0)
                    else:
                        self._set_throttle_norm(self._get_throttle_pos())
                self._s_engage[i](1.0 if want[i] else 0.0)
                self._engaged[i] = want[i]

    # ------------------------------------------------------------------ measurement
    def _meas_values(self) -> tuple:
        (t_s, alpha, beta, q, p, r, theta, phi, psi, gamma, track, vt_fps, vg_fps, mach, qbar_psf, h_sl_m,
         h_agl_ft, hdot_fps, lat, lon, nz, conv_alpha_trim_deg, canard_deg, elevator_deg, throttle,
         wow_left, wow_right) = self._meas_getters
        return (
            t_s(), alpha(), beta(), q(), p(), r(), theta(), phi(), psi(), gamma(), track(),
            vt_fps() * _FT, vg_fps() * _FT, mach(), qbar_psf() * P.PSF_TO_PA, h_sl_m(), h_agl_ft() * _FT,
            hdot_fps() * _FT, (lat() - self._lat0) * self._m_north, (lon() - self._lon0) * self._m_east,
            nz(), conv_alpha_trim_deg() * _DEG, canard_deg() * _DEG, elevator_deg() * _DEG, throttle(),
            wow_left() > 0.5 or wow_right() > 0.5,
        )

    def measurement(self) -> Measurement:
        """The current state as a :class:`Measurement` (SI units, radians)."""
        return make_measurement(self._meas_values())

    @property
    def time_s(self) -> float:
        return self._get_time_s()

    # ------------------------------------------------------------------ stepping
    def _laws_update(self, meas: Measurement, pilot: PilotInput) -> None:
        k = self._step_index
        changed = False
        held = self._held
        tks, tcols, tlog_append = self._telemetry_ks, self._telemetry_cols, self._tlog.append
        lo, hi = -CMD_LIMIT, CMD_LIMIT
        for i, law, period, tel in self._schedule:
            if k % period:
                continue
            cmd = law.update(meas, pilot)
            try:
                t = c0, c1, c2, c3, c4 = (cmd.canard_rad, cmd.elevator_rad, cmd.aileron_rad, cmd.rudder_rad,
                                          cmd.throttle_norm)
                ok = ((c0 is None or lo <= c0 <= hi) and (c1 is None or lo <= c1 <= hi)  # NaN fails too
                      and (c2 is None or lo <= c2 <= hi) and (c3 is None or lo <= c3 <= hi)
                      and (c4 is None or lo <= c4 <= hi))
            except (AttributeError, TypeError, ValueError):
                ok = False
            if not ok:
                bad_command(law, cmd, meas.t_s)
            if t != held[i]:
                held[i] = t
                changed = True
            if tel is not None:  # log (step, columns, values); make_record forward-fills
                d = tel()
                if d:
                    ks = tuple(d)
                    if ks != tks[i]:
                        self._telemetry_columns_of(i, law, d, ks)
                    tlog_append((k, tcols[i], tuple(d.values())))
        if changed:
            if len(held) == 1:
                m = held[0]
            else:  # later laws override the channels they command
                c0, c1, c2, c3, c4 = held[0]
                for h0, h1, h2, h3, h4 in held[1:]:
                    if h0 is not None:
                        c0 = h0
                    if h1 is not None:
                        c1 = h1
                    if h2 is not None:
                        c2 = h2
                    if h3 is not None:
                        c3 = h3
                    if h4 is not None:
                        c4 = h4
                m = (c0, c1, c2, c3, c4)
            self._merged = m
            self._merged_rec = (_NAN if m[0] is None else m[0], _NAN if m[1] is None else m[1],
                                _NAN if m[2] is None else m[2], _NAN if m[3] is None else m[3],
                                _NAN if m[4] is None else m[4])
            want = (m[0] is not None or m[1] is not None, m[2] is not None or m[3] is not None, m[4] is not None)
            if want != self._want:
                self._want = want
                self._set_engage(*want)

    @property
    def commands(self) -> Commands:
        """The merged commands currently held (None = not commanded)."""
        return Commands(*self._merged)

    def _record_telemetry(self, i, law, d) -> None:
        """Log one telemetry update of law ``i`` (what :meth:`_laws_update` does inline)."""
        if not d:
            return
        ks = tuple(d)
        if ks != self._telemetry_ks[i]:
            self._telemetry_columns_of(i, law, d, ks)
        self._tlog.append((self._step_index, self._telemetry_cols[i], tuple(d.values())))

    def _telemetry_columns_of(self, i, law, d, ks) -> None:
        """The record columns of law ``i``'s telemetry keys ``ks`` (when its key tuple
        changed): the keys, renamed ``"<law name>.<key>"`` where they clash with another
        column; kept while the law's key set stays the same."""
        keys = self._telemetry_keys[i]
        if len(keys) != len(d) or any(k not in d for k, _ in keys):
            taken = set(MEAS_FIELDS) | set(PILOT_COLUMNS) | set(CMD_COLUMNS)
            for j, kj in enumerate(self._telemetry_keys):
                if j != i:
                    taken |= {c for _, c in kj}
            keys[:] = [(k, k if k not in taken else f"{law.name}.{k}") for k in d]
        col = dict(keys)
        self._telemetry_ks[i] = ks
        self._telemetry_cols[i] = tuple(col[k] for k in ks)

    def _fold_telemetry(self) -> dict:
        """Fold the logged telemetry updates into the held values (column → float) and
        clear the log; returns the held values (:attr:`telemetry`)."""
        if self._tlog:
            self._telemetry = telemetry_state(self._telemetry, self._tlog)
            self._tlog = []
        return self._telemetry

    @property
    def telemetry(self) -> dict:
        """The laws' telemetry held now (column → float, as the next record row has it)."""
        return dict(self._fold_telemetry())

    def _write_outputs(self, pilot: PilotInput) -> None:
        canard, elevator, aileron, rudder, throttle = self._merged
        if canard is not None:
            self._set_canard_deg(canard * _RAD2DEG)
        if elevator is not None:
            self._set_elevator_deg(elevator * _RAD2DEG)
        if aileron is not None:
            self._set_aileron_deg(aileron * _RAD2DEG)
        if rudder is not None:
            self._set_rudder_deg(rudder * _RAD2DEG)
        if throttle is not None:
            self._set_throttle_norm(throttle)
        if pilot is not self._last_pilot or self._pilot_dirty:
            ps = -pilot.pitch_stick
            self._set_pitch_norm(1.0 if ps > 1.0 else (-1.0 if ps < -1.0 else ps))
            self._set_roll_norm(pilot.roll_stick)
            self._set_yaw_norm(pilot.pedal)
            self._set_throttle_lever_norm(pilot.throttle_lever if self._pilot_throttle else self.throttle_hold_norm)
            self._last_pilot = pilot
            self._pilot_dirty = False

    def _pilot_now(self, meas: Measurement) -> PilotInput:
        p = self._pilot
        if isinstance(p, PilotInput):
            return p
        pi = p(meas)
        if type(pi) is not PilotInput and not isinstance(pi, PilotInput):
            raise TypeError(f"pilot callable returned {type(pi).__name__} at t = {meas.t_s:.4f} s, expected PilotInput")
        return self._pilot_guard.sanitize(pi, meas.t_s)  # meas.t_s: the time now (read at this step's start)

    def step(self) -> Measurement:
        """One 120 Hz step; returns the measurement taken at the start of it."""
        meas = make_measurement(self._meas_values())
        pilot = self._pilot_now(meas)
        if self.laws:
            self._laws_update(meas if self._sensors is None else self._sensors(meas), pilot)
        self._write_outputs(pilot)
        self._run()
        self._step_index += 1
        if len(self._tlog) > 4096:  # stepping outside run(): keep the log short
            self._fold_telemetry()
        return meas

    def run(self, duration_s: float, stop: Callable[[Measurement], bool] | None = None,
            check_every: int = 120) -> Record:
        """Run for ``duration_s`` (rounded to whole 120 Hz steps) or until ``stop(meas)``.

        Parameters
        ----------
        duration_s : run time [s], 0 < duration_s ≤ 36000
        stop : optional ``stop(meas) -> bool``, evaluated on every
            measurement; when True the run ends (that sample is recorded, no
            further step is taken)
        check_every : every this many steps the state is checked for NaN
            (raises :class:`SimulationError`)

        Returns
        -------
        Record
        """
        check_range("duration_s", duration_s, 1e-9, 36000.0)
        n = int(round(duration_s * BASE_RATE_HZ))
        n = max(n, 1)
        rows: list = []
        prow: list = []
        crow: list = []
        app, papp, capp = rows.append, prow.append, crow.append
        mv = self._meas_values
        pnow = self._pilot_now
        fixed = self._pilot if isinstance(self._pilot, PilotInput) else None
        mk = make_measurement
        wout = self._write_outputs
        run = self._run
        has_laws = bool(self.laws)
        has_tel = any(f is not None for f in self._tel_funcs)
        lu = self._laws_update
        sensors = self._sensors
        srow: list = []
        sapp = srow.append
        recording_sensed = sensors is not None or self._sensor_obj is not None
        if sensors is not None:  # the sensor seam: the laws see sensors(truth), the record keeps the truth
            lu_truth = self._laws_update

            def lu(m, p):
                sm = sensors(m)
                sapp(sm)
                lu_truth(sm, p)
        elif self._sensor_obj is not None:  # an exact set: sensed = truth
            lu_truth = self._laws_update

            def lu(m, p):
                sapp(m)
                lu_truth(m, p)
        isfinite = math.isfinite
        last_pilot, ptuple = None, None
        tel0 = self._fold_telemetry() if has_tel else None  # held before this run
        k0 = self._step_index
        for i in range(n):
            vals = mv()
            meas = mk(vals)
            pilot = fixed if fixed is not None else pnow(meas)
            app(vals)
            if pilot is not last_pilot:
                ptuple = (pilot.pitch_stick, pilot.roll_stick, pilot.pedal, pilot.throttle_lever)
                last_pilot = pilot
            papp(ptuple)
            if stop is not None and stop(meas):
                if recording_sensed:
                    sapp(sensors(meas) if sensors is not None else meas)
                capp(self._merged_rec)
                break
            if has_laws:
                lu(meas, pilot)
            elif recording_sensed:
                sapp(sensors(meas) if sensors is not None else meas)
            capp(self._merged_rec)
            wout(pilot)
            run()
            self._step_index += 1
            if not i % check_every and not isfinite(vals[1] + vals[11] + vals[15]):
                raise SimulationError(f"non-finite state at t = {vals[0]:.4f} s (alpha, speed or altitude)")
        rec = make_record(rows, prow, crow, [])
        if has_tel:
            tlog, self._tlog = self._tlog, []
            rec = rec.with_columns(telemetry_columns(len(rows), k0, tel0, tlog, taken=rec.keys()))
            self._telemetry = telemetry_state(tel0, tlog)
        if srow and len(srow) == len(rec):
            rec = with_sensed(rec, srow)
        return rec
