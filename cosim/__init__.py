"""wmr-cosim engine: YAML block diagrams run by a fixed-step master, traced to MCAP.

The engine knows nothing of robots; blocks depend on :mod:`cosim.block`, never the reverse.
The names below are the public API (see docs/api.md); everything else may change.

The contract (:mod:`cosim.block`) and the errors load with the package; the rest (numpy,
the master, recording) loads on first use of a name, so that ``cosim --help`` starts fast.
"""
__version__ = "0.1.0"

from .block import BASE, CONTINUOUS, INHERIT, REQUIRED, Block, Param, Port, RunContext
from .errors import (BlockError, BuildError, CosimError, DiagramError, FmiCallError,
                     InputError, Location, ParameterError, Problem, RunError, TraceError)

_LAZY = {
    "check": "api", "load": "api", "loads": "api", "run": "api", "draw_diagram": "api",
    "DiagramSpec": "diagram", "Model": "model",
    "RunResult": "master", "Simulation": "master", "RunSummary": "runner",
    "Registry": "registry", "default_registry": "registry",
    "linear_model": "linearize", "LinearModel": "linearize",
}


def __getattr__(name: str):
    """The heavier public names, imported when first used (PEP 562)."""
    if name in _LAZY:
        import importlib
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "__version__",
    "load", "loads", "check", "run", "draw_diagram",
    "Simulation", "RunResult", "RunSummary", "DiagramSpec", "Model",
    "Registry", "default_registry", "linear_model", "LinearModel",
    "Block", "Port", "Param", "RunContext", "CONTINUOUS", "BASE", "INHERIT", "REQUIRED",
    "CosimError", "InputError", "DiagramError", "ParameterError", "TraceError", "BuildError",
    "BlockError", "RunError", "FmiCallError", "Location", "Problem",
]
