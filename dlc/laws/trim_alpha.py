"""Trim-alpha smoothing for the DLC laws (thesis §4.4.1).

The DLC laws control Δα = α − α_trim, where α_trim comes from the
conventional law running in parallel. The thesis smooths α_trim with a
moving average over the last 2000 samples (16.66 s at 120 Hz) so that rapid
changes of α_trim under large stick inputs do not disturb the attitude.

:class:`MovingAverage` is that filter: a ring buffer with a running sum, O(1)
per sample. The running sum is recomputed exactly (``math.fsum`` over the
buffer) once every ``window`` updates, so rounding errors cannot accumulate
while the amortised cost stays O(1).
"""

from __future__ import annotations

import math

import numpy as np

#: the thesis' window: 2000 samples = 16.66 s at 120 Hz (§4.4.1)
DEFAULT_WINDOW = 2000


def check_window(window, name: str = "trim_alpha_window") -> None:
    """Raise ValueError naming ``name`` unless ``window`` is an integer number of
    samples in [1, 1e7] (bools refused)."""
    if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or not 1 <= window <= 10**7:
        raise ValueError(f"{name} must be an integer in [1, 1e7] samples, got {window!r}")


class MovingAverage:
    """Moving average over the last ``window`` samples, O(1) per update.

    Parameters
    ----------
    window : int
        Number of samples averaged (≥ 1). Default 2000 (thesis §4.4.1).
    bound : float
        Samples with ``|x| > bound`` are treated like non-finite ones (held, counted): one
        finite but absurd sample (1e300 from a broken unit) would otherwise stay in the
        average for a whole window. Default ∞ (no bound).

    Notes
    -----
    :meth:`reset` fills the whole window with one value (the filter starts in
    steady state at the trim). Calling :meth:`update` before :meth:`reset`
    resets with the first sample. A non-finite sample is not stored: the
    filter holds its value and counts it in :attr:`invalid_count`.

    Examples
    --------
    >>> avg = MovingAverage(window=4)
    >>> avg.reset(0.0)
    >>> avg.update(4.0)
    1.0
    """

    def __init__(self, window: int = DEFAULT_WINDOW, bound: float = math.inf):
        check_window(window, "window")
        if not (isinstance(bound, (int, float)) and not isinstance(bound, bool) and bound > 0.0):
            raise ValueError(f"bound must be a number > 0, got {bound!r}")
        self.window = int(window)
        self.bound = float(bound)
        self._buf = [0.0] * self.window  # Python floats: the average stays a float (no NumPy scalars downstream)
        self._sum = 0.0
        self._i = 0
        self._since_resum = 0
        self._ready = False
        self.invalid_count = 0

    @property
    def value(self) -> float:
        """Current average (NaN before the first sample)."""
        return self._sum / self.window if self._ready else float("nan")

    def reset(self, x: float) -> None:
        """Fill the window with ``x`` (must be finite and within ``bound``)."""
        x = float(x)
        if not (math.isfinite(x) and -self.bound <= x <= self.bound):
            raise ValueError(f"x must be finite and within ±{self.bound:g} to reset the moving average, got {x}")
        self._buf = [x] * self.window
        self._sum = x * self.window
        self._i = 0
        self._since_resum = 0
        self._ready = True

    def update(self, x: float) -> float:
        """Push one sample and return the average of the last ``window`` samples."""
        x = float(x)
        if not (math.isfinite(x) and -self.bound <= x <= self.bound):
            self.invalid_count += 1
            return self.value
        if not self._ready:
            self.reset(x)
            return self.value
        i = self._i
        buf = self._buf
        self._sum += x - buf[i]
        buf[i] = x
        i += 1
        self._i = 0 if i == self.window else i
        self._since_resum += 1
        if self._since_resum >= self.window:  # guard against float drift, amortised O(1)
            self._sum = math.fsum(self._buf)
            self._since_resum = 0
        return self._sum / self.window
