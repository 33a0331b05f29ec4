"""Stability margins of the LQ DLC law at the plant input (thesis §3.1.1).

The loop is broken at the plant input (both surface commands), with the
actuators (first-order lag, 0.05 s, on both surfaces) in the plant and the
saturations omitted (thesis §3.1.1):

    plant     P(s) = [α; q; θ](s) / u(s) · 1/(τa s + 1)
    law       u = −(L + Li Ci / s) y,  Ci = [[0, 0, −1], [1, 0, −1]]  (eq. 4.2,
              integrators of −θ and −γ = α − θ)
    loop      Lu(s) = (L + Li Ci / s) P(s)   (2×2, negative feedback)

* Multiloop (simultaneous) disk margins: symmetric disk (skew 0), via
  python-control :func:`control.disk_margins`. Its MIMO branch needs
  Slycot (``ab13md``); without Slycot we compute the same quantity — the
  upper bound of μ of S − I/2 for two scalar complex blocks, which is the
  minimum over diagonal scalings D of σ̄(D (S − I/2) D⁻¹) (exact for two
  blocks) — and say so in the result (``method``).
  d = α/2 with α the disk margin of python-control; dgm = 20 log10((1 + d)/(1 − d)),
  dφm = 2 arctan d (eq. 3.5–3.6).
* Loop-at-a-time: channel i broken, the other closed: classical gain and
  phase margins (:func:`control.stability_margins`) and its disk margin.

Thesis result: ±5.35 dB, 33.26°.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from dlc.linear_model import LinearModel

#: thesis' multiloop disk margins (§5.3)
THESIS_DISK_GAIN_MARGIN_DB = 5.35
THESIS_DISK_PHASE_MARGIN_DEG = 33.26
#: goal of this project (issue #4)
GOAL_DISK_GAIN_MARGIN_DB = 6.0
GOAL_DISK_PHASE_MARGIN_DEG = 36.9
ACTUATOR_TAU_S = 0.05
CHANNELS = ("canard", "elevator")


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


def _mu_two_blocks(M: np.ndarray) -> float:
    """Upper bound of μ of the 2×2 matrix ``M`` for two scalar complex
    blocks: min over d > 0 of σ̄(diag(d, 1) M diag(1/d, 1))."""

    def f(logd):
        d = math.exp(logd)
        Dm = np.array([[M[0, 0], M[0, 1] * d], [M[1, 0] / d, M[1, 1]]])
        return np.linalg.norm(Dm, 2)

    res = scipy.optimize.minimize_scalar(f, bounds=(-20.0, 20.0), method="bounded", options={"xatol": 1e-8})
    return float(min(res.fun, f(0.0)))


def _disk_from_alpha(alpha: float) -> tuple[float, float]:
    """Symmetric-disk (skew 0) gain [dB] and phase [deg] margins from the
    disk margin α of python-control (d = α/2, eq. 3.5–3.6)."""
    d = alpha / 2.0
    if d >= 1.0:
        return float("inf"), 90.0 if d == 1 else float("inf")
    return 20.0 * math.log10((1.0 + d) / (1.0 - d)), math.degrees(2.0 * math.atan(d))


def multiloop_disk_margin(Lu, omega: np.ndarray | None = None) -> dict:
    """Multiloop symmetric disk margin of the 2×2 loop ``Lu``.

    Returns
    -------
    dict with ``alpha`` (python-control's disk margin), ``d`` (= α/2),
    ``gain_margin_db``, ``phase_margin_deg``, ``omega_radps`` (worst
    frequency) and ``method``.
    """
    import control

    omega = default_omega() if omega is None else np.asarray(omega, dtype=float)
    from control.exception import slycot_check

    if Lu.issiso() or slycot_check():
        alpha_w = np.asarray(control.disk_margins(Lu, omega, skew=0.0, returnall=True)[0], dtype=float)
        alpha = float(np.min(alpha_w))
        method = "python-control disk_margins" + ("" if Lu.issiso() else " (Slycot ab13md)")
    else:
        alpha_w = _alpha_by_scaling(Lu, omega)
        alpha = float(np.min(alpha_w))
        method = "D-scaled mu upper bound (python-control disk_margins needs Slycot for MIMO; not installed)"
    alpha = float(alpha)
    gm, pm = _disk_from_alpha(alpha)
    return {
        "alpha": alpha,
        "d": alpha / 2.0,
        "gain_margin_db": gm,
        "phase_margin_deg": pm,
        "omega_radps": float(omega[int(np.argmin(alpha_w))]),
        "method": method,
    }


def _sensitivity_response(Lu, omega: np.ndarray) -> np.ndarray:
    """S(jω) = (I + Lu(jω))⁻¹, shape (n_ω, 2, 2)."""
    resp = Lu.frequency_response(omega)
    Ljw = np.asarray(resp.complex)  # (out, in, n_ω)
    if Ljw.ndim == 1:
        Ljw = Ljw.reshape(1, 1, -1)
    n = Ljw.shape[0]
    Lw = np.moveaxis(Ljw, -1, 0)
    return np.linalg.inv(np.eye(n)[None] + Lw)


def _alpha_by_scaling(Lu, omega: np.ndarray) -> np.ndarray:
    S = _sensitivity_response(Lu, omega)
    n = S.shape[1]
    M = S - 0.5 * np.eye(n)[None]
    if n == 1:
        return 1.0 / np.abs(M[:, 0, 0])
    return np.array([1.0 / _mu_two_blocks(Mw) for Mw in M])


def channel_loop(Lu, i: int):
    """SISO loop of input channel ``i`` with the other channel closed."""
    import control

    n = Lu.ninputs
    D = np.eye(n)
    D[i, i] = 0.0
    T = control.feedback(Lu, control.ss([], [], [], D))
    return T[i, i]


def loop_at_a_time(Lu, omega: np.ndarray | None = None) -> dict:
    """Classical and disk margins per input channel (loop at a time)."""
    import control

    omega = default_omega() if omega is None else np.asarray(omega, dtype=float)
    out = {}
    for i, ch in enumerate(CHANNELS[: Lu.ninputs]):
        li = channel_loop(Lu, i)
        gm, pm, sm, wg, wp, ws = control.stability_margins(li)
        resp = np.asarray(li.frequency_response(omega).complex).reshape(-1)
        alpha = float(np.min(1.0 / np.abs(1.0 / (1.0 + resp) - 0.5)))
        dgm, dpm = _disk_from_alpha(alpha)
        gm_db = 20.0 * math.log10(gm) if (gm is not None and np.isfinite(gm) and gm > 0) else float("inf")
        if not (np.isfinite(wg) and wg < 1e4):  # no phase crossover in the model's range: no gain margin
            gm_db, wg = float("inf"), float("nan")
        out[ch] = {
            "gain_margin_db": float(gm_db),
            "phase_margin_deg": float(pm) if np.isfinite(pm) else float("inf"),
            "gain_crossover_radps": float(wp) if np.isfinite(wp) else None,
            "phase_crossover_radps": float(wg) if np.isfinite(wg) else None,
            "stability_margin": float(sm),
            "disk_gain_margin_db": dgm,
            "disk_phase_margin_deg": dpm,
        }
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
