"""The fixed-step master algorithm.

Time is the integer step k (t = k*h, no drift). Each major step at t:

1. outputs: in feedthrough order, every block due at t computes its outputs (allowed
   algebraic loops are solved here, see :mod:`cosim.loops`);
2. checks and recording: any NaN/Inf output stops the run naming block, port and time;
   the recorders capture the step;
3. updates: discrete blocks due at t commit their state to t + period;
4. integration: the continuous states move to t + h with the chosen solver, the
   continuous-time blocks they depend on re-evaluated at every stage.

The last step (k = n) only does 1-2, so traces end at the stop time. Steps run in chunks;
between chunks the master updates the progress bar and honours a stop request (Ctrl-C,
SIGTERM), which ends the run cleanly with the trace finished.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from .block import Block
from .errors import BlockError, CosimError, RunError
from .instance import make_context
from .model import Model
from .schedule import Plan, Schedule, allocate, bind_tasks, compile_plan
from .solvers import make_stepper

CHUNK_STEPS = 2000


@dataclass
class RunResult:
    steps: int                    # major steps whose outputs were computed
    t_end: float
    completed: bool
    reason: str = "completed"
    wall_time: float = 0.0
    warnings: list[str] = field(default_factory=list)
    loop_iterations: dict[str, float] = field(default_factory=dict)


class StopRun(Exception):
    """Raised by ``ctx.stop(reason)``: a block ends the run normally after this step."""

    def __init__(self, block: str, reason: str, t_end: float):
        super().__init__(reason)
        self.block, self.reason, self.t_end = block, reason, t_end


class Simulation:
    """Runs a checked Model. ``recorders`` receive capture(k) at recorded steps.

    Construction runs the schedule's ``compile`` and ``allocate`` phases (so recorders and
    probes can take the output lists at once); :meth:`initialize` initialises the blocks,
    then runs the ``bind`` phase and builds the solver (see :mod:`cosim.schedule`).
    """

    def __init__(self, model: Model, recorders: list | None = None, *,
                 record_every: int = 1, generated: bool = True):
        self.model = model
        self.spec = model.spec
        self.h = model.spec.simulation.step
        self.n_steps = model.n_steps
        self.plan: Plan = compile_plan(model)
        self.schedule: Schedule = allocate(model, self.plan)
        self.recorders = list(recorders or [])
        self.record_every = max(1, int(record_every))
        self.warnings: list[str] = []
        self._stop = False
        self._now = [0]          # current step index, written by the step loop
        self._generated = generated
        self._run_steps = None
        self._check = _finite_check(self.schedule)
        self._stepper = None
        self.contexts: dict = {}     # block name -> its RunContext (for cosim.state)
        self.restore = None          # (sim) -> first step, applied after initialize
        self.boundary = None         # (every_steps, (k) -> None) between steps (checkpoints)

    def buffer(self, block: str, port: str) -> list:
        """The list an output port writes into (for recorders and probes)."""
        try:
            return self.schedule.out_buffers[(block, port)]
        except KeyError:
            raise KeyError(f"no output {block}.{port}") from None

    def add_recorder(self, recorder) -> None:
        self.recorders.append(recorder)

    # -- control ------------------------------------------------------------------------
    def request_stop(self) -> None:
        """Ask the run to stop at the next chunk boundary (safe from a signal handler)."""
        self._stop = True

    def _log(self, block: str):
        def log(level: str, message: str) -> None:
            text = f"{block}: {message}"
            if level in ("warning", "error") and text not in self.warnings:
                self.warnings.append(text)
            t_ns = int(round(self.time_now * 1e9))
            for r in self.recorders:
                if hasattr(r, "log"):
                    r.log(t_ns, level, block, message)
        return log

    def _stopper(self, block: str):
        def stop(reason: str, t_end: float) -> None:
            self._log(block)("info", f"stops the run at t={t_end:.9g} s: {reason}")
            raise StopRun(block, reason, t_end)
        return stop

    def _publish(self, block: str):
        def publish(topic: str, schema_name: str, message: dict, schema: dict | None = None):
            t_ns = int(round(self.time_now * 1e9))
            for r in self.recorders:
                if hasattr(r, "publish"):
                    r.publish(topic, schema_name, schema, message, t_ns)
        return publish

    @property
    def time_now(self) -> float:
        return self._now[0] * self.h

    # -- running ------------------------------------------------------------------------
    def initialize(self) -> None:
        """Initialise the blocks (producers first), then bind the tasks and the solver."""
        sim = self.spec.simulation
        stop = self.n_steps * self.h
        done: list = []
        for node in self._init_order():
            if getattr(node.block, "initial_inputs", False):
                self._initial_outputs(done)
            done.append(node)
            ctx = make_context(self.h, self.h * node.period, stop, sim.seed, node.name,
                               log=self._log(node.name), publish=self._publish(node.name),
                               stop=self._stopper(node.name),
                               extra={"fmu_isolation": sim.fmu_isolation,
                                      "fmu_limits": sim.fmu_limits})
            self.contexts[node.name] = ctx
            try:
                node.block.initialize(ctx)
            except CosimError:
                raise
            except Exception as exc:
                raise RunError(f"initialize failed: {type(exc).__name__}: {exc}",
                               block=node.name, time=0.0) from exc
            if len(node.block.x) != node.n_states:
                raise RunError(f"initialize left {len(node.block.x)} states, expected "
                               f"{node.n_states} (set self.x[:] = ...)", block=node.name)
        self._check_bindings()
        bind_tasks(self.model, self.schedule)
        states = self.schedule.states
        if states:
            minor = self.schedule.minor

            def run_minor(t: float, tasks=minor) -> None:
                for f in tasks:
                    f(t)
            self._stepper = make_stepper(self.spec.simulation.solver, [x for _, x in states],
                                         [n.block.derivatives for n, _ in states], run_minor)

    def _initial_outputs(self, done: list) -> None:
        """Before a block with ``initial_inputs`` (an FMU: initialization mode reads its
        inputs) initializes: the outputs at t=0 of the blocks initialized so far (its
        drivers come first in the evaluation order), outside algebraic loops."""
        single = {u for u in self.plan.order if isinstance(u, str)}
        for node in done:
            if node.name in single and node.has_output:
                try:
                    node.block.output(0.0)
                except CosimError:
                    raise
                except Exception as exc:
                    raise RunError(f"output at t=0 (before initializing the blocks it drives) "
                                   f"failed: {type(exc).__name__}: {exc}", block=node.name,
                                   time=0.0) from exc

    def _init_order(self) -> list:
        """Blocks in evaluation order (producers before consumers), then any others; a
        block evaluated in parts (listed twice) with ``initial_inputs`` at its last part."""
        names: list[str] = []
        nodes = self.model.nodes
        for unit in self.plan.order:
            for b in ([unit] if isinstance(unit, str) else unit.blocks):
                if b in names and getattr(nodes[b].block, "initial_inputs", False):
                    names.remove(b)
                if b not in names:
                    names.append(b)
        names += [n for n in self.model.nodes if n not in names]
        return [self.model.nodes[n] for n in names]

    def _check_bindings(self) -> None:
        for (name, port), buf in self.schedule.out_buffers.items():
            if getattr(self.model.nodes[name].block, port) is not buf:
                raise RunError("the block replaced its output list; write outputs in place "
                               f"(self.{port}[:] = ...)", block=name, port=port)

    def run(self, progress: Callable[[int], None] | None = None) -> RunResult:
        """Initialize, step to the stop time (or a stop request), terminate."""
        t0 = time.perf_counter()
        k = 0
        reason, completed = "completed", True
        try:
            self.initialize()
            self._run_steps = self._compile() if self._generated else self._run_chunk
            if self.restore is not None:
                k = self._now[0] = self.restore(self)
            last = self.n_steps
            every, at_boundary = self.boundary or (0, None)
            while k <= last:
                k1 = min(k + CHUNK_STEPS, last + 1)
                if every:
                    k1 = min(k1, (k // every + 1) * every)
                self._run_steps(k, k1, last)
                if progress is not None:
                    progress(k1 - k)
                k = k1
                if at_boundary is not None and k % every == 0 and k <= last:
                    at_boundary(k)
                if self._stop and k <= last:
                    reason, completed = "stopped on request", False
                    break
        except StopRun as exc:
            k = self._final_step(exc)
            reason, completed = f"stopped by block '{exc.block}': {exc.reason}", True
        except RunError:
            raise
        except BlockError as exc:
            raise RunError(str(exc), block=self._culprit(exc), port=exc.port,
                           time=self.time_now) from exc
        except CosimError:
            raise
        except Exception as exc:
            raise RunError(f"{type(exc).__name__}: {exc}", block=self._culprit(exc),
                           time=self.time_now) from exc
        finally:
            self._terminate()
        stats = {s.label: s.iterations / max(1, s.solves) for s in self.schedule.loops}
        done = min(k, self.n_steps + 1)
        return RunResult(done, max(0, done - 1) * self.h, completed, reason,
                         time.perf_counter() - t0, list(self.warnings), stats)

    # -- stepping from outside (a host such as an exported FMU, or cosim.linearize) -------
    def start(self) -> None:
        """Initialize and build the step loop, for :meth:`steps` instead of :meth:`run`."""
        self.initialize()
        self._run_steps = self._compile() if self._generated else self._run_chunk

    def steps(self, k0: int, k1: int, last: int) -> None:
        """Major steps ``k0`` .. ``k1 - 1``; step ``last`` computes outputs only (no update,
        no integration), as the run's final step does."""
        self._run_steps(k0, k1, last)

    def run_to(self, k: int) -> None:
        """Initialize and run the interpreted steps 0..k: the outputs at t = k h computed,
        the states at t = k h, the blocks left initialized (for tools that then evaluate the
        diagram there, as :mod:`cosim.linearize` does); :meth:`terminate` when done."""
        self.initialize()
        self._run_chunk(0, k + 1, k)

    def terminate(self) -> None:
        """Terminate every block (after :meth:`start` or :meth:`run_to`)."""
        self._terminate()

    def _final_step(self, exc: StopRun) -> int:
        """After ctx.stop(reason, t_end): the outputs at t_end (redone if the stop came in
        that step's output phase) are computed and recorded; returns the steps done."""
        final = min(self.n_steps, max(self._now[0], int(round(exc.t_end / self.h))))
        try:
            self._run_steps(final, final + 1, final)
        except StopRun:
            pass
        return final + 1

    def _compile(self):
        from .codegen import compile_chunk
        sch = self.schedule
        return compile_chunk(
            h=self.h, outputs=sch.outputs, updates=sch.updates, minor=sch.minor,
            states=[x for _, x in sch.states], derivs=[n.block.derivatives for n, _ in sch.states],
            method=self.spec.simulation.solver, check=self._check, report=self._report_nonfinite,
            captures=[r.capture for r in self.recorders], every=self.record_every, now=self._now)

    def _run_chunk(self, k0: int, k1: int, last: int) -> None:
        """The interpreted step loop (reference for the generated one)."""
        sch = self.schedule
        outs, upds, H = sch.outputs, sch.updates, sch.hyperperiod
        h = self.h
        check = self._check
        stepper = self._stepper
        caps = [r.capture for r in self.recorders]
        every = self.record_every
        now = self._now
        for k in range(k0, k1):
            t = k * h
            now[0] = k
            ph = k % H
            for f in outs[ph]:
                f(t)
            if not check():
                self._report_nonfinite(t)
            if caps and k % every == 0:
                for c in caps:
                    c(k)
            if k == last:
                break
            for f in upds[ph]:
                f(t)
            if stepper is not None:
                stepper(t, h)

    def _report_nonfinite(self, t: float) -> None:
        for (name, port), buf in self.schedule.out_buffers.items():
            for i, v in enumerate(buf):
                if not math.isfinite(v):
                    what = "NaN" if v != v else "Inf"
                    raise RunError(f"output became {what} (element {i})", block=name, port=port,
                                   time=t)

    def _culprit(self, exc: BaseException) -> str | None:
        tb = exc.__traceback__
        found = None
        while tb is not None:
            obj = tb.tb_frame.f_locals.get("self")
            if isinstance(obj, Block):
                found = obj.name
            tb = tb.tb_next
        return found

    def _terminate(self) -> None:
        for node in self.model.nodes.values():
            try:
                node.block.terminate()
            except Exception as exc:  # keep terminating the others
                self.warnings.append(f"{node.name}: terminate failed: {exc}")


def _finite_check(sch: Schedule) -> Callable[[], bool]:
    """A generated ``check()`` that is False if any output holds NaN or Inf.

    The sum of all outputs is non-finite if any term is (a huge finite sum may overflow: then
    the precise scan in ``_report_nonfinite`` finds nothing and the run goes on)."""
    bufs = list(sch.out_buffers.values())
    terms = []
    env: dict[str, Any] = {"isfinite": math.isfinite}
    for i, b in enumerate(bufs):
        env[f"b{i}"] = b
        if len(b) <= 4:
            terms.extend(f"b{i}[{j}]" for j in range(len(b)))
        else:
            terms.append(f"sum(b{i})")
    if not terms:
        return lambda: True
    expr = " + ".join(terms)
    return eval(f"lambda: isfinite({expr})", env)  # noqa: S307 - built from indices only


def run_model(model: Model, recorders: list | None = None, record_every: int = 1,
              progress=None) -> RunResult:
    return Simulation(model, recorders, record_every=record_every).run(progress)


if __name__ == "__main__":  # pragma: no cover
    sys.exit("use the cosim command")
