import numpy as np
import pytest

from dlc.laws.trim_alpha import MovingAverage


def test_equals_numpy_mean_over_window():
    rng = np.random.default_rng(1)
    w = 50
    avg = MovingAverage(window=w)
    x0 = 0.11
    avg.reset(x0)
    hist = [x0] * w
    for x in rng.normal(0.1, 0.02, size=537):
        v = avg.update(x)
        hist.append(x)
        assert v == pytest.approx(np.mean(hist[-w:]), abs=1e-14)


def test_default_window_and_step_response():
    avg = MovingAverage()
    assert avg.window == 2000
    avg.reset(0.0)
    for k in range(1000):
        v = avg.update(1.0)
    assert v == pytest.approx(0.5)  # half the window filled with the step
    for k in range(1000):
        v = avg.update(1.0)
    assert v == pytest.approx(1.0)


def test_no_float_drift():
    avg = MovingAverage(window=7)
    avg.reset(0.0)
    rng = np.random.default_rng(2)
    for x in rng.normal(0, 1e3, size=20000):
        avg.update(x)
    for _ in range(7):
        v = avg.update(0.1)
    assert v == pytest.approx(0.1, abs=1e-11)


def test_o1_work_per_update(monkeypatch):
    """O(1) amortised: the only O(window) operation (the exact re-sum) runs
    once per ``window`` updates, whatever the window (counted, not timed)."""
    import dlc.laws.trim_alpha as ta

    calls = []
    real = ta.math.fsum

    def counting_fsum(x):
        calls.append(len(x))
        return real(x)

    monkeypatch.setattr(ta.math, "fsum", counting_fsum)
    for w in (10, 1000):
        calls.clear()
        avg = MovingAverage(window=w)
        avg.reset(0.0)
        n = 20000
        for k in range(n):
            avg.update(0.001 * k)
        assert len(calls) == n // w  # one re-sum per window of updates
        assert sum(calls) == (n // w) * w  # total re-sum work = n, i.e. O(1) per update


def test_nonfinite_is_held_and_counted():
    avg = MovingAverage(window=3)
    avg.reset(1.0)
    assert avg.update(float("nan")) == pytest.approx(1.0)
    assert avg.invalid_count == 1


def test_update_before_reset_and_validation():
    avg = MovingAverage(window=3)
    assert avg.update(2.0) == pytest.approx(2.0)
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="window"):
            MovingAverage(window=bad)
    with pytest.raises(ValueError):
        avg.reset(float("inf"))
