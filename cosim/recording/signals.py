"""What a diagram records: the ``record:`` section resolved to output buffers and channels.

Each recorded output port becomes one channel ``/<block>/<port>`` whose JSON messages hold
one field per element (the port's element names, else ``value``), so Foxglove's Plot panel
can plot every scalar. ``as: pose2d`` / ``as: transform2d`` add Foxglove's PoseInFrame /
FrameTransform views of an [x, y, yaw] signal for the 3D panel.
"""
from __future__ import annotations

import platform
from dataclasses import dataclass, field
from typing import Any

from ..diagram import SignalSpec
from ..elaborate import Model
from ..errors import DiagramError, Problem


@dataclass
class RecordedSignal:
    topic: str
    block: str
    port: str
    buffers: list[list]
    fields: list[str]
    units: list[str]
    kind: str = "signal"
    options: dict[str, Any] = field(default_factory=dict)

    @property
    def size(self) -> int:
        return sum(len(b) for b in self.buffers)


def resolve_signals(model: Model, out_buffers: dict) -> list[RecordedSignal]:
    """Turn the record spec into RecordedSignals; raise DiagramError for unknown ports."""
    P: list[Problem] = []
    out: list[RecordedSignal] = []
    seen_topics: set[str] = set()
    for s in model.spec.record.signals:
        if s.signal is None:
            for name, node in model.nodes.items():
                for port in node.outputs:
                    _add(out, seen_topics, model, out_buffers, name, port, SignalSpec(None), P)
            continue
        ep = s.signal
        node = model.nodes.get(ep.block)
        if node is None or ep.port not in node.outputs:
            have = ", ".join(node.outputs) if node else ", ".join(model.nodes)
            P.append(Problem(f"cannot record {ep}: no such output", s.where, block=ep.block,
                             port=ep.port, hint=f"outputs: {have}"))
            continue
        _add(out, seen_topics, model, out_buffers, ep.block, ep.port, s, P)
    if P:
        raise DiagramError(P)
    return out


def _add(out, seen, model, bufs, block, port, s: SignalSpec, P) -> None:
    node = model.nodes[block]
    buf = bufs[(block, port)]
    decl = node.outputs[port]
    kind = s.kind
    topic = s.topic or f"/{block}/{port}" + ("" if kind == "signal" else f"/{kind}")
    if topic in seen:
        if s.signal is None:
            return
        P.append(Problem(f"topic {topic!r} recorded twice", s.where,
                         hint="give one of them its own topic:"))
        return
    seen.add(topic)
    n = len(buf)
    if kind in ("pose2d", "transform2d") and n < 3:
        P.append(Problem(f"'as: {kind}' needs a signal of at least 3 elements [x, y, yaw], "
                         f"{block}.{port} has {n}", s.where, block=block, port=port))
        return
    names = list(s.options.get("fields") or decl.elements)
    if len(names) != n:
        names = ["value"] if n == 1 else [f"value[{i}]" for i in range(n)]
    unit = decl.unit or ""
    opts = {k: v for k, v in s.options.items() if k != "fields"}
    out.append(RecordedSignal(topic, block, port, [buf], names, [unit] * n, kind, opts))


def run_metadata(model: Model, solver_extra: dict | None = None) -> dict[str, str]:
    """The metadata record written into every trace."""
    import mcap
    import numpy
    from .. import __version__
    sim = model.spec.simulation
    meta = {
        "diagram": model.spec.name,
        "file": model.spec.file,
        "seed": str(sim.seed),
        "step": repr(sim.step),
        "stop_time": repr(sim.stop_time),
        "solver": sim.solver,
        "wmr_cosim": __version__,
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "mcap": getattr(mcap, "__version__", "unknown"),
    }
    meta.update(solver_extra or {})
    return meta
