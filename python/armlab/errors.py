"""The exceptions armlab raises, each carrying the crate's message.

Every one derives from :class:`Error`; those that match a built-in exception derive from it too,
so ``except FileNotFoundError`` and ``except ValueError`` catch what they should.
"""

from __future__ import annotations


class Error(Exception):
    """Base class of every armlab error."""


class NotFoundError(Error, FileNotFoundError):
    """A file (URDF, scenario, weights, log) does not exist."""


class IOFailure(Error, OSError):
    """A file could not be read or written for another reason than its absence."""


class ParameterError(Error, ValueError):
    """A parameter, option or scenario field is out of its domain, or unknown."""


class UrdfError(Error):
    """The URDF is not well-formed, or describes something armlab does not simulate."""


class DivergedError(Error):
    """The closed loop left the physically meaningful region."""


class ControllerError(Error):
    """A controller written in Python raised, or returned something that is not a torque.

    The message holds the Python traceback; ``__cause__`` is the original exception, and
    ``result`` the partial run (its tape up to the failing step; its log, when one was asked
    for, is finalized).
    """

    result: object = None


class RunInterrupted(Error):
    """The run was interrupted."""


class LogError(Error):
    """An MCAP log could not be written, or a file is not an armlab run log."""


class WeightsError(Error):
    """A weights file is missing, corrupt or of the wrong shape."""


class EngineError(Error):
    """The physics engine could not be built from the description."""


__all__ = [
    "Error",
    "NotFoundError",
    "IOFailure",
    "ParameterError",
    "UrdfError",
    "DivergedError",
    "ControllerError",
    "RunInterrupted",
    "LogError",
    "WeightsError",
    "EngineError",
]
