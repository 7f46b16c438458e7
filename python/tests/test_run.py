"""`armlab.run`: the tape's shapes and dtypes, determinism, the same measures as the command
line bit for bit, scenarios as TOML or dict, and `read_log` giving the run's tape back."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import armlab
from conftest import PAPER_ARM, THREE_LINK

# The arrays a log holds; a run's tape has these and `e_measured`.
ARRAYS = ("q", "qd", "q_ref", "qd_ref", "tau", "e")
RUN_ARRAYS = (*ARRAYS, "e_measured")


def test_the_tape_is_float64_arrays_of_steps_by_joints() -> None:
    r = armlab.run(urdf=THREE_LINK, controller="smc", seed=1, duration=0.25)
    assert r.ok and r.status == "ok" and r.failure is None
    assert r.joint_names == ["joint1", "joint2", "joint3"]
    assert r.t.shape == (250,) and r.t.dtype == np.float64
    # t = step * dt, written out by hand.
    assert np.array_equal(r.t, np.arange(250) * 0.001)
    for name in RUN_ARRAYS:
        a = getattr(r, name)
        assert a.shape == (250, 3), name
        assert a.dtype == np.float64, name
        assert a.flags["C_CONTIGUOUS"], name
    assert np.array_equal(r.e, r.q - r.q_ref), "e = q - q_ref"
    assert np.array_equal(r.e_measured, r.e), "without measurement noise the controller sees e"
    assert len(r.metrics["ise"]) == 3
    assert r.scenario["preset"] == "urdf" and r.scenario["duration"] == 0.25
    # ISE = sum over steps of e^2 dt (CONTROL.md's rectangle rule), from the tape by numpy.
    ise = ((r.q - r.q_ref) ** 2).sum(axis=0) * 0.001
    np.testing.assert_allclose(r.metrics["ise"], ise, rtol=1e-12)


def test_the_same_seed_gives_the_same_bits_and_another_seed_other_noise() -> None:
    a = armlab.run(urdf=PAPER_ARM, seed=3, duration=0.3)
    b = armlab.run(urdf=PAPER_ARM, seed=3, duration=0.3)
    c = armlab.run(urdf=PAPER_ARM, seed=4, duration=0.3)
    for name in RUN_ARRAYS:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.metrics == b.metrics
    assert not np.array_equal(a.q, c.q), "the disturbance is drawn from the seed"


def test_under_measurement_noise_e_is_the_true_error_and_e_measured_the_controllers() -> None:
    r = armlab.run(urdf=PAPER_ARM, controller="smc", seed=2, duration=0.5, meas_noise_q=0.01)
    assert np.array_equal(r.e, r.q - r.q_ref), "e is the true error, q - q_ref"
    noise = r.e_measured - r.e
    # The noise is white with sigma 0.01 rad on q: its sample standard deviation over
    # 500 steps x 2 joints is within 10% of it (chi-square, 1000 samples: +-4.5% at 3 sigma).
    assert abs(noise.std() / 0.01 - 1.0) < 0.1, noise.std()
    assert abs(noise.mean()) < 0.01 * 4 / np.sqrt(noise.size), noise.mean()


def cli_metrics(cli: Path, tmp_path: Path, *args: str) -> dict:
    out = tmp_path / "cli-metrics.json"
    subprocess.run([str(cli), "run", *args, "--metrics", str(out), "--no-log", "--force"], check=True, capture_output=True, cwd=tmp_path)
    return json.loads(out.read_text())


def test_the_measures_equal_the_command_lines_bit_for_bit(cli: Path, tmp_path: Path) -> None:
    want = cli_metrics(cli, tmp_path, "--urdf", str(PAPER_ARM), "--controller", "smc", "--seed", "2", "--duration", "1", "--beta", "4,6", "--meas-noise-q", "0.001")
    r = armlab.run(urdf=PAPER_ARM, controller="smc", seed=2, duration=1.0, beta=[4.0, 6.0], meas_noise_q=0.001)
    assert r.metrics, "the run has measures"
    for key, value in r.metrics.items():
        assert want[key] == value, key
    assert want["scenario"] == r.scenario


def test_a_toml_scenario_and_the_same_dict_give_the_command_lines_measures(cli: Path, tmp_path: Path) -> None:
    toml = tmp_path / "s.toml"
    toml.write_text(f'urdf = "{THREE_LINK}"\nduration = 0.5\nseed = 5\ncontroller = "ctc"\n[reference]\namplitude = [0.2, 0.1, 0.3]\n')
    want = cli_metrics(cli, tmp_path, "--scenario", str(toml))
    from_toml = armlab.run(scenario=toml)
    from_dict = armlab.run(scenario={"urdf": str(THREE_LINK), "duration": 0.5, "seed": 5, "controller": "ctc", "reference": {"amplitude": [0.2, 0.1, 0.3]}})
    for key in from_toml.metrics:
        assert from_toml.metrics[key] == want[key] == from_dict.metrics[key], key
    assert from_toml.scenario["reference"]["amplitude"] == [0.2, 0.1, 0.3]


def test_read_log_gives_the_runs_tape_back(tmp_path: Path) -> None:
    log = tmp_path / "run.mcap"
    r = armlab.run(urdf=THREE_LINK, controller="stsmc", seed=7, duration=0.2, log=log, log_every=1)
    back = armlab.read_log(log)
    assert back.joint_names == r.joint_names
    assert back.controller == "stsmc"
    assert back.scenario == r.scenario
    assert np.array_equal(back.t, r.t)
    for name in ARRAYS:
        assert np.array_equal(getattr(back, name), getattr(r, name)), name


def test_read_log_of_a_sampled_log_holds_every_20th_row(tmp_path: Path) -> None:
    log = tmp_path / "sampled.mcap"
    r = armlab.run(urdf=PAPER_ARM, duration=0.2, log=log)
    back = armlab.read_log(log)
    assert back.q.shape == (10, 2)
    assert np.array_equal(back.q, r.q[::20])
    assert np.array_equal(back.t, r.t[::20])


@pytest.mark.parametrize("controller", ["pid", "ctc"])
def test_the_controller_option_selects_the_built_in(controller: str) -> None:
    r = armlab.run(urdf=PAPER_ARM, controller=controller, duration=0.05)
    assert r.controller == controller and r.scenario["controller"] == controller
