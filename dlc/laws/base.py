"""The records that flow through the loop: measurement → law → commands.

Data flows one way: JSBSim state → :class:`Measurement` (built by
``dlc.sim``) → law → :class:`Commands` → ``dlc.sim`` writes the external-law
properties → JSBSim. Laws never import JSBSim.

Axes and units (SI, radians) follow the JSBSim/flight-mechanics conventions:
body x forward, y right, z down; angles positive by the right-hand rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True, slots=True)
class Measurement:
    """One sample of the aircraft state as the laws see it.

    Attributes
    ----------
    t_s : simulation time [s]
    alpha_rad : angle of attack [rad], positive nose up relative to the airflow
    beta_rad : sideslip [rad], positive wind from the right
    q_radps, p_radps, r_radps : body pitch/roll/yaw rates [rad/s]
    theta_rad : pitch attitude [rad], positive nose up
    phi_rad : bank angle [rad], positive right wing down
    psi_rad : true heading [rad], 0 = north, positive clockwise
    gamma_rad : flight-path angle [rad] (relative to the ground), positive climbing
    track_rad : ground track [rad], 0 = north, positive clockwise
    speed_mps : true airspeed [m/s]
    ground_speed_mps : ground speed [m/s]
    mach : Mach number [-]
    qbar_pa : dynamic pressure [Pa]
    altitude_m : altitude above mean sea level [m]
    altitude_agl_m : height above ground level [m]
    vertical_speed_mps : rate of climb [m/s], positive up
    north_m, east_m : position relative to the initial position [m]
    nz_g : normal load factor [g], 1 in level flight
    alpha_trim_rad : the conventional law's alpha_trim [rad] (running in parallel)
    canard_rad : symmetric canard position [rad], positive trailing edge down
    elevator_rad : symmetric elevon position [rad], positive trailing edge down
    throttle_norm : throttle position [0..1]
    weight_on_wheels : True when any main gear touches the ground
    """

    t_s: float
    alpha_rad: float
    beta_rad: float
    q_radps: float
    p_radps: float
    r_radps: float
    theta_rad: float
    phi_rad: float
    psi_rad: float
    gamma_rad: float
    track_rad: float
    speed_mps: float
    ground_speed_mps: float
    mach: float
    qbar_pa: float
    altitude_m: float
    altitude_agl_m: float
    vertical_speed_mps: float
    north_m: float
    east_m: float
    nz_g: float
    alpha_trim_rad: float
    canard_rad: float
    elevator_rad: float
    throttle_norm: float
    weight_on_wheels: bool


@dataclass(frozen=True, slots=True)
class PilotInput:
    """The pilot's inceptors, normalised.

    Attributes
    ----------
    pitch_stick : [-1, +7/6]; +1 = full aft (pull, nose/flight path up) at the
        soft stop, up to +7/6 at the hard stop (extra aft travel, delta mode),
        -1 = full forward. 0 = neutral.
    roll_stick : [-1, 1]; +1 = full right.
    pedal : [-1, 1]; +1 = full right pedal (nose right).
    throttle_lever : [0, 1]; used when no auto-throttle is engaged.
    """

    pitch_stick: float = 0.0
    roll_stick: float = 0.0
    pedal: float = 0.0
    throttle_lever: float = 0.0


@dataclass(frozen=True, slots=True)
class Commands:
    """What a law commands. ``None`` = this law does not command that input
    (the conventional JSBSim FCS keeps it, or another law sets it).

    Attributes
    ----------
    canard_rad : symmetric canard command [rad], positive trailing edge down
    elevator_rad : symmetric elevator command (all four elevons) [rad], TED positive
    aileron_rad : differential elevon command [rad]; positive = left elevons
        trailing edge down, right up (rolls right)
    rudder_rad : rudder command [rad], positive trailing edge left (nose left)
    throttle_norm : throttle command [0..1]
    """

    canard_rad: float | None = None
    elevator_rad: float | None = None
    aileron_rad: float | None = None
    rudder_rad: float | None = None
    throttle_norm: float | None = None

    def merged(self, other: "Commands") -> "Commands":
        """Fields of ``other`` that are not ``None`` override this record's."""
        return Commands(
            *(
                o if o is not None else s
                for s, o in zip(
                    (self.canard_rad, self.elevator_rad, self.aileron_rad, self.rudder_rad, self.throttle_norm),
                    (other.canard_rad, other.elevator_rad, other.aileron_rad, other.rudder_rad, other.throttle_norm),
                )
            )
        )


@runtime_checkable
class Law(Protocol):
    """A control law in the loop.

    ``rate_hz`` must divide the 120 Hz base rate (120, 60, 40, 30, ...). The
    simulator calls :meth:`update` at that rate and holds the returned
    commands between updates. ``telemetry`` (optional) returns a flat dict of
    floats that the simulator records each update (names with units; the values
    are kept as returned and converted with ``float`` when the run's record is
    built, so they must be immutable numbers, not arrays the law changes later).
    """

    name: str
    rate_hz: float

    def reset(self, meas: Measurement) -> None:
        """Initialise internal states at the trimmed condition ``meas``."""

    def update(self, meas: Measurement, pilot: PilotInput) -> Commands:
        """One step of the law."""


def check_number(name: str, value, lo: float, hi: float, lo_open: bool = False) -> None:
    """Raise ValueError naming ``name`` and the allowed range unless ``value`` is a
    finite real number (not a bool) in [lo, hi] (or (lo, hi] with ``lo_open``)."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok:
        ok = (value > lo if lo_open else value >= lo) and value <= hi
    if not ok:
        raise ValueError(f"{name} must be a finite number in {'(' if lo_open else '['}{lo:g}, {hi:g}], got {value!r}")


#: the simulation loop's base rate [Hz]; every law's rate must divide it
BASE_RATE_HZ = 120.0


def check_fields(obj, prefix: str | None = None) -> None:
    """The one configuration check: raise ``ValueError`` naming ``prefix.field``, its range
    and unit unless every field of the frozen dataclass ``obj`` that carries
    ``metadata={"range": (lo, hi)}`` (optional ``"unit"``, ``"integer": True``) holds a
    finite number (not a bool) in [lo, hi] — an integer value when the default is an
    ``int`` or ``"integer"`` is set; a field whose default is a bool must be a bool; a
    ranged field named ``rate_hz`` must also divide :data:`BASE_RATE_HZ`."""
    import dataclasses

    prefix = type(obj).__name__ if prefix is None else prefix
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if isinstance(f.default, bool):
            if not isinstance(v, bool):
                raise ValueError(f"{prefix}.{f.name} must be true or false, got {v!r}")
            continue
        if "range" not in f.metadata:
            continue
        lo, hi = f.metadata["range"]
        unit = f.metadata.get("unit")
        integer = f.metadata.get("integer", isinstance(f.default, int))
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and lo <= v <= hi
        if ok and integer:
            ok = float(v).is_integer()
        if not ok:
            raise ValueError(f"{prefix}.{f.name} = {v!r} out of range; allowed {lo:g} … {hi:g}"
                             + (" (an integer)" if integer else "") + (f" [{unit}]" if unit else ""))
        if f.name == "rate_hz":
            check_rate_hz(v, f"{prefix}.rate_hz")


def check_rate_hz(rate_hz, name: str = "rate_hz") -> None:
    """Raise ValueError unless ``rate_hz`` is a positive rate that divides 120 Hz."""
    ok = isinstance(rate_hz, (int, float)) and not isinstance(rate_hz, bool) and rate_hz > 0 and math.isfinite(rate_hz)
    if ok:
        n = BASE_RATE_HZ / rate_hz
        ok = abs(n - round(n)) < 1e-9 and round(n) >= 1
    if not ok:
        raise ValueError(f"{name} must divide {BASE_RATE_HZ:g} Hz (120, 60, 40, 30, 24, 20, ...), got {rate_hz!r}")


#: plausibility bounds of the measured longitudinal states a law integrates (:func:`plausible`):
#: |α| ≤ 90°, |θ| and |γ| ≤ 90° (the Euler / flight-path angle range), |q| ≤ 5 rad/s (≈ 290 °/s)
PLAUSIBLE_BOUNDS = {"alpha_rad": math.pi / 2, "theta_rad": math.pi / 2, "gamma_rad": math.pi / 2, "q_radps": 5.0}


def plausible(meas: Measurement) -> bool:
    """True if α, θ, γ and q of ``meas`` are finite and within :data:`PLAUSIBLE_BOUNDS`.

    A law skips (holds its output and integrators on) a sample that is not:
    one finite but absurd value (1e300 from a broken sensor) must not enter
    an integrator, where it would stay for good."""
    for name, bound in PLAUSIBLE_BOUNDS.items():
        v = getattr(meas, name)
        if not -bound <= v <= bound:  # False for NaN too
            return False
    return True


def ground_alpha_rad(meas: Measurement) -> float:
    """Angle of attack of the velocity over the ground [rad].

    atan(w_b / u_b) of the inertial velocity (ground speed along the track,
    vertical speed) rotated into body axes (3-2-1 Euler angles ψ, θ, φ), as
    JSBSim defines α for the air velocity. In still air it equals the air-data
    α; α − α_ground is the wind's part of the angle of attack (used by the gust
    alleviation of the LQ and MPC laws). NaN when the ground velocity does not
    point forwards (u_b ≤ 0) or is not finite.
    """
    vh = meas.ground_speed_mps
    if not all(math.isfinite(v) for v in (vh, meas.track_rad, meas.vertical_speed_mps, meas.phi_rad,
                                          meas.theta_rad, meas.psi_rad)):
        return math.nan  # math.cos(inf) raises: a non-finite angle is "not available", as documented
    vn, ve, vd = vh * math.cos(meas.track_rad), vh * math.sin(meas.track_rad), -meas.vertical_speed_mps
    cph, sph = math.cos(meas.phi_rad), math.sin(meas.phi_rad)
    cth, sth = math.cos(meas.theta_rad), math.sin(meas.theta_rad)
    cps, sps = math.cos(meas.psi_rad), math.sin(meas.psi_rad)
    u_b = cth * cps * vn + cth * sps * ve - sth * vd
    w_b = (cph * sth * cps + sph * sps) * vn + (cph * sth * sps - sph * cps) * ve + cph * cth * vd
    if not (math.isfinite(u_b) and math.isfinite(w_b)) or u_b <= 0.0:
        return math.nan
    return math.atan2(w_b, u_b)


@dataclass(frozen=True)
class SurfaceLimits:
    """Position and rate limits of the symmetric canard and elevator
    (thesis §2.2; ``docs/interface.md``).

    Attributes
    ----------
    canard_min_deg, canard_max_deg : canard travel [deg], TED positive (−50 … +25)
    elevator_min_deg, elevator_max_deg : elevator travel [deg] (±28.72)
    rate_dps : rate limit of both surfaces [deg/s] (56)
    """

    canard_min_deg: float = -50.0
    canard_max_deg: float = 25.0
    elevator_min_deg: float = -28.72
    elevator_max_deg: float = 28.72
    rate_dps: float = 56.0

    def __post_init__(self):
        for name in ("canard_min_deg", "canard_max_deg", "elevator_min_deg", "elevator_max_deg", "rate_dps"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ValueError(f"{name} must be a finite number [deg or deg/s], got {v!r}")
        if not self.canard_min_deg < self.canard_max_deg:
            raise ValueError(f"canard_min_deg ({self.canard_min_deg}) must be < canard_max_deg ({self.canard_max_deg})")
        if not self.elevator_min_deg < self.elevator_max_deg:
            raise ValueError(
                f"elevator_min_deg ({self.elevator_min_deg}) must be < elevator_max_deg ({self.elevator_max_deg})"
            )
        if not 0.0 < self.rate_dps <= 1000.0:
            raise ValueError(f"rate_dps must be in (0, 1000] deg/s, got {self.rate_dps}")
        # computed once (the laws read them on every update); the properties hand out copies
        object.__setattr__(self, "_lower_rad", np.radians([self.canard_min_deg, self.elevator_min_deg]))
        object.__setattr__(self, "_upper_rad", np.radians([self.canard_max_deg, self.elevator_max_deg]))

    @property
    def lower_rad(self) -> np.ndarray:
        """[canard, elevator] lower position limits [rad] (a new array each time)."""
        return self._lower_rad.copy()

    @property
    def upper_rad(self) -> np.ndarray:
        """[canard, elevator] upper position limits [rad] (a new array each time)."""
        return self._upper_rad.copy()

    @property
    def rate_radps(self) -> float:
        """Rate limit [rad/s]."""
        return math.radians(self.rate_dps)


def slots_constructor(cls):
    """A positional constructor ``mk(v0, v1, ...) -> cls`` for a frozen ``slots=True``
    dataclass that fills the slots through their descriptors, skipping the frozen
    ``__init__`` (which goes through ``object.__setattr__`` per field). The result is
    an ordinary, equal, frozen instance; no defaults, no checks: for the per-step hot
    paths (:class:`Measurement` in the loop, :class:`Commands`, :class:`PilotInput`)."""
    import dataclasses

    names = [f.name for f in dataclasses.fields(cls)]
    args = ", ".join(f"v{i}" for i in range(len(names)))
    binds = ", ".join(f"_s{i}=_setters[{i}]" for i in range(len(names)))
    body = "".join(f"    _s{i}(o, v{i})\n" for i in range(len(names)))
    src = f"def make({args}, *, _new=object.__new__, _C=_cls, {binds}):\n    o = _new(_C)\n{body}    return o\n"
    ns = {"_setters": [cls.__dict__[n].__set__ for n in names], "_cls": cls}
    exec(src, ns)  # noqa: S102 - generated from the dataclass field names only
    make = ns["make"]
    make.__doc__ = f"Positional fast constructor of {cls.__name__} ({', '.join(names)})."
    return make


def _measurement_factory():
    """A constructor ``mk(values) -> Measurement`` about twice as fast as
    ``Measurement(*values)``: it fills the slots through their descriptors
    (the frozen dataclass's ``__init__`` goes through ``object.__setattr__``
    per field). The result is an ordinary, equal, frozen Measurement."""
    import dataclasses

    setters = [Measurement.__dict__[f.name].__set__ for f in dataclasses.fields(Measurement)]
    args = ", ".join(f"_s{i}=_setters[{i}]" for i in range(len(setters)))
    body = "".join(f"    _s{i}(o, v[{i}])\n" for i in range(len(setters)))
    src = f"def make_measurement(v, _new=object.__new__, _M=Measurement, {args}):\n    o = _new(_M)\n{body}    return o\n"
    ns = {"_setters": setters, "Measurement": Measurement}
    exec(src, ns)  # noqa: S102 - generated from the dataclass field names only
    return ns["make_measurement"]


#: ``make_measurement(values_tuple) -> Measurement`` (fast path of the loop and the sensors)
make_measurement = _measurement_factory()
