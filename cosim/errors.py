"""The engine's one exception tree.

    CosimError
    ├── InputError                       bad input, found before or outside a run; exit code 2
    │   ├── DiagramError                 carries a list of Problem (file:line:col, block, port, hint)
    │   ├── ParameterError               one bad parameter value, raised by a block's check()
    │   ├── TraceError                   a trace file that cannot be read
    │   └── BuildError                   an FMU source folder that cannot be built
    ├── BlockError                       a block failed while running (wrapped with block, time)
    ├── RunError                         the run failed: NaN/Inf, loop non-convergence; exit code 1
    └── FmiCallError                     an FMI call returned Discard, Error or Fatal

The CLI turns each into one line; ``--debug`` shows the traceback. Only :class:`InputError`
means exit code 2: a plain ``ValueError`` escaping from a block or a library is a bug, not
bad input.
"""
from __future__ import annotations

from dataclasses import dataclass


class CosimError(Exception):
    """Base of every error the engine raises on purpose."""


class InputError(CosimError):
    """Bad input from the user (diagram, parameter, trace, FMU source): exit code 2."""


@dataclass(frozen=True)
class Location:
    """Where a value sits in a diagram file (1-based line and column)."""

    file: str
    line: int = 0
    column: int = 0

    def __str__(self) -> str:
        if not self.line:
            return self.file
        return f"{self.file}:{self.line}:{self.column}"


@dataclass(frozen=True)
class Problem:
    """One problem found while loading or validating a diagram."""

    message: str
    where: Location | None = None
    block: str | None = None
    port: str | None = None
    hint: str | None = None

    def __str__(self) -> str:
        head = f"{self.where}: " if self.where else ""
        ctx = []
        if self.block:
            ctx.append(f"block '{self.block}'")
        if self.port:
            ctx.append(f"port '{self.port}'")
        ctx_s = (", ".join(ctx) + ": ") if ctx else ""
        tail = f" (hint: {self.hint})" if self.hint else ""
        return f"{head}error: {ctx_s}{self.message}{tail}"


class DiagramError(InputError):
    """Bad input: one or more problems found before the run."""

    def __init__(self, problems: list[Problem] | Problem | str):
        if isinstance(problems, str):
            problems = [Problem(problems)]
        elif isinstance(problems, Problem):
            problems = [problems]
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


class ParameterError(InputError):
    """A parameter value a block cannot accept (raised from Block.check)."""

    def __init__(self, message: str, param: str | None = None, hint: str | None = None):
        self.param = param
        self.hint = hint
        super().__init__(message)


class TraceError(InputError):
    """A trace file that is missing, truncated beyond repair or not MCAP."""


class BuildError(InputError):
    """An FMU source folder that cannot be built (bad layout, compiler error)."""


class BlockError(CosimError):
    """Raised by a block while running; the master adds block name and time."""

    def __init__(self, message: str, port: str | None = None):
        self.port = port
        super().__init__(message)


class RunError(CosimError):
    """The run could not go on (non-finite output, loop not converged, block failure)."""

    def __init__(self, message: str, block: str | None = None, port: str | None = None,
                 time: float | None = None):
        self.block = block
        self.port = port
        self.time = time
        parts = []
        if time is not None:
            parts.append(f"t={time:.9g} s")
        if block:
            parts.append(f"block '{block}'")
        if port:
            parts.append(f"port '{port}'")
        prefix = (", ".join(parts) + ": ") if parts else ""
        super().__init__(prefix + message)


class FmiCallError(CosimError):
    """An FMI call that returned Discard, Error or Fatal (or an FMU that asked to stop)."""

    def __init__(self, call: str, status_name: str, fmu_message: str = "", status: int = 3,
                 text: str | None = None):
        self.call = call
        self.status = status
        self.status_name = status_name
        self.fmu_message = fmu_message
        tail = f" (FMU says: {fmu_message})" if fmu_message else ""
        super().__init__(text or f"{call} returned {status_name}{tail}")
