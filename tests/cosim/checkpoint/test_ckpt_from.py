"""--from: a new run from a saved state; with another seed, fresh random streams."""
from __future__ import annotations

import json

from cosim.cli import main

NOISY = """
name: noisy
simulation: {step: 0.01, stop_time: 2.0, solver: rk4, seed: 1}
blocks:
  n: {type: white_noise, params: {std: [1.0, 0.5]}}
  i: {type: integrator}
connections:
  - n.y -> i.u
record: {signals: [n.y, i.y]}
"""


def run(*argv) -> int:
    return main(["run", *map(str, argv), "-q"])


def values(messages, trace, topic, t0):
    return [json.loads(d) for _, d in messages(trace, t0)[topic]]


def test_from_with_another_seed_draws_fresh_noise(tmp_path, messages):
    d = tmp_path / "noisy.yaml"
    d.write_text(NOISY)
    assert run(d, "-o", tmp_path / "a.mcap", "--checkpoint-every", 1) == 0
    ckpt = tmp_path / "a.checkpoints" / "t1s.ckpt"
    for name, seed in (("s1", 1), ("s2", 2), ("s2b", 2)):
        assert run(d, "-o", tmp_path / f"{name}.mcap", "--from", ckpt,
                   "--set", f"simulation.seed={seed}") == 0
    t0 = 10**9
    same, fresh, again = (messages(tmp_path / f"{n}.mcap", t0) for n in ("s1", "s2", "s2b"))
    assert same == messages(tmp_path / "a.mcap", t0)      # same seed: the continuation
    assert fresh == again                                 # deterministic
    i_a, i_b = (values(messages, tmp_path / f"{n}.mcap", "/i/y", t0) for n in ("a", "s2"))
    assert i_a[0] == i_b[0]                               # the integrator's state at 1 s
    n_a, n_b = (values(messages, tmp_path / f"{n}.mcap", "/n/y", t0) for n in ("a", "s2"))
    assert all(x != y for x, y in zip(n_a, n_b))          # another noise sequence
    assert len(n_a) == len(n_b) == 101
