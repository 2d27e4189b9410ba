"""The code in docs/writing-blocks.md runs, and the block it defines behaves as described."""
from __future__ import annotations

import math
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[1] / "docs" / "writing-blocks.md"


def _python_blocks(text: str) -> list[str]:
    return [part.split("```")[0] for part in text.split("```python\n")[1:]]


def test_writing_blocks_example_runs_and_swings():
    first, usage = _python_blocks(DOC.read_text())[:2]
    ns: dict = {}
    exec(first, ns)
    exec(usage.replace("print(b.theta)", "result = b.theta[0]"), ns)
    # a lightly damped pendulum of 0.5 m: period 2 pi sqrt(l/g) = 1.42 s; after 1 s past
    # the bottom: negative, and smaller than the initial amplitude
    assert -0.1 < ns["result"] < 0.0
    from cosim.errors import ParameterError
    from cosim.testing import harness
    with pytest.raises(ParameterError):
        harness(ns["Pendulum"], {"l": 0.0})
    assert math.isclose(2 * math.pi * math.sqrt(0.5 / 9.81), 1.4185, rel_tol=1e-3)


def test_writing_blocks_kernel_example_matches_the_plain_block():
    blocks = _python_blocks(DOC.read_text())
    first, kernel = blocks[0], next(b for b in blocks if "class KernelPendulum" in b)
    ns: dict = {}
    exec(first, ns)
    exec(kernel, ns)
    from cosim.testing import harness, integrate
    a = harness(ns["Pendulum"], {"theta0": 0.3}, inputs={"u": [0.2]})
    b = harness(ns["KernelPendulum"], {"theta0": 0.3}, inputs={"u": [0.2]})
    for blk in (a, b):
        integrate(blk, 0.0, 1.0, 1e-3)
        blk.output(1.0)
    assert b.theta[0] == pytest.approx(a.theta[0], rel=1e-12) and b.theta[0] != 0.3
    assert b.kernel_data() == ([1.0 / 0.25, 0.1, 9.81 * 0.5], [])
