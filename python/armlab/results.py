"""What a run returns and what a log holds, as typed dataclasses over the binding's dicts."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Optional

import numpy as np

@dataclass(frozen=True)
class Tape:
    """A run's arrays: one row per step (or logged sample), one column per joint, root to tip,
    in ``joint_names``' order: ``q``, ``qd`` (true state, rad and rad/s), ``q_ref``, ``qd_ref``
    (the reference), ``tau`` (the applied torque after saturation, without the disturbance,
    N m) and ``e`` (the tracking error ``q - q_ref``). ``t`` is each row's time (s)."""

    joint_names: List[str]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    tau: np.ndarray
    e: np.ndarray

    @property
    def steps(self) -> int:
        """The rows."""
        return int(self.t.shape[0])


@dataclass(frozen=True)
class RunResult(Tape):
    """One run: its measures, its resolved scenario and its tape (every step). ``e`` is the true
    error ``q - q_ref``; ``e_measured`` is the error the controller saw, ``q_measured - q_ref``,
    with its measurement noise if the scenario has any (docs/cli.md, "True and measured
    signals")."""

    e_measured: np.ndarray
    """The controller's error, ``q_measured - q_ref`` (steps, joints); equal to ``e`` without
    measurement noise."""
    metrics: Dict[str, Any]
    """The measures (``ise``, ``settle_s``, ``tv_per_s``, ...; one value per joint each). For a
    run that stopped early they cover the steps it ran."""
    scenario: Dict[str, Any]
    """The resolved scenario: every default filled in (rerunning it gives the same numbers)."""
    report: Dict[str, Any]
    """The run's report, as ``armlab run --metrics FILE`` writes it."""
    ok: bool
    status: str
    """``"ok"``, or why the run stopped early: ``"diverged"``, ``"interrupted"``, ``"failed"``."""
    failure: Optional[str]
    controller: str

    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> "RunResult":
        """The result of the binding's dict."""
        return cls(**d)


@dataclass(frozen=True)
class LogData(Tape):
    """A run's MCAP log read back: the samples it holds (one every ``scenario["log_every"]``
    steps). ``e`` is the true error ``q - q_ref``, as in the run's tape."""

    controller: str
    scenario: Dict[str, Any]
