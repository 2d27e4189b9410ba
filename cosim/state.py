"""The complete state of a running :class:`~cosim.master.Simulation` as one object.

:func:`capture` reads it between two major steps, :func:`restore` writes it into a freshly
initialized Simulation of the same diagram (docs/checkpoints.md):

- ``step``: the next major step to run (t = step * h);
- every output list and copied input list (held outputs, delays' memory);
- the continuous states (``schedule.states``);
- each block's random generator position (``ctx.rng.bit_generator.state``) and what it
  drew ahead, the attributes named in ``Block.random_attrs``;
- each algebraic loop solver's carried Jacobian (``LoopSolver.get_state``);
- per block: the kernel's discrete state ``z`` of a kernel block (nothing to declare), the
  attributes named in ``Block.state_attrs`` (``"kf.P"``: an attribute of an attribute),
  and what ``get_state()`` returns for a block with ``get_state()``/``set_state(value)``
  (an FMU's serialized state). A block whose kernel runs holds its state in ``z``; the
  attributes it still declares are then saved and restored unused (skipped when absent).

Attribute values are numbers, strings, lists, tuples, dicts, numpy arrays, bytes or objects
with their own ``get_state()``/``set_state()``; lists and arrays are restored in place (a
task may hold them). The value is plain data: JSON for numbers (exact: ``repr`` round
trips), float64 arrays, byte blobs.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np



@dataclass
class RunState:
    step: int
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    data: dict[str, Any] = field(default_factory=dict)       # JSON-able
    blobs: dict[str, bytes] = field(default_factory=dict)


class _Codec:
    """Encodes attribute values into (JSON, arrays, blobs) under a key prefix, and back."""

    def __init__(self, state: RunState):
        self.s = state

    def encode(self, key: str, v: Any) -> Any:
        if isinstance(v, np.ndarray):
            self.s.arrays[key] = np.array(v, copy=True)
            return {"__array__": key}
        if isinstance(v, (bytes, bytearray)):
            self.s.blobs[key] = bytes(v)
            return {"__bytes__": key}
        if isinstance(v, np.generic):
            return v.item()
        if v is None or isinstance(v, (bool, int, float, str)):
            return v
        if isinstance(v, (list, tuple)):
            return [self.encode(f"{key}.{i}", e) for i, e in enumerate(v)]
        if isinstance(v, dict):
            return {"__dict__": [[self.encode(f"{key}.k{i}", k), self.encode(f"{key}.{i}", e)]
                                 for i, (k, e) in enumerate(v.items())]}
        if callable(getattr(v, "get_state", None)):
            return {"__object__": self.encode(key, v.get_state())}
        raise TypeError(f"cannot save a {type(v).__name__} ({key})")

    def decode(self, v: Any) -> Any:
        if isinstance(v, list):
            return [self.decode(e) for e in v]
        if isinstance(v, dict):
            if "__array__" in v:
                return self.s.arrays[v["__array__"]]
            if "__bytes__" in v:
                return self.s.blobs[v["__bytes__"]]
            if "__dict__" in v:
                return {_hashable(self.decode(k)): self.decode(e) for k, e in v["__dict__"]}
            if "__object__" in v:
                return _Wrapped(self.decode(v["__object__"]))
        return v


@dataclass
class _Wrapped:
    value: Any


def _hashable(k):
    return tuple(_hashable(e) for e in k) if isinstance(k, list) else k


def _assign(obj, attr: str, value) -> None:
    """Set ``obj.attr`` to ``value``, in place for lists, arrays and stateful objects."""
    cur = getattr(obj, attr, None)
    if isinstance(value, _Wrapped):
        cur.set_state(_unwrap(value.value))
    elif isinstance(cur, list) and isinstance(value, list):
        cur[:] = _unwrap(value)
    elif isinstance(cur, np.ndarray) and np.shape(value) == cur.shape:
        cur[...] = value
    elif isinstance(cur, tuple) and isinstance(value, list):
        setattr(obj, attr, tuple(_unwrap(value)))
    else:
        setattr(obj, attr, _unwrap(value))


def _unwrap(v):
    if isinstance(v, _Wrapped):
        return v.value
    if isinstance(v, list):
        return [_unwrap(e) for e in v]
    return v


def _owner(block, attr: str):
    """(object, name) of a declared attribute: ``"kf.P"`` is ``P`` of ``block.kf``."""
    *path, name = attr.split(".")
    obj = block
    for part in path:
        obj = getattr(obj, part)
    return obj, name


def capture(sim, step: int) -> RunState:
    """The state of ``sim`` before major step ``step`` (between two chunks)."""
    st = RunState(int(step))
    sch = sim.schedule
    for (b, p), buf in sch.out_buffers.items():
        st.arrays[f"out/{b}.{p}"] = np.array(buf, dtype=np.float64)
    for (b, p), buf in sch.in_buffers.items():
        st.arrays[f"in/{b}.{p}"] = np.array(buf, dtype=np.float64)
    for node, x in sch.states:
        st.arrays[f"x/{node.name}"] = np.array(x, dtype=np.float64)
    codec = _Codec(st)
    rng, blocks = {}, {}
    for name, node in sim.model.nodes.items():
        ctx = sim.contexts.get(name)
        if ctx is not None and ctx.rng is not None:
            rng[name] = ctx.rng.bit_generator.state
        block = node.block
        if block.kernel_data() is not None:
            st.arrays[f"z/{name}"] = np.array(block.kernel_data()[1], dtype=np.float64)
        kernel = block.kernel_data() is not None   # the kernel path wins: z holds its state
        entry = {a: codec.encode(f"attr/{name}.{a}", getattr(*_owner(block, a)))
                 for a in _declared(block) if not kernel or _exists(block, a)}
        if callable(getattr(block, "get_state", None)):
            entry["__get_state__"] = codec.encode(f"own/{name}", block.get_state())
        if entry:
            blocks[name] = entry
    loops = [codec.encode(f"loop/{i}", lp.get_state()) for i, lp in enumerate(sch.loops)]
    st.data = {"rng": rng, "blocks": blocks, "loops": loops}
    return st


def _exists(block, attr: str) -> bool:
    try:
        obj, name = _owner(block, attr)
    except AttributeError:
        return False
    return hasattr(obj, name)


def _declared(block) -> tuple[str, ...]:
    return tuple(getattr(block, "state_attrs", ())) + tuple(getattr(block, "random_attrs", ()))


def restore(sim, st: RunState, random: bool = True) -> int:
    """Write ``st`` into ``sim`` (initialized, same structure); returns the step to run.
    ``random=False`` keeps the generators and ``random_attrs`` as ``sim``'s initialize left
    them (a run from a checkpoint with another seed: fresh random streams)."""
    sch = sim.schedule
    for prefix, bufs in (("out", sch.out_buffers), ("in", sch.in_buffers)):
        for (b, p), buf in bufs.items():
            buf[:] = st.arrays[f"{prefix}/{b}.{p}"].tolist()
    for node, x in sch.states:
        x[:] = st.arrays[f"x/{node.name}"].tolist()
    codec = _Codec(st)
    for name, gen_state in st.data.get("rng", {}).items() if random else ():
        sim.contexts[name].rng.bit_generator.state = gen_state
    for lp, saved in zip(sch.loops, st.data.get("loops", [])):
        lp.set_state(_unwrap(codec.decode(saved)))
    blocks = st.data.get("blocks", {})
    for name, node in sim.model.nodes.items():
        block = node.block
        if block.kernel_data() is not None:
            block.kernel_data()[1][:] = st.arrays[f"z/{name}"].tolist()
        entry = blocks.get(name, {})
        for a in _declared(block) if random else getattr(block, "state_attrs", ()):
            if a in entry or block.kernel_data() is None:
                _assign(*_owner(block, a), codec.decode(entry[a]))
        if callable(getattr(block, "get_state", None)):
            block.set_state(_unwrap(codec.decode(entry["__get_state__"])))
    return st.step


def layout(st: RunState) -> list:
    """What a state holds, without values: array names and shapes, block entries."""
    return [sorted((k, list(v.shape)) for k, v in st.arrays.items()),
            sorted(st.data.get("rng", {})), len(st.data.get("loops", [])),
            sorted((b, sorted(e)) for b, e in st.data.get("blocks", {}).items())]


def structure_hash(model) -> str:
    """A hash of the diagram's structure: blocks (name, type, ports and sizes, period,
    states), wires, step and solver."""
    sim = model.spec.simulation
    nodes = [[n.name, n.type_name, sorted(n.in_sizes.items()), sorted(n.out_sizes.items()),
              n.period, n.offset, n.n_states] for n in model.nodes.values()]
    wires = sorted([w.src, w.src_port, list(w.src_idx), w.dst, w.dst_port, list(w.dst_idx)]
                   for w in model.wires)    # not where they are written: any path resolves
    return _digest([nodes, wires, repr(sim.step), sim.solver])


def parameters_hash(model) -> str:
    """A hash of the resolved parameters: diagram parameters, every block's, stop time, seed."""
    spec = model.spec
    return _digest([spec.parameters, {n: b.params for n, b in spec.blocks.items()},
                    repr(spec.simulation.stop_time), spec.simulation.seed])


def _digest(obj) -> str:
    text = json.dumps(obj, sort_keys=True, default=repr, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()
