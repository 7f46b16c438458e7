"""env.step per second: armlab.gym.TrackingEnv beside a minimal Gymnasium environment on the
``mujoco`` package, for the same arm and the same action (joint torques inside the URDF's
effort limits), timed side by side in one process.

The MuJoCo environment loads the same URDF (visuals and collisions removed, as MuJoCo's URDF
import needs no meshes), steps at the same dt (1 ms), applies the action as generalized forces
(``qfrc_applied``, the arm has no actuators), and returns the same observation (q, qd, a sine
reference and its velocity) and reward (minus the squared tracking error). armlab's step is the
crate's loop: the rapier plant with the URDF's friction, the disturbance, saturation, the
measures and the tape.

    python python/benchmarks/env_steps.py --steps 5000 --repeats 3

A benchmark, not a test: it asserts nothing and its numbers depend on the machine.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, Dict, Optional, Tuple

import gymnasium
import mujoco
import numpy as np
from gymnasium import spaces

from armlab.gym import TrackingEnv

REPO = Path(__file__).resolve().parents[2]
ARMS = {2: REPO / "urdf" / "two_link.urdf", 7: REPO / "urdf" / "arms" / "panda.urdf"}
DT = 0.001


class MujocoTrackingEnv(gymnasium.Env):
    """The same task on MuJoCo: torque in, [q, qd, q_ref, qd_ref] out."""

    def __init__(self, urdf: Path, effort: np.ndarray, episode_s: float) -> None:
        robot = ET.parse(urdf).getroot()
        for link in robot.findall("link"):
            for tag in ("visual", "collision"):
                for e in link.findall(tag):
                    link.remove(e)
        self.model = mujoco.MjModel.from_xml_string(ET.tostring(robot, encoding="unicode"))
        self.model.opt.timestep = DT
        self.data = mujoco.MjData(self.model)
        n = self.model.nv
        self.action_space = spaces.Box(-effort, effort, dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(4 * n,), dtype=np.float64)
        self.steps = int(round(episode_s / DT))
        self.k = 0

    def _obs(self) -> np.ndarray:
        t = self.data.time
        q_ref = 0.3 * np.sin(2.0 * t) * np.ones(self.model.nv)
        qd_ref = 0.6 * np.cos(2.0 * t) * np.ones(self.model.nv)
        return np.concatenate([self.data.qpos, self.data.qvel, q_ref, qd_ref])

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        mujoco.mj_resetData(self.model, self.data)
        self.k = 0
        return self._obs(), {}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        self.data.qfrc_applied[:] = np.clip(action, self.action_space.low, self.action_space.high)
        mujoco.mj_step(self.model, self.data)
        self.k += 1
        obs = self._obs()
        n = self.model.nv
        reward = -float(np.sum((obs[:n] - obs[2 * n : 3 * n]) ** 2))
        return obs, reward, False, self.k >= self.steps, {}


def steps_per_second(env: gymnasium.Env, steps: int, repeats: int) -> float:
    """Median env.step rate over `repeats` episodes of `steps` random actions (drawn beforehand)."""
    rates = []
    actions = np.random.default_rng(0).uniform(env.action_space.low, env.action_space.high, size=(steps, env.action_space.shape[0])) * 0.05
    for r in range(repeats):
        env.reset(seed=r)
        start = time.perf_counter()
        for a in actions:
            env.step(a)
        rates.append(steps / (time.perf_counter() - start))
    return statistics.median(rates)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=5000)
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args()
    episode_s = a.steps * DT
    print(f"env.step per second, {a.steps} steps per episode at dt = {DT} s, median of {a.repeats} episodes; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    for joints, urdf in ARMS.items():
        armlab_env = TrackingEnv(urdf=urdf, episode_s=episode_s)
        mj_env = MujocoTrackingEnv(urdf, armlab_env.action_space.high, episode_s)
        assert mj_env.model.nv == joints == armlab_env.dof
        ours = steps_per_second(armlab_env, a.steps, a.repeats)
        theirs = steps_per_second(mj_env, a.steps, a.repeats)
        print(f"  {joints} joints ({urdf.relative_to(REPO)}): armlab TrackingEnv {ours:9.0f} steps/s   MuJoCo env {theirs:9.0f} steps/s   ({theirs / ours:.1f}x)")
        armlab_env.close()


if __name__ == "__main__":
    main()
