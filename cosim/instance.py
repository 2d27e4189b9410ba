"""Turning a block class and raw parameter values into a bound, ready instance.

The one path for both the diagram builder (:mod:`cosim.elaborate`, through the schedule's
``allocate`` phase) and :mod:`cosim.testing`, so blocks are prepared the same way in tests
as in runs:

1. :func:`coerce_params`: raw values to typed ones (``Param.coerce``), every problem found;
2. :func:`instantiate`: the block created from typed values, then its ``check()``;
3. sizes resolved (by the caller: the elaborator from the wires, the harness from its lists);
4. :func:`bind`: port lists and the state list set as attributes;
5. ``initialize`` with :func:`make_context`.

:func:`create` is 1 + 2 for callers that want the first problem raised.
"""
from __future__ import annotations

import difflib
import zlib
from dataclasses import dataclass
from typing import Any

import numpy as np

from .block import Block, Param, RunContext
from .errors import ParameterError


@dataclass(frozen=True)
class ParamProblem:
    """One parameter a block type cannot take as given (see :func:`coerce_params`)."""

    param: str
    reason: str               # e.g. "expects a number, got 'x'" (the sentence after the name)
    hint: str | None = None
    unknown: bool = False     # the type has no parameter of this name

    @property
    def message(self) -> str:
        if self.unknown:
            return self.reason
        return f"parameter '{self.param}' {self.reason}"

    def error(self) -> ParameterError:
        return ParameterError(self.reason, self.param, hint=self.hint)


def coerce_params(cls: type[Block], raw: dict[str, Any], *, type_name: str | None = None
                  ) -> tuple[dict[str, Any], list[ParamProblem]]:
    """Typed values for the names in ``raw`` (in its order), and every problem: names the
    type does not have (with did-you-mean), values ``Param.coerce`` rejects, required
    parameters left out. ``type_name`` names the type in messages (default: the class's)."""
    known = param_by_name(cls)
    values: dict[str, Any] = {}
    problems: list[ParamProblem] = []
    for k, v in raw.items():
        p = known.get(k)
        if p is None:
            close = difflib.get_close_matches(str(k), list(known), n=1)
            hint = f"did you mean '{close[0]}'?" if close else (
                f"{type_name or cls.type_name} takes: {', '.join(known) or 'no parameters'}")
            problems.append(ParamProblem(
                k, f"unknown parameter {k!r} for block type {type_name or cls.type_name}",
                hint, unknown=True))
            continue
        try:
            values[k] = p.coerce(v)
        except ParameterError as exc:
            problems.append(ParamProblem(k, str(exc), exc.hint or param_hint(p)))
    for p in cls.params:
        if p.required and p.name not in raw:
            problems.append(ParamProblem(p.name, "is required",
                                         f"{p.name}: {p.doc}" if p.doc else None))
    return values, problems


def param_hint(p: Param) -> str:
    """What a parameter takes: type, range, unit and doc (the hint for a bad value)."""
    rng = ""
    if p.low is not None or p.high is not None:
        rng = f" in [{'-inf' if p.low is None else f'{p.low:g}'}, " \
              f"{'inf' if p.high is None else f'{p.high:g}'}]"
    unit = f" [{p.unit}]" if p.unit else ""
    return f"{p.name}: {p.describe_type()}{rng}{unit}; {p.doc}".rstrip("; ")


def instantiate(cls: type[Block], name: str, values: dict[str, Any]) -> Block:
    """The block made from typed parameter values, after its own ``check()``."""
    block = cls(name, values)
    block.check()
    return block


def create(cls: type[Block], name: str, raw: dict[str, Any]) -> Block:
    """Coerce ``raw`` and instantiate; raise ParameterError for the first bad or missing
    parameter. Unknown names are ignored here (the diagram check reports them)."""
    values, problems = coerce_params(cls, raw)
    for prob in problems:
        if not prob.unknown:
            raise prob.error()
    return instantiate(cls, name, values)


def bind(block: Block, inputs: dict[str, list], outputs: dict[str, list],
         n_states: int | None = None) -> None:
    """Bind port lists as attributes (inputs may be the drivers' own lists); with
    ``n_states``, also a fresh continuous state list ``block.x`` of that length."""
    for pname, buf in inputs.items():
        setattr(block, pname, buf)
    for pname, buf in outputs.items():
        setattr(block, pname, buf)
    if n_states is not None:
        block.x = [0.0] * n_states


def block_rng(seed: int, name: str) -> np.random.Generator:
    """A Generator that depends only on the diagram seed and the block's name."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), zlib.crc32(name.encode())]))


def param_by_name(cls: type[Block]) -> dict[str, Param]:
    return {p.name: p for p in cls.params}


def make_context(step: float, period: float, stop_time: float, seed: int, name: str,
                 log=None, publish=None, stop=None, extra: dict | None = None) -> RunContext:
    return RunContext(step=step, period=period, stop_time=stop_time,
                      rng=block_rng(seed, name), log=log, publish=publish,
                      extra={"start_time": 0.0, **(extra or {})}, stop=stop)
