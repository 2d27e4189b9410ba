"""Planning entry point: ``plan(road_map, start_pose, goal, planner="ls"|"astar")``.

Checks every input first (one ParameterError naming the parameter), builds the route
(via points that impose the sweep round the island), runs the laser simulator or the A*
baseline on the same configuration-space mask and rules, smooths the waypoints into an
evenly spaced path, checks that path with :func:`rules.check_path` and returns a
:class:`PlanResult`.
"""
from __future__ import annotations

import difflib
import json
import math
import time
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

import numpy as np
from scipy import ndimage

from cosim.errors import ParameterError

from .astar import move_masks, move_tolerance, plan_astar, reachable
from .geometry import EXIT, RoundaboutSpec
from .grid_map import RoadMap, build_map
from .ls_planner import LSOptions, plan_ls
from .route import make_route
from .rules import (DEFAULT_TOLERANCE_DEG, Violation, check_path, min_clearance, path_length,
                    winding_angle)
from .smoothing import clearance_push, smooth_path

PLANNERS = ("ls", "astar")
ROBOT_HALF_TRACK = 0.75  # m, the paper's simulated WMR (b)


@dataclass(frozen=True)
class PlanOptions:
    """Options common to both planners (metres, degrees); ``ls`` holds the LS tunables."""

    clearance: float = ROBOT_HALF_TRACK + 0.1
    tolerance_deg: float = 60.0
    check_tolerance_deg: float = DEFAULT_TOLERANCE_DEG
    spacing: float = 0.1
    smoothing: float = 0.75
    turns: int = 0
    exit_arm: int | None = None
    via_spacing_deg: float = 90.0
    ls: LSOptions = field(default_factory=LSOptions)

    def with_overrides(self, **kw) -> "PlanOptions":
        mine = {f.name for f in fields(self)} - {"ls"}
        theirs = {f.name for f in fields(LSOptions)}
        unknown = set(kw) - mine - theirs
        if unknown:
            name = sorted(unknown)[0]
            near = difflib.get_close_matches(name, sorted(mine | theirs), n=1)
            raise ParameterError(f"unknown planner option '{name}'", name,
                                 hint=f"did you mean '{near[0]}'?" if near else None)
        ls = replace(self.ls, **{k: v for k, v in kw.items() if k in theirs})
        return replace(self, ls=ls, **{k: v for k, v in kw.items() if k in mine})

    def validate(self) -> None:
        def positive(name, v, allow_zero=False):
            ok = isinstance(v, (int, float)) and math.isfinite(v) and (v >= 0 if allow_zero
                                                                         else v > 0)
            if not ok:
                what = "non-negative" if allow_zero else "positive"
                raise ParameterError(f"{name} must be a {what} number, got {v!r}", name)
        positive("clearance", self.clearance, True)
        positive("spacing", self.spacing)
        positive("smoothing", self.smoothing, True)
        for name in ("beam_length", "min_step", "merge_radius", "edge_jump", "heuristic_weight"):
            positive(name, getattr(self.ls, name))
        if not 0 < self.tolerance_deg < 90:
            raise ParameterError(f"tolerance_deg must be in (0, 90), got {self.tolerance_deg}",
                                 "tolerance_deg")
        if not 0 < self.via_spacing_deg <= 180:
            raise ParameterError("via_spacing_deg must be in (0, 180]", "via_spacing_deg")
        if self.exit_arm is not None and (not isinstance(self.exit_arm, int)
                                          or isinstance(self.exit_arm, bool)):
            raise ParameterError(f"exit_arm must be an arm index, got {self.exit_arm!r}",
                                 "exit_arm")
        if not isinstance(self.turns, int) or self.turns < 0:
            raise ParameterError(f"turns must be an integer >= 0, got {self.turns!r}", "turns")
        if not isinstance(self.ls.n_beams, int) or self.ls.n_beams < 3:
            raise ParameterError("n_beams must be an integer >= 3", "n_beams")


@dataclass
class PlanResult:
    """Waypoints and smoothed path ([x, y] lists, m), the beams cast (pairs of points),
    statistics, the via points used and the rule violations found (should be none)."""

    waypoints: list
    path: list
    beams: list
    stats: dict
    vias: list = field(default_factory=list)
    violations: list[Violation] = field(default_factory=list)

    def to_dict(self, beams: bool = False) -> dict:
        out = {"waypoints": self.waypoints, "path": self.path, "vias": self.vias,
               "stats": self.stats, "violations": [asdict(v) for v in self.violations]}
        if beams:
            out["beams"] = self.beams
        return out

    def save(self, path, beams: bool = False) -> None:
        """Write the path as CSV (x,y per line) or everything as JSON, by extension."""
        path = Path(path)
        if path.suffix.lower() == ".json":
            path.write_text(json.dumps(self.to_dict(beams), indent=1))
        elif path.suffix.lower() == ".csv":
            np.savetxt(path, np.asarray(self.path), fmt="%.6f", delimiter=",", header="x,y",
                       comments="")
        else:
            raise ParameterError(f"output file must end in .csv or .json, got '{path.name}'",
                                 "output")


def _point(value, n: int, name: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        vals = ()
    if len(vals) != n or not all(math.isfinite(v) for v in vals):
        what = "x, y, heading" if n == 3 else "x, y"
        raise ParameterError(f"{name} must be {n} finite numbers ({what}), got {value!r}", name)
    return vals


def check_spot(road_map: RoadMap, xy, name: str, clearance: float) -> None:
    x, y = xy
    row, col = road_map.cell_of(x, y)
    where = f"{name} ({x:g}, {y:g}) m"
    if not road_map.inside(row, col):
        raise ParameterError(f"{where} is outside the map", name)
    if road_map.occupancy[row, col]:
        on_road = road_map.lane_id[row, col] > 0
        what = "inside an obstacle" if on_road else "off the road (or inside an obstacle)"
        raise ParameterError(f"{where} is {what}", name, hint="pick a point on a free lane")
    have = float(road_map.clearance_map()[row, col])
    if have < clearance - 1e-9:
        raise ParameterError(f"{where} is only {have:.2f} m from an obstacle or curb, less than "
                             f"the clearance {clearance:g} m", name,
                             hint="move it towards the lane centre or lower clearance")


def _check_heading(road_map: RoadMap, start) -> None:
    legal = road_map.sample(road_map.direction, start[0], start[1], np.nan)
    if not np.isnan(legal):
        dev = abs((start[2] - legal + math.pi) % (2 * math.pi) - math.pi)
        if dev > math.pi / 2:
            raise ParameterError(
                f"start heading {math.degrees(start[2]):.0f} deg is against the lane's legal "
                f"direction ({math.degrees(legal):.0f} deg)", "start",
                hint="heading is in radians, counter-clockwise from +x")


def _check_road_width(spec: RoundaboutSpec | None, clearance: float) -> None:
    if spec is None:
        return
    ring = spec.outer_radius - spec.island_radius
    arm = (spec.entry_lanes + spec.exit_lanes) * spec.lane_width
    if min(ring, arm) <= 2 * clearance:
        raise ParameterError(f"the road ({min(ring, arm):g} m wide) is too narrow for clearance "
                             f"{clearance:g} m on both sides", "lane_width",
                             hint="widen the lanes or lower clearance")


def _check_reachable(road_map, blocked, route, opts) -> None:
    """Goal and via points must be connected to the start by free road, and reachable from it
    by legal moves (directed search over the A* move graph, before any planning)."""
    pts = [route.start[:2], *route.vias, route.goal]
    labels, _ = ndimage.label(~blocked, structure=np.ones((3, 3), int))
    ids = [int(road_map.sample(labels, x, y, 0)) for x, y in pts]
    if len(set(ids)) > 1 or 0 in ids:
        raise ParameterError("goal unreachable: start and goal are not connected by free road "
                             "(an obstacle or the clearance cuts the road)", "goal",
                             hint="move the goal or obstacle, or lower clearance")
    tol = move_tolerance(opts.tolerance_deg, opts.check_tolerance_deg)
    masks = move_masks(blocked, road_map.direction, math.cos(math.radians(tol)))
    row, col = road_map.cell_of(*route.start[:2])
    seen = reachable(masks, (int(row), int(col)))
    for x, y in pts[1:]:
        if not road_map.sample(seen, x, y, False):
            raise ParameterError(
                f"goal unreachable under the road rules: no legal way from the start to "
                f"({x:.2f}, {y:.2f}) m without driving against a lane's direction", "goal",
                hint="pick a goal on an exit lane (or a ring lane) downstream of the start")


def plan(road_map: RoadMap, start_pose, goal=None, planner: str = "ls",
         options: PlanOptions | None = None, **overrides) -> PlanResult:
    """Plan from ``start_pose`` (x, y, heading rad) to ``goal`` (x, y) or to
    ``exit_arm`` (its exit lane centre 1.5 m before the arm's end).

    ``planner``: "ls" (laser simulator) or "astar". Options: a :class:`PlanOptions` and/or
    keyword overrides of its fields or of :class:`LSOptions` fields (``clearance=1.0``,
    ``turns=1``, ``n_beams=181``...). Raises ParameterError (naming the parameter) for bad
    input, before planning; for a goal the planner cannot reach, after.
    """
    t0 = time.perf_counter()
    opts = (options or PlanOptions()).with_overrides(**overrides)
    opts.validate()
    if planner not in PLANNERS:
        raise ParameterError(f"unknown planner '{planner}'", "planner", hint="use 'ls' or 'astar'")
    start = _point(start_pose, 3, "start")
    if goal is None:
        if opts.exit_arm is None or road_map.spec is None:
            raise ParameterError("give a goal (x, y) or an exit_arm", "goal")
        goal = road_map.spec.arm_point(opts.exit_arm, EXIT)[:2]
    goal = _point(goal, 2, "goal")
    _check_road_width(road_map.spec, opts.clearance)
    check_spot(road_map, start[:2], "start", opts.clearance)
    check_spot(road_map, goal, "goal", opts.clearance)
    _check_heading(road_map, start)
    blocked = road_map.blocked(opts.clearance)
    route = make_route(road_map, start, goal, opts.turns, opts.clearance, opts.via_spacing_deg)
    _check_reachable(road_map, blocked, route, opts)
    t_search = time.perf_counter()
    if planner == "ls":
        waypoints, beams, stats = plan_ls(road_map, blocked, route, opts.tolerance_deg, opts.ls)
    else:
        waypoints, beams, stats = plan_astar(road_map, blocked, route, opts.tolerance_deg,
                                             opts.ls.beam_length, opts.check_tolerance_deg)
    t_smooth = time.perf_counter()

    def check(p):
        return check_path(road_map, p, opts.clearance, opts.check_tolerance_deg)

    push = clearance_push(road_map, opts.clearance)
    path, smooth_info = smooth_path(waypoints, opts.spacing, opts.smoothing, check, push)
    violations = check(path)
    t_end = time.perf_counter()
    stats.update(smooth_info)
    stats.update(_measures(road_map, path, waypoints, route, opts, violations))
    stats.update({"planner": planner, "n_beams": len(beams),
                  "search_time_s": t_smooth - t_search, "smooth_time_s": t_end - t_smooth,
                  "plan_time_s": t_end - t0})
    return PlanResult(waypoints.tolist(), path.tolist(), beams, stats,
                      [list(v) for v in route.vias], violations)


def _measures(road_map, path, waypoints, route, opts, violations) -> dict:
    out = {"length_m": path_length(path), "waypoint_length_m": path_length(waypoints),
           "min_clearance_m": min_clearance(road_map, path), "clearance_m": opts.clearance,
           "violations": len(violations), "n_waypoints": len(waypoints),
           "n_path_points": len(path), "sweep_rad": route.sweep, "turns": route.turns,
           "entry_arm": route.entry_arm, "exit_arm": route.exit_arm,
           "cell_size_m": road_map.cell_size, "traffic": road_map.traffic}
    if road_map.spec is not None:
        out["winding_rad"] = winding_angle(path, road_map.spec.center)
    return out


def paper_obstacle(spec: RoundaboutSpec) -> dict:
    """The paper case's obstacle: a 0.5 m circle on the inner lane centre, half way round
    the island from arm 0 in the legal sense."""
    r_inner = spec.lanes[0].offset
    th = spec.arm_angles[0] + spec.sign * math.pi
    return {"type": "circle", "radius": 0.5,
            "center": [spec.center[0] + r_inner * math.cos(th),
                       spec.center[1] + r_inner * math.sin(th)]}


def paper_case(traffic: str = "left", cell_size: float = 0.05, obstacle: bool = True,
               **spec_params) -> tuple[RoadMap, dict]:
    """The paper's Figure 4 case on the default roundabout: start on arm 0's entry lane,
    one full turn past the entry arm, leave by the next arm; one obstacle (see
    :func:`paper_obstacle`). Returns (road_map, keyword arguments for :func:`plan`)."""
    spec = RoundaboutSpec(traffic=traffic, **spec_params)
    if obstacle:
        spec = replace(spec, obstacles=(paper_obstacle(spec),))
    road_map = build_map(spec, cell_size)
    start = spec.arm_point(0, "entry")
    return road_map, {"start_pose": start, "exit_arm": spec.next_arm(0), "turns": 1}
