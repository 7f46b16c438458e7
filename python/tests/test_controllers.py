"""Controllers written in Python, in the crate's loop: a PD law tracks the paper's arm within a
stated bound, and the same law as a built-in controller gives the same tape bit for bit; an
object's reset() is called once; an exception stops the run with its traceback and leaves a
log that reads back; a bad return value and a KeyboardInterrupt do the same."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path
from typing import Any, List

import numpy as np
import pytest

import armlab
from conftest import PAPER_ARM

KP = np.array([200.0, 100.0])
KD = np.array([30.0, 15.0])


def test_a_python_pd_with_gravity_compensation_is_the_built_in_pid_with_ki_0() -> None:
    """The built-in PID (ki = 0, nominal: the URDF's rigid bodies) computes
    tau = G_n(q) - (kp e + ki int(e) + kd e'); the same law in Python, with G_n from
    armlab.Arm of the same URDF, must give the same tape, bit for bit."""
    arm = armlab.Arm(PAPER_ARM)

    def pd(t: float, q: np.ndarray, qd: np.ndarray, ref: Any) -> np.ndarray:
        return arm.gravity(q) - (KP * (q - ref.q) + KD * (qd - ref.qd))

    common = dict(urdf=PAPER_ARM, seed=5, duration=2.0, nominal="urdf")
    python = armlab.run(controller=pd, **common)
    builtin = armlab.run(controller="pid", pid_kp=list(KP), pid_ki=0.0, pid_kd=list(KD), **common)
    assert python.ok and builtin.ok
    assert python.controller == "python:pd"
    for name in ("q", "qd", "tau", "e"):
        assert np.array_equal(getattr(python, name), getattr(builtin, name)), name
    for key in ("ise", "settle_s", "tv_per_s", "max_abs_tau"):
        assert python.metrics[key] == builtin.metrics[key], key


def test_a_python_pd_tracks_the_paper_arm_within_the_stated_bound() -> None:
    """Requirement: with gravity compensation, kp = (200, 100) N m/rad, kd = (30, 15) N m s/rad,
    the paper's reference, its 1 N m disturbance and the URDF's friction, |q - q_d| < 0.05 rad on
    both joints after the first second of a 5 s run."""
    arm = armlab.Arm(PAPER_ARM)

    def pd(t: float, q: np.ndarray, qd: np.ndarray, ref: Any) -> np.ndarray:
        return arm.gravity(q) - (KP * (q - ref.q) + KD * (qd - ref.qd))

    r = armlab.run(urdf=PAPER_ARM, controller=pd, seed=1, duration=5.0)
    assert r.ok
    late = r.t >= 1.0
    worst = np.abs(r.q - r.q_ref)[late].max(axis=0)
    assert np.all(worst < 0.05), worst


class Counting:
    """An object controller: reset() once, then one call per step."""

    def __init__(self) -> None:
        self.resets = 0
        self.calls = 0
        self.times: List[float] = []

    def reset(self) -> None:
        self.resets += 1
        self.calls = 0

    def __call__(self, t: float, q: np.ndarray, qd: np.ndarray, ref: Any) -> List[float]:
        self.calls += 1
        self.times.append(t)
        return [0.0, 0.0]


def test_an_object_with_reset_is_reset_once_and_called_every_step() -> None:
    c = Counting()
    c.calls = 99
    r = armlab.run(urdf=PAPER_ARM, controller=c, duration=0.1)
    assert r.ok and r.controller == "python:Counting"
    assert c.resets == 1
    assert c.calls == 100 == r.steps
    assert c.times[:3] == [0.0, 0.001, 0.002]
    assert np.array_equal(r.tau, np.zeros((100, 2))), "zero torque commanded, zero applied"


def test_the_arrays_the_controller_sees_are_read_only_and_the_measured_state() -> None:
    seen: List[np.ndarray] = []

    def check(t: float, q: np.ndarray, qd: np.ndarray, ref: Any) -> np.ndarray:
        assert q.dtype == np.float64 and not q.flags.writeable and not ref.q.flags.writeable
        with pytest.raises(ValueError):
            q[0] = 1.0
        seen.append(np.concatenate([q, qd, ref.q, ref.qd]))
        return -50.0 * (q - ref.q)

    r = armlab.run(urdf=PAPER_ARM, controller=check, duration=0.05)
    assert r.ok
    seen_arr = np.array(seen)
    assert np.array_equal(seen_arr[:, :2], r.q) and np.array_equal(seen_arr[:, 4:6], r.q_ref)




def test_an_exception_stops_the_run_with_its_traceback_and_the_log_reads_back(tmp_path: Path) -> None:
    log = tmp_path / "raised.mcap"

    def raises_at_50ms(t: float, q: np.ndarray, qd: np.ndarray, ref: Any) -> np.ndarray:
        if t >= 0.05:
            raise ZeroDivisionError("the controller divided by zero")
        return np.zeros(2)

    with pytest.raises(armlab.ControllerError) as info:
        armlab.run(urdf=PAPER_ARM, controller=raises_at_50ms, duration=1.0, log=log, log_every=1)
    e = info.value
    text = str(e)
    assert "Traceback (most recent call last)" in text
    assert "raises_at_50ms" in text and "ZeroDivisionError: the controller divided by zero" in text
    assert "step 50" in text
    assert isinstance(e.__cause__, ZeroDivisionError)
    assert isinstance(e.result, armlab.RunResult)
    assert e.result.status == "failed" and e.result.steps == 50
    back = armlab.read_log(log)
    assert back.t.shape == (50,) and back.t[-1] == 0.049
    assert np.array_equal(back.q, e.result.q)


def test_a_return_value_of_the_wrong_shape_stops_the_run() -> None:
    with pytest.raises(armlab.ControllerError, match="returned 3 values for an arm of 2 joints"):
        armlab.run(urdf=PAPER_ARM, controller=lambda t, q, qd, r: [1.0, 2.0, 3.0], duration=0.1)
    with pytest.raises(armlab.ControllerError, match="not one number per joint"):
        armlab.run(urdf=PAPER_ARM, controller=lambda t, q, qd, r: None, duration=0.1)


def test_an_exception_in_reset_stops_the_run_before_its_first_step() -> None:
    class BadReset(Counting):
        def reset(self) -> None:
            raise RuntimeError("no reset today")

    with pytest.raises(armlab.ControllerError, match="no reset today") as info:
        armlab.run(urdf=PAPER_ARM, controller=BadReset(), duration=0.1)
    assert info.value.result.steps == 0


def test_a_keyboard_interrupt_in_the_controller_is_raised_and_the_log_reads_back(tmp_path: Path) -> None:
    log = tmp_path / "interrupted.mcap"

    def interrupted(t: float, q: np.ndarray, qd: np.ndarray, ref: Any) -> np.ndarray:
        if t >= 0.02:
            raise KeyboardInterrupt
        return np.zeros(2)

    with pytest.raises(KeyboardInterrupt):
        armlab.run(urdf=PAPER_ARM, controller=interrupted, duration=1.0, log=log, log_every=1)
    assert armlab.read_log(log).t.shape == (20,)


def test_ctrl_c_stops_a_long_built_in_run_and_its_log_reads_back(tmp_path: Path) -> None:
    """SIGINT once the run's log exists (the run has started): the run stops, the log is
    finalized with what it has, KeyboardInterrupt is raised."""
    log = tmp_path / "long.mcap"

    def interrupt_once_started() -> None:
        while not log.exists():
            time.sleep(0.01)
        os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=interrupt_once_started, daemon=True).start()
    with pytest.raises(KeyboardInterrupt):
        armlab.run(urdf=PAPER_ARM, controller="smc", duration=120.0, log=log)
    back = armlab.read_log(log)
    assert 0 < back.t.shape[0] < 120 * 50
    # The crate's interruption flag is cleared: the next run completes.
    assert armlab.run(urdf=PAPER_ARM, duration=0.01).ok
