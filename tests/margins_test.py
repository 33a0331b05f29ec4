"""Margins of the LQ law on the linear model with actuators (no JSBSim)."""

import json
import math

import control
import numpy as np
import pytest

from dlc.analysis import margins as M
from dlc.laws.lq import LQConfig, design_lq
from dlc.linear_model import LinearModel

A = [[-0.8378, 0.9704], [3.5242, -0.8461]]
B = [[-0.0191, -0.3236], [3.3765, -6.9129]]
MODEL = LinearModel(A, B, ("alpha_rad", "q_radps"), ("canard_rad", "elevator_rad"))
OMEGA = np.logspace(-2, 2.5, 400)


def test_mu_bound_properties():
    rng = np.random.default_rng(3)
    for _ in range(20):
        Mx = rng.normal(size=(2, 2)) + 1j * rng.normal(size=(2, 2))
        mu = M._mu_two_blocks(Mx)
        assert max(abs(np.linalg.eigvals(Mx))) <= mu + 1e-9 <= np.linalg.norm(Mx, 2) + 2e-9
    # diagonal: mu = the largest diagonal magnitude
    assert M._mu_two_blocks(np.diag([0.3 + 0.4j, 2.0])) == pytest.approx(2.0, rel=1e-6)


def test_disk_margin_of_decoupled_loops_equals_worst_siso():
    """Two decoupled SISO loops: the multiloop disk margin is the worse of the
    two SISO disk margins from python-control."""
    s = control.tf("s")
    l1 = control.ss(2.0 / (s * (0.5 * s + 1)))
    l2 = control.ss(5.0 / (s * (0.1 * s + 1) * (0.2 * s + 1)))
    Lu = control.append(l1, l2)
    mm = M.multiloop_disk_margin(Lu, OMEGA)
    a1 = control.disk_margins(l1, OMEGA)[0]
    a2 = control.disk_margins(l2, OMEGA)[0]
    assert mm["alpha"] == pytest.approx(min(a1, a2), rel=1e-4)
    # eq. 3.5-3.6 with d = alpha / 2
    d = mm["alpha"] / 2
    assert mm["gain_margin_db"] == pytest.approx(20 * math.log10((1 + d) / (1 - d)))
    assert mm["phase_margin_deg"] == pytest.approx(math.degrees(2 * math.atan(d)))


def test_thesis_formula_example():
    gm, pm = M._disk_from_alpha(2 * 0.299)
    assert gm == pytest.approx(5.35, abs=0.02) and pm == pytest.approx(33.26, abs=0.1)


def test_lq_default_margins_meet_goal():
    d = design_lq(MODEL)
    r = M.margins(d, omega=OMEGA)
    assert r.closed_loop_stable
    assert r.disk_gain_margin_db >= M.GOAL_DISK_GAIN_MARGIN_DB
    assert r.disk_phase_margin_deg >= M.GOAL_DISK_PHASE_MARGIN_DEG
    # loop at a time is never worse than all loops at once
    for ch in M.CHANNELS:
        assert r.channels[ch]["disk_gain_margin_db"] >= r.disk_gain_margin_db - 1e-6
        assert r.channels[ch]["phase_margin_deg"] > 0
    js = json.loads(json.dumps(r.to_dict()))
    assert {"disk_gain_margin_db", "disk_phase_margin_deg", "loop_at_a_time"} <= set(js)


def test_margins_shrink_with_slower_actuators():
    d = design_lq(MODEL)
    fast = M.margins(d, omega=OMEGA, actuator_tau_s=0.02)
    slow = M.margins(d, omega=OMEGA, actuator_tau_s=0.15)
    assert slow.disk_gain_margin_db < fast.disk_gain_margin_db


def test_loop_closed_matches_lqr_poles_without_actuators():
    """With a very fast actuator the closed loop has the LQR poles (plus fast actuator poles)."""
    d = design_lq(MODEL)
    Lu = M.loop_at_input(d, actuator_tau_s=1e-4)
    cl = control.feedback(Lu, control.ss([], [], [], np.eye(2)))
    p = cl.poles()
    slow = np.sort_complex(p[np.abs(p) < 1000])
    assert np.allclose(slow, np.sort_complex(d.closed_loop_poles), atol=0.05)


def test_nyquist_plots(tmp_path):
    d = design_lq(MODEL)
    paths = M.nyquist_plots(d, tmp_path, omega=OMEGA)
    assert len(paths) == 2 and all((tmp_path / p.split("/")[-1]).stat().st_size > 1000 for p in paths)
