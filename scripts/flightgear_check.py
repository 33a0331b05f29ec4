"""Check the FlightGear view against a real FlightGear (not a test: it needs FlightGear and a display).

Streams the scripted approach (``python -m dlc fly --law LAW --flightgear --realtime F``, the
README's command) to a running FlightGear, reads FlightGear's property tree through its HTTP
server while the flight runs (``/position``, ``/orientation``, ``/surface-positions``: one
request per group), and compares each sample with the flight's own record (``approach.csv``):

* before the flight: where FlightGear itself put the aircraft for ``--airport=ESSP --runway=09``
  (its airport database) against :data:`dlc.study.runway.DEFAULT_AIRFIELD` (distance, heading);
* during it: FlightGear's latitude/longitude/altitude against the record (the row nearest to
  FlightGear's position: horizontal distance, altitude difference); the wall clock of those
  samples against the rows' times (a straight-line fit: slope 1/F for real-time pacing, the
  spread of the residuals bounded by the longest request, since FlightGear answers between its
  frames); its pitch, roll, heading and elevator against θ, φ, ψ and the mean elevon / travel
  at the record time the fit gives for their own request;
* screenshots in FlightGear's chase view (``--view``): FlightGear's own (``/screenshot`` of its
  HTTP server), or the X display's (``xwd``) when FlightGear does not answer in time.

Usage (from the worktree root; FlightGear 2020.3 or later)::

    # either start FlightGear yourself with the printed command plus --httpd=5480, or let the script:
    /work/venv/bin/python scripts/flightgear_check.py --launch [--fgfs /usr/games/fgfs] \\
        [--duration-s 60] [--law lq] [--realtime 1] [--shots 20,50] [--out /tmp/fgcheck]

``--launch`` starts ``fgfs`` with :func:`dlc.flightgear.fgfs_command` plus ``--httpd``,
``--disable-sound``, a small window and (``--no-terrasync``) without scenery downloads, under
``dbus-run-session`` when that exists (Debian's FlightGear 2020.3.16 aborts in a D-Bus assertion
when no session bus is running, e.g. under Xvfb), and stops it at the end. It needs a display
(``DISPLAY``; ``Xvfb :57 -screen 0 800x600x24 &`` and ``DISPLAY=:57`` for a headless machine).
Exit status 0 when every comparison is within its bound, 1 otherwise, 2 when FlightGear is not
reachable. Results and the record go to ``--out`` (``check.json``, ``comparison.csv``, ``fg_samples.csv``,
PNGs). What was checked with FlightGear 2020.3.16: ``docs/flightgear.md``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FT_M = 0.3048

#: FlightGear property groups read at every sample: one HTTP request per group (a group's values
#: are from one FlightGear frame; the groups of one sample may be a frame or two apart)
GROUPS = {
    "/position": {"lat_deg": "latitude-deg", "lon_deg": "longitude-deg", "alt_ft": "altitude-ft"},
    "/orientation": {"pitch_deg": "pitch-deg", "roll_deg": "roll-deg", "heading_deg": "heading-deg"},
    "/surface-positions": {"elevator_norm": "elevator-pos-norm", "left_aileron_norm": "left-aileron-pos-norm",
                           "right_aileron_norm": "right-aileron-pos-norm", "rudder_norm": "rudder-pos-norm"},
}
FIELDS = (["wall_s"] + [f"{g[1:]}_{x}" for g in GROUPS for x in ("wall_s", "request_s")]
          + [k for g in GROUPS.values() for k in g])

#: pass bounds (the record is at 120 Hz, ≈ 0.8 m between rows at 95 m/s)
BOUNDS = {"horizontal_m": 2.0, "altitude_m": 1.0, "pitch_deg": 0.3, "roll_deg": 0.3, "heading_deg": 0.3,
          "elevator_norm": 0.02, "time_spread_s": 0.5, "slope_rel": 0.02, "start_m": 10.0, "start_heading_deg": 0.01}


def get(http: str, path: str, timeout: float = 10.0, tries: int = 3):
    """One property's value through FlightGear's HTTP server (``/json/<path>``; FlightGear answers
    between its frames, so a busy FlightGear is slow: ``tries`` attempts)."""
    for k in range(tries):
        try:
            with urllib.request.urlopen(f"{http}/json{path}", timeout=timeout) as r:
                return json.loads(r.read().decode()).get("value")
        except OSError:
            if k == tries - 1:
                raise
            time.sleep(1.0)


def set_prop(http: str, path: str, value) -> None:
    """Set a property through the HTTP server (a JSON POST ``{"value": …}`` to ``/json/<path>``)."""
    req = urllib.request.Request(f"{http}/json{path}", data=json.dumps({"value": value}).encode(), method="POST")
    with urllib.request.urlopen(req, timeout=10.0) as r:
        r.read()


def sample(http: str, t0: float) -> dict:
    """The property groups, each stamped with the midpoint of its request (wall clock − ``t0``)."""
    s = {}
    for group, names in GROUPS.items():
        ta = time.time()
        with urllib.request.urlopen(f"{http}/json{group}?d=1", timeout=5.0) as r:
            children = {c["name"]: c.get("value") for c in json.loads(r.read().decode()).get("children", [])}
        tb = time.time()
        s[f"{group[1:]}_wall_s"] = (ta + tb) / 2.0 - t0
        s[f"{group[1:]}_request_s"] = tb - ta
        for k, prop in names.items():
            v = children.get(prop)
            s[k] = float(v) if v is not None else math.nan
    s["wall_s"] = s["position_wall_s"]
    return s


def wait_for_flightgear(http: str, timeout_s: float, settle_s: float) -> bool:
    """Until the scenery is loaded, then ``settle_s`` more (the aircraft's scripts still block
    FlightGear's main loop for a while after the scenery)."""
    t_end = time.time() + timeout_s
    while time.time() < t_end:
        try:
            if get(http, "/sim/sceneryloaded", tries=1) in (True, "true", 1):
                time.sleep(settle_s)
                return True
        except OSError:
            pass
        time.sleep(1.0)
    return False


def launch(args, airfield):
    from dlc.flightgear import fgfs_command

    cmd = fgfs_command(airfield, args.port)
    cmd[0] = args.fgfs
    if args.no_terrasync:
        cmd = [c for c in cmd if c != "--enable-terrasync"] + ["--disable-terrasync"]
    cmd += [f"--httpd={args.httpd}", "--disable-sound", "--disable-splash-screen", f"--geometry={args.geometry}"]
    cmd += args.fgfs_option
    if shutil.which("dbus-run-session"):
        cmd = ["dbus-run-session", "--"] + cmd
    log = open(Path(args.out) / "fgfs.log", "w")
    print("launching: " + " ".join(cmd), file=sys.stderr)
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def screenshot(http: str, path: Path) -> bool:
    """FlightGear's own screenshot (its HTTP server's ``/screenshot``); when that does not answer
    in time, the X display's (``xwd -root`` and ImageMagick's ``convert``, if installed)."""
    try:
        with urllib.request.urlopen(f"{http}/screenshot?type=png", timeout=10.0) as r:
            data = r.read()
        path.write_bytes(data)
        return data[:4] == b"\x89PNG"
    except OSError:
        pass
    if not (os.environ.get("DISPLAY") and shutil.which("xwd") and shutil.which("convert")):
        return False
    xwd = subprocess.run(["xwd", "-root", "-silent"], capture_output=True, timeout=20)
    png = path.with_name(path.stem + "_xwd.png")
    ok = xwd.returncode == 0 and subprocess.run(["convert", "xwd:-", str(png)], input=xwd.stdout,
                                                capture_output=True, timeout=30).returncode == 0
    return ok


def read_record(path: Path) -> dict:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    names = [h.split(" ")[0] for h in rows[0]]
    cols = {n: [float(r[i]) for r in rows[1:]] for i, n in enumerate(names)}
    return cols


def _fit(t: list[float], w: list[float]) -> tuple[float, float, list[float]]:
    """Least-squares w = wm + slope·(t − tm): (tm, wm, slope) and the residuals."""
    tm, wm = sum(t) / len(t), sum(w) / len(w)
    slope = sum((a - tm) * (b - wm) for a, b in zip(t, w)) / sum((a - tm) ** 2 for a in t)
    return tm, wm, slope, [b - (wm + slope * (a - tm)) for a, b in zip(t, w)]


def compare(samples: list[dict], rec: dict, geom, factor: float, fg_start=None) -> dict:
    """FlightGear's samples against the record.

    Position: the record row nearest to FlightGear's latitude/longitude (horizontal distance,
    altitude difference at that row, and that row's time). Wall clock ↔ simulation time: a
    straight-line fit of the position requests' wall time on those rows' times (slope 1/F;
    the spread of the residuals is FlightGear's latency jitter plus the sampling). Attitude and
    surfaces: the record row at the simulation time the fit gives for their own request."""
    from dlc.airframe.fcs import SURFACE_LIMITS
    from dlc.geo import latlon_to_offset

    lat0, lon0 = geom.start_latlon()
    h0 = rec["altitude_m"][0]
    t_rec, n_rec, e_rec = rec["t_s"], rec["north_m"], rec["east_m"]
    e_max = SURFACE_LIMITS["elevon"][1]
    rows = []
    for s in samples:
        if fg_start and abs(s["lat_deg"] - fg_start[0]) < 1e-6 and abs(s["lon_deg"] - fg_start[1]) < 1e-6:
            continue  # no packet yet: FlightGear still at its own start on the runway
        n, e = latlon_to_offset(lat0, lon0, s["lat_deg"], s["lon_deg"], h0_m=h0, ref_lat_deg=geom.frame_latitude_deg)
        d2 = [(n - a) ** 2 + (e - b) ** 2 for a, b in zip(n_rec, e_rec)]
        i = min(range(len(d2)), key=d2.__getitem__)
        if i in (0, len(d2) - 1):
            continue  # before the flight's first row or after its last: nothing to compare with
        rows.append({"sample": s, "i": i, "horizontal_m": math.sqrt(d2[i]),
                     "altitude_m": s["alt_ft"] * FT_M - rec["altitude_m"][i]})
    res: dict = {"n": len(rows), "rows": []}
    if len(rows) < 3:
        return res
    tm, wm, slope, resid = _fit([t_rec[r["i"]] for r in rows], [r["sample"]["position_wall_s"] for r in rows])
    dt = t_rec[1] - t_rec[0]

    def row_at(wall_s: float) -> int:
        return min(max(int(round((tm + (wall_s - wm) / slope - t_rec[0]) / dt)), 0), len(t_rec) - 1)

    for r in rows:
        s, i = r["sample"], r["i"]
        j, k = row_at(s["orientation_wall_s"]), row_at(s["surface-positions_wall_s"])
        dh = (s["heading_deg"] - math.degrees(rec["psi_rad"][j]) + 180.0) % 360.0 - 180.0
        res["rows"].append({
            "wall_s": s["position_wall_s"], "t_s": t_rec[i], "horizontal_m": r["horizontal_m"],
            "altitude_m": r["altitude_m"], "t_attitude_s": t_rec[j],
            "pitch_deg": s["pitch_deg"] - math.degrees(rec["theta_rad"][j]),
            "roll_deg": s["roll_deg"] - math.degrees(rec["phi_rad"][j]), "heading_deg": dh,
            "elevator_norm": s["elevator_norm"] - math.degrees(rec["elevator_rad"][k]) / e_max,
            "fg_altitude_m": s["alt_ft"] * FT_M, "fg_pitch_deg": s["pitch_deg"], "fg_roll_deg": s["roll_deg"],
            "fg_heading_deg": s["heading_deg"], "fg_elevator_norm": s["elevator_norm"],
            "fg_left_aileron_norm": s["left_aileron_norm"], "fg_right_aileron_norm": s["right_aileron_norm"],
            "fg_rudder_norm": s["rudder_norm"]})
    for key in ("horizontal_m", "altitude_m", "pitch_deg", "roll_deg", "heading_deg", "elevator_norm"):
        v = [abs(r[key]) for r in res["rows"]]
        res[key] = {"max_abs": max(v), "mean_abs": sum(v) / len(v)}
    res["time"] = {"slope": slope, "expected_slope": 1.0 / factor, "spread_s": max(resid) - min(resid),
                   "longest_request_s": max(r["sample"]["position_request_s"] for r in rows),
                   "t_first_s": t_rec[rows[0]["i"]], "t_last_s": t_rec[rows[-1]["i"]]}
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--launch", action="store_true", help="start fgfs (and stop it at the end)")
    ap.add_argument("--fgfs", default=shutil.which("fgfs") or "/usr/games/fgfs", help="the fgfs executable")
    ap.add_argument("--no-terrasync", action="store_true", help="with --launch: no scenery download")
    ap.add_argument("--geometry", default="640x480", help="with --launch: window size")
    ap.add_argument("--fgfs-option", action="append", default=[], metavar="OPTION",
                    help="with --launch: one more fgfs option (repeatable), e.g. --fgfs-option=--aircraft=ufo")
    ap.add_argument("--httpd", type=int, default=5480, help="FlightGear's --httpd port (default 5480)")
    ap.add_argument("--port", type=int, default=5550, help="native-FDM UDP port (default 5550)")
    ap.add_argument("--law", default="lq")
    ap.add_argument("--duration-s", type=float, default=60.0, help="flight length (default 60; 140 lands)")
    ap.add_argument("--realtime", type=float, default=1.0)
    ap.add_argument("--rate-hz", type=float, default=5.0, help="property samples per second (default 5)")
    ap.add_argument("--shots", default="20", help="screenshots at these seconds after the flight started")
    ap.add_argument("--view", type=int, default=1, help="FlightGear view number during the flight "
                    "(default 1: the chase view, the aircraft in the picture; 0 cockpit)")
    ap.add_argument("--settle-s", type=float, default=15.0, help="wait after the scenery is loaded (default 15)")
    ap.add_argument("--startup-timeout-s", type=float, default=150.0)
    ap.add_argument("--out", default="/tmp/fgcheck")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    from dlc.experiments.approach import ApproachScript, script_geometry
    from dlc.geo import latlon_to_offset
    from dlc.study.runway import DEFAULT_AIRFIELD as AF

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    http = f"http://127.0.0.1:{args.httpd}"
    fg = launch(args, AF) if args.launch else None
    report: dict = {"airfield": AF.__dict__}
    try:
        if not wait_for_flightgear(http, args.startup_timeout_s, args.settle_s):
            print(f"FlightGear not reachable at {http} (start it with --httpd={args.httpd})", file=sys.stderr)
            return 2
        report["flightgear_version"] = get(http, "/sim/version/flightgear")
        # where FlightGear itself starts for --airport/--runway (its airport database)
        lat, lon = get(http, "/position/latitude-deg"), get(http, "/position/longitude-deg")
        hdg = get(http, "/orientation/heading-deg")
        n, e = latlon_to_offset(AF.latitude_deg, AF.longitude_deg, lat, lon)
        along = n * math.cos(math.radians(AF.heading_deg)) + e * math.sin(math.radians(AF.heading_deg))
        report["fg_start"] = {"lat_deg": lat, "lon_deg": lon, "heading_deg": hdg, "distance_m": math.hypot(n, e),
                              "along_m": along, "across_m": -n * math.sin(math.radians(AF.heading_deg))
                              + e * math.cos(math.radians(AF.heading_deg)), "heading_diff_deg": hdg - AF.heading_deg}
        screenshot(http, out / "fg_start.png")
        if args.view is not None:
            try:
                set_prop(http, "/sim/current-view/view-number", args.view)
                report["view_number"] = get(http, "/sim/current-view/view-number")
            except OSError as exc:
                report["view_number"] = f"not set: {exc}"
        fly = [sys.executable, "-m", "dlc", "fly", "--law", args.law, "--flightgear", "--flightgear-port",
               str(args.port), "--realtime", f"{args.realtime:g}", "--duration-s", f"{args.duration_s:g}",
               "--out", str(out), "--no-plot", "--json"]
        print("flying: " + " ".join(fly), file=sys.stderr)
        t0 = time.time()
        proc = subprocess.Popen(fly, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        shots = sorted(float(x) for x in args.shots.split(",") if x.strip())
        samples, errors = [], []
        while proc.poll() is None:
            t = time.time()
            try:
                samples.append(sample(http, t0))
            except (OSError, ValueError) as exc:
                errors.append(f"{t - t0:.1f} s: {type(exc).__name__}: {exc}")
            if shots and t - t0 >= shots[0]:
                name = f"fg_{shots.pop(0):g}s.png"
                if not screenshot(http, out / name):
                    errors.append(f"{t - t0:.1f} s: no screenshot {name}")
            time.sleep(max(0.0, 1.0 / args.rate_hz - (time.time() - t)))
        stdout, stderr = proc.communicate()
        report["sample_errors"] = errors
        report["dlc_fly"] = {"command": fly, "exit": proc.returncode, "summary": json.loads(([ln for ln in stdout.splitlines() if ln.startswith("{")] or ["{}"])[-1]),
                             "stderr_tail": stderr.strip().splitlines()[-3:]}
        with open(out / "fg_samples.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=FIELDS)
            w.writeheader()
            w.writerows(samples)
        rec = read_record(out / "approach.csv")
        geom = script_geometry(ApproachScript(), AF)
        res = compare(samples, rec, geom, args.realtime, fg_start=(lat, lon))
        report["comparison"] = {k: v for k, v in res.items() if k != "rows"}
        with open(out / "comparison.csv", "w", newline="") as f:
            if res["rows"]:
                w = csv.DictWriter(f, fieldnames=list(res["rows"][0]))
                w.writeheader()
                w.writerows(res["rows"])
    finally:
        if fg is not None:
            os.killpg(fg.pid, signal.SIGTERM)
            try:
                fg.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(fg.pid, signal.SIGKILL)
    c = report["comparison"]
    checks = {"fg_start_distance_m": (report["fg_start"]["distance_m"], BOUNDS["start_m"]),
              "fg_start_heading_deg": (abs(report["fg_start"]["heading_diff_deg"]), BOUNDS["start_heading_deg"])}
    if c["n"] >= 3:
        for k in ("horizontal_m", "altitude_m", "pitch_deg", "roll_deg", "heading_deg", "elevator_norm"):
            checks[k] = (c[k]["max_abs"], BOUNDS[k])
        # a sample's time is known to its request's duration (FlightGear answers between frames)
        checks["time_spread_s"] = (c["time"]["spread_s"], max(BOUNDS["time_spread_s"], c["time"]["longest_request_s"]))
        checks["time_slope_rel"] = (abs(c["time"]["slope"] * args.realtime - 1.0), BOUNDS["slope_rel"])
    report["checks"] = {k: {"value": v, "bound": b, "ok": v <= b} for k, (v, b) in checks.items()}
    ok = c["n"] >= 3 and all(x["ok"] for x in report["checks"].values())
    report["ok"] = ok
    (out / "check.json").write_text(json.dumps(report, indent=1, default=str))
    print(f"FlightGear {report['flightgear_version']}: {c['n']} samples compared "
          f"(record t {c.get('time', {}).get('t_first_s', 0):.1f} … {c.get('time', {}).get('t_last_s', 0):.1f} s)")
    st = report["fg_start"]
    print(f"  FlightGear's start at {AF.airport} {AF.runway_id}: {st['along_m']:+.2f} m along, {st['across_m']:+.2f} m "
          f"across our threshold, heading {st['heading_deg']:.6f}° (ours {AF.heading_deg}°)")
    for k, x in report["checks"].items():
        print(f"  {k:22s} {x['value']:10.4f}  (bound {x['bound']})  {'ok' if x['ok'] else 'FAIL'}")
    print(f"  wrote {out / 'check.json'}, {out / 'comparison.csv'}, screenshots {sorted(p.name for p in out.glob('fg_*.png'))}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
