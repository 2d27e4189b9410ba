"""A diagram's compiled program: layout, generated chunk function, recorder sinks."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..block import JITABLE
from .. import loops as interpreted_loops
from .. import ccall
from . import borrow, loopsolve
from .cache import load_module, structure_key
from .generate import generate
from .layout import Layout, build_layout
from .loopsolve import HEAD

_registered: set = set()


def register(functions) -> None:
    """Make plain kernel functions and helpers callable from compiled code (once each)."""
    from numba.extending import register_jitable
    from .mathlib import install
    install()
    ccall.install()
    for fn in functions:
        if fn not in _registered:
            register_jitable(fn)
            _registered.add(fn)


@dataclass
class Program:
    layout: Layout
    function: Callable
    work: np.ndarray
    cap: np.ndarray
    phg: np.ndarray
    loop_state: np.ndarray
    loops: list
    cached: bool
    source: str
    sinks: list = field(default_factory=list)
    key: str = ""
    po: np.ndarray | None = None     # per block: start, end of its parameters in P
    zo: np.ndarray | None = None     # per block: start, end of its discrete state in Z


def build_program(sim) -> Program:
    model, sch = sim.model, sim.schedule
    lay = build_layout(model, sch)
    text, kernels, loops, phg = generate(model, sch.plan, sch, lay,
                                         sim.spec.simulation.solver)
    register(list(JITABLE) + kernels)
    key = structure_key(text, kernels, [*JITABLE, borrow, ccall, loopsolve, interpreted_loops])
    mod, cached = load_module(text, key, kernels)
    nx = len(lay.X)
    work = np.zeros(nx * 5)
    width = max((sum(n for _, n in lp.tear) for lp in loops), default=0)
    LS = np.zeros((max(len(loops), 1), HEAD + width * width))
    pol = sim.spec.simulation.loops
    for lp in loops:
        LS[lp.index, 5] = pol.tolerance
        LS[lp.index, 6] = pol.max_iterations
        LS[lp.index, 7] = 1.0 if pol.method == "newton" else 0.0
    cols: list[int] = []
    sinks = []
    for rec in sim.recorders:
        start = len(cols)
        if hasattr(rec, "capture_rows"):
            for buf in rec.buffers:
                off, n = lay.slot_of[id(buf)]
                cols.extend(range(off, off + n))
            sinks.append(_bulk(rec, start, len(cols)))
        else:
            cols.extend(range(lay.n_out))
            sinks.append(_rowwise(rec, lay, start, len(cols)))
    po = np.array([v for b in lay.blocks.values() for v in (b.p[0], b.p[0] + b.p[1])],
                  dtype=np.int64)
    zo = np.array([v for b in lay.blocks.values() for v in (b.z[0], b.z[0] + b.z[1])],
                  dtype=np.int64)
    prog = Program(lay, mod.run, work, np.array(cols, dtype=np.int64),
                   np.array(phg, dtype=np.int64), LS, loops, cached, text, sinks, key, po, zo)
    # zero steps: compiles now (or loads the cached machine code), so the time is measured
    prog.function(0, 0, 0, sim.h, 1, lay.S, lay.P, lay.X, lay.Z, work,
                  np.empty((1, 1 + len(cols))), prog.cap, prog.phg, LS, po, zo)
    return prog


def _bulk(rec, a: int, b: int):
    cols = [0] + list(range(1 + a, 1 + b))

    def sink(rows: np.ndarray) -> None:
        rec.capture_rows(rows[:, cols])
    return sink


def _rowwise(rec, lay: Layout, a: int, b: int):
    """A recorder with only ``capture(k)``: each row's outputs back in the lists, then it."""
    outs = [(lst, off) for lst, off in lay.lists if off < lay.n_out]

    def sink(rows: np.ndarray) -> None:
        keep = [lst[:] for lst, _ in outs]
        for row in rows:
            vals = row[1 + a:1 + b].tolist()
            for lst, off in outs:
                lst[:] = vals[off:off + len(lst)]
            rec.capture(int(row[0]))
        for (lst, _), old in zip(outs, keep):
            lst[:] = old
    return sink
