"""The travel of the pilot's inceptors (:class:`~dlc.laws.base.PilotInput` fields) and its check."""

from __future__ import annotations

import math

from dlc.laws.base import PilotInput

#: travel of each PilotInput field (in field order): name, lower stop, upper stop
PILOT_RANGES = (("pitch_stick", -1.0, 7.0 / 6.0), ("roll_stick", -1.0, 1.0), ("pedal", -1.0, 1.0),
                ("throttle_lever", 0.0, 1.0))
_PITCH_MAX = PILOT_RANGES[0][2]
if tuple(r[0] for r in PILOT_RANGES) != ("pitch_stick", "roll_stick", "pedal", "throttle_lever") or any(
        (lo, hi) != (-1.0, 1.0) for _, lo, hi in PILOT_RANGES[1:3]) or PILOT_RANGES[3][1:] != (0.0, 1.0):
    raise ImportError("PILOT_RANGES changed: update LivePilotGuard.sanitize's fast path")


def check_pilot(p: PilotInput, t_s: float) -> None:
    """ValueError naming the field and its travel unless every field of ``p`` is finite and inside it."""
    for name, lo, hi in PILOT_RANGES:
        v = getattr(p, name)
        try:
            ok = math.isfinite(v) and lo - 1e-12 <= v <= hi + 1e-12
        except TypeError:
            ok = False
        if not ok:
            raise ValueError(f"PilotInput.{name} = {v!r} at t = {t_s:.4f} s is outside the allowed range [{lo:g}, {hi:g}]")


class PilotInputError(RuntimeError):
    """A live pilot returned a non-finite input and ``Simulator.pilot_invalid == "error"``."""


class PilotInputWarning(RuntimeWarning):
    """A live pilot returned a non-finite input (held at the last valid value)."""


class LivePilotGuard:
    """A live pilot's input made safe, field by field (:data:`PILOT_RANGES`): a non-finite
    or None field holds its last valid value (counted in :attr:`invalid_count`; a
    :class:`PilotInputWarning` once, or :class:`PilotInputError` with ``mode = "error"``),
    a value beyond the travel is clipped to the stop (counted in :attr:`clipped_count`)."""

    def __init__(self, mode: str = "hold"):
        self.mode = mode
        self.invalid_count = 0
        self.clipped_count = 0
        self.last_valid = PilotInput()

    def sanitize(self, pi: PilotInput, t_s: float) -> PilotInput:
        """``pi`` made safe (the same object when every field is a float inside its travel)."""
        a, b, c, d = pi.pitch_stick, pi.roll_stick, pi.pedal, pi.throttle_lever
        if (type(a) is float and type(b) is float and type(c) is float and type(d) is float
                and -1.0 <= a <= _PITCH_MAX and -1.0 <= b <= 1.0 and -1.0 <= c <= 1.0 and 0.0 <= d <= 1.0):
            self.last_valid = pi  # the fast path: nothing to hold or clip (NaN and ±inf fail the tests)
            return pi
        last = self.last_valid
        vals = []
        changed = False
        for name, lo, hi in PILOT_RANGES:
            v = getattr(pi, name)
            try:
                v = float(v)
            except (TypeError, ValueError):
                v = math.nan
            if not math.isfinite(v):
                self._invalid(name, getattr(pi, name), t_s)
                v = getattr(last, name)
                changed = True
            elif v < lo or v > hi:
                self.clipped_count += 1
                v = lo if v < lo else hi
                changed = True
            vals.append(v)
        if changed:
            pi = PilotInput(*vals)
        self.last_valid = pi
        return pi

    def _invalid(self, name: str, value, t_s: float) -> None:
        if self.mode == "error":
            raise PilotInputError(f"pilot callable returned {name} = {value!r} at t = {t_s:.4f} s (not finite)")
        if self.invalid_count == 0:
            import warnings

            warnings.warn(f"pilot callable returned {name} = {value!r} at t = {t_s:.4f} s; held at the "
                          "last valid value (counted in pilot_invalid_count; pilot_invalid = 'error' refuses it)",
                          PilotInputWarning, stacklevel=4)
        self.invalid_count += 1
