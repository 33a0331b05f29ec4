"""End-to-end approaches on the nonlinear aircraft, every law, and the CLI."""

import json
import math

import pytest

from dlc.study import runner
from dlc.study.scenario import load_scenario, scenario_from_dict

LAWS = ("lq", "mpc", "conventional")


def short_final(start_m=1200.0):
    """The quick scenario on a shorter final (≈ 13 s of flight), 3 m/s crosswind,
    no turbulence (the pipeline test; turbulence is in the slow tests)."""
    sc = load_scenario("landing_quick")
    return sc.replace(initial=sc.initial.__class__(altitude_m=50.0 + start_m * math.tan(math.radians(3.0)),
                                                    speed_mps=95.0, gamma_deg=-3.0, gear_down=True),
                      duration_s=40.0, seeds=(1,), turbulence=sc.turbulence.__class__())


def check_landing(row, turbulence=True):
    assert row["status"] == "ok", row.get("reason")
    assert row["touchdown"] and row["on_runway"]
    assert abs(row["touchdown_along_m"]) < 150.0
    assert abs(row["touchdown_across_m"]) < 10.0
    assert 2.0 < row["sink_rate_mps"] < 8.0  # no flare: ≈ V sin 3° = 5 m/s
    assert row["gamma_rms_deg"] < 2.0
    if turbulence:
        # the turbulence moves the path (the DLC laws' gust alleviation leaves
        # the pilot almost nothing to do: 0 stick inputs is a valid result)
        assert row["gamma_rms_deg"] > 0.01
    tr = row["_trace"]
    assert tr["t_s"][-1] == pytest.approx(row["t_touchdown_s"], abs=0.2)


def test_short_approach_every_law():
    """One fast default test: a short final per law, end to end (≈ 4 s)."""
    sc = short_final()
    for law in LAWS:
        check_landing(runner.run_one(sc, law, 1), turbulence=False)


def test_cli_quick_json(tmp_path, capsys):
    from dlc.cli import main

    rc = main(["study", "--quick", "--seeds", "1", "--laws", "conventional", "--workers", "0", "--out", str(tmp_path),
               "--json", "--no-progress", "--no-plots"])
    out = json.loads(capsys.readouterr().out)
    s = out["conventional"]
    for k in ("n", "touchdown_along_mean_m", "touchdown_along_sd_m", "touchdown_across_sd_m", "sink_rate_mean_mps",
              "gamma_rms_deg", "stick_inputs_mean", "failed"):
        assert k in s
    assert rc == 0 and s["n"] == 1 and s["failed"] == 0
    assert (tmp_path / "landing_quick" / "results.csv").exists()


def test_cli_rejects_bad_laws(capsys):
    from dlc.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["study", "--laws", "lq,pid"])
    assert exc.value.code == 2 and "pid" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_full_default_approach(law):
    sc = load_scenario("landing_default")
    check_landing(runner.run_one(sc, law, 1))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["steady_turbulence_light", "wind_step_horizontal", "wind_step_vertical"])
def test_disturbance_scenarios_every_law(name):
    sc = load_scenario(name)
    for law in LAWS:
        row = runner.run_one(sc, law, 1, with_trace=False)
        assert row["status"] == "ok", (law, row.get("reason"))
        assert math.isfinite(row["gamma_var_deg2"])


@pytest.mark.slow
def test_study_report_figures(tmp_path):
    from dlc.cli import main

    rc = main(["study", "--quick", "--seeds", "2", "--workers", "2", "--out", str(tmp_path), "--no-progress"])
    d = tmp_path / "landing_quick"
    assert rc in (0, 1)
    for f in ("touchdown_scatter.png", "approach_traces.png", "stick_traces.png", "summary.md", "summary.json"):
        assert (d / f).exists(), f
