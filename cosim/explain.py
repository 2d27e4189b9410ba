"""``cosim explain`` / ``cosim validate --schedule``: execution order and one-step delays."""
from __future__ import annotations

import os

from .model import Model
from .schedule import compile_plan


def _rate(node, h: float) -> str:
    if node.continuous:
        return "continuous" + (f", {node.n_states} states" if node.n_states else "")
    off = f" offset {node.offset * h:g} s" if node.offset else ""
    return f"discrete every {node.period * h:g} s{off}"


def explain(model: Model) -> str:
    plan = compile_plan(model)  # order, rates and delays; no block is touched
    h = model.spec.simulation.step
    lines = [f"diagram {model.spec.name}: step {h:g} s, {model.n_steps} steps, solver "
             f"{model.spec.simulation.solver}", "execution order (each major step):"]
    i = 1
    for unit in plan.order:
        if isinstance(unit, str):
            n = model.nodes[unit]
            lines.append(f"  {i:2d}. {unit} ({n.type_name}; {_rate(n, h)})")
        else:
            lines.append(f"  {i:2d}. algebraic loop solved each step: {', '.join(unit.blocks)}")
            for m in unit.blocks:
                n = model.nodes[m]
                lines.append(f"        {m} ({n.type_name}; {_rate(n, h)})")
        i += 1
    upd = [n.name for n in model.nodes.values() if n.has_update]
    if upd:
        lines.append("then discrete updates: " + ", ".join(upd))
    states = [n for n in model.nodes.values() if n.n_states]
    if states:
        staged = [n for n in model.nodes if n in plan.staged]
        lines.append("then integration of " + ", ".join(f"{n.name} ({n.n_states} states)"
                                                        for n in states)
                     + "; re-evaluated at each solver stage: " + ", ".join(staged))
    lines.extend(hierarchy(model.spec))
    lines.append("one-step delays and held signals:")
    if plan.delays:
        lines.extend(f"  - {d}" for d in plan.delays)
    else:
        lines.append("  none: every signal is used at the time it is computed")
    return "\n".join(lines)


def hierarchy(spec) -> list[str]:
    """The included sub-diagrams as an indented tree (nothing for a flat diagram)."""
    if not spec.subsystems:
        return []
    out = ["subsystems (flattened; blocks named path.block):"]
    for path, info in sorted(spec.subsystems.items()):
        depth = path.count(".")
        blocks = [b for b in spec.blocks if b.startswith(path + ".")
                  and "." not in b[len(path) + 1:]]
        ins = ", ".join(info.inports) or "none"
        outs = ", ".join(info.outports) or "none"
        out.append(f"  {'  ' * depth}{path} ({info.type}: {_rel(info.file)}; in: {ins}; out: {outs})"
                   + (f": {', '.join(b[len(path) + 1:] for b in blocks)}" if blocks else ""))
    return out


def _rel(file: str) -> str:
    try:
        return os.path.relpath(file)
    except ValueError:   # another drive (Windows)
        return file
