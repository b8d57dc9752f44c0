"""One family of exceptions for what a user can get wrong or a run can meet.

The command line prints a ``LavaTaichiError`` as one line (``lava-taichi: error: ...``) and exits
with status 2; anything else is a bug and shows its traceback. Each kind also derives from the
builtin exception it replaces, so ``except ValueError`` keeps catching a bad parameter.
"""


class LavaTaichiError(Exception):
    """A user's mistake or a condition a run cannot continue past, told in one line."""


class ParameterError(LavaTaichiError, ValueError):
    """A parameter name is unknown or its value is outside the allowed range."""


class SceneError(LavaTaichiError, ValueError):
    """A scene script or its geometry cannot work (missing script, no fluid, solids that meet
    at angles the volume maps do not handle)."""


class TerrainError(SceneError):
    """A DEM that cannot be read or used (missing file, holes, vent outside)."""


class OffMapError(TerrainError):
    """A point, or the window around it, outside a terrain's extent."""


class UsageError(LavaTaichiError, ValueError):
    """Command-line options that do not go together."""


class RunDirectoryError(LavaTaichiError, RuntimeError):
    """The output folder cannot be used as asked (it holds another run, or a file is unreadable)."""


class SimulationError(LavaTaichiError, RuntimeError):
    """The run cannot continue (instability, overflow); the message names step and particle."""


class RunInterrupted(LavaTaichiError, RuntimeError):
    """SIGINT or SIGTERM stopped the run after a checkpoint was written."""


class RenderError(LavaTaichiError, ValueError):
    """A render request the run cannot satisfy (missing field, empty slice, no snapshot)."""
