"""The accelerated master: :class:`cosim.master.Simulation` with the step loop compiled.

Everything before the first step (blocks' ``initialize``, the schedule's phases) and between
chunks (progress bar, Ctrl-C / SIGTERM, recorder hand-off) is the interpreted master's own
code; only ``_compile`` differs: it lays the lists out as arrays, generates the diagram's
chunk function (:mod:`.generate`), loads it from the cache (:mod:`.cache`) and returns a
``run(k0, k1, last)`` that calls it and hands the captured rows to the recorders.
"""
from __future__ import annotations

import sys
import time

import numpy as np

from ..block import Block
from ..errors import RunError
from ..loops import RESIDUAL, failure as loop_failure
from ..master import Simulation
from .layout import NoKernel, build_layout, missing_kernel

from ..diagram import MODES  # noqa: F401 - interpreted, auto, accelerated (docs/accelerated.md)


def compiler_missing() -> str | None:
    try:
        import numba  # noqa: F401
    except ImportError:
        return "numba is not installed (pip install 'wmr-cosim[accel]')"
    return None


def blockers(model) -> list[str]:
    """Why the model cannot run compiled, as known before initialize (class level)."""
    out = [f"block '{n.name}' ({n.type_name}) has no kernel form"
           for n in model.nodes.values() if type(n.block).kernel is None]
    return out


class AcceleratedSimulation(Simulation):
    """``mode``: "accelerated" (required) or "auto" (best effort, warns and stays
    interpreted). ``compile_time`` / ``cache_hit`` describe the last compile."""

    def __init__(self, model, recorders=None, *, record_every: int = 1, mode: str = "accelerated",
                 warn=None, announce: bool = True):
        super().__init__(model, recorders, record_every=record_every)
        self.mode = mode
        self.compile_time = 0.0
        self.cache_hit = False
        self.accelerated = False
        self.announce = announce
        self._warn = warn or (lambda text: print(f"warning: {text}", file=sys.stderr))

    def _fallback(self, why: str):
        if self.mode == "accelerated":
            raise NoKernel(f"{why}; simulation.mode: accelerated needs a kernel form for "
                           f"every block (use mode: auto to run interpreted instead)")
        text = f"running interpreted: {why}"
        self.warnings.append(text)
        self._warn(text)
        return super()._compile()

    def _compile(self):
        why = compiler_missing()
        if why is None:
            why = next((w for w in map(missing_kernel, self.model.nodes.values()) if w), None)
        if why is not None:
            return self._fallback(why)
        from .program import build_program
        t0 = time.perf_counter()
        prog = build_program(self)
        self.compile_time = time.perf_counter() - t0
        self.cache_hit = prog.cached
        self.accelerated = True
        if self.announce:
            print(f"cosim: accelerated: compiled in {self.compile_time:.2f} s "
                  f"({'cached' if prog.cached else 'cold'})", file=sys.stderr)
        return self._runner(prog)

    def _runner(self, prog):
        lay = prog.layout
        fn = prog.function
        h, every = self.h, self.record_every
        S, P, X, Z, W, CAP, PHG, LS = (lay.S, lay.P, lay.X, lay.Z, prog.work, prog.cap,
                                       prog.phg, prog.loop_state)
        PO, ZO = prog.po, prog.zo
        sinks = prog.sinks
        now = self._now
        checks = [n.block for n in self.model.nodes.values()
                  if type(n.block).kernel_check is not Block.kernel_check]

        def run(k0: int, k1: int, last: int) -> None:
            REC = np.empty(((k1 - k0) // every + 2, 1 + len(CAP)))
            status, k, rows = fn(k0, k1, last, h, every, S, P, X, Z, W, REC, CAP, PHG, LS,
                                 PO, ZO)
            now[0] = min(k, last)
            lay.pull()
            if rows:
                for sink in sinks:
                    sink(REC[:rows])
            for blk in checks:
                why = blk.kernel_check()
                if why:
                    raise RunError(str(why), block=blk.name, port=getattr(why, "port", None),
                                   time=k * h)
            if status == 1:
                self._report_nonfinite(k * h)
                raise RunError("an output became NaN or Inf", time=k * h)
            if status >= 2:
                lp = prog.loops[status - 2]
                pol = self.spec.simulation.loops
                raise loop_failure(lp.label, pol.max_iterations, LS[lp.index, RESIDUAL],
                                   pol.tolerance, k * h)
        return run


def precompile(diagram, overrides) -> float:
    """Compile ``diagram`` into the cache (a sweep's workers then load it); the seconds."""
    from ..api import check
    model = check(diagram, [*overrides, "simulation.stop_time=0", "simulation.mode=accelerated"])
    sim = AcceleratedSimulation(model, announce=True)
    sim.run()
    return sim.compile_time


__all__ = ["precompile", "AcceleratedSimulation", "MODES", "NoKernel", "blockers", "build_layout"]
