"""A linear state-space model with named states and inputs.

Produced by :func:`dlc.linearize.linearize` from the JSBSim aircraft; used
by the law designs (LQ, MPC) and the margin analysis, none of which imports
JSBSim.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg


@dataclass(frozen=True)
class LinearModel:
    """x' = A x + B u (continuous, ``dt_s is None``) or x[k+1] = A x[k] + B u[k].

    Attributes
    ----------
    A, B : state and input matrices (SI units, radians)
    state_names : e.g. ``("alpha_rad", "q_radps", "theta_rad")``
    input_names : e.g. ``("canard_rad", "elevator_rad")``
    dt_s : sample time [s], or None for a continuous-time model
    operating_point : free-form description of the trim (floats, SI units)
    """

    A: np.ndarray
    B: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    dt_s: float | None = None
    operating_point: dict = field(default_factory=dict)

    def __post_init__(self):
        A = np.atleast_2d(np.asarray(self.A, dtype=float))
        B = np.asarray(self.B, dtype=float).reshape(A.shape[0], -1)
        if A.shape[0] != A.shape[1]:
            raise ValueError(f"A must be square, got shape {A.shape}")
        if len(self.state_names) != A.shape[0]:
            raise ValueError(f"state_names has {len(self.state_names)} names for {A.shape[0]} states")
        if len(self.input_names) != B.shape[1]:
            raise ValueError(f"input_names has {len(self.input_names)} names for {B.shape[1]} inputs")
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
            raise ValueError("A and B must be finite")
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "B", B)

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    @property
    def n_inputs(self) -> int:
        return self.B.shape[1]

    def index(self, name: str) -> int:
        """Index of a state by name."""
        return self.state_names.index(name)

    def discretize(self, dt_s: float) -> "LinearModel":
        """Zero-order-hold discretisation with sample time ``dt_s`` [s]."""
        if self.dt_s is not None:
            raise ValueError("model is already discrete")
        if not (np.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f"dt_s must be a positive finite sample time, got {dt_s}")
        n, m = self.n_states, self.n_inputs
        M = np.zeros((n + m, n + m))
        M[:n, :n] = self.A
        M[:n, n:] = self.B
        E = scipy.linalg.expm(M * dt_s)
        return LinearModel(E[:n, :n], E[:n, n:], self.state_names, self.input_names, float(dt_s), dict(self.operating_point))

    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)


#: states and inputs of the thesis' design model (eq. 2.4)
PITCH_STATES = ("alpha_rad", "q_radps", "theta_rad")
PITCH_INPUTS = ("canard_rad", "elevator_rad")


def pitch_model(model: LinearModel) -> LinearModel:
    """The continuous 3-state model x = [α, q, θ], u = [δc, δe] (eq. 2.4) of ``model``.

    ``model`` must be continuous and have the states ``alpha_rad`` and ``q_radps``
    and the inputs ``canard_rad`` and ``elevator_rad``; other states and inputs are
    dropped. When ``theta_rad`` is missing it is appended as θ̇ = q (eq. 2.4).

    Raises
    ------
    ValueError
        If ``model`` is not a continuous :class:`LinearModel` with those states and inputs.
    """
    if not isinstance(model, LinearModel):
        raise ValueError(f"model must be a dlc.linear_model.LinearModel, got {type(model).__name__}")
    if model.dt_s is not None:
        raise ValueError("model must be continuous (dt_s None); laws discretise it at their own sample time")
    for s in PITCH_STATES[:2]:
        if s not in model.state_names:
            raise ValueError(f"model lacks state {s!r}; it has {model.state_names}")
    for u in PITCH_INPUTS:
        if u not in model.input_names:
            raise ValueError(f"model lacks input {u!r}; it has {model.input_names}")
    ju = [model.input_names.index(u) for u in PITCH_INPUTS]
    if "theta_rad" in model.state_names:
        js = [model.state_names.index(s) for s in PITCH_STATES]
        A = model.A[np.ix_(js, js)]
        B = model.B[np.ix_(js, ju)]
    else:
        js = [model.state_names.index(s) for s in PITCH_STATES[:2]]
        A = np.zeros((3, 3))
        A[:2, :2] = model.A[np.ix_(js, js)]
        A[2, 1] = 1.0  # eq. 2.4: θ̇ = q
        B = np.zeros((3, 2))
        B[:2] = model.B[np.ix_(js, ju)]
    return LinearModel(A, B, PITCH_STATES, PITCH_INPUTS, None, dict(model.operating_point))
