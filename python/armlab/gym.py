"""A Gymnasium environment on armlab's loop: the agent commands the joint torques of any arm,
the plant is the crate's true plant (rapier, with the URDF's friction, the scenario's
disturbance, saturation at the URDF's effort limits), and each episode can write the same MCAP
log as a run.

Needs ``gymnasium`` (``pip install armlab[gym]``).
"""

from __future__ import annotations

import os
from typing import Any, Dict, Mapping, Optional, Tuple, Union

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _armlab
from .errors import Error, ParameterError
from .results import RunResult

PathLike = Union[str, "os.PathLike[str]"]


class TrackingEnv(gymnasium.Env):
    """Track the scenario's reference with joint torques.

    - **Observation** (float64, shape ``(4 n,)`` for ``n`` joints): ``[q, qd, q_ref, qd_ref]``,
      the measured joint positions (rad or m) and velocities (rad/s or m/s) after the step, and
      the reference and its velocity at the same instant. The space is unbounded, as
      Gymnasium's MuJoCo environments' are. An observation that is not finite (the arm
      diverged, which terminates the episode) is replaced by the last finite one.
    - **Action** (float64, shape ``(n,)``): the joint torques (N m, or N for a prismatic
      joint), a ``Box`` from ``-effort`` to ``effort``, the URDF's effort limits. The loop
      saturates at the same limits, then adds the scenario's disturbance.
    - **Reward** of a step: ``-sum_i (q_i - q_ref_i)**2`` (rad^2), the squared Euclidean norm of
      the tracking error of the observation the step returns (its state after the step against
      the reference at that instant); no scaling, no other term.
    - **terminated** is True when the run diverged (a non-finite state, or a joint speed beyond
      the scenario's ``max_velocity``, 100 rad/s by default); **truncated** is True at the
      episode's end, after ``episode_s / dt`` steps. ``info`` holds ``t`` (s), and on the last
      step ``result``, the episode's :class:`armlab.RunResult` (its measures and tape).
    - **Seeding**: ``reset(seed=k)`` seeds the environment's generator, from which each episode
      draws its run's seed (the disturbance and measurement-noise streams); the same seed
      gives the same episode, bit for bit.
    - **Logs**: with ``log_dir``, episode ``k`` (from 0) writes ``log_dir/episode-{k:05d}.mcap``,
      a run's log that opens in Foxglove; ``reset(options={"log": path})`` names one episode's.

    ``urdf``, ``dt`` (s) and ``episode_s`` (s) set the arm and the clock; ``scenario`` (a TOML
    path or a dict) and ``options`` (``armlab.run``'s keyword options) the rest.
    """

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        urdf: Optional[PathLike] = "urdf/two_link.urdf",
        dt: Optional[float] = None,
        episode_s: float = 5.0,
        scenario: Union[PathLike, Mapping[str, Any], None] = None,
        log_dir: Optional[PathLike] = None,
        render_mode: Optional[str] = None,
        **options: Any,
    ) -> None:
        if render_mode is not None:
            raise ParameterError(f"invalid parameter `render_mode` = {render_mode!r}: TrackingEnv does not render (open its logs in Foxglove)")
        self._options: Dict[str, Any] = dict(options, urdf=urdf, dt=dt, duration=episode_s)
        self._scenario = scenario
        self._log_dir = None if log_dir is None else os.fspath(log_dir)
        # One step of a probe episode resolves the scenario for the arm (its dof, limits, dt).
        probe, first = _armlab.Episode.start(scenario=scenario, **self._options)
        resolved = probe.stop()
        self.scenario: Dict[str, Any] = resolved["scenario"]
        n = len(first[1])
        self.joint_names = list(resolved["joint_names"])
        locks = {name: value for name, value in self.scenario.get("locks", [])}
        arm = _armlab.Arm(self.scenario["urdf"], tip=self.scenario.get("tip"), lock=locks or None)
        effort = np.asarray(arm.effort_limits, dtype=np.float64)
        if not np.all(np.isfinite(effort)):
            j = self.joint_names[int(np.argmin(np.isfinite(effort)))]
            raise ParameterError(f"{self.scenario['urdf']}: joint '{j}' has no effort limit: the action space needs one (give the URDF's <limit effort=...>)")
        self.dof: int = n
        self.dt: float = float(self.scenario["dt"])
        self.action_space = spaces.Box(low=-effort, high=effort, dtype=np.float64)
        self.observation_space = spaces.Box(low=-np.inf, high=np.inf, shape=(4 * n,), dtype=np.float64)
        self._episode: Optional[Any] = None
        self._obs = np.zeros(4 * n)
        self._count = 0

    def _observe(self, o: Tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
        obs = np.concatenate(o[1:])
        if np.all(np.isfinite(obs)):
            self._obs = obs
        return self._obs.copy()

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Starts an episode (ending the one in progress, whose log is finalized)."""
        super().reset(seed=seed)
        self._stop()
        log = (options or {}).get("log")
        if log is None and self._log_dir is not None:
            os.makedirs(self._log_dir, exist_ok=True)
            log = os.path.join(self._log_dir, f"episode-{self._count:05d}.mcap")
        run_seed = int(self.np_random.integers(0, 2**63 - 1))
        opts = dict(self._options, seed=run_seed)
        self._episode, first = _armlab.Episode.start(scenario=self._scenario, log=log, **opts)
        self._count += 1
        self._obs = np.concatenate(first[1:])
        return self._obs.copy(), {"t": first[0], "seed": run_seed}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Applies ``action`` (N m per joint) for one step of ``dt``."""
        if self._episode is None:
            raise ParameterError("invalid parameter `episode`: call reset() before step(), and after an episode ends")
        tau = np.asarray(action, dtype=np.float64).reshape(-1)
        o, ended = self._episode.step(tau.tolist())
        obs = self._observe(o)
        n = self.dof
        reward = -float(np.sum((obs[:n] - obs[2 * n : 3 * n]) ** 2))
        info: Dict[str, Any] = {"t": o[0]}
        terminated = truncated = False
        if ended is not None:
            self._episode = None
            result = RunResult.from_dict(ended)
            info["result"] = result
            if result.status == "diverged":
                terminated = True
            elif result.ok:
                truncated = True
            else:
                raise Error(f"the episode's run stopped: {result.failure}")
        return obs, reward, terminated, truncated, info

    def _stop(self) -> None:
        if self._episode is not None:
            self._episode.stop()
            self._episode = None

    def close(self) -> None:
        """Ends the episode in progress (its log is finalized)."""
        self._stop()
        super().close()
