"""Stability margins of the LQ DLC law at the plant input (thesis §3.1.1).

The loop is broken at the plant input (both surface commands), with the
actuators (first-order lag, 0.05 s, on both surfaces) in the plant and the
saturations omitted (thesis §3.1.1):

    plant     P(s) = [α; q; θ](s) / u(s) · 1/(τa s + 1)
    law       u = −(L + Li Ci / s) y,  Ci = [[0, 0, −1], [1, 0, −1]]  (eq. 4.2,
              integrators of −θ and −γ = α − θ)
    loop      Lu(s) = (L + Li Ci / s) P(s)   (2×2, negative feedback)

* Multiloop (simultaneous) disk margins: symmetric disk (skew 0) from
  python-control :func:`control.disk_margins` — α(ω) = 1/μ(S − I/2) with
  two scalar complex uncertainty blocks, μ's upper bound by Slycot
  (``ab13md``, a required dependency). d = α/2 with α the disk margin of
  python-control; dgm = 20 log10((1 + d)/(1 − d)), dφm = 2 arctan d
  (eq. 3.5–3.6).
* Loop-at-a-time: channel i broken, the other closed: classical gain and
  phase margins (:func:`control.stability_margins`) and the SISO disk
  margin (:func:`control.disk_margins`).

Thesis result: ±5.35 dB, 33.26°.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dlc.linear_model import LinearModel

#: thesis' multiloop disk margins (§5.3)
THESIS_DISK_GAIN_MARGIN_DB = 5.35
THESIS_DISK_PHASE_MARGIN_DEG = 33.26
#: goal of this project (issue #4)
GOAL_DISK_GAIN_MARGIN_DB = 6.0
GOAL_DISK_PHASE_MARGIN_DEG = 36.9
ACTUATOR_TAU_S = 0.05
CHANNELS = ("canard", "elevator")


def sensor_delay_s(sensors) -> float:
    """The delay [s] a sensor set puts into the LQ loop: the largest ``delay_s``
    (lag + half a sample period, :func:`dlc.sensors.channel_specs`) of the signals
    the sensed LQ feeds back — θ, q, the INS velocities (α over the ground, γ) and
    n_z (the vertical-speed aiding); 0 for an exact set. One delay on every output,
    so it commutes to the plant input where the loop is broken."""
    if sensors is None or sensors.is_exact:
        return 0.0
    from dlc.sensors import channel_specs

    sp = channel_specs(sensors)
    return max(sp[k].delay_s for k in ("theta_rad", "q_radps", "vertical_speed_mps", "ground_speed_mps", "nz_g"))


def default_omega() -> np.ndarray:
    """Frequency grid [rad/s] for the margins: 1e-3 … 1e3, 2000 points."""
    return np.logspace(-3, 3, 2000)


def plant_with_actuators(model3: LinearModel, actuator_tau_s: float = ACTUATOR_TAU_S, delay_s: float = 0.0):
    """``control.StateSpace`` from the two surface commands to y = [α, q, θ]
    with first-order actuators (and an optional 1st-order Padé delay)."""
    import control

    if not (math.isfinite(actuator_tau_s) and actuator_tau_s > 0):
        raise ValueError(f"actuator_tau_s must be positive [s], got {actuator_tau_s}")
    P = control.ss(model3.A, model3.B, np.eye(3), np.zeros((3, 2)))
    act = control.ss(-np.eye(2) / actuator_tau_s, np.eye(2) / actuator_tau_s, np.eye(2), np.zeros((2, 2)))
    G = P * act
    if delay_s > 0:
        num, den = control.pade(delay_s, 1)
        d = control.ss(control.tf(num, den))
        G = G * control.append(d, d)
    return G


def law_as_system(L: np.ndarray, Li: np.ndarray):
    """The LQ law as a system y = [α, q, θ] → −u (negative-feedback
    convention): ``K(s) = L + Li Ci / s`` (eq. 4.2)."""
    import control

    Ci = np.array([[0.0, 0.0, -1.0], [1.0, 0.0, -1.0]])
    return control.ss(np.zeros((2, 2)), Ci, Li, L)


def loop_at_input(design, actuator_tau_s: float = ACTUATOR_TAU_S, delay_s: float = 0.0):
    """Loop transfer Lu = K P broken at the plant input (2×2 StateSpace)."""
    G = plant_with_actuators(design.model, actuator_tau_s, delay_s)
    K = law_as_system(design.L, design.Li)
    return K * G


#: the loop's rate [Hz] (the simulator and the LQ law step at 120 Hz)
LOOP_RATE_HZ = 120.0
#: the outputs the sensed LQ feeds back (θ, q; α over the ground and γ from the INS velocities and n_z)
FED_BACK = ("theta_rad", "q_radps", "vertical_speed_mps", "ground_speed_mps", "nz_g")


def sampled_sensor_terms(sensors, rate_hz: float = LOOP_RATE_HZ) -> tuple[float, int]:
    """(a, d) of the sensor channel the sensed LQ feeds back, as the simulator runs it
    (``dlc/sensors/channel.py``): the lag y ← y + a (x − y) on every loop step, driven by the
    current sample, then a hold of d loop steps (d = loop rate / unit rate). The channel of
    :data:`FED_BACK` with the largest ``delay_s`` is taken; (1.0, 1) for an exact set."""
    if sensors is None or sensors.is_exact:
        return 1.0, 1
    from dlc.sensors import channel_specs
    from dlc.sensors.channel import lag_coefficient

    sp = channel_specs(sensors)
    worst = max((sp[k] for k in FED_BACK), key=lambda c: c.delay_s)
    d = int(round(rate_hz / worst.rate_hz))
    return lag_coefficient(worst.lag_s, 1.0 / rate_hz), max(d, 1)


def sampled_equivalent_delay_s(a: float, d: int, rate_hz: float = LOOP_RATE_HZ) -> float:
    """Low-frequency delay [s] of the sampled loop's extra terms: the command's hold (half a
    step), the discrete lag a/(1 − (1 − a) z⁻¹) (group delay (1 − a)/a steps) and the d-step
    hold of the sensor averaged over its phases (d − 1)/2 steps."""
    T = 1.0 / rate_hz
    return T * (0.5 + (1.0 - a) / a + (d - 1) / 2.0)


def sampled_loop_at_input(design, sensors=None, rate_hz: float = LOOP_RATE_HZ,
                          actuator_tau_s: float = ACTUATOR_TAU_S):
    """The loop broken at the plant input as a discrete-time system at the loop rate, with the
    terms the simulator has (``dlc/sim.py`` ``step``: the truth at the start of a step → sensors →
    law → command held over the step):

    * plant and actuators, zero-order-hold discretised (the command is held for the step);
    * on every output the sensor channel of :func:`sampled_sensor_terms`: the discrete lag
      a z/(z − (1 − a)) and the d-step hold as its average over the hold's phases,
      (1 + z⁻¹ + … + z⁻⁽ᵈ⁻¹⁾)/d (the periodic hold's time-invariant part; its aliased part is
      left out);
    * the law as the code runs it: xi_k = xi_{k−1} + Δt e_k (backward Euler), u = −L y − Li xi.

    The rate-aided estimators are taken as identity (complementary: on consistent signals they
    return the held, lagged value; their interpolation of the held samples by the rates is not
    modelled). Returns a 2×2 discrete ``control.StateSpace`` (negative-feedback convention)."""
    import control

    T = 1.0 / rate_hz
    G = control.c2d(plant_with_actuators(design.model, actuator_tau_s), T, method="zoh")
    a, d = sampled_sensor_terms(sensors, rate_hz)
    if a < 1.0 or d > 1:
        # a z/(z − (1 − a)) · (z^(d−1) + … + 1)/(d z^(d−1))
        num = (a / d) * np.convolve([1.0, 0.0], np.ones(d))
        den = np.convolve([1.0, -(1.0 - a)], np.r_[1.0, np.zeros(d - 1)])
        S1 = control.ss(control.tf(num, den, T))
        G = control.append(S1, S1, S1) * G
    Ci = np.array([[0.0, 0.0, -1.0], [1.0, 0.0, -1.0]])
    L, Li = np.asarray(design.L), np.asarray(design.Li)
    K = control.ss(np.eye(2), T * Ci, Li, L + T * Li @ Ci, T)  # state xi_{k−1}
    return K * G


def sampled_loop_margins(design, sensors=None, rate_hz: float = LOOP_RATE_HZ, omega: np.ndarray | None = None) -> dict:
    """Multiloop symmetric disk margin of :func:`sampled_loop_at_input` (frequencies up to
    0.999 of the Nyquist frequency) with the closed loop's stability and the equivalent delay
    of :func:`sampled_equivalent_delay_s`."""
    import control

    Lu = sampled_loop_at_input(design, sensors, rate_hz)
    if omega is None:
        omega = np.logspace(-3, math.log10(0.999 * math.pi * rate_hz), 2000)
    out = multiloop_disk_margin(Lu, omega)
    cl = control.feedback(Lu, control.ss([], [], [], np.eye(2), Lu.dt))
    out["closed_loop_stable"] = bool(np.all(np.abs(cl.poles()) < 1.0))
    a, d = sampled_sensor_terms(sensors, rate_hz)
    out["equivalent_delay_s"] = sampled_equivalent_delay_s(a, d, rate_hz)
    out["lag_coefficient"], out["hold_steps"] = a, d
    return out


def _worst_disk_margin(Lu, omega: np.ndarray) -> dict:
    """Worst symmetric disk margin of the square loop ``Lu`` over ``omega``
    from :func:`control.disk_margins` (skew 0)."""
    import control
    from control.exception import ControlMIMONotImplemented

    try:
        alpha_w, dgm_w, dpm_w = control.disk_margins(Lu, omega, skew=0.0, returnall=True)
    except ControlMIMONotImplemented as e:
        raise RuntimeError("multiloop disk margins need Slycot (ab13md): pip install 'slycot>=0.6'") from e
    k = int(np.argmin(alpha_w))  # for skew 0 the gain and phase margins are monotone in α
    return {
        "alpha": float(alpha_w[k]),
        "d": float(alpha_w[k]) / 2.0,
        "gain_margin_db": float(dgm_w[k]),
        "phase_margin_deg": float(dpm_w[k]),
        "omega_radps": float(omega[k]),
    }


def multiloop_disk_margin(Lu, omega: np.ndarray | None = None) -> dict:
    """Multiloop symmetric disk margin of the square loop ``Lu``
    (:func:`control.disk_margins`, skew 0; Slycot ``ab13md`` for MIMO).

    Returns
    -------
    dict with ``alpha`` (python-control's disk margin), ``d`` (= α/2),
    ``gain_margin_db`` and ``phase_margin_deg`` (eq. 3.5–3.6),
    ``omega_radps`` (worst frequency of the grid) and ``method``.
    """
    omega = default_omega() if omega is None else np.asarray(omega, dtype=float)
    out = _worst_disk_margin(Lu, omega)
    out["method"] = "python-control disk_margins, skew 0" + ("" if Lu.issiso() else " (Slycot ab13md mu bound)")
    return out


def channel_loop(Lu, i: int):
    """SISO loop of input channel ``i`` with the other channel closed."""
    import control

    n = Lu.ninputs
    D = np.eye(n)
    D[i, i] = 0.0
    T = control.feedback(Lu, control.ss([], [], [], D))
    return T[i, i]


#: phase crossovers outside this band [rad/s] are not gain margins: ω → 0 is the
#: integrator's DC end (|L| → ∞, numerically a pole at ~1e-16 gives a spurious
#: "crossing" at ω = 0), beyond 1e4 rad/s the model (no sensor/structural dynamics) is meaningless
PHASE_CROSSOVER_BAND_RADPS = (1e-6, 1e4)


def _classical_margins(li) -> dict:
    """Classical margins of the SISO loop ``li`` by :func:`control.stability_margins`
    (all crossings), keeping the phase crossovers inside
    :data:`PHASE_CROSSOVER_BAND_RADPS`; as python-control does, the gain margin
    closest to 0 dB and the phase margin of smallest magnitude are reported."""
    import control

    gm, pm, sm, wg, wp, ws = (np.atleast_1d(np.asarray(v, dtype=float))
                              for v in control.stability_margins(li, returnall=True))
    lo, hi = PHASE_CROSSOVER_BAND_RADPS
    keep = (wg > lo) & (wg < hi) & (gm > 0)
    gm, wg = gm[keep], wg[keep]
    if gm.size:
        k = int(np.argmin(np.abs(np.log(gm))))
        gm_db, w180 = 20.0 * math.log10(gm[k]), float(wg[k])
    else:
        gm_db, w180 = float("inf"), None
    if pm.size:
        k = int(np.argmin(np.abs(pm)))
        pm_deg, wc = float(pm[k]), float(wp[k])
    else:
        pm_deg, wc = float("inf"), None
    return {
        "gain_margin_db": float(gm_db),
        "phase_margin_deg": pm_deg,
        "gain_crossover_radps": wc,
        "phase_crossover_radps": w180,
        "stability_margin": float(np.min(sm)) if sm.size else float("inf"),
    }


def loop_at_a_time(Lu, omega: np.ndarray | None = None) -> dict:
    """Classical margins (:func:`control.stability_margins`) and symmetric disk
    margins (:func:`control.disk_margins`) per input channel, the other
    channels closed (loop at a time)."""
    omega = default_omega() if omega is None else np.asarray(omega, dtype=float)
    out = {}
    for i, ch in enumerate(CHANNELS[: Lu.ninputs]):
        li = channel_loop(Lu, i)
        m = _classical_margins(li)
        dm = _worst_disk_margin(li, omega)
        m["disk_gain_margin_db"] = dm["gain_margin_db"]
        m["disk_phase_margin_deg"] = dm["phase_margin_deg"]
        out[ch] = m
    return out


@dataclass(frozen=True)
class MarginReport:
    """Margins of one design.

    Attributes
    ----------
    disk_gain_margin_db, disk_phase_margin_deg : multiloop disk margins
    disk_alpha : python-control's disk margin α (d = α/2)
    disk_omega_radps : frequency of the worst disk margin
    method : how the multiloop margin was computed
    channels : loop-at-a-time margins per channel (dict of dicts)
    closed_loop_stable : all closed-loop poles with actuators in the LHP
    """

    disk_gain_margin_db: float
    disk_phase_margin_deg: float
    disk_alpha: float
    disk_omega_radps: float
    method: str
    channels: dict
    closed_loop_stable: bool

    def to_dict(self) -> dict:
        def clean(v):
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, float) and not math.isfinite(v):
                return None if math.isnan(v) else ("inf" if v > 0 else "-inf")
            return v

        return clean({
            "disk_gain_margin_db": self.disk_gain_margin_db,
            "disk_phase_margin_deg": self.disk_phase_margin_deg,
            "disk_alpha": self.disk_alpha,
            "disk_omega_radps": self.disk_omega_radps,
            "method": self.method,
            "loop_at_a_time": self.channels,
            "closed_loop_stable": self.closed_loop_stable,
            "thesis": {"disk_gain_margin_db": THESIS_DISK_GAIN_MARGIN_DB,
                       "disk_phase_margin_deg": THESIS_DISK_PHASE_MARGIN_DEG},
            "goal": {"disk_gain_margin_db": GOAL_DISK_GAIN_MARGIN_DB,
                     "disk_phase_margin_deg": GOAL_DISK_PHASE_MARGIN_DEG},
        })


def margins(design, omega: np.ndarray | None = None, actuator_tau_s: float = ACTUATOR_TAU_S,
            delay_s: float = 0.0) -> MarginReport:
    """Multiloop disk and loop-at-a-time margins of an :class:`dlc.laws.lq.LQDesign`."""
    import control

    Lu = loop_at_input(design, actuator_tau_s, delay_s)
    cl = control.feedback(Lu, control.ss([], [], [], np.eye(2)))
    stable = bool(np.all(np.real(cl.poles()) < 0))
    mm = multiloop_disk_margin(Lu, omega)
    lat = loop_at_a_time(Lu, omega)
    return MarginReport(mm["gain_margin_db"], mm["phase_margin_deg"], mm["alpha"], mm["omega_radps"],
                        mm["method"], lat, stable)


def nyquist_plots(design, out_dir, actuator_tau_s: float = ACTUATOR_TAU_S, omega: np.ndarray | None = None) -> list:
    """Nyquist plot per input channel (loop at a time) with the unit circle,
    −1 and the thesis' disk; writes ``nyquist_<channel>.png``; returns the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from pathlib import Path

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    omega = np.logspace(-3, 3, 4000) if omega is None else omega
    Lu = loop_at_input(design, actuator_tau_s)
    paths = []
    for i, ch in enumerate(CHANNELS):
        li = channel_loop(Lu, i)
        z = np.asarray(li.frequency_response(omega).complex).reshape(-1)
        fig, ax = plt.subplots(figsize=(5.5, 5.5))
        ax.plot(z.real, z.imag, "b-", label="L(jω), ω > 0")
        ax.plot(z.real, -z.imag, "b--", lw=0.8, label="ω < 0")
        th = np.linspace(0, 2 * np.pi, 400)
        ax.plot(np.cos(th), np.sin(th), "k:", lw=0.8, label="unit circle")
        # the thesis' symmetric disk margin as the disk of critical points −1/f, f in the gain
        # disk with real intercepts (1−d)/(1+d) … (1+d)/(1−d): the loop must stay outside it
        d = math.tan(math.radians(THESIS_DISK_PHASE_MARGIN_DEG) / 2)
        lo, hi = -(1 + d) / (1 - d), -(1 - d) / (1 + d)
        c, r = (lo + hi) / 2, (hi - lo) / 2
        ax.plot(c + r * np.cos(th), r * np.sin(th), "r-", lw=0.8, label="thesis disk margin")
        ax.plot([-1], [0], "r+", ms=12)
        ax.set_xlim(-4, 2)
        ax.set_ylim(-3, 3)
        ax.set_aspect("equal")
        ax.grid(True, lw=0.3)
        ax.set_xlabel("Re")
        ax.set_ylabel("Im")
        ax.set_title(f"Nyquist, {ch} channel (other loop closed)")
        ax.legend(loc="lower left", fontsize=8)
        p = out / f"nyquist_{ch}.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(str(p))
    return paths
