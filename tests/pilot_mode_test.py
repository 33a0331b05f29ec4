"""dlc pilot: the input layer (config, shaping, scripted fake, keyboard on a pty and in tmux) and a
piloted approach scored like a study run."""

from __future__ import annotations

import dataclasses
import os
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

from dlc.pilot.inputs import InceptorState, InputConfig, ScriptedInput, load_input_config, shape
from dlc.study.runway import DEFAULT_AIRFIELD


def test_dead_band_and_expo_keep_full_deflection_full():
    assert shape(0.04, 0.05, 0.3) == 0.0
    assert shape(1.0, 0.05, 0.3) == pytest.approx(1.0)
    assert shape(-1.0, 0.05, 0.0) == pytest.approx(-1.0)
    assert shape(0.525, 0.05, 0.0) == pytest.approx(0.5)
    assert 0 < shape(0.5, 0.05, 0.5) < shape(0.5, 0.05, 0.0)


def test_input_config_ranges_and_toml(tmp_path):
    with pytest.raises(ValueError, match=r"input.dead_band = 0.7 out of range; allowed 0 … 0.5"):
        InputConfig(dead_band=0.7)
    f = tmp_path / "in.toml"
    f.write_text("[input]\ndead_band = 0.1\npitch_axis = 4\n")
    c = load_input_config(f)
    assert c.dead_band == 0.1 and c.pitch_axis == 4
    f.write_text("dead_bnd = 0.1\n")
    with pytest.raises(ValueError, match="unknown key"):
        load_input_config(f)


def test_scripted_input_applies_changes_from_their_time():
    s = ScriptedInput([(1.0, {"pitch": 0.5}), (2.0, {"mode": "setpoint", "engaged": False})])
    assert s.poll(10.0) == InceptorState()
    assert s.poll(11.0).pitch == 0.5
    st = s.poll(12.5)
    assert st.mode == "setpoint" and not st.engaged and st.pitch == 0.5


def test_keyboard_keys_on_a_pty_move_the_inceptors():
    from dlc.pilot.keyboard import KeyboardInput

    master, slave = os.openpty()
    with open(slave, "rb", buffering=0) as tty_in, open(os.devnull, "w") as out:
        kb = KeyboardInput(InputConfig(key_step=0.1), stream=tty_in, out=out, throttle_trim=0.3)
        try:
            os.write(master, b"ssdmer")
            time.sleep(0.05)
            st = kb.poll(0.0)
            assert st.pitch == pytest.approx(0.2) and st.roll == pytest.approx(0.1)
            assert st.mode == "setpoint" and not st.engaged and st.throttle == pytest.approx(0.35)
            os.write(master, b"cq")
            time.sleep(0.05)
            st = kb.poll(0.1)
            assert st.pitch == 0.0 and st.roll == 0.0 and st.quit
        finally:
            kb.close()
    os.close(master)


def _short_landing():
    from dlc.study.scenario import load_scenario

    sc = load_scenario("landing_essp09")
    return sc.replace(initial=dataclasses.replace(sc.initial, altitude_m=DEFAULT_AIRFIELD.elevation_m + 104.8), duration_s=40.0,
                      turbulence=dataclasses.replace(sc.turbulence, level="none"))


def test_a_piloted_approach_is_scored_like_a_study_run(tmp_path):
    """2 km final at ESSP 09, hands off except a set-point/delta switch and 1 s with the law off."""
    from dlc.experiments.piloted import append_row, fly_piloted
    from dlc.study import runner

    sc = _short_landing()
    src = ScriptedInput([(4.0, {"mode": "setpoint"}), (5.0, {"mode": "delta"}), (8.0, {"engaged": False}),
                         (9.0, {"engaged": True})])
    row = fly_piloted(sc, "lq", src)
    assert row["status"] == "ok", row["reason"]
    assert row["law"] == "lq-piloted"
    # on the 3° path through the aim point, hands off: the touchdown is near the aim point
    assert abs(row["touchdown_along_m"]) < 40.0 and row["on_runway"]
    rec = row["_record"]
    t = rec["t_s"]
    off = (t > 8.2) & (t < 8.9)
    on = (t > 2.0) & (t < 7.9)
    assert np.all(np.isnan(rec["cmd_canard_rad"][off]))      # disengaged: the conventional FCS flies
    assert np.all(np.isfinite(rec["cmd_canard_rad"][on]))
    path = append_row(tmp_path, sc, row)
    rows = runner.read_rows(path)
    assert len(rows) == 1 and set(rows[0]) == set(runner.COLUMNS) and rows[0]["law"] == "lq-piloted"


@pytest.mark.slow
def test_the_keyboard_mode_in_a_terminal_multiplexer(tmp_path):
    """dlc pilot in a tmux pane: keys sent with send-keys, the status line read with capture-pane
    (needs tmux: apt-get install -y tmux; without a terminal multiplexer the pty test covers the keys)."""
    assert shutil.which("tmux"), "tmux is not installed (apt-get install -y tmux)"
    sc = tmp_path / "short.toml"
    sc.write_text('[scenario]\nkind = "landing"\nduration_s = 8.0\n[initial]\naltitude_m = 114.6\n')
    name = f"dlcpilot{os.getpid()}"
    cmd = (f"cd {os.getcwd()} && {sys.executable} -m dlc pilot {sc} --realtime 1 --out {tmp_path}/o; "
           f"echo EXIT=$?; sleep 30")
    subprocess.run(["tmux", "new-session", "-d", "-s", name, "-x", "200", "-y", "20", cmd], check=True)
    try:
        screen = ""
        deadline = time.time() + 60
        while "γ" not in screen and time.time() < deadline:
            time.sleep(0.5)
            screen = subprocess.run(["tmux", "capture-pane", "-p", "-t", name], capture_output=True, text=True).stdout
        assert "keys: w/s pitch" in screen and "lq delta" in screen
        subprocess.run(["tmux", "send-keys", "-t", name, "m"], check=True)
        time.sleep(1.0)
        screen = subprocess.run(["tmux", "capture-pane", "-p", "-t", name], capture_output=True, text=True).stdout
        assert "lq setpoint" in screen
        subprocess.run(["tmux", "send-keys", "-t", name, "q"], check=True)
        while "EXIT=" not in screen and time.time() < deadline:
            time.sleep(0.5)
            screen = subprocess.run(["tmux", "capture-pane", "-p", "-t", name], capture_output=True, text=True).stdout
        assert "EXIT=1" in screen and "the pilot quit" in screen and "piloted.csv" in screen
    finally:
        subprocess.run(["tmux", "kill-session", "-t", name], capture_output=True)


def test_the_piloted_row_sits_in_the_study_summary_beside_the_models(tmp_path):
    """A piloted row (a scripted person) and one pilot-model row of the same scenario: the
    study's report has both laws in its table and its touchdown scatter."""
    from dlc.experiments.piloted import append_row, fly_piloted, read_piloted_rows
    from dlc.study import report, runner
    from dlc.study.runway import RunwayGeometry

    sc = _short_landing().replace(laws=("lq",), seeds=(1,))
    row = fly_piloted(sc, "lq", ScriptedInput([]))
    append_row(tmp_path, sc, row)
    folder = tmp_path / sc.name
    model = runner.run_study(runner.plan([sc]), folder, workers=0, progress=False)
    rows = model + read_piloted_rows(folder, sc)
    assert [r["law"] for r in rows] == ["lq", "lq-piloted"]
    summary = report.write_report(sc, rows, folder, geometry=RunwayGeometry.from_scenario(sc), plots=True)
    assert set(summary) >= {"lq", "lq-piloted"} and summary["lq-piloted"]["n"] == 1
    assert "lq-piloted" in (folder / "summary.md").read_text()
    assert (folder / "touchdown_scatter.png").stat().st_size > 0
    # another scenario's content does not pick the row up
    assert read_piloted_rows(folder, sc.replace(duration_s=41.0)) == []


def test_the_dlc_study_command_shows_a_piloted_landing_of_the_same_scenario_file(tmp_path, capsys):
    """The command path: a scripted person flies the scenario file and the row is appended where
    ``dlc pilot`` puts it; ``dlc study FILE --json`` (the pilot model) then has ``lq-piloted`` beside
    ``lq`` in its JSON and summary.md, with the piloted touchdown."""
    import json

    from dlc.cli import main
    from dlc.experiments.piloted import append_row, fly_piloted
    from dlc.study.scenario import load_scenario

    f = tmp_path / "short.toml"
    f.write_text('[scenario]\nkind = "landing"\nduration_s = 40.0\nlaws = ["lq"]\nseeds = [1]\n'
                 f'[initial]\naltitude_m = {DEFAULT_AIRFIELD.elevation_m + 104.8}\n[turbulence]\nlevel = "none"\n')
    sc = load_scenario(str(f))
    row = fly_piloted(sc, "lq", ScriptedInput([(3.0, {"pitch": 0.1}), (4.0, {"pitch": 0.0})]))
    assert row["status"] == "ok", row["reason"]
    append_row(tmp_path / "o", sc, row)
    capsys.readouterr()
    assert main(["study", str(f), "--workers", "0", "--no-progress", "--no-plots", "--out", str(tmp_path / "o"),
                 "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["lq"]["n"] == 1 and summary["lq-piloted"]["n"] == 1
    md = (tmp_path / "o" / sc.name / "summary.md").read_text()
    line = next(ln for ln in md.splitlines() if ln.startswith("| lq-piloted |"))
    assert f"{row['touchdown_along_m']:.1f}" in line


def test_dlc_study_watches_only_one_run(tmp_path, capsys):
    from dlc.cli import main

    rc = main(["study", "landing_quick", "--realtime", "--workers", "0", "--out", str(tmp_path), "--no-plots"])
    assert rc == 2
    assert "one law (--laws) and one seed" in capsys.readouterr().err


@pytest.mark.slow
def test_dlc_study_paces_a_single_run_with_the_same_row(tmp_path):
    from dlc.cli import main
    from dlc.study import runner

    base = ["study", "landing_quick", "--laws", "lq", "--seeds", "1", "--workers", "0", "--no-plots",
            "--no-progress", "--json"]
    t0 = time.perf_counter()
    assert main(base + ["--out", str(tmp_path / "a"), "--realtime", "10"]) == 0
    wall = time.perf_counter() - t0
    assert main(base + ["--out", str(tmp_path / "b")]) == 0
    a = runner.read_rows(tmp_path / "a" / "landing_quick" / "results.csv")[0]
    b = runner.read_rows(tmp_path / "b" / "landing_quick" / "results.csv")[0]
    assert wall >= float(a["sim_time_s"]) / 10.0
    for k in runner.COLUMNS:
        if k != "wall_s":
            assert a[k] == b[k], k


class _FakeJoystick:
    def __init__(self, axes, buttons):
        self.axes, self.buttons = axes, buttons

    def init(self):
        pass

    def get_numaxes(self):
        return len(self.axes)

    def get_axis(self, i):
        return self.axes[i]

    def get_numbuttons(self):
        return len(self.buttons)

    def get_button(self, i):
        return self.buttons[i]


def _fake_pygame(monkeypatch, sticks):
    import types

    pg = types.SimpleNamespace(init=lambda: None, quit=lambda: None,
                               event=types.SimpleNamespace(pump=lambda: None))
    pg.joystick = types.SimpleNamespace(init=lambda: None, get_count=lambda: len(sticks),
                                        Joystick=lambda i: sticks[i])
    monkeypatch.setitem(sys.modules, "pygame", pg)


def test_joystick_without_pygame_or_device_is_a_clear_error(monkeypatch):
    from dlc.pilot.inputs import JoystickInput

    monkeypatch.setitem(sys.modules, "pygame", None)  # not installed
    with pytest.raises(RuntimeError, match=r"pip install 'dlc\[pilot\]'"):
        JoystickInput()
    _fake_pygame(monkeypatch, [])
    with pytest.raises(RuntimeError, match="no joystick found"):
        JoystickInput()


def test_joystick_axes_and_buttons_map_through_the_config(monkeypatch):
    """A pygame-like device (no hardware): pygame's axis 1 reads −1 pushed forward = PilotInput's push."""
    from dlc.pilot.inputs import JoystickInput

    js = _FakeJoystick(axes=[0.03, -1.0, 0.0, 0.5], buttons=[0, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    _fake_pygame(monkeypatch, [js])
    src = JoystickInput(InputConfig(dead_band=0.05, expo=0.0))
    st = src.poll(0.0)
    assert st.pitch == pytest.approx(-1.0) and st.roll == 0.0        # roll inside the dead band
    assert st.pedal == pytest.approx((0.5 - 0.05) / 0.95)
    assert st.mode == "delta" and st.engaged and st.throttle is None
    js.buttons[1] = 1                                                 # mode button pressed ...
    assert src.poll(0.1).mode == "setpoint"
    assert src.poll(0.2).mode == "setpoint"                           # ... and held: one switch
    js.buttons[1] = 0
    js.buttons[0] = 1                                                 # engage button
    assert not src.poll(0.3).engaged
    js.buttons[9] = 1
    assert src.poll(0.4).quit


def test_dlc_pilot_refuses_a_keyboard_without_a_terminal_and_bad_options(capsys):
    from dlc.cli import main

    assert main(["pilot", "--input", "keyboard"]) == 2      # pytest's stdin is not a tty
    assert "needs a terminal" in capsys.readouterr().err
    assert main(["pilot", "--law", "nope"]) == 2
    assert "unknown law" in capsys.readouterr().err
    assert main(["pilot", "--realtime", "0"]) == 2
    assert "realtime factor" in capsys.readouterr().err
