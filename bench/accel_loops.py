"""Where the compiled RAC-AFC step goes: its algebraic loop against the rest, in one run.

Runs diagrams/paper/rac_afc_constant.yaml and rac_constant.yaml accelerated (64 s, 1 ms,
bs3, recording off; the compile is timed apart) and prints us/step, then, for each loop of
RAC-AFC, solves and sweeps per step (the LS counters) and two costs measured on the
compiled functions themselves: one sweep alone, and one solve that needs its Newton update
(the tear perturbed first, so: two sweeps, the residual tests and the update). From these:
the share of the step spent in sweeps and in the solver's own overhead.

    python bench/accel_loops.py [--stop-time 64] [--calls 200000]
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from numba import njit

import cosim
from cosim.accel import AcceleratedSimulation, program
from cosim.accel.borrow import view
from cosim.loops import SOLVES, SWEEPS

ROOT = Path(__file__).resolve().parents[1]


def accelerated(case: str, stop: float):
    """(us/step, the Program, its generated module)."""
    seen = []
    build = program.build_program

    def spy(sim):
        seen.append(build(sim))
        return seen[-1]
    program.build_program = spy
    try:
        model = cosim.check(str(ROOT / "diagrams/paper" / f"{case}.yaml"),
                            [f"simulation.stop_time={stop}", "record.enabled=false"])
        sim = AcceleratedSimulation(model, announce=False)
        res = sim.run()
    finally:
        program.build_program = build
    assert sim.accelerated, sim.warnings
    prog = seen[-1]
    us = (res.wall_time - sim.compile_time) / res.steps * 1e6
    return us, prog, sys.modules[f"cosim_accel_{prog.key}"], res.steps


def harness(sweep, solve, read, write):
    @njit
    def sweeps(S, P, X, Z, PO, ZO, t, calls):
        env = (view(S, 0, S.shape[0]), view(P, 0, P.shape[0]), view(X, 0, X.shape[0]),
               view(Z, 0, Z.shape[0]), PO, ZO)
        for _ in range(calls):
            sweep(env, t)

    @njit
    def solves(S, P, X, Z, PO, ZO, t, calls, st, w, n, delta):
        env = (view(S, 0, S.shape[0]), view(P, 0, P.shape[0]), view(X, 0, X.shape[0]),
               view(Z, 0, Z.shape[0]), PO, ZO)
        z, g, tmp, hist = w[0:n], w[n:2 * n], w[2 * n:4 * n], w[4 * n:]
        v = np.empty(n)
        read(env, v)
        for c in range(calls):
            for e in range(n):
                g[e] = v[e] + (delta if c % 2 else -delta)
            write(env, g)                 # off the fixed point: a Newton update is needed
            solve(env, t, st, z, g, tmp, hist)
    return sweeps, solves


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop-time", type=float, default=64.0)
    ap.add_argument("--calls", type=int, default=200000)
    args = ap.parse_args()
    os.environ.setdefault("COSIM_ACCEL_CACHE", tempfile.mkdtemp(prefix="cosim-accel-bench-"))
    rac, _, _, _ = accelerated("rac_constant", args.stop_time)
    us, prog, mod, steps = accelerated("rac_afc_constant", args.stop_time)
    print(f"us/step accelerated: RAC {rac:.3f}, RAC-AFC {us:.3f} ({us / rac:.2f}x RAC)")
    lay, LS = prog.layout, prog.loop_state
    arrays = (lay.S, lay.P, lay.X, lay.Z, prog.po, prog.zo)
    in_sweeps = in_solver = 0.0
    for lp in prog.loops:
        i, n = lp.index, sum(k for _, k in lp.tear)
        f_sweep, f_solve = harness(getattr(mod, f"sweep{i}"), getattr(mod, f"solve{i}"),
                                   getattr(mod, f"read{i}"), getattr(mod, f"write{i}"))
        f_sweep(*arrays, 1.0, 10)
        st = LS[i].copy()
        w = np.zeros(4 * n + 2 * (5 + 1) * n)
        f_solve(*arrays, 1.0, 10, st, w, n, 1e-3)
        t0 = time.perf_counter()
        f_sweep(*arrays, 1.0, args.calls)
        t_sweep = (time.perf_counter() - t0) / args.calls * 1e6
        st = LS[i].copy()
        s0, v0 = st[SWEEPS], st[SOLVES]
        t0 = time.perf_counter()
        f_solve(*arrays, 1.0, args.calls, st, w, n, 1e-3)
        t_solve = (time.perf_counter() - t0) / args.calls * 1e6
        per_solve = (st[SWEEPS] - s0) / (st[SOLVES] - v0)
        sweeps_step, solves_step = LS[i, SWEEPS] / steps, LS[i, SOLVES] / steps
        overhead = t_solve - per_solve * t_sweep
        in_sweeps += sweeps_step * t_sweep
        in_solver += solves_step * overhead
        print(f"loop {i} [{lp.label}]: {solves_step:.2f} solves/step, {sweeps_step:.2f} "
              f"sweeps/step; one sweep {t_sweep:.3f} us, one Newton solve {t_solve:.3f} us "
              f"({per_solve:.0f} sweeps + {overhead:.3f} us solver overhead)")
    rest = us - in_sweeps - in_solver
    print(f"RAC-AFC step {us:.3f} us: sweeps {in_sweeps:.3f} us ({in_sweeps / us:.0%}), solver "
          f"overhead {in_solver:.3f} us ({in_solver / us:.0%}), the rest {rest:.3f} us "
          f"({rest / us:.0%}; RAC's whole step is {rac:.3f} us)")


if __name__ == "__main__":
    main()
