"""armlab's plant against MuJoCo's (python/tools/against_mujoco.py; docs/plant.md, "Checking
your arm against MuJoCo"): the same URDF under the same SMC law.

- The tool's Python SMC reproduces armlab's built-in SMC on armlab's plant (the tool refuses
  to compare otherwise), and rebuilds armlab's reference to 1e-12: both plants are driven by
  armlab's law along armlab's reference.
- A joint that dry friction holds (two_link_high_friction's joint 2: 1.5 N m, more than SMC
  commands it) stays at its start (measured: 2.1e-9 rad in 4 s), so its ISE is the sum
  dt sum_k (a sin(w k dt))^2 over the tape's steps (a = 0.5 rad, w = 0.5 rad/s; the integral's
  closed form, a^2 (T/2 - sin(2 w T) / (4 w)) = 0.594600 for T = 4 s, differs from the sum by
  1.7e-4 of it). MuJoCo with its friction constraint made stiff holds it too (3.3e-6 rad; ISE
  ratio 1.000014); default MuJoCo's soft friction lets it creep (0.032 rad; ratio 1.1257).
- On a frictionless arm the plants' gap is time-step error: on the UR5 over 2 s the largest
  position gap is 2.54e-4 rad at dt = 1e-3 and 2.57e-5 at 1e-4 (measured).
"""

from __future__ import annotations

import importlib.util
import math

import numpy as np

from conftest import REPO

spec = importlib.util.spec_from_file_location("against_mujoco", REPO / "python" / "tools" / "against_mujoco.py")
tool = importlib.util.module_from_spec(spec)
spec.loader.exec_module(tool)


def test_a_friction_held_joint_stays_put_on_armlab_and_on_stiff_mujoco() -> None:
    r = tool.compare(REPO / "urdf" / "two_link_high_friction.urdf", duration=4.0, frictions=("default", "stiff"))
    assert r["deviation"] < 1e-6
    travel = float(np.abs(r["q"][:, 1] - r["q"][0, 1]).max())
    assert travel < 1e-8, travel
    dt, a, w = 1e-3, 0.5, 0.5
    exact = dt * sum((a * math.sin(w * k * dt)) ** 2 for k in range(r["steps"]))
    held = r["armlab"][1]
    assert abs(held / exact - 1) < 1e-7, (held, exact)
    stiff, soft = r["mujoco"]["stiff"][1], r["mujoco"]["default"][1]
    assert abs(held / stiff - 1) < 1e-4 and r["gap"]["stiff"][1] < 1e-5, (held, stiff, r["gap"]["stiff"])
    assert held / soft > 1.1 and r["gap"]["default"][1] > 0.02, (held, soft, r["gap"]["default"])


def test_the_frictionless_gap_is_time_step_error() -> None:
    gap = {}
    for dt in (1e-3, 1e-4):
        r = tool.compare(REPO / "urdf" / "arms" / "ur5.urdf", duration=2.0, dt=dt)
        gap[dt] = float(r["gap"]["default"].max())
    assert gap[1e-3] < 3e-4, gap
    assert gap[1e-4] < 0.15 * gap[1e-3], gap
