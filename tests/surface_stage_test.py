"""The surface stage in the flight loop (issue 9, docs/faults.md §6): a failed surface
mid-flight is detected, the allocation flies around it or DLC hands back bumplessly."""
import math

import numpy as np
import pytest

from dlc import properties as P
from dlc.conditions import InitialConditions
from dlc.faults import Fault
from dlc.flight import fly
from dlc.laws.base import PilotInput
from dlc.surface_stage import SurfaceStage

IC = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, heading_deg=0.0, gear_down=False)


def _pull(trim, t0):  # full aft 2–5 s, then hands off
    return lambda m: PilotInput(pitch_stick=1.0 if 2.0 <= m.t_s - t0 < 5.0 else 0.0)


class _Logged(SurfaceStage):
    """Logs, after every JSBSim step, the time, the per-surface commands and the engage flags."""

    def bind(self, sim):
        step = super().bind(sim)
        names = P.SURFACES[:6]
        self.log = []

        def logged():
            ok = step()
            self.log.append([sim.read(P.SIM_TIME_S)] + [sim.read(P.SURFACE_CMD_DEG[n]) for n in names]
                            + [sim.read(P.EXT_PITCH_ENGAGE), sim.read(P.EXT_PER_SURFACE_ACTIVE)])
            return ok
        return logged


def test_stuck_elevon_detected_allocated_wings_level():
    fault = Fault("elevon-left-inner", "stuck-at", time_s=1.0, angle_deg=5.0)
    st = _Logged([fault])
    f = fly(IC, "lq", _pull, 12.0, surface_stage=st)
    d = st.detections()[0]
    assert d.detected_s is not None and d.detected_s <= 0.5  # issue 9 goal
    ev = f.events[0]
    assert ev.surface == "elevon-left-inner" and ev.action == "reconfigure" and not st.reverted
    log = np.array(st.log)
    after = log[:, 0] - f.t0_s > ev.t_s + 2.0 / 120.0
    assert np.all(log[after, 8] == 1.0)  # the per-surface commands fly from the declaration on
    phi = np.degrees(np.abs(f.record["phi_rad"]))
    assert phi.max() < 5.0
    assert st.false_alarms == 0 and f.record["fault_events"][-1] == 1 and f.record["reverted"][-1] == 0
    # the same failure with today's FCS mixing (monitor only) banks beyond 5°: the test can fail
    g = fly(IC, "lq", _pull, 12.0, surface_stage=SurfaceStage([fault], accommodate=False))
    assert np.degrees(np.abs(g.record["phi_rad"])).max() > 5.0 and g.events[0].action == "inform"


def test_canard_failure_reverts_bumplessly_with_an_event():
    st = _Logged([Fault("canard-left", "stuck", time_s=1.0)])
    f = fly(IC, "lq", _pull, 8.0, surface_stage=st)
    rev = [e for e in f.events if e.action == "revert"]
    assert len(rev) == 1 and rev[0].surface == "canard-left" and st.reverted
    log = np.array(st.log)
    t = log[:, 0] - f.t0_s
    k = int(np.argmax(log[:, 7] < 0.5))  # first frame flown by the conventional law
    assert k > 0 and t[k] > rev[0].t_s  # handed back after the declaration, held one frame
    assert np.all(log[k:, 7] == 0.0)  # and it stays handed back (no automatic re-engagement)
    # bumpless: the elevon commands across the hand-back frame move no more than in the frames before it
    el = log[:, 3:7]
    jump = np.abs(el[k] - el[k - 1]).max()
    before = np.abs(np.diff(el[k - 13:k], axis=0)).max()
    assert jump <= max(before, 0.3), (jump, before)
    r = f.record
    assert r["reverted"][-1] == 1 and r["reverted"][0] == 0
    nz = r["nz_g"]
    i = int(np.searchsorted(r["t_s"], t[k]))
    assert np.abs(np.diff(nz[i - 2:i + 24])).max() < 0.05  # no load-factor step at the hand-back


def test_faults_need_the_stage_and_are_validated():
    with pytest.raises(ValueError, match="surface stage"):
        fly(IC, "lq", PilotInput(), 0.1, faults=[Fault("rudder", "stuck")], surface_stage=False)
    with pytest.raises(ValueError, match="one fault for surface"):
        SurfaceStage([Fault("rudder", "stuck"), Fault("rudder", "floating")])


def test_pilot_model_told_of_a_reversion_flies_the_conventional_strategy():
    from types import SimpleNamespace as NS

    from dlc.laws.base import Measurement
    from dlc.study.pilot_model import PilotConfig, PilotModel
    from dlc.study.runway import RunwayGeometry
    from dlc.study.scenario import Scenario

    geom = RunwayGeometry.from_scenario(Scenario())
    m = Measurement(*([0.0] * 15), 600.0, 550.0, 0.0, -10495.0, 0.0, 1.0, 0.1, 0.0, 0.0, 0.5, False)
    dlc_p, conv_p = (PilotModel(PilotConfig(remnant_sd=0.0), geom, k, 1) for k in ("dlc", "conventional"))
    dlc_p.notify(NS(action="reconfigure"))
    assert dlc_p.law_kind == "dlc"
    dlc_p.notify(NS(action="revert"))
    assert dlc_p.law_kind == "conventional"
    for _ in range(30):  # from then on the same stick as a pilot flying the conventional law
        assert dlc_p(m).pitch_stick == conv_p(m).pitch_stick


def _slow_actuators_flight(monitor_config=None):
    from dlc.sim import Simulator
    from dlc.study.perturb import apply_aircraft
    from dlc.study.scenario import AircraftSection

    sim = Simulator()
    apply_aircraft(sim, AircraftSection(actuator_tau_scale=2.0))  # every surface lag 0.1 s (nominal 0.05 s)
    st = SurfaceStage(monitor_config=monitor_config)
    f = fly(IC, "lq", _pull, 7.0, sim=sim, surface_stage=st)
    return f, st


def test_twice_slower_actuators_are_no_failure():
    """Issue 9: the actuator time constant is a parameter uncertainty the law flies on: the
    monitor's slow-actuator envelope (τ … 2τ) declares nothing in a full-aft step."""
    f, st = _slow_actuators_flight()
    assert st.monitor.failures == {} and f.events == [] and not st.reverted
    # the nominal model alone (the first monitor) declares a healthy slow surface failed: the test can fail
    from dlc.laws.monitor import MonitorConfig

    g, st1 = _slow_actuators_flight(MonitorConfig(tau_max_factor=1.0))
    assert len(st1.monitor.failures) >= 1


def _hands_off(trim, t0):
    return PilotInput()


def test_active_test_declares_a_dormant_stuck_elevon():
    """The left inner elevon stuck where it is while its command stays there (hands off): with the
    active test (docs/faults.md §2b) declared stuck within 0.5 s, nothing else declared; without
    it not declared at all (the control)."""
    fault = Fault("elevon-left-inner", "stuck", time_s=1.0)
    st = SurfaceStage([fault], test_signal=True)
    f = fly(IC, "lq", _hands_off, 3.0, surface_stage=st)
    d = st.detections()[0]
    assert d.detected_s is not None and 0.0 < d.detected_s <= 0.5 and d.declared_kind == "stuck", d
    assert st.false_alarms == 0 and [e.surface for e in f.events] == ["elevon-left-inner"]
    st0 = SurfaceStage([fault], test_signal=None)
    fly(IC, "lq", _hands_off, 3.0, surface_stage=st0)
    assert st0.detections()[0].detected_s is None


def test_active_test_flies_full_stick_without_alarm_or_disturbance():
    """Healthy, full aft 2–5 s: no failure declared with the test signal, the per-surface mode flies
    (today's mix + the test signal) and γ, θ and the bank stay within 0.02° / 0.02° / 0.05° of the
    same flight without it (the test signal's net moments are zero to first order)."""
    st = _Logged((), test_signal=True)
    f = fly(IC, "lq", _pull, 8.0, surface_stage=st)
    g = fly(IC, "lq", _pull, 8.0)
    assert st.events == [] and st.false_alarms == 0
    log = np.array(st.log)
    assert np.all(log[5:, 8] == 1.0)
    # the surfaces do move with the test signal: the two canard commands differ
    assert np.max(np.abs(log[:, 1] - log[:, 2])) > 0.15
    for k, tol in (("gamma_rad", 0.02), ("theta_rad", 0.02), ("phi_rad", 0.05)):
        assert np.max(np.abs(np.degrees(f.record[k] - g.record[k]))) < tol, k


def test_canard_asymmetry_trim_cancels_roll_and_yaw():
    """lateral_trim_matrix against the build-up twin itself: the canards 5° apart with the trim's
    aileron (left elevons +, right −) and rudder leave < 5 % of the asymmetry's Cl and Cn."""
    from dlc.airframe import aero
    from dlc.airframe.build import Airframe
    from dlc.surface_stage import lateral_trim_matrix

    (ka_l, ka_r), (kr_l, kr_r) = lateral_trim_matrix()
    rho, v = 1.156, 0.28 * 338.4
    zc = Airframe().ref_offset_m[2]

    def lat(cl_deg, cr_deg, ail_deg, rud_deg):
        inp = {"altitude_m": 600.0, "mach": 0.28, "V_mps": v, "qbar_Pa": 0.5 * rho * v * v, "alpha_deg": 6.6,
               "beta_deg": 0.0, "p_radps": 0.0, "q_radps": 0.0, "r_radps": 0.0, "rudder_deg": rud_deg,
               "le_flap_deg": 0.0, "gear_down": 0, "capture_ratio": 0.245, "alpha_dot_radps": 0.0,
               "beta_dot_radps": 0.0, "nz_g": 1.0, "q_dot_radps2": 0.0, "left_canard_deg": cl_deg,
               "right_canard_deg": cr_deg, "left_inner_elevon_deg": 1.5 + ail_deg, "left_outer_elevon_deg": 1.5 + ail_deg,
               "right_inner_elevon_deg": 1.5 - ail_deg, "right_outer_elevon_deg": 1.5 - ail_deg}
        c = aero.coefficients(inp)
        return np.array([c["Cl"] + zc * c["CC"] / aero.B_REF_M, c["Cn"]])

    base = lat(2.0, 2.0, 0.0, 0.0)
    for cl_, cr_ in ((2.0, 7.0), (4.5, -0.5)):
        untrimmed = lat(cl_, cr_, 0.0, 0.0) - base
        trimmed = lat(cl_, cr_, ka_l * cl_ + ka_r * cr_, kr_l * cl_ + kr_r * cr_) - base
        assert np.all(np.abs(trimmed) < 0.05 * np.abs(untrimmed)), (untrimmed, trimmed)
