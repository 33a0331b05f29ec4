"""The dlc command line: help, errors, fly --json smoke test, bench --json."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from dlc import cli


def test_help_lists_commands(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "fly" in out and "bench" in out


def test_python_dash_m_dlc_help():
    r = subprocess.run([sys.executable, "-m", "dlc", "fly", "--help"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0
    assert "--json" in r.stdout and "--duration-s" in r.stdout


@pytest.mark.parametrize("argv", [["fly", "--bogus"], ["no-such-command"], ["fly", "--duration-s", "abc"],
                                  ["fly", "--surfaces", "canard5"], ["fly", "--record-format", "hdf5"],
                                  ["fly", "--record-hz", "ten"]])
def test_bad_options_are_argparse_errors(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    assert exc.value.code == 2
    assert "error" in capsys.readouterr().err


def test_unknown_law_is_an_error(tmp_path, capsys):
    rc = cli.main(["fly", "--law", "no-such-law", "--duration-s", "1", "--out", str(tmp_path)])
    assert rc == 2
    assert "no-such-law" in capsys.readouterr().err


def test_unusable_output_folder_is_named_before_the_flight(tmp_path, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    rc = cli.main(["fly", "--duration-s", "1", "--out", str(blocker / "sub")])
    assert rc == 2
    err = capsys.readouterr().err
    assert "--out" in err and str(blocker / "sub") in err and "Traceback" not in err


def test_non_finite_law_command_is_a_named_error(monkeypatch, capsys, tmp_path):
    from dlc.laws import registry
    from dlc.laws.base import Commands
    from dlc.laws.conventional import ConventionalConfig

    class NanLaw:
        name, rate_hz = "nan-law", 120.0

        def reset(self, meas):
            pass

        def update(self, meas, pilot):
            return Commands(canard_rad=0.0, elevator_rad=float("nan") if meas.t_s > 0.5 else 0.0)

    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._registry()))  # the test law stays local
    registry.register_law(registry.LawSet("nan-law", ConventionalConfig, lambda model, trim, cfg: [NanLaw()],
                                          stick="gamma"))
    rc = cli.main(["fly", "--law", "nan-law", "--duration-s", "2", "--no-plot", "--out", str(tmp_path)])
    assert rc == 1
    err = capsys.readouterr().err
    assert "CommandError" in err and "nan-law" in err and "elevator" in err and "Traceback" not in err


def test_no_command_prints_help(capsys):
    assert cli.main([]) == 2
    assert "usage" in capsys.readouterr().out


def test_fly_json_smoke(tmp_path, capsys):
    rc = cli.main(["fly", "--json", "--duration-s", "8", "--out", str(tmp_path)])
    assert rc == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    s = json.loads(out[0])
    for key in ("law", "duration_s", "final_altitude_m", "max_abs_dtheta_deg", "touchdown"):
        assert key in s
    assert s["law"] == "lq"  # the default: a DLC law
    assert s["duration_s"] == pytest.approx(8.0, abs=0.01)
    assert s["touchdown"] is None
    # 3 s of the glide after 5 s level: below the start altitude, nose moved a little
    assert 560.0 < s["final_altitude_m"] < 600.0
    assert 0.0 < s["max_abs_dtheta_deg"] < 10.0
    assert (tmp_path / "approach.csv").stat().st_size > 1000
    assert (tmp_path / "approach.png").stat().st_size > 10000
    header = (tmp_path / "approach.csv").read_text().splitlines()[0]
    assert "altitude_m" in header and "gamma_rad" in header and "pilot_pitch_stick [norm]" in header


def test_bench_json(capsys):
    rc = cli.main(["bench", "--json", "--duration-s", "0.5", "--repeats", "1", "--approach-s", "1",
                   "--approach-repeats", "1"])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    for key in ("jsbsim_steps_per_s", "loop_steps_per_s", "loop_cost_ratio", "aircraft_vs_f16_step_ratio"):
        assert res[key] > 0
    assert res["loop_cost_ratio"] == pytest.approx(res["jsbsim_steps_per_s"] / res["loop_steps_per_s"], rel=1e-9)
    assert set(res["approach_cost_ratio"]) == {"lq", "mpc", "conventional"} and res["approach_steps"] == 120
    for law, r in res["approach_cost_ratio"].items():
        sp = res["approach_cost_ratio_spread"][law]
        assert r > 0 and sp["min"] <= r <= sp["max"]
        # the ratio is the approach's time per step over the bare step's (same run)
        assert r == pytest.approx(res["approach_us_per_step"][law] / res["approach_bare_us_per_step"][law], rel=1e-9)
        # the JSBSim part of an approach step is timed inside the surface stage's step (not 0); it
        # comes from one more approach, so it is not compared with the other timings (the two runs
        # are separate measurements, and on a busy machine either can be the slower)
        assert 0 < res["approach_jsbsim_us_per_step"][law] < math.inf


def _rec(alpha_deg, agl_m, wow):
    import numpy as np

    from dlc.sim import MEAS_FIELDS, Record

    n = len(alpha_deg)
    cols = {f: np.zeros(n) for f in MEAS_FIELDS}
    cols["t_s"] = np.arange(n) / 120.0
    cols["alpha_rad"] = np.radians(alpha_deg)
    cols["altitude_agl_m"] = np.asarray(agl_m, dtype=float)
    cols["altitude_m"] = np.asarray(agl_m, dtype=float)
    cols["vertical_speed_mps"] = -np.ones(n)
    cols["weight_on_wheels"] = np.asarray(wow, dtype=bool)
    return Record(cols)


def test_summary_reports_departure_and_touchdown():
    from dlc.experiments.approach import summarize
    from dlc.trim import TrimPoint

    tp = TrimPoint(0.1, 0.1, 0.0, 0.0, 0.02, 0.1, 1e4, 95.0, 600.0, 9100.0)
    dep = summarize(_rec([6.0, 20.0, 31.0, 40.0], [10, 9, 8, 7], [0, 0, 0, 0]), tp, "x")
    assert dep["status"] == "departed" and dep["touchdown"] is None
    assert dep["departed"]["t_s"] == pytest.approx(2 / 120)
    td = summarize(_rec([6.0, 6.0, 6.0], [3, 2, 1.6], [0, 0, 1]), tp, "x")
    assert td["status"] == "touchdown" and td["touchdown"]["t_s"] == pytest.approx(2 / 120)
    assert td["touchdown"]["sink_rate_mps"] == pytest.approx(1.0)
    air = summarize(_rec([6.0, 6.0], [30, 29], [0, 0]), tp, "x")
    assert air["status"] == "airborne" and air["touchdown"] is None and air["departed"] is None
    belly = summarize(_rec([6.0, 6.0, 6.0], [3, 2, 1.0], [0, 0, 0]), tp, "x", contact_last=True)
    assert belly["status"] == "touchdown" and belly["touchdown"]["t_s"] == pytest.approx(2 / 120)


def test_gear_up_approach_ends_at_the_first_structural_contact(tmp_path):
    """Gear up, LQ: the tail meets the runway with the c.g. about 1 m up; the run ends
    there, before the contact forces pitch the aircraft (direct lift: θ hardly moved)."""
    from dlc.experiments.approach import ApproachScript, fly

    s, rec = fly(law="lq", out=None, plot=False, script=ApproachScript(gear_down=False))
    assert s["status"] == "touchdown"
    assert 0.5 < s["final_altitude_agl_m"] < 2.0
    assert not rec["weight_on_wheels"].any()
    assert s["max_abs_dtheta_deg"] < 1.0


def test_full_scripted_approach_conventional_touches_down(tmp_path):
    from dlc.experiments.approach import fly

    s, rec = fly(law="conventional", out=tmp_path, plot=False)
    assert s["status"] == "touchdown"
    td = s["touchdown"]
    assert 100.0 < td["t_s"] < 200.0  # 600 m at -3 deg and 95 m/s: about 2 minutes
    assert 0.0 < td["sink_rate_mps"] < 4.0  # flared
    gamma_deg = np.degrees(rec["gamma_rad"])
    t = rec["t_s"] - rec["t_s"][0]
    glide = (t > 20.0) & (rec["altitude_agl_m"] > 30.0)
    assert abs(np.mean(gamma_deg[glide]) + 3.0) < 0.3
    assert np.all(np.abs(rec["speed_mps"][glide] - 95.0) < 5.0)  # the pilot's speed hold


@pytest.mark.slow
@pytest.mark.parametrize("law", ["lq", "mpc"])
def test_full_scripted_approach_dlc_law(tmp_path, law):
    from dlc.experiments.approach import fly

    s, rec = fly(law=law, out=tmp_path, plot=False)
    assert s["law"] == law and s["status"] == "touchdown"
    assert s["max_abs_dtheta_deg"] < 2.0  # direct lift: the flight path moves, the attitude hardly


@pytest.mark.parametrize("argv", [["fly", "--mpc-rate-hz", "7"], ["fly", "--mpc-rate-hz", "240"], ["fly", "--kmax", "0"],
                                  ["steps", "--law", "mpc", "--mpc-rate-hz", "abc"], ["fly", "--horizon", "31"]])
def test_bad_mpc_options_are_usage_errors(argv, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert any(opt in err for opt in ("--mpc-rate-hz", "--kmax", "horizon"))


def test_mpc_options_reach_the_law(tmp_path, capsys):
    rc = cli.main(["fly", "--law", "mpc", "--mpc-rate-hz", "60", "--kmax", "3", "--horizon", "8",
                   "--duration-s", "1", "--no-plot", "--json", "--out", str(tmp_path)])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["law"] == "mpc" and out["law_config"]["rate_hz"] == 60.0
    assert (out["law_config"]["kmax"], out["law_config"]["horizon"]) == (3, 8)
    rc = cli.main(["fly", "--law", "lq", "--mpc-rate-hz", "60", "--duration-s", "0.5", "--no-plot", "--json",
                   "--out", str(tmp_path)])
    assert rc == 2  # the MPC settings are MPC-only: refused for the LQ law, not ignored
    err = capsys.readouterr().err
    assert "--mpc-rate-hz" in err and "lq" in err and "mpc" in err


# ---------------------------------------------------------------- phase 2: absurd commands, pilot, exit codes
def _constant_law(monkeypatch, name, **cmd):
    from dlc.laws import registry
    from dlc.laws.base import Commands
    from dlc.laws.conventional import ConventionalConfig

    class ConstLaw:
        rate_hz = 120.0

        def __init__(self):
            self.name = name

        def reset(self, meas):
            pass

        def update(self, meas, pilot):
            return Commands(**cmd) if meas.t_s > 0.5 else Commands(canard_rad=0.0, elevator_rad=0.0)

    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._registry()))  # the test law stays local
    registry.register_law(registry.LawSet(name, ConventionalConfig, lambda model, trim, cfg: [ConstLaw()],
                                          stick="gamma"))


@pytest.mark.parametrize("channel,value", [("elevator_rad", 1e307), ("canard_rad", -1e307), ("elevator_rad", 2.0)])
def test_absurd_finite_law_command_never_reaches_jsbsim(monkeypatch, capsys, tmp_path, channel, value):
    """A finite but absurd command (1e307 rad would be an infinite degree value) is a CommandError
    naming the law, the channel and the value: exit 1, one line, no traceback."""
    from dlc.sim import Simulator

    written = []
    orig = Simulator._write_outputs

    def spy(self, pilot):
        written.append(self._merged)
        return orig(self, pilot)

    monkeypatch.setattr(Simulator, "_write_outputs", spy)
    _constant_law(monkeypatch, "absurd-law", **({"canard_rad": 0.0, "elevator_rad": 0.0} | {channel: value}))
    rc = cli.main(["fly", "--law", "absurd-law", "--duration-s", "2", "--no-plot", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 1
    assert "CommandError" in err and "absurd-law" in err and channel in err and repr(value) in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert written and all(all(v is None or abs(v) <= math.pi / 2 for v in m) for m in written)


def test_departure_is_exit_1(monkeypatch, capsys, tmp_path):
    """Full elevon trailing edge up: α leaves the aerodata range; dlc fly says DEPARTED and exits 1."""
    _constant_law(monkeypatch, "pitch-up-law", canard_rad=0.0, elevator_rad=math.radians(-28.0))
    rc = cli.main(["fly", "--law", "pitch-up-law", "--duration-s", "20", "--no-plot", "--json", "--out", str(tmp_path)])
    s = json.loads(capsys.readouterr().out)
    assert s["status"] == "departed" and s["departed"]["alpha_deg"] > 29.0
    assert rc == 1 and "departed" in s["outcome_reason"]


def test_departure_definition():
    from dlc.commands.fly import departure

    ok = {"status": "touchdown", "departed": None, "touchdown": {"t_s": 50.0}, "final_altitude_m": 1.0,
          "final_gamma_deg": -1.0, "final_speed_mps": 80.0}
    assert departure(ok) is None
    assert departure(dict(ok, status="airborne", touchdown=None)) is None  # still flying at --duration-s
    assert "departed" in departure(dict(ok, status="departed", departed={"reason": "alpha outside"}))
    assert "gear up" in departure(ok, gear_down=False)  # belly / structure on the runway
    assert "non-finite" in departure(dict(ok, final_gamma_deg=float("nan")))


@pytest.fixture(scope="module")
def trimmed_sim():
    from dlc.laws.base import PilotInput
    from dlc.sim import InitialConditions, Simulator

    s = Simulator()
    s.trim(InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False))
    s.set_laws([])
    s.set_pilot(PilotInput())
    yield s
    s.close()


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), None])
def test_live_pilot_invalid_warns_once_or_is_an_error(trimmed_sim, bad):
    from dlc.laws.base import PilotInput
    from dlc.sim import PilotInputError, PilotInputWarning

    sim = trimmed_sim
    sim.pilot_invalid, sim.pilot_invalid_count = "hold", 0
    sim.set_pilot(lambda m: PilotInput(pitch_stick=bad))
    with pytest.warns(PilotInputWarning, match="pitch_stick") as w:
        sim.run(3 / 120.0)
    assert len(w) == 1 and sim.pilot_invalid_count == 3  # one warning, every sample counted
    sim.pilot_invalid = "error"
    with pytest.raises(PilotInputError, match="pitch_stick"):
        sim.run(1 / 120.0)
    sim.pilot_invalid = "hold"


def test_fly_summary_has_pilot_invalid_count(tmp_path, capsys):
    rc = cli.main(["fly", "--json", "--duration-s", "1", "--no-plot", "--out", str(tmp_path)])
    assert rc == 0
    s = json.loads(capsys.readouterr().out)
    assert s["pilot_invalid_count"] == 0 and s["outcome_reason"] is None


def test_errors_are_one_line_and_debug_shows_the_traceback(tmp_path, capsys):
    rc = cli.main(["study", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "missing.toml" in err
    with pytest.raises((ValueError, FileNotFoundError)):
        cli.main(["--debug", "study", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")])


def test_help_documents_exit_codes(capsys):
    with pytest.raises(SystemExit):
        cli.main(["fly", "--help"])
    out = capsys.readouterr().out
    assert "exit codes" in out and "departed" in out and "bad input" in out


def test_keyboard_interrupt_is_130(monkeypatch, capsys, tmp_path):
    from dlc.commands import fly as fly_cmd

    def interrupted(**kw):
        raise KeyboardInterrupt

    monkeypatch.setattr(fly_cmd, "fly", interrupted)
    assert cli.main(["fly", "--no-plot", "--out", str(tmp_path)]) == 130
    assert "interrupted" in capsys.readouterr().err


def test_fly_record_hz_and_compact_formats(tmp_path, capsys):
    import numpy as np

    rc = cli.main(["fly", "--json", "--no-plot", "--duration-s", "1", "--out", str(tmp_path),
                   "--record-hz", "10", "--record-format", "npz"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out)
    r = s["record"]
    z = np.load(tmp_path / "approach.npz")
    assert r["path"] == str(tmp_path / "approach.npz") and r["format"] == "npz" and r["record_hz"] == 10.0
    assert r["rows"] == 10 == len(z["t_s"])  # 1 s at 120 Hz, every 12th row from the first
    assert r["columns"] == len(z["_units"]) == len(z.files) - 1 and r["bytes"] == (tmp_path / "approach.npz").stat().st_size
    assert z["alpha_rad"].dtype == np.float32 and z["weight_on_wheels"].dtype == bool
    np.testing.assert_allclose(np.diff(z["t_s"]), 0.1, atol=1e-5)
    assert not (tmp_path / "approach.csv").exists() and not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize("argv, msg", [(["--record-hz", "7"], "--record-hz must divide the 120 Hz"),
                                       (["--record-hz", "0"], "--record-hz must divide the 120 Hz")])
def test_fly_bad_record_option_is_a_one_line_error(tmp_path, capsys, argv, msg):
    rc = cli.main(["fly", "--no-plot", "--duration-s", "1", "--out", str(tmp_path)] + argv)
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert msg in err and "\n" not in err and "Traceback" not in err
    assert not list(tmp_path.iterdir())  # refused before the flight


def test_fly_parquet_without_pyarrow_is_a_clear_error(tmp_path, capsys, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "pyarrow", None)  # import pyarrow -> ImportError
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    rc = cli.main(["fly", "--no-plot", "--duration-s", "1", "--out", str(tmp_path), "--record-format", "parquet"])
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert "pyarrow" in err and "dlc[parquet]" in err and "\n" not in err
