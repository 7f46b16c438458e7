"""What a run returns and what a log holds, as typed dataclasses over the binding's dicts."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Optional

import numpy as np

#: The tape's arrays, each of shape (steps, joints) and dtype float64 (``t`` is (steps,)).
TAPE_ARRAYS = ("q", "qd", "q_ref", "qd_ref", "tau", "e")


@dataclass(frozen=True)
class RunResult:
    """One run: its measures, its resolved scenario and its tape.

    Each tape array has one row per step and one column per joint, root to tip, in
    ``joint_names``' order: ``q``, ``qd`` (true state, rad and rad/s), ``q_ref``, ``qd_ref``
    (the reference), ``tau`` (the applied torque after saturation, without the disturbance,
    N m) and ``e`` (the tracking error ``q - q_ref`` the controller saw). ``t`` is each
    step's time (s).
    """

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
    joint_names: List[str]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    tau: np.ndarray
    e: np.ndarray

    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> "RunResult":
        """The result of the binding's dict."""
        return cls(**d)

    @property
    def steps(self) -> int:
        """The steps run."""
        return int(self.t.shape[0])


@dataclass(frozen=True)
class LogData:
    """A run's MCAP log read back: the samples it holds (one every ``scenario["log_every"]``
    steps), in the same arrays as :class:`RunResult`. ``e`` is the true error ``q - q_ref``
    (the run's ``e`` when the scenario has no measurement noise)."""

    controller: str
    joint_names: List[str]
    scenario: Dict[str, Any]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    tau: np.ndarray
    e: np.ndarray
