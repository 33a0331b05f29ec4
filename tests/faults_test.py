"""Surface faults in the aircraft's FCS (docs/fcs.md §5), the Python fault records
(dlc.faults), the per-surface external commands, and the conventional law's stop
and bumpless restart while the external laws fly (docs/fcs.md §1)."""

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
from dlc.faults import Fault, FaultInjector, clear_faults  # noqa: E402

from jsbsim_approach import FT, RATE_HZ, TRIM_ELEVATOR_DEG, TRIM_THROTTLE, approach_fdm, run_props  # noqa: E402, F401

ELEVONS = ("elevon-left-inner", "elevon-left-outer", "elevon-right-inner", "elevon-right-outer")


def _engaged(root: Path | None = None):
    """Approach trim (600 m, 95 m/s, gear up, canard 0), pitch, lateral and throttle
    held by the external interface (the bare airframe: the surfaces do what we say)."""
    return approach_fdm(root, all_axes=True)


class _Sim:
    """The write API of dlc.sim.Simulator on a bare FGFDMExec (for FaultInjector)."""

    def __init__(self, f):
        self.f = f

    def write(self, prop, value):
        self.f[prop.name] = value


_run = run_props


def _pos(n):
    return P.SURFACE_POS_DEG[n].name


def _inject(f, fault: Fault):
    FaultInjector([fault]).apply(_Sim(f), fault.time_s)


# --------------------------------------------------------------------------- records
@pytest.mark.parametrize("kw, field", [
    (dict(surface="elevon-left", kind="stuck"), "surface"),
    (dict(surface="rudder", kind="jammed"), "kind"),
    (dict(surface="rudder", kind="none"), "kind"),
    (dict(surface="rudder", kind="stuck", time_s=-1.0), "time_s"),
    (dict(surface="rudder", kind="stuck", time_s=float("nan")), "time_s"),
    (dict(surface="canard-left", kind="stuck-at"), "angle_deg"),
    (dict(surface="canard-left", kind="stuck-at", angle_deg=30.0), "angle_deg"),
    (dict(surface="canard-left", kind="stuck", angle_deg=3.0), "angle_deg"),
    (dict(surface="rudder", kind="reduced-rate"), "rate_factor"),
    (dict(surface="rudder", kind="reduced-rate", rate_factor=0.0), "rate_factor"),
    (dict(surface="rudder", kind="reduced-rate", rate_factor=1.5), "rate_factor"),
    (dict(surface="rudder", kind="runaway", rate_factor=0.5), "rate_factor"),
    (dict(surface="rudder", kind="runaway", direction=0), "direction"),
    (dict(surface="rudder", kind="runaway", direction=True), "direction"),
])
def test_fault_record_rejects_bad_fields(kw, field):
    with pytest.raises(ValueError, match=field):
        Fault(**kw)


def test_injector_writes_at_the_fault_time_and_refuses_two_faults_on_one_surface():
    class Rec:
        def __init__(self):
            self.w = []

        def write(self, prop, value):
            self.w.append((prop.name, value))

    inj = FaultInjector([Fault("rudder", "runaway", time_s=2.0, direction=-1),
                         Fault("canard-left", "stuck-at", time_s=1.0, angle_deg=5.0)])
    sim = Rec()
    assert inj.apply(sim, 0.5) == [] and sim.w == []
    assert [f.surface for f in inj.apply(sim, 1.0)] == ["canard-left"]
    assert sim.w[-1] == ("fcs/fault/canard-left/kind", 2.0)  # the kind last, after its angle
    assert ("fcs/fault/canard-left/angle-deg", 5.0) in sim.w
    assert [f.surface for f in inj.apply(sim, 3.0)] == ["rudder"] and not inj.pending
    assert ("fcs/fault/rudder/direction", -1.0) in sim.w
    with pytest.raises(ValueError, match="more than one"):
        FaultInjector([Fault("rudder", "stuck"), Fault("rudder", "floating")])


# --------------------------------------------------------------------------- each kind on the flying aircraft
def test_stuck_surface_holds_its_position_against_commands():
    f = _engaged()
    _run(f, 0.5, {})
    held = f[_pos("elevon-left-inner")]
    _inject(f, Fault("elevon-left-inner", "stuck", time_s=0.5))
    f[P.EXT_ELEVATOR_CMD_DEG.name] = TRIM_ELEVATOR_DEG + 5.0
    r = _run(f, 1.0, {"li": _pos("elevon-left-inner"), "lo": _pos("elevon-left-outer")})
    assert np.max(np.abs(r["li"] - held)) < 1e-9
    assert r["lo"][-1] == pytest.approx(TRIM_ELEVATOR_DEG + 5.0, abs=0.01)  # the healthy one follows
    clear_faults(_Sim(f))
    r = _run(f, 0.5, {"li": _pos("elevon-left-inner")})
    assert r["li"][-1] == pytest.approx(TRIM_ELEVATOR_DEG + 5.0, abs=0.01)  # cleared: it moves again


def test_stuck_at_angle_goes_there_at_the_rate_limit_and_holds_it():
    f = _engaged()
    _run(f, 0.2, {})
    _inject(f, Fault("canard-right", "stuck-at", time_s=0.2, angle_deg=10.0))
    r = _run(f, 0.5, {"cr": _pos("canard-right")})
    assert (np.abs(np.diff(r["cr"])) * RATE_HZ).max() <= 56.0 * (1 + 1e-6)
    assert r["cr"][-1] == pytest.approx(10.0, abs=0.01)
    f[P.EXT_CANARD_CMD_DEG.name] = -10.0
    r = _run(f, 0.6, {"cr": _pos("canard-right"), "cl": _pos("canard-left")})
    assert np.max(np.abs(r["cr"] - 10.0)) < 0.01
    assert r["cl"][-1] == pytest.approx(-10.0, abs=0.05)


@pytest.mark.parametrize("direction, stop", [(1, 25.0), (-1, -50.0)])
def test_runaway_reaches_the_stop_at_the_rate_limit(direction, stop):
    f = _engaged()
    _run(f, 0.2, {})
    _inject(f, Fault("canard-left", "runaway", time_s=0.2, direction=direction))
    r = _run(f, abs(stop) / 56.0 + 0.4, {"c": _pos("canard-left")})
    rate = np.abs(np.diff(r["c"])) * RATE_HZ
    assert rate.max() <= 56.0 * (1 + 1e-6)
    t = np.arange(1, len(rate) + 1) / RATE_HZ
    # after five time constants of the 0.05 s actuator lag and until the stop is near
    mid = (t > 0.25) & (np.abs(r["c"][1:]) < 0.8 * abs(stop))
    assert mid.sum() > 5
    assert np.all(np.abs(rate[mid] - 56.0) < 0.02 * 56.0)  # at the rate limit (thesis 56 deg/s)
    assert r["c"][-1] == pytest.approx(stop, abs=0.01)


def test_reduced_rate_halves_the_measured_rate():
    f = _engaged()
    _run(f, 0.2, {})
    _inject(f, Fault("elevon-right-outer", "reduced-rate", time_s=0.2, rate_factor=0.5))
    f[P.EXT_ELEVATOR_CMD_DEG.name] = TRIM_ELEVATOR_DEG + 15.0
    r = _run(f, 0.6, {"ro": _pos("elevon-right-outer"), "ri": _pos("elevon-right-inner")})
    healthy = (np.abs(np.diff(r["ri"])) * RATE_HZ).max()
    faulty = (np.abs(np.diff(r["ro"])) * RATE_HZ).max()
    assert healthy == pytest.approx(56.0, rel=0.01)
    assert faulty / healthy == pytest.approx(0.5, abs=0.01)


def _vortex_lattice_hinge_ratio(chord_ratio: float, panels: int = 400) -> float:
    """C_h_alpha / C_h_delta of a plain flap from a 2-D lumped-vortex panel method
    (vortex at the panel quarter chord, collocation at three quarters): independent of
    the Glauert series in dlc.airframe.fcs."""
    x = np.linspace(0.0, 1.0, panels + 1)
    xv = x[:-1] + 0.25 * np.diff(x)
    xc = x[:-1] + 0.75 * np.diff(x)
    a = 1.0 / (2.0 * math.pi * (xc[:, None] - xv[None, :]))
    xh = 1.0 - chord_ratio

    def hinge(alpha, delta):
        slope = np.where(xc > xh, -delta, 0.0)  # camber line slope, TED flap
        g = np.linalg.solve(a, alpha - slope)   # downwash = V (alpha + dz/dx) -> circulation / V
        on = xv > xh
        return -np.sum(2.0 * g[on] * (xv[on] - xh)) / chord_ratio**2  # dp/q = 2 gamma / V

    return hinge(1.0, 0.0) / hinge(0.0, 1.0)


def test_flap_float_ratio_matches_an_independent_panel_method():
    cha, chd = fcs.flap_hinge_derivatives(fcs.FLAP_CHORD_RATIO)
    assert cha < 0 and chd < 0  # positive alpha and TED deflection both push the trailing edge up
    assert cha / chd == pytest.approx(_vortex_lattice_hinge_ratio(fcs.FLAP_CHORD_RATIO), rel=0.02)
    # a "flap" that is the whole chord is a plate pivoted at its leading edge: it trails with the flow
    cha, chd = fcs.flap_hinge_derivatives(0.999)
    assert cha / chd == pytest.approx(1.0, abs=0.01)
    with pytest.raises(ValueError, match="chord_ratio"):
        fcs.flap_hinge_derivatives(1.0)


def test_floating_surfaces_trail_with_alpha():
    """A floating canard weathervanes to zero local incidence (-alpha); a floating elevon
    goes to the zero-hinge-moment angle -(C_h_alpha/C_h_delta) alpha, with the lag of
    FcsConfig.float_time_constant_s, and follows alpha as it changes."""
    f = _engaged()
    _run(f, 0.2, {})
    FaultInjector([Fault("canard-left", "floating", time_s=0.2),
                   Fault("elevon-left-outer", "floating", time_s=0.2)]).apply(_Sim(f), 0.2)
    f[P.EXT_ELEVATOR_CMD_DEG.name] = TRIM_ELEVATOR_DEG - 1.0  # pitch up: alpha rises
    r = _run(f, 2.0, {"cl": _pos("canard-left"), "lo": _pos("elevon-left-outer"), "a": "aero/alpha-deg"})
    k = _vortex_lattice_hinge_ratio(fcs.FLAP_CHORD_RATIO)
    late = slice(int(0.6 * RATE_HZ), None)
    assert np.ptp(r["a"][late]) > 2.0, "alpha should change in this case"
    tau = fcs.FcsConfig().float_time_constant_s
    # alpha moves by at most ~20 deg/s here: the lagged trail angle is within tau * 20 deg/s + 0.1
    tol = tau * np.max(np.abs(np.diff(r["a"]))) * RATE_HZ + 0.1
    assert np.max(np.abs(r["cl"][late] + r["a"][late])) < tol
    assert np.max(np.abs(r["lo"][late] + k * r["a"][late])) < k * tol


# --------------------------------------------------------------------------- per-surface external commands
def test_per_surface_commands_move_each_surface_and_need_both_engages():
    f = _engaged()
    want = dict(zip(P.PER_SURFACE_NAMES, (3.0, -2.0, 4.0, -1.0, 2.5, 0.5)))
    for n, v in want.items():
        f[P.EXT_SURFACE_CMD_DEG[n].name] = v
    _run(f, 0.3, {})
    assert f[_pos("canard-left")] == pytest.approx(0.0, abs=1e-6)  # per-surface off: symmetric commands
    f[P.EXT_PER_SURFACE.name] = 1.0
    _run(f, 0.6, {})
    for n, v in want.items():
        assert f[_pos(n)] == pytest.approx(v, abs=0.01), n
    f[P.EXT_LATERAL_ENGAGE.name] = 0.0  # the conventional lateral law flies: per-surface is ignored
    f.run()
    assert f[P.EXT_PER_SURFACE_ACTIVE.name] == 0.0
    assert f["fcs/canard-left-cmd-deg"] == pytest.approx(0.0)


# --------------------------------------------------------------------------- conventional law stop / restart
def test_conventional_law_stops_while_both_external_laws_fly_but_alpha_trim_is_kept():
    f = _engaged()
    f[P.EXT_THROTTLE_CMD_NORM.name] = 0.0  # decelerate: the sensed Mach and the alpha_trim schedule move
    _run(f, 0.1, {})
    assert f[P.CONV_ACTIVE.name] == 0.0
    frozen = f[P.CONV_Q_CMD_RADPS.name], f["fcs/sens/q-radps"], f[P.CONV_UQ_RAD.name]
    r = _run(f, 2.0, {"at": P.CONV_ALPHA_TRIM_DEG.name, "q": P.Q_RADPS.name})
    assert (f[P.CONV_Q_CMD_RADPS.name], f["fcs/sens/q-radps"], f[P.CONV_UQ_RAD.name]) == frozen
    assert np.ptp(r["q"]) > 1e-3  # the aircraft does move
    assert r["at"][-1] - r["at"][0] > 0.01  # alpha_trim follows the falling Mach
    f[P.EXT_LATERAL_ENGAGE.name] = 0.0
    f.run()
    assert f[P.CONV_ACTIVE.name] == 1.0 and f["fcs/conv/reinit"] == 1.0
    assert f["fcs/sens/q-radps"] == pytest.approx(f[P.Q_RADPS.name], abs=2e-3)  # sensors restart on the state


def _tmp_aircraft(tmp_path, config) -> Path:
    src = paths.jsbsim_root() / "aircraft" / "admire"
    dst = tmp_path / "aircraft" / "admire"
    for sub in ("Systems", "Engines"):
        shutil.copytree(src / sub, dst / sub)
    shutil.copy(src / "admire.xml", dst / "admire.xml")
    fcs.write(dst, config)
    return tmp_path


def _handback_step(root=None) -> tuple[float, dict]:
    """Fly 1 s on DLC-like external commands (canard off the law's selector line, some
    aileron), hand both axes back; the largest step of a surface demand at the hand-back
    frame, and the demands' steps over the next second (deg)."""
    f = _engaged(root)
    f[P.EXT_CANARD_CMD_DEG.name] = 3.0
    f[P.EXT_ELEVATOR_CMD_DEG.name] = TRIM_ELEVATOR_DEG + 1.2
    f[P.EXT_AILERON_CMD_DEG.name] = 1.0
    _run(f, 1.0, {})
    before = {n: f[P.SURFACE_DEMAND_DEG[n].name] for n in P.SURFACES}
    f[P.EXT_PITCH_ENGAGE.name] = 0.0
    f[P.EXT_LATERAL_ENGAGE.name] = 0.0
    f.run()
    step = max(abs(f[P.SURFACE_DEMAND_DEG[n].name] - before[n]) for n in P.SURFACES)
    r = _run(f, 1.2, {n: P.SURFACE_DEMAND_DEG[n].name for n in P.SURFACES})
    return step, r


def test_hand_back_is_bumpless(tmp_path):
    """Today's behaviour (no fader, FcsConfig(handback_fade_s=0)): the re-initialised law
    cannot absorb DLC commands off its selector line, the demands step; with the fader
    they start where they were and change no faster than a normal frame."""
    step, r = _handback_step()
    frame = max(np.max(np.abs(np.diff(v))) for v in r.values())
    assert step < 0.05
    assert frame < 0.5  # 0.47 deg per frame = the 56 deg/s rate limit
    step0, _ = _handback_step(_tmp_aircraft(tmp_path, fcs.FcsConfig(handback_fade_s=0.0)))
    assert step0 > 1.0
    assert step < 0.05 * step0


# --------------------------------------------------------------------------- stock JSBSim
def test_stock_jsbsim_script_injects_a_fault():
    """scripts/fault_stuck_elevon.xml sets the fault properties from a plain JSBSim script."""
    root = paths.jsbsim_root()
    f = jsbsim.FGFDMExec(str(root), None)
    f.set_debug_level(0)
    assert f.load_script(str(root / "scripts" / "fault_stuck_elevon.xml"))
    f.run_ic()
    t, li, ri, phi = [], [], [], []
    while f.run():
        t.append(f[P.SIM_TIME_S.name])
        li.append(f[_pos("elevon-left-inner")])
        ri.append(f[_pos("elevon-right-inner")])
        phi.append(math.degrees(f[P.PHI_RAD.name]))
    t, li, ri, phi = map(np.asarray, (t, li, ri, phi))
    after = t > 5.01
    assert f[P.FAULT_KIND["elevon-left-inner"].name] == 1.0
    assert np.ptp(li[after]) < 1e-9  # jammed ...
    assert np.ptp(ri[after]) > 0.5   # ... while the doublet moves the healthy elevons
    assert np.max(np.abs(phi)) < 10.0


def _jsbsim_exe() -> str | None:
    here = Path(sys.executable).parent
    for name in ("jsbsim", "jsbsim.exe"):
        if (here / name).is_file():
            return str(here / name)
    return shutil.which("jsbsim")


def test_stock_jsbsim_program_runs_the_fault_script_quietly():
    exe = _jsbsim_exe()
    assert exe, "the jsbsim command line program is not installed"
    root = paths.jsbsim_root()
    res = subprocess.run([exe, "--root", str(root), "--script", str(root / "scripts" / "fault_stuck_elevon.xml")],
                         cwd=root, capture_output=True, timeout=120, env={**os.environ, "JSBSIM_DEBUG": "0"})
    assert res.returncode == 0, res.stderr.decode(errors="replace")[-2000:]
    out = res.stdout.decode(errors="replace")
    assert "left inner elevon stuck" in out
    assert len(out.splitlines()) < 120


def test_simulator_reversion_to_the_conventional_law_is_bumpless():
    """Through dlc.sim (as the reversion of issue 9 will do it): a DLC-like law flies both
    axes, then set_laws([]) hands the aircraft to the conventional law; the surfaces do
    not jump, and the fault injector works through Simulator.write."""
    from dlc.laws.base import Commands
    from dlc.sim import InitialConditions, Simulator

    sim = Simulator()
    tp = sim.trim(InitialConditions(altitude_m=600.0, speed_mps=95.0, gear_down=False))

    class Dlc:
        name, rate_hz = "dlc-like", 120.0

        def reset(self, meas):
            pass

        def update(self, meas, pilot):
            return Commands(canard_rad=tp.canard_rad + math.radians(3.0), elevator_rad=tp.elevator_rad + math.radians(1.0),
                            aileron_rad=math.radians(0.5), rudder_rad=0.0)

    sim.set_laws([Dlc()])
    inj = FaultInjector([Fault("rudder", "stuck", time_s=sim.time_s + 0.5)])
    sim.run(1.0, stop=inj.stop_callback(sim))
    assert [f.surface for _, f in inj.injected] == ["rudder"]
    assert sim.read(P.FAULT_KIND["rudder"]) == 1.0
    assert sim.read(P.CONV_ACTIVE) == 0.0
    before = {n: sim.read(P.SURFACE_DEMAND_DEG[n]) for n in P.SURFACES}
    sim.set_laws([])
    sim.step()
    assert sim.read(P.CONV_ACTIVE) == 1.0
    step = max(abs(sim.read(P.SURFACE_DEMAND_DEG[n]) - before[n]) for n in P.SURFACES)
    assert step < 0.05
