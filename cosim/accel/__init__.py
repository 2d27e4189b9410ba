"""Accelerated mode: the whole diagram compiled into one native chunk function (numba).

See docs/accelerated.md. Entry point: :class:`~.simulation.AcceleratedSimulation`.
"""
from .simulation import MODES, AcceleratedSimulation, NoKernel, precompile

__all__ = ["MODES", "AcceleratedSimulation", "NoKernel", "precompile"]
