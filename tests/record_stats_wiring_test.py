"""Record files and study statistics wiring: the bool column in the compact formats, the
units in the CSV header, and which rows enter the landing statistics."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from dlc.record import Record


def _rec(n=24):
    t = np.arange(n) / 120.0
    return Record({"t_s": t, "mach": np.full(n, 0.28), "q_radps": np.zeros(n), "pilot_pitch_stick": np.zeros(n),
                   "weight_on_wheels": np.arange(n) % 2 == 0, "cmd_canard_rad": np.zeros(n)})


@pytest.mark.parametrize("fmt", ["npz", "parquet"])
def test_weight_on_wheels_stays_a_bool_column(fmt, tmp_path):
    if fmt == "parquet":
        pytest.importorskip("pyarrow")
    path = tmp_path / f"r.{fmt}"
    _rec().save(path, fmt)
    if fmt == "npz":
        z = np.load(path)
        wow, t = z["weight_on_wheels"], z["t_s"]
    else:
        import pyarrow.parquet as pq

        tab = pq.read_table(path)
        assert str(tab.schema.field("weight_on_wheels").type) == "bool"
        wow, t = tab.column("weight_on_wheels").to_numpy(), tab.column("t_s").to_numpy()
    assert wow.dtype == np.bool_ and t.dtype == np.float32
    assert wow.tolist() == [k % 2 == 0 for k in range(24)]


def test_csv_header_names_every_unit(tmp_path):
    """"units in the headers" (README): a column whose name ends in its unit keeps its name,
    every other one gets "[unit]"."""
    path = _rec().to_csv(tmp_path / "r.csv")
    with open(path, newline="") as fh:
        header = next(csv.reader(fh))
    assert header == ["t_s", "mach [-]", "q_radps", "pilot_pitch_stick [norm]", "weight_on_wheels [0/1]",
                      "cmd_canard_rad"]


def _rows(law, values, touchdown="1"):
    return [{"law": law, "seed": str(i + 1), "status": "ok", "touchdown": touchdown,
             "touchdown_along_m": repr(float(v)), "touchdown_across_m": "0.0"} for i, v in enumerate(values)]


def test_runs_without_a_touchdown_are_left_out_of_the_statistics():
    """A run that finished "ok" but never touched down (its along value is where it stopped)
    enters neither the CI of σ nor the paired comparison."""
    from dlc.study.stats import landing_statistics

    rng = np.random.default_rng(5)
    a, b = rng.normal(0, 1, 12), rng.normal(0, 3, 12)
    rows = _rows("lq", a) + _rows("conventional", b)
    ref_law, ref_pair = landing_statistics(rows, ["lq", "conventional"])
    extra = [{"law": "lq", "seed": "13", "status": "ok", "touchdown": "0", "touchdown_along_m": "5000.0",
              "touchdown_across_m": "0.0"},
             {"law": "conventional", "seed": "13", "status": "ok", "touchdown": "False", "touchdown_along_m": "-900.0",
              "touchdown_across_m": "0.0"}]
    law, pair = landing_statistics(rows + extra, ["lq", "conventional"])
    assert law == ref_law
    assert pair["lq_vs_conventional"]["along"]["n"] == 12
    assert pair == ref_pair
    assert all(math.isfinite(v) for v in law["lq"]["touchdown_along_sd_ci_m"])
