"""Running a checked diagram end to end: channels and recorder, progress bar, summary.

Used by ``cosim run`` and by Python callers (reports, benchmarks). The trace is finished
whatever happens: normal end, a stop request (Ctrl-C, SIGTERM) or a failed run, in which
case the error is also written to the trace's /log channel before the file is closed.
"""
from __future__ import annotations

import signal
import sys
import threading
from dataclasses import dataclass
from pathlib import Path

from .diagram import SignalSpec
from .elaborate import record_every as elaborate_record_every
from .model import Model
from .errors import DiagramError, Problem, RunError
from .master import RunResult, Simulation
from .recording.channels import Channel, channels_from_record, run_metadata
from .recording.recorder import Recorder


@dataclass
class RunSummary:
    model: Model
    result: RunResult
    trace: str | None
    channels: int = 0

    def text(self) -> str:
        r = self.result
        sim_t = r.t_end
        speed = f", {sim_t / r.wall_time:.1f}x real time" if r.wall_time > 0 else ""
        status = "" if r.completed else f" ({r.reason})"
        trace = f"; trace {self.trace} ({self.channels} channels)" if self.trace else ""
        return (f"{self.model.spec.name}: {r.steps} steps to t={sim_t:g} s in "
                f"{r.wall_time:.2f} s{speed}{status}{trace}")


def record_every(model: Model) -> int:
    """``record.every`` in base steps (checked by elaborate)."""
    every, problems = elaborate_record_every(model.spec)
    if problems:
        raise DiagramError(problems)
    return every


def run_diagram(model: Model, trace_path: str | None, *, progress: bool = False,
                handle_signals: bool = False, process: bool = True) -> RunSummary:
    every = record_every(model)
    sim = Simulation(model, record_every=every)
    rec = None
    n_channels = 0
    if trace_path and model.spec.record.enabled:
        if not model.spec.record.signals:
            model.spec.record.signals.append(SignalSpec(None))
        channels = channels_from_record(model, sim.schedule.out_buffers)
        rec = open_trace(trace_path, model, channels, process=process)
        n_channels = len(channels)
        sim.add_recorder(rec)
    bar = _progress_bar(model, progress)
    restore = _install_stop_handlers(sim) if handle_signals else None
    try:
        result = sim.run(progress=bar.update if bar else None)
    except RunError as exc:
        if rec is not None:
            t_ns = int(round((exc.time or 0.0) * 1e9))
            rec.log(t_ns, "error", exc.block or "master", str(exc))
        raise
    finally:
        if restore:
            restore()
        if bar is not None:
            bar.close()
        if rec is not None:
            rec.finish()
    return RunSummary(model, result, trace_path if rec else None, n_channels)


def open_trace(path: str, model: Model, channels: list[Channel], *,
               process: bool = True) -> Recorder:
    """A Recorder writing ``channels`` to the MCAP file ``path``, with the run's metadata
    and the diagram files attached."""
    spec = model.spec
    attachments = [(Path(f).name, "application/yaml", text.encode("utf-8"))
                   for f, text in spec.texts.items()]
    try:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        return Recorder(path, channels, int(round(spec.simulation.step * 1e9)),
                        metadata={"run": run_metadata(model)}, attachments=attachments,
                        chunk_size=spec.record.chunk_size, process=process)
    except OSError as exc:
        raise DiagramError(Problem(f"cannot write the trace {path}: {exc.strerror or exc}",
                                   hint="check the -o path")) from None


def _progress_bar(model: Model, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm
    return tqdm(total=model.n_steps + 1, unit="step", unit_scale=True, file=sys.stderr,
                desc=model.spec.name, leave=False, dynamic_ncols=True)


def _install_stop_handlers(sim: Simulation):
    if threading.current_thread() is not threading.main_thread():
        return None
    hits = {"n": 0}

    def handler(signum, frame):
        hits["n"] += 1
        if hits["n"] > 1:
            raise KeyboardInterrupt
        sim.request_stop()
    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}

    def restore():
        for s, h in old.items():
            signal.signal(s, h)
    return restore
