"""One run of a sweep, as a worker runs it: load, run, read the trace back, evaluate metrics.

Only the public API runs and reads diagrams (``cosim.load``, ``cosim.run``,
``cosim.recording.read_signals``). A :class:`Bundle` carries the diagram, the files it
extends and the files its blocks name (FMUs, maps) to a worker on another machine; the
worker writes it once into a temporary folder, keeping the relative layout, and runs the
diagram from there. FMUs (files, or the FMU built from an FMU source folder) are unpacked
once per worker process and stay unpacked for its later runs (the worker holds a reference
to the unpacked folder). Its runs reuse FMU instances
(``cosim.fmu.api.reusing``): an FMU's binary is loaded and instantiated once per worker,
and between runs the component is reset (fmiReset) instead of freed.
"""
from __future__ import annotations

import contextlib
import hashlib
import math
import os
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import cosim
from cosim.recording import read_signals

from .metrics import Metric, check_signal

MAX_BUNDLE_BYTES = 512 << 20


@dataclass(frozen=True)
class Bundle:
    """Files by path relative to a common root; ``diagram`` is the diagram's relative path."""

    diagram: str
    files: dict[str, bytes]
    digest: str


@dataclass(frozen=True)
class Task:
    index: int
    diagram: str                       # path on this machine (ignored when a bundle is given)
    overrides: tuple[str, ...]
    metrics: tuple[Metric, ...]
    trace: str | None = None           # keep the trace here (local workers)
    return_trace: bool = False         # send the trace's bytes back (remote workers)
    start_from: str | None = None      # a checkpoint the run starts from (``from:``)


@dataclass
class Outcome:
    index: int
    seed: int | None = None
    metrics: dict[str, float] = field(default_factory=dict)
    status: str = "ok"
    error: str = ""
    wall: float = 0.0
    trace_bytes: bytes | None = None


def input_files(diagram_path: str) -> list[Path]:
    """The diagram, every file it extends, its ``modules:`` files, and every existing file a
    block parameter names (relative to the diagram's folders): what a remote worker needs."""
    spec = cosim.load(diagram_path)
    files = [Path(f) for f in spec.texts] + [m.path for m in spec.modules if m.path]
    folders = list(dict.fromkeys(Path(f).parent for f in spec.texts))
    for bs in spec.blocks.values():
        for value in bs.params.values():
            if not isinstance(value, str) or not value or len(value) > 4096:
                continue
            for d in folders:
                p = d / value
                if p.is_file():
                    files.append(p)
                elif p.is_dir():
                    files += sorted(q for q in p.rglob("*") if q.is_file())
    return list(dict.fromkeys(Path(os.path.abspath(f)) for f in files))


def make_bundle(diagram_path: str) -> Bundle:
    files = input_files(diagram_path)
    root = Path(os.path.commonpath([str(f.parent) for f in files]))
    content, total = {}, 0
    h = hashlib.sha256()
    for f in sorted(files):
        data = f.read_bytes()
        total += len(data)
        if total > MAX_BUNDLE_BYTES:
            raise cosim.InputError(f"the diagram's files exceed {MAX_BUNDLE_BYTES >> 20} MiB; "
                                   "run on a shared file system instead")
        rel = f.relative_to(root).as_posix()
        content[rel] = data
        h.update(rel.encode() + b"\0" + hashlib.sha256(data).digest())
    rel_diagram = Path(os.path.abspath(diagram_path)).relative_to(root).as_posix()
    return Bundle(rel_diagram, content, h.hexdigest()[:16])


_materialized: dict[str, Path] = {}
_kept_fmus: set[str] = set()


def materialize(bundle: Bundle) -> Path:
    """Write the bundle once per worker process; the diagram's path there."""
    folder = _materialized.get(bundle.digest)
    if folder is None or not folder.is_dir():
        folder = Path(tempfile.mkdtemp(prefix=f"cosim-sweep-{bundle.digest}-"))
        for rel, data in bundle.files.items():
            p = folder / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data)
        _materialized[bundle.digest] = folder
    return folder / bundle.diagram


def _keep_fmus_unpacked(spec) -> None:
    """Hold one reference per FMU file (or the FMU built from an FMU source folder) so its
    unpacked folder outlives each run."""
    try:
        from cosim.fmu.build import ensure_built, is_source_folder
        from cosim.fmu.unpack import acquire
    except ImportError:
        return
    folders = {Path(f).parent for f in spec.texts}
    for bs in spec.blocks.values():
        version = str(bs.params.get("fmi_version", "auto")).strip()
        version = {"2": "2.0", "3": "3.0"}.get(version, version)
        for value in bs.params.values():
            if not isinstance(value, str) or not value or len(value) > 4096:
                continue
            for d in folders:
                p = (d / value).resolve()
                try:
                    if p.is_dir() and is_source_folder(p):
                        p = ensure_built(p, None if version == "auto" else version)
                    elif not (p.is_file() and p.suffix == ".fmu"):
                        continue
                    if str(p) not in _kept_fmus:
                        acquire(p)
                        _kept_fmus.add(str(p))
                except Exception:  # noqa: BLE001 - the run itself reports a bad FMU
                    continue


def _fmu_reuse():
    try:
        from cosim.fmu.api import reusing
    except ImportError:               # no fmpy: no FMU can run anyway
        return contextlib.nullcontext()
    return reusing()


def _line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def run_task(task: Task, bundle: Bundle | None = None) -> Outcome:
    """Run one task; never raises for a failed run (the outcome says why)."""
    t0 = time.perf_counter()
    out = Outcome(task.index)
    diagram = str(materialize(bundle)) if bundle is not None else task.diagram
    tmp = None
    try:
        spec = cosim.load(diagram, list(task.overrides))
        out.seed = spec.simulation.seed
        _keep_fmus_unpacked(spec)
        if task.trace:
            trace = task.trace
            Path(trace).parent.mkdir(parents=True, exist_ok=True)
        else:
            # a fresh folder, not a pre-created file: the engine then writes the trace in
            # place (no .partial/.failed siblings left behind, no temp path in the error)
            tmp = tempfile.mkdtemp(prefix="cosim-sweep-")
            trace = os.path.join(tmp, "run.mcap")
        try:
            with _fmu_reuse():
                summary = cosim.run(spec, trace=trace, writer="inline",
                                    start_from=task.start_from)
            if not summary.result.completed:
                out.status, out.error = "incomplete", f"stopped at t = {summary.result.t_end:g} s"
        except cosim.RunError as exc:
            out.status, out.error = "failed", _line(exc)
        if out.status == "ok":
            out.metrics = metrics_from_trace(trace, task.metrics)
        if task.return_trace:
            out.trace_bytes = Path(trace).read_bytes()
    except cosim.CosimError as exc:
        out.status, out.error = "error", _line(exc)
    except Exception as exc:  # noqa: BLE001 - a bug in a block: recorded in its row
        out.status, out.error = "error", f"{type(exc).__name__}: {_line(exc)}"
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)
    if out.status != "ok":
        out.metrics = {m.name: math.nan for m in task.metrics}
    out.wall = time.perf_counter() - t0
    return out


def metrics_from_trace(trace: str, metrics) -> dict[str, float]:
    names = sorted({n for m in metrics for r in m.signals for n in r.prefixes()})
    raw = read_signals(trace, names)
    by_name = {f"{s.block}.{s.port}": s for s in raw.values()}
    out = {}
    for m in metrics:
        for ref in m.signals:
            why = check_signal(ref, by_name)
            if why:
                raise cosim.TraceError(f"metric {m.name}: {why}")
        out[m.name] = m.evaluate(by_name)
    return out
