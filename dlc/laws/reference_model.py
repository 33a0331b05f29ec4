"""Two-degree-of-freedom tracking for the sensed LQ law: a flight-path reference
model and its model-inverse feedforward (issue 14, item 4).

With sensor lags in the loop the LQ feedback must be slow to keep its margin at the
plant input (``dlc margins``); the margin depends only on the feedback. The speed
of the γ response is given back by a feedforward that does not pass through the
loop: the stick's Δγ goes through a reference model whose trajectory the aircraft
can fly at constant θ, and the surface commands of that trajectory are computed
from the design model (the thesis' steady-state Nx/Nu feedforward, thesis §3.1,
applied along the model's trajectory, with the derivative terms of the model
inversion). The feedback then acts only on the deviation from the model's
trajectory.

Reference model (critically damped, third order, so that the surface commands of
its trajectory are continuous and their rate finite at a step)::

    Γm(s) / Rγ(s) = ω³ / (s + ω)³

The trajectory at constant attitude (DLC): Δθ = 0, q = 0, Δα = −Δγm. The α and q
rows of the design model (eq. 2.4) then fix the surface positions δ that fly it::

    [α̇; q̇] = A_αq [α; q] + A_αq,θ θ + B_αq δ   with α = −γm, α̇ = −γ̇m, q = q̇ = 0
    ⇒ δ = B_αq⁻¹ A_αq[:, α] γm − B_αq⁻¹ e₁ γ̇m = N_γ γm + N_γ̇ γ̇m

and, with first-order actuators δ = u / (τa s + 1), the command u = δ + τa δ̇::

    u_ff = N_γ γm + (N_γ̇ + τa N_γ) γ̇m + τa N_γ̇ γ̈m

``N_γ`` is the law's ``u_per_gamma`` (the steady-state canard and elevator per Δγ);
``x_ref = [−γm, 0, 0]``. With the design model exact and no delay, x = x_ref and
the feedback stays at rest (tested open loop on the linear model in
``tests/reference_model_test.py``).

Optionally the trajectory has a pitch part that washes out (:func:`theta_assist`):
θr = kθ·Δγm·s/(s + ω_w), x_ref = [θr − γm, θ̇r, θr]; its surfaces come from the same
two rows (:func:`trajectory_surfaces`, δ = B_αq⁻¹ (ẋ_ref[α, q] − A_αq x_ref)). In steady
state θr = 0 (DLC); during the rise part of the Δγ comes from θ, which needs less canard.
"""

from __future__ import annotations

import math

import numpy as np

from dlc.linear_model import LinearModel

_isfinite = math.isfinite


def check_omega(omega_radps: float, name: str = "omega_radps") -> None:
    """ValueError unless ``omega_radps`` is 0 (off) or a finite value in [0.2, 50] rad/s."""
    ok = isinstance(omega_radps, (int, float)) and not isinstance(omega_radps, bool) and math.isfinite(omega_radps)
    if not ok or not (omega_radps == 0.0 or 0.2 <= omega_radps <= 50.0):
        raise ValueError(f"{name} must be 0 (off) or in [0.2, 50] rad/s, got {omega_radps!r}")


def feedforward_gains(model3: LinearModel, actuator_tau_s: float) -> np.ndarray:
    """The model-inverse feedforward [N_γ, N_γ̇ + τa N_γ, τa N_γ̇] (2×3) of the module
    docstring: u_ff = G @ [γm, γ̇m, γ̈m] for the 3-state design model ``model3``
    (states α, q, θ; inputs canard, elevator) and actuators 1/(τa s + 1).

    Raises
    ------
    ValueError
        ``actuator_tau_s`` not in [0, 1] s, or B_αq singular.
    """
    if not (isinstance(actuator_tau_s, (int, float)) and math.isfinite(actuator_tau_s) and 0.0 <= actuator_tau_s <= 1.0):
        raise ValueError(f"actuator_tau_s must be in [0, 1] s, got {actuator_tau_s!r}")
    A = np.asarray(model3.A, dtype=float)
    B = np.asarray(model3.B, dtype=float)
    Bq = B[:2, :2]
    if abs(np.linalg.det(Bq)) < 1e-12:
        raise ValueError("the α and q rows of B are singular: no DLC trajectory can be inverted")
    n_g = np.linalg.solve(Bq, A[:2, 0])  # α = −γ, q = 0: B δ = −A[:, α] α = A[:, α] γ
    n_gd = -np.linalg.solve(Bq, np.array([1.0, 0.0]))  # α̇ = −γ̇: B δ = [−γ̇, 0]
    ta = float(actuator_tau_s)
    return np.column_stack([n_g, n_gd + ta * n_g, ta * n_gd])


def theta_assist(k_theta: float, omega_w_radps: float, w_rad: float, g: np.ndarray) -> tuple[float, float, float]:
    """An optional pitch-attitude part of the trajectory: θr = kθ·w with w = Δγm·s/(s + ω_w) (a
    washout of the model's Δγ, state ``w_rad``): θr returns to 0, so the law is DLC in steady
    state, but during the rise part of Δγ comes from θ and less from α (less canard). Returns
    (θr, θ̇r, θ̈r) from w and g = [Δγm, γ̇m, γ̈m] (ẇ = γ̇m − ω_w w)."""
    wd = float(g[1]) - omega_w_radps * w_rad
    wdd = float(g[2]) - omega_w_radps * wd
    return k_theta * w_rad, k_theta * wd, k_theta * wdd


def trajectory_surfaces(model3: LinearModel, x_ref: np.ndarray, xdot_ref: np.ndarray) -> np.ndarray:
    """δ = B_αq⁻¹ (ẋ_ref[α, q] − A[α, q rows] x_ref): the surface positions that fly the
    trajectory x_ref = [α, q, θ] with the derivative ``xdot_ref`` (the α and q rows of eq. 2.4)."""
    A = np.asarray(model3.A, dtype=float)
    B = np.asarray(model3.B, dtype=float)
    return np.linalg.solve(B[:2, :2], np.asarray(xdot_ref, dtype=float)[:2] - A[:2] @ np.asarray(x_ref, dtype=float))


class GammaReferenceModel:
    """The critically damped reference model ωⁿ/(s + ω)ⁿ of Δγ (n = ``order``, 2 or 3),
    discretised exactly (zero-order hold on the reference, ``scipy.signal.cont2discrete``)
    at ``dt_s``.

    Parameters
    ----------
    omega_radps : ω [rad/s], [0.2, 50]; the step's 63 % time is ≈ 2.15/ω (n = 2),
        ≈ 3.27/ω (n = 3)
    dt_s : step [s]
    order : 2 or 3 (3: γ̈m continuous at a step, so the feedforward has a finite rate)

    Attributes
    ----------
    state : the model's state (Δγm and its first n − 1 derivatives)
    """

    def __init__(self, omega_radps: float, dt_s: float, order: int = 3):
        from scipy.signal import cont2discrete

        check_omega(omega_radps)
        if omega_radps == 0.0:
            raise ValueError("omega_radps must be > 0 for a reference model")
        if not (isinstance(dt_s, (int, float)) and math.isfinite(dt_s) and 0.0 < dt_s <= 1.0):
            raise ValueError(f"dt_s must be in (0, 1] s, got {dt_s!r}")
        if order not in (2, 3) or isinstance(order, bool):
            raise ValueError(f"order must be 2 or 3, got {order!r}")
        w = float(omega_radps)
        n = int(order)
        coef = [w**3, 3.0 * w**2, 3.0 * w] if n == 3 else [w**2, 2.0 * w]  # (s + ω)ⁿ without sⁿ
        Ac = np.zeros((n, n))
        Ac[:-1, 1:] = np.eye(n - 1)
        Ac[-1, :] = -np.array(coef)
        Bc = np.zeros((n, 1))
        Bc[-1, 0] = coef[0]
        Ad, Bd, *_ = cont2discrete((Ac, Bc, np.eye(n), np.zeros((n, 1))), float(dt_s), method="zoh")
        self.omega_radps = w
        self.order = n
        self.dt_s = float(dt_s)
        self._Ac, self._Bc = Ac, Bc.reshape(n)
        self._A = np.asarray(Ad)
        self._B = np.asarray(Bd).reshape(n)
        # the scalar form of update (update_scalar): the same matrices as floats
        self._A_rows = tuple(tuple(float(v) for v in row) for row in self._A)
        self._B_t = tuple(float(v) for v in self._B)
        self._acc_row = tuple(float(v) for v in self._Ac[-1])
        self._acc_b = float(self._Bc[-1])
        self.state = np.zeros(n)
        self._r = 0.0

    @property
    def state(self) -> np.ndarray:
        """The model's state (a new array per read)."""
        return np.array(self._s)

    @state.setter
    def state(self, value) -> None:
        self._s = tuple(float(v) for v in np.asarray(value, dtype=float).reshape(-1))

    def reset(self) -> None:
        """At rest at Δγ = 0 (engage)."""
        self.state = np.zeros(self.order)
        self._r = 0.0

    def update(self, dgamma_ref_rad: float) -> np.ndarray:
        """One step towards ``dgamma_ref_rad``; returns [Δγm, γ̇m, γ̈m] (for n = 2, γ̈m from
        the model's equation at the new state and reference). A non-finite reference holds
        the model (the state is not changed). :meth:`update_scalar` as an array."""
        return np.array(self.update_scalar(dgamma_ref_rad))

    def update_scalar(self, dgamma_ref_rad: float) -> tuple[float, float, float]:
        """:meth:`update` in scalar form (the per-step path of the LQ law): returns
        (Δγm, γ̇m, γ̈m) as floats (the exact-discretised model's products written out)."""
        s = self._s
        if _isfinite(dgamma_ref_rad):
            r = self._r = float(dgamma_ref_rad)
            b = self._B_t
            if self.order == 3:
                (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = self._A_rows
                s0, s1, s2 = s
                s = self._s = ((a01 * s1 + a00 * s0 + a02 * s2) + b[0] * r,
                               (a11 * s1 + a10 * s0 + a12 * s2) + b[1] * r,
                               (a21 * s1 + a20 * s0 + a22 * s2) + b[2] * r)
            else:
                (a00, a01), (a10, a11) = self._A_rows
                s0, s1 = s
                s = self._s = ((a01 * s1 + a00 * s0) + b[0] * r, (a11 * s1 + a10 * s0) + b[1] * r)
        if self.order == 3:
            return s
        c0, c1 = self._acc_row
        s0, s1 = s
        return s0, s1, (c1 * s1 + c0 * s0) + self._acc_b * self._r
