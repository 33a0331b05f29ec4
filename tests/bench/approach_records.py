"""Save the records of 25 s approaches at full precision, or compare two saved sets (issue 10:
"same results bit for bit" across a performance change).

``PYTHONPATH=. python tests/bench/approach_records.py save PREFIX [CASE ...]`` (repository root of the
tree to measure) flies ``dlc.experiments.approach.fly(duration_s=25, seed=1)`` for each case — sensed
(``typical``) lq, mpc and conventional, and three fault approaches — and writes ``PREFIX-<case>.npz``
(float64); ``python tests/bench/approach_records.py compare PREFIX_A PREFIX_B`` lists, per case, the
columns that differ (NaN equal to NaN; the wall-clock ``mpc_solve_us`` left out). Not a test.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

CASES = ("lq", "mpc", "conventional", "lq_stuck", "mpc_float", "conv_runaway")


def _cases():
    from dlc.faults import Fault

    return {
        "lq": dict(law="lq", sensors="typical"),
        "mpc": dict(law="mpc", sensors="typical"),
        "conventional": dict(law="conventional", sensors="typical"),
        "lq_stuck": dict(law="lq", sensors="typical", faults=[Fault("elevon-left-inner", "stuck", 8.0)]),
        "mpc_float": dict(law="mpc", sensors="typical", faults=[Fault("canard-left", "floating", 10.0)]),
        "conv_runaway": dict(law="conventional", faults=[Fault("elevon-right-outer", "runaway", 9.0)]),
    }


def save(prefix, sel):
    import numpy as np

    from dlc.experiments.approach import fly

    cases = _cases()
    for k in sel or CASES:
        _summary, rec = fly(duration_s=25.0, plot=False, seed=1, **cases[k])
        np.savez(f"{prefix}-{k}.npz", **{c: np.asarray(v, dtype=float) for c, v in rec.as_dict().items()})
        print(k, len(rec), "rows")


def compare(a, b, sel):
    import numpy as np

    for k in sel or CASES:
        x, y = np.load(f"{a}-{k}.npz"), np.load(f"{b}-{k}.npz")
        cols = sorted(set(x.files) | set(y.files))
        bad = [c for c in cols if c != "mpc_solve_us" and not (c in x.files and c in y.files and x[c].shape == y[c].shape
                                                                  and np.array_equal(x[c], y[c], equal_nan=True))]
        print(k, len(cols), "columns,", len(x["t_s"]), "rows; differ:", bad)


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "save":
        save(sys.argv[2], sys.argv[3:])
    elif len(sys.argv) >= 4 and sys.argv[1] == "compare":
        compare(sys.argv[2], sys.argv[3], sys.argv[4:])
    else:
        sys.exit(__doc__)
