"""Where the compiled RAC-AFC step goes: its algebraic loop against the rest, in one run.

The chunk function alone (no Python between chunks, no setup), CPU time per step, best of
6 interleaved rounds of 64 000 steps (1 ms, bs3) on the same initial arrays:

- RAC (rac_constant) and RAC-AFC (rac_afc_constant) as generated;
- RAC-AFC with every loop solve replaced by one sweep, and by nothing (the source edited);

then, from a 64 s accelerated run, solves and sweeps per step (the loops' LS counters).
The differences give the cost of the loop solving, of its sweeps and of the solver's own
work (residual tests, Newton update, tear copies, calls). The edited variants compute
wrong values (the loop is not solved); only their time is used.

    python bench/accel_loops.py
"""
from __future__ import annotations

import importlib.util
import os
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import cosim
from cosim.accel import AcceleratedSimulation, program
from cosim.loops import SOLVES, SWEEPS

ROOT = Path(__file__).resolve().parents[1]
STEPS, CHUNK, ROUNDS = 64000, 2000, 6
SOLVE = r"if not solve(\d)\(env, (t\d?), .*\):\n(\s+)return .*\n"
VARIANTS = {"one sweep per solve": r"if True:\n\3sweep\1(env, \2)\n",
            "no loop solving": r"if True:\n\3pass\n"}


def compiled(case: str, stop: float):
    """(Program, its module, steps) of an accelerated run of ``case`` to ``stop``."""
    seen = []
    build = program.build_program
    program.build_program = lambda sim: seen.append(build(sim)) or seen[-1]
    try:
        model = cosim.check(str(ROOT / "diagrams/paper" / f"{case}.yaml"),
                            [f"simulation.stop_time={stop}", "record.enabled=false"])
        sim = AcceleratedSimulation(model, announce=False)
        res = sim.run()
    finally:
        program.build_program = build
    assert sim.accelerated, sim.warnings
    return seen[-1], sys.modules[f"cosim_accel_{seen[-1].key}"], res.steps, sim.h


def variant(prog, source: str, name: str):
    """The module of an edited copy of the generated source."""
    d = Path(os.environ["COSIM_ACCEL_CACHE"]) / "variants"
    d.mkdir(parents=True, exist_ok=True)
    path = d / f"{name}.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    mod.KERNELS = sys.modules[f"cosim_accel_{prog.key}"].KERNELS
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def timer(prog, mod, h):
    """A function timing one round of STEPS steps of ``mod.run`` (CPU seconds per step)."""
    lay = prog.layout
    start = [a.copy() for a in (lay.S, lay.P, lay.X, lay.Z)]
    rec, cap = np.empty((1, 1)), np.zeros(0, np.int64)

    def once(steps=STEPS):
        S, P, X, Z = (a.copy() for a in start)
        LS, W = prog.loop_state.copy(), prog.work.copy()
        t0 = time.process_time()
        for k in range(0, steps, CHUNK):
            status, _, _ = mod.run(k, k + CHUNK, 10**9, h, 1, S, P, X, Z, W, rec, cap,
                                   prog.phg, LS, prog.po, prog.zo)
            assert status == 0
        return (time.process_time() - t0) / steps
    once(CHUNK)   # compiles
    return once


def main() -> None:
    os.environ.setdefault("COSIM_ACCEL_CACHE", tempfile.mkdtemp(prefix="cosim-accel-bench-"))
    rac, rac_mod, _, h = compiled("rac_constant", 0.01)
    afc, afc_mod, steps, _ = compiled("rac_afc_constant", 64.0)
    timers = {"RAC": timer(rac, rac_mod, h), "RAC-AFC": timer(afc, afc_mod, h)}
    for i, (label, repl) in enumerate(VARIANTS.items()):
        src = re.sub(SOLVE, repl, afc.source)
        timers[f"RAC-AFC, {label}"] = timer(afc, variant(afc, src, f"bench_loops_{i}"), h)
    best = {k: float("inf") for k in timers}
    for _ in range(ROUNDS):
        for k, f in timers.items():
            best[k] = min(best[k], f() * 1e6)
    for k, v in best.items():
        print(f"{k:<34} {v:7.3f} us/step")
    solves = sum(afc.loop_state[lp.index, SOLVES] for lp in afc.loops) / steps
    sweeps = sum(afc.loop_state[lp.index, SWEEPS] for lp in afc.loops) / steps
    full, one, none = (best["RAC-AFC"], best["RAC-AFC, one sweep per solve"],
                       best["RAC-AFC, no loop solving"])
    sweep = (one - none) / solves
    solving = full - none
    print(f"loops: {solves:.2f} solves and {sweeps:.2f} sweeps per step; one sweep "
          f"{sweep:.3f} us")
    print(f"RAC-AFC step {full:.3f} us = rest {none:.3f} ({none / full:.0%}) + loop solving "
          f"{solving:.3f} ({solving / full:.0%}: sweeps {sweeps * sweep:.3f}, solver work "
          f"{solving - sweeps * sweep:.3f}, {(solving - sweeps * sweep) / solves:.3f} per "
          f"solve); RAC-AFC / RAC {full / best['RAC']:.2f}x")


if __name__ == "__main__":
    main()
