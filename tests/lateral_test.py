"""Lateral law: roll-rate command, wings level, track hold in a crosswind.

Unit checks without JSBSim, and short runs on the nonlinear aircraft
(30–40 s of simulated time each, well under a second of wall time).
"""

import dataclasses
import math

import numpy as np
import pytest

from dlc.analysis.linear_sim import LinearTrim, measurement_from_linear
from dlc.laws.base import Law, PilotInput
from dlc.laws.lateral import LateralConfig, LateralLaw, wrap_pi


def meas0(**kw):
    m = measurement_from_linear(0.0, np.zeros(3), np.zeros(2), LinearTrim())
    return dataclasses.replace(m, **kw)


def test_protocol_and_wrap():
    law = LateralLaw()
    assert isinstance(law, Law) and law.rate_hz == 120.0
    assert wrap_pi(math.radians(350)) == pytest.approx(math.radians(-10))


def test_unit_signs():
    """Right stick -> positive aileron (rolls right); β > 0 (wind from the
    right) -> negative rudder (TE right, nose right into the wind)."""
    law = LateralLaw()
    law.reset(meas0())
    c = law.update(meas0(), PilotInput(roll_stick=0.5))
    assert c.aileron_rad > 0
    law2 = LateralLaw()
    law2.reset(meas0())
    c2 = law2.update(meas0(beta_rad=math.radians(2.0)), PilotInput())
    assert c2.rudder_rad < 0


def test_track_error_banks_towards_the_track():
    law = LateralLaw()
    law.reset(meas0())
    law.set_track(math.radians(10.0))  # track to the right of the current one
    for _ in range(10):
        c = law.update(meas0(), PilotInput())
    assert law.phi_cmd > 0 and c.aileron_rad > 0
    law.set_track(math.radians(-170.0))  # the short way round is to the left
    law.update(meas0(), PilotInput())
    assert law.phi_cmd < 0


def test_nan_holds_and_limits():
    law = LateralLaw()
    law.reset(meas0())
    c1 = law.update(meas0(), PilotInput(roll_stick=1.0))
    c2 = law.update(meas0(p_radps=float("nan")), PilotInput(roll_stick=1.0))
    assert c2 == c1 and law.invalid_count == 1
    for _ in range(200):
        c = law.update(meas0(), PilotInput(roll_stick=1.0, pedal=1.0))
    assert abs(c.aileron_rad) <= math.radians(law.config.aileron_max_deg) + 1e-12
    assert abs(c.rudder_rad) <= math.radians(law.config.rudder_max_deg) + 1e-12


@pytest.mark.parametrize("kw", [dict(hold="course"), dict(k_track_per_s=0.0), dict(bank_max_deg=90.0),
                                dict(rate_hz=11.0), dict(roll_rate_max_dps=float("inf"))])
def test_config_validation(kw):
    with pytest.raises(ValueError) as e:
        LateralConfig(**kw)
    assert next(iter(kw)) in str(e.value)


# ---------------------------------------------------------------- nonlinear aircraft


def _fly(pilot, duration_s, wind_east_mps=0.0):
    from dlc.flight import build_laws
    from dlc.sim import InitialConditions, Simulator

    sim = Simulator()
    trim = sim.trim(InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, heading_deg=0.0, gear_down=False))
    sim.set_laws(build_laws("conventional", sim, trim))  # XML pitch law + auto-throttle + lateral
    if wind_east_mps:
        from dlc.study.disturbances import set_wind

        set_wind(sim, 0.0, wind_east_mps, 0.0)
    t0 = sim.time_s
    sim.set_pilot(lambda m: pilot(m.t_s - t0))
    rec = sim.run(duration_s)
    return {**{k: np.asarray(rec[k]) for k in rec.keys()}, "t": np.asarray(rec["t_s"]) - t0}


def test_roll_command_release_levels_and_holds_track():
    r = _fly(lambda t: PilotInput(roll_stick=0.3 if 2.0 <= t < 4.0 else 0.0), 30.0)
    t = r["t"]
    p_cmd = math.radians(0.3 * 90.0)
    rolling = (t > 3.0) & (t < 4.0)
    assert np.mean(r["p_radps"][rolling]) == pytest.approx(p_cmd, rel=0.25)  # roll rate follows the stick
    assert np.max(r["phi_rad"]) > math.radians(20.0)
    late = t > 15.0
    assert np.max(np.abs(np.degrees(r["phi_rad"][late]))) < 1.0  # wings level
    trk = np.degrees(r["track_rad"][late])
    assert np.ptp(trk) < 0.5  # track captured and held
    assert 3.0 < trk[-1] < 90.0  # a right turn happened before the capture
    assert np.degrees(r["lat_track_ref_rad"][-1]) == pytest.approx(trk[-1], abs=0.5)


def test_holds_ground_track_in_crosswind():
    """5 m/s crosswind from the east switched on at the start: the ground
    track stays north, the aircraft crabs into the wind by atan(5/95)."""
    r = _fly(lambda t: PilotInput(), 40.0, wind_east_mps=-5.0)  # air moving west = wind from the east
    t = r["t"]
    late = t > 20.0
    assert np.max(np.abs(np.degrees(wrap_track(r["track_rad"][late])))) < 0.3
    crab = np.degrees(r["psi_rad"][late])
    assert np.mean(crab) == pytest.approx(math.degrees(math.atan2(5.0, 95.0)), abs=0.5)  # nose right, into the wind
    assert np.max(np.abs(r["east_m"])) < 10.0  # little drift off the line
    assert np.max(np.abs(np.degrees(r["beta_rad"][late]))) < 0.5


def wrap_track(a):
    return np.arctan2(np.sin(a), np.cos(a))


def _reference_update(law, meas, pilot):
    """LateralLaw.update as it was written before the bound constants (issue 10): the
    configuration read and the constants computed on every call (the reference)."""
    from dlc.laws.base import Commands

    cfg = law.config
    chi_of = (lambda m: m.track_rad) if cfg.hold == "track" else (lambda m: m.psi_rad)
    vals = (meas.p_radps, meas.r_radps, meas.phi_rad, meas.beta_rad, meas.alpha_rad, meas.speed_mps, chi_of(meas))
    if not all(math.isfinite(v) for v in vals):
        law.invalid_count += 1
        return Commands(aileron_rad=float(law.aileron), rudder_rad=float(law.rudder))
    stick = pilot.roll_stick if math.isfinite(pilot.roll_stick) else 0.0
    stick = min(max(stick, -1.0), 1.0)
    pmax = math.radians(cfg.roll_rate_max_dps)
    phi = meas.phi_rad
    if abs(stick) > cfg.stick_deadband:
        law.mode = "roll"
        p_cmd = stick * pmax
    else:
        if law.mode == "roll":
            law.mode = "level"
        if law.mode == "level":
            law.phi_cmd = 0.0
            if abs(math.degrees(phi)) < cfg.capture_bank_deg and abs(math.degrees(meas.p_radps)) < cfg.capture_rate_dps:
                law.mode = "hold"
                law.track_ref_rad = wrap_pi(chi_of(meas))
        if law.mode == "hold":
            err = wrap_pi(law.track_ref_rad - chi_of(meas))
            bmax = math.radians(cfg.bank_max_deg)
            law.phi_cmd = min(max(cfg.k_track_per_s * err, -bmax), bmax)
        p_cmd = min(max(cfg.k_bank_per_s * (law.phi_cmd - phi), -pmax), pmax)
    law.p_cmd = p_cmd
    a = math.exp(-law.dt_s / 0.25)
    law.p_ref = a * law.p_ref + (1 - a) * p_cmd
    e_p = law.p_ref - meas.p_radps
    u_p = cfg.groll * e_p - cfg.fg * p_cmd + law.roll_integral
    bd = LateralLaw._beta_dot_est(meas)
    aw = math.exp(-law.dt_s / 5.0)
    law.wo_state = aw * law.wo_state + (1 - aw) * bd
    bd_wo = bd - law.wo_state
    pedal = pilot.pedal if math.isfinite(pilot.pedal) else 0.0
    beta_cmd = -math.radians(cfg.pedal_beta_deg) * min(max(pedal, -1.0), 1.0)
    u_b = cfg.gbeta * (beta_cmd - meas.beta_rad) - cfg.dgbeta * bd_wo + cfg.gari * u_p
    amax, rmax = math.radians(cfg.aileron_max_deg), math.radians(cfg.rudder_max_deg)
    law.aileron = min(max(0.5 * u_p, -amax), amax)
    law.rudder = min(max(0.5 * u_b, -rmax), rmax)
    if cfg.roll_integral_gain_per_s > 0.0 and not meas.weight_on_wheels and law.mode != "roll":
        pushing = (0.5 * u_p >= amax and e_p > 0.0) or (0.5 * u_p <= -amax and e_p < 0.0)
        if not pushing:
            imax = 2.0 * math.radians(cfg.roll_integral_max_deg)
            law.roll_integral = min(max(law.roll_integral + law.dt_s * cfg.roll_integral_gain_per_s * e_p, -imax), imax)
    return Commands(aileron_rad=float(law.aileron), rudder_rad=float(law.rudder))


@pytest.mark.parametrize("hold", ["track", "heading"])
def test_update_equals_the_straightforward_law_bit_for_bit(hold):
    """3000 updates of random states and inceptors (rolls, releases, captures, limits, the
    aileron on its stop, weight on wheels, NaN/inf in the state and the inceptors, slow
    speeds): commands, state and telemetry equal the straightforward implementation."""
    from dlc.laws.base import Measurement

    rng = np.random.default_rng(7)
    cfg = LateralConfig(hold=hold, aileron_max_deg=5.0)
    fast, ref = LateralLaw(cfg), LateralLaw(cfg)
    names = [f.name for f in dataclasses.fields(Measurement)]
    base = dict.fromkeys(names, 0.0) | {"speed_mps": 90.0, "alpha_rad": 0.1, "weight_on_wheels": False}
    m0 = Measurement(**base)
    fast.reset(m0)
    ref.reset(m0)
    special = [math.nan, math.inf, -math.inf]
    modes = set()
    for k in range(3000):
        v = dict(base, p_radps=rng.normal(0, 0.3), r_radps=rng.normal(0, 0.1), phi_rad=rng.normal(0, 0.4) * (k % 300 < 150),
                 beta_rad=rng.normal(0, 0.05), alpha_rad=rng.normal(0.1, 0.05), track_rad=rng.uniform(-4, 4),
                 psi_rad=rng.uniform(-4, 4), speed_mps=rng.choice([0.5, 90.0, 95.0]), weight_on_wheels=bool(k % 97 == 0))
        if k % 211 == 0:
            v[rng.choice(["p_radps", "phi_rad", "speed_mps", "track_rad", "psi_rad"])] = rng.choice(special)
        stick = rng.choice([0.0, 0.01, rng.normal(0, 0.5), 1.5, -2.0, math.nan]) if k % 40 < 20 else 0.0
        pedal = rng.choice([0.0, rng.normal(0, 0.5), 3.0, math.inf])
        m, pi = Measurement(**v), PilotInput(roll_stick=float(stick), pedal=float(pedal))
        a, b = fast.update(m, pi), _reference_update(ref, m, pi)
        assert a == b, k
        assert fast.telemetry() == ref.telemetry() and fast.invalid_count == ref.invalid_count, k
        assert (fast.mode, fast.wo_state, fast.p_ref) == (ref.mode, ref.wo_state, ref.p_ref), k
        modes.add(fast.mode)
    assert modes == {"roll", "level", "hold"} and fast.invalid_count > 5 and fast.roll_integral != 0.0
