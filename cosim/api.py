"""The public Python API: load a diagram, check it, run it.

    import cosim
    spec = cosim.load("diagrams/demo.yaml", overrides=["parameters.kp=60"])
    spec.simulation.stop_time = 2.0
    summary = cosim.run(spec, trace="demo.mcap")

A diagram passes through three forms: the file, the :class:`DiagramSpec` that :func:`load`
returns (plain dataclasses a caller may change), and the checked :class:`Model` that
:func:`check` returns (blocks created, ports sized and wired). :func:`run` takes any of the
three.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence, Union

from .diagram import DiagramSpec, load as _load_spec, loads as _loads_spec
from .elaborate import elaborate
from .model import Model
from .registry import Registry
from .runner import RunSummary, run_diagram

Diagram = Union[str, os.PathLike, DiagramSpec, Model]


def load(path: str | os.PathLike, overrides: Sequence[str] = (), *,
         stop_time: float | None = None) -> DiagramSpec:
    """Read a diagram file (following ``extends``) and apply ``--set`` style overrides.

    Raises :class:`DiagramError` listing every problem found in the file.
    """
    sets = list(overrides)
    if stop_time is not None:
        sets.append(f"simulation.stop_time={stop_time!r}")
    return _load_spec(Path(path), sets)


def loads(text: str, name: str = "<diagram>", overrides: Sequence[str] = ()) -> DiagramSpec:
    """A diagram from YAML text; ``name`` stands for the file in messages, and ``extends``
    paths are relative to its folder."""
    return _loads_spec(text, name, list(overrides))


def check(diagram: Diagram, overrides: Sequence[str] = (), *,
          registry: Registry | None = None) -> Model:
    """The checked model of a diagram: blocks created, ports sized and wired, loops found.

    Raises :class:`DiagramError` listing every problem, each with file:line:column.
    """
    if overrides and isinstance(diagram, (Model, DiagramSpec)):
        raise ValueError("overrides apply while a diagram is read: pass them to cosim.load or "
                         "cosim.loads (this diagram is loaded already)")
    if isinstance(diagram, Model):
        return diagram
    spec = diagram if isinstance(diagram, DiagramSpec) else load(diagram, overrides)
    return elaborate(spec, registry)


def run(diagram: Diagram, trace: str | os.PathLike | None = None, *,
        overrides: Sequence[str] = (), progress: bool = False,
        handle_signals: bool = False, writer: str = "process",
        start_from: str | os.PathLike | None = None) -> RunSummary:
    """Run a diagram to its stop time; write the MCAP ``trace`` when one is named.

    ``writer``: ``"process"`` encodes and writes the trace in a second process (the
    simulation keeps its core); ``"inline"`` does it in this process (the same bytes; for
    callers that run many diagrams in parallel themselves, such as sweeps).
    Returns the :class:`RunSummary` (steps, time reached, completion, warnings). A failed run
    raises :class:`RunError` after finishing the trace written so far.
    """
    if writer not in ("process", "inline"):
        raise ValueError(f"writer must be 'process' or 'inline', got {writer!r}")
    model = check(diagram, overrides)
    start = None
    if start_from is not None:
        from .checkpoint import Checkpointing
        start = Checkpointing(start=os.fspath(start_from), resume=False)
    return run_diagram(model, None if trace is None else os.fspath(trace),
                       progress=progress, handle_signals=handle_signals,
                       process=writer == "process", overrides=list(overrides), checkpoint=start)


def draw_diagram(diagram: str | os.PathLike, output: str | os.PathLike, *,
                 overrides: Sequence[str] = (), layout: str = "auto") -> list[str]:
    """Draw the diagram file as a picture: ``output``'s extension picks .svg, .png or .html
    (``cosim draw``); ``layout``: auto (Graphviz dot when installed), grandalf or dot.
    Returns the validation problems, each a located line (drawn in red; [] when valid)."""
    from .draw import draw
    return draw(diagram, output, overrides=list(overrides), engine=layout).problems

