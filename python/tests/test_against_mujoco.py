"""armlab's plant against MuJoCo's (python/tools/against_mujoco.py; docs/plant.md, "Checking
your arm against MuJoCo"): the same URDF under the same SMC law.

- The tool's Python SMC reproduces armlab's built-in SMC on armlab's plant (the tool refuses
  to compare otherwise): the law both plants are driven by is armlab's.
- A joint that dry friction holds (two_link_high_friction's joint 2: 5 N m, more than SMC
  commands it) never leaves its start, so its ISE has a closed form, a^2 (T/2 - sin(2 w T) /
  (4 w)) with a = 0.5 rad, w = 0.5 rad/s, T = 4 s: 0.594600. armlab's (hard Coulomb) meets
  it; MuJoCo with its friction constraint made stiff meets armlab's to 0.3%; default MuJoCo's
  soft friction lets the joint creep (measured 11% less ISE).
- On a frictionless arm the plants' gap is time-step error: UR5 over 2 s, the worst joint's
  |ratio - 1| is 4.1% at dt = 1e-3 and 0.41% at 1e-4 (measured).
"""

from __future__ import annotations

import importlib.util
import math

import numpy as np

from conftest import REPO

spec = importlib.util.spec_from_file_location("against_mujoco", REPO / "python" / "tools" / "against_mujoco.py")
tool = importlib.util.module_from_spec(spec)
spec.loader.exec_module(tool)


def test_a_friction_held_joint_meets_its_closed_form_and_stiff_mujoco() -> None:
    r = tool.compare(REPO / "urdf" / "two_link_high_friction.urdf", duration=4.0, frictions=("default", "stiff"))
    assert r["deviation"] < 1e-6
    exact = 0.25 * (4.0 / 2 - math.sin(4.0) / 2)
    held = r["armlab"][1]
    assert abs(held / exact - 1) < 5e-4, (held, exact)
    stiff, soft = r["mujoco"]["stiff"][1], r["mujoco"]["default"][1]
    assert abs(held / stiff - 1) < 3e-3, (held, stiff)
    assert held / soft > 1.08, (held, soft)


def test_the_frictionless_gap_is_time_step_error() -> None:
    worst = {}
    for dt in (1e-3, 1e-4):
        r = tool.compare(REPO / "urdf" / "arms" / "ur5.urdf", duration=2.0, dt=dt)
        worst[dt] = float(np.abs(r["armlab"] / r["mujoco"]["default"] - 1).max())
    assert 0.03 < worst[1e-3] < 0.05, worst
    assert worst[1e-4] < 0.15 * worst[1e-3], worst
