"""The time histories of a run (:class:`Record`) and the units of its CSV columns.

Column order and names come from the :class:`~dlc.laws.base.Measurement`,
:class:`~dlc.laws.base.PilotInput` and :class:`~dlc.laws.base.Commands` fields.

Files (:meth:`Record.save`, ``dlc fly --record-format``, ``--record-hz``):

* ``csv`` (default, readable): header with units, ``%.9g`` (9 significant
  digits: a relative error below 1e-8, far below any physical precision);
* ``npz`` (always available): one float32 array per column (``weight_on_wheels``
  as bool) in a compressed NumPy archive, plus ``_units`` (the column units in
  column order); float32 holds 7 significant digits (1 mm in 10 km, 15 µs at 200 s);
* ``parquet`` (optional extra ``parquet``: pyarrow): the same float32 / bool
  columns, zstd-compressed, the units in the schema's field metadata.

``record_hz`` decimates the written rows (every 120/record_hz-th sample,
starting with the first); it must divide 120 Hz. Every file is written
atomically: into a temporary file in the same folder, then ``os.replace``.
"""

from __future__ import annotations

import contextlib
import csv
import operator
from dataclasses import fields
from pathlib import Path
from typing import Sequence

import numpy as np

from dlc.laws.base import BASE_RATE_HZ, Commands, Measurement, PilotInput, make_measurement  # noqa: F401 (re-exported)

#: Measurement field names in order
MEAS_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(Measurement))
PILOT_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(PilotInput))
CMD_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(Commands))
#: record column names of the pilot input and the commands
PILOT_COLUMNS: tuple[str, ...] = tuple(f"pilot_{n}" for n in PILOT_FIELDS)
CMD_COLUMNS: tuple[str, ...] = tuple(f"cmd_{n}" for n in CMD_FIELDS)



#: file formats of :meth:`Record.save` (``dlc fly --record-format``)
RECORD_FORMATS = ("csv", "npz", "parquet")
#: file suffix per format
RECORD_SUFFIX = {"csv": ".csv", "npz": ".npz", "parquet": ".parquet"}
#: number format of the CSV values (9 significant digits)
CSV_FORMAT = "%.9g"


def record_step(record_hz, name: str = "record_hz") -> int:
    """The decimation step 120 / ``record_hz``; ValueError (naming ``name``) unless
    ``record_hz`` divides 120 Hz."""
    ok = isinstance(record_hz, (int, float)) and not isinstance(record_hz, bool) and 0 < record_hz <= BASE_RATE_HZ
    if ok:
        n = BASE_RATE_HZ / record_hz
        ok = abs(n - round(n)) < 1e-9 and abs(BASE_RATE_HZ / round(n) - record_hz) < 1e-9
    if not ok:
        raise ValueError(f"{name} must divide the {BASE_RATE_HZ:g} Hz base rate (120, 60, 40, 30, 24, 20, 15, 12, "
                         f"10, 8, 6, 5, 4, 3, 2, 1, ... Hz), got {record_hz!r}")
    return int(round(BASE_RATE_HZ / record_hz))


def check_record_format(format: str) -> None:
    """ValueError unless ``format`` is one of :data:`RECORD_FORMATS` and can be
    written here (``parquet`` needs pyarrow)."""
    if format not in RECORD_FORMATS:
        raise ValueError(f"record format must be one of {', '.join(RECORD_FORMATS)}, got {format!r}")
    if format == "parquet":
        try:
            import pyarrow.parquet  # noqa: F401
        except ImportError:
            raise ValueError(_NO_PYARROW) from None


_NO_PYARROW = "record format 'parquet' needs pyarrow: pip install 'dlc[parquet]' (or use --record-format npz)"


@contextlib.contextmanager
def _atomic_open(path: Path, mode: str, **kw):
    """Write into a temporary file in the same folder, fsync, then ``os.replace``
    over ``path`` (:func:`dlc.io.atomic_open`: the temporary file is removed on any
    error; an OSError arrives as ``dlc.io.OutputError``, a ValueError naming the path)."""
    from dlc.io import atomic_open

    with atomic_open(path, mode, **kw) as fh:
        yield fh


#: units of the columns whose names do not end in a unit suffix
_UNITLESS = {"mach": "-", "weight_on_wheels": "0/1"}
_UNIT_SUFFIXES = ("_s", "_rad", "_radps", "_mps", "_m", "_pa", "_g", "_norm", "_deg", "_dps", "_n", "_kg", "_hz", "_radps2")


def column_unit(name: str) -> str:
    """The unit of a record column, from its name suffix (``"-"`` if none)."""
    if name in _UNITLESS:
        return _UNITLESS[name]
    base = name[4:] if name.startswith("cmd_") else name
    if name.startswith("pilot_"):
        return "norm"
    for suf in sorted(_UNIT_SUFFIXES, key=len, reverse=True):
        if base.endswith(suf):
            return suf[1:]
    return "-"


class Record:
    """Time histories of a run: ``rec["alpha_rad"]`` is a NumPy array.

    Columns: ``t_s`` and every other :class:`Measurement` field, the pilot
    input ``pilot_pitch_stick`` … ``pilot_throttle_lever``, the merged
    commands ``cmd_canard_rad`` … ``cmd_throttle_norm`` (NaN = not
    commanded), and the laws' telemetry under their own keys (a key that
    clashes with another column is stored as ``"<law name>.<key>"``).
    """

    def __init__(self, columns: dict[str, np.ndarray]):
        n = {len(v) for v in columns.values()}
        if len(n) > 1:
            raise ValueError(f"record columns must have equal length, got lengths {sorted(n)}")
        self._cols = {k: np.asarray(v) for k, v in columns.items()}

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._cols[name]
        except KeyError:
            raise KeyError(f"no record column {name!r}; columns: {', '.join(self._cols)}") from None

    def __contains__(self, name: str) -> bool:
        return name in self._cols

    def __len__(self) -> int:
        return len(self._cols["t_s"]) if "t_s" in self._cols else 0

    def keys(self) -> list[str]:
        return list(self._cols)

    def as_dict(self) -> dict[str, np.ndarray]:
        return dict(self._cols)

    def with_columns(self, columns: dict) -> "Record":
        """This record with ``columns`` added after its own (same length; an existing
        name is replaced in place)."""
        cols = dict(self._cols)
        cols.update(columns)
        return Record(cols)

    def header(self) -> list[str]:
        """CSV header names: the column name when it ends in a unit suffix,
        else ``"name [unit]"``."""
        out = []
        for k in self._cols:
            u = column_unit(k)
            out.append(k if (k.endswith("_" + u) and u != "-") else f"{k} [{u}]")
        return out

    def to_csv(self, path, fmt: str = CSV_FORMAT) -> Path:
        """Write every column as CSV (one row per sample, header with units; ``fmt``
        per value, default 9 significant digits), atomically."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        data = np.column_stack([np.asarray(v, dtype=float) for v in self._cols.values()]) if self._cols else np.zeros((0, 0))
        with _atomic_open(path, "w", newline="") as fh:
            csv.writer(fh).writerow(self.header())
            np.savetxt(fh, data, delimiter=",", fmt=fmt)
        return path

    def units(self) -> list[str]:
        """The unit of every column, in column order (:func:`column_unit`)."""
        return [column_unit(k) for k in self._cols]

    def _compact_columns(self) -> dict[str, np.ndarray]:
        return {k: (np.asarray(v, dtype=bool) if v.dtype == bool else np.asarray(v, dtype=np.float32))
                for k, v in self._cols.items()}

    def to_npz(self, path) -> Path:
        """Write a compressed NumPy archive: float32 columns (bool ``weight_on_wheels``)
        and ``_units``, atomically. Read back with ``np.load(path)``."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        cols = self._compact_columns()
        if "_units" in cols:
            raise ValueError("a record column may not be called '_units' (reserved in the npz file)")
        with _atomic_open(path, "wb") as fh:
            np.savez_compressed(fh, _units=np.array(self.units()), **cols)
        return path

    def to_parquet(self, path) -> Path:
        """Write a Parquet file (float32 / bool columns, zstd, units as field metadata),
        atomically. Needs pyarrow (``pip install 'dlc[parquet]'``)."""
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise ValueError(_NO_PYARROW) from None
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        cols = self._compact_columns()
        schema = pa.schema([pa.field(k, pa.bool_() if v.dtype == bool else pa.float32(), metadata={"unit": u})
                            for (k, v), u in zip(cols.items(), self.units())])
        table = pa.Table.from_arrays([pa.array(v) for v in cols.values()], schema=schema)
        with _atomic_open(path, "wb") as fh:
            pq.write_table(table, fh, compression="zstd")
        return path

    def decimated(self, record_hz: float) -> "Record":
        """Every (120 / ``record_hz``)-th row, starting with the first (``record_hz``
        must divide 120 Hz; 120 returns this record)."""
        step = record_step(record_hz)
        if step == 1:
            return self
        return Record({k: v[::step] for k, v in self._cols.items()})

    def save(self, path, format: str = "csv", record_hz: float = BASE_RATE_HZ) -> dict:
        """Write the record (``format`` csv | npz | parquet, rows decimated to
        ``record_hz``); returns what was written: ``{"path", "format", "rows",
        "columns", "bytes", "record_hz"}``."""
        check_record_format(format)
        rec = self.decimated(record_hz)
        path = Path(path)
        {"csv": rec.to_csv, "npz": rec.to_npz, "parquet": rec.to_parquet}[format](path)
        return {"path": str(path), "format": format, "rows": len(rec), "columns": len(rec.keys()),
                "bytes": path.stat().st_size, "record_hz": float(record_hz)}

    @staticmethod
    def concatenate(records: Sequence["Record"]) -> "Record":
        """Join records of consecutive runs (columns present in all of them)."""
        keys = [k for k in records[0].keys() if all(k in r for r in records)]
        return Record({k: np.concatenate([r[k] for r in records]) for k in keys})


def make_record(rows, prow, crow, trow) -> Record:
    """A :class:`Record` from the loop's per-step rows: measurement tuples, pilot tuples,
    command tuples and telemetry dicts (empty list: no telemetry)."""
    A = np.array(rows, dtype=float).reshape(-1, len(MEAS_FIELDS))
    cols = {n: A[:, j].copy() for j, n in enumerate(MEAS_FIELDS)}
    cols["weight_on_wheels"] = A[:, MEAS_FIELDS.index("weight_on_wheels")] > 0.5
    Pm = np.array(prow, dtype=float).reshape(-1, len(PILOT_FIELDS))
    for j, n in enumerate(PILOT_COLUMNS):
        cols[n] = Pm[:, j].copy()
    C = np.array(crow, dtype=float).reshape(-1, len(CMD_FIELDS))
    for j, n in enumerate(CMD_COLUMNS):
        cols[n] = C[:, j].copy()
    if trow:
        # telemetry columns in the order of first appearance (rows are dicts; the loop
        # records the same dict object while no law updates, and usually every key
        # from the first update on: one pass of itemgetter per distinct dict)
        new_keys = set().union(*trow).difference(cols)
        order: dict = {}
        if new_keys:
            for d in trow:
                for k in d:
                    if k in new_keys and k not in order:
                        order[k] = None
                if len(order) == len(new_keys):
                    break
        keys = list(order)
        if keys:
            get = operator.itemgetter(*keys) if len(keys) > 1 else (lambda d, _k=keys[0]: (d[_k],))
            nan = float("nan")
            vals = []
            last, last_v = None, None
            for d in trow:
                if d is not last:
                    try:
                        last_v = get(d)
                    except KeyError:
                        last_v = tuple(d.get(k, nan) for k in keys)
                    last = d
                vals.append(last_v)
            T = np.array(vals, dtype=float).reshape(-1, len(keys))
            for j, k in enumerate(keys):
                cols[k] = T[:, j].copy()
    return Record(cols)


def _float(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError, OverflowError):
        return float("nan")


def _float_rows(values: list) -> np.ndarray:
    """``values`` (equal-length tuples) as a float array; a value that is no number gives NaN
    (as ``float(v)`` per value with NaN on failure)."""
    try:
        return np.array(values, dtype=float)
    except (TypeError, ValueError, OverflowError):
        return np.array([[_float(v) for v in row] for row in values], dtype=float)


def telemetry_state(held: dict, log) -> dict:
    """The telemetry held after the updates ``log`` (``(step, columns, values)`` tuples, in
    order) on top of ``held`` (column → float); a new dict, columns in order of first
    appearance, each with the value of the last update that had it."""
    out = dict(held)
    latest: dict = {}  # columns tuple → (last log position, its values)
    last = None
    for pos, (_k, cols, _vals) in enumerate(log):
        if cols is not last:
            if cols not in latest:
                for c in cols:
                    out.setdefault(c, float("nan"))
            last = cols
        latest[cols] = pos
    for cols, pos in sorted(latest.items(), key=lambda kv: kv[1]):
        for c, v in zip(cols, log[pos][2]):
            out[c] = _float(v)
    return out


def telemetry_columns(n: int, k0: int, held: dict, log, taken=()) -> dict[str, np.ndarray]:
    """The telemetry columns of ``n`` record rows (row ``r`` = loop step ``k0 + r``, its value
    after the updates of that step), forward-filled from the updates ``log`` (``(step,
    columns, values)`` tuples in order, as :class:`dlc.sim.Simulator` logs them) on top of
    ``held`` (column → float before the first row); NaN before a column's first value;
    columns in order of first appearance, none of ``taken``. The same columns as the rows
    of dicts :func:`make_record` takes (``tests/record_test.py`` compares the two)."""
    order = dict.fromkeys(held)
    groups: dict = {}  # columns tuple → (steps, values, log positions)
    last = None
    for pos, (k, cols, vals) in enumerate(log):
        if cols is not last:
            g = groups.get(cols)
            if g is None:
                g = groups[cols] = ([], [], [])
                for c in cols:
                    order.setdefault(c)
            last = cols
            steps, values, where = g
        steps.append(k)
        values.append(vals)
        where.append(pos)
    parts: dict = {c: [] for c in order}
    for cols, (steps, values, where) in groups.items():
        r = np.asarray(steps, dtype=np.int64) - k0
        V = _float_rows(values).reshape(len(values), len(cols))
        for j, c in enumerate(cols):
            parts[c].append((r, V[:, j], where))
    rows = np.arange(n)
    out: dict[str, np.ndarray] = {}
    skip = set(taken)
    for c in order:
        if c in skip:
            continue
        col = np.full(n, held.get(c, np.nan), dtype=float)
        ps = parts[c]
        if ps:
            if len(ps) == 1:
                r, v = ps[0][0], ps[0][1]
            else:  # a column written under several key sets: its updates in logged order
                o = np.argsort(np.concatenate([p[2] for p in ps]), kind="stable")
                r = np.concatenate([p[0] for p in ps])[o]
                v = np.concatenate([p[1] for p in ps])[o]
            i = np.searchsorted(r, rows, side="right") - 1
            has = i >= 0
            col[has] = v[i[has]]
        out[c] = col
    return out


def with_sensed(rec: Record, sensed: list) -> Record:
    """``rec`` with the sensed values of every :data:`dlc.sensors.SENSED_FIELDS` field
    beside the truth (columns :func:`dlc.sensors.sensed_column`; NaN where a unit gave NaN)."""
    from operator import attrgetter

    from dlc.sensors import SENSED_FIELDS, sensed_column

    get = attrgetter(*SENSED_FIELDS)
    S = np.array([get(m) for m in sensed], dtype=float).reshape(-1, len(SENSED_FIELDS))
    cols = rec.as_dict()
    for j, f in enumerate(SENSED_FIELDS):
        cols[sensed_column(f)] = S[:, j].copy()
    return Record(cols)
