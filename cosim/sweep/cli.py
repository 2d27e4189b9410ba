"""``cosim sweep SWEEP [--workers N] [--scheduler ADDRESS|local] [-o DIR] [--dry-run]
[--traces] [--resume]``, registered through the ``cosim.commands`` entry-point group.

Exit codes: 0 every run ok, 1 some run failed (its row says why), 2 bad input, 130 Ctrl-C
(the finished rows are kept). dask is imported only with ``--scheduler``.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..cli import PLUGIN_HELP


def _workers(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 1 <= v <= 1024:
        raise argparse.ArgumentTypeError(f"must be 1..1024, got {v}")
    return v


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "sweep", help=PLUGIN_HELP["sweep"],
        description="Run every run of a sweep file on a local process pool or a Dask "
                    "cluster; write DIR/results.csv and DIR/summary.md.",
        epilog="example:\n  cosim sweep diagrams/sweeps/kf_xi.yaml --workers 2 -o sweeps/kf_xi",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sweep", help="sweep YAML file")
    p.add_argument("--workers", type=_workers,
                   help="worker processes (default: the number of cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a dask.distributed scheduler (tcp://host:8786), or 'local' for a "
                        "LocalCluster")
    p.add_argument("-o", "--output", help="result folder (default: sweeps/<sweep name>)")
    p.add_argument("--dry-run", action="store_true", help="list the runs, run nothing")
    p.add_argument("--traces", action="store_true", help="keep each run's trace in DIR/traces")
    p.add_argument("--resume", action="store_true", help="skip the runs already in the table")
    p.add_argument("--from", dest="start_from", metavar="CHECKPOINT",
                   help="every run starts from this checkpoint (a shared warm-up; overrides "
                        "the sweep's from:)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("--accelerated", action="store_true",
                   help="compile the diagram once (shared cache), every run accelerated")
    p.set_defaults(func=cmd_sweep)


def cmd_sweep(args) -> int:
    from . import prepare, run_sweep
    spec, runs, _ = prepare(args.sweep)
    if args.dry_run:
        several = len(spec.diagrams) > 1
        print(f"{spec.name}: {len(runs)} runs of " + ", ".join(spec.diagrams.values()))
        for r in runs:
            print(f"{r.id}  " + (f"{r.diagram(spec)}  " if several else "")
                  + " ".join(r.overrides(spec)))
        return 0
    out = Path(args.output or Path("sweeps") / spec.name)
    if args.accelerated and runs:   # docs/accelerated.md: compiled here, loaded by workers
        from ..accel import precompile
        spec.fixed["simulation.mode"] = "accelerated"
        precompile(spec.diagram, runs[0].overrides(spec))
    result = run_sweep(spec, out, workers=args.workers, scheduler=args.scheduler,
                       traces=args.traces, resume=args.resume,
                       progress=not args.quiet and sys.stderr.isatty(),
                       start_from=args.start_from)
    bad = [r for r in result.rows if r["status"] != "ok"]
    print(f"{out / 'results.csv'}: {len(result.rows)} of {len(runs)} runs ({result.ran} run now, "
          f"{result.skipped} kept), {len(bad)} not ok; summary in {out / 'summary.md'}")
    for r in bad[:5]:
        print(f"cosim: run {r['run']} {r['status']}: {r['error']}", file=sys.stderr)
    if result.interrupted:
        print("cosim: interrupted; the finished rows are kept (--resume runs the rest)",
              file=sys.stderr)
        return 130
    return 1 if bad else 0
