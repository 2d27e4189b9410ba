"""Laser simulator vs A* on the roundabout: path length, clearance, rule violations, time.

    python bench/planner_compare.py [--cell-size 0.05] [--repeat 3]

Prints one row per case and planner (best of --repeat runs for the time), then the paper
case's planning time as a share of a 60 s simulation run.
"""
from __future__ import annotations

import argparse
import sys

from wmr_study.planner_compare import compare, default_cases, format_table

SIM_SECONDS = 60.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cell-size", type=float, default=0.05, help="grid cell (m)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per case (best time kept)")
    args = ap.parse_args(argv)
    runs = [compare(default_cases(), args.cell_size) for _ in range(max(1, args.repeat))]
    rows = runs[0]
    for i, row in enumerate(rows):
        row["plan_time_s"] = min(run[i]["plan_time_s"] for run in runs)
    print(f"roundabout planners, cell {args.cell_size} m, clearance {rows[0]['clearance_m']} m")
    print(format_table(rows))
    bad = [r for r in rows if r["violations"]]
    for r in rows[:2]:
        share = 100.0 * r["plan_time_s"] / SIM_SECONDS
        print(f"paper case ({r['case']}), {r['planner']}: {r['plan_time_s']:.3f} s = "
              f"{share:.2f}% of a {SIM_SECONDS:g} s simulation run")
    if bad:
        print(f"RULE VIOLATIONS in {len(bad)} rows", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
