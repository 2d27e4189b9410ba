"""Helpers for unit-testing a block without a diagram.

    b = harness(Gain, {"k": 2.0}, inputs={"u": [3.0]})
    b.output(0.0); assert b.y == [6.0]

Inputs are plain lists the test owns and may change between calls; outputs are allocated
from the block's resolved sizes; ``initialize`` is called with a RunContext. Logged
messages are collected in ``b._logged`` as (level, message). The block is prepared by the
same functions as in a diagram run (:mod:`cosim.instance`), and :func:`integrate` steps it
with the engine's own solvers (:mod:`cosim.solvers`).
"""
from __future__ import annotations

from typing import Any

from .block import Block
from .instance import bind, create, make_context
from .solvers import RK4_FACTORED, Tableau, make_stepper


def harness(cls: type[Block], params: dict[str, Any] | None = None, *,
            inputs: dict[str, list[float]] | None = None, step: float = 1e-3,
            period: float | None = None, stop_time: float = 1.0, seed: int = 0,
            name: str = "blk") -> Block:
    block = create(cls, name, params or {})
    ins, outs = block.port_specs()
    given = dict(inputs or {})
    for p in ins:
        if p.name not in given:
            size = block.declared_input_size(p) or 1
            given[p.name] = [p.default] * size
    sizes = block.resolve_sizes({k: len(v) for k, v in given.items()})
    out_lists = {p.name: [0.0] * sizes[p.name] for p in outs}
    bind(block, given, out_lists, n_states=block.state_count())
    logged: list[tuple[str, str]] = []
    block._logged = logged
    ctx = make_context(step, period if period is not None else step, stop_time, seed, name,
                       log=lambda level, msg: logged.append((level, msg)),
                       publish=lambda *a, **k: None)
    block.initialize(ctx)
    return block


def integrate(block: Block, t0: float, t1: float, h: float,
              method: str | Tableau = RK4_FACTORED) -> None:
    """Integrate a block's continuous state alone from t0 to t1 in steps of h, inputs held
    (no minor-step re-evaluation of other blocks), with a solver of :mod:`cosim.solvers`:
    by default classical RK4 in the factored form C code uses (``RK4_FACTORED``)."""
    step = make_stepper(method, [block.x], [block.derivatives], lambda t: None)
    t = t0
    for _ in range(round((t1 - t0) / h)):
        step(t, h)
        t += h
