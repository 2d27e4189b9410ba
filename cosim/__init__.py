"""wmr-cosim engine: YAML block diagrams run by a fixed-step master, traced to MCAP.

The engine knows nothing of robots; blocks depend on :mod:`cosim.block`, never the reverse.
The names below are the public API (see docs/api.md); everything else may change.
"""
__version__ = "0.1.0"

from .api import check, load, loads, run
from .block import BASE, CONTINUOUS, INHERIT, REQUIRED, Block, Param, Port, RunContext
from .diagram import DiagramSpec
from .model import Model
from .errors import (BlockError, BuildError, CosimError, DiagramError, FmiCallError,
                     InputError, Location, ParameterError, Problem, RunError, TraceError)
from .master import RunResult, Simulation
from .runner import RunSummary

__all__ = [
    "__version__",
    "load", "loads", "check", "run",
    "Simulation", "RunResult", "RunSummary", "DiagramSpec", "Model",
    "Block", "Port", "Param", "RunContext", "CONTINUOUS", "BASE", "INHERIT", "REQUIRED",
    "CosimError", "InputError", "DiagramError", "ParameterError", "TraceError", "BuildError",
    "BlockError", "RunError", "FmiCallError", "Location", "Problem",
]
