"""NaN injected into every Measurement field for 0.5 s during a γ step: the LQ and MPC laws keep finite
commands inside the limits and recover (γ reaches the commanded change, internal state finite).

Issue 12 survivor: a NaN in a measured field other than α froze a law's integrator forever.
Flown on the BUILDUP §12 linear model (no JSBSim), so the test is cheap.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dlc.analysis.linear_sim import simulate_linear
from dlc.laws.base import Measurement, PilotInput, SurfaceLimits
from dlc.laws.lq import LQLaw, design_lq
from dlc.laws.mpc import MPCConfig, MPCLaw
from dlc.linear_model import LinearModel, pitch_model

A = [[-0.8378, 0.9704], [3.5242, -0.8461]]
B = [[-0.0191, -0.3236], [3.3765, -6.9129]]
MODEL = LinearModel(A, B, ("alpha_rad", "q_radps"), ("canard_rad", "elevator_rad"))
FLOAT_FIELDS = [f.name for f in dataclasses.fields(Measurement) if f.name not in ("t_s", "weight_on_wheels")]
T_ON, T_NAN, NAN_S, DURATION = 1.0, 4.0, 0.5, 16.0


def _law(kind):
    return LQLaw(design_lq(MODEL)) if kind == "lq" else MPCLaw(MODEL, MPCConfig())


def _fly(kind, field=None):
    law = _law(kind)

    def hook(m):
        if field is not None and T_NAN <= m.t_s < T_NAN + NAN_S:
            return dataclasses.replace(m, **{field: float("nan")})
        return m

    rec = simulate_linear(pitch_model(MODEL), law, lambda t: PilotInput(pitch_stick=1.0 if t >= T_ON else 0.0),
                          DURATION, measurement_hook=hook)
    return law, rec


@pytest.fixture(scope="module")
def clean():
    return {k: _fly(k)[1] for k in ("lq", "mpc")}


def _check_finite_and_limited(rec, field):
    lim = SurfaceLimits()
    for k in ("canard_cmd_rad", "elevator_cmd_rad"):
        assert np.all(np.isfinite(rec[k])), (field, k)
    assert np.all(rec["canard_cmd_rad"] >= lim.lower_rad[0] - 1e-9) and np.all(rec["canard_cmd_rad"] <= lim.upper_rad[0] + 1e-9)
    assert np.all(rec["elevator_cmd_rad"] >= lim.lower_rad[1] - 1e-9) and np.all(rec["elevator_cmd_rad"] <= lim.upper_rad[1] + 1e-9)


@pytest.mark.parametrize("kind", ["lq", "mpc"])
def test_nan_in_every_field_in_turn_then_recovery(kind):
    """Fast: one flight, each field NaN for 0.25 s in turn (then 6 s clean): γ still reaches the step."""
    law = _law(kind)
    t0, w = 2.0, 0.25

    def hook(m):
        i = int((m.t_s - t0) // (2 * w)) if m.t_s >= t0 else -1
        if 0 <= i < len(FLOAT_FIELDS) and (m.t_s - t0) % (2 * w) < w:
            return dataclasses.replace(m, **{FLOAT_FIELDS[i]: float("nan")})
        return m

    T = t0 + 2 * w * len(FLOAT_FIELDS) + 6.0
    rec = simulate_linear(pitch_model(MODEL), law, lambda t: PilotInput(pitch_stick=1.0 if t >= T_ON else 0.0),
                          T, measurement_hook=hook)
    _check_finite_and_limited(rec, "every field")
    g = np.degrees(rec["gamma_rad"] - rec["gamma_rad"][0])
    assert abs(g[-1] - 3.0) < 0.05, g[-1]
    # the law kept flying during the sequence (θ held near its engage value by the DLC law)
    assert np.max(np.abs(np.degrees(rec["theta_rad"] - rec["theta_rad"][0]))) < 1.0


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["lq", "mpc"])
@pytest.mark.parametrize("field", FLOAT_FIELDS)
def test_nan_in_any_measured_field_then_recovery(kind, field, clean):
    law, rec = _fly(kind, field)
    _check_finite_and_limited(rec, field)
    # recovered: the γ step completes like the clean run (integrators not frozen or poisoned)
    g = np.degrees(rec["gamma_rad"] - rec["gamma_rad"][0])
    g_clean = np.degrees(clean[kind]["gamma_rad"] - clean[kind]["gamma_rad"][0])
    assert abs(g[-1] - g_clean[-1]) < 0.05, (field, g[-1], g_clean[-1])
    assert abs(g[-1] - 3.0) < 0.1, (field, g[-1])
    # and still responds: after the NaN window the commands change with the state (not a frozen hold)
    after = rec["t_s"] > T_NAN + NAN_S + 0.5
    assert np.ptp(rec["elevator_cmd_rad"][after]) > 1e-5 or abs(g[-1] - 3.0) < 0.01
    tel = law.telemetry() if hasattr(law, "telemetry") else {}
    for k, v in tel.items():
        if isinstance(v, float):
            assert math.isfinite(v) or "residual" in k or "solve" in k, (field, k, v)


# ---------------------------------------------------------------- property: Measurement → Commands
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_LQ_DESIGN = design_lq(MODEL)
_MPC_DESIGN = None


def _mpc():
    global _MPC_DESIGN
    from dlc.laws.mpc import design_mpc

    if _MPC_DESIGN is None:
        _MPC_DESIGN = design_mpc(MODEL, MPCConfig())
    return MPCLaw(_MPC_DESIGN)
_any_float = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                       st.sampled_from([0.0, 1e307, -1e307, 1e-300, 3.0, -3.0]))
_meas_seq = st.lists(st.fixed_dictionaries({}, optional={f: _any_float for f in FLOAT_FIELDS}), min_size=1, max_size=6)
_stick = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([-1.0, 0.0, 1.0]))


def _base_meas(t):
    from dlc.analysis.linear_sim import LinearTrim, measurement_from_linear

    return measurement_from_linear(t, np.zeros(3), np.zeros(2), LinearTrim())


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # 1e307 inputs overflow inside; the output is checked
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(kind=st.sampled_from(["lq", "mpc"]), seq=_meas_seq, sticks=st.lists(_stick, min_size=6, max_size=6))
def test_any_measurement_gives_finite_limited_commands(kind, seq, sticks):
    law = LQLaw(_LQ_DESIGN) if kind == "lq" else _mpc()
    law.reset(_base_meas(0.0))
    lim = SurfaceLimits()
    for i, changes in enumerate(seq):
        m = dataclasses.replace(_base_meas((i + 1) / law.rate_hz), **changes)
        c = law.update(m, PilotInput(pitch_stick=sticks[i]))
        for v, lo, hi in ((c.canard_rad, lim.lower_rad[0], lim.upper_rad[0]),
                          (c.elevator_rad, lim.lower_rad[1], lim.upper_rad[1])):
            assert math.isfinite(v) and lo - 1e-9 <= v <= hi + 1e-9, (kind, changes, v)


@pytest.mark.parametrize("kind", ["lq", "mpc"])
@pytest.mark.parametrize("field", ["theta_rad", "gamma_rad", "q_radps", "alpha_rad", "alpha_trim_rad"])
def test_one_absurd_finite_sample_then_the_law_still_reaches_the_step(field, kind):
    """One sample of 1e300 (finite, absurd: a broken sensor) in θ, γ, q or α must not enter the
    LQ law's integrator (it would stay there for good; the MPC law's estimator likewise), nor
    α_trim's moving average (where it would stay for a whole window):
    Δγ still reaches the commanded 3° ± 0.1."""
    law = _law(kind)
    hit = []

    def hook(m):
        if not hit and m.t_s >= T_NAN:
            hit.append(m.t_s)
            return dataclasses.replace(m, **{field: 1e300})
        return m

    rec = simulate_linear(pitch_model(MODEL), law, lambda t: PilotInput(pitch_stick=1.0 if t >= T_ON else 0.0),
                          DURATION, measurement_hook=hook)
    assert hit
    _check_finite_and_limited(rec, field)
    g = np.degrees(rec["gamma_rad"] - rec["gamma_rad"][0])
    assert abs(g[-1] - 3.0) < 0.1, (field, g[-1])
    if field == "alpha_trim_rad":  # held by the moving average, which stays at the trim
        assert law.alpha_trim.invalid_count >= 1 and abs(law.alpha_trim.value) < 0.5
    elif kind == "lq":
        assert law.invalid_count >= 1 and np.all(np.isfinite(law.xi))


def test_plausible_bounds():
    from dlc.laws.base import plausible

    m = Measurement(**(dict.fromkeys(FLOAT_FIELDS, 0.0) | {"t_s": 0.0, "weight_on_wheels": False,
                                                         "alpha_rad": 0.1, "theta_rad": 0.1}))
    assert plausible(m)
    for f, v in [("alpha_rad", 2.0), ("theta_rad", -1.6), ("gamma_rad", 1e300), ("q_radps", 6.0),
                 ("q_radps", float("nan")), ("theta_rad", float("inf"))]:
        assert not plausible(dataclasses.replace(m, **{f: v})), (f, v)


def test_moving_average_holds_samples_beyond_its_bound():
    from dlc.laws.trim_alpha import MovingAverage

    avg = MovingAverage(window=4, bound=1.5)
    avg.reset(0.1)
    for x in (1e300, -2.0, float("nan"), float("inf")):
        assert avg.update(x) == pytest.approx(0.1)
    assert avg.invalid_count == 4
    assert avg.update(1.5) == pytest.approx((3 * 0.1 + 1.5) / 4)  # the bound itself is a valid sample
    with pytest.raises(ValueError, match="bound"):
        MovingAverage(window=4, bound=0.0)
    with pytest.raises(ValueError, match="within"):
        avg.reset(2.0)
