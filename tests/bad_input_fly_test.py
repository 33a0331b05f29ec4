"""`dlc fly` with bad input: exit 2, one stderr line naming the input, no traceback, nothing written.

Every case is refused before the aircraft is loaded (the whole module runs in about a second)."""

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
    # numbers out of range, inf, nan, wrong types
    "duration_inf": (["--duration-s", "inf"], ["--duration-s", "3600"]),
    "duration_1e9": (["--duration-s", "1e9"], ["--duration-s", "3600"]),
    "duration_nan": (["--duration-s", "nan"], ["--duration-s"]),
    "duration_zero": (["--duration-s", "0"], ["--duration-s"]),
    "duration_negative": (["--duration-s", "-5"], ["--duration-s"]),
    "duration_text": (["--duration-s", "abc"], ["--duration-s"]),
    "port_zero": (["--flightgear-port", "0"], ["--flightgear-port", "65535"]),
    "port_huge": (["--flightgear-port", "70000"], ["--flightgear-port"]),
    "port_text": (["--flightgear-port", "x"], ["--flightgear-port"]),
    "rate_far_below_1hz": (["--law", "mpc", "--mpc-rate-hz", "0.01"], ["--mpc-rate-hz", "5"]),
    "rate_1hz": (["--law", "mpc", "--mpc-rate-hz", "1"], ["--mpc-rate-hz"]),
    "rate_not_a_divisor": (["--law", "mpc", "--mpc-rate-hz", "7"], ["--mpc-rate-hz"]),
    "rate_above_loop": (["--law", "mpc", "--mpc-rate-hz", "240"], ["--mpc-rate-hz"]),
    "rate_nan": (["--law", "mpc", "--mpc-rate-hz", "nan"], ["--mpc-rate-hz"]),
    "rate_inf": (["--law", "mpc", "--mpc-rate-hz", "inf"], ["--mpc-rate-hz"]),
    "horizon_low": (["--law", "mpc", "--horizon", "1"], ["horizon"]),
    "horizon_high": (["--law", "mpc", "--horizon", "31"], ["horizon"]),
    "horizon_float": (["--law", "mpc", "--horizon", "5.5"], ["horizon"]),
    "kmax_zero": (["--law", "mpc", "--kmax", "0"], ["--kmax"]),
    "kmax_text": (["--law", "mpc", "--kmax", "many"], ["--kmax"]),
    "surfaces": (["--surfaces", "canard5"], ["--surfaces"]),
    "pilot_invalid": (["--pilot-invalid", "ignore"], ["--pilot-invalid"]),
    "unknown_option": (["--bogus"], ["--bogus"]),
    "unknown_law": (["--law", "no-such-law"], ["no-such-law", "lq"]),
    # options that do not apply to the chosen law
    "rate_with_lq": (["--law", "lq", "--mpc-rate-hz", "60"], ["--mpc-rate-hz", "lq", "mpc"]),
    "horizon_with_lq": (["--law", "lq", "--horizon", "8"], ["--horizon", "lq", "mpc"]),
    "kmax_with_lq": (["--law", "lq", "--kmax", "3"], ["--kmax", "lq", "mpc"]),
    "horizon_with_conventional": (["--law", "conventional", "--horizon", "8"], ["--horizon", "conventional"]),
    "kmax_with_osqp": (["--law", "mpc-osqp", "--kmax", "3"], ["--kmax", "mpc-osqp"]),
    # --flightgear / --realtime (the fgfs command is printed only once every input is checked)
    "realtime_zero": (["--realtime", "0"], ["--realtime", "(0, 100]"]),
    "realtime_negative": (["--realtime", "-1"], ["--realtime"]),
    "realtime_inf": (["--realtime", "inf"], ["--realtime"]),
    "realtime_nan": (["--realtime", "nan"], ["--realtime"]),
    "realtime_above_100": (["--realtime", "101"], ["--realtime", "100"]),
    "realtime_text": (["--realtime", "fast"], ["--realtime"]),
    "flightgear_realtime_zero": (["--flightgear", "--realtime", "0"], ["--realtime"]),
    "flightgear_port_privileged": (["--flightgear", "--flightgear-port", "80"], ["--flightgear-port", "1024"]),
    "port_privileged": (["--flightgear-port", "80"], ["--flightgear-port", "1024"]),
    # --fault SURFACE:KIND:TIME_S[:ANGLE_DEG]
    "fault_empty": (["--fault", ""], ["--fault", "SURFACE:KIND:TIME_S"]),
    "fault_one_field": (["--fault", "elevon-left-inner"], ["--fault", "SURFACE:KIND:TIME_S"]),
    "fault_five_fields": (["--fault", "elevon-left-inner:stuck:20:1:2"], ["--fault", "SURFACE:KIND:TIME_S"]),
    "fault_unknown_surface": (["--fault", "wing:stuck:20"], ["--fault", "surface", "canard-left"]),
    "fault_unknown_kind": (["--fault", "elevon-left-inner:melted:20"], ["--fault", "kind", "stuck"]),
    "fault_time_text": (["--fault", "elevon-left-inner:stuck:soon"], ["--fault", "TIME_S", "number"]),
    "fault_time_negative": (["--fault", "elevon-left-inner:stuck:-5"], ["--fault", "time_s"]),
    "fault_time_nan": (["--fault", "elevon-left-inner:stuck:nan"], ["--fault", "time_s"]),
    "fault_time_inf": (["--fault", "elevon-left-inner:stuck:inf"], ["--fault", "time_s"]),
    "fault_angle_for_stuck": (["--fault", "elevon-left-inner:stuck:20:5"], ["--fault", "angle_deg", "stuck-at"]),
    "fault_two_on_one_surface": (["--fault", "elevon-left-inner:stuck:20", "--fault", "elevon-left-inner:floating:30"],
                                 ["--fault", "more than one"]),
    # other inputs
    "seed_negative": (["--seed", "-1"], ["--seed"]),
    "seed_huge": (["--seed", str(2**32)], ["--seed"]),
    "sensors_unknown": (["--sensors", "perfect"], ["--sensors", "typical"]),
    "record_hz_zero": (["--record-hz", "0"], ["--record-hz", "120"]),
    "record_format_unknown": (["--record-format", "hdf5"], ["--record-format"]),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_input(case, tmp_path, capsys, monkeypatch):
    argv, words = CASES[case]
    argv = case_argv(argv, tmp_path)
    expect_bad_input(["fly", "--no-plot", *argv], words, tmp_path, capsys, monkeypatch)
