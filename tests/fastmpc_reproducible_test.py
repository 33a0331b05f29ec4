"""The Fast MPC gives the same floats whether its Numba kernels were compiled in the running process
or loaded from Numba's cache (a fresh install's first run compiles them; every later one loads them).

With LLVM's ``contract`` fast-math flag the two rounded differently (fused multiply-adds formed in
one and not the other), so the first approach flown on a cold cache was not the one every later run
reproduced. Slow: each side is a fresh interpreter, the first one compiling (about 15 CPU s)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# a five-state, two-input plant (the sensed MPC's size: α, q, θ and two lagged states), a 600-problem
# closed-loop sequence of γ steps with a disturbance; prints a hash of every solution
SCRIPT = r"""
import hashlib, json, sys
import numpy as np
from dlc.laws.fastmpc.problem import build_problem
from dlc.laws.fastmpc.solver import FastMPCSolver
from dlc.reference_model import BUILDUP_A3 as A3, BUILDUP_B3 as B3
from dlc.linear_model import LinearModel
A = np.zeros((5, 5)); B = np.zeros((5, 2))
A[:3, :3] = A3; B[:3] = B3
A[3, 3], A[4, 4] = -2.0, -5.0; A[3, 0], A[4, 1] = 0.7, -0.4; A[0, 3], A[1, 4] = 0.05, 0.3
B[3, 0], B[4, 1] = 1.5, 2.0
names = ("alpha_rad", "q_radps", "theta_rad", "s4", "s5")
dm = LinearModel(A, B, names, ("canard_rad", "elevator_rad")).discretize(1.0 / 60.0)
M = np.array([[0.0, 0.0, 1.0, 0.0, 0.0], [-1.0, 0.0, 1.0, 0.0, 0.0]])
pb = build_problem(dm.A, dm.B, np.diag([400.0, 100.0]), np.diag([3.0, 6.0]), 5, 1.0 / 60.0,
                   np.radians([-55.0, -30.0]), np.radians([25.0, 30.0]), np.radians([50.0, 50.0]), M=M)
s = FastMPCSolver(pb, kappa=1e-3, kmax=6, tol=1e-3)
s.reset()
x = np.zeros(5); u = np.zeros(2); h = hashlib.sha1()
for k in range(600):
    r = np.radians(3.0) * (1.0 if (k // 150) % 2 else -1.0)
    xr = np.array([0.0, 0.0, r, 0.0, 0.0]); w = np.array([1e-3 * np.sin(k / 7.0), 0.0, 0.0, 0.0, 0.0])
    s.solve(x, u, w, xr, np.zeros(2), shift=True)
    h.update(np.ascontiguousarray(s.Z).tobytes())
    u = np.clip(s.Z[0, :2], np.radians([-55.0, -30.0]), np.radians([25.0, 30.0]))
    x = dm.A @ x + dm.B @ u + w
print(json.dumps({"hash": h.hexdigest()}))
"""


def _run(cache: Path) -> str:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, cwd=ROOT, capture_output=True, text=True,
                         check=True, timeout=600)
    return json.loads(out.stdout.strip().splitlines()[-1])["hash"]


@pytest.mark.slow
def test_compiled_and_cached_kernels_give_the_same_solutions(tmp_path):
    cache = tmp_path / "numba"
    first = _run(cache)  # compiles in-process and writes the cache
    assert any(cache.rglob("*.nbi")), "the first run should have written Numba's cache"
    assert _run(cache) == first  # loads the cached kernels
