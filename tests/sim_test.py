"""The simulation loop on the JSBSim aircraft: ICs, multi-rate laws, merge,
command checks, pilot mapping, records, FlightGear output."""

import csv
import math
import socket

import numpy as np
import pytest

from dlc import properties as P
from dlc.laws.base import Commands, PilotInput
from dlc.sim import CommandError, InitialConditions, Record, Simulator

IC = InitialConditions(altitude_m=600.0, speed_mps=95.0, gamma_deg=0.0, gear_down=False)


@pytest.fixture(scope="module")
def sim():
    s = Simulator()
    yield s
    s.close()


@pytest.fixture()
def trimmed(sim):
    tp = sim.trim(IC)
    sim.set_laws([])
    sim.set_pilot(PilotInput())
    return sim, tp


class Stabilizer:
    """Elevator = trim + Δα + 0.5 q; counts its updates."""

    def __init__(self, trim, rate_hz=120.0, name="stab", canard=True):
        self.trim, self.rate_hz, self.name, self.canard = trim, rate_hz, name, canard
        self.calls = []

    def reset(self, meas):
        self.calls.clear()

    def update(self, meas, pilot):
        self.calls.append(meas.t_s)
        tr = self.trim
        el = tr.elevator_rad + (meas.alpha_rad - tr.alpha_rad) + 0.5 * meas.q_radps
        return Commands(canard_rad=tr.canard_rad if self.canard else None, elevator_rad=el)


@pytest.mark.parametrize("field,value", [
    ("altitude_m", -1.0), ("altitude_m", 12001.0), ("speed_mps", 59.0), ("speed_mps", 301.0),
    ("gamma_deg", -15.5), ("gamma_deg", 16.0), ("heading_deg", 361.0), ("runway_elevation_m", 3500.0),
    ("speed_mps", float("nan")), ("mass_case", "heavy"), ("gear_down", "yes"),
])
def test_out_of_envelope_initial_condition_names_field(field, value):
    with pytest.raises(ValueError) as exc:
        InitialConditions(**{field: value})
    assert field in str(exc.value)


@pytest.mark.parametrize("altitude_m,speed_mps", [(0.0, 250.0), (1000.0, 250.0), (11000.0, 200.0)])
def test_initial_condition_beyond_aerodata_mach_rejected(altitude_m, speed_mps):
    with pytest.raises(ValueError) as exc:
        InitialConditions(altitude_m=altitude_m, speed_mps=speed_mps)
    msg = str(exc.value)
    assert "speed_mps" in msg and "Mach" in msg and "allowed range" in msg


def test_initial_condition_mach_limit_follows_altitude():
    from dlc.sim import MACH_MAX, isa_speed_of_sound_mps
    a0, a11 = isa_speed_of_sound_mps(0.0), isa_speed_of_sound_mps(11000.0)
    assert 340.0 < a0 < 341.0 and 294.0 < a11 < 296.0
    InitialConditions(altitude_m=11000.0, speed_mps=0.99 * MACH_MAX * a11)  # just inside: accepted
    with pytest.raises(ValueError, match="Mach"):
        InitialConditions(altitude_m=0.0, speed_mps=1.01 * MACH_MAX * a0)


def test_altitude_below_runway_rejected():
    with pytest.raises(ValueError, match="runway_elevation_m"):
        InitialConditions(altitude_m=100.0, runway_elevation_m=200.0)


def test_measurement_at_trim_matches_condition(trimmed):
    sim, tp = trimmed
    m = sim.measurement()
    assert m.speed_mps == pytest.approx(95.0, abs=0.01)
    assert m.altitude_m == pytest.approx(600.0, abs=0.01)
    assert m.alpha_rad == pytest.approx(tp.alpha_rad, abs=1e-6)
    assert abs(m.gamma_rad) < 1e-6
    assert m.canard_rad == pytest.approx(tp.canard_rad, abs=1e-6)
    assert m.elevator_rad == pytest.approx(tp.elevator_rad, abs=1e-6)
    assert m.throttle_norm == pytest.approx(tp.throttle_norm, abs=1e-6)
    assert m.north_m == 0.0 and m.east_m == 0.0
    assert not m.weight_on_wheels
    assert m.mach == pytest.approx(0.281, abs=0.002)
    assert m.qbar_pa == pytest.approx(0.5 * 1.1561 * 95.0**2, rel=0.01)


def test_runway_elevation_sets_height_above_ground(sim):
    sim.set_initial_conditions(InitialConditions(altitude_m=600.0, runway_elevation_m=150.0), alpha_deg=6.0)
    m = sim.measurement()
    assert m.altitude_agl_m == pytest.approx(450.0, abs=0.5)


def test_multirate_law_updates_at_its_rate_and_holds_output(trimmed):
    sim, tp = trimmed
    fast = Stabilizer(tp, 120.0, "fast")
    slow = Stabilizer(tp, 30.0, "slow", canard=False)
    sim.set_laws([fast, slow])  # slow's elevator overrides fast's (list order)
    rec = sim.run(1.0)
    assert len(rec) == 120
    assert len(fast.calls) == 120 and len(slow.calls) == 30
    # the first update is on the first step, then every 4th
    np.testing.assert_allclose(np.diff(slow.calls), 4 / 120, atol=1e-9)
    el = rec["cmd_elevator_rad"]
    # held between the slow law's updates: constant over each block of 4 steps
    blocks = el.reshape(30, 4)
    assert np.all(blocks == blocks[:, :1])
    assert not np.all(el == el[0])
    # canard comes from the fast law (slow does not command it)
    np.testing.assert_allclose(rec["cmd_canard_rad"], tp.canard_rad)
    assert np.all(np.isnan(rec["cmd_aileron_rad"]))


@pytest.mark.parametrize("rate", [50.0, 7.0, 0.0, -30.0, 240.0, float("nan"), "fast"])
def test_rate_must_divide_base_rate(trimmed, rate):
    sim, tp = trimmed
    with pytest.raises(ValueError, match="rate_hz"):
        sim.set_laws([Stabilizer(tp, rate)])


class NaNAfter:
    name = "nan-law"
    rate_hz = 60.0

    def __init__(self, trim, n_good):
        self.trim, self.n_good, self.k = trim, n_good, 0

    def reset(self, meas):
        self.k = 0

    def update(self, meas, pilot):
        self.k += 1
        el = self.trim.elevator_rad + 0.001 * self.k if self.k <= self.n_good else float("nan")
        return Commands(canard_rad=self.trim.canard_rad, elevator_rad=el)


def test_nan_command_raises_and_never_reaches_a_surface(trimmed):
    sim, tp = trimmed
    sim.set_laws([NaNAfter(tp, 3)])
    for _ in range(6):  # updates at steps 0, 2, 4
        sim.step()
    ext_before = sim.read(P.EXT_ELEVATOR_CMD_DEG)
    assert math.isfinite(ext_before)
    with pytest.raises(CommandError) as exc:
        sim.step()
    msg = str(exc.value)
    assert "nan-law" in msg and "elevator_rad" in msg and "t = " in msg
    assert sim.read(P.EXT_ELEVATOR_CMD_DEG) == ext_before
    sim.fdm.run()
    for p in (P.ELEVATOR_POS_DEG, P.ELEVON_LI_POS_DEG, P.CANARD_POS_DEG):
        assert math.isfinite(sim.read(p))


def test_wrong_return_type_is_a_command_error(trimmed):
    sim, tp = trimmed

    class Bad(Stabilizer):
        def update(self, meas, pilot):
            return {"elevator_rad": 0.0}

    sim.set_laws([Bad(tp)])
    with pytest.raises(CommandError, match="stab"):
        sim.step()


def test_pilot_stick_sign_maps_to_inceptor_and_pulls_nose_up(trimmed):
    sim, tp = trimmed
    sim.set_pilot(PilotInput(pitch_stick=0.5))  # half aft
    rec = sim.run(1.0)
    assert sim.read(P.ELEVATOR_CMD_NORM) == pytest.approx(-0.5)
    assert rec["pilot_pitch_stick"][-1] == 0.5
    assert np.max(rec["q_radps"]) > 0.02  # nose up
    sim.set_pilot(PilotInput(pitch_stick=7.0 / 6.0))
    sim.step()
    assert sim.read(P.ELEVATOR_CMD_NORM) == pytest.approx(-1.0)  # clipped to the inceptor range


def test_throttle_held_at_trim_unless_pilot_owns_it(trimmed):
    sim, tp = trimmed
    sim.set_pilot(PilotInput(throttle_lever=0.0))
    sim.step()
    assert sim.read(P.THROTTLE_CMD_NORM) == pytest.approx(tp.throttle_norm)
    sim.set_pilot(PilotInput(throttle_lever=0.6), use_throttle=True)
    sim.step()
    assert sim.read(P.THROTTLE_CMD_NORM) == pytest.approx(0.6)


def test_conventional_law_disengages_external_interface(trimmed):
    sim, tp = trimmed
    sim.trim(IC)
    assert sim.read(P.EXT_PITCH_ENGAGE) == 1.0  # trim holds the surfaces
    sim.set_laws([])
    assert sim.read(P.EXT_PITCH_ENGAGE) == 0.0
    sim.set_laws([Stabilizer(tp)])
    sim.step()
    assert sim.read(P.EXT_PITCH_ENGAGE) == 1.0
    assert sim.read(P.EXT_LATERAL_ENGAGE) == 0.0  # no lateral command


@pytest.mark.parametrize("bad", [PilotInput(pitch_stick=1.5), PilotInput(roll_stick=float("nan")),
                                 PilotInput(throttle_lever=-0.1)])
def test_bad_fixed_pilot_input_rejected(trimmed, bad):
    sim, tp = trimmed
    with pytest.raises(ValueError, match="PilotInput"):
        sim.set_pilot(bad)


def test_live_pilot_nan_holds_last_valid_and_out_of_travel_clips(trimmed):
    sim, tp = trimmed
    sim.set_laws([])
    seq = iter([PilotInput(pitch_stick=0.3), PilotInput(pitch_stick=float("nan")),
                PilotInput(pitch_stick=2.0, roll_stick=-3.0), PilotInput(pitch_stick=0.1)])
    sim.set_pilot(lambda m: next(seq))
    n_inv, n_clip = sim.pilot_invalid_count, sim.pilot_clipped_count
    rec = sim.run(4 / 120.0)
    stick = rec["pilot_pitch_stick"]
    assert list(stick[:2]) == [0.3, 0.3]  # NaN held at the last valid value
    assert stick[2] == pytest.approx(7.0 / 6.0) and rec["pilot_roll_stick"][2] == -1.0  # clipped to the stops
    assert stick[3] == 0.1
    assert sim.pilot_invalid_count - n_inv == 1
    assert sim.pilot_clipped_count - n_clip == 2
    assert np.all(np.isfinite(rec["elevator_pos_rad"] if "elevator_pos_rad" in rec else rec["elevator_rad"]))


def test_record_csv_has_units_and_round_trips(trimmed, tmp_path):
    sim, tp = trimmed
    sim.set_laws([Stabilizer(tp)])
    rec = sim.run(0.5)
    path = rec.to_csv(tmp_path / "run.csv")
    with open(path) as fh:
        header = next(csv.reader(fh))
    assert header[0] == "t_s"
    assert "alpha_rad" in header and "speed_mps" in header and "mach [-]" in header
    assert "weight_on_wheels [0/1]" in header and "pilot_pitch_stick [norm]" in header
    data = np.genfromtxt(path, delimiter=",", skip_header=1)
    assert data.shape == (60, len(header))
    # 9 significant digits (dlc.record.CSV_FORMAT): rounding error at most 5e-9 relative
    np.testing.assert_allclose(data[:, header.index("alpha_rad")], rec["alpha_rad"], rtol=5e-9, atol=0)
    with pytest.raises(KeyError, match="no record column"):
        rec["alpha_deg"]
    assert np.all(np.diff(rec["t_s"]) == pytest.approx(1 / 120))


def test_telemetry_is_recorded_and_clashes_are_prefixed(trimmed):
    sim, tp = trimmed

    class Tel(Stabilizer):
        def telemetry(self):
            return {"n_calls": len(self.calls), "alpha_rad": -1.0}

    sim.set_laws([Tel(tp, 40.0, "tel")])
    rec = sim.run(0.25)
    assert rec["n_calls"][0] == 1 and rec["n_calls"][-1] == 10
    assert np.all(rec["tel.alpha_rad"] == -1.0)
    assert rec["alpha_rad"][0] == pytest.approx(tp.alpha_rad)


def test_stop_ends_run_early(trimmed):
    sim, tp = trimmed
    sim.set_laws([Stabilizer(tp)])
    t0 = sim.time_s
    rec = sim.run(5.0, stop=lambda m: m.t_s >= t0 + 0.5 - 1e-9)
    assert len(rec) == 61
    assert rec["t_s"][-1] == pytest.approx(t0 + 0.5)


def test_write_and_read_checked(sim):
    with pytest.raises(ValueError, match="read-only"):
        sim.write(P.ALPHA_RAD, 0.1)
    with pytest.raises(ValueError, match="non-finite"):
        sim.write(P.EXT_ELEVATOR_CMD_DEG, float("nan"))
    with pytest.raises(TypeError):
        sim.write("fcs/ext/elevator-cmd-deg", 1.0)
    with pytest.raises(P.PropertyCatalogError, match="fcs/ext/elevatr-cmd-deg"):
        sim.write(P.Prop("fcs/ext/elevatr-cmd-deg", "deg", "rw", "misspelt"), 1.0)
    sim.write(P.EXT_ELEVATOR_CMD_DEG, 1.25)
    assert sim.read(P.EXT_ELEVATOR_CMD_DEG) == 1.25


def test_record_concatenate():
    a = Record({"t_s": np.arange(3.0), "x": np.ones(3)})
    b = Record({"t_s": np.arange(3.0, 5.0), "x": np.zeros(2)})
    c = Record.concatenate([a, b])
    assert len(c) == 5 and list(c["x"]) == [1, 1, 1, 0, 0]
    with pytest.raises(ValueError, match="equal length"):
        Record({"t_s": np.arange(3.0), "x": np.ones(2)})


def test_flightgear_output_sends_udp_packets():
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(5.0)
    port = rx.getsockname()[1]
    try:
        s = Simulator(flightgear_port=port, flightgear_rate_hz=60.0)
        s.trim(IC)
        s.set_laws([])
        s.run(0.25)
        data, _ = rx.recvfrom(65536)
        assert len(data) > 100  # an FGNetFDM packet
        s.close()
    finally:
        rx.close()


@pytest.mark.parametrize("port", [80, 70000, "5550", True])
def test_bad_flightgear_port(port):
    with pytest.raises(ValueError, match="flightgear_port"):
        Simulator(flightgear_port=port)


def test_fast_measurement_constructor_equals_dataclass():
    import dataclasses

    from dlc.laws.base import Measurement
    from dlc.sim import MEAS_FIELDS, make_measurement

    v = tuple(0.5 * i for i in range(len(MEAS_FIELDS) - 1)) + (True,)
    m = make_measurement(v)
    assert type(m) is Measurement and m == Measurement(*v)
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.alpha_rad = 1.0


def test_mass_is_constant_in_flight(trimmed):
    sim, tp = trimmed
    m0 = sim.read(P.MASS_SLUGS)
    sim.set_pilot(PilotInput(throttle_lever=1.0), use_throttle=True)  # full afterburner burns most fuel
    sim.run(2.0)
    assert sim.read(P.MASS_SLUGS) == m0


def test_jsbsim_messages_never_reach_stdout(capfd):
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()  # nobody listens: JSBSim reports "connection refused" on every packet
    s = Simulator(flightgear_port=port, flightgear_rate_hz=60.0)
    s.trim(IC)
    s.set_laws([])
    s.run(0.5)
    s.close()
    out, err = capfd.readouterr()
    assert out == ""
    assert err.count("\n") <= 3  # rate-limited warnings


def _old_recording(events, n_laws, names, k0, n_rows, held0):
    """The recording before the update log (reference): a new dict per telemetry update,
    one dict reference per record row, columns by first appearance (dlc.sim before issue 10's
    per-law log). ``events``: (step, law index, telemetry dict) in call order."""
    from dlc.record import CMD_COLUMNS, MEAS_FIELDS, PILOT_COLUMNS

    keys_of = [[] for _ in range(n_laws)]
    tm = dict(held0)
    by_step: dict = {}
    for k, i, d in events:
        if not d:
            continue
        keys = keys_of[i]
        if len(keys) != len(d) or any(kk not in d for kk, _ in keys):
            taken = set(MEAS_FIELDS) | set(PILOT_COLUMNS) | set(CMD_COLUMNS)
            for j, ks in enumerate(keys_of):
                if j != i:
                    taken |= {c for _, c in ks}
            keys[:] = [(kk, kk if kk not in taken else f"{names[i]}.{kk}") for kk in d]
        tm = dict(tm)
        for kk, col in keys:
            try:
                tm[col] = float(d[kk])
            except (TypeError, ValueError):
                tm[col] = float("nan")
        by_step[k] = tm
    rows, cur = [], dict(held0)
    for r in range(n_rows):
        cur = by_step.get(k0 + r, cur)
        rows.append(cur)
    order = {}
    for d in rows:
        for c in d:
            order.setdefault(c)
    return {c: np.array([d.get(c, math.nan) for d in rows]) for c in order}, tm


def test_telemetry_log_gives_the_columns_of_the_dict_per_row_recording(trimmed):
    """Changing key sets (added, dropped, reordered keys), clashes with a Measurement field
    and with another law, non-numbers (None, a string, bool, int, numpy float32), two runs
    (the held values carry over) and a stop: every telemetry column equals the old
    dict-per-row recording, bit for bit."""
    sim, tp = trimmed
    events = []

    class A(Stabilizer):
        def telemetry(self):
            n = len(self.calls)
            d = {"a_x": 0.5 * n, "shared": float(n)}
            if n >= 10:
                d["late"] = np.float32(n / 3.0)
            if 20 <= n < 30:
                del d["a_x"]
            if n >= 30:
                d = {"late": -n, "shared": True, "a_x": None}
            events.append((sim._step_index, 0, dict(d)))
            return d

    class B(Stabilizer):
        def telemetry(self):
            n = len(self.calls)
            d = {"alpha_rad": -1.0, "shared": "x" if n % 5 == 0 else 2.0 * n, "b_y": n}
            if n == 7:
                d = {}
            events.append((sim._step_index, 1, dict(d)))
            return d

    laws = [A(tp, 120.0, "a"), B(tp, 40.0, "b", canard=False)]
    sim.set_laws(laws)
    held0 = {}
    k0 = sim._step_index
    rec1 = sim.run(0.2)
    want1, held = _old_recording(events, 2, ["a", "b"], k0, len(rec1), held0)
    events.clear()
    k0 = sim._step_index
    t0 = sim.time_s
    rec2 = sim.run(1.0, stop=lambda m: m.t_s >= t0 + 0.3 - 1e-9)
    assert len(rec2) == 37
    want2, _ = _old_recording(events, 2, ["a", "b"], k0, len(rec2), held)
    for rec, want in ((rec1, want1), (rec2, want2)):
        tel = [c for c in rec.keys() if c in want]
        assert tel == list(want) and rec.keys()[-len(want):] == list(want)
        for c in want:
            np.testing.assert_array_equal(rec[c], want[c], err_msg=c)
    assert {"b.alpha_rad", "b.shared", "late", "a_x", "b_y"} <= set(want2)
    assert np.isnan(rec2["a_x"][-1]) and rec2["shared"][-1] == 1.0 and sim.telemetry["late"] == rec2["late"][-1]
