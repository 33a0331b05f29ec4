"""Flight control system of the JSBSim aircraft, flown in JSBSim directly.

Every test starts from the approach trim (600 m, 95 m/s, gear up, canard 0;
BUILDUP.md §12), holds the trim surfaces through the external-law interface
for a few frames (the law's integrator tracks them) and then hands over to
the conventional law, as ``scripts/approach_doublet.xml`` does.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

from dlc import paths  # noqa: E402
from dlc import properties as P  # noqa: E402
from dlc.airframe import fcs  # noqa: E402

from jsbsim_approach import (FT, RATE_HZ, TRIM_ALPHA_DEG, TRIM_ELEVATOR_DEG, TRIM_THROTTLE,  # noqa: E402
                             approach_fdm, run_props)


def _root() -> Path:
    return paths.jsbsim_root()


def _fdm(throttle: float = TRIM_THROTTLE, alpha_offset_deg: float = 0.0, hand_over: bool = True, settle: bool = True):
    """The aircraft at the approach trim, conventional law flying from 0.1 s, returned
    once the hand-back fade is over (``hand_over=False``: the trim surfaces stay held
    by the external interface; ``settle=False``: returned right at the hand-back)."""
    f = approach_fdm(throttle=throttle, alpha_offset_deg=alpha_offset_deg)
    if hand_over:
        for _ in range(12):
            f.run()
        f[P.EXT_PITCH_ENGAGE.name] = 0.0
        # the hand-back fader takes the trim surfaces over to the law's own selector line
        for _ in range(int(round((fcs.FcsConfig().handback_fade_s + 0.5) * RATE_HZ)) if settle else 0):
            f.run()
    return f


_run = run_props


# --------------------------------------------------------------------------- generator
def test_committed_xml_matches_generator():
    text = (paths.source_data_dir().parent / "Systems" / "admire-fcs.xml").read_text(encoding="utf-8")
    assert text == fcs.fcs_xml(), "admire-fcs.xml drifted from dlc.airframe.fcs: regenerate it"


def test_write_creates_system_file(tmp_path):
    (p,) = fcs.write(tmp_path)
    assert p == tmp_path / "Systems" / "admire-fcs.xml"
    assert "<system name=\"admire-fcs\">" in p.read_text(encoding="utf-8")


@pytest.mark.parametrize("kw", [dict(variant="B"), dict(ari_sign=0.5), dict(computer_delay_s=-0.01),
                                dict(alpha_limiter="hard"), dict(alpha_max_cap_deg=45.0),
                                dict(alpha_limiter_gain_per_s=0.0), dict(limiter_alpha_dot_gain=-1.0),
                                dict(limiter_damping_band_deg=20.0), dict(limiter_gamma_ff=1.5),
                                dict(limiter_gain_qbar_exponent=3.0), dict(low_speed_gain_max=0.5),
                                dict(low_speed_mach=0.0), dict(canard_excess_gain=-1.0)])
def test_config_rejects_bad_values(kw):
    name = next(iter(kw))
    with pytest.raises(ValueError, match=name):
        fcs.FcsConfig(**kw)


def test_missing_fcs_table_is_named(tmp_path, monkeypatch):
    monkeypatch.setattr(paths, "source_data_dir", lambda: tmp_path)
    with pytest.raises(FileNotFoundError, match="fcs_misc"):
        fcs.fcs_xml()


def test_variant_a_changes_only_multiplied_gains():
    a, b = fcs.fcs_xml(fcs.FcsConfig(variant="A")), fcs.fcs_xml()
    assert a != b
    assert a.count("\n") == b.count("\n")


@pytest.mark.parametrize("config", [fcs.FcsConfig(variant="A", ari_sign=-1.0), fcs.FcsConfig(alpha_limiter="admire"),
                                    fcs.FcsConfig(computer_delay_s=0.0)], ids=["variant-A", "admire-limiter", "no-delay"])
def test_other_configurations_load_and_fly(tmp_path, monkeypatch, config):
    src = _root() / "aircraft" / "admire"
    dst = tmp_path / "aircraft" / "admire"
    for sub in ("Systems", "Engines"):
        shutil.copytree(src / sub, dst / sub)
    shutil.copy(src / "admire.xml", dst / "admire.xml")
    fcs.write(dst, config)
    monkeypatch.setattr(sys.modules[__name__], "_root", lambda: tmp_path)
    f = _fdm()
    theta0 = f[P.THETA_RAD.name]
    f[P.ELEVATOR_CMD_NORM.name] = -0.1
    r = _run(f, 4.0, {"q": P.Q_RADPS.name, "qc": P.CONV_Q_CMD_RADPS.name})
    assert r["q"][-1] == pytest.approx(r["qc"][-1], rel=0.1)
    f[P.ELEVATOR_CMD_NORM.name] = 0.0
    r = _run(f, 6.0, {"q": P.Q_RADPS.name, "theta": P.THETA_RAD.name})
    assert np.max(np.abs(r["q"][-RATE_HZ:])) < math.radians(0.2)
    assert math.degrees(r["theta"][-1] - theta0) > 3.0  # the step pitched the aircraft up and it holds


# --------------------------------------------------------------------------- conventional law
def test_pitch_stick_step_settles_on_the_commanded_rate():
    f = _fdm()
    f[P.ELEVATOR_CMD_NORM.name] = -0.1  # 10 % aft stick: 8 N pull
    r = _run(f, 6.0, {"q": P.Q_RADPS.name, "qc": P.CONV_Q_CMD_RADPS.name})
    qc = r["qc"][-1]
    assert qc == pytest.approx(math.radians(0.285104 * 8.0), rel=1e-3)  # FCS.md §2.1 gradient
    t = np.arange(len(r["q"])) / RATE_HZ
    late = r["q"][t >= 4.0]
    assert np.all(np.abs(late - qc) < 0.05 * qc), "pitch rate not settled within 5 % after 4 s"
    assert r["q"].max() < 1.25 * qc, "overshoot above 25 %"
    # 50 % of the command within 0.3 s (crisp pitch-rate command, FCS.md §8)
    assert np.argmax(r["q"] > 0.5 * qc) / RATE_HZ < 0.3


def test_stick_centred_holds_attitude_for_60_s():
    f = _fdm()
    theta0 = math.degrees(f[P.THETA_RAD.name])
    r = _run(f, 60.0, {"theta": P.THETA_RAD.name, "q": P.Q_RADPS.name, "phi": P.PHI_RAD.name,
                       "alpha": P.ALPHA_RAD.name})
    r = {k: np.degrees(v) if k != "q" else v for k, v in r.items()}
    assert np.max(np.abs(r["theta"] - theta0)) < 1.0
    assert np.max(np.abs(r["q"][-RATE_HZ * 10:])) < math.radians(0.1)
    assert np.max(np.abs(r["phi"])) < 0.5
    assert np.all(np.isfinite(r["alpha"]))


def test_full_aft_stick_keeps_alpha_below_the_limiter_limit():
    f = _fdm(throttle=0.78)
    limit_deg = math.degrees(f[P.CONV_ALPHA_MAX_RAD.name])
    assert 15.0 < limit_deg <= 28.0
    f[P.ELEVATOR_CMD_NORM.name] = -1.0
    r = _run(f, 6.0, {"alpha": P.ALPHA_RAD.name, "qs": P.CONV_Q_STICK_RADPS.name})
    r["alpha"] = np.degrees(r["alpha"])
    assert r["qs"][-1] == pytest.approx(math.radians(0.285104 * 80.0), rel=1e-3)
    assert r["alpha"].max() < limit_deg + 0.5
    assert r["alpha"].max() > limit_deg - 1.5, "limiter too conservative: alpha stays far below its limit"


@pytest.mark.parametrize("throttle", [TRIM_THROTTLE, 0.78], ids=["trim-throttle", "throttle-0.78"])
def test_full_aft_stick_held_30_s_keeps_alpha_at_the_limit(throttle):
    """Full aft stick held for 30 s from the approach trim (docs/fcs.md §2): the
    aircraft zooms, bleeds its speed (to ~23 m/s at the trim throttle, where the
    elevons and the canard both reach their nose-down limits) and goes over;
    alpha never passes the limit by more than 0.5 deg, the aircraft does not
    depart, and alpha sits at the limit at the end."""
    f = _fdm(throttle=throttle)
    limit_deg = math.degrees(f[P.CONV_ALPHA_MAX_RAD.name])
    f[P.ELEVATOR_CMD_NORM.name] = -1.0
    r = _run(f, 30.0, {"alpha": P.ALPHA_RAD.name, "v": P.VT_FPS.name, "theta": P.THETA_RAD.name,
                       "canard": P.CANARD_POS_DEG.name, "h": P.H_SL_M.name})
    alpha = np.degrees(r["alpha"])
    v = r["v"] * FT
    t = (np.arange(len(alpha)) + 1) / RATE_HZ
    assert np.all(np.isfinite(alpha))
    assert alpha.max() < limit_deg + 0.5
    assert alpha.max() > limit_deg - 1.5, "limiter too conservative"
    assert np.all(alpha[t > 3.0] > 10.0), "alpha dropped away from the limit (oscillation or departure)"
    assert np.all(np.abs(alpha[t > 25.0] - limit_deg) < 1.5), "alpha not held near the limit at the end"
    assert v.min() > 15.0 and r["h"].min() > 300.0
    assert math.degrees(r["theta"].max()) > 50.0  # it did zoom: the case is a real low-speed test
    if throttle == TRIM_THROTTLE:
        assert v.min() < 35.0
        # the canard takes over when the elevons saturate nose-down (daisy chain)
        assert r["canard"].min() < -20.0


def test_full_aft_stick_alpha_passes_the_limit_only_without_nose_down_authority():
    """Throttle 0.2: the zoom ends near 21 m/s with the nose still 50 deg up. Alpha
    stays within 0.5 deg of the limit until the elevons and the canard are both at
    their nose-down limits (no control left: the 'as long as it is controllable'
    of the issue); then it overshoots by a few degrees, recovers, and holds."""
    # the documented case starts the pull at the hand-back; this regime (no nose-down control
    # left) is sensitive to the start: 1.5 s later the peak is 28 deg (docs/fcs.md §4)
    f = _fdm(throttle=0.2, settle=False)
    limit_deg = math.degrees(f[P.CONV_ALPHA_MAX_RAD.name])
    lo_canard, hi_elevon = fcs.SURFACE_LIMITS["canard"][0], fcs.SURFACE_LIMITS["elevon"][1]
    f[P.ELEVATOR_CMD_NORM.name] = -1.0
    r = _run(f, 30.0, {"alpha": P.ALPHA_RAD.name, "canard": P.CANARD_POS_DEG.name,
                       "elevator": P.ELEVATOR_POS_DEG.name, "v": P.VT_FPS.name})
    alpha = np.degrees(r["alpha"])
    t = (np.arange(len(alpha)) + 1) / RATE_HZ
    saturated = (r["canard"] < lo_canard + 0.5) & (r["elevator"] > hi_elevon - 0.5)
    assert saturated.any(), "the case no longer reaches the end of the nose-down authority"
    first = np.argmax(saturated)
    assert alpha[:first].max() < limit_deg + 0.5
    assert alpha.max() < limit_deg + 4.0  # no departure
    assert np.all(np.abs(alpha[t > 25.0] - limit_deg) < 1.5)


def test_low_speed_schedule_is_off_at_the_approach_point():
    """The dynamic-pressure schedule acts only below M 0.22, so the approach-case law is ADMIRE's."""
    f = _fdm()
    _run(f, 0.5, {})
    assert f[P.CONV_LOW_SPEED_GAIN.name] == pytest.approx(1.0)
    assert f[P.CONV_ELEVATOR_EXCESS_DEG.name] == pytest.approx(0.0)


def test_roll_stick_commands_roll_rate_and_release_holds_bank():
    """Lateral stick: roll-rate command (FCS.md §3); β stays small in the roll (sideslip
    feedback); released, the roll stops and the bank stays."""
    f = _fdm()
    f[P.AILERON_CMD_NORM.name] = 0.3
    r = _run(f, 2.0, {"p": P.P_RADPS.name, "pc": P.CONV_P_CMD_RADPS.name, "beta": P.BETA_RAD.name})
    pc = r["pc"][-1]
    assert math.degrees(pc) > 20.0
    assert np.mean(r["p"][RATE_HZ:]) == pytest.approx(pc, rel=0.15)  # rate follows the command
    f[P.AILERON_CMD_NORM.name] = 0.0
    r2 = _run(f, 4.0, {"p": P.P_RADPS.name, "phi": P.PHI_RAD.name, "beta": P.BETA_RAD.name})
    late = slice(2 * RATE_HZ, None)
    assert np.max(np.abs(r2["p"][late])) < math.radians(1.0)  # stopped within 2 s
    assert math.degrees(r2["phi"][-1]) > 45.0  # bank kept, not rolled back
    assert np.max(np.abs(np.degrees(np.r_[r["beta"], r2["beta"]]))) < 1.0


def test_pedal_pulse_sideslip_is_damped():
    f = _fdm()
    f[P.RUDDER_CMD_NORM.name] = 0.3
    r = _run(f, 1.0, {"beta": P.BETA_RAD.name})
    assert np.max(np.abs(r["beta"])) > math.radians(0.3)  # the pedal does produce sideslip
    f[P.RUDDER_CMD_NORM.name] = 0.0
    r2 = _run(f, 6.0, {"beta": P.BETA_RAD.name, "r": P.R_RADPS.name})
    assert np.max(np.abs(r2["beta"][-RATE_HZ:])) < 0.1 * np.max(np.abs(r["beta"]))
    assert np.max(np.abs(r2["r"][-RATE_HZ:])) < math.radians(0.5)


def test_approach_case_gains_are_scheduled():
    """Gains at the sensed approach point equal the tables' own M 0.281 / 600 m values (FCS.md §7)."""
    import json

    f = _fdm()
    _run(f, 0.5, {})
    d = paths.source_data_dir() / "fcs_tables"
    checks = []
    for fname, props in (("long_qmode_gains", ("kalfa", "kq", "kp", "ki")),
                         ("lateral_gains", ("fg", "groll", "gari", "gbeta", "dgbeta"))):
        ref = json.loads((d / f"{fname}.json").read_text())["value_at_M0.281_h600"]
        checks += [(fcs.schedule_property(k), ref[k]) for k in props]
    sel = json.loads((d / "control_selector.json").read_text())["value_at_M0.281_h600"]
    checks += [(fcs.schedule_property("pitch-to-canard"), sel["pitch_to_each_canard"]),
               (fcs.schedule_property("pitch-to-elevon"), sel["pitch_to_each_elevon"])]
    u0 = json.loads((d / "trim_inputs_u0.json").read_text())["value_at_M0.281_h600"]
    checks.append((fcs.schedule_property("u0-elevon-rad"), math.radians(u0["elevon_each_deg"])))
    for name, want in checks:
        # the schedule moves with the sensed Mach (0.2811 +- 0.0003 here): 1 % tolerance
        assert f[name] == pytest.approx(want, rel=0.01), name


def test_alpha_trim_output_is_the_x0_schedule():
    f = _fdm()
    # FCS.md §7: 6.62 deg at M 0.281 / 600 m; the sensed Mach at 95 m/s is 0.281
    assert f[P.CONV_ALPHA_TRIM_DEG.name] == pytest.approx(6.62, abs=0.05)


@pytest.mark.parametrize("altitude_m, speed_mps", [(600.0, 95.0), (600.0, 135.0), (3000.0, 197.0)])
def test_jsbsim_trim_trims_the_conventional_law_and_it_holds(altitude_m, speed_mps):
    """JSBSim's own full trim moves the pitch trim, which sets the law's integrator."""
    f = jsbsim.FGFDMExec(str(_root()), None)
    f.set_debug_level(0)
    assert f.load_model("admire")
    f[P.IC_H_SL_FT.name] = altitude_m / FT
    f[P.IC_VT_FPS.name] = speed_mps / FT
    f[P.IC_ALPHA_DEG.name] = 5.0
    f[P.IC_GAMMA_DEG.name] = 0.0
    f[P.GEAR_CMD_NORM.name] = 0.0
    f[P.GEAR_POS.name] = 0.0
    f[P.THROTTLE_CMD_NORM.name] = 0.15
    f.run_ic()
    f[P.SET_RUNNING.name] = -1
    f[P.DO_SIMPLE_TRIM.name] = 1  # raises if the trim fails
    # trim-wheel mode: the pitch channel is -1 rad x pitch trim, whatever alpha
    assert f[P.CONV_UQ_RAD.name] == pytest.approx(-f[P.PITCH_TRIM_CMD_NORM.name], rel=1e-6)
    if speed_mps == 95.0:
        assert math.degrees(f[P.ALPHA_RAD.name]) == pytest.approx(TRIM_ALPHA_DEG, abs=0.5)
    theta0 = f[P.THETA_RAD.name]
    r = _run(f, 20.0, {"theta": P.THETA_RAD.name, "q": P.Q_RADPS.name})
    assert np.max(np.abs(np.degrees(r["theta"] - theta0))) < 0.2
    assert np.max(np.abs(r["q"])) < math.radians(0.05)


def test_ground_mode_rotates_on_the_runway_and_the_climb_out_is_stable():
    f = jsbsim.FGFDMExec(str(_root()), None)
    f.set_debug_level(0)
    assert f.load_model("admire")
    f[P.IC_TERRAIN_FT.name] = 0.0
    f[P.IC_H_SL_FT.name] = 1.65 / FT  # wheels on the runway (contacts 1.65 m below the c.g.)
    f[P.IC_VT_FPS.name] = 0.0
    f[P.GEAR_CMD_NORM.name] = 1.0
    f[P.THROTTLE_CMD_NORM.name] = 0.9
    f.run_ic()
    f[P.SET_RUNNING.name] = -1
    liftoff_s = None
    theta, alpha, q = [], [], []
    for k in range(int(40 * RATE_HZ)):
        f.run()
        v = f[P.VT_FPS.name] * FT
        h = f[P.H_AGL_FT.name] * FT
        on_ground = any(f[w.name] > 0.5 for w in P.MAIN_GEAR_WOW)
        if v > 75.0 and h < 30.0:
            f[P.ELEVATOR_CMD_NORM.name] = -0.3  # rotate
        elif h >= 30.0:
            f[P.ELEVATOR_CMD_NORM.name] = 0.0
        if liftoff_s is None and not on_ground and v > 50.0:
            liftoff_s = k / RATE_HZ
        if liftoff_s is not None and k / RATE_HZ > liftoff_s + 10.0:
            theta.append(math.degrees(f[P.THETA_RAD.name]))
            alpha.append(math.degrees(f[P.ALPHA_RAD.name]))
            q.append(math.degrees(f[P.Q_RADPS.name]))
    assert liftoff_s is not None and liftoff_s < 20.0, "no rotation / lift-off with aft stick on the runway"
    assert 5.0 < min(theta) and max(theta) < 45.0
    assert max(np.abs(q)) < 2.0 and max(alpha) < 15.0  # attitude hold in the climb-out


# --------------------------------------------------------------------------- external interface
def test_external_pitch_command_replaces_the_law_and_limits_still_hold():
    f = _fdm()
    f[P.EXT_CANARD_CMD_DEG.name] = 40.0      # beyond +25
    f[P.EXT_ELEVATOR_CMD_DEG.name] = -40.0   # beyond -28.72
    f[P.EXT_PITCH_ENGAGE.name] = 1.0
    r = _run(f, 1.5, {"c": P.CANARD_POS_DEG.name, "cl": P.CANARD_LEFT_POS_DEG.name,
                      "e": P.ELEVATOR_POS_DEG.name, "eli": P.ELEVON_LI_POS_DEG.name,
                      "at": P.CONV_ALPHA_TRIM_DEG.name})
    for k in ("c", "cl"):
        assert r[k].max() <= 25.0 + 1e-9
        assert r[k][-1] == pytest.approx(25.0, abs=0.05)
    for k in ("e", "eli"):
        assert r[k].min() >= -28.72 - 1e-9
        assert r[k][-1] == pytest.approx(-28.72, abs=0.05)
    for k in ("c", "e"):
        rate = np.abs(np.diff(r[k])) * RATE_HZ
        assert rate.max() <= 56.0 * (1 + 1e-6)
        assert rate.max() > 50.0, "the step should drive the surface at its rate limit"
    assert np.all(np.isfinite(r["at"]))  # the conventional law keeps running


def test_external_command_is_followed_exactly_and_hand_back_is_bumpless():
    f = _fdm()
    f[P.EXT_CANARD_CMD_DEG.name] = 2.0
    f[P.EXT_ELEVATOR_CMD_DEG.name] = 3.0
    f[P.EXT_PITCH_ENGAGE.name] = 1.0
    _run(f, 1.0, {})
    assert f[P.CANARD_POS_DEG.name] == pytest.approx(2.0, abs=1e-3)
    assert f[P.ELEVATOR_POS_DEG.name] == pytest.approx(3.0, abs=1e-3)
    # back to the trim surfaces, then let the law fly: its command starts where the external one was
    f[P.EXT_CANARD_CMD_DEG.name] = 0.0
    f[P.EXT_ELEVATOR_CMD_DEG.name] = TRIM_ELEVATOR_DEG
    _run(f, 1.0, {})
    assert f[P.CONV_ELEVATOR_CMD_DEG.name] == pytest.approx(TRIM_ELEVATOR_DEG, abs=0.3)
    before = f[P.ELEVATOR_SYM_CMD_DEG.name]
    f[P.EXT_PITCH_ENGAGE.name] = 0.0
    f.run()
    assert abs(f[P.ELEVATOR_SYM_CMD_DEG.name] - before) < 0.5


def test_external_lateral_and_rudder_commands_respect_limits():
    f = _fdm()
    f[P.EXT_PITCH_ENGAGE.name] = 1.0  # symmetric part fixed, so each elevon = ±aileron command
    f[P.EXT_ELEVATOR_CMD_DEG.name] = 0.0
    f[P.EXT_LATERAL_ENGAGE.name] = 1.0
    f[P.EXT_AILERON_CMD_DEG.name] = 60.0
    f[P.EXT_RUDDER_CMD_DEG.name] = -60.0
    r = _run(f, 1.0, {"lo": P.ELEVON_LO_POS_DEG.name, "ro": P.ELEVON_RO_POS_DEG.name,
                      "rud": P.RUDDER_POS_DEG.name})
    assert r["lo"].max() <= 28.72 + 1e-9 and r["lo"][-1] == pytest.approx(28.72, abs=0.05)
    assert r["ro"].min() >= -28.72 - 1e-9 and r["ro"][-1] == pytest.approx(-28.72, abs=0.05)
    assert r["rud"].min() >= -30.0 - 1e-9 and r["rud"][-1] == pytest.approx(-30.0, abs=0.05)
    assert (np.abs(np.diff(r["rud"])) * RATE_HZ).max() <= 100.0 * (1 + 1e-6)
    assert (np.abs(np.diff(r["lo"])) * RATE_HZ).max() <= 56.0 * (1 + 1e-6)


def test_external_throttle_replaces_the_pilot_throttle():
    f = _fdm()
    f[P.EXT_THROTTLE_ENGAGE.name] = 1.0
    f[P.EXT_THROTTLE_CMD_NORM.name] = 0.5
    _run(f, 10.0, {})
    assert f[P.THROTTLE_POS.name] == pytest.approx(0.5, abs=0.01)  # 2 s lag: 5 time constants
    f[P.EXT_THROTTLE_ENGAGE.name] = 0.0
    _run(f, 10.0, {})
    assert f[P.THROTTLE_POS.name] == pytest.approx(TRIM_THROTTLE, abs=0.01)


# --------------------------------------------------------------------------- bare airframe
def test_bare_airframe_time_to_double():
    """Surfaces held at trim (external interface engaged throughout): a 0.3 deg alpha
    disturbance diverges with a time to double of 0.6–0.8 s (BUILDUP.md §12: 0.69 s)."""
    f = _fdm(alpha_offset_deg=0.3, hand_over=False)
    r = _run(f, 2.5, {"q": P.Q_RADPS.name, "e": P.ELEVATOR_POS_DEG.name})
    assert np.all(np.abs(r["e"] - TRIM_ELEVATOR_DEG) < 1e-6)  # no feedback reaches the surfaces
    t = (np.arange(len(r["q"])) + 1) / RATE_HZ
    sel = (t > 1.0) & (t < 2.5)  # the stable root (-2.7/s) has died out
    slope = np.polyfit(t[sel], np.log(np.abs(r["q"][sel])), 1)[0]
    t2 = math.log(2.0) / slope
    assert 0.6 <= t2 <= 0.8, f"time to double {t2:.3f} s"


# --------------------------------------------------------------------------- stock script
def _jsbsim_exe() -> str | None:
    """The ``jsbsim`` program of this Python's environment (next to ``sys.executable``,
    e.g. a venv not on PATH), else the one on PATH."""
    here = Path(sys.executable).parent
    for name in ("jsbsim", "jsbsim.exe"):
        if (here / name).is_file():
            return str(here / name)
    return shutil.which("jsbsim")


def test_stock_script_exits_zero():
    exe = _jsbsim_exe()
    assert exe, "the jsbsim command line program is not installed"
    root = _root()
    # JSBSim's default debug level (dlc.sim sets JSBSIM_DEBUG=0 in this process's environment)
    env = {k: v for k, v in os.environ.items() if k != "JSBSIM_DEBUG"}
    res = subprocess.run([exe, "--root", str(root), "--script", str(root / "scripts" / "approach_doublet.xml")],
                         cwd=root, capture_output=True, timeout=120, env=env)
    assert res.returncode == 0, res.stderr.decode(errors="replace")[-2000:]
    out = res.stdout.decode(errors="replace")
    assert "BETA" not in out and "will not fly as expected" not in out  # release="PRODUCTION"
    assert "Trim successful" in out and "end state" in out


def test_stock_script_quiet_run_prints_a_screenful():
    """JSBSim's own load echo (every table of the model, ~9600 lines at its default debug
    level 1) is off with JSBSIM_DEBUG=0; what is left is the script's own output."""
    exe = _jsbsim_exe()
    assert exe, "the jsbsim command line program is not installed"
    root = _root()
    res = subprocess.run([exe, "--root", str(root), "--script", str(root / "scripts" / "approach_doublet.xml")],
                         cwd=root, capture_output=True, timeout=120, env={**os.environ, "JSBSIM_DEBUG": "0"})
    assert res.returncode == 0
    out = res.stdout.decode(errors="replace")
    assert "end state" in out and "altitude [m]" in out
    assert len(out.splitlines()) < 120


def test_stock_script_stays_stable_and_in_the_envelope():
    root = _root()
    f = jsbsim.FGFDMExec(str(root), None)
    f.set_debug_level(0)
    assert f.load_script(str(root / "scripts" / "approach_doublet.xml"))
    f.run_ic()
    theta0 = math.degrees(f[P.THETA_RAD.name])
    alpha, h, v, theta = [], [], [], []
    while f.run():
        alpha.append(math.degrees(f[P.ALPHA_RAD.name]))
        h.append(f[P.H_SL_M.name])
        v.append(f[P.VT_FPS.name] * FT)
        theta.append(math.degrees(f[P.THETA_RAD.name]))
    assert f[P.SIM_TIME_S.name] == pytest.approx(30.0, abs=0.02)
    alpha, h, v, theta = map(np.asarray, (alpha, h, v, theta))
    assert np.all((alpha > 0.0) & (alpha < 15.0))
    assert np.all((h > 500.0) & (h < 700.0))
    assert np.all((v > 85.0) & (v < 105.0))
    assert abs(theta[-1] - theta0) < 1.5  # attitude held after the doublet
