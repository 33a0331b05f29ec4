"""`dlc robustness` with bad input: exit 2, one stderr line naming the input, no traceback, nothing written.

Every case is refused before the campaign starts (no approach is flown)."""

from __future__ import annotations

import pytest
from bad_input_common import READ_ONLY_DIR, UNCREATABLE_DIR, case_argv, expect_bad_input

CASES = {
    # paths (--quick puts its results under <out>/quick: an empty --out must not become /quick)
    "out_empty": (["--out", ""], ["--out", "empty"]),
    "out_empty_quick": (["--quick", "--out", ""], ["--out", "empty"]),
    "out_blank_quick": (["--quick", "--out", "  "], ["--out", "empty"]),
    "out_is_a_file": (["--out", "{file}"], ["--out", "is a file"]),
    "out_parent_is_a_file": (["--quick", "--out", "{file}/sub"], ["--out", "is a file"]),
    "out_read_only": (["--out", READ_ONLY_DIR], ["--out", "not writable"]),
    "out_uncreatable": (["--out", UNCREATABLE_DIR], ["--out", "cannot create"]),
    # numbers
    "seeds_zero": (["--seeds", "0"], ["--seeds", "1 … 1000"]),
    "seeds_huge": (["--seeds", "1001"], ["--seeds"]),
    "seeds_text": (["--seeds", "x"], ["--seeds"]),
    "seeds_float": (["--seeds", "2.5"], ["--seeds"]),
    "workers_negative": (["--workers", "-1"], ["--workers"]),
    "workers_text": (["--workers", "all"], ["--workers"]),
    # scheduler: refused before the output folder is created
    "scheduler_malformed": (["--scheduler", "nonsense"], ["--scheduler", "tcp://host:port"]),
    "scheduler_port_zero": (["--scheduler", "tcp://127.0.0.1:0"], ["--scheduler"]),
    "scheduler_unreachable": (["--scheduler", "tcp://127.0.0.1:9"], ["--scheduler", "unreachable"]),
    "unknown_option": (["--bogus"], ["--bogus"]),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_input(case, tmp_path, capsys, monkeypatch):
    argv, words = CASES[case]
    argv = case_argv(argv, tmp_path)
    expect_bad_input(["robustness", "--no-progress", "--workers", "0", *argv], words, tmp_path, capsys, monkeypatch)
