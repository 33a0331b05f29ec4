"""Regression pins: the README's headline numbers, from the same APIs its commands use.

Each pin is the number as printed in README.md (a string), checked two ways:
the string must still be in the README, and the measured value must round to it
(|value − printed| ≤ half a unit of the last printed digit). A change that moves
a published number therefore fails until the README moves with it.

Not pinned (on purpose): the benchmark figures and timings (machine-dependent,
marked as such in the README).
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

README = (Path(__file__).resolve().parent.parent / "README.md").read_text()


def pin(value: float, printed: str, readme_context: str | None = None) -> None:
    """``value`` rounds to ``printed`` and ``printed`` (in ``readme_context`` if given) is in the README."""
    ctx = readme_context if readme_context is not None else printed
    report = os.environ.get("DLC_PIN_REPORT")
    if report:  # re-measuring after a change: list every mismatch in one run instead of stopping at the first
        p = printed.replace("−", "-").lstrip("+±")
        d = len(p.split(".")[1]) if "." in p else 0
        ok = ctx in README and math.isfinite(value) and abs(value - float(p)) <= 0.5 * 10.0 ** -d + 1e-12
        if not ok:
            with open(report, "a") as f:
                f.write(f"{os.environ.get('PYTEST_CURRENT_TEST', '?').split(' ')[0]}\t{printed!r}\t{ctx!r}\t"
                        f"in_readme={ctx in README}\tmeasured={value!r}\n")
        return
    assert ctx in README, f"README no longer contains {ctx!r}: update the pin and the README together"
    p = printed.replace("−", "-").lstrip("+±")
    decimals = len(p.split(".")[1]) if "." in p else 0
    half = 0.5 * 10.0 ** -decimals
    assert math.isfinite(value) and abs(value - float(p)) <= half + 1e-12, (
        f"measured {value!r} does not print as the README's {printed} (±{half})")


# ------------------------------------------------------------------ trim and linear model (README "The aircraft")
@pytest.fixture(scope="module")
def trimmed():
    from dlc.sim import InitialConditions, Simulator

    sim = Simulator()
    ic = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False, mass_case="nominal")
    return sim, sim.trim(ic, surfaces="canard0")


def test_trim_pins(trimmed):
    _, tp = trimmed
    pin(tp.alpha_deg, "6.475", "α 6.475°")
    pin(tp.elevator_deg, "1.340", "elevons 1.340°")
    pin(tp.thrust_n / 1000.0, "9.91", "thrust 9.91 kN")
    assert tp.canard_rad == 0.0


def test_linear_model_pins(trimmed):
    from dlc.linearize import linearize

    sim, tp = trimmed
    m = linearize(sim, tp, states=("alpha_rad", "q_radps"))
    A_txt = (("−0.838", "0.970"), ("3.481", "−0.846"))
    B_txt = (("−0.019", "−0.324"), ("3.375", "−6.916"))
    assert "A = [[−0.838, 0.970],\n[3.481, −0.846]]" in README
    assert "B = [[−0.019, −0.324], [3.375, −6.916]]" in README
    for i in range(2):
        for j in range(2):
            pin(float(m.A[i, j]), A_txt[i][j], "")
            pin(float(m.B[i, j]), B_txt[i][j], "")
    pin(float(max(np.real(m.eigenvalues()))), "0.996", "unstable eigenvalue +0.996 rad/s")


# ------------------------------------------------------------------ margins (README "Stability margins")
def test_margin_pins():
    from dlc.analysis import margins as M
    from dlc.experiments.steps import design_model
    from dlc.laws.lq import LQConfig, design_lq

    d = design_lq(design_model()[0], LQConfig())
    r = M.margins(d)
    pin(r.disk_gain_margin_db, "7.06", "**±7.06 dB / 42.2°**")
    pin(r.disk_phase_margin_deg, "42.2", "**±7.06 dB / 42.2°**")
    pin(r.channels["canard"]["phase_margin_deg"], "105", "canard PM 105°")
    pin(r.channels["elevator"]["phase_margin_deg"], "83.5", "elevator PM 83.5°")
    z = M.margins(d, delay_s=0.5 / 120.0)
    pin(z.disk_gain_margin_db, "6.28", "±6.28 dB / 38.2°")
    pin(z.disk_phase_margin_deg, "38.2", "±6.28 dB / 38.2°")


# ------------------------------------------------------------------ one LQ and one MPC step (README step table)
def _row(law_prefix: str) -> list[str]:
    line = next(l for l in README.splitlines() if l.startswith("| delta aft |"))
    cells = [c.strip() for c in line.strip("|").split("|")]
    return cells[1:4] if law_prefix == "lq" else cells[4:7]


@pytest.mark.parametrize("law", ["lq", "mpc"])
def test_delta_aft_step_pins(law):
    from dlc.experiments import steps as S

    m, _ = S.run_step(law, "delta_aft")  # the defaults of `dlc steps --law <law> --json`
    tau_tr, os_pct, dtheta = _row(law)
    tau_txt, tr_txt = tau_tr.split(" ")[0], tau_tr.split(" / ")[1].split(" ")[0]
    pin(m.tau_s, tau_txt, "")
    pin(m.overshoot_pct, os_pct.split(" ")[0], "")
    pin(m.max_abs_dtheta_deg, dtheta.rstrip("°"), "")
    pin(m.rise_time_s, tr_txt, "")


def test_pin_helper_catches_a_moved_number(monkeypatch):
    monkeypatch.delenv("DLC_PIN_REPORT", raising=False)  # the strict mode is what this checks
    with pytest.raises(AssertionError):
        pin(6.4756, "6.475", "α 6.475°")  # would print 6.476
    with pytest.raises(AssertionError):
        pin(6.475, "6.475", "α 9.999°")  # README text gone
    pin(6.47549, "6.475", "α 6.475°")


# ------------------------------------------------------------------ slow: study σ and disturbance variances
def _cli_json(argv, capsys):
    from dlc.cli import main

    rc = main(argv)
    out = capsys.readouterr().out
    return rc, json.loads(out)


@pytest.mark.slow
def test_disturbance_variance_pins(tmp_path, capsys):
    rc, js = _cli_json(["disturbances", "--sensors", "ideal", "--workers", "1", "--json", "--no-plots", "--no-progress",
                        "--out", str(tmp_path)], capsys)
    assert rc == 0
    vl, li = js["steady_turbulence_very_light"], js["steady_turbulence_light"]
    ctx = "LQ 0.0004 / 0.0091 deg²"
    pin(vl["lq"]["gamma_var_deg2"], "0.0004", ctx)
    pin(li["lq"]["gamma_var_deg2"], "0.0091", ctx)
    ctx = "MPC 0.0001 / 0.0020 deg²"
    pin(vl["mpc"]["gamma_var_deg2"], "0.0001", ctx)
    pin(li["mpc"]["gamma_var_deg2"], "0.0020", ctx)
    ctx = "conventional law\n0.13 / 1.13 deg²"
    pin(vl["conventional"]["gamma_var_deg2"], "0.13", ctx)
    pin(li["conventional"]["gamma_var_deg2"], "1.13", ctx)
    vs = js["wind_step_vertical"]
    ctx = "mean γ change LQ −0.013°, MPC −0.011°"
    pin(vs["lq"]["gamma_mean_deg"], "−0.013", ctx)
    pin(vs["mpc"]["gamma_mean_deg"], "−0.011", ctx)
    pin(vs["conventional"]["gamma_mean_deg"], "−1.80", "conventional −1.80°")


@pytest.mark.slow
def test_landing_study_sigma_pins(tmp_path, capsys):
    rc, js = _cli_json(["study", "--sensors", "ideal", "--seeds", "20", "--workers", "1", "--json", "--no-plots", "--no-progress",
                        "--out", str(tmp_path)], capsys)
    assert rc == 0
    for law, label in (("lq", "LQ"), ("mpc", "MPC"), ("conventional", "conventional")):
        line = next(l for l in README.splitlines() if l.startswith(f"| {label} |"))
        cells = [c.strip().replace("**", "") for c in line.strip("|").split("|")]
        along_mean, along_sd = cells[1].split(" / ")
        across_mean, across_sd = cells[2].split(" / ")
        s = js[law]
        assert s["n"] == 20 and s["failed"] == int(cells[6])
        pin(s["touchdown_along_sd_m"], along_sd, "")
        pin(s["touchdown_along_mean_m"], along_mean, "")
        pin(s["touchdown_across_sd_m"], across_sd, "")
        pin(s["sink_rate_mean_mps"], cells[3], "")
        pin(s["gamma_rms_deg"], cells[4], "")
        pin(s["stick_inputs_mean"], cells[5], "")


# ------------------------------------------------------------------ sensed signals (README "On sensed signals" table)
def _sensed_row(first_cell: str) -> list[str]:
    line = next(l for l in README.splitlines() if l.startswith(f"| {first_cell} |"))
    return [c.strip() for c in re.split(r"(?<!\\)\|", line.strip("|"))]  # not at the escaped \|


def test_sensed_margin_pins(capsys):
    """`dlc margins --json` (default typical) and `--sensors degraded`: the LQ disk margin with the INS delay."""
    rc, js = _cli_json(["margins", "--json"], capsys)
    assert rc == 0 and js["sensors"] == "typical"
    ctx = "±6.48 dB / 39.2° (±6.05 dB / 37.0°)"
    pin(js["disk_gain_margin_db"], "6.48", ctx)
    pin(js["disk_phase_margin_deg"], "39.2", ctx)
    pin(js["with_sample_hold"]["disk_gain_margin_db"], "6.05", ctx)
    pin(js["with_sample_hold"]["disk_phase_margin_deg"], "37.0", ctx)
    rc, js = _cli_json(["margins", "--json", "--sensors", "degraded"], capsys)
    assert rc == 0 and js["sensors"] == "degraded"
    pin(js["with_sample_hold"]["disk_gain_margin_db"], "3.90", "LQ margin ±3.90 dB with its\n46.7 ms")
    pin(1000.0 * js["with_sample_hold"]["delay_s"], "46.7", "LQ margin ±3.90 dB with its\n46.7 ms")


@pytest.mark.slow
@pytest.mark.parametrize("law", ["lq", "mpc"])
def test_sensed_step_pins(law):
    """`run_step(law, test, sensors="typical")` (what `dlc steps` flies): delta τ aft / fwd, peak |Δθ|, set-point overshoot."""
    from dlc.experiments import steps as S

    m = {t: S.run_step(law, t, sensors="typical")[0] for t in ("delta_aft", "delta_fwd", "setpoint_aft", "setpoint_fwd")}
    col = 1 if law == "lq" else 2
    taus, dtheta = _sensed_row("delta τ aft / fwd, peak \\|Δθ\\|")[col].split(" s, ")
    tau_aft, tau_fwd = taus.split(" / ")
    pin(m["delta_aft"].tau_s, tau_aft, "")
    pin(m["delta_fwd"].tau_s, tau_fwd, "")
    pin(max(m["delta_aft"].max_abs_dtheta_deg, m["delta_fwd"].max_abs_dtheta_deg), dtheta.rstrip("°"), "")
    os_aft, os_fwd = _sensed_row("set-point overshoot aft / fwd")[col].rstrip(" %").split(" / ")
    pin(m["setpoint_aft"].overshoot_pct, os_aft, "")
    pin(m["setpoint_fwd"].overshoot_pct, os_fwd, "")


def _still_air_canard_rms(law: str, seed: int, capsys, sensors: str = "typical") -> float:
    """The printed canard rate RMS of `python tests/bench/sensors_still_air.py --law LAW --set SET --seed N`."""
    import importlib.util

    path = Path(__file__).resolve().parent / "bench" / "sensors_still_air.py"
    spec = importlib.util.spec_from_file_location("sensors_still_air", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--law", law, "--set", sensors, "--seed", str(seed)]) == 0
    out = capsys.readouterr().out
    return float(re.search(r"canard rate RMS ([0-9.]+) deg/s", out).group(1))


@pytest.mark.slow
@pytest.mark.parametrize("law", ["lq", "mpc"])
def test_sensed_still_air_pins(law, capsys):
    col = 1 if law == "lq" else 2
    lo, hi = _sensed_row("still air, hands off: canard rate RMS (seeds 1–3)")[col].rstrip(" °/s").split("–")
    rms = [_still_air_canard_rms(law, seed, capsys) for seed in (1, 2, 3)]
    pin(min(rms), lo, "")
    pin(max(rms), hi, "")


@pytest.mark.slow
def test_degraded_still_air_pins(capsys):
    ctx = "`degraded` sensors, still air: canard rate RMS LQ 4.17, MPC 5.40 °/s"
    pin(_still_air_canard_rms("lq", 1, capsys, "degraded"), "4.17", ctx)
    pin(_still_air_canard_rms("mpc", 1, capsys, "degraded"), "5.40", ctx)



@pytest.mark.slow
def test_sensed_disturbance_variance_pins(tmp_path, capsys):
    rc, js = _cli_json(["disturbances", "--workers", "2", "--json", "--no-plots", "--no-progress",
                        "--out", str(tmp_path)], capsys)
    assert rc == 0
    cells = _sensed_row("light turbulence γ variance")
    li = js["steady_turbulence_light"]
    pin(li["lq"]["gamma_var_deg2"], cells[1].split(" ")[0], "")
    pin(li["mpc"]["gamma_var_deg2"], cells[2].split(" ")[0], "")


def _sensed_study(sensors: str, tmp_path, capsys) -> dict:
    """`dlc study --sensors SET --workers 2 --json` (the default landing study, 36 seeds)."""
    rc, js = _cli_json(["study", "--sensors", sensors, "--workers", "2", "--json", "--no-plots", "--no-progress",
                        "--out", str(tmp_path)], capsys)
    assert rc == 0
    for law in ("lq", "mpc", "conventional"):
        assert js[law]["n"] == 36 and js[law]["failed"] == 0  # "0 failed runs"
    return js


@pytest.mark.slow
def test_sensed_study_typical_pins(tmp_path, capsys):
    js = _sensed_study("typical", tmp_path, capsys)
    for law, txt, lo, hi, ctx in (("lq", "1.94", "1.59", "2.49", "σ along LQ **1.94 m** (CI 1.59 … 2.49;"),
                                  ("mpc", "1.64", "1.29", "2.34", "MPC **1.64 m**\n(1.29 … 2.34"),
                                  ("conventional", "40.9", "32.8", "50.8", "conventional 40.9 m\n(32.8 … 50.8)")):
        pin(js[law]["touchdown_along_sd_m"], txt, ctx)
        pin(js[law]["touchdown_along_sd_ci_m"][0], lo, ctx)
        pin(js[law]["touchdown_along_sd_ci_m"][1], hi, ctx)
    ctx = "−38.9 m (LQ) and −39.2 m (MPC), both\nCIs excluding 0"
    for law, txt in (("lq", "−38.9"), ("mpc", "−39.2")):
        along = js["paired"][f"{law}_vs_conventional"]["along"]
        pin(along["sd_diff"], txt, ctx)
        assert along["sd_diff_excludes_zero"]


@pytest.mark.slow
def test_sensed_study_degraded_pins(tmp_path, capsys):
    js = _sensed_study("degraded", tmp_path, capsys)
    ctx = "LQ 3.75 m, MPC 3.22 m, conventional 42.3 m, 0 failed"
    pin(js["lq"]["touchdown_along_sd_m"], "3.75", ctx)
    pin(js["mpc"]["touchdown_along_sd_m"], "3.22", ctx)
    pin(js["conventional"]["touchdown_along_sd_m"], "42.3", ctx)


@pytest.mark.slow
def test_robustness_quick_pins(tmp_path, capsys):
    """`dlc robustness --quick --json --workers 2`: the structural facts of the README's table."""
    rc, js = _cli_json(["robustness", "--quick", "--json", "--workers", "2", "--no-progress", "--out", str(tmp_path)],
                       capsys)
    assert rc == 0
    rows = {(r["case"], r["law"]): r for r in js["cases"]}
    dlc_laws = ("lq", "mpc")
    for r in rows.values():
        assert r["n"] == 1 and r["failed_runs"] == 0 and r["false_alarms"] == 0

    def pick(cases, laws):
        return [rows[(c, law)] for c in cases for law in laws]

    elevons = [f"fault-elevon-{s}-stuck" for s in ("left-inner", "left-outer", "right-inner", "right-outer")]
    row = _sensed_row("one elevon stuck at trim (each of four)")
    assert "0 departures, on the runway in all four, bank ≤ 3.0°, detected 0.10–0.23 s" in row[1]
    rs = pick(elevons, dlc_laws)
    assert all(r["departures"] == 0 and r["on_runway_pct"] == 100.0 and r["reverted"] == 0 for r in rs)
    pin(max(r["max_bank_deg"] for r in rs), "3.0", "")
    pin(min(r["detected_s"] for r in rs), "0.10", "")
    pin(max(r["detected_s"] for r in rs), "0.23", "")
    assert "on the runway in all four, detected 0.54–0.72 s" in row[2]
    rs = pick(elevons, ("conventional",))
    assert all(r["departures"] == 0 and r["on_runway_pct"] == 100.0 for r in rs)
    pin(min(r["detected_s"] for r in rs), "0.54", "")
    pin(max(r["detected_s"] for r in rs), "0.72", "")

    row = _sensed_row("left inner elevon floating")
    assert row[1] == "on the runway, bank ≤ 3.7°, detected 0.06–0.07 s" and row[2] == "off the runway, bank 12°"
    rs = pick(["fault-elevon-left-inner-floating"], dlc_laws)
    assert all(r["departures"] == 0 and r["on_runway_pct"] == 100.0 for r in rs)
    pin(max(r["max_bank_deg"] for r in rs), "3.7", "")
    pin(min(r["detected_s"] for r in rs), "0.06", "")
    pin(max(r["detected_s"] for r in rs), "0.07", "")
    conv = rows[("fault-elevon-left-inner-floating", "conventional")]
    assert conv["departures"] == 0 and conv["on_runway_pct"] == 0.0
    pin(conv["max_bank_deg"], "12", "")

    canards = ["fault-canard-left-stuck", "fault-canard-right-stuck"]
    row = _sensed_row("one canard stuck at trim (each)")
    assert row[1] == "reverted at 0.08–0.12 s, on the runway, bank ≤ 4.1°, sink 7.2–7.3 m/s"
    rs = pick(canards, dlc_laws)
    assert all(r["departures"] == 0 and r["on_runway_pct"] == 100.0 and r["reverted"] == 1 for r in rs)
    pin(min(r["detected_s"] for r in rs), "0.08", "")
    pin(max(r["detected_s"] for r in rs), "0.12", "")
    pin(max(r["max_bank_deg"] for r in rs), "4.1", "")
    pin(min(r["max_sink_rate_mps"] for r in rs), "7.2", "")
    pin(max(r["max_sink_rate_mps"] for r in rs), "7.3", "")
    assert row[2].startswith("never moved off it: not declared, on the runway")
    rs = pick(canards, ("conventional",))
    assert all(r["undetected"] == 1 and r["detected_s"] is None and r["on_runway_pct"] == 100.0 for r in rs)

    row = _sensed_row("severe turbulence (45 kt, severity 6)")
    assert row[1].startswith("LQ: on the runway, canard on a stop 0 s") and "MPC: on the runway, canard on a stop 0 s (1 seed" in row[1]
    lq, mpc, conv = (rows[("air-turbulence-severe", law)] for law in ("lq", "mpc", "conventional"))
    assert lq["departures"] == 0 and lq["on_runway_pct"] == 100.0
    pin(lq["canard_on_stop_s"], "0", "")
    assert mpc["departures"] == 0 and mpc["on_runway_pct"] == 100.0
    pin(mpc["canard_on_stop_s"], "0", "")
    assert row[2] == "on the runway" and conv["departures"] == 0 and conv["on_runway_pct"] == 100.0


def _stats_row(law: str) -> list[str]:
    """The README's 36-seed "Statistics and the flare" row of ``law``, bold marks removed."""
    lines = README.splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("| law, 36 seeds |"))
    line = next(l for l in lines[start:] if l.startswith(f"| {law} |"))
    return [c.strip().replace("**", "") for c in line.strip("|").split("|")]


def _mean_sd_ci(cell: str) -> tuple[str, str, str, str]:
    m = re.fullmatch(r"(\S+) / (\S+) \((\S+) … (\S+)\)", cell)
    assert m, cell
    return m.groups()


@pytest.mark.slow
def test_ideal_study_36_seed_pins(tmp_path, capsys):
    """`dlc study --sensors ideal --workers 2 --json`: the 36-seed columns (no flare)."""
    rc, js = _cli_json(["study", "--sensors", "ideal", "--workers", "2", "--json", "--no-plots", "--no-progress",
                        "--out", str(tmp_path)], capsys)
    assert rc == 0
    for law in ("lq", "mpc", "conventional"):
        cells, s = _stats_row(law), js[law]
        assert s["n"] == 36 and s["failed"] == 0  # "0 failed runs"
        mean, sd, lo, hi = _mean_sd_ci(cells[1])
        pin(s["touchdown_along_mean_m"], mean, "")
        pin(s["touchdown_along_sd_m"], sd, "")
        pin(s["touchdown_along_sd_ci_m"][0], lo, "")
        pin(s["touchdown_along_sd_ci_m"][1], hi, "")
        pin(s["sink_rate_mean_mps"], cells[3], "")
        if law != "conventional":
            d, dlo, dhi = re.fullmatch(r"(\S+) \((\S+) … (\S+)\)", cells[2]).groups()
            along = js["paired"][f"{law}_vs_conventional"]["along"]
            pin(along["sd_diff"], d, "")
            pin(along["sd_diff_ci"][0], dlo, "")
            pin(along["sd_diff_ci"][1], dhi, "")


@pytest.mark.slow
def test_ideal_flare_study_36_seed_pins(tmp_path, capsys):
    """`dlc study landing_flare --sensors ideal --workers 2 --json`: the "with flare" columns."""
    rc, js = _cli_json(["study", "landing_flare", "--sensors", "ideal", "--workers", "2", "--json", "--no-plots",
                        "--no-progress", "--out", str(tmp_path)], capsys)
    assert rc == 0
    for law in ("lq", "mpc", "conventional"):
        cells, s = _stats_row(law), js[law]
        assert s["n"] == 36 and s["failed"] == 0
        mean, sd, lo, hi = _mean_sd_ci(cells[4])
        pin(s["touchdown_along_mean_m"], mean, "")
        pin(s["touchdown_along_sd_m"], sd, "")
        pin(s["touchdown_along_sd_ci_m"][0], lo, "")
        pin(s["touchdown_along_sd_ci_m"][1], hi, "")
        pin(s["sink_rate_mean_mps"], cells[5], "")


@pytest.mark.slow
@pytest.mark.parametrize("law", ["lq", "mpc"])
@pytest.mark.parametrize("test", ["delta_fwd", "setpoint_aft", "setpoint_fwd"])
def test_exact_step_table_pins(law, test):
    """The rest of the exact-signal step table (`dlc steps --law LAW --sensors ideal`; delta aft: fast pin above)."""
    from dlc.experiments import steps as S

    m, _ = S.run_step(law, test)
    line = next(l for l in README.splitlines() if l.startswith(f"| {test.replace('_', ' ').replace('setpoint', 'set-point')} |"))
    cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip("|"))]
    tau_tr, os_pct, dtheta = cells[1:4] if law == "lq" else cells[4:7]
    tau_txt, tr_txt = tau_tr.split(" (")[0].split(" / ")
    pin(m.tau_s, tau_txt, "")
    pin(m.rise_time_s, tr_txt, "")
    pin(m.overshoot_pct, os_pct.split(" ")[0], "")
    pin(m.max_abs_dtheta_deg, dtheta.rstrip("°"), "")


@pytest.mark.slow
def test_fast_mpc_closed_loop_cost_pins():
    """The closed-loop cost column of the Fast MPC benchmark table (`python -m dlc.laws.fastmpc.bench --json`):
    deterministic, unlike the µs beside it (those are machine-dependent and not pinned)."""
    from dlc.laws.fastmpc.bench import mpc_benchmark

    res = mpc_benchmark(repeats=1, study_horizons=(5,), daqp=True)["solvers"]
    for k in (3, 5, 6, 10):
        line = next(l for l in README.splitlines() if l.startswith(f"| Fast MPC, Kmax {k} |"))
        cost_txt = [c.strip() for c in line.strip("|").split("|")][5].split(" / ")
        for N, txt in zip((5, 8, 20), cost_txt):
            pin(res[f"fast_kmax{k}"][f"N{N}"]["closed_loop_cost_increase_pct"], txt, "")
    assert "second exact reference (0.00 / 0.00 / 0.00)" in README
    from dlc.laws.mpc import MPCConfig

    for N in (5, 8, 20):  # issue 10: the law's default Kmax within +0.3 % of the exact MPC's cost
        assert res[f"fast_kmax{MPCConfig().kmax}"][f"N{N}"]["closed_loop_cost_increase_pct"] <= 0.3
    for N in (5, 8, 20):
        pin(res["daqp"][f"N{N}"]["closed_loop_cost_increase_pct"], "0.00", "")


def test_bare_airframe_time_to_double_pin():
    """README "bare-airframe time to double 0.68 s": the surfaces held at trim, a 0.3° α disturbance,
    the log |q| slope over 1–2.5 s (the method of tests/fcs_test.py and docs/fcs.md)."""
    import fcs_test as F  # tests/ is on sys.path (rootdir conftest)

    f = F._fdm(alpha_offset_deg=0.3, hand_over=False)
    r = F._run(f, 2.5, {"q": F.P.Q_RADPS.name})
    t = (np.arange(len(r["q"])) + 1) / F.RATE_HZ
    sel = (t > 1.0) & (t < 2.5)
    slope = np.polyfit(t[sel], np.log(np.abs(r["q"][sel])), 1)[0]
    pin(math.log(2.0) / slope, "0.68", "bare-airframe time to double 0.68 s")


@pytest.mark.slow
def test_full_campaign_pins(tmp_path, capsys):
    """`dlc robustness --json --workers 2` (972 approaches, about 45 min on 2 cores): the README's
    "The full campaign" paragraph. ``DLC_CAMPAIGN_DIR`` names a results folder of an earlier run to
    resume from (its rows are used only for the keys of today's code and settings)."""
    import os

    out = os.environ.get("DLC_CAMPAIGN_DIR") or str(tmp_path)
    rc, js = _cli_json(["robustness", "--json", "--workers", "2", "--no-progress", "--out", out], capsys)
    assert rc == 0
    rows = {(r["case"], r["law"]): r for r in js["cases"]}
    assert len(rows) == 27 * 3 and all(r["n"] == 12 and r["failed_runs"] == 0 for r in rows.values())
    assert "LQ and MPC **0 departures in\nevery case**" in README and "**0 false alarms** in all 972" in README
    assert all(r["departures"] == 0 for (c, law), r in rows.items() if law in ("lq", "mpc"))
    assert sum(r["false_alarms"] for r in rows.values()) == 0
    conv_dep = {c: r["departures"] for (c, law), r in rows.items() if law == "conventional" and r["departures"]}
    assert conv_dep == {"fault-elevon-left-inner-runaway": 12}  # "departs in the 12 runaway approaches"
    single = [c for c, _ in rows if ("stuck" in c or "floating" in c) and "pair" not in c]
    assert len(set(single)) == 8
    assert "every single stuck or floating surface on the runway in **12 of 12** for LQ and MPC" in README
    assert all(rows[(c, law)]["on_runway_pct"] == 100.0 for c in single for law in ("lq", "mpc"))
    for law, txt in (("lq", "0.42"), ("mpc", "0.27")):
        pin(max(rows[(c, law)]["detected_s"] for c in set(single)), txt, f"**{txt} s**")
    sev = [rows[("air-turbulence-severe", law)] for law in ("lq", "mpc")]
    assert all(r["departures"] == 0 for r in sev)
    pin(max(r["canard_on_stop_s"] for r in sev), "0.26", "canard on a stop ≤ 0.26 s")
    for law, txt in (("lq", "5.0"), ("mpc", "5.9")):
        pin(max(rows[(c, law)]["bank_after_fault_deg"] for c in set(single)), txt, "reaches 5.0° (LQ) / 5.9° (MPC")
    pin(max(rows[("nominal", law)]["max_bank_deg"] for law in ("lq", "mpc")), "3.4", "against 3.4° without a failure")
    assert "runaway 12 of 12 (LQ) / 11 of 12 (MPC) on the runway\n(12–13° bank)" in README
    for law, n_on, bank in (("lq", 12, "12"), ("mpc", 11, "13")):
        r = rows[("fault-elevon-left-inner-runaway", law)]
        assert round(r["on_runway_pct"] * 12 / 100) == n_on
        pin(r["bank_after_fault_deg"], bank, "(12–13° bank)")
        assert round(rows[("fault-elevon-left-pair-stuck", law)]["on_runway_pct"] * 12 / 100) == 7
