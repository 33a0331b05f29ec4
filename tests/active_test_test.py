"""Active actuator test (dlc.laws.monitor ActiveTestSignal / LockIn, docs/faults.md §2b): the test
signal's null space on the ADMIRE build-up, and the lock-in check on synthetic actuators
written independently of the monitor (tests/monitor_test.py's Plant). Pure, no JSBSim."""

import math

import numpy as np
import pytest

from dlc.airframe import aero
from dlc.airframe.build import Airframe
from dlc.airframe.effectiveness import surface_effectiveness
from dlc.laws.monitor import NOMINAL_LIMITS, ActuatorMonitor, ActiveTestSignal, ActiveTestConfig, null_space_pattern

from monitor_test import DT, Plant, full_stick_steps, turbulence_like

SIX = ("canard-left", "canard-right", "elevon-left-inner", "elevon-left-outer", "elevon-right-inner",
       "elevon-right-outer")
_AERO_IN = ("left_canard_deg", "right_canard_deg", "left_inner_elevon_deg", "left_outer_elevon_deg",
            "right_inner_elevon_deg", "right_outer_elevon_deg")


def _aero_moments(deflections_deg):
    """Cm, CN, Cl, Cn of the build-up twin at the approach point with extra surface deflections."""
    rho, v = 1.156, 0.28 * 338.4
    inp = {"altitude_m": 600.0, "mach": 0.28, "V_mps": v, "qbar_Pa": 0.5 * rho * v * v, "alpha_deg": 6.6,
           "beta_deg": 0.0, "p_radps": 0.0, "q_radps": 0.0, "r_radps": 0.0, "rudder_deg": 0.0, "le_flap_deg": 0.0,
           "gear_down": 0, "capture_ratio": 0.245, "alpha_dot_radps": 0.0, "beta_dot_radps": 0.0, "nz_g": 1.0,
           "q_dot_radps2": 0.0}
    for k, d in zip(_AERO_IN, deflections_deg):
        inp[k] = (0.0 if "canard" in k else 1.5) + d
    c = aero.coefficients(inp)
    zc = Airframe().ref_offset_m[2]  # the aerodata reference point 0.15 m above the c.g.: moments about the c.g.
    return np.array([c["Cm"] - zc * c["CT"] / aero.C_REF_M, c["CN"], c["Cl"] + zc * c["CC"] / aero.B_REF_M, c["Cn"]])


def test_test_signal_makes_no_moment_to_first_order():
    """Over a test period, the build-up twin's Cm, CN, Cl, Cn with the test signal differ from
    the trim by a few % of what the same motion of a single surface would make."""
    ts = ActiveTestSignal(ActiveTestConfig(), surface_effectiveness(yaw=True))
    base = _aero_moments([0.0] * 6)
    worst = np.zeros(4)
    for _ in range(30):
        d, _ = ts.next()
        worst = np.maximum(worst, np.abs(_aero_moments(d) - base))
    # what 0.2° on the outer left elevon alone would make (pitch, lift, roll) / 0.1° on a canard (yaw)
    single = np.abs(np.array([_aero_moments([0, 0, 0, 0.2, 0, 0]) - base, _aero_moments([0.1, 0, 0, 0, 0, 0]) - base]))
    ref = np.maximum(single[0], single[1])
    # lift, roll, yaw: < 3 %; pitch: < 6 % (the canard tables have a slope break at 0°: canards at
    # ±0.1° about 0° leave a rectified Cm of 5 % of 0.2° elevon, the equivalent of 0.008° of symmetric canard)
    assert np.all(worst[1:] < 0.03 * ref[1:]) and worst[0] < 0.06 * ref[0], (worst, ref)
    # every surface moves: the canards 0.1°, the elevons 0.19–0.25°
    assert min(ts.amplitude_deg) > 0.09 and max(ts.amplitude_deg) < 0.3


def test_pattern_shapes_and_config_checks():
    sym, anti = null_space_pattern(surface_effectiveness(yaw=True))
    assert sym[0] == sym[1] == 0.0 and sym[2] == sym[4] and sym[3] == sym[5] == 1.0
    assert 0.5 < -sym[2] < 0.75  # inner against outer (their Cm/CL ratio: 0.00154/0.00246 ≈ 0.63)
    assert anti[0] == -anti[1] == 1.0 and anti[2] == -anti[4] and anti[3] == -anti[5]
    with pytest.raises(ValueError, match="whole number"):
        ActiveTestConfig(window_frames=25)
    with pytest.raises(ValueError, match="frequency_hz"):
        ActiveTestConfig(frequency_hz=20.0)
    with pytest.raises(ValueError):
        null_space_pattern(surface_effectiveness())  # no yaw row


def _fly(surface, cmd_of_t, duration_s, *, fault=None, t_fault=1.0, tau=0.05, noise_deg=0.0, cfg=None, seed=0, **kw):
    cfg = cfg or ActiveTestConfig()
    lo, hi, rate = NOMINAL_LIMITS[surface]
    p = Plant(lo, hi, rate, fault=fault, t_fault=t_fault, tau=tau, noise_deg=noise_deg, seed=seed, **kw)
    m = ActuatorMonitor(surface)
    m.reset(p.y)
    ts = ActiveTestSignal(cfg, surface_effectiveness(yaw=True))
    i = SIX.index(surface)
    for k in range(int(round(duration_s / DT))):
        t = (k + 1) * DT
        d, dq = ts.next()
        c = (cmd_of_t(t) if callable(cmd_of_t) else cmd_of_t[k] if hasattr(cmd_of_t, "__len__") else cmd_of_t) + d[i]
        y = p.step(t, c)
        f = m.update(t, c, y) or m.test(t, d[i], dq[i], cfg)
        if f is not None:
            return f
    return None


@pytest.mark.parametrize("surface", ["canard-left", "elevon-right-outer"])
@pytest.mark.parametrize("tau", [0.05, 0.075, 0.1])
def test_no_false_alarm_healthy_with_noise(surface, tau):
    """Healthy actuators (lag τ … 2τ) with the test signal, full-travel steps, turbulence-like
    commands and 0.01° position noise: nothing declared."""
    assert _fly(surface, 0.0, 3.0, tau=tau, noise_deg=0.01) is None
    assert _fly(surface, full_stick_steps, 6.0, tau=tau, noise_deg=0.01) is None
    assert _fly(surface, turbulence_like(3, 1200), 10.0, tau=tau, noise_deg=0.01, seed=3) is None


@pytest.mark.parametrize("surface", ["canard-left", "elevon-left-inner", "elevon-right-outer"])
@pytest.mark.parametrize("tau", [0.05, 0.1])
def test_dormant_stuck_surface_detected_within_half_a_second(surface, tau):
    """Stuck where it is while its command stays there (today's monitor never sees it): the
    test signal declares it within 0.5 s of the fault, as stuck."""
    f = _fly(surface, 0.0, 3.0, fault="stuck", t_fault=1.0, tau=tau, noise_deg=0.01)
    assert f is not None and f.t_s - 1.0 <= 0.5 and f.kind == "stuck", f
    # the same with a slowly moving command that stays within 1° of it
    f = _fly(surface, lambda t: 0.5 * math.sin(0.6 * t), 3.0, fault="stuck", t_fault=1.0, tau=tau)
    assert f is not None and f.t_s - 1.0 <= 0.5, f


def test_floating_at_the_commanded_angle_detected():
    """Floating on a trail angle that happens to equal the command (0°): it follows the flow,
    not the test signal."""
    f = _fly("elevon-left-inner", 0.0, 3.0, fault="floating", t_fault=1.0, trail=lambda t: 0.0)
    assert f is not None and f.t_s - 1.0 <= 0.5, f


def test_without_the_test_signal_the_dormant_fault_is_not_seen():
    """Control: the same stuck surface without the test signal is never declared (the residual
    path needs the command to leave it by 1.5°)."""
    lo, hi, rate = NOMINAL_LIMITS["canard-left"]
    p = Plant(lo, hi, rate, fault="stuck", t_fault=1.0)
    m = ActuatorMonitor("canard-left")
    m.reset(0.0)
    assert all(m.update((k + 1) * DT, 0.0, p.step((k + 1) * DT, 0.0)) is None for k in range(360))
