"""The checked diagram: the data :func:`cosim.elaborate.elaborate` produces and every later
phase reads.

A :class:`Model` is the diagram after validation: one :class:`Node` per block (the block
created and checked, its ports sized, its rate in base steps) and one :class:`Wire` per
connection (element indices resolved). It holds no buffers and no run state: the schedule
(:mod:`cosim.schedule`) lays those out, the master (:mod:`cosim.master`) runs them.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .block import Block, Port
from .diagram import DiagramSpec
from .errors import Location
from .graph import Loop


@dataclass
class Node:
    """A block instance with its resolved ports and timing."""

    name: str
    block: Block
    type_name: str
    inputs: dict[str, Port]
    outputs: dict[str, Port]
    in_sizes: dict[str, int] = field(default_factory=dict)
    out_sizes: dict[str, int] = field(default_factory=dict)
    period: int = 1          # in base steps
    offset: int = 0          # in base steps
    continuous: bool = True  # evaluated at solver stages
    n_states: int = 0
    where: Location | None = None
    unresolved: bool = False  # sizes could not be inferred (already reported)

    @property
    def has_output(self) -> bool:
        """The block computes outputs (its own ``output``, or one set in ``initialize``)."""
        return _overrides(self.block, "output")

    @property
    def has_update(self) -> bool:
        """The block commits discrete state (its own ``update``)."""
        return _overrides(self.block, "update")


def _overrides(block: Block, method: str) -> bool:
    return method in vars(block) or getattr(type(block), method) is not getattr(Block, method)


@dataclass
class Wire:
    """Elements ``src_idx`` of ``src.port`` drive elements ``dst_idx`` of ``dst.port``."""

    src: str
    src_port: str
    src_idx: list[int]
    dst: str
    dst_port: str
    dst_idx: list[int]
    where: Location | None
    whole: bool = False  # the whole output drives the whole input (aliasing possible)


@dataclass
class Model:
    """A diagram checked completely: nodes in declaration order, wires, allowed loops."""

    spec: DiagramSpec
    nodes: dict[str, Node]
    wires: list[Wire]
    loops: list[Loop]  # allowed algebraic loops
    n_steps: int = 0   # major steps after t = 0 (the last one only computes outputs)
