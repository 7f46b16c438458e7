"""armlab from Python: runs as numpy arrays, controllers written in Python, a Gymnasium
environment (:mod:`armlab.gym`).

A thin binding over the Rust crate: the physics, the controllers, the measures and the log are
the crate's, the same as the command line's.

>>> import armlab
>>> r = armlab.run(urdf="urdf/two_link.urdf", controller="smc", seed=1, duration=2.0)
>>> r.q.shape
(2000, 2)
"""

from __future__ import annotations

import os
from typing import Any, Callable, Dict, Mapping, Optional, Union

import numpy as np

from . import _armlab
from .errors import (
    ControllerError,
    DivergedError,
    EngineError,
    Error,
    IOFailure,
    LogError,
    NotFoundError,
    ParameterError,
    RunInterrupted,
    UrdfError,
    WeightsError,
)
from .results import LogData, RunResult, Tape

__version__: str = _armlab.__version__

Arm = _armlab.Arm
Reference = _armlab.Reference

#: The keyword options of :func:`run` and :func:`compare`: the command line's flags, with ``_``
#: for ``-`` (``--meas-noise-q`` is ``meas_noise_q``).
OPTIONS: tuple = tuple(_armlab.OPTIONS)

PathLike = Union[str, "os.PathLike[str]"]
Scenario = Union[PathLike, Mapping[str, Any], None]
#: A controller: a built-in's name (``"smc"``, ``"annsmc"``, ...), a function
#: ``fn(t, q, qd, ref) -> tau``, or an object with ``__call__`` and ``reset()``.
Controller = Union[str, Callable[[float, np.ndarray, np.ndarray, Any], Any], None]


def run(
    urdf: Optional[PathLike] = None,
    controller: Controller = None,
    seed: Optional[int] = None,
    duration: Optional[float] = None,
    scenario: Scenario = None,
    log: Optional[PathLike] = None,
    **options: Any,
) -> RunResult:
    """Runs one controller on one arm and returns its measures, resolved scenario and tape.

    ``scenario`` is a TOML file or a dict (fields as in ``armlab run --scenario``); ``urdf``,
    ``seed``, ``duration`` and ``options`` (the command line's flags, see :data:`OPTIONS`)
    replace its values. ``log`` writes the run's MCAP log there (replacing a file).

    A Python ``controller`` is called once per step as ``fn(t, q, qd, ref)`` with the measured
    state and the reference (``ref.q``, ``ref.qd``, ``ref.qdd``): read-only float64 arrays that
    are refilled every step (copy one to keep it). It returns one torque per joint (N m), which
    the loop saturates at the URDF's effort limits before adding the disturbance, as for a
    built-in controller. An object's ``reset()`` is called once at the run's start.

    A run that stops early (divergence) is a result with ``ok`` False. Bad input raises
    :class:`NotFoundError` (a ``FileNotFoundError``), :class:`ParameterError` (a
    ``ValueError``) or another :class:`Error`. An exception in a Python controller stops the
    run there and raises :class:`ControllerError` with its traceback (``result`` holds the
    partial run; the log is finalized). Ctrl-C stops the run, finalizes its log and raises
    ``KeyboardInterrupt``.
    """
    opts = dict(options, urdf=urdf, seed=seed, duration=duration)
    try:
        d = _armlab.run(scenario=scenario, controller=controller, log=log, **opts)
    except ControllerError as e:
        if isinstance(e.result, dict):
            e.result = RunResult.from_dict(e.result)
        raise
    return RunResult.from_dict(d)


def compare(
    urdf: Optional[PathLike] = None,
    seeds: int = 3,
    out: PathLike = "runs",
    scenario: Scenario = None,
    logs: bool = True,
    figures: bool = True,
    train_seeds: int = 1,
    force: bool = False,
    **options: Any,
) -> Dict[str, Any]:
    """Runs every controller on seeds 1..``seeds`` (``armlab compare``) and returns the report
    as a dict (the ``report.json`` it writes into ``out``, beside ``report.md``, the logs and
    the figures). ``options`` are :func:`run`'s."""
    return _armlab.compare(
        scenario=scenario,
        seeds=seeds,
        out=os.fspath(out),
        logs=logs,
        figures=figures,
        train_seeds=train_seeds,
        force=force,
        urdf=urdf,
        **options,
    )


def read_log(path: PathLike) -> LogData:
    """Reads a run's MCAP log back into the tape's arrays (every CRC checked). With
    ``log_every=1`` the arrays equal the run's tape bit for bit."""
    return LogData(**_armlab.read_log(path))


__all__ = [
    "Arm",
    "Controller",
    "ControllerError",
    "DivergedError",
    "EngineError",
    "Error",
    "IOFailure",
    "LogData",
    "LogError",
    "NotFoundError",
    "OPTIONS",
    "ParameterError",
    "Reference",
    "RunInterrupted",
    "RunResult",
    "Tape",
    "UrdfError",
    "WeightsError",
    "compare",
    "read_log",
    "run",
]
