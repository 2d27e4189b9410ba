"""``cosim linearize``: a linear model dx = A dx + B du, dy = C dx + D du of a diagram at time T.

The diagram runs to T with the interpreted step loop (:meth:`Simulation.run_to`). There, with
the discrete blocks' outputs held (the linearisation is of the continuous part, see
docs/linearisation.md), A, B, C, D are central finite differences of the state derivatives
and of the chosen output ports with respect to the continuous states and the chosen input
ports. Each variable v moves by ``max(rel_step * |v|, abs_step)``.

An input port is perturbed where it enters its block: the block's own copy of the signal
moves, the block driving it and the block's other consumers do not.
"""
from __future__ import annotations

import dataclasses
import math
import os
import re
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .diagram import DiagramSpec, load
from .elaborate import elaborate
from .errors import DiagramError, InputError, Location, Problem, RunError
from .master import Simulation, StopRun
from .model import Model, Node

REL_STEP = 1e-5
"""Default relative perturbation of a state or input."""
ABS_STEP = 1e-5
"""Default floor of the perturbation (for variables near zero)."""
_RANK_TOL = 1e-9
"""Relative size below which a singular value of A counts as zero (for the DC gain)."""
_PORT = re.compile(r"^([^.\[\]]+)\.([^.\[\]]+)(?:\[(\d+)\])?$")


@dataclass
class LinearModel:
    """A, B, C, D at time ``t`` with the names of states, inputs and outputs."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: list[str]
    inputs: list[str]
    outputs: list[str]
    t: float
    rel_step: float = REL_STEP
    abs_step: float = ABS_STEP

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A, sorted by real part then imaginary part."""
        ev = np.linalg.eigvals(self.A) if self.A.size else np.zeros(0, complex)
        return np.array(sorted(ev, key=lambda z: (round(z.real, 12), z.imag)))

    def dc_gain(self) -> np.ndarray:
        """The steady-state response to a unit step, D - C A^-1 B (outputs x inputs).

        With A singular (integrators) an entry is finite when the output does not see the
        integrators the input drives, C_i N W^T B_j = 0 (N, W: right and left null vectors of
        A, W^T N = I), and is then taken over the rest of the state space; inf otherwise."""
        A, B, C, D = self.A, self.B, self.C, self.D
        if not A.size:
            return D.copy()
        from scipy.linalg import null_space
        N, W = null_space(A, rcond=_RANK_TOL), null_space(A.T, rcond=_RANK_TOL)
        if not N.shape[1]:
            return D - C @ np.linalg.solve(A, B)
        M = W.T @ N
        if N.shape[1] != W.shape[1] or np.linalg.cond(M) > 1 / _RANK_TOL:
            return np.full(D.shape, math.inf)    # a chain of integrators: the response grows
        N = N @ np.linalg.inv(M)
        P = np.eye(len(A)) - N @ W.T             # projection onto the non-integrating part
        z = P @ np.linalg.lstsq(A, P @ B, rcond=None)[0]
        gain = D - C @ z
        growth = C @ N @ (W.T @ B)
        scale = (1 + np.abs(C).max(axis=1, initial=0.0))[:, None] * (
            1 + np.abs(B).max(axis=0, initial=0.0))[None, :]
        gain[np.abs(growth) > _RANK_TOL * scale] = math.inf
        return gain

    def save(self, path: str | os.PathLike) -> None:
        """An ``.npz`` file with A, B, C, D, t and the names (states, inputs, outputs)."""
        np.savez(path, A=self.A, B=self.B, C=self.C, D=self.D, t=self.t,
                 states=np.array(self.states, dtype=str), inputs=np.array(self.inputs, dtype=str),
                 outputs=np.array(self.outputs, dtype=str),
                 steps=np.array([self.rel_step, self.abs_step]))

    def to_control(self):
        """The model as a python-control ``StateSpace`` (the optional extra ``control``);
        python-control refuses '.' in signal names, so ``plant.y`` becomes ``plant:y``."""
        import control

        def names(seq):
            return [n.replace(".", ":") for n in seq]
        return control.ss(self.A, self.B, self.C, self.D, states=names(self.states),
                          inputs=names(self.inputs), outputs=names(self.outputs))

    def text(self) -> str:
        """Sizes, perturbation, eigenvalues and DC gains, for ``cosim linearize``."""
        lines = [f"linearised at t = {self.t:.9g} s: {len(self.states)} states, "
                 f"{len(self.inputs)} inputs, {len(self.outputs)} outputs",
                 f"perturbation: max({self.rel_step:g} |v|, {self.abs_step:g}) per variable, "
                 "central differences", "eigenvalues of A:"]
        lines += [f"  {_complex(z)}" for z in self.eigenvalues()] or ["  (no states)"]
        if not (self.inputs and self.outputs):
            return "\n".join(lines + ["DC gains: none (choose --inputs and --outputs)"])
        gain = self.dc_gain()
        w = max([len(o) for o in self.outputs] + [6])
        lines.append("DC gains (rows: outputs, columns: inputs " + ", ".join(self.inputs) + "):")
        for name, row in zip(self.outputs, gain):
            lines.append(f"  {name:<{w}}  " + "  ".join(f"{g:11.4e}" for g in row))
        return "\n".join(lines)


def _complex(z: complex) -> str:
    if abs(z.imag) <= 1e-12 * max(1.0, abs(z.real)):
        return f"{z.real:.6g}"
    return f"{z.real:.6g} {'+' if z.imag >= 0 else '-'} {abs(z.imag):.6g}j"


def linear_model(*args, **kwargs) -> LinearModel:
    """:func:`linearize` under the name ``cosim.linear_model`` (``cosim.linearize`` is this
    module once imported)."""
    return linearize(*args, **kwargs)


class _Shifted(list):
    """An input list whose every write adds an offset: the perturbation of a port where it
    enters its block (the gathers that copy the driver's values in write through it)."""

    def __init__(self, values: list):
        super().__init__(values)
        self.base = list(values)
        self.offset = [0.0] * len(values)

    def __setitem__(self, i, v) -> None:
        if isinstance(i, slice):
            idx = range(*i.indices(len(self)))
            v = list(v)
            for j, val in zip(idx, v):
                self.base[j] = val
            super().__setitem__(i, [val + self.offset[j] for j, val in zip(idx, v)])
        else:
            self.base[i] = v
            super().__setitem__(i, v + self.offset[i])

    def shift(self, offset: Sequence[float]) -> None:
        self.offset[:] = offset
        super().__setitem__(slice(None), [b + o for b, o in zip(self.base, self.offset)])


def linearize(diagram: str | os.PathLike | DiagramSpec | Model, at: float,
              inputs: Sequence[str], outputs: Sequence[str], *, overrides: Sequence[str] = (),
              rel_step: float = REL_STEP, abs_step: float = ABS_STEP) -> LinearModel:
    """Run ``diagram`` to ``at`` [s] and linearise it there (see the module docstring).

    ``inputs``: input ports ``block.port`` (or one element, ``block.port[i]``, from 0);
    ``outputs``: output ports, named the same way. Raises
    DiagramError (bad input, one line each) for a port that is not an input / output, a time
    beyond the stop time, or an input entering a discrete block; InputError for a
    perturbation size that is not > 0.
    """
    _check_steps(rel_step, abs_step)
    model = diagram if isinstance(diagram, Model) else elaborate(
        load(diagram, list(overrides)) if not isinstance(diagram, DiagramSpec) else diagram)
    where = Location(model.spec.file) if model.spec.file else None
    ins, in_names = _ports(model, inputs, "input", where)
    outs, out_names = _ports(model, outputs, "output", where)
    k = _step_at(model, at)
    model = _unaliased(model, ins)
    sim = Simulation(model, generated=False)
    sim.plan.staged |= _continuous_ancestors(model, {n.name for n, _ in ins + outs})
    shifted = [_shift_input(sim, node, port) for node, port in ins]
    try:
        try:
            sim.run_to(k)
        except StopRun as exc:
            raise RunError(f"the run stopped at t={exc.t_end:.9g} s before reaching --at "
                           f"{at:g} s: {exc.reason}", block=exc.block) from None
        lin = _differences(sim, k * sim.h, shifted, ins, outs, rel_step, abs_step)
    finally:
        sim.terminate()
    return _selected(lin, in_names, out_names)


def _selected(lin: LinearModel, inputs: list[str], outputs: list[str]) -> LinearModel:
    """The columns of ``inputs`` and rows of ``outputs`` (elements asked for as ``p[i]``)."""
    iu = [lin.inputs.index(n) for n in inputs]
    iy = [lin.outputs.index(n) for n in outputs]
    return dataclasses.replace(lin, B=lin.B[:, iu], C=lin.C[iy], D=lin.D[np.ix_(iy, iu)],
                               inputs=inputs, outputs=outputs)


def _ports(model: Model, names: Sequence[str], kind: str, where
           ) -> tuple[list[tuple[Node, str]], list[str]]:
    """The distinct ports named (``block.port`` or ``block.port[i]``) and the element names
    asked for, in order."""
    ports: list[tuple[Node, str]] = []
    chosen: list[str] = []
    for name in names:
        node, port, elem = _port(model, name, kind, where)
        if all((n.name, p) != (node.name, port) for n, p in ports):
            ports.append((node, port))
        every = _names([(node, port)])
        chosen.extend(every if elem is None else [every[elem]])
    return ports, chosen


def _shift_input(sim: Simulation, node: Node, port: str) -> _Shifted:
    """Give ``node.port`` a :class:`_Shifted` list (before initialize, which may capture it).

    The step loop copies the drivers' values in when the block's output is due, which for an
    input read only by ``derivatives`` may be before its driver has run: the derivatives are
    wrapped to copy them in again first."""
    sch = sim.schedule
    lst = _Shifted(sch.in_buffers[(node.name, port)])
    sch.in_buffers[(node.name, port)] = lst
    setattr(node.block, port, lst)
    pairs = [(sch.out_buffers[(w.src, w.src_port)], list(zip(w.dst_idx, w.src_idx)))
             for w in sim.model.wires if (w.dst, w.dst_port) == (node.name, port)]
    if node.n_states and pairs:
        derivatives = node.block.derivatives

        def refreshed(t: float):
            for src, idx in pairs:
                for i, j in idx:
                    lst[i] = src[j]
            return derivatives(t)
        node.block.derivatives = refreshed
    return lst


def _port(model: Model, name: str, kind: str, where) -> tuple[Node, str, int | None]:
    """(node, port, element or None) of ``block.port[i]``, an input (kind "input") or output."""
    opt = f"--{kind}s {name}"
    m = _PORT.match(name)
    block, port, elem = (m.group(1), m.group(2), m.group(3)) if m else (name, "", None)
    node = model.nodes.get(block)
    if not m or node is None:
        raise DiagramError(Problem(f"{opt}: no block {block!r}" if m else
                                   f"{opt}: expected block.port or block.port[i]", where=where,
                                   hint=f"blocks: {', '.join(model.nodes)}"))
    own = node.inputs if kind == "input" else node.outputs
    other = node.outputs if kind == "input" else node.inputs
    if port not in own:
        what = (f"is an {'output' if kind == 'input' else 'input'} port, not an {kind} port"
                if port in other else f"is not a port of {node.type_name}")
        raise DiagramError(Problem(f"{opt}: {port!r} {what}", where=node.where, block=block,
                                   port=port, hint=f"its {kind}s: {', '.join(own) or 'none'}"))
    if kind == "input" and not node.continuous:
        raise DiagramError(Problem(
            f"{opt}: the port enters a discrete block, whose outputs the linearisation holds",
            where=node.where, block=block, port=port,
            hint="choose an input of a continuous-time block (docs/linearisation.md)"))
    size = (node.in_sizes if kind == "input" else node.out_sizes).get(port, 1)
    if elem is not None and not int(elem) < size:
        raise DiagramError(Problem(f"{opt}: element {elem} of a port of {size} element(s)",
                                   where=node.where, block=block, port=port,
                                   hint=f"elements are numbered 0 to {size - 1}"))
    return node, port, None if elem is None else int(elem)


def _step_at(model: Model, at: float) -> int:
    spec = model.spec
    stop = model.n_steps * spec.simulation.step
    where = spec.where("simulation", "stop_time") or spec.where("simulation") or (
        Location(spec.file) if spec.file else None)
    if not (math.isfinite(at) and 0.0 <= at <= stop * (1 + 1e-12)):
        raise DiagramError(Problem(f"--at {at:g} s is outside the run [0, {stop:g}] s",
                                   where=where, hint="raise simulation.stop_time "
                                   "(--set simulation.stop_time=...) or choose an earlier time"))
    return min(model.n_steps, int(round(at / model.spec.simulation.step)))


def _unaliased(model: Model, ins: list[tuple[Node, str]]) -> Model:
    """The model with the perturbed inputs given lists of their own (not their drivers')."""
    keys = {(n.name, p) for n, p in ins}
    wires = [dataclasses.replace(w, whole=False) if (w.dst, w.dst_port) in keys else w
             for w in model.wires]
    return dataclasses.replace(model, wires=wires)


def _continuous_ancestors(model: Model, names: set[str]) -> set[str]:
    """The named blocks and the continuous blocks they read from, through continuous blocks:
    what must be re-evaluated for their outputs to follow the states and inputs."""
    into: dict[str, list[str]] = {n: [] for n in model.nodes}
    for w in model.wires:
        into[w.dst].append(w.src)
    found: set[str] = set()
    stack = list(names)
    while stack:
        n = stack.pop()
        if n in found or not model.nodes[n].continuous:
            continue
        found.add(n)
        stack.extend(into[n])
    return found


def _differences(sim: Simulation, t: float, shifted: list, ins, outs,
                 rel_step: float, abs_step: float) -> LinearModel:
    sch = sim.schedule
    xs = [x for _, x in sch.states]
    derivs = [n.block.derivatives for n, _ in sch.states]
    minor = sch.minor
    out_bufs = [sim.buffer(n.name, p) for n, p in outs]
    x0 = np.array([v for x in xs for v in x], dtype=float)
    u0 = np.array([v for lst in shifted for v in lst.base], dtype=float)
    cuts = np.cumsum([0] + [len(x) for x in xs])
    ucuts = np.cumsum([0] + [len(s) for s in shifted])

    def evaluate(x: np.ndarray, du: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        for i, lst in enumerate(xs):
            lst[:] = x[cuts[i]:cuts[i + 1]].tolist()
        for i, lst in enumerate(shifted):
            lst.shift(du[ucuts[i]:ucuts[i + 1]].tolist())
        for f in minor:
            f(t)
        dx = [float(v) for d in derivs for v in d(t)]
        y = [float(v) for b in out_bufs for v in b]
        return np.array(dx), np.array(y)

    nx, nu = len(x0), len(u0)
    zero = np.zeros(nu)
    columns_x, columns_u = [], []
    for j in range(nx):
        h = max(rel_step * abs(x0[j]), abs_step)
        e = np.zeros(nx)
        e[j] = h
        columns_x.append(_central(evaluate, x0 + e, x0 - e, zero, zero, h))
    for j in range(nu):
        h = max(rel_step * abs(u0[j]), abs_step)
        e = np.zeros(nu)
        e[j] = h
        columns_u.append(_central(evaluate, x0, x0, e, -e, h))
    evaluate(x0, zero)  # leave the nominal point
    ny = sum(len(b) for b in out_bufs)
    A, C = _split_columns(columns_x, nx, ny)
    B, D = _split_columns(columns_u, nx, ny)
    names_x = [name for n, x in sch.states for name in _state_names(n, len(x))]
    return LinearModel(A, B, C, D, names_x, _names(ins), _names(outs), t, rel_step, abs_step)


def _central(evaluate, xp, xm, up, um, h) -> np.ndarray:
    fp, yp = evaluate(xp, up)
    fm, ym = evaluate(xm, um)
    return np.concatenate([fp - fm, yp - ym]) / (2.0 * h)


def _split_columns(cols: list, nx: int, ny: int) -> tuple[np.ndarray, np.ndarray]:
    if not cols:
        return np.zeros((nx, 0)), np.zeros((ny, 0))
    m = np.column_stack(cols)
    return m[:nx], m[nx:]


def _state_names(node: Node, n: int) -> list[str]:
    """``block.<name>`` from the block's optional ``state_names`` (a list or a method, as
    an FMU's), else ``block.x[i]``."""
    names = getattr(node.block, "state_names", None)
    names = names() if callable(names) else names
    if names is not None and len(names) == n:
        return [f"{node.name}.{s}" for s in names]
    return [f"{node.name}.x[{i}]" for i in range(n)]


def _names(ports) -> list[str]:
    """``block.port`` for a scalar port, ``block.port[i]`` (from 0) per element otherwise."""
    out = []
    for node, p in ports:
        size = (node.in_sizes if p in node.inputs else node.out_sizes).get(p, 1)
        out += [f"{node.name}.{p}"] if size == 1 else [f"{node.name}.{p}[{i}]" for i in range(size)]
    return out


def _check_steps(rel_step: float, abs_step: float) -> None:
    """Refuse perturbation sizes that are not positive and finite (InputError)."""
    for name, v in (("--rel-step", rel_step), ("--abs-step", abs_step)):
        if not (math.isfinite(v) and v > 0.0):
            raise InputError(f"{name} must be a finite number > 0, got {v!r}")
