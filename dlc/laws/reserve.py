"""Canard authority reserve of the LQ law (issue 9 item 4; docs/faults.md §9).

The LQ law's canard command is the sum of the pilot's reference, the gust
feedforward and the state feedback that balances the unstable airframe in pitch.
The γ-reference governor and the gust-feedforward limit of :mod:`dlc.laws.lq` keep
headroom against the first two; in severe turbulence the *feedback* alone drives the
canard onto its stop, where the pitch balance is lost. :class:`CanardReserve` is a
prioritised split of the total demand ``[δc, δe]``: the canard is kept inside its
travel less ``reserve_deg``; the pitching moment of the part beyond it is moved to the
elevator (same moment, from the design model's pitch-acceleration row
``M_δc δc + M_δe δe``), so pitch balance keeps priority over the direct lift (the lift
of the moved part is lost while it lasts). Inside the soft limits it does nothing:
the law is today's law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from dlc.laws.base import check_fields

import numpy as np


@dataclass(frozen=True)
class CanardReserveConfig:
    """Attributes
    ----------
    enabled : apply the reserve (False: today's law)
    reserve_deg : canard travel kept free of the steady demand at each stop [deg], [0, 10]
        (3°: at 56 °/s about 50 ms of canard motion, the rate the feedback uses in
        severe turbulence)
    """

    enabled: bool = True
    reserve_deg: float = field(default=3.0, metadata={"range": (0.0, 10.0)})

    def __post_init__(self):
        check_fields(self)


class CanardReserve:
    """The split, per update: :meth:`apply` ``u = [δc, δe]`` [rad] → ``[δc', δe']``.

    Parameters
    ----------
    m_canard, m_elevator : pitch acceleration per rad of canard / elevator (the ``q``
        row of the design model's B) [1/s² per rad]; same-moment transfer
        Δδe = (M_δc / M_δe) · Δδc
    limits : :class:`dlc.laws.base.SurfaceLimits`
    config : :class:`CanardReserveConfig`

    Attributes
    ----------
    active : the last :meth:`apply` moved part of the demand
    moved_rad : canard demand moved to the elevator in the last :meth:`apply` [rad]
    """

    def __init__(self, m_canard: float, m_elevator: float, limits, config: CanardReserveConfig | None = None):
        self.config = config if config is not None else CanardReserveConfig()
        if not isinstance(self.config, CanardReserveConfig):
            raise ValueError(f"config must be a CanardReserveConfig, got {type(self.config).__name__}")
        if not (math.isfinite(m_canard) and math.isfinite(m_elevator) and m_elevator != 0.0):
            raise ValueError(f"m_canard, m_elevator must be finite and m_elevator non-zero, got {m_canard!r}, {m_elevator!r}")
        self.ratio = float(m_canard) / float(m_elevator)
        r = math.radians(self.config.reserve_deg)
        self.c_lo, self.c_hi = float(limits.lower_rad[0]) + r, float(limits.upper_rad[0]) - r
        self.e_lo, self.e_hi = float(limits.lower_rad[1]), float(limits.upper_rad[1])
        self.active = False
        self.moved_rad = 0.0

    @classmethod
    def from_model(cls, model, limits, config: CanardReserveConfig | None = None) -> "CanardReserve":
        """From a 3-state design model (states α, q, θ; inputs canard, elevator)."""
        B = np.asarray(model.B, dtype=float)
        return cls(float(B[1, 0]), float(B[1, 1]), limits, config)

    def apply(self, u: np.ndarray) -> np.ndarray:
        """:meth:`apply_scalar` on a 2-vector ``u`` (returned as it is when the reserve is not active)."""
        c2, e2 = self.apply_scalar(float(u[0]), float(u[1]))
        return np.array([c2, e2]) if self.active else u

    def apply_scalar(self, c: float, e: float) -> tuple[float, float]:
        """``(δc, δe)`` [rad] → ``(δc', δe')``: the canard beyond its soft limit is moved back to
        it and the elevator takes over the pitching moment (the per-step form)."""
        self.active, self.moved_rad = False, 0.0
        if not self.config.enabled or self.c_lo <= c <= self.c_hi:
            return c, e
        target = self.c_hi if c > self.c_hi else self.c_lo
        dc = c - target
        e2 = e + self.ratio * dc
        e2 = self.e_lo if e2 < self.e_lo else self.e_hi if e2 > self.e_hi else e2
        # the elevator cannot take it all: the canard keeps the rest (the reserve is for that)
        rest = dc - (e2 - e) / self.ratio if self.ratio != 0.0 else dc
        c2 = target + rest
        self.active, self.moved_rad = True, c - c2
        return c2, e2
