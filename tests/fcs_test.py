"""Flight control system of the JSBSim aircraft, flown in JSBSim directly.

Every test starts from the approach trim (600 m, 95 m/s, gear up, canard 0;
BUILDUP.md §12), holds the trim surfaces through the external-law interface
for a few frames (the law's integrator tracks them) and then hands over to
the conventional law, as ``scripts/approach_doublet.xml`` does.
"""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

from dlc import paths  # noqa: E402
from dlc.airframe import fcs  # noqa: E402

FT = 0.3048
RATE_HZ = 120
#: approach trim, gear up, canard 0 (BUILDUP.md §12)
TRIM_ALPHA_DEG = 6.49
TRIM_ELEVATOR_DEG = 1.348
TRIM_THROTTLE = 0.0975


def _root() -> Path:
    return paths.jsbsim_root()


def _fdm(throttle: float = TRIM_THROTTLE, alpha_offset_deg: float = 0.0, hand_over: bool = True):
    """The aircraft at the approach trim, conventional law flying after 0.1 s
    (``hand_over=False``: the trim surfaces stay held by the external interface)."""
    f = jsbsim.FGFDMExec(str(_root()), None)
    f.set_debug_level(0)
    assert f.load_model("admire")
    f.set_dt(1.0 / RATE_HZ)
    f["ic/h-sl-ft"] = 600.0 / FT
    f["ic/vt-fps"] = 95.0 / FT
    f["ic/alpha-deg"] = TRIM_ALPHA_DEG + alpha_offset_deg
    f["ic/gamma-deg"] = 0.0
    f["gear/gear-cmd-norm"] = 0.0
    f["gear/gear-pos-norm"] = 0.0
    f["fcs/throttle-cmd-norm"] = throttle
    f["fcs/ext/pitch-engage"] = 1.0
    f["fcs/ext/canard-cmd-deg"] = 0.0
    f["fcs/ext/elevator-cmd-deg"] = TRIM_ELEVATOR_DEG
    f.run_ic()
    f["propulsion/set-running"] = -1
    if hand_over:
        for _ in range(12):
            f.run()
        f["fcs/ext/pitch-engage"] = 0.0
    return f


def _run(f, seconds: float, props: dict) -> dict:
    out = {k: [] for k in props}
    for _ in range(int(round(seconds * RATE_HZ))):
        f.run()
        for k, p in props.items():
            out[k].append(f[p])
    return {k: np.asarray(v) for k, v in out.items()}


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
                                dict(alpha_limiter_gain_per_s=0.0)])
def test_config_rejects_bad_values(kw):
    name = next(iter(kw))
    with pytest.raises(ValueError, match=name):
        fcs.FcsConfig(**kw)


def test_variant_a_changes_only_multiplied_gains():
    a, b = fcs.fcs_xml(fcs.FcsConfig(variant="A")), fcs.fcs_xml()
    assert a != b
    assert a.count("\n") == b.count("\n")


# --------------------------------------------------------------------------- conventional law
def test_pitch_stick_step_settles_on_the_commanded_rate():
    f = _fdm()
    f["fcs/elevator-cmd-norm"] = -0.1  # 10 % aft stick: 8 N pull
    r = _run(f, 6.0, {"q": "velocities/q-rad_sec", "qc": "fcs/conv/q-cmd-radps"})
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
    theta0 = f["attitude/theta-deg"]
    r = _run(f, 60.0, {"theta": "attitude/theta-deg", "q": "velocities/q-rad_sec", "phi": "attitude/phi-deg",
                       "alpha": "aero/alpha-deg"})
    assert np.max(np.abs(r["theta"] - theta0)) < 1.0
    assert np.max(np.abs(r["q"][-RATE_HZ * 10:])) < math.radians(0.1)
    assert np.max(np.abs(r["phi"])) < 0.5
    assert np.all(np.isfinite(r["alpha"]))


def test_full_aft_stick_keeps_alpha_below_the_limiter_limit():
    f = _fdm(throttle=0.78)
    limit_deg = math.degrees(f["fcs/conv/alpha-max-rad"])
    assert 15.0 < limit_deg <= 28.0
    f["fcs/elevator-cmd-norm"] = -1.0
    r = _run(f, 6.0, {"alpha": "aero/alpha-deg", "qs": "fcs/conv/q-stick-radps"})
    assert r["qs"][-1] == pytest.approx(math.radians(0.285104 * 80.0), rel=1e-3)
    assert r["alpha"].max() < limit_deg + 0.5
    assert r["alpha"].max() > limit_deg - 1.5, "limiter too conservative: alpha stays far below its limit"


def test_alpha_trim_output_is_the_x0_schedule():
    f = _fdm()
    # FCS.md §7: 6.62 deg at M 0.281 / 600 m; the sensed Mach at 95 m/s is 0.281
    assert f["fcs/conv/alpha-trim-deg"] == pytest.approx(6.62, abs=0.05)


# --------------------------------------------------------------------------- external interface
def test_external_pitch_command_replaces_the_law_and_limits_still_hold():
    f = _fdm()
    f["fcs/ext/canard-cmd-deg"] = 40.0      # beyond +25
    f["fcs/ext/elevator-cmd-deg"] = -40.0   # beyond -28.72
    f["fcs/ext/pitch-engage"] = 1.0
    r = _run(f, 1.5, {"c": "fcs/canard-pos-deg", "cl": "fcs/canard-left-pos-deg",
                      "e": "fcs/elevator-pos-deg", "eli": "fcs/elevon-left-inner-pos-deg",
                      "at": "fcs/conv/alpha-trim-deg"})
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
    f["fcs/ext/canard-cmd-deg"] = 2.0
    f["fcs/ext/elevator-cmd-deg"] = 3.0
    f["fcs/ext/pitch-engage"] = 1.0
    _run(f, 1.0, {})
    assert f["fcs/canard-pos-deg"] == pytest.approx(2.0, abs=1e-3)
    assert f["fcs/elevator-pos-deg"] == pytest.approx(3.0, abs=1e-3)
    # back to the trim surfaces, then let the law fly: its command starts where the external one was
    f["fcs/ext/canard-cmd-deg"] = 0.0
    f["fcs/ext/elevator-cmd-deg"] = TRIM_ELEVATOR_DEG
    _run(f, 1.0, {})
    assert f["fcs/conv/elevator-cmd-deg"] == pytest.approx(TRIM_ELEVATOR_DEG, abs=0.3)
    before = f["fcs/elevator-sym-cmd-deg"]
    f["fcs/ext/pitch-engage"] = 0.0
    f.run()
    assert abs(f["fcs/elevator-sym-cmd-deg"] - before) < 0.5


def test_external_lateral_and_rudder_commands_respect_limits():
    f = _fdm()
    f["fcs/ext/pitch-engage"] = 1.0  # symmetric part fixed, so each elevon = ±aileron command
    f["fcs/ext/elevator-cmd-deg"] = 0.0
    f["fcs/ext/lateral-engage"] = 1.0
    f["fcs/ext/aileron-cmd-deg"] = 60.0
    f["fcs/ext/rudder-cmd-deg"] = -60.0
    r = _run(f, 1.0, {"lo": "fcs/elevon-left-outer-pos-deg", "ro": "fcs/elevon-right-outer-pos-deg",
                      "rud": "fcs/rudder-pos-deg"})
    assert r["lo"].max() <= 28.72 + 1e-9 and r["lo"][-1] == pytest.approx(28.72, abs=0.05)
    assert r["ro"].min() >= -28.72 - 1e-9 and r["ro"][-1] == pytest.approx(-28.72, abs=0.05)
    assert r["rud"].min() >= -30.0 - 1e-9 and r["rud"][-1] == pytest.approx(-30.0, abs=0.05)
    assert (np.abs(np.diff(r["rud"])) * RATE_HZ).max() <= 100.0 * (1 + 1e-6)
    assert (np.abs(np.diff(r["lo"])) * RATE_HZ).max() <= 56.0 * (1 + 1e-6)


def test_external_throttle_replaces_the_pilot_throttle():
    f = _fdm()
    f["fcs/ext/throttle-engage"] = 1.0
    f["fcs/ext/throttle-cmd-norm"] = 0.5
    _run(f, 10.0, {})
    assert f["fcs/throttle-pos-norm"] == pytest.approx(0.5, abs=0.01)  # 2 s lag: 5 time constants
    f["fcs/ext/throttle-engage"] = 0.0
    _run(f, 10.0, {})
    assert f["fcs/throttle-pos-norm"] == pytest.approx(TRIM_THROTTLE, abs=0.01)


# --------------------------------------------------------------------------- bare airframe
def test_bare_airframe_time_to_double():
    """Surfaces held at trim (external interface engaged throughout): a 0.3 deg alpha
    disturbance diverges with a time to double of 0.6–0.8 s (BUILDUP.md §12: 0.69 s)."""
    f = _fdm(alpha_offset_deg=0.3, hand_over=False)
    r = _run(f, 2.5, {"q": "velocities/q-rad_sec", "e": "fcs/elevator-pos-deg"})
    assert np.all(np.abs(r["e"] - TRIM_ELEVATOR_DEG) < 1e-6)  # no feedback reaches the surfaces
    t = (np.arange(len(r["q"])) + 1) / RATE_HZ
    sel = (t > 1.0) & (t < 2.5)  # the stable root (-2.7/s) has died out
    slope = np.polyfit(t[sel], np.log(np.abs(r["q"][sel])), 1)[0]
    t2 = math.log(2.0) / slope
    assert 0.6 <= t2 <= 0.8, f"time to double {t2:.3f} s"


# --------------------------------------------------------------------------- stock script
def test_stock_script_exits_zero():
    exe = shutil.which("jsbsim")
    assert exe, "the jsbsim command line program is not installed"
    root = _root()
    res = subprocess.run([exe, "--root", str(root), "--script", str(root / "scripts" / "approach_doublet.xml")],
                         cwd=root, capture_output=True, timeout=120)
    assert res.returncode == 0, res.stderr.decode(errors="replace")[-2000:]


def test_stock_script_stays_stable_and_in_the_envelope():
    root = _root()
    f = jsbsim.FGFDMExec(str(root), None)
    f.set_debug_level(0)
    assert f.load_script(str(root / "scripts" / "approach_doublet.xml"))
    f.run_ic()
    theta0 = f["attitude/theta-deg"]
    alpha, h, v, theta = [], [], [], []
    while f.run():
        alpha.append(f["aero/alpha-deg"])
        h.append(f["position/h-sl-meters"])
        v.append(f["velocities/vt-fps"] * FT)
        theta.append(f["attitude/theta-deg"])
    assert f["simulation/sim-time-sec"] == pytest.approx(30.0, abs=0.02)
    alpha, h, v, theta = map(np.asarray, (alpha, h, v, theta))
    assert np.all((alpha > 0.0) & (alpha < 15.0))
    assert np.all((h > 500.0) & (h < 700.0))
    assert np.all((v > 85.0) & (v < 105.0))
    assert abs(theta[-1] - theta0) < 1.5  # attitude held after the doublet
