"""Parameter helpers shared by the generic blocks: scalars-or-vectors and broadcasting.

Run only before the simulation (in ``check``/``resolve_sizes``), never per step; except
:func:`copy_values`, the kernels' element copy.
"""
from __future__ import annotations

from typing import Any

from cosim.block import jitable
from cosim.errors import ParameterError


def is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def is_vector(value: Any) -> bool:
    """A non-empty list of numbers."""
    return isinstance(value, (list, tuple)) and bool(value) and all(map(is_number, value))


def as_vector(value: Any, name: str) -> list[float]:
    """``value`` (a number or a non-empty list of numbers) as a list of floats."""
    if is_number(value):
        return [float(value)]
    if is_vector(value):
        return [float(v) for v in value]
    raise ParameterError(f"expects a number or a non-empty list of numbers, got {value!r}",
                         name)


def common_length(vectors: dict[str, list[float]]) -> int:
    """The common length of vectors that have length 1 (broadcast) or n."""
    n = max(len(v) for v in vectors.values())
    for name, v in vectors.items():
        if len(v) not in (1, n):
            raise ParameterError(
                f"has {len(v)} elements where the other parameters have {n}", name,
                hint="give one value (used for every element) or one per element")
    return n


def fit(vector: list[float], n: int, name: str) -> list[float]:
    """``vector`` broadcast to length ``n`` (from length 1), or checked to have length ``n``."""
    if len(vector) == n:
        return list(vector)
    if len(vector) == 1:
        return vector * n
    raise ParameterError(f"has {len(vector)} elements but the signal has {n}", name,
                         hint="give one value (used for every element) or one per element")


def count_of(values: list[float], name: str) -> list[int]:
    """A list of sizes (positive whole numbers) as ints."""
    if not values:
        raise ParameterError("expects a non-empty list of sizes", name)
    sizes = []
    for v in values:
        if v != int(v) or v < 1:
            raise ParameterError(f"sizes must be whole numbers >= 1, got {v:g}", name)
        sizes.append(int(v))
    return sizes


def same_sizes(in_sizes: dict[str, int], names: list[str], param: str) -> int:
    """The common size of the inputs ``names``; ParameterError naming ``param`` otherwise."""
    first = names[0]
    n = in_sizes[first]
    for name in names[1:]:
        if in_sizes[name] != n:
            raise ParameterError(
                f"inputs must have equal sizes, but {first} has {n} and {name} has "
                f"{in_sizes[name]}", param, hint="connect signals of the same size")
    return n


@jitable
def copy_values(dst, src):
    """dst[i] = src[i] for every element of dst (kernels: outputs from states or inputs)."""
    for i in range(len(dst)):
        dst[i] = src[i]
