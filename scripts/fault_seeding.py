"""Fault-seeding exercise (issue 12, "The suite"): does the fast test set catch faults in the wiring?

Copies the worktree to a scratch folder (never touches the checkout), then for
each fault: applies one textual patch (``old`` → ``new``, which must occur
exactly once), runs only the relevant fast test files (``-x``, not slow), records
*caught* (the tests fail) or *survived* (they pass), and restores the file.
A baseline run without any fault must pass first for every test set used.

Usage (from the worktree root)::

    /work/venv/bin/python scripts/fault_seeding.py [--only ID[,ID...]] [--json]

Every fault is non-equivalent by construction (each changes a result a user
can see: a key, a score, a command, an error); ``owner`` says whose file it is
in ("hardening" = this branch's files, else the module's owner).
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Fault:
    id: str
    file: str
    old: str
    new: str
    tests: tuple[str, ...]
    owner: str = "hardening"
    what: str = ""
    held_out: bool = False  # seeded after the tests were written (an independent check of the suite)


LAW_TESTS = ("tests/laws_nan_test.py", "tests/mpc_wiring_test.py", "tests/lq_test.py", "tests/mpc_test.py",
             "tests/trim_alpha_test.py", "tests/fastmpc_test.py")
RESULT_TESTS = ("tests/runner_test.py", "tests/results_test.py", "tests/scenario_test.py")
SCEN_TESTS = ("tests/scenario_test.py", "tests/bad_input_scenario_test.py", "tests/scenario_hypothesis_test.py")
RUNNER_TESTS = ("tests/runner_test.py", "tests/results_test.py")
CLI_TESTS = ("tests/bad_input_fly_test.py", "tests/bad_input_steps_test.py", "tests/bad_input_margins_test.py",
             "tests/bad_input_study_test.py", "tests/bad_input_disturbances_test.py", "tests/bad_input_bench_test.py",
             "tests/bad_input_pilot_test.py", "tests/bad_input_robustness_test.py", "tests/cli_test.py")
SCORE_TESTS = ("tests/scoring_test.py", "tests/scoring_geometry_test.py", "tests/report_test.py")
SENSOR_TESTS = ("tests/sensors_test.py", "tests/estimation_test.py", "tests/sensed_laws_test.py",
                "tests/channel_guard_test.py")
FAULT_TESTS = ("tests/monitor_test.py", "tests/allocation_test.py", "tests/reversion_test.py", "tests/faults_test.py",
               "tests/monitor_wiring_test.py")
FG_TESTS = ("tests/geo_test.py", "tests/flightgear_test.py", "tests/view_wiring_test.py")
RECORD_TESTS = ("tests/record_test.py", "tests/cli_test.py", "tests/record_stats_wiring_test.py")
STATS_TESTS = ("tests/stats_test.py", "tests/report_test.py", "tests/record_stats_wiring_test.py")

FAULTS = (
    # ---- resume keys
    Fault("key-ignores-pilot", "dlc/study/results.py", 'NOT_IN_KEY = ("name", "description", "laws", "seeds")',
          'NOT_IN_KEY = ("name", "description", "laws", "seeds", "pilot")', RESULT_TESTS,
          what="results.run_key ignores the [pilot] table"),
    Fault("key-ignores-law-config", "dlc/study/results.py",
          '"law_config": _norm(law_config, "law_config")', '"law_config": None', RESULT_TESTS,
          what="results.run_key ignores the law configuration"),
    Fault("scenario-hash-ignores-gust", "dlc/study/scenario.py",
          'for k in ("name", "description", "laws", "seeds"):\n        d.pop(k)',
          'for k in ("name", "description", "laws", "seeds", "gust"):\n        d.pop(k)', RESULT_TESTS,
          what="scenario_hash (the runner's key today) ignores the [gust] table"),
    Fault("runner-key-ignores-law", "dlc/study/runner.py",
          "return R.run_key(scenario, law, seed, law_config_of(law)", "return R.run_key(scenario, 'x', seed, law_config_of(law)",
          RESULT_TESTS, owner="hardening2", what="runner.run_key drops the law"),
    Fault("runner-key-ignores-flying-config", "dlc/study/runner.py",
          "law_config_of(law) if law_config is None else law_config)", "law_config)",
          RESULT_TESTS, owner="hardening2", what="runner.run_key leaves out the config of the law that flies"),
    Fault("results-no-numeric-check", "dlc/study/results.py", "            _check_row(p, line, row)\n",
          "            pass\n", RESULT_TESTS, what="a non-numeric results field is accepted on resume"),
    Fault("results-no-truncate-on-enospc", "dlc/study/results.py",
          "                os.ftruncate(self.fd, size)  # no partial row left behind",
          "                pass  # no partial row left behind", RESULT_TESTS,
          what="a failed append leaves a partial row"),
    # ---- scoring constants
    Fault("gear-aft-sign", "dlc/study/scoring.py", "aft_m=(lx + rx) / 2 - cx", "aft_m=cx - (lx + rx) / 2",
          SCORE_TESTS, what="main gear placed ahead of the c.g."),
    Fault("gear-below-zero", "dlc/study/scoring.py", "below_m=cz - (lz + rz) / 2", "below_m=0.0 * cz",
          SCORE_TESTS, what="main gear height ignored"),
    Fault("on-runway-ignores-track", "dlc/study/scoring.py", "abs(across) + half_track_m <= geometry.width_m / 2",
          "abs(across) <= geometry.width_m / 2", SCORE_TESTS, what="on_runway checks the mid-point only"),
    Fault("summary-sd-ddof0", "dlc/study/scoring.py", "float(np.std(v, ddof=1)) if v.size > 1",
          "float(np.std(v, ddof=0)) if v.size > 1", SCORE_TESTS, what="σ as population SD"),
    Fault("gamma-var-is-sd", "dlc/study/scoring.py", '"gamma_var_deg2": float(np.var(g)),',
          '"gamma_var_deg2": float(np.std(g)),', SCORE_TESTS, what="γ variance reported as SD"),
    # ---- scenario checks
    Fault("no-altitude-cross-check", "dlc/study/scenario.py", "        if h < MIN_HEIGHT_ABOVE_RUNWAY_M:\n",
          "        if False:\n", SCEN_TESTS, what="start below the runway accepted"),
    Fault("no-empty-file-check", "dlc/study/scenario.py", "    if not data:\n        raise ValueError(\n",
          "    if False:\n        raise ValueError(\n", SCEN_TESTS, what="empty file runs a default study"),
    Fault("range-no-upper", "dlc/study/scenario.py", "        if not lo <= value <= hi:\n",
          "        if not lo <= value:\n", SCEN_TESTS, what="values above the range accepted"),
    Fault("name-not-checked", "dlc/study/scenario.py", '        check_slug(self.name, "scenario.name")\n',
          "        pass\n", SCEN_TESTS, what="scenario name used as a path unchecked"),
    Fault("runway-start-distance-sin", "dlc/study/runway.py",
          "d0 = h / math.tan(math.radians(rw.glide_slope_deg))", "d0 = h / math.sin(math.radians(rw.glide_slope_deg))",
          SCORE_TESTS + ("tests/scenario_test.py",), what="computed start distance off the glide path"),
    # ---- output paths
    Fault("safe-child-no-resolve-check", "dlc/io.py", "    if child.parent != base:\n",
          "    if False:\n", ("tests/io_test.py",), what="a symlinked name may leave --out"),
    Fault("atomic-no-cleanup", "dlc/io.py", "    except OSError as exc:\n        _unlink(tmp)\n",
          "    except OSError as exc:\n", ("tests/io_test.py",), what="a failed write leaves its temporary file"),
    # ---- report
    Fault("report-json-nan", "dlc/study/report.py", "return None if math.isnan(float(obj)) else float(obj)",
          "return float(obj)", SCORE_TESTS, what="NaN written into summary.json (invalid strict JSON)"),
    Fault("report-drops-failed-list", "dlc/study/report.py", "    if failed:\n        text +=",
          "    if False:\n        text +=", SCORE_TESTS, what="summary.md omits the runs that did not finish"),
    # ---- laws: NaN handling, MPC warm start, α_trim window
    Fault("lq-nan-check-alpha-only", "dlc/laws/base.py",
          '{"alpha_rad": math.pi / 2, "theta_rad": math.pi / 2, "gamma_rad": math.pi / 2, "q_radps": 5.0}',
          '{"alpha_rad": math.pi / 2}', LAW_TESTS, owner="hardening2",
          what="LQ: NaN in q/θ/γ reaches the integrator (frozen forever)"),
    Fault("lq-plausible-finite-only", "dlc/laws/base.py", "        if not -bound <= v <= bound:  # False for NaN too",
          "        if not math.isfinite(v):", LAW_TESTS, owner="hardening2",
          what="LQ: one finite absurd sample (1e300) enters the integrator"),
    Fault("mpc-no-warm-start-shift", "dlc/laws/mpc.py", "ur, shift=True)", "ur, shift=False)", LAW_TESTS,
          owner="laws (other helper)", what="MPC: warm start not shifted"),
    Fault("mpc-alpha-trim-window-1", "dlc/laws/mpc.py",
          'DLCFrontEnd(self.config.stick, self.config.trim_alpha_window, self.config.limits, "MPC",',
          'DLCFrontEnd(self.config.stick, 1, self.config.limits, "MPC",', LAW_TESTS, owner="laws (other helper)",
          what="MPC: α_trim window ignored"),
    Fault("lq-alpha-trim-window-1", "dlc/laws/lq.py",
          'DLCFrontEnd(self.config.stick, self.config.trim_alpha_window, self.config.limits, "LQ",',
          'DLCFrontEnd(self.config.stick, 1, self.config.limits, "LQ",', LAW_TESTS, owner="laws (other helper)",
          what="LQ: α_trim window ignored"),
    Fault("mpc-shifted-plan-index", "dlc/laws/mpc.py", "u = self._plan[self._plan_next].copy()",
          "u = self._plan[0].copy()", LAW_TESTS, owner="laws (other helper)",
          what="MPC fallback re-applies the plan's first move instead of the shifted one"),
    # ---- phase-2 wiring (hardening2): runner lock, processes, exit codes, command limit, CLI checks
    Fault("runner-no-lock", "dlc/study/runner.py", "    with FolderLock(out):\n",
          "    with open(os.devnull):\n", RUNNER_TESTS, owner="hardening2",
          what="two studies on the same --out both fly"),
    Fault("runner-no-pdeathsig", "dlc/study/runner.py", "initializer=_worker_init, initargs=(os.getpid(),)",
          "initializer=None", RUNNER_TESTS, owner="hardening2", what="pool workers outlive a killed parent"),
    Fault("runner-sigterm-default", "dlc/study/runner.py", "old_term = signal.signal(signal.SIGTERM, _sigterm)",
          "old_term = None", RUNNER_TESTS, owner="hardening2", what="SIGTERM does not shut the pool down"),
    Fault("runner-trace-failure-crashes", "dlc/study/runner.py",
          "except (OutputError, ValueError) as exc:  # a full disk", "except KeyError as exc:  # a full disk",
          RUNNER_TESTS, owner="hardening2", what="a trace that cannot be stored crashes the study"),
    Fault("runner-append-failure-ignored", "dlc/study/runner.py",
          '        raise StudyAborted(f"results not recorded, study stopped: {exc}") from None\n',
          "        pass\n", RUNNER_TESTS, owner="hardening2", what="a failed results append is ignored"),
    Fault("runner-fresh-ignored", "dlc/study/runner.py", "        if fresh:\n            _start_over(out)",
          "        if False:\n            _start_over(out)", RUNNER_TESTS, owner="hardening2",
          what="--fresh does not start over"),
    Fault("scheduler-no-form-check", "dlc/study/runner.py",
          '    if not m or not 1 <= int(m.group("port")) <= 65535:\n', "    if False:\n", RUNNER_TESTS,
          owner="hardening2", what="a malformed --scheduler reaches distributed.Client"),
    Fault("study-no-results-precheck", "dlc/commands/study.py",
          '        read_results(out / "results.csv")  # ResultsError', "        pass  # ResultsError", CLI_TESTS,
          owner="hardening2", what="a damaged results.csv is reported after the progress lines"),
    Fault("cli-no-error-wrapper", "dlc/cli.py", "    except (ValueError, OutputError, FileNotFoundError) as exc:",
          "    except (OutputError,) as exc:", CLI_TESTS, owner="hardening2",
          what="a ValueError from a command ends in a traceback"),
    Fault("cli-argparse-two-lines", "dlc/cli.py",
          '        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\\n")',
          "        super().error(message)", CLI_TESTS, owner="hardening2", what="usage + error (two lines)"),
    Fault("fly-departed-exit-0", "dlc/commands/fly.py", "    return 1 if why else 0\n", "    return 0\n", CLI_TESTS,
          owner="hardening2", what="dlc fly exits 0 after the aircraft departed"),
    Fault("fly-gear-up-contact-ok", "dlc/commands/fly.py", '    if not gear_down and summary.get("touchdown"):',
          "    if False:", CLI_TESTS, owner="hardening2", what="a gear-up ground contact counts as a landing"),
    Fault("law-options-ignored", "dlc/commands/__init__.py",
          "        if getattr(args, dest, None) is not None and not _option_applies(ls, dest):",
          "        if False:", CLI_TESTS, owner="hardening2", what="--mpc-rate-hz etc. silently ignored for lq"),
    Fault("kmax-applies-to-osqp", "dlc/commands/__init__.py",
          '        return getattr(ls.config(), "solver", "fast") == "fast"', "        return True", CLI_TESTS,
          owner="hardening2", what="--kmax accepted for the OSQP law (not used there)"),
    Fault("mpc-rate-no-range", "dlc/laws/mpc.py", '        _finite("rate_hz", self.rate_hz, 5.0, 120.0)',
          "        pass", CLI_TESTS + ("tests/mpc_test.py",), owner="hardening2",
          what="an MPC rate far below 1 Hz accepted"),
    Fault("command-limit-finite-only", "dlc/sim.py",
          "                    if v is not None and not -CMD_LIMIT <= v <= CMD_LIMIT:  # NaN fails too",
          "                    if v is not None and not math.isfinite(v):", CLI_TESTS, owner="hardening2",
          what="a finite absurd law command (1e307 rad) reaches JSBSim"),
    Fault("pilot-invalid-silent", "dlc/pilot/inceptors.py", "        if self.invalid_count == 0:\n", "        if False:\n",
          CLI_TESTS, owner="hardening2", what="non-finite pilot input replaced without a warning"),
    # ---- phase 3 (harden3): code added since phase 2 — sensors, estimation, surface faults, FlightGear,
    #      real-time pacing, record formats, study statistics (written before any new test)
    Fault("channel-hold-one-step-long", "dlc/sensors/channel.py", "        self.left = self.divisor\n",
          "        self.left = self.divisor + 1\n", SENSOR_TESTS, owner="sensors",
          what="a unit samples every divisor+1 steps (wrong sample-and-hold rate)"),
    Fault("channel-wrap-unanchored", "dlc/sensors/channel.py", "            v = x + _wrap(v - x)",
          "            v = _wrap(v)", SENSOR_TESTS, owner="sensors",
          what="an angle output is wrapped to ±π, not kept within π of the input (ψ = 270° reads −90°)"),
    Fault("channel-drift-not-stationary", "dlc/sensors/channel.py",
          "self.drift_c = drift_sd * math.sqrt(max(1.0 - drift_phi * drift_phi, 0.0))", "self.drift_c = drift_sd",
          SENSOR_TESTS, owner="sensors", what="Gauss-Markov drift driven without √(1 − φ²): its sd grows"),
    Fault("guard-stale-held-values", "dlc/laws/estimation.py",
          "            last.update(zip(GUARDED_FIELDS, self._last_tuple))\n", "            pass\n", SENSOR_TESTS,
          owner="sensors", what="ValidityGuard holds the value from its reset, not the last valid sample"),
    Fault("guard-inf-passes", "dlc/laws/estimation.py", "        if s - s == 0.0:", "        if s == s:",
          SENSOR_TESTS, owner="sensors", what="ValidityGuard lets ±inf through (checks NaN only)"),
    Fault("guarded-law-engages-raw", "dlc/laws/estimation.py", "                m = replace(m, **vals)\n",
          "                pass\n", SENSOR_TESTS, owner="sensors",
          what="GuardedLaw (auto-throttle, lateral) engages on the raw sample, not the filtered references"),
    Fault("monitor-counter-up-only", "dlc/laws/monitor.py",
          "        elif self.count > 0:\n            self.count -= 1\n", "        elif False:\n            self.count -= 1\n",
          FAULT_TESTS, owner="faults", what="persistence counter never counts down: scattered misses add up"),
    Fault("monitor-lost-signal-not-a-miss", "dlc/laws/monitor.py", "            miss = True\n",
          "            miss = False\n", FAULT_TESTS, owner="faults",
          what="a non-finite position measurement is not a miss (a lost sensor is never declared)"),
    Fault("monitor-euler-model", "dlc/laws/monitor.py",
          "self.a, self.b = k / (2.0 + k), (2.0 - k) / (2.0 + k)", "self.a, self.b = k / (2.0 + 2.0 * k), 1.0 / (1.0 + k)",
          FAULT_TESTS, owner="faults", what="the actuator model's lag is backward Euler, not JSBSim's Tustin"),
    Fault("alloc-error-watches-lift", "dlc/laws/allocation.py",
          '"pitch_roll_error": float(max(abs(e[0]), abs(e[2])))', '"pitch_roll_error": float(max(abs(e[0]), abs(e[1])))',
          FAULT_TESTS, owner="faults", what="the reversion watches the lift row instead of the roll row"),
    Fault("reversion-nan-error-absorbed", "dlc/laws/reversion.py",
          "err = pitch_roll_error_rad if math.isfinite(pitch_roll_error_rad) else math.inf",
          "err = pitch_roll_error_rad if math.isfinite(pitch_roll_error_rad) else 0.0", FAULT_TESTS, owner="faults",
          what="a non-finite allocation error counts as absorbed (never reverts)"),
    Fault("geo-origin-one-iteration", "dlc/geo.py", "    for _ in range(20):\n", "    for _ in range(1):\n",
          FG_TESTS, owner="flightgear", what="origin_for not iterated: radii at the target, not at the origin"),
    Fault("fg-rudder-norm-elevon-travel", "aircraft/admire/Systems/admire-fcs.xml",
          "<product><value>0.03333333333</value><property>fcs/rudder-pos-deg</property></product>",
          "<product><value>0.0348189415</value><property>fcs/rudder-pos-deg</property></product>", FG_TESTS,
          owner="flightgear", what="the packet's rudder normalised by the elevon travel (28.72°), not the rudder's (30°)"),
    Fault("pacer-no-resync", "dlc/realtime.py",
          "                self._t0_sim, self._t0_wall = t_s, now\n                self.resyncs += 1",
          "                self.resyncs += 1", FG_TESTS, owner="flightgear",
          what="after a long lag the pacer fast-forwards instead of restarting its schedule"),
    Fault("pacer-overrun-ignores-factor", "dlc/realtime.py", "            if lag > 1.0 / (BASE_RATE_HZ * self.factor):",
          "            if lag > 1.0 / BASE_RATE_HZ:", FG_TESTS, owner="flightgear",
          what="an overrun is a 1/120 s wall lag whatever the real-time factor"),
    Fault("record-npz-bool-as-float", "dlc/record.py",
          "(np.asarray(v, dtype=bool) if v.dtype == bool else np.asarray(v, dtype=np.float32))",
          "np.asarray(v, dtype=np.float32)", RECORD_TESTS, owner="record",
          what="weight_on_wheels written as float32 in npz / Parquet"),
    Fault("record-header-no-units", "dlc/record.py",
          'out.append(k if (k.endswith("_" + u) and u != "-") else f"{k} [{u}]")', "out.append(k)", RECORD_TESTS,
          owner="record", what="CSV header without the units of mach, pilot_*, weight_on_wheels"),
    Fault("stats-counts-no-touchdown", "dlc/study/stats.py", "        if not td:\n            continue\n",
          "        if False:\n            continue\n", STATS_TESTS, owner="study",
          what="runs without a touchdown enter the σ CIs and the paired comparison"),
    Fault("stats-unpaired-bootstrap", "dlc/study/stats.py", "stats.bootstrap((a, b), fn, paired=True",
          "stats.bootstrap((a, b), fn, paired=False", STATS_TESTS, owner="study",
          what="the paired comparison resamples the two laws' seeds independently"),
    # ---- held out: seeded after the new tests were written
    Fault("H-touchdown-heading-ignored", "dlc/study/scoring.py",
          'if "psi_rad" in rec else math.radians(geometry.heading_deg)', 'if "psi_rad" in rec else 0.0',
          SCORE_TESTS, held_out=True, what="gear offset ignores the runway heading when ψ is not recorded"),
    Fault("H-results-truncated-last-kept", "dlc/study/results.py", "(truncated_last and line == n_lines)",
          "(False and line == n_lines)", RESULT_TESTS, held_out=True,
          what="a truncated last row counts as done"),
    Fault("H-no-write-probe", "dlc/io.py", "    why = _writable(p)\n", "    why = None\n", ("tests/io_test.py",),
          held_out=True, what="a read-only --out is accepted"),
    Fault("H-mpc-no-kalman-update", "dlc/laws/mpc_kernel.py", "        v = xe[i] + ws[i]\n",
          "        v = xe[i] + 0.0 * ws[i]\n", LAW_TESTS, owner="laws (other helper)",
          held_out=True, what="MPC Kalman filter ignores the measurement"),
    Fault("H-lq-no-antiwindup", "dlc/laws/lq.py",
          "self._xi = (xi0 + dt * (e0 + (k01 * d1 + k00 * d0)), xi1 + dt * (e1 + (k11 * d1 + k10 * d0)))",
          "self._xi = (xi0 + dt * (e0 + 0.0 * (k01 * d1 + k00 * d0)), xi1 + dt * (e1 + 0.0 * (k11 * d1 + k10 * d0)))",
          LAW_TESTS, owner="laws (other helper)", held_out=True, what="LQ anti-windup off"),
    Fault("H-gust-check-or", "dlc/study/scenario.py", 'if (g.axis == "none") != (g.amplitude_mps == 0.0):',
          'if (g.axis == "none") and (g.amplitude_mps != 0.0):', SCEN_TESTS, held_out=True,
          what="a gust axis without amplitude is accepted"),
)


def _copy_tree(dst: Path) -> None:
    ignore = shutil.ignore_patterns(".git", "__pycache__", ".pytest_cache", ".hypothesis", "out", "dlc-out", "*.pyc")
    shutil.copytree(ROOT, dst, ignore=ignore)


def _run_tests(tree: Path, tests, timeout_s: float = 300.0) -> tuple[int, float, str]:
    tests = [t for t in tests if (tree / t).exists()]
    if not tests:
        return 0, 0.0, "no test file"  # nothing could catch it (pytest without files would run everything)
    cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", "-m", "not slow", *tests]
    t0 = time.perf_counter()
    try:
        r = subprocess.run(cmd, cwd=tree, capture_output=True, text=True, timeout=timeout_s)
        rc, tail = r.returncode, (r.stdout.strip().splitlines() or [""])[-1]
    except subprocess.TimeoutExpired:
        rc, tail = -1, "timeout"
    return rc, time.perf_counter() - t0, tail


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", help="comma-separated fault ids")
    ap.add_argument("--held-out", action="store_true", help="only the held-out faults")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--timeout-s", type=float, default=300.0,
                    help="per pytest run (default 300; a shared, loaded machine may need more)")
    ap.add_argument("--before", metavar="REV",
                    help="score the suite as it was: delete the test files that did not exist at git revision REV")
    args = ap.parse_args(argv)
    faults = [f for f in FAULTS if (not args.only or f.id in args.only.split(","))
              and (not args.held_out or f.held_out)]
    with tempfile.TemporaryDirectory(prefix="dlc-faults-") as tmp:
        tree = Path(tmp) / "tree"
        _copy_tree(tree)
        if args.before:
            old = set(subprocess.run(["git", "ls-tree", "-r", "--name-only", args.before, "tests"], cwd=ROOT,
                                     capture_output=True, text=True, check=True).stdout.split())
            for t in (tree / "tests").glob("*_test.py"):
                if f"tests/{t.name}" not in old:
                    t.unlink()
        for tests in dict.fromkeys(f.tests for f in faults):
            rc, dt, tail = _run_tests(tree, tests, args.timeout_s)
            if rc != 0:
                print(f"baseline fails for {tests}: {tail}", file=sys.stderr)
                return 2
        results = []
        for f in faults:
            path = tree / f.file
            text = path.read_text()
            n = text.count(f.old)
            if n != 1:
                results.append({"id": f.id, "status": f"not applied (pattern found {n} times)", "owner": f.owner})
                print(f"{f.id:32s} NOT APPLIED ({n} matches)", file=sys.stderr)
                continue
            path.write_text(text.replace(f.old, f.new))
            try:
                rc, dt, tail = _run_tests(tree, f.tests, args.timeout_s)
            finally:
                path.write_text(text)
            status = "timeout" if rc == -1 else "caught" if rc != 0 else "survived"  # a timeout is not a catch
            results.append({"id": f.id, "status": status, "owner": f.owner, "file": f.file, "what": f.what,
                            "held_out": f.held_out,
                            "seconds": round(dt, 1), "pytest": tail})
            print(f"{f.id:32s} {status:9s} {dt:6.1f} s  {tail}", file=sys.stderr)
    applied = [r for r in results if r["status"] in ("caught", "survived")]
    caught = sum(r["status"] == "caught" for r in applied)
    summary = {"caught": caught, "total": len(applied), "results": results,
               "held_out": {"caught": sum(r["status"] == "caught" for r in applied if r.get("held_out")),
                            "total": sum(1 for r in applied if r.get("held_out"))}}
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(f"caught {caught} / {len(applied)}")
        for r in applied:
            if r["status"] == "survived":
                print(f"  survived: {r['id']} ({r['owner']}): {r['what']}")
        for r in results:
            if r["status"] not in ("caught", "survived"):
                print(f"  {r['status']}: {r['id']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
