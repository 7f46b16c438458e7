"""armlab.gym.TrackingEnv: Gymnasium's checker passes; the same seed gives the same episode and
another seed another; a SyncVectorEnv of 4 steps; truncated at the episode's end, terminated on
divergence; the action space is the URDF's effort limits; the reward is the documented one,
checked against the episode's tape; an episode's log reads back as its tape."""

from __future__ import annotations

from pathlib import Path

import gymnasium
import numpy as np
from gymnasium.utils.env_checker import check_env

import armlab
from armlab.gym import TrackingEnv
from conftest import PAPER_ARM, THREE_LINK


def test_check_env_passes() -> None:
    check_env(TrackingEnv(urdf=PAPER_ARM, episode_s=0.05), skip_render_check=True)


def test_the_spaces_are_the_urdfs() -> None:
    env = TrackingEnv(urdf=THREE_LINK, episode_s=0.01)
    # three_link.urdf: <limit effort="..."> of its joints, read by hand from the file.
    text = THREE_LINK.read_text()
    efforts = [float(part.split('"')[1]) for part in text.split("effort=")[1:]]
    assert np.array_equal(env.action_space.high, efforts) and np.array_equal(env.action_space.low, -np.array(efforts))
    assert env.observation_space.shape == (12,)
    assert env.action_space.dtype == np.float64 == env.observation_space.dtype


def episode(env: TrackingEnv, seed: int, steps: int) -> np.ndarray:
    obs, _ = env.reset(seed=seed)
    actions = np.random.default_rng(0).uniform(-20, 20, size=(steps, env.dof))
    rows = [obs]
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        rows.append(np.append(obs, reward))
    return np.concatenate(rows)


def test_the_same_seed_gives_the_same_episode_and_another_seed_another() -> None:
    a = episode(TrackingEnv(urdf=PAPER_ARM, episode_s=1.0), 7, 200)
    b = episode(TrackingEnv(urdf=PAPER_ARM, episode_s=1.0), 7, 200)
    c = episode(TrackingEnv(urdf=PAPER_ARM, episode_s=1.0), 8, 200)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c), "the seed draws the disturbance"


def test_a_sync_vector_env_of_4_steps() -> None:
    envs = gymnasium.vector.SyncVectorEnv([lambda: TrackingEnv(urdf=PAPER_ARM, episode_s=0.02) for _ in range(4)])
    obs, _ = envs.reset(seed=3)
    assert obs.shape == (4, 8)
    for _ in range(30):
        obs, reward, terminated, truncated, _ = envs.step(envs.action_space.sample())
        assert obs.shape == (4, 8) and reward.shape == (4,)
    envs.close()


def test_truncated_at_the_end_and_the_reward_is_minus_the_squared_error_of_the_tape() -> None:
    env = TrackingEnv(urdf=PAPER_ARM, episode_s=0.01)
    obs, info = env.reset(seed=1)
    rewards = []
    for k in range(10):
        obs, reward, terminated, truncated, info = env.step(np.array([5.0, -3.0]))
        rewards.append(reward)
        assert not terminated
        assert truncated == (k == 9), k
    r = info["result"]
    assert isinstance(r, armlab.RunResult) and r.steps == 10 and r.ok
    # Step k's reward is the error of the state after it: the tape's row k + 1 (the last
    # step's is the final observation, after the tape's last row).
    from_tape = -((r.q[1:] - r.q_ref[1:]) ** 2).sum(axis=1)
    assert np.array_equal(np.array(rewards[:-1]), from_tape)
    assert rewards[-1] == -float(((obs[:2] - obs[4:6]) ** 2).sum())
    assert np.array_equal(r.tau, np.tile([5.0, -3.0], (10, 1)))


def test_terminated_on_divergence() -> None:
    env = TrackingEnv(urdf=PAPER_ARM, episode_s=1.0, scenario={"max_velocity": 5.0})
    env.reset(seed=0)
    for k in range(1000):
        obs, reward, terminated, truncated, info = env.step(env.action_space.high)
        if terminated:
            break
    assert terminated and not truncated
    assert info["result"].status == "diverged"
    assert 0 < k < 999
    assert env.observation_space.contains(obs)


def test_each_episode_writes_a_log_that_reads_back_as_its_tape(tmp_path: Path) -> None:
    env = TrackingEnv(urdf=PAPER_ARM, episode_s=0.02, log_dir=tmp_path, log_every=1)
    for _ in range(2):
        env.reset(seed=4)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(env.action_space.sample())
            done = terminated or truncated
    back = armlab.read_log(tmp_path / "episode-00001.mcap")
    assert np.array_equal(back.q, info["result"].q)
    assert np.array_equal(back.tau, info["result"].tau)
    assert (tmp_path / "episode-00000.mcap").is_file()


def test_a_reset_mid_episode_finalizes_its_log(tmp_path: Path) -> None:
    env = TrackingEnv(urdf=PAPER_ARM, episode_s=1.0, log_dir=tmp_path, log_every=1)
    env.reset(seed=1)
    for _ in range(5):
        env.step(np.zeros(2))
    env.reset(seed=2)
    assert armlab.read_log(tmp_path / "episode-00000.mcap").t.shape == (5,)
    env.close()
