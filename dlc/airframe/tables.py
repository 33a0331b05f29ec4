"""ADMIRE/GAM aerodata tables: loading, evaluation and JSBSim ``<table>`` XML.

The tables live in ``dlc.paths.source_data_dir() / "tables"`` as one JSON file
per table (BUILDUP.md §1).  Each file carries a rectangular ``grid`` (the
union of the block breakpoints of every axis, BUILDUP.md §10) that is
lossless inside its domain (alpha −10…30 deg, Mach up to the first
breakpoint at or above 0.6).  This module works on that grid only:

* :func:`load_table` reads one table into a frozen :class:`Table`;
* :meth:`Table.evaluate` is the clamped multilinear interpolation that
  JSBSim performs on the same grid (and that reproduces ADMIRE's block
  interpolation, BUILDUP.md §1 and §10);
* :meth:`Table.slice` fixes one axis at a constant (for ADMIRE calls with a
  constant argument, e.g. ``CNDEAL(0, alpha)``); multilinear interpolation
  is linear along each axis, so the slice is exact;
* :func:`coarsen_axis` removes breakpoints along one axis while the
  piecewise-linear error at every removed grid node stays below a
  tolerance (used for the few very large alpha unions);
* :func:`table_xml` writes a 1-, 2- or 3-D JSBSim ``<table>`` element.
  Four-dimensional tables are written by the caller as a sum of 3-D tables
  weighted by hat functions of the outermost axis (see ``dlc.airframe.aero``).
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dlc import paths


@dataclass(frozen=True)
class Table:
    """One aerodata table on a rectangular grid.

    Attributes
    ----------
    name : str
        ADMIRE table name (``CNDEAL``) possibly with a suffix for slices.
    axis_names : tuple of str
        Axis names, outermost first (``("elevon", "alpha")``).
    axes : tuple of numpy.ndarray
        Strictly increasing breakpoints of each axis.
    values : numpy.ndarray
        Grid values, ``values.shape == tuple(len(a) for a in axes)``.
    meaning : str
        Short label from the JSON file.
    """

    name: str
    axis_names: tuple
    axes: tuple
    values: np.ndarray = field(repr=False)
    meaning: str = ""

    def __post_init__(self):
        if len(self.axis_names) != len(self.axes):
            raise ValueError(f"table {self.name}: {len(self.axis_names)} axis names for {len(self.axes)} axes")
        shape = tuple(len(a) for a in self.axes)
        if tuple(self.values.shape) != shape:
            raise ValueError(f"table {self.name}: values shape {self.values.shape} != axes {shape}")
        for n, a in zip(self.axis_names, self.axes):
            if len(a) < 1 or np.any(np.diff(a) <= 0):
                raise ValueError(f"table {self.name}: axis {n} must be strictly increasing")

    @property
    def ndim(self) -> int:
        """Number of independent variables."""
        return len(self.axes)

    @property
    def size(self) -> int:
        """Number of grid values."""
        return int(self.values.size)

    def evaluate(self, *args: float) -> float:
        """Clamped multilinear interpolation (ADMIRE's rule, BUILDUP.md §1).

        Parameters
        ----------
        *args : float
            One value per axis, outermost first.  Values outside an axis
            range are clamped to its end (no extrapolation).
        """
        if len(args) != self.ndim:
            raise ValueError(f"table {self.name}: {len(args)} arguments for {self.ndim} axes")
        v = self.values
        for ax, x in zip(self.axes, args):
            v = _interp_first_axis(v, ax, float(x))
        return float(v)

    def slice(self, axis: int, x: float) -> "Table":
        """The table with axis ``axis`` fixed at ``x`` (exact: linear along the axis)."""
        ax = self.axes[axis]
        v = np.moveaxis(self.values, axis, 0)
        v = _interp_first_axis(v, ax, float(x))
        names = self.axis_names[:axis] + self.axis_names[axis + 1:]
        axes = self.axes[:axis] + self.axes[axis + 1:]
        return Table(f"{self.name}@{self.axis_names[axis]}={x:g}", names, axes, np.asarray(v), self.meaning)


def _interp_first_axis(v: np.ndarray, ax: np.ndarray, x: float) -> np.ndarray:
    """Linear interpolation of ``v`` along its first axis, clamped at the ends."""
    n = len(ax)
    if n == 1 or x <= ax[0]:
        return v[0]
    if x >= ax[-1]:
        return v[n - 1]
    i = int(np.searchsorted(ax, x, side="right")) - 1
    i = min(max(i, 0), n - 2)
    t = (x - ax[i]) / (ax[i + 1] - ax[i])
    return v[i] * (1.0 - t) + v[i + 1] * t


def tables_dir() -> Path:
    """Folder holding the ``<NAME>.json`` table files."""
    return paths.source_data_dir() / "tables"


@functools.lru_cache(maxsize=None)
def load_table(name: str) -> Table:
    """Load table ``name`` (``tables/<name>.json``) from its rectangular grid.

    Raises
    ------
    ValueError
        If no such table file exists (the message lists where it looked).
    """
    path = tables_dir() / f"{name}.json"
    if not path.is_file():
        raise ValueError(f"table name {name!r}: no file {path}")
    with open(path, encoding="utf-8") as fh:
        d = json.load(fh)
    g = d["grid"]
    names = tuple(a["name"] for a in g["axes"])
    axes = tuple(np.asarray(a["values"], dtype=float) for a in g["axes"])
    values = np.asarray(g["values"], dtype=float)
    return Table(name, names, axes, values, d.get("meaning", ""))


def coarsen_axis(table: Table, axis: int, tol: float) -> tuple[Table, float]:
    """Drop breakpoints of one axis while the interpolation error stays ≤ ``tol``.

    The grid is piecewise linear along the axis between its breakpoints, so
    the largest error of a coarser axis occurs at a dropped breakpoint; the
    error is measured there over every grid line of the other axes (and the
    multilinear interpolation in the other axes is a convex combination of
    these lines, so the bound holds everywhere).  The end points are kept.

    Parameters
    ----------
    table : Table
        Table to coarsen.
    axis : int
        Axis index (0 = outermost).
    tol : float
        Largest accepted absolute error, > 0.

    Returns
    -------
    (Table, float)
        The coarser table and the largest error actually made.
    """
    if not tol > 0:
        raise ValueError(f"tol must be > 0, got {tol}")
    if not 0 <= axis < table.ndim:
        raise ValueError(f"axis must be in 0..{table.ndim - 1}, got {axis}")
    x = table.axes[axis]
    v = np.moveaxis(table.values, axis, 0).reshape(len(x), -1)
    keep = [0]
    a = 0
    n = len(x)
    worst = 0.0
    while a < n - 1:
        b = a + 1
        best_err = 0.0
        # extend the segment a..j as long as every node between stays within tol
        for j in range(a + 2, n):
            t = (x[a + 1:j] - x[a]) / (x[j] - x[a])
            approx = v[a][None, :] * (1 - t)[:, None] + v[j][None, :] * t[:, None]
            err = float(np.max(np.abs(approx - v[a + 1:j])))
            if err <= tol:
                b, best_err = j, err
            else:
                break
        keep.append(b)
        worst = max(worst, best_err)
        a = b
    idx = np.asarray(keep)
    newv = np.take(table.values, idx, axis=axis)
    axes = table.axes[:axis] + (x[idx],) + table.axes[axis + 1:]
    return Table(table.name, table.axis_names, axes, newv, table.meaning), worst


def _fmt(x: float) -> str:
    s = f"{x:.8g}"
    return "0" if s in ("-0", "0") else s


def table_xml(table: Table, props: tuple, indent: str = "") -> str:
    """JSBSim ``<table>`` element for a 1-, 2- or 3-D table.

    Parameters
    ----------
    table : Table
        The table; 1 to 3 axes.
    props : tuple of str
        Property name fed to each axis, outermost first.
    indent : str
        Prefix of every line.

    Notes
    -----
    Axis mapping: 1-D → ``row``; 2-D → ``row`` (outer), ``column`` (inner);
    3-D → ``table`` (outer), ``row``, ``column``.  JSBSim holds the end
    values outside the breakpoints, as ADMIRE does.
    """
    if len(props) != table.ndim:
        raise ValueError(f"table {table.name}: {len(props)} properties for {table.ndim} axes")
    if not 1 <= table.ndim <= 3:
        raise ValueError(f"table {table.name}: JSBSim tables have 1..3 axes, got {table.ndim}")
    i1 = indent + "  "
    i2 = indent + "    "
    out = [f"{indent}<table name=\"{table.name}\">" if False else f"{indent}<table>"]
    kinds = {1: ["row"], 2: ["row", "column"], 3: ["table", "row", "column"]}[table.ndim]
    for k, p in zip(kinds, props):
        out.append(f"{i1}<independentVar lookup=\"{k}\">{p}</independentVar>")

    def two_d(vals, rows, cols, ind):
        lines = [ind + "          " + " ".join(_fmt(c) for c in cols)]
        for r, row in zip(rows, vals):
            lines.append(ind + _fmt(r) + " " + " ".join(_fmt(c) for c in row))
        return lines

    if table.ndim == 1:
        out.append(f"{i1}<tableData>")
        out += [f"{i2}{_fmt(x)} {_fmt(y)}" for x, y in zip(table.axes[0], table.values)]
        out.append(f"{i1}</tableData>")
    elif table.ndim == 2:
        out.append(f"{i1}<tableData>")
        out += two_d(table.values, table.axes[0], table.axes[1], i2)
        out.append(f"{i1}</tableData>")
    else:
        for bp, sub in zip(table.axes[0], table.values):
            out.append(f"{i1}<tableData breakPoint=\"{_fmt(bp)}\">")
            out += two_d(sub, table.axes[1], table.axes[2], i2)
            out.append(f"{i1}</tableData>")
    out.append(f"{indent}</table>")
    return "\n".join(out)
