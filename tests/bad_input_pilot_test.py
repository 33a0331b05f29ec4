"""`dlc pilot` with bad input: exit 2, one stderr line naming the input, no traceback, nothing written.

No terminal or joystick is needed: the keyboard is replaced by a stand-in that records that it
was opened and closed (the real one needs a tty), so the checks after the inceptors are opened
(``--out``) are reached; no case flies."""

from __future__ import annotations

import pytest
from bad_input_common import READ_ONLY_DIR, UNCREATABLE_DIR, case_argv, expect_bad_input

CASES = {
    # paths
    "out_empty": (["--out", ""], ["--out", "empty"]),
    "out_blank": (["--out", "  "], ["--out", "empty"]),
    "out_is_a_file": (["--out", "{file}"], ["--out", "is a file"]),
    "out_parent_is_a_file": (["--out", "{file}/sub"], ["--out", "is a file"]),
    "out_read_only": (["--out", READ_ONLY_DIR], ["--out", "not writable"]),
    "out_uncreatable": (["--out", UNCREATABLE_DIR], ["--out", "cannot create"]),
    "input_config_missing": (["--input-config", "/nonexistent/input.toml"], ["/nonexistent/input.toml"]),
    "input_config_is_a_file_path": (["--input-config", "{file}/input.toml"], ["input.toml"]),
    "scenario_missing": (["no_such_scenario"], ["no_such_scenario"]),
    # numbers and choices
    "realtime_zero": (["--realtime", "0"], ["--realtime", "(0, 100]"]),
    "realtime_nan": (["--realtime", "nan"], ["--realtime"]),
    "realtime_inf": (["--realtime", "inf"], ["--realtime"]),
    "realtime_text": (["--realtime", "slow"], ["--realtime"]),
    "port_privileged": (["--flightgear-port", "80"], ["--flightgear-port", "1024"]),
    "port_huge": (["--flightgear-port", "70000"], ["--flightgear-port", "65535"]),
    "port_text": (["--flightgear-port", "x"], ["--flightgear-port"]),
    "seed_negative": (["--seed", "-1"], ["--seed"]),
    "seed_huge": (["--seed", str(2**32)], ["--seed"]),
    "seed_text": (["--seed", "x"], ["--seed"]),
    "law_unknown": (["--law", "nope"], ["nope", "lq"]),
    "input_unknown": (["--input", "mouse"], ["--input", "keyboard"]),
    "unknown_option": (["--bogus"], ["--bogus"]),
}


class _Keyboard:
    """Stand-in for dlc.pilot.keyboard.KeyboardInput (which needs a terminal)."""

    opened = closed = 0

    def __init__(self, cfg):
        type(self).opened += 1

    def status(self, text):
        pass

    def close(self):
        type(self).closed += 1


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_input(case, tmp_path, capsys, monkeypatch):
    import dlc.experiments.piloted as piloted
    import dlc.pilot.keyboard as keyboard

    def no_flight(*a, **kw):
        raise AssertionError("a bad input reached the flight")

    monkeypatch.setattr(keyboard, "KeyboardInput", _Keyboard)
    monkeypatch.setattr(piloted, "fly_piloted", no_flight)
    _Keyboard.opened = _Keyboard.closed = 0
    argv, words = CASES[case]
    argv = case_argv(argv, tmp_path)
    expect_bad_input(["pilot", *argv], words, tmp_path, capsys, monkeypatch)
    assert _Keyboard.opened == _Keyboard.closed  # the terminal is given back


def test_no_terminal_is_a_one_line_error(tmp_path, capsys, monkeypatch):
    """The real keyboard without a tty (pytest's stdin): exit 2, one line, nothing written."""
    expect_bad_input(["pilot", "--out", str(tmp_path / "out")], ["--input keyboard", "terminal"], tmp_path, capsys,
                     monkeypatch)
