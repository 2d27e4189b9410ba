"""Running a checked diagram end to end: channels and recorder, progress bar, summary.

Used by ``cosim run`` and by Python callers (reports, benchmarks). The trace is finished
whatever happens: normal end, a stop request (Ctrl-C, SIGTERM) or a failed run, in which
case the error is also written to the trace's /log channel before the file is closed.
"""
from __future__ import annotations

import dataclasses

import errno
import json
import os
import signal
import sys
import threading
from dataclasses import dataclass
from pathlib import Path

from .diagram import SignalSpec, load_merged
from .elaborate import record_every as elaborate_record_every
from .model import Model
from .errors import DiagramError, Problem, RunError
from .master import RunResult, Simulation
from .recording.channels import Channel, channels_from_record, run_metadata
from .recording.recorder import Recorder
from .recording.writer_process import disk_full_message


@dataclass
class RunSummary:
    model: Model
    result: RunResult
    trace: str | None
    channels: int = 0
    stop_signal: int | None = None  # the signal that stopped the run, if one did
    compile_time: float = 0.0       # of the accelerated mode (inside result.wall_time)

    def text(self) -> str:
        r = self.result
        sim_t = r.t_end
        running = r.wall_time - self.compile_time
        speed = f", {sim_t / running:.1f}x real time" if running > 0 else ""
        built = f" (compile {self.compile_time:.2f} s)" if self.compile_time >= 0.005 else ""
        status = "" if r.reason == "completed" else f" ({r.reason})"
        trace = f"; trace {self.trace} ({self.channels} channels)" if self.trace else ""
        return (f"{self.model.spec.name}: {r.steps} steps to t={sim_t:g} s in "
                f"{r.wall_time:.2f} s{built}{speed}{status}{trace}")


def record_every(model: Model) -> int:
    """``record.every`` in base steps (checked by elaborate)."""
    every, problems = elaborate_record_every(model.spec)
    if problems:
        raise DiagramError(problems)
    return every


def run_diagram(model: Model, trace_path: str | None, *, progress: bool = False,
                handle_signals: bool = False, process: bool = True,
                argv: list[str] | None = None, overrides: list[str] | None = None,
                live: tuple[str, int] | None = None, realtime: float | None = None,
                checkpoint=None) -> RunSummary:
    """Run ``model``, recording to ``trace_path`` (None: no trace).

    ``argv``: the command line (the CLI passes it; the trace's metadata keeps it);
    ``overrides``: the ``--set`` overrides the model was loaded with (kept in the metadata,
    and applied to the resolved diagram attached to the trace). An existing ``trace_path``
    is replaced only by a complete run: the run writes ``NAME.partial.mcap`` beside it,
    renamed over ``NAME`` at the end; a failed or stopped run's trace is kept as
    ``NAME.failed.mcap`` / ``NAME.stopped.mcap`` and the old trace is left untouched.
    ``live``: (host, port) of a Foxglove WebSocket server streaming the run
    (:mod:`cosim.live`); ``realtime``: pace the run at this multiple of wall time.
    ``checkpoint``: a :class:`cosim.checkpoint.Checkpointing` (write, resume, start from).
    """
    every = record_every(model)
    sim = make_simulation(model, every, announce=progress or process)  # a sweep's workers: quiet
    if checkpoint is not None:
        checkpoint.attach(model, sim)
    session = None
    if live is not None or realtime is not None:   # binds the port now: a busy one is bad input
        from .live.session import LiveSession
        session = LiveSession(model, sim, every, live, realtime)
    rec = None
    n_channels = 0
    target = writing = trace_path
    if trace_path and model.spec.record.enabled:
        if not model.spec.record.signals:
            model.spec.record.signals.append(SignalSpec(None))
        channels = channels_from_record(model, sim.schedule.out_buffers)
        if Path(trace_path).exists():
            writing = sibling(trace_path, "partial")
        try:
            rec = open_trace(writing, model, channels, process=process, argv=argv,
                             overrides=overrides)
        except BaseException:
            if session is not None:
                session.close()
            raise
        n_channels = len(channels)
        sim.add_recorder(rec)
        if checkpoint is not None:
            rec.add_metadata("checkpoint", checkpoint.metadata())
    if session is not None:
        session.attach()
    bar = _progress_bar(model, progress)
    stop = {"signal": None}
    restore = _install_stop_handlers(sim, stop) if handle_signals else None
    result = None
    failure: BaseException | None = None
    ending: dict[str, str] = {}
    try:
        try:
            result = sim.run(progress=bar.update if bar else None)
        except OSError as exc:   # the inline writer (process=False) on a full disk
            if exc.errno != errno.ENOSPC or rec is None:
                raise
            raise RunError(disk_full_message(writing)) from None
        if rec is not None and not result.completed and stop["signal"]:
            rec.log(int(round(result.t_end / model.spec.simulation.step)) * rec.step_ns,
                    "warning", "master", f"stopped by {stop['signal']} at t={result.t_end:g} s")
        ending = {"reason": "completed" if result.completed else
                  f"stopped by signal {stop['signal']}" if stop["signal"] else result.reason,
                  "time_reached": repr(result.t_end), "steps": str(result.steps)}
    except RunError as exc:
        failure = exc
        ending = {"reason": f"failed: {exc}", "time_reached": repr(exc.time or 0.0)}
        if rec is not None:
            t_ns = int(round((exc.time or 0.0) * 1e9))
            rec.log(t_ns, "error", exc.block or "master", str(exc))
        raise
    except KeyboardInterrupt:
        ending = {"reason": "stopped by signal SIGINT (twice)"}
        raise
    except BaseException as exc:
        failure = exc
        ending = {"reason": f"failed: {type(exc).__name__}: {exc}"}
        raise
    finally:
        if session is not None:
            session.close()
        if restore:
            restore()
        if bar is not None:
            bar.close()
        if rec is not None:
            try:
                n_channels = _finish_trace(rec, model, ending, result, n_channels)
            except BaseException as exc:   # the writer failed while finishing
                failure, ending = exc, {"reason": f"failed: {exc}"}
                raise
            finally:
                if writing != target:
                    trace_path = _settle(writing, target, ending.get("reason", "failed"),
                                         failure)
    return RunSummary(model, result, trace_path if rec else None, n_channels,
                      getattr(sim, "stop_signal", None), getattr(sim, "compile_time", 0.0))


def make_simulation(model: Model, every: int = 1, announce: bool = True) -> Simulation:
    """The master for ``simulation.mode``: interpreted, or compiled (auto / accelerated;
    ``announce``: print the compile time)."""
    mode = model.spec.simulation.mode
    if mode == "interpreted":
        return Simulation(model, record_every=every)
    from .accel import AcceleratedSimulation
    return AcceleratedSimulation(model, record_every=every, mode=mode, announce=announce)


def sibling(path: str, what: str) -> str:
    """``traces/a.mcap`` -> ``traces/a.<what>.mcap`` (same folder: the rename stays atomic)."""
    p = Path(path)
    stem = p.name[:-len(".mcap")] if p.name.endswith(".mcap") else p.name
    return str(p.with_name(f"{stem}.{what}.mcap"))


def _finish_trace(rec: Recorder, model: Model, ending: dict, result, n_channels: int) -> int:
    """The ``stop`` and ``timing`` metadata, then the summary; the channels really written."""
    try:
        rec.add_metadata("stop", ending or {"reason": "failed"})
        rec.add_metadata("timing", _timings(model, result))
    except Exception:
        pass   # a lost writer: reported by finish() below
    try:
        stats = rec.finish()
    except OSError as exc:   # the inline writer on a full disk
        if exc.errno != errno.ENOSPC:
            raise
        raise RunError(disk_full_message(rec.path)) from None
    return len(stats.get("topics") or {}) or n_channels


def _timings(model: Model, result) -> dict[str, str]:
    """Wall-clock figures (never in messages): the run's, and each block's ``timings()``."""
    out = {}
    if result is not None:
        out["wall_time_s"] = f"{result.wall_time:.6f}"
    for name, node in model.nodes.items():
        fn = getattr(node.block, "timings", None)
        if callable(fn):
            try:
                for k, v in fn().items():
                    out[f"{name}.{k}"] = f"{float(v):.6f}"
            except Exception:
                pass
    return out


def _settle(writing: str, target: str, reason: str, failure: BaseException | None) -> str:
    """Put the new trace in place: over ``target`` if the run completed, else beside it."""
    if reason == "completed":
        os.replace(writing, target)
        return target
    kept = sibling(target, "stopped" if reason.startswith("stopped") else "failed")
    os.replace(writing, kept)
    note = f"; the previous {target} is kept, this run's trace is {kept}"
    if isinstance(failure, RunError) and failure.args:   # said in the error's one line
        failure.args = (str(failure.args[0]) + note,) + failure.args[1:]
    elif isinstance(failure, DiagramError) and failure.problems:
        last = failure.problems[-1]   # Problem is frozen: replace it with the note added
        failure.problems[-1] = dataclasses.replace(last, message=last.message + note)
    else:
        print(f"cosim: the run did not complete{note}", file=sys.stderr)
    return kept


def open_trace(path: str, model: Model, channels: list[Channel], *,
               process: bool = True, argv: list[str] | None = None,
               overrides: list[str] | None = None) -> Recorder:
    """A Recorder writing ``channels`` to the MCAP file ``path``, with the run's metadata
    (command line, overrides), the diagram files and the resolved diagram attached."""
    spec = model.spec
    attachments = [(Path(f).name, "application/yaml", text.encode("utf-8"))
                   for f, text in spec.texts.items()]
    resolved = _resolved_yaml(spec.file, overrides)
    if resolved is not None:
        stem = Path(spec.file).stem
        attachments.append((f"{stem}.resolved.yaml", "application/yaml", resolved.encode("utf-8")))
    meta = run_metadata(model)
    meta["argv"] = json.dumps(list(argv)) if argv is not None else "(Python API)"
    meta["overrides"] = json.dumps(list(overrides or []))
    try:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        return Recorder(path, channels, int(round(spec.simulation.step * 1e9)),
                        metadata={"run": meta}, attachments=attachments,
                        chunk_size=spec.record.chunk_size, process=process)
    except OSError as exc:
        raise DiagramError(Problem(f"cannot write the trace {path}: {exc.strerror or exc}",
                                   hint="check the -o path")) from None


def _resolved_yaml(file: str, overrides: list[str] | None) -> str | None:
    """The diagram with ``extends`` merged and the overrides applied, as YAML (None when the
    diagram was not read from a file)."""
    if not Path(file).is_file():
        return None
    import yaml
    try:
        return yaml.safe_dump(load_merged(file, list(overrides or [])), sort_keys=False,
                              allow_unicode=True)
    except Exception:   # already checked by load(); never fail a run over the attachment
        return None


def _progress_bar(model: Model, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm
    return tqdm(total=model.n_steps + 1, unit="step", unit_scale=True, file=sys.stderr,
                desc=model.spec.name, leave=False, dynamic_ncols=True)


def _install_stop_handlers(sim: Simulation, stop: dict):
    if threading.current_thread() is not threading.main_thread():
        return None
    hits = {"n": 0}

    def handler(signum, frame):
        hits["n"] += 1
        stop["signal"] = signal.Signals(signum).name
        if hits["n"] > 1:
            raise KeyboardInterrupt
        sim.stop_signal = signum  # the CLI exits 128 + signum (130 Ctrl-C, 143 SIGTERM)
        sim.request_stop()
    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}

    def restore():
        for s, h in old.items():
            signal.signal(s, h)
    return restore
