"""The robustness campaign (issue 9 item 5; ``dlc robustness``; docs/faults.md §8).

Cases × laws × seeds flown through the study runner (:func:`dlc.study.runner.run_study`:
processes or a Dask cluster, resumable from ``<out>/results.csv``, progress bar), each
case a :class:`~dlc.study.scenario.Scenario` derived from the default landing study
(``scripts/landing_default.toml``: 10.5 km, 3° path from 600 m, light turbulence, 3 m/s
crosswind) with **the laws kept at their nominal design** (``[design] model = "nominal"``:
designed on the unperturbed aircraft at 600 m / 95 m/s / γ −3° / gear down, flown on the
perturbed one; :mod:`dlc.study.perturb`):

* parameters: mass full / light, c.g. ±2 % MAC, Cm ±20 %, Cm_α ±20 %, actuators twice as slow;
* off-design: 85 and 105 m/s, the same approach 900 m higher (runway at 950 m), laws
  designed gear up flown gear down;
* sensors: every case flies the scenario default ``typical`` set; ``sensors-degraded`` the
  degraded one;
* air: moderate turbulence, severe turbulence (45 kt at 20 ft, severity 6);
* faults (at :data:`FAULT_TIME_S` after the start, on the 3° path): each of the six
  pitch/roll surfaces stuck where it is (at its trim), the left inner elevon stuck at
  +5°, floating, and running away to its upper stop; both left elevons stuck (the
  issue's case).

Every case flies the active actuator test while DLC flies (``[aircraft] surface_test_signal``,
docs/faults.md §2b: a null-space 4 Hz test signal and a lock-in check per surface, so a surface
stuck where its command stays is declared too). Fault case names contain ``stuck``,
``floating`` or ``runaway``; the severe case ``severe``. The table (:func:`summarize`): per case and law ``n``, ``departed``,
``departures`` (runs stopped by the divergence guard), ``on_runway_pct``, touchdown
scatter, ``max_bank_deg`` (airborne), ``bank_after_fault_deg`` (from 5 s after the fault),
``detected_s`` (slowest detection, from the fault's injection), ``reverted`` (runs), ``false_alarms`` (sum) and
``canard_on_stop_s`` (longest time on a canard stop, worst run).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from dlc.faults import Fault
from dlc.study.scenario import AircraftSection, DesignSection, Scenario, load_scenario

LAWS = ("lq", "mpc", "conventional")
#: the fault time after the start of the approach [s] (established on the 3° path)
FAULT_TIME_S = 30.0
SEEDS_FULL = tuple(range(1, 13))
SEEDS_QUICK = (1,)
PITCH_ROLL = ("canard-left", "canard-right", "elevon-left-inner", "elevon-left-outer", "elevon-right-inner",
              "elevon-right-outer")
#: MIL-F-8785C severe: 45 kt at 20 ft, severity 6 (the issue's case)
SEVERE_WIND_MPS = 45.0 * 0.514444


@dataclass(frozen=True)
class Case:
    """One campaign case: ``group`` (parameters, off-design, air, faults) and its scenario."""

    name: str
    group: str
    scenario: Scenario


def _base() -> Scenario:
    return load_scenario("landing_default")


def _sensors(name: str):
    from dlc.sensors import sensor_config

    return sensor_config(name)


def cases(quick: bool = False) -> list[Case]:
    """The campaign's cases (``quick``: the six stuck surfaces, one floating, severe turbulence)."""
    b = _base()
    nominal = DesignSection(model="nominal")
    # every case flies the active actuator test (docs/faults.md §2b) while DLC flies
    b = replace(b, design=nominal, aircraft=AircraftSection(surface_test_signal=True))

    def mk(name, group, **kw):
        return Case(name, group, replace(b, name=name, **kw))

    def ini(**kw):
        return replace(b.initial, **kw)

    def ac(**kw):
        return replace(b.aircraft, **kw)

    def fault(surface, kind, **kw):
        return (Fault(surface, kind, time_s=FAULT_TIME_S, **kw),)

    severe = mk("air-turbulence-severe", "air",
                turbulence=replace(b.turbulence, level="custom", windspeed_20ft_mps=SEVERE_WIND_MPS, severity=6))
    stuck = [mk(f"fault-{s}-stuck", "faults", faults=fault(s, "stuck")) for s in PITCH_ROLL]
    floating = mk("fault-elevon-left-inner-floating", "faults", faults=fault("elevon-left-inner", "floating"))
    if quick:
        return stuck + [floating, severe]
    return [
        mk("nominal", "parameters"),
        mk("mass-full", "parameters", initial=ini(mass_case="full")),
        mk("mass-light", "parameters", initial=ini(mass_case="light")),
        mk("cg-aft-2pct", "parameters", aircraft=ac(cg_shift_mac_pct=2.0)),
        mk("cg-fwd-2pct", "parameters", aircraft=ac(cg_shift_mac_pct=-2.0)),
        mk("cm-plus-20pct", "parameters", aircraft=ac(cm_scale=1.2)),
        mk("cm-minus-20pct", "parameters", aircraft=ac(cm_scale=0.8)),
        mk("cmalpha-plus-20pct", "parameters", aircraft=ac(cm_alpha_scale=1.2)),
        mk("cmalpha-minus-20pct", "parameters", aircraft=ac(cm_alpha_scale=0.8)),
        mk("actuators-2x-slow", "parameters", aircraft=ac(actuator_tau_scale=2.0)),
        mk("speed-85", "off-design", initial=ini(speed_mps=85.0)),
        mk("speed-105", "off-design", initial=ini(speed_mps=105.0)),
        mk("altitude-plus-900m", "off-design", initial=ini(altitude_m=1500.0), runway=replace(b.runway, elevation_m=950.0)),
        mk("design-gear-up", "off-design", design=replace(nominal, gear_down=False)),
        mk("sensors-degraded", "sensors", sensors=_sensors("degraded")),
        mk("air-turbulence-moderate", "air", turbulence=replace(b.turbulence, level="moderate")),
        severe,
        *stuck,
        mk("fault-elevon-left-inner-stuck-plus5", "faults", faults=fault("elevon-left-inner", "stuck-at", angle_deg=5.0)),
        floating,
        mk("fault-elevon-left-inner-runaway", "faults", faults=fault("elevon-left-inner", "runaway")),
        # the case: both left elevons stuck (beyond one per side: DLC reverts)
        mk("fault-elevon-left-pair-stuck", "faults",
           faults=fault("elevon-left-inner", "stuck") + fault("elevon-left-outer", "stuck")),
    ]


def plan(quick: bool = False, laws=LAWS, seeds=None) -> list:
    """[(scenario, law, seed)] of the campaign."""
    seeds = tuple(seeds) if seeds is not None else (SEEDS_QUICK if quick else SEEDS_FULL)
    return [(c.scenario, law, s) for c in cases(quick) for s in seeds for law in laws]


def run_campaign(out_dir, quick: bool = False, workers: int = 1, laws=LAWS, seeds=None, progress: bool = True,
                 scheduler: str | None = None) -> dict:
    """Fly the campaign (resumable in ``out_dir``), write the tables and plots; return the table."""
    from dlc.study.runner import run_study

    for law in laws:
        if law not in LAWS:
            raise ValueError(f"robustness laws must be among {', '.join(LAWS)}, got {law!r}")
    out = Path(out_dir)
    runs = plan(quick, laws, seeds)
    rows = run_study(runs, out, workers=workers, scheduler=scheduler, progress=progress)
    table = summarize(rows, cases(quick), laws)
    write_tables(table, out)
    return table


def _f(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _sd(x) -> float | None:
    x = [v for v in x if math.isfinite(v)]
    return float(np.std(x, ddof=1)) if len(x) >= 2 else None


def _max(x) -> float | None:
    x = [v for v in x if not math.isnan(v)]
    return float(max(x)) if x else None


def summarize(rows, case_list, laws=LAWS) -> dict:
    """``{"cases": [one dict per case and law]}`` from the runner's rows."""
    by = {}
    for r in rows:
        by.setdefault((r["scenario"], r["law"]), []).append(r)
    out = []
    for c in case_list:
        for law in laws:
            rs = by.get((c.name, law), [])
            n = len(rs)
            dep = sum(r["status"] == "diverged" for r in rs)
            failed = sum(r["status"] == "failed" for r in rs)
            on = sum(str(r.get("on_runway")) in ("1", "True") for r in rs)
            det = [_f(r.get("detected_s")) for r in rs]
            is_fault = bool(c.scenario.faults)
            row = {
                "case": c.name, "group": c.group, "law": law, "n": n, "departed": dep > 0, "departures": dep,
                "failed_runs": failed,
                "on_runway_pct": 100.0 * on / n if n else None,
                "touchdown_along_sd_m": _sd([_f(r.get("touchdown_along_m")) for r in rs]),
                "touchdown_across_sd_m": _sd([_f(r.get("touchdown_across_m")) for r in rs]),
                "touchdown_across_max_m": _max([abs(_f(r.get("touchdown_across_m"))) for r in rs]),
                "max_bank_deg": _max([_f(r.get("max_bank_deg")) for r in rs]),
                "bank_after_fault_deg": _max([_f(r.get("bank_after_fault_deg")) for r in rs]) if is_fault else None,
                "detected_s": (None if any(math.isinf(d) for d in det) else _max(det)) if is_fault else None,
                "undetected": sum(math.isinf(d) for d in det) if is_fault else 0,
                "reverted": sum(_f(r.get("reverted")) == 1.0 for r in rs),
                "false_alarms": int(sum(_f(r.get("false_alarms")) for r in rs if math.isfinite(_f(r.get("false_alarms"))))),
                "canard_on_stop_s": _max([_f(r.get("canard_on_stop_s")) for r in rs]),
                "max_sink_rate_mps": _max([_f(r.get("sink_rate_mps")) for r in rs]),
            }
            out.append(row)
    return {"cases": out}


_MD_COLS = (("case", "case"), ("law", "law"), ("n", "n"), ("departures", "dep."), ("on_runway_pct", "on rwy %"),
            ("touchdown_along_sd_m", "σ along m"), ("touchdown_across_sd_m", "σ across m"),
            ("touchdown_across_max_m", "max across m"), ("max_sink_rate_mps", "max sink m/s"),
            ("max_bank_deg", "max bank °"), ("bank_after_fault_deg", "bank after fault °"),
            ("detected_s", "detected s"), ("reverted", "reverted"), ("false_alarms", "false alarms"),
            ("canard_on_stop_s", "canard on stop s"))


def _cell(v) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.3g}" if abs(v) < 10 else f"{v:.0f}"
    return str(v)


def markdown(table: dict) -> str:
    lines = ["| " + " | ".join(h for _, h in _MD_COLS) + " |", "|" + " --- |" * len(_MD_COLS)]
    for r in table["cases"]:
        cells = [_cell(r[k]) for k, _ in _MD_COLS]
        if r.get("undetected"):  # a fault never declared (e.g. a stuck surface whose command never moved away)
            cells[[k for k, _ in _MD_COLS].index("detected_s")] = f"never ({r['undetected']})"
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_tables(table: dict, out_dir) -> list[Path]:
    """``robustness.md``, ``robustness.json``, ``robustness.csv`` and ``robustness.png`` in ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "robustness.md", out / "robustness.json", out / "robustness.csv"]
    paths[0].write_text(markdown(table))
    paths[1].write_text(json.dumps(table, indent=1))
    keys = list(table["cases"][0]) if table["cases"] else []
    with open(paths[2], "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in table["cases"]:
            w.writerow({k: ("" if r[k] is None else r[k]) for k in keys})
    try:
        paths.append(plot(table, out / "robustness.png"))
    except ImportError:  # pragma: no cover - matplotlib is a dependency
        pass
    return paths


def plot(table: dict, path) -> Path:
    """Bars per case: on-runway %, worst bank after the fault (or max bank), canard on stop, per law."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = table["cases"]
    names = list(dict.fromkeys(r["case"] for r in rows))
    laws = list(dict.fromkeys(r["law"] for r in rows))
    get = {(r["case"], r["law"]): r for r in rows}
    fig, axes = plt.subplots(3, 1, figsize=(max(8, 0.45 * len(names) * len(laws) / 2), 10), sharex=True)
    x = np.arange(len(names))
    w = 0.8 / max(len(laws), 1)
    for j, law in enumerate(laws):
        def vals(k, alt=None):
            out = []
            for n in names:
                r = get.get((n, law), {})
                v = r.get(k)
                if v is None and alt:
                    v = r.get(alt)
                out.append(np.nan if v is None else float(v))
            return out
        axes[0].bar(x + j * w, vals("on_runway_pct"), w, label=law)
        axes[1].bar(x + j * w, vals("bank_after_fault_deg", "max_bank_deg"), w, label=law)
        axes[2].bar(x + j * w, vals("canard_on_stop_s"), w, label=law)
    axes[0].set_ylabel("on runway [%]")
    axes[0].axhline(95.0, color="k", lw=0.8, ls="--")
    axes[1].set_ylabel("bank after fault / max [deg]")
    axes[1].axhline(5.0, color="k", lw=0.8, ls="--")
    axes[2].set_ylabel("canard on stop [s]")
    axes[2].axhline(1.0, color="k", lw=0.8, ls="--")
    axes[0].legend()
    axes[2].set_xticks(x + w * (len(laws) - 1) / 2)
    axes[2].set_xticklabels(names, rotation=70, ha="right", fontsize=7)
    fig.suptitle("dlc robustness (laws at their nominal design)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
