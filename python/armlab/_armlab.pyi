"""Type stubs of the compiled binding (`armlab._armlab`, PyO3). Use the typed wrappers of
:mod:`armlab` (``armlab.run`` returns a :class:`armlab.RunResult`); these are what they call."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]
_Scenario = Union[_Path, Mapping[str, Any], None]
_Vector = npt.NDArray[np.float64]
_Observation = Tuple[float, _Vector, _Vector, _Vector, _Vector]

__version__: str
OPTIONS: List[str]

def run(scenario: _Scenario = None, controller: Any = None, log: Optional[_Path] = None, **options: Any) -> Dict[str, Any]:
    """One run: the dict of an :class:`armlab.RunResult`."""

def compare(
    scenario: _Scenario = None,
    seeds: int = 3,
    out: _Path = "runs",
    logs: bool = True,
    figures: bool = True,
    train_seeds: int = 1,
    force: bool = False,
    **options: Any,
) -> Dict[str, Any]:
    """The comparison's report, as its report.json."""

def read_log(path: _Path) -> Dict[str, Any]:
    """A run log's arrays: the dict of an :class:`armlab.LogData`."""

class Arm:
    """An arm read from a URDF: its controlled chain and its rigid-body dynamics."""

    def __init__(self, urdf: _Path, tip: Optional[str] = None, lock: Optional[Mapping[str, float]] = None) -> None: ...
    @property
    def dof(self) -> int:
        """The actuated joints' count."""
    @property
    def joint_names(self) -> List[str]:
        """The actuated joints' names, root to tip."""
    @property
    def effort_limits(self) -> _Vector:
        """The URDF's effort limits (N m or N; inf where none)."""
    @property
    def position_limits(self) -> List[Optional[Tuple[float, float]]]:
        """Position limits per joint, None for a continuous joint."""
    def mass_matrix(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """M(q), shape (dof, dof), kg m^2."""
    def bias(self, q: npt.ArrayLike, qd: npt.ArrayLike) -> _Vector:
        """C(q, qd) qd + g(q), shape (dof,), N m."""
    def gravity(self, q: npt.ArrayLike) -> _Vector:
        """g(q), shape (dof,), N m."""

class Reference:
    """The reference at one instant, as a Python controller gets it (read-only arrays)."""

    @property
    def q(self) -> _Vector: ...
    @property
    def qd(self) -> _Vector: ...
    @property
    def qdd(self) -> _Vector: ...

class Episode:
    """A run stepped one command at a time (what armlab.gym.TrackingEnv drives)."""

    @staticmethod
    def start(scenario: _Scenario = None, log: Optional[_Path] = None, **options: Any) -> Tuple["Episode", _Observation]: ...
    @property
    def dof(self) -> int: ...
    def step(self, tau: List[float]) -> Tuple[_Observation, Optional[Dict[str, Any]]]: ...
    def stop(self) -> Optional[Dict[str, Any]]: ...
