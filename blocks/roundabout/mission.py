"""From the ``roundabout_reference`` block's parameters to a map and a plan.

:func:`build_mission` is what the block runs in ``check()`` and what
``figure15.figure15(params=...)`` re-runs: build the roundabout (parametric or from a map
file), resolve the mission (start, goal or exit arm, turns) and plan. Every bad input is
one ParameterError naming the block's parameter: planner option names become
``planner_options``, the spec's ``arm_angles_deg`` becomes ``arm_angles``, a goal given
through ``exit_arm`` is reported as ``exit_arm``.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any, Mapping

from cosim.errors import ParameterError

from .geometry import ENTRY, RING, RoundaboutSpec
from .grid_map import RoadMap, build_map, load_map_file
from .planner import PlanOptions, PlanResult, check_spot, paper_obstacle, plan

PAPER_OBSTACLE = "paper"
"""``obstacles: paper``: the paper case's obstacle (see planner.paper_obstacle)."""

_SPEC_PARAMS = ("island_radius", "n_lanes", "lane_width", "entry_lanes", "exit_lanes",
                "arm_length", "traffic")
_RENAMED = {"arm_angles_deg": "arm_angles"}


@dataclass
class Mission:
    """The built map, the resolved start pose and goal, and the plan."""

    road_map: RoadMap
    start: tuple[float, float, float]
    goal: tuple[float, float] | None
    exit_arm: int | None
    result: PlanResult
    map_time_s: float = 0.0


def _spec(p: Mapping[str, Any]) -> RoundaboutSpec:
    kw = {k: p[k] for k in _SPEC_PARAMS if k in p}
    outer = p.get("outer_radius", 0.0)
    kw["outer_radius"] = float(outer) if outer else None
    if "arm_angles" in p:
        kw["arm_angles_deg"] = tuple(p["arm_angles"])
    if "center" in p:
        if len(p["center"]) != 2:
            raise ParameterError(f"needs 2 numbers [x, y], got {p['center']}", "center")
        kw["center"] = tuple(p["center"])
    spec = RoundaboutSpec(**kw)
    obstacles = p.get("obstacles", PAPER_OBSTACLE)
    if obstacles == PAPER_OBSTACLE:
        return replace(spec, obstacles=(paper_obstacle(spec),))
    if obstacles in (None, "none"):
        return spec
    if isinstance(obstacles, (str, dict)):
        obstacles = [obstacles]
    if not isinstance(obstacles, (list, tuple)):
        raise ParameterError(f"expects 'paper', 'none' or a list of obstacles, got "
                             f"{obstacles!r}", "obstacles",
                             hint="items 'circle:x,y,r', 'rect:x,y,w,h[,deg]' or mappings")
    return replace(spec, obstacles=tuple(obstacles))


def road_map_of(p: Mapping[str, Any]) -> RoadMap:
    """The map: parametric, or ``map_file`` with rules from the parameters (``map_rules``)."""
    spec = _spec(p)
    cell = p.get("cell_size", 0.05)
    map_file = p.get("map_file", "")
    if not map_file:
        return build_map(spec, cell)
    origin = p.get("map_origin", []) or None
    if origin is not None and len(origin) != 2:
        raise ParameterError(f"needs 2 numbers [x, y] (south-west corner), got {origin}",
                             "map_origin")
    rules = spec if p.get("map_rules", "params") == "params" else None
    return load_map_file(map_file, cell, origin, p.get("map_threshold", 0.5), spec=rules)


def _start(p, road_map: RoadMap) -> tuple[float, float, float]:
    start = list(p.get("start", []) or [])
    if start:
        if len(start) != 3:
            raise ParameterError(f"needs 3 numbers [x m, y m, heading rad], got {start}",
                                 "start")
        return tuple(float(v) for v in start)
    if road_map.spec is None:
        raise ParameterError("a map without lane rules needs an explicit start", "start")
    return road_map.spec.arm_point(_entry_arm(p, road_map.spec), ENTRY)


def _entry_arm(p, spec: RoundaboutSpec) -> int:
    arm = int(p.get("entry_arm", 0))
    if not 0 <= arm < len(spec.arm_angles_deg):
        raise ParameterError(f"arm {arm} does not exist (0..{len(spec.arm_angles_deg) - 1})",
                             "entry_arm")
    return arm


def _exit_arm(p, road_map: RoadMap, start) -> int | None:
    arm = int(p.get("exit_arm", -1))
    if arm >= 0:
        return arm
    spec = road_map.spec
    lane = road_map.lane_at(start[0], start[1]) if spec is not None else 0
    if lane == 0 or road_map.sample(road_map.occupancy, start[0], start[1], True):
        check_spot(road_map, start[:2], "start", 0.0)   # off the road: say so first
    if lane == 0 or spec.lane(lane).kind == RING:
        raise ParameterError("no goal and no exit_arm, and the start is not on an arm (the "
                             "default exit is the next arm after the start's)", "exit_arm",
                             hint="give goal [x, y] or exit_arm")
    return spec.next_arm(spec.lane(lane).arm)


def _renamed(exc: ParameterError, goal_given: bool, own: set[str]) -> ParameterError:
    name = exc.param
    if name == "goal" and not goal_given:
        name = "exit_arm"
    elif name in _RENAMED:
        name = _RENAMED[name]
    elif name not in own:
        name = "planner_options"      # a planner option (or an unknown one)
    if name == exc.param:
        return exc
    return ParameterError(str(exc), name, hint=exc.hint)


def build_mission(p: Mapping[str, Any], own: set[str] | None = None) -> Mission:
    """Map and plan from the block's parameter values (a mapping; missing names take the
    planner's defaults). ``own``: the block's parameter names (kept in error messages)."""
    own = set(p) if own is None else own
    goal = list(p.get("goal", []) or [])
    try:
        t0 = time.perf_counter()
        road_map = road_map_of(p)
        map_time = time.perf_counter() - t0
        start = _start(p, road_map)
        exit_arm = None if goal else _exit_arm(p, road_map, start)
        options = p.get("planner_options", {}) or {}
        if not isinstance(options, dict):
            raise ParameterError(f"expects a mapping of planner options, got {options!r}",
                                 "planner_options", hint="e.g. {n_beams: 181, spacing: 0.1}")
        options = dict(options)
        for name in ("clearance", "turns", "exit_arm"):
            if name in options:
                raise ParameterError(f"set {name} as the block parameter, not in "
                                     "planner_options", "planner_options")
        options["clearance"] = float(p.get("clearance", PlanOptions.clearance))
        options["turns"] = int(p.get("turns", 1))
        options["exit_arm"] = exit_arm
        if goal and len(goal) != 2:
            raise ParameterError(f"needs 2 numbers [x, y], got {goal}", "goal")
        result = plan(road_map, start, goal or None, p.get("planner", "ls"), **options)
    except ParameterError as exc:
        raise _renamed(exc, bool(goal), own) from None
    if result.violations:
        v = result.violations[0]
        raise ParameterError(f"the planned path breaks a road rule ({v.kind} at "
                             f"({v.x:.2f}, {v.y:.2f}) m)", "planner_options",
                             hint="raise the clearance or lower smoothing")
    result.stats["map_time_s"] = map_time
    return Mission(road_map, start, tuple(goal) if goal else None, exit_arm, result, map_time)

