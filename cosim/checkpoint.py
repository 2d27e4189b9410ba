"""Checkpoint files: a run's :class:`~cosim.state.RunState` on disk (docs/checkpoints.md).

A checkpoint is a zip archive (stored, CRC-checked) holding ``header.json`` (format name
and version, cosim version, diagram, structure and parameter hashes, step, time),
``state.json`` (generator positions, declared block attributes), ``arrays.npz`` (float64
arrays, read without pickle) and ``blob/*`` (FMU states). :class:`Checkpointing` attaches
writing (``--checkpoint-every``) and restoring (``--resume``, ``--from``) to a Simulation.
"""
from __future__ import annotations

import io
import json
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import __version__
from .errors import InputError
from .state import RunState, capture, layout, parameters_hash, restore, structure_hash

FORMAT = "cosim-checkpoint"
VERSION = 1


def write(path: str | os.PathLike, model, st: RunState) -> int:
    """Write ``st`` (of ``model``'s run) to ``path`` atomically; returns its size in bytes."""
    h = model.spec.simulation.step
    header = {"format": FORMAT, "version": VERSION, "cosim": __version__,
              "diagram": model.spec.name, "structure": structure_hash(model),
              "parameters": parameters_hash(model), "seed": model.spec.simulation.seed,
              "step": st.step, "time": st.step * h}
    arrays = io.BytesIO()
    np.savez(arrays, **st.arrays)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_STORED) as z:
        z.writestr("header.json", json.dumps(header, indent=1))
        z.writestr("state.json", json.dumps(st.data))
        z.writestr("arrays.npz", arrays.getvalue())
        for key, blob in st.blobs.items():
            z.writestr(f"blob/{key}", blob)
    os.replace(tmp, path)
    return path.stat().st_size


def read(path: str | os.PathLike) -> tuple[dict, RunState]:
    """(header, state) of a checkpoint file; InputError (one line) if it is not one."""
    where = str(path)
    try:
        with zipfile.ZipFile(path) as z:
            header = json.loads(z.read("header.json"))
            _check_version(where, header)
            data = json.loads(z.read("state.json"))
            with np.load(io.BytesIO(z.read("arrays.npz")), allow_pickle=False) as npz:
                arrays = {k: npz[k] for k in npz.files}
            blobs = {n[len("blob/"):]: z.read(n) for n in z.namelist() if n.startswith("blob/")}
    except FileNotFoundError:
        raise InputError(f"{where}: no such checkpoint file; hint: checkpoints are written "
                         f"into <trace>.checkpoints/ by --checkpoint-every") from None
    except InputError:
        raise
    except (zipfile.BadZipFile, KeyError, ValueError, OSError, EOFError) as exc:
        raise InputError(f"{where}: not a readable checkpoint (corrupted or truncated: "
                         f"{exc}); hint: use a file written by cosim run --checkpoint-every"
                         ) from None
    return header, RunState(int(header["step"]), arrays, data, blobs)


def _check_version(where: str, header) -> None:
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise InputError(f"{where}: not a cosim checkpoint (no '{FORMAT}' header); hint: use a "
                         f"file written by cosim run --checkpoint-every")
    if header.get("version") != VERSION or not isinstance(header.get("step"), int):
        raise InputError(f"{where}: checkpoint format version {header.get('version')!r} "
                         f"(written by cosim {header.get('cosim')}), this cosim reads version "
                         f"{VERSION}; hint: resume it with the cosim version that wrote it")


def check_fits(where: str, header: dict, model, *, same_parameters: bool) -> None:
    """Refuse a checkpoint of another diagram (and, for resume, other parameters)."""
    if header.get("structure") != structure_hash(model):
        raise InputError(f"{where}: a checkpoint of diagram '{header.get('diagram')}' with "
                         f"another structure than '{model.spec.name}' (blocks, wires, step or "
                         f"solver differ); hint: use a checkpoint of this diagram")
    if same_parameters and header.get("parameters") != parameters_hash(model):
        raise InputError(f"{where}: the parameters (or stop time) differ from the run that "
                         f"wrote this checkpoint; hint: --resume needs the same --set "
                         f"overrides, use --from CHECKPOINT to start a new run from it")


def refusals(model) -> list[str]:
    """One line per block whose state cannot be saved (``state_refusal()``) and per mode."""
    out = []
    if model.spec.simulation.mode != "interpreted":
        out.append(f"simulation.mode {model.spec.simulation.mode}: checkpoints need "
                   f"simulation.mode: interpreted (the accelerated loop keeps its state in "
                   f"compiled arrays; not supported yet)")
    isolated = model.spec.simulation.fmu_isolation == "process"
    for name, node in model.nodes.items():
        why = getattr(node.block, "state_refusal", None)
        if isolated and callable(why):
            out.append(f"block '{name}': simulation.fmu_isolation: process runs FMUs in "
                       f"separate processes; checkpoints need them in-process")
        text = why() if callable(why) else None
        if text:
            out.append(f"block '{name}': {text}")
    return out


@dataclass
class Checkpointing:
    """What a run does with checkpoints: ``every`` (simulated seconds, 0: none) into
    ``folder``; ``start`` (a checkpoint file) resumed (``resume``) or started from."""

    every: float = 0.0
    folder: str | None = None
    start: str | None = None
    resume: bool = True
    written: list | None = None   # (path, size) of each checkpoint written

    def attach(self, model, sim) -> None:
        """Check everything that can be checked before the run, then hook into ``sim``."""
        problems = refusals(model)
        if problems:
            raise InputError(f"cannot checkpoint: {problems[0]}; hint: drop --checkpoint-every"
                             f"/--resume/--from or change that block")
        self.written = []
        if self.start is not None:
            header, st = read(self.start)
            check_fits(self.start, header, model, same_parameters=self.resume)
            if st.step > model.n_steps:
                raise InputError(f"{self.start}: the checkpoint is at t={header['time']:g} s, "
                                 f"after the stop time; hint: raise --stop-time")
            self._seed = header.get("seed")
            sim.restore = lambda s: self._restore(s, st)
        if self.every:
            n = max(1, int(round(self.every / model.spec.simulation.step)))
            folder = Path(self.folder or "checkpoints")

            def at_boundary(k: int) -> None:
                path = folder / f"t{k * sim.h:.6g}s.ckpt"
                self.written.append((str(path), write(path, model, capture(sim, k))))
            sim.boundary = (n, at_boundary)

    def metadata(self) -> dict[str, str]:
        """For the trace's ``checkpoint`` metadata record."""
        out = {"every_s": repr(self.every)} if self.every else {}
        if self.start:
            out.update({"resume" if self.resume else "from": self.start})
        return out

    def _restore(self, sim, st: RunState) -> int:
        if layout(capture(sim, st.step)) != layout(st):
            raise InputError(f"{self.start}: the saved state does not fit this diagram's blocks "
                             f"(another block version?); hint: use a checkpoint of this diagram")
        return restore(sim, st, random=self.resume or self._seed == sim.spec.simulation.seed)
