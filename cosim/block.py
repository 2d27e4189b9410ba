"""The block contract: what every block (Python or FMU) declares and implements.

A block class declares, as class attributes:

- ``inputs`` / ``outputs``: tuples of :class:`Port` (name, size, unit, feedthrough);
- ``params``: a tuple of :class:`Param` (typed, with default, unit, bounds, one-line doc);
- ``sample_time``: :data:`CONTINUOUS` (evaluated at every solver stage), :data:`BASE`
  (discrete, every base step) or a period in seconds (a whole multiple of the base step);
- ``n_states``: number of continuous states (an int or the name of an int parameter).

The engine, before the run, sets each parameter as an attribute, calls :meth:`Block.check`,
resolves port sizes, and binds every port to a plain Python ``list`` of floats as an attribute
of the same name (an input is the very list its driver writes into, so connections cost
nothing per step). Blocks write outputs *in place* (``self.y[0] = v`` or ``self.y[:] = seq``)
and never rebind a port attribute.

Lifecycle (see docs/semantics.md): ``initialize(ctx)`` once; then each major step at time t
``output(t)`` (also at solver stages for continuous-time blocks), ``update(t)`` for discrete
state, and ``derivatives(t)`` for continuous state ``self.x`` which the engine integrates;
``terminate()`` once at the end, also after a failure.

Kernel form (optional; docs/writing-blocks.md, docs/accelerated.md): a block whose math is
written as a :class:`Kernel` of plain functions over arrays calls ``self.use_kernel(p, z)``
in ``initialize``; both the interpreted and the accelerated mode then run those functions.
"""
from __future__ import annotations

import math

from dataclasses import dataclass, field
from typing import Any, Callable, ClassVar, Sequence

from .errors import ParameterError

CONTINUOUS = 0.0
"""Sample time of continuous-time blocks: outputs evaluated at every solver stage."""
BASE = -1.0
"""Sample time of discrete blocks that run once per base step (held between steps)."""
INHERIT = "*"
"""Port size meaning: the size of the signal that drives this input."""
REQUIRED = object()
"""Default of a parameter the diagram must set."""



@dataclass(frozen=True, kw_only=True)
class Port:
    """A port: name, size (int, parameter name, or INHERIT), unit (None = any), doc.

    ``unit``: one unit for every element (a str; "" = dimensionless), None (any unit: gains,
    muxes), or a tuple of one unit (or None) per element, e.g. ``("m", "m", "rad")`` for a
    pose; elaboration checks the tuple's length against the resolved size.

    ``feedthrough`` (inputs only): the block's outputs at time t depend on this input at t.
    ``optional`` (inputs only): may stay unconnected; then it holds ``default``.
    ``elements``: names of the vector elements (used for recording and plots).
    ``like``: (outputs only) take the resolved size of this input.
    ``depends``: (outputs only) the feedthrough inputs this output reads at the same time;
    None (default) means all of them. E.g. a plant's pose depends on none (its state only)
    while its acceleration depends on the torque input.
    Everything after the name is keyword-only: ``Port("u", size=2, unit="m")``.
    """

    name: str = field(kw_only=False)
    size: int | str = 1
    unit: str | None = None
    doc: str = ""
    feedthrough: bool = True
    optional: bool = False
    default: float = 0.0
    elements: tuple[str, ...] = ()
    like: str | None = None
    depends: tuple[str, ...] | None = None

    def __post_init__(self):
        u = self.unit
        if isinstance(u, list):
            object.__setattr__(self, "unit", u := tuple(u))
        if not (u is None or isinstance(u, str) or
                (isinstance(u, tuple) and all(e is None or isinstance(e, str) for e in u))):
            raise TypeError(f"port {self.name!r}: unit must be a str, None or a tuple of "
                            f"one unit per element, got {u!r}")

    def units(self, size: int) -> list[str | None]:
        """One unit per element (None: any) of this port at ``size`` elements; a per-element
        tuple of another length (refused by elaboration) counts as any."""
        if isinstance(self.unit, tuple):
            return list(self.unit) if len(self.unit) == size else [None] * size
        return [self.unit] * size


def unit_text(unit: str | tuple | None) -> str:
    """A port unit for people: ``any`` (None), ``-`` (dimensionless), ``m`` or ``m, m, rad``."""
    if isinstance(unit, tuple):
        return ", ".join(unit_text(u) for u in unit)
    return "any" if unit is None else (unit or "-")


PARAM_KINDS = ("float", "int", "bool", "str", "choice", "vector", "matrix", "any")


@dataclass(frozen=True, kw_only=True)
class Param:
    """A typed parameter with default, unit, inclusive bounds and a one-line doc.

    kind: one of ``float int bool str choice vector matrix any``. ``size`` fixes a
    vector's length; ``low``/``high`` bound every element of numeric kinds; ``choices``
    lists the allowed values of a ``choice``. Everything after the name is keyword-only.
    NaN is never accepted in a numeric value (also inside an ``any`` value); ``finite=False``
    lets a parameter take -inf / +inf (e.g. a saturation limit), otherwise Inf is refused too.
    """

    name: str = field(kw_only=False)
    kind: str = "float"
    default: Any = REQUIRED
    unit: str = ""
    doc: str = ""
    low: float | None = None
    high: float | None = None
    choices: tuple = ()
    size: int | None = None
    finite: bool = True

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def coerce(self, value: Any) -> Any:
        """Return ``value`` converted to this parameter's kind, or raise ParameterError."""
        kind = self.kind
        if kind == "any":
            _check_finite(value, self.name, self.finite)
            return value
        if kind == "bool":
            if isinstance(value, bool):
                return value
            raise ParameterError(f"expects true or false, got {_show(value)}", self.name)
        if kind == "str":
            if isinstance(value, str):
                return value
            raise ParameterError(f"expects a string, got {_show(value)}", self.name)
        if kind == "choice":
            if value in self.choices:
                return value
            raise ParameterError(
                f"expects one of {', '.join(map(str, self.choices))}, got {_show(value)}",
                self.name)
        if kind == "int":
            if isinstance(value, bool) or not isinstance(value, int):
                if isinstance(value, float) and value.is_integer():
                    value = int(value)
                else:
                    raise ParameterError(f"expects an integer, got {_show(value)}", self.name)
            self._bound(value)
            return value
        if kind == "float":
            v = _number(value, self.name, self.finite)
            self._bound(v)
            return v
        if kind == "vector":
            if isinstance(value, (int, float)) and not isinstance(value, bool) and self.size:
                value = [value] * self.size
            if not isinstance(value, (list, tuple)):
                raise ParameterError(f"expects a list of numbers, got {_show(value)}", self.name)
            vec = [_number(v, self.name, self.finite) for v in value]
            if self.size is not None and len(vec) != self.size:
                raise ParameterError(
                    f"expects {self.size} numbers, got {len(vec)}", self.name)
            for v in vec:
                self._bound(v)
            return vec
        if kind == "matrix":
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                value = [[value]]
            if not isinstance(value, (list, tuple)) or not all(
                    isinstance(r, (list, tuple)) for r in value):
                raise ParameterError(
                    f"expects a list of rows (list of lists of numbers), got {_show(value)}",
                    self.name)
            rows = [[_number(v, self.name, self.finite) for v in r] for r in value]
            if rows and any(len(r) != len(rows[0]) for r in rows):
                raise ParameterError("rows of the matrix differ in length", self.name)
            return rows
        raise ParameterError(f"unknown parameter kind {kind!r}", self.name)

    def _bound(self, v: float) -> None:
        if self.low is not None and v < self.low:
            raise ParameterError(f"must be >= {self.low:g}, got {v:g}", self.name)
        if self.high is not None and v > self.high:
            raise ParameterError(f"must be <= {self.high:g}, got {v:g}", self.name)

    def describe_type(self) -> str:
        if self.kind == "choice":
            return "one of " + "|".join(map(str, self.choices))
        if self.kind == "vector" and self.size:
            return f"vector[{self.size}]"
        return self.kind


def _number(value: Any, name: str, finite: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"expects a number, got {_show(value)}", name)
    try:
        v = float(value)
    except OverflowError:
        raise ParameterError(f"expects a number, got an integer of {len(str(value))} digits "
                             f"(too large for a float)", name) from None
    if v != v:
        raise ParameterError("expects a number, got NaN", name)
    if finite and v in (math.inf, -math.inf):
        raise ParameterError(f"must be finite, got {v}", name,
                             hint="this parameter does not take .inf")
    return v


def _check_finite(value: Any, name: str, finite: bool, depth: int = 0) -> None:
    """No NaN (and, unless ``finite`` is False, no Inf) anywhere in an ``any`` value."""
    if isinstance(value, float):
        _number(value, name, finite)
    elif depth < 64 and isinstance(value, (list, tuple)):
        for v in value:
            _check_finite(v, name, finite, depth + 1)
    elif depth < 64 and isinstance(value, dict):
        for v in value.values():
            _check_finite(v, name, finite, depth + 1)


def _show(value: Any) -> str:
    s = repr(value)
    return s if len(s) <= 40 else s[:37] + "..."


@dataclass
class RunContext:
    """What the engine hands a block at initialize.

    step: base step h [s]; period: this block's sample period [s] (h for continuous);
    rng: a numpy Generator seeded from the diagram seed and the block name;
    log(level, message): writes to the trace's log channel; publish(topic, schema, msg):
    records a sparse message (e.g. a map) at the current time; stop(reason, t_end): ends
    the run normally (it raises; the engine catches it, computes and records the outputs at
    t_end, a step time not before the current one, and puts the reason in /log and the
    summary). None in bare harnesses.
    """

    step: float
    period: float
    stop_time: float
    rng: Any
    log: Any = None
    publish: Any = None
    extra: dict = field(default_factory=dict)
    stop: Any = None

    def warn(self, message: str) -> None:
        if self.log is not None:
            self.log("warning", message)


@dataclass(frozen=True)
class Kernel:
    """A block's math as plain module-level functions with fixed signatures (numba-compilable:
    floats, indexing, ``math``, helpers marked :func:`jitable`; no attributes, no allocation):

    ``output(t, p, x, z, u, y)``, ``update(t, p, x, z, u, y)``,
    ``derivatives(t, p, x, z, u, dx)``; ``p`` the parameters (floats, read only), ``x`` the
    continuous state, ``z`` the discrete state (the update writes it), ``u`` / ``y`` tuples of
    the input / output ports in declaration order, ``dx`` the derivative to fill.
    """

    output: Callable | None = None
    update: Callable | None = None
    derivatives: Callable | None = None


def kernel_slot(self, t: float) -> None:
    """A method that :meth:`Block.use_kernel` replaces in initialize; a kernel block declares
    the methods it has with it (``output = update = kernel_slot``)."""


JITABLE: list[Callable] = []
"""Helpers that kernels call (see :func:`jitable`); the accelerated mode compiles them."""


def jitable(fn: Callable) -> Callable:
    """Mark a plain helper function as callable from kernels (it stays plain Python)."""
    JITABLE.append(fn)
    return fn


class Block:
    """Base class of all blocks. See the module docstring for the contract."""

    type_name: ClassVar[str] = ""
    inputs: ClassVar[tuple[Port, ...]] = ()
    outputs: ClassVar[tuple[Port, ...]] = ()
    params: ClassVar[tuple[Param, ...]] = ()
    sample_time: ClassVar[float] = CONTINUOUS
    n_states: ClassVar[int | str] = 0
    kernel: ClassVar[Kernel | None] = None
    state_attrs: ClassVar[tuple[str, ...]] = ()   # what a checkpoint saves (cosim.state)
    random_attrs: ClassVar[tuple[str, ...]] = ()  # ... and what was drawn from ctx.rng

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        names = [p.name for p in cls.inputs] + [p.name for p in cls.outputs]
        names += [p.name for p in cls.params]
        seen = set()
        for n in names:
            if n in seen:
                raise TypeError(f"{cls.__name__}: name {n!r} used twice (ports and params)")
            if n in RESERVED_NAMES or n.startswith("_"):
                raise TypeError(f"{cls.__name__}: name {n!r} is reserved")
            seen.add(n)

    def __init__(self, name: str, params: dict[str, Any] | None = None):
        self.name = name
        self.x: list[float] = []
        for p in self.params:
            if params and p.name in params:
                setattr(self, p.name, params[p.name])
            elif not p.required:
                setattr(self, p.name, p.default)

    # ---- resolution, before the run -------------------------------------------------
    def check(self) -> None:
        """Check parameters together; raise ParameterError(message, param) on bad values."""

    def port_specs(self) -> tuple[Sequence[Port], Sequence[Port]]:
        """This instance's (inputs, outputs); default: the class attributes."""
        return self.inputs, self.outputs

    def state_count(self) -> int:
        n = self.n_states
        return int(getattr(self, n)) if isinstance(n, str) else int(n)

    def resolve_sizes(self, in_sizes: dict[str, int]) -> dict[str, int]:
        """Sizes of the outputs given the inputs' sizes (from declarations by default)."""
        ins, outs = self.port_specs()
        sizes = {}
        for p in outs:
            if p.like is not None:
                sizes[p.name] = in_sizes[p.like]
            elif p.size == INHERIT:
                sizes[p.name] = next(iter(in_sizes.values())) if in_sizes else 1
            else:
                sizes[p.name] = self._size_of(p)
        return sizes

    def declared_input_size(self, port: Port) -> int | None:
        """The required size of an input, or None if it takes the driver's size."""
        if port.size == INHERIT:
            return None
        return self._size_of(port)

    def _size_of(self, port: Port) -> int:
        s = port.size
        if isinstance(s, str):
            v = getattr(self, s)
            return len(v) if isinstance(v, (list, tuple)) else int(v)
        return int(s)

    # ---- lifecycle ----------------------------------------------------------------
    def initialize(self, ctx: RunContext) -> None:
        """Set initial state (``self.x`` for continuous states) and initial outputs."""

    def output(self, t: float) -> None:
        """Compute outputs at t from inputs and state. Must not change state."""

    def update(self, t: float) -> None:
        """Commit discrete state from t to t + period (inputs at t are current)."""

    def derivatives(self, t: float) -> Sequence[float]:
        """Return d(self.x)/dt at t (inputs at t are current)."""
        return ()

    def terminate(self) -> None:
        """Release resources; called once, also after a failure."""

    # ---- kernel form --------------------------------------------------------------
    def use_kernel(self, p: Sequence[float] = (), z: Sequence[float] = (),
                   interpreted: bool = True) -> None:
        """Run this instance through ``self.kernel`` (call in initialize): parameters ``p``
        and discrete state ``z`` (lists of floats, kept); output/update/derivatives become
        calls of the kernel's functions over the bound port lists. ``interpreted=False``
        keeps the block's own methods for the interpreted mode (a block whose methods are
        generated from the same per-element math the kernel calls)."""
        k = self.kernel
        p, z = list(p), list(z)
        self.kernel_args = (p, z)
        if not interpreted:
            return
        ins, outs = self.port_specs()
        u = tuple(getattr(self, q.name) for q in ins)
        y = tuple(getattr(self, q.name) for q in outs)
        x = self.x
        if k.output is not None:
            f = k.output
            self.output = lambda t: f(t, p, x, z, u, y)
        if k.update is not None and ("update" in vars(self) or
                                     type(self).update is not Block.update):
            g = k.update
            self.update = lambda t: g(t, p, x, z, u, y)
        if k.derivatives is not None:
            d, n = k.derivatives, len(x)

            def derivatives(t: float) -> list:
                dx = [0.0] * n
                d(t, p, x, z, u, dx)
                return dx
            self.derivatives = derivatives

    def kernel_data(self) -> tuple[list[float], list[float]] | None:
        """(p, z) given to :meth:`use_kernel`, or None: this instance has no kernel form."""
        return getattr(self, "kernel_args", None)

    def kernel_refusal(self) -> str | None:
        """Why this instance has no kernel form (when :meth:`kernel_data` is None), for the
        line that names it; None: no reason beyond "not with these parameters"."""
        return None

    def kernel_check(self) -> str | None:
        """Compiled mode, after each chunk (``z`` copied back into the list): report what the
        kernel wrote into ``z`` for Python to say. Warn through ``ctx.warn``; return a
        message (or a BlockError naming the port) to stop the run with (the kernel made an
        output non-finite, which ended the chunk, but this names the cause instead). Only
        overrides are called."""
        return None

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r}>"


RESERVED_NAMES: frozenset[str] = frozenset(
    {n for n in vars(Block) if not n.startswith("_")}  # attributes and methods of Block
    | {"name", "x", "ctx", "state_names", "kernel_args"})
"""Names a port or parameter may not take: every public attribute and method of
:class:`Block`, the instance attributes ``name`` and ``x``, ``ctx`` (what initialize is
handed) and ``state_names`` (the optional per-block list of state names)."""
