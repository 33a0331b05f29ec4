"""The ADMIRE aerodynamics of the running JSBSim model (check mode and live)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import jsbsim
import numpy as np
import pytest

from dlc import paths
from dlc.airframe import aero, tables

FIXTURE = Path(__file__).parent / "fixtures" / "reference_points.json"
POINTS = json.loads(FIXTURE.read_text())["points"]
COEFFS = ("CN", "CT", "CC", "Cl", "Cm", "Cn")
FT = 0.3048
LBF = 4.4482216152605


def _load():
    fdm = jsbsim.FGFDMExec(str(paths.jsbsim_root()))
    fdm.set_debug_level(0)
    assert fdm.load_model(paths.AIRCRAFT_NAME)
    return fdm


def _approach_ic(fdm, alpha_deg=6.5):
    fdm["ic/h-sl-ft"] = 600.0 / FT
    fdm["ic/vt-fps"] = 95.0 / FT
    fdm["ic/alpha-deg"] = alpha_deg
    fdm["ic/gamma-deg"] = 0.0
    fdm["gear/gear-cmd-norm"] = 0.0
    fdm["gear/gear-pos-norm"] = 0.0
    fdm.run_ic()


@pytest.fixture(scope="module")
def fdm():
    f = _load()
    _approach_ic(f)
    return f


@pytest.mark.parametrize("point", POINTS, ids=[p["id"] for p in POINTS])
def test_reference_point_from_jsbsim(fdm, point):
    """Every coefficient of every check point within max(0.002, 1 %), read from JSBSim."""
    fdm["aero/admire/check/enable"] = 1.0
    try:
        for name, value in point["inputs"].items():
            fdm[f"aero/admire/check/{name}"] = float(value)
        fdm.run_ic()
        for name, value in point["inputs"].items():
            assert fdm[f"aero/admire/in/{name}"] == pytest.approx(float(value), abs=1e-9), name
        for c in COEFFS:
            ref = point["outputs"][c]
            got = fdm[f"aero/admire/{c}"]
            assert abs(got - ref) <= max(0.002, 0.01 * abs(ref)), f"{point['id']} {c}: {got} vs {ref}"
    finally:
        fdm["aero/admire/check/enable"] = 0.0


def test_surfaces_only_check_mode_bypasses_fcs_but_not_the_state():
    f = _load()
    _approach_ic(f, alpha_deg=5.0)
    f["aero/admire/check/surfaces-only"] = 1.0
    f["aero/admire/check/right_canard_deg"] = 7.0
    f["aero/admire/check/left_canard_deg"] = -3.0
    f["aero/admire/check/rudder_deg"] = 4.0
    f.run_ic()
    assert f["aero/admire/in/right_canard_deg"] == pytest.approx(7.0)
    assert f["aero/admire/in/left_canard_deg"] == pytest.approx(-3.0)
    assert f["aero/admire/d/dn"] == pytest.approx(2.0)
    assert f["aero/admire/d/dna_rad"] == pytest.approx(math.radians(-5.0))
    assert f["aero/admire/in/rudder_deg"] == pytest.approx(4.0)
    assert f["aero/admire/in/alpha_deg"] == pytest.approx(f["aero/alpha-deg"], abs=1e-9)
    assert f["aero/admire/in/alpha_deg"] == pytest.approx(5.0, abs=0.01)


def test_live_inputs_follow_the_state_without_lag():
    f = _load()
    f["ic/h-sl-ft"] = 600.0 / FT
    f["ic/vt-fps"] = 95.0 / FT
    f["ic/alpha-deg"] = 2.0
    f["ic/q-rad_sec"] = 0.3
    f.run_ic()
    for _ in range(5):
        f.run()
        assert f["aero/admire/in/alpha_deg"] == pytest.approx(f["aero/alpha-deg"], abs=1e-12)
        assert f["aero/admire/in/q_radps"] == pytest.approx(f["velocities/q-aero-rad_sec"], abs=1e-12)
        assert f["aero/admire/in/mach"] == pytest.approx(f["velocities/mach"], abs=1e-12)
        assert f["aero/admire/in/V_mps"] == pytest.approx(f["velocities/vt-fps"] * FT, rel=1e-12)


def test_capture_ratio_is_physical(fdm):
    """cai = m_fuel / (f rho V A_inlet) with the fuel-flow table in kg/h -> kg/s (BUILDUP.md §5)."""
    _approach_ic(fdm)
    for _ in range(3):
        fdm.run()
    thr = fdm["fcs/throttle-pos-norm"]
    h = fdm["aero/admire/in/altitude_m"]
    mx = fdm["aero/admire/d/mach-x"]
    assert mx == pytest.approx(fdm["velocities/mach"] * math.cos(fdm["aero/alpha-rad"]) * math.cos(fdm["aero/beta-rad"]))
    assert thr < 0.78
    fuel_kgps = tables.load_table("FUEL01").evaluate(thr, h, mx) * (0.8 + 0.4 * thr) / 3600.0
    rho = fdm["atmosphere/rho-slugs_ft3"] * 515.3788184
    v = fdm["aero/admire/in/V_mps"]
    expected = fuel_kgps / aero.FUEL_AIR_DRY / (rho * v * aero.INLET_AREA_M2)
    assert fdm["aero/admire/in/capture_ratio"] == pytest.approx(expected, rel=1e-6)
    assert 0.05 < expected < 1.0     # physical, not ADMIRE 4.1's clamped 3


def test_forces_and_moment_transfer_to_cg(fdm):
    """JSBSim forces = qbar S (-CT, CC->-CY, -CN) and My = qbar S c Cm + zc Fx (xc = 0, zc = -0.15 m)."""
    _approach_ic(fdm, alpha_deg=8.0)
    fdm["ic/beta-deg"] = 3.0
    fdm.run_ic()
    q_s = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"]
    fx = fdm["forces/fbx-aero-lbs"]
    fy = fdm["forces/fby-aero-lbs"]
    fz = fdm["forces/fbz-aero-lbs"]
    assert fx == pytest.approx(-q_s * fdm["aero/admire/CT"], rel=1e-9)
    assert fy == pytest.approx(-q_s * fdm["aero/admire/CC"], rel=1e-9)
    assert fz == pytest.approx(-q_s * fdm["aero/admire/CN"], rel=1e-9)
    zc_ft = -0.15 / FT
    my = q_s * fdm["metrics/cbarw-ft"] * fdm["aero/admire/Cm"] + zc_ft * fx
    mx = q_s * fdm["metrics/bw-ft"] * fdm["aero/admire/Cl"] - zc_ft * fy
    mz = q_s * fdm["metrics/bw-ft"] * fdm["aero/admire/Cn"]
    assert fdm["moments/m-aero-lbsft"] == pytest.approx(my, rel=1e-6, abs=1e-3)
    assert fdm["moments/l-aero-lbsft"] == pytest.approx(mx, rel=1e-6, abs=1e-3)
    assert fdm["moments/n-aero-lbsft"] == pytest.approx(mz, rel=1e-6, abs=1e-3)
    fdm["ic/beta-deg"] = 0.0


def test_sign_conventions_at_approach(fdm):
    """Positive sideslip gives CC > 0 (CY < 0); pitch-up elevon (negative) gives Cm > 0."""
    base = {k: v for k, v in POINTS[0]["inputs"].items()}
    fdm["aero/admire/check/enable"] = 1.0
    try:
        def coeffs(**over):
            for k, v in {**base, **over}.items():
                fdm[f"aero/admire/check/{k}"] = float(v)
            fdm.run_ic()
            return {c: fdm[f"aero/admire/{c}"] for c in COEFFS}

        c0 = coeffs()
        cb = coeffs(beta_deg=2.0)
        assert cb["CC"] > c0["CC"] + 0.01
        assert cb["Cl"] < c0["Cl"]          # dihedral effect: Cl_beta < 0
        assert cb["Cn"] > c0["Cn"]          # weathercock: Cn_beta > 0
        el = {k: -5.0 for k in ("right_outer_elevon_deg", "right_inner_elevon_deg",
                                "left_inner_elevon_deg", "left_outer_elevon_deg")}
        ce = coeffs(**el)
        assert ce["Cm"] > c0["Cm"] + 0.02
        assert ce["CN"] < c0["CN"]
    finally:
        fdm["aero/admire/check/enable"] = 0.0


def test_python_twin_matches_jsbsim(fdm):
    """The generator's own evaluation agrees with JSBSim on a random point (guards the twin)."""
    rng = np.random.default_rng(7)
    inp = dict(POINTS[5]["inputs"])
    inp.update(alpha_deg=float(rng.uniform(-5, 25)), beta_deg=float(rng.uniform(-8, 8)),
               mach=0.45, right_canard_deg=float(rng.uniform(-20, 20)))
    py = aero.coefficients(inp)
    fdm["aero/admire/check/enable"] = 1.0
    try:
        for k, v in inp.items():
            fdm[f"aero/admire/check/{k}"] = float(v)
        fdm.run_ic()
        for c in COEFFS:
            assert fdm[f"aero/admire/{c}"] == pytest.approx(py[c], abs=1e-7)
    finally:
        fdm["aero/admire/check/enable"] = 0.0


def _admire_atmosphere(h_m):
    """ADMIRE's own atmosphere (BUILDUP.md §9): density, speed of sound."""
    t = 288.15 - 0.0065 * h_m
    p = 101325.0 * (t / 288.15) ** (9.81 / (287.0 * 0.0065))
    return p / (287.0 * t), math.sqrt(1.4 * 287.0 * t)


def test_approach_trim_of_the_jsbsim_build_up(fdm):
    """BUILDUP.md §12: 600 m, 95 m/s, gear up, canard 0 -> alpha 6.493, elevons 1.348, thrust 9.96 kN.

    Coefficients from JSBSim in check mode; capture ratio from the ADMIRE fuel flow at the
    throttle that gives the trim thrust (BUILDUP.md §9 with the ADMIRE 4.1 factor 0.8 + 0.4 tss).
    """
    from scipy.optimize import brentq, fsolve

    h, v, mass, g = 600.0, 95.0, 9100.0, 9.81
    rho, a = _admire_atmosphere(h)
    qbar = 0.5 * rho * v * v
    thrust01, fuel01 = tables.load_table("THRUST01"), tables.load_table("FUEL01")
    elevons = ("right_outer_elevon_deg", "right_inner_elevon_deg", "left_inner_elevon_deg", "left_outer_elevon_deg")

    def cai_of(thrust_n, alpha_deg):
        mx = v / a * math.cos(math.radians(alpha_deg))
        tss = brentq(lambda t: thrust01.evaluate(t, h, mx) * (0.8 + 0.4 * t) - thrust_n, 0.0, 0.78)
        fuel = fuel01.evaluate(tss, h, mx) * (0.8 + 0.4 * tss) / 3600.0
        return fuel / aero.FUEL_AIR_DRY / (rho * v * aero.INLET_AREA_M2)

    base = {n: 0.0 for n in aero.INPUT_NAMES}
    base.update(altitude_m=h, mach=v / a, V_mps=v, qbar_Pa=qbar, nz_g=1.0)

    def residual(x):
        alpha, de, thrust = x
        inp = dict(base, alpha_deg=alpha, nz_g=math.cos(math.radians(alpha)), capture_ratio=cai_of(thrust, alpha))
        inp.update({e: de for e in elevons})
        for k, val in inp.items():
            fdm[f"aero/admire/check/{k}"] = float(val)
        fdm.run_ic()
        ct, cn, cm = (fdm[f"aero/admire/{c}"] for c in ("CT", "CN", "Cm"))
        w, th = mass * g, math.radians(alpha)
        return [-qbar * aero.S_REF_M2 * ct + thrust - w * math.sin(th),
                -qbar * aero.S_REF_M2 * cn + w * math.cos(th),
                qbar * aero.S_REF_M2 * aero.C_REF_M * cm - 0.15 * thrust]

    fdm["aero/admire/check/enable"] = 1.0
    try:
        alpha, de, thrust = fsolve(residual, [6.0, 1.0, 9000.0], xtol=1e-10)
        print(f"trim: alpha {alpha:.4f} deg, elevons {de:.4f} deg, thrust {thrust:.1f} N")
        assert max(abs(r) for r in residual([alpha, de, thrust])) < 1e-3
    finally:
        fdm["aero/admire/check/enable"] = 0.0
    assert alpha == pytest.approx(6.493, abs=0.01)
    assert de == pytest.approx(1.348, abs=0.01)
    assert thrust == pytest.approx(9960.0, rel=0.01)
