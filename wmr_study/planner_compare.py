"""Compare the laser simulator with the A* baseline on several maps and missions
(``bench/planner_compare.py``)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from blocks.roundabout.planner import paper_case, plan
from blocks.roundabout.rules import check_path


@dataclass(frozen=True)
class Case:
    """A map and mission: traffic side, arm angles, obstacle on/off, exit arm
    (None = next arm after arm 0) and extra turns."""

    name: str
    traffic: str = "left"
    arms: tuple[float, ...] = (0.0, 90.0, 180.0, 270.0)
    obstacle: bool = True
    exit_arm: int | None = None
    turns: int = 1


def default_cases() -> list[Case]:
    """Both traffic sides, 3 and 4 arms, with and without the obstacle."""
    three = (0.0, 120.0, 240.0)
    return [
        Case("paper LHT 4-arm", "left"),
        Case("paper RHT 4-arm", "right"),
        Case("LHT 4-arm no obstacle", "left", obstacle=False),
        Case("LHT 4-arm U-turn", "left", exit_arm=0, turns=0),
        Case("RHT 4-arm first exit", "right", turns=0),
        Case("LHT 3-arm", "left", three),
        Case("RHT 3-arm no obstacle", "right", three, obstacle=False),
        Case("RHT 3-arm two turns", "right", three, exit_arm=2, turns=2),
    ]


def compare(cases=None, cell_size: float = 0.05, planners=("ls", "astar"), **options) -> list[dict]:
    """One row per case and planner: length, clearance, violations, time, sweep."""
    rows = []
    for case in cases or default_cases():
        road_map, kw = paper_case(case.traffic, cell_size, case.obstacle, arm_angles_deg=case.arms)
        exit_arm = kw["exit_arm"] if case.exit_arm is None else case.exit_arm
        for planner in planners:
            res = plan(road_map, kw["start_pose"], planner=planner, exit_arm=exit_arm,
                       turns=case.turns, **options)
            st = res.stats
            rows.append({
                "case": case.name, "planner": planner, "length_m": st["length_m"],
                "min_clearance_m": st["min_clearance_m"], "clearance_m": st["clearance_m"],
                "violations": len(check_path(road_map, res.path, st["clearance_m"])),
                "plan_time_s": st["plan_time_s"], "waypoints": st["n_waypoints"],
                "winding_deg": math.degrees(st["winding_rad"]),
            })
    return rows


def format_table(rows: list[dict]) -> str:
    head = (f"{'case':<24} {'planner':<7} {'length m':>9} {'min clr m':>9} {'viol':>5} "
            f"{'time s':>7} {'wayp':>5} {'winding deg':>11}")
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['case']:<24} {r['planner']:<7} {r['length_m']:9.2f} "
                     f"{r['min_clearance_m']:9.3f} {r['violations']:5d} {r['plan_time_s']:7.3f} "
                     f"{r['waypoints']:5d} {r['winding_deg']:11.1f}")
    return "\n".join(lines)
