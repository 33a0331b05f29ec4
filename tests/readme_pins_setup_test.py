"""Regression pins (fast) for the README numbers that are not a flight result: the aircraft's
reference points and gravity, the exit codes, the FlightGear recipe and the ESSP runway, the
study's set-up (seeds, distances, flare), the robustness campaign's size, the Fast MPC
benchmark's set-up, and the cross-references inside the README (a number quoted twice must be
the same number). Same rule as ``tests/readme_pins_test.py``: the printed string must be in the
README (or the doc named) and the value must round to it. Expected values come from an
independent source where there is one (WGS-84's rotation rate for gravity, the geometry by
hand for the start distance, the thesis digest for thesis numbers). The runway's coordinates
are tested against their source in tests/geo_test.py."""

from __future__ import annotations

import math
import re
import shlex
from pathlib import Path

import pytest
from readme_pins_test import README, pin

DOCS = Path(__file__).resolve().parent.parent / "docs"


def pin_doc(doc: str, value: float, printed: str, context: str) -> None:
    """:func:`pin` against ``docs/<doc>`` instead of the README."""
    text = (DOCS / doc).read_text()
    assert context in text, f"docs/{doc} no longer contains {context!r}: update the pin and the doc together"
    pin_value(value, printed)


def pin_value(value: float, printed: str) -> None:
    p = printed.replace("−", "-").lstrip("+±")
    decimals = len(p.split(".")[1]) if "." in p else 0
    assert math.isfinite(value) and abs(value - float(p)) <= 0.5 * 10.0 ** -decimals + 1e-12, (value, printed)


def _line(prefix: str) -> str:
    return next(ln for ln in README.splitlines() if ln.startswith(prefix))


def _cells(prefix: str) -> list[str]:
    return [c.strip() for c in re.split(r"(?<!\\)\|", _line(prefix).strip("|"))]


# ------------------------------------------------------------------ "The aircraft"
def test_reference_points_pin():
    """"the 40 ADMIRE reference points are reproduced by the running JSBSim model to 5e-8"
    (largest |JSBSim − ADMIRE| over the six coefficients, the check mode of tests/aero_test.py)."""
    import aero_test as A  # tests/ is on sys.path

    ctx = "the 40 ADMIRE reference points are reproduced by the running JSBSim model to 5e-8"
    assert ctx in README.replace("\n", " ")
    assert len(A.POINTS) == 40
    f = A._load()
    A._approach_ic(f)
    worst = 0.0
    f["aero/admire/check/enable"] = 1.0
    for p in A.POINTS:
        for name, value in p["inputs"].items():
            f[f"aero/admire/check/{name}"] = float(value)
        f.run_ic()
        worst = max(worst, max(abs(f[f"aero/admire/{c}"] - p["outputs"][c]) for c in A.COEFFS))
    pin(worst / 1e-8, "5", "")  # 5e-8: one significant digit


def test_gravity_at_latitude_0_pin():
    """"JSBSim's gravity at latitude 0, 9.78 m/s² with Earth rotation": JSBSim's gravitation at
    600 m on the equator minus the centrifugal term Ω²(a + h) (WGS-84 Ω and a, not JSBSim's)."""
    from dlc.sim import InitialConditions, Simulator

    sim = Simulator()
    sim.trim(InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False), surfaces="canard0")
    g = sim.fdm["accelerations/gravity-ft_sec2"] * 0.3048
    omega, a = 7.292115e-5, 6378137.0
    pin(g - omega ** 2 * (a + 600.0), "9.78", "9.78 m/s² with Earth rotation")


# ------------------------------------------------------------------ "Exit codes"
def test_exit_codes_pin():
    from dlc import cli

    ctx = README.split("### Exit codes", 1)[1].split("\n## ", 1)[0]
    for code, words in ((cli.EXIT_OK, "done"), (cli.EXIT_FAILED, "a run failed or departed"),
                        (cli.EXIT_BAD_INPUT, "bad input"), (cli.EXIT_INTERRUPTED, "Ctrl-C")):
        assert f"**{code}** {words}" in ctx, (code, words)
        assert re.search(rf"^  {code}\s", cli.EXIT_CODES_EPILOG, re.M), code  # `dlc --help` lists the same
    assert (cli.EXIT_OK, cli.EXIT_FAILED, cli.EXIT_BAD_INPUT, cli.EXIT_INTERRUPTED) == (0, 1, 2, 130)


# ------------------------------------------------------------------ FlightGear section and docs/flightgear.md
def test_fgfs_recipe_is_the_printed_command():
    """The README's and docs/flightgear.md's `fgfs` lines are what `dlc fly --flightgear` prints."""
    from dlc.flightgear import DEFAULT_PORT, fgfs_command
    from dlc.study.runway import DEFAULT_AIRFIELD

    cmd = fgfs_command(DEFAULT_AIRFIELD, DEFAULT_PORT)
    block = README.split("```bash\nfgfs ", 1)[1].split("\ndlc fly", 1)[0]
    readme_cmd = shlex.split("fgfs " + block.replace("\\\n", " "))
    assert readme_cmd == [c for c in cmd if not c.startswith("--prop:")]  # the README leaves out the menu bar
    doc = (DOCS / "flightgear.md").read_text()
    doc_block = doc.split("       fgfs ", 1)[1].split("\n\n", 1)[0]
    assert shlex.split("fgfs " + doc_block.replace("\\\n", " ")) == cmd
    assert DEFAULT_PORT == 5550 and "streamed to FlightGear on port 5550" in README
    assert f"dlc pilot --law lq --flightgear-port {DEFAULT_PORT}" in README


def test_pilot_keys_pin():
    """README "w/s a/d stick, z/x pedal, r/f throttle, m delta/set-point, e law on/off, q quit",
    pressed on a pseudo-terminal (as tests/pilot_mode_test.py does)."""
    import os
    import time

    from dlc.pilot.inputs import InputConfig
    from dlc.pilot.keyboard import KeyboardInput

    assert "w/s a/d stick, z/x pedal, r/f throttle" in README
    assert "m delta/set-point, e law on/off, q quit" in README
    master, slave = os.openpty()
    try:
        with open(slave, "rb", buffering=0) as tty_in, open(os.devnull, "w") as out:
            kb = KeyboardInput(InputConfig(key_step=0.1, spring_per_s=0.0), stream=tty_in, out=out, throttle_trim=0.5)
            try:
                def press(keys, t):
                    os.write(master, keys)
                    time.sleep(0.05)
                    return kb.poll(t)

                st = press(b"w", 0.0)
                assert st.pitch == pytest.approx(-0.1)  # forward = push (pitch is + aft)
                st = press(b"ss", 0.1)
                assert st.pitch == pytest.approx(0.1)
                st = press(b"a", 0.2)
                assert st.roll == pytest.approx(-0.1)
                st = press(b"dd", 0.3)
                assert st.roll == pytest.approx(0.1)
                st = press(b"z", 0.4)
                assert st.pedal == pytest.approx(-0.1)
                st = press(b"xx", 0.5)
                assert st.pedal == pytest.approx(0.1)
                st = press(b"r", 0.6)
                assert st.throttle > 0.5
                st = press(b"ff", 0.7)
                assert st.throttle < 0.5
                mode0, eng0 = st.mode, st.engaged
                st = press(b"me", 0.8)
                assert {mode0, st.mode} == {"delta", "setpoint"} and st.engaged is (not eng0)
                assert not st.quit and press(b"q", 0.9).quit
            finally:
                kb.close()
    finally:
        os.close(master)


def test_essp_study_geometry_pins():
    """docs/flightgear.md: landing_essp09 starts "11.26 km before the aim point, 590 m above the runway";
    the scripted approach's start "11.93 km before the aim point" (level 5 s and a 4 s capture at
    95 m/s, then 3° down from 600 m to the runway: 855 m + 580 m / tan 3°)."""
    from dlc.experiments.approach import ApproachScript, script_geometry
    from dlc.study.runway import DEFAULT_AIRFIELD, RunwayGeometry
    from dlc.study.scenario import load_scenario

    sc = load_scenario("landing_essp09")
    g = RunwayGeometry.from_scenario(sc)
    assert (DEFAULT_AIRFIELD.airport, DEFAULT_AIRFIELD.runway_id) == ("ESSP", "09") and "(ESSP 09)" in README
    assert (sc.runway.airport, sc.runway.runway_id) == ("ESSP", "09")
    ctx = "(start 11.26 km before the aim point, 590 m above the runway)"
    pin_doc("flightgear.md", g.start_distance_m / 1000.0, "11.26", ctx)
    pin_doc("flightgear.md", sc.initial.altitude_m - sc.runway.elevation_m, "590", ctx)
    d = script_geometry(ApproachScript(), DEFAULT_AIRFIELD).start_distance_m
    h_m = 600.0 - DEFAULT_AIRFIELD.elevation_m - 95.0 * 4.0 * math.sin(math.radians(1.5))  # after the capture
    by_hand = 95.0 * 9.0 + h_m / math.tan(math.radians(3.0))
    assert d == pytest.approx(by_hand, abs=0.01)
    pin_doc("flightgear.md", d / 1000.0, "11.93", "the start 11.93 km before the aim point")


def test_trim_at_essp_latitude_pins():
    """docs/flightgear.md: "6.498°, 1.350°, 9.97 kN at 58.586° N"."""
    from dlc.sim import InitialConditions, Simulator
    from dlc.study.runway import DEFAULT_AIRFIELD as AF

    tp = Simulator().trim(InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False,
                                            latitude_deg=AF.latitude_deg, longitude_deg=AF.longitude_deg),
                          surfaces="canard0")
    ctx = "6.498°, 1.350°, 9.97 kN at 58.586° N"
    pin_doc("flightgear.md", tp.alpha_deg, "6.498", ctx)
    pin_doc("flightgear.md", tp.elevator_deg, "1.350", ctx)
    pin_doc("flightgear.md", tp.thrust_n / 1000.0, "9.97", ctx)
    pin_doc("flightgear.md", AF.latitude_deg, "58.586", ctx)


# ------------------------------------------------------------------ the study's set-up
def test_default_study_setup_pins():
    from dlc.study.runway import RunwayGeometry
    from dlc.study.scenario import load_scenario
    from dlc.study.stats import seeds_for_sd_ci

    sc = load_scenario("landing_default")
    assert "(`scripts/landing_default.toml`: light turbulence,\n3 m/s crosswind, 3° final from 600 m / 95 m/s, 10.5 km out" in README
    assert sc.turbulence.level == "light" and sc.wind.crosswind_mps == 3.0 and sc.runway.glide_slope_deg == 3.0
    assert (sc.initial.altitude_m, sc.initial.speed_mps) == (600.0, 95.0)
    pin(RunwayGeometry.from_scenario(sc).start_distance_m / 1000.0, "10.5", "")
    assert sc.laws == ("lq", "mpc", "conventional") or list(sc.laws) == ["lq", "mpc", "conventional"]
    quick = load_scenario("landing_quick")
    assert "`--quick` is a 2 km version" in README
    pin(RunwayGeometry.from_scenario(quick).start_distance_m / 1000.0, "2", "")
    # 36 seeds: the smallest n whose chi-square CI of σ has a half-width ≤ 25 %
    assert "The default study now flies 36 seeds" in README and "`dlc.study.stats.seeds_for_sd_ci(0.25)`" in README
    assert seeds_for_sd_ci(0.25) == 36 and tuple(sc.seeds) == tuple(range(1, 37))
    assert "The 108 approaches took" in README and 36 * len(sc.laws) == 108
    flare = load_scenario("landing_flare")
    assert "adds an exponential flare from 10 m\n(ḣ_cmd = −(h + h_b)/τ, to 1.5 m/s" in README
    assert flare.pilot.flare and not sc.pilot.flare
    assert (flare.pilot.flare_height_m, flare.pilot.flare_touchdown_sink_mps) == (10.0, 1.5)
    assert tuple(flare.seeds) == tuple(sc.seeds)


def test_record_decimation_pin():
    """README: `rec.save("run.npz", "npz", record_hz=10)`: float32, every 12th row."""
    import numpy as np

    from dlc.record import Record, record_step

    assert 'rec.save("run.npz", "npz", record_hz=10): float32, every 12th row' in README
    assert record_step(10) == 12
    rec = Record({"t_s": np.arange(36) / 120.0, "alpha_rad": np.linspace(0, 1, 36)})
    small = rec.decimated(10)
    assert len(small) == 3 and small["t_s"].tolist() == pytest.approx([0.0, 0.1, 0.2])


# ------------------------------------------------------------------ surface failures and robustness
def test_robustness_setup_pins():
    from dlc.laws.monitor import SURFACES
    from dlc.laws.reserve import CanardReserveConfig
    from dlc.laws.reversion import ReversionConfig
    from dlc.study import robustness as R

    assert "Every flight runs an actuator monitor on the seven surfaces" in README and len(SURFACES) == 7
    assert "(or more than two failed surfaces)" in README and ReversionConfig().max_failed_total == 2
    assert "3° canard reserve" in README and CanardReserveConfig().reserve_deg == 3.0
    assert "fault at 30 s, seed 1" in README and R.FAULT_TIME_S == 30.0 and tuple(R.SEEDS_QUICK) == (1,)
    assert "27 cases × lq, mpc, conventional × seeds\n1–12 = 972 approaches" in README
    assert len(R.cases(False)) == 27 and len(R.LAWS) == 3
    assert len(R.SEEDS_FULL) == 12 and len(R.plan(False)) == 972
    assert len(R.plan(True)) == 8 * 3  # "six stuck surfaces, one floating, severe turbulence; one seed" × 3 laws


# ------------------------------------------------------------------ Fast MPC benchmark set-up
def test_fast_mpc_benchmark_setup_pins():
    import inspect

    from dlc.laws.fastmpc import bench

    assert "on the same 240-problem closed-loop sequence" in README and "30 Hz)" in README
    sig = inspect.signature(bench.mpc_benchmark).parameters
    assert sig["n_steps"].default == 240 and sig["kmaxes"].default == (3, 5, 6, 10)
    assert sig["horizons"].default == (5, 8, 20)
    Q, R, _kappa, _tol = bench._weights()
    assert "Weights Q = diag(400, 100), R = diag(1, 2)." in README
    assert (Q[0, 0], Q[1, 1], R[0, 0], R[1, 1]) == (400.0, 100.0, 1.0, 2.0)
    for k in (3, 5, 6, 10):
        assert _line(f"| Fast MPC, Kmax {k} |")
    from dlc.laws.mpc import MPCConfig

    assert "is met from Kmax 6, the law's default (`MPCConfig.kmax`" in README and MPCConfig().kmax == 6


# ------------------------------------------------------------------ cross-references inside the README
def test_sample_hold_delay_pin():
    pin(1000.0 * 0.5 / 120.0, "4.2", "With the 120 Hz sample-hold as a 4.2 ms delay")  # the margins pin's delay_s


def test_thesis_numbers_quoted_in_the_readme_are_the_thesis():
    """The bracketed thesis values of the step table are dlc.experiments.steps.THESIS (what
    `dlc steps` prints beside ours) and docs/thesis-digest.md §8; the disturbance and margin
    values are the digest's."""
    from dlc.experiments.steps import THESIS

    digest = (DOCS / "thesis-digest.md").read_text().replace("\n", " ")
    for test, label in (("delta_aft", "delta aft"), ("delta_fwd", "delta fwd"), ("setpoint_aft", "set-point aft"),
                        ("setpoint_fwd", "set-point fwd")):
        c = _cells(f"| {label} |")
        for law, cell, os_cell in (("lq", c[1], c[2]), ("mpc", c[4], c[5])):
            tau, tr = re.search(r"\((\S+) / (\S+)\)", cell).groups()
            pin_value(THESIS[law][test]["tau_s"], tau)
            pin_value(THESIS[law][test]["rise_time_s"], tr)
            if "overshoot_pct" in THESIS[law][test]:
                pin_value(THESIS[law][test]["overshoot_pct"], re.search(r"\((\S+)\)", os_cell).group(1))
    assert "LQ τ 1.40 s / Tr 2.00 s (aft), 1.43 / 1.97 (fwd); MPC τ 1.23 / Tr 2.29 (aft), 1.21 / 2.20 (fwd)" in digest
    assert "LQ overshoot 18.6 % / 17.45 %" in digest and "τ LQ 1.58 / 1.97, MPC 2.28 / 2.20" in digest
    assert "Tr LQ 1.03 / 1.38, MPC 2.42 / 2.53" in digest
    assert "very light LQ 0.0050 / 0.0166, MPC 0.0312 / 0.0004; light LQ 0.0118 / 0.1866, MPC 0.0249 / 0.0037" in digest
    assert "(thesis LQ 0.0166 / 0.1866, MPC 0.0004 / 0.0037)" in README
    assert "Disk margins ±5.35 dB / 33.26°" in digest and "thesis ±5.35 dB / 33.26°" in README
    # each printed disk-margin pair is one balanced disk, φ = 2 atan((g − 1)/(g + 1)), g = 10^(dB/20):
    # the printed phase lies within what the printed gain (± half its last digit) allows
    def phase_deg(db):
        g = 10 ** (db / 20)
        return math.degrees(2 * math.atan((g - 1) / (g + 1)))

    for db, printed, ctx in (("5.35", "33.26", "thesis ±5.35 dB / 33.26°"), ("7.06", "42.2", "**±7.06 dB / 42.2°**"),
                             ("6.28", "38.2", "±6.28 dB / 38.2°")):
        assert ctx in README
        half_db, half_deg = (0.5 * 10.0 ** -len(x.split(".")[1]) for x in (db, printed))
        lo, hi = phase_deg(float(db) - half_db) - half_deg, phase_deg(float(db) + half_db) + half_deg
        assert lo <= float(printed) <= hi, (db, printed, lo, hi)


def test_sensed_table_exact_and_thesis_columns_repeat_the_exact_tables():
    """The "exact signals" and "thesis" columns of the sensed table quote the exact step table,
    the disturbance paragraph and the margins (each pinned where it is measured)."""
    steps = {label: _cells(f"| {label} |") for label in ("delta aft", "delta fwd", "set-point aft", "set-point fwd")}

    def tau(label, col):
        return steps[label][col].split(" / ")[0]

    def os_(label, col):
        return steps[label][col].split(" ")[0]

    row = _cells("| delta τ aft / fwd, peak \\|Δθ\\| |")
    assert row[4] == f"LQ {tau('delta aft', 1)} / {tau('delta fwd', 1)} s, MPC {tau('delta aft', 4)} / {tau('delta fwd', 4)} s"
    th = [re.search(r"\((\S+) /", steps[x][c]).group(1) for x, c in
          (("delta aft", 1), ("delta fwd", 1), ("delta aft", 4), ("delta fwd", 4))]
    assert row[5] == f"LQ {th[0]} / {th[1]}, MPC {th[2]} / {th[3]} s"
    row = _cells("| set-point overshoot aft / fwd |")
    assert row[4] == (f"LQ {os_('set-point aft', 2)} / {os_('set-point fwd', 2)}, "
                      f"MPC {os_('set-point aft', 5)} / {os_('set-point fwd', 5)} %")
    row = _cells("| light turbulence γ variance |")
    m = re.search(r"light turbulence LQ (\S+) / (\S+) deg²,\nMPC (\S+) / (\S+) deg² \(thesis LQ (\S+) / (\S+), MPC (\S+) / (\S+)\)",
                  README)
    assert m, "the disturbance paragraph changed form"
    assert row[4] == f"LQ {m.group(2)}, MPC {m.group(4)}" and row[5] == f"LQ {m.group(6)}, MPC {m.group(8)}"
    row = _cells("| LQ disk margin with the INS delay (+ loop sample-hold) |")
    assert row[4] == "±7.06 dB / 42.2°" and "**±7.06 dB / 42.2°**" in README and row[5] == "±5.35 dB / 33.26°"


def test_buildup_reference_values_quoted_in_the_readme():
    """"(BUILDUP §12: 6.493°, 1.348°, 9.96 kN; the 0.02° is ...)" and "(BUILDUP: +1.007)" are
    docs/BUILDUP.md's values; the 0.02° is their difference to the pinned 6.475°."""
    buildup = (DOCS / "BUILDUP.md").read_text()
    assert "(BUILDUP §12: 6.493°, 1.348°, 9.96 kN; the 0.02° is" in README
    assert "| canard 0 | 6.493 deg | 0 | +1.348 deg | 0.0975 | 9.96 kN |" in buildup
    assert "eigenvalues +1.007 and" in buildup and "(BUILDUP: +1.007)" in README
    pin(6.493 - 6.475, "0.02", "the 0.02° is JSBSim's gravity")
    assert "9.78 m/s² with Earth rotation, against ADMIRE's 9.81" in README


def test_disturbance_setup_pins():
    """"3 seeds, 60 s at 600 m / 95 m/s" (Table 5.4 runs) and "Vertical wind step 0 → 3 m/s down"."""
    from dlc.commands.study import DISTURBANCE_SCENARIOS
    from dlc.study.scenario import load_scenario

    assert "3 seeds, 60 s at 600 m /\n95 m/s" in README and "Vertical wind step 0 → 3 m/s down" in README
    for name in ("steady_turbulence_very_light", "steady_turbulence_light"):
        sc = load_scenario(name)
        assert name in DISTURBANCE_SCENARIOS
        assert tuple(sc.seeds) == (1, 2, 3) and sc.duration_s == 60.0
        assert (sc.initial.altitude_m, sc.initial.speed_mps) == (600.0, 95.0)
    assert load_scenario("steady_turbulence_very_light").turbulence.level == "very_light"
    assert load_scenario("steady_turbulence_light").turbulence.level == "light"
    w = load_scenario("wind_step_vertical").wind
    assert w.vertical_mps == 3.0 and w.speed_mps == 0.0 and w.crosswind_mps == 0.0  # downward positive (digest §8)


@pytest.mark.slow
def test_exact_still_air_canard_rate_pins(capsys):
    """The sensed table's "exact signals" cell of the still-air row, "0.00 / 0.14 °/s" (LQ / MPC):
    `python tests/bench/sensors_still_air.py --law LAW --set ideal` (no noise: any seed)."""
    from readme_pins_test import _still_air_canard_rms

    cell = _cells("| still air, hands off: canard rate RMS (seeds 1–3) |")[4]
    lq_txt, mpc_txt = cell.rstrip(" °/s").split(" / ")
    pin(_still_air_canard_rms("lq", 1, capsys, "ideal"), lq_txt, "")
    pin(_still_air_canard_rms("mpc", 1, capsys, "ideal"), mpc_txt, "")


def test_python_version_pin():
    """README "Python ≥ 3.10" = pyproject's requires-python."""
    import tomllib

    meta = tomllib.loads((DOCS.parent / "pyproject.toml").read_text())["project"]
    assert "Python ≥ 3.10" in README and meta["requires-python"].replace(" ", "") == ">=3.10"
