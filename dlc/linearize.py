"""Linear models of the JSBSim aircraft by central differences.

Method
------
State derivatives come from JSBSim's own accelerations with the state frozen
(``simulation/models/FGPropagate/enabled`` = 0): the perturbed state is set
through the initial conditions (``run_ic``), the surfaces through the aero
check mode (exact positions, bare airframe) or, if the model has no check
mode, through the external-law interface with the actuators settled. A few
frozen steps are run per evaluation so that the lagged inputs of the aero
build-up (α̇, q̇, nz: JSBSim and ADMIRE use the previous frame's values)
converge to their consistent values; the derivatives are then

* α̇ = (u·ẇ − w·u̇)/(u² + w²),  u = V cos α, w = V sin α (β = 0, no wind)
* V̇ = (u·u̇ + w·ẇ)/V,  q̇ from JSBSim,  θ̇ = q (wings level)

and A = ∂ẋ/∂x, B = ∂ẋ/∂u by central differences about the trim. The throttle
input of the bare airframe is the steady-state thrust change per throttle
step (the engine is settled at trim ± h with the state frozen).

``actuators=True`` appends the first-order surface actuators (time constant
0.05 s, docs/interface.md; rate/position limits and the 20 ms delay are not
part of a linear model) as states ``canard_pos_rad``/``elevator_pos_rad``
(and the throttle lag, 2 s, as ``throttle_pos_norm``); the inputs are then the
commands.
"""

from __future__ import annotations

import math

import numpy as np

from dlc import properties as P
from dlc.linear_model import LinearModel
from dlc.trim import TrimPoint, _Evaluator, _Frozen

_DEG = math.pi / 180.0
_FT = P.FT_TO_M

STATE_NAMES = ("alpha_rad", "q_radps", "theta_rad", "speed_mps")
INPUT_NAMES = ("canard_rad", "elevator_rad", "throttle_norm")
#: central-difference half steps (SI)
STEPS = {"alpha_rad": 0.1 * _DEG, "q_radps": 0.2 * _DEG, "theta_rad": 0.2 * _DEG, "speed_mps": 0.5,
         "canard_rad": 0.25 * _DEG, "elevator_rad": 0.25 * _DEG, "throttle_norm": 0.01}
#: actuator time constants [s]
SURFACE_TAU_S = 0.05
ENGINE_TAU_S = 2.0
ACTUATOR_STATE = {"canard_rad": "canard_pos_rad", "elevator_rad": "elevator_pos_rad", "throttle_norm": "throttle_pos_norm"}


class _Lin:
    def __init__(self, sim, trim: TrimPoint, settle_steps: int):
        self.sim = sim
        self.trim = trim
        self.ic = trim.ic if trim.ic is not None else sim.ic
        self.ev = _Evaluator(sim, self.ic, settle_steps=settle_steps)

    def xdot(self, x: dict, u: dict) -> np.ndarray:
        """[alpha_dot, q_dot, theta_dot, V_dot] at state x, surfaces u (frozen)."""
        sim, ev = self.sim, self.ev
        ev.set_surfaces(u["canard_rad"] / _DEG, u["elevator_rad"] / _DEG)
        a, th, V, q = x["alpha_rad"], x["theta_rad"], x["speed_mps"], x["q_radps"]
        sim.write(P.IC_VT_FPS, V / _FT)
        sim.write(P.IC_ALPHA_DEG, a / _DEG)
        sim.write(P.IC_Q, q)
        sim.write(P.IC_THETA_DEG, th / _DEG)  # keeps alpha, sets gamma
        sim.run_ic()
        ud, wd, qd = ev.accelerations()
        uu, ww = V * math.cos(a), V * math.sin(a)
        alpha_dot = (uu * wd - ww * ud) / (uu * uu + ww * ww)
        v_dot = (uu * ud + ww * wd) / V
        return np.array([alpha_dot, qd, q, v_dot])


def _check_names(names, allowed, what):
    names = tuple(names)
    if not names:
        raise ValueError(f"{what} must name at least one of {allowed}")
    bad = [n for n in names if n not in allowed]
    if bad or len(set(names)) != len(names):
        raise ValueError(f"{what} = {names!r}: each must be one of {allowed}, without repeats")
    return names


def linearize(sim, trim: TrimPoint, states=("alpha_rad", "q_radps", "theta_rad"),
              inputs=("canard_rad", "elevator_rad"), actuators: bool = False, settle_steps: int = 8) -> LinearModel:
    """Continuous-time A, B of the JSBSim aircraft about ``trim``.

    Parameters
    ----------
    sim : dlc.sim.Simulator, trimmed at ``trim`` (by :meth:`Simulator.trim`)
    trim : the TrimPoint
    states : subset of ``("alpha_rad", "q_radps", "theta_rad", "speed_mps")`` (order kept)
    inputs : subset of ``("canard_rad", "elevator_rad", "throttle_norm")``
    actuators : append first-order actuator states (inputs become commands)
    settle_steps : frozen JSBSim steps per evaluation (lagged α̇/q̇ inputs converge)

    Returns
    -------
    LinearModel
        ``operating_point`` holds the trim fields. States not in ``states``
        are held at their trim values (e.g. V for the short-period set).

    Notes
    -----
    The simulator is returned to the trim afterwards (external interface
    holding the trim surfaces and throttle, state propagation enabled).
    """
    states = _check_names(states, STATE_NAMES, "states")
    inputs = _check_names(inputs, INPUT_NAMES, "inputs")
    if not isinstance(trim, TrimPoint):
        raise TypeError(f"trim must be a dlc.trim.TrimPoint, got {type(trim).__name__}")
    ic = trim.ic if trim.ic is not None else sim.ic
    if ic is None:
        raise ValueError("the simulator has no initial conditions: call sim.trim(ic) first")
    if not (isinstance(settle_steps, int) and 1 <= settle_steps <= 500):
        raise ValueError(f"settle_steps must be an integer in [1, 500], got {settle_steps!r}")

    x0 = {"alpha_rad": trim.alpha_rad, "q_radps": 0.0, "theta_rad": trim.theta_rad, "speed_mps": trim.speed_mps}
    u0 = {"canard_rad": trim.canard_rad, "elevator_rad": trim.elevator_rad}
    rows = [STATE_NAMES.index(s) for s in states]
    lin = _Lin(sim, trim, settle_steps)
    t_start_s = sim.time_s
    n, m = len(states), len(inputs)
    A = np.zeros((n, n))
    B = np.zeros((n, m))
    with _Frozen(sim):
        sim.set_initial_conditions(ic, alpha_deg=trim.alpha_rad / _DEG)  # altitude, mass, gear of the trim
        lin.ev.settle_throttle(trim.throttle_norm)
        for j, s in enumerate(states):
            h = STEPS[s]
            xp, xm = dict(x0), dict(x0)
            xp[s] += h
            xm[s] -= h
            A[:, j] = ((lin.xdot(xp, u0) - lin.xdot(xm, u0)) / (2 * h))[rows]
        for j, name in enumerate(inputs):
            h = STEPS[name]
            if name == "throttle_norm":
                thr = trim.throttle_norm
                hp, hm = min(h, 1.0 - thr), min(h, thr)
                if hp + hm <= 0:
                    raise ValueError("throttle column: no room to perturb the trim throttle")
                lin.ev.settle_throttle(thr + hp)
                fp = lin.xdot(x0, u0)
                lin.ev.settle_throttle(thr - hm)
                fm = lin.xdot(x0, u0)
                lin.ev.settle_throttle(thr)
                B[:, j] = ((fp - fm) / (hp + hm))[rows]
            else:
                up, um = dict(u0), dict(u0)
                up[name] += h
                um[name] -= h
                B[:, j] = ((lin.xdot(x0, up) - lin.xdot(x0, um)) / (2 * h))[rows]
        # back to the trim
        if lin.ev.check:
            sim.write(P.AERO_CHECK_SURFACES_ONLY, 0.0)
        sim.write(P.EXT_CANARD_CMD_DEG, trim.canard_rad / _DEG)
        sim.write(P.EXT_ELEVATOR_CMD_DEG, trim.elevator_rad / _DEG)
        sim.set_initial_conditions(ic, alpha_deg=trim.alpha_rad / _DEG)
        if not lin.ev.check:
            for _ in range(120):
                sim.fdm.run()
    sim.set_initial_conditions(ic, alpha_deg=trim.alpha_rad / _DEG)
    sim.hold_trim(trim)
    sim.fdm.set_sim_time(t_start_s)  # the frozen evaluation steps do not count as flight time
    op = {k: v for k, v in trim.as_dict().items() if k != "ic"}
    op["ic"] = dict(vars(ic)) if hasattr(ic, "__dict__") else ic
    op["method"] = "central differences, frozen JSBSim state"
    if not actuators:
        return LinearModel(A, B, states, inputs, None, op)
    # actuators: x_act' = (u_cmd - x_act)/tau ; the airframe sees x_act
    taus = [SURFACE_TAU_S if i != "throttle_norm" else ENGINE_TAU_S for i in inputs]
    Aa = np.zeros((n + m, n + m))
    Aa[:n, :n] = A
    Aa[:n, n:] = B
    Ba = np.zeros((n + m, m))
    for j, tau in enumerate(taus):
        Aa[n + j, n + j] = -1.0 / tau
        Ba[n + j, j] = 1.0 / tau
    op["actuator_tau_s"] = dict(zip(inputs, taus))
    return LinearModel(Aa, Ba, states + tuple(ACTUATOR_STATE[i] for i in inputs), inputs, None, op)
