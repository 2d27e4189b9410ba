"""``cosim plan``: plan a path through a roundabout from the command line.

``register(subparsers)`` adds the sub-command to an argparse subparsers object; the handler
returns an exit code and lets bad input through as ``cosim.InputError`` (a ParameterError
naming the flag, or an output path that cannot be written; the cosim CLI prints it as one
line, exit 2). With no options it plans the paper's case (Figure 4): left-hand traffic, enter by
arm 0, one full turn, leave by the next arm, one obstacle.
"""
from __future__ import annotations

import argparse
import math
from dataclasses import replace
from pathlib import Path

from cosim import InputError, ParameterError

from blocks.roundabout.geometry import RoundaboutSpec
from blocks.roundabout.grid_map import build_map, load_map_file
from blocks.roundabout.planner import PLANNERS, PlanOptions, paper_obstacle, plan


def register(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "plan", help="plan a path through a roundabout (laser simulator or A*)",
        description="Plan a rule-abiding path through a roundabout grid map. Defaults: the "
                    "paper's case (enter by arm 0, one full turn, leave by the next arm).")
    m = p.add_argument_group("map")
    m.add_argument("--map-file",
                   help="PNG (dark = occupied) or CSV occupancy grid, first row north")
    m.add_argument("--map-origin", metavar="X,Y", help="south-west corner of a map file (m)")
    m.add_argument("--rules", choices=("params", "none"), default="params",
                   help="lane/direction layers of a map file: from the map parameters, or none")
    m.add_argument("--cell-size", type=float, default=0.05, help="grid cell size (m)")
    m.add_argument("--island-radius", type=float, default=3.5, help="central island radius (m)")
    m.add_argument("--outer-radius", type=float, help="outer radius of the ring (m)")
    m.add_argument("--lanes", type=int, default=2, help="circulating lanes")
    m.add_argument("--lane-width", type=float, default=2.0, help="lane width (m)")
    m.add_argument("--arms", type=int, help="number of evenly spaced arms (first at 0 deg)")
    m.add_argument("--arm-angles", metavar="A,B,...", help="arm angles in degrees")
    m.add_argument("--entry-lanes", type=int, default=1, help="entry lanes per arm")
    m.add_argument("--exit-lanes", type=int, default=1, help="exit lanes per arm")
    m.add_argument("--arm-length", type=float, default=7.0, help="arm length beyond the ring (m)")
    m.add_argument("--traffic", choices=("left", "right"), default="left",
                   help="left: clockwise, drive on the left (Malaysia); right: counter-clockwise")
    m.add_argument("--obstacle", action="append", metavar="SPEC",
                   help="'circle:x,y,r' or 'rect:x,y,w,h[,deg]' (repeatable; replaces the default)")
    m.add_argument("--no-obstacles", action="store_true", help="no obstacle at all")
    q = p.add_argument_group("mission")
    q.add_argument("--start", metavar="X,Y,HEADING_DEG",
                   help="start pose, heading in degrees (default: arm 0 entry); write "
                        "--start=-13,1,0 when x is negative")
    q.add_argument("--goal", metavar="X,Y", help="goal point (--goal=-1,13 when x is negative)")
    q.add_argument("--exit-arm", type=int, help="leave by this arm (index into the arm angles)")
    q.add_argument("--turns", type=int, help="extra full turns round the island")
    o = p.add_argument_group("planner")
    o.add_argument("--planner", choices=PLANNERS, default="ls")
    o.add_argument("--clearance", type=float, default=PlanOptions.clearance,
                   help="minimum distance to obstacles and curbs (m)")
    o.add_argument("--spacing", type=float, default=PlanOptions.spacing,
                   help="path point spacing (m)")
    o.add_argument("--smoothing", type=float, default=PlanOptions.smoothing,
                   help="Gaussian smoothing sigma (m), 0 = none")
    o.add_argument("--beams", type=int, help="LS beams per scan")
    o.add_argument("--beam-length", type=float, help="LS beam length (m)")
    w = p.add_argument_group("output")
    w.add_argument("-o", "--output", help="path.csv (x,y) or plan.json (everything)")
    w.add_argument("--with-beams", action="store_true", help="include the beams in JSON output")
    w.add_argument("--png", help="plot of map, beams and path")
    w.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(func=handler)
    return p


def _numbers(text: str | None, n: int | None, name: str) -> list[float] | None:
    if text is None:
        return None
    try:
        vals = [float(t) for t in text.split(",")]
    except ValueError:
        vals = []
    if not vals or (n is not None and len(vals) != n) or not all(map(math.isfinite, vals)):
        want = f"{n} comma-separated numbers" if n else "comma-separated numbers"
        raise ParameterError(f"--{name.replace('_', '-')} needs {want}, got '{text}'", name)
    return vals


def _spec(args) -> RoundaboutSpec:
    if args.arm_angles is not None:
        angles = tuple(_numbers(args.arm_angles, None, "arm_angles"))
    elif args.arms is not None:
        if args.arms < 1:
            raise ParameterError(f"--arms must be >= 1, got {args.arms}", "arms")
        angles = tuple(360.0 * k / args.arms for k in range(args.arms))
    else:
        angles = (0.0, 90.0, 180.0, 270.0)
    spec = RoundaboutSpec(island_radius=args.island_radius, n_lanes=args.lanes,
                          lane_width=args.lane_width, outer_radius=args.outer_radius,
                          arm_angles_deg=angles, entry_lanes=args.entry_lanes,
                          exit_lanes=args.exit_lanes, arm_length=args.arm_length,
                          traffic=args.traffic)
    if args.no_obstacles:
        return spec
    obstacles = args.obstacle if args.obstacle else [paper_obstacle(spec)]
    return replace(spec, obstacles=tuple(obstacles))


def _road_map(args):
    spec = _spec(args)
    if args.map_file is None:
        return build_map(spec, args.cell_size)
    origin = _numbers(args.map_origin, 2, "map_origin")
    return load_map_file(args.map_file, args.cell_size, origin,
                         spec=spec if args.rules == "params" else None)


def _check_png(path: str) -> None:
    """--png names a picture matplotlib can write, in an existing folder."""
    from matplotlib.backend_bases import FigureCanvasBase

    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix and suffix not in FigureCanvasBase.get_supported_filetypes():
        raise InputError(f"--png {path}: unknown picture format '.{suffix}' (use .png)")
    _check_folder("--png", path)


def _check_folder(flag: str, path: str) -> None:
    folder = Path(path).parent
    if not folder.is_dir():
        raise InputError(f"{flag} {path}: no such folder {folder}")


def _write(flag: str, path: str, write) -> None:
    """Run ``write()``; an OSError (no permission, a folder in the way) is bad input."""
    try:
        write()
    except OSError as exc:
        raise InputError(f"{flag} {path}: cannot write ({exc.strerror or exc})") from None


def handler(args) -> int:
    if args.output:
        _check_folder("-o", args.output)
    if args.png:
        _check_png(args.png)
    road_map = _road_map(args)
    spec = road_map.spec
    start = _numbers(args.start, 3, "start")
    if start is None:
        if spec is None:
            raise ParameterError("--start is needed for a map without lane rules", "start")
        start = list(spec.arm_point(0, "entry"))
    else:
        start[2] = math.radians(start[2])
    goal = _numbers(args.goal, 2, "goal")
    exit_arm, turns = args.exit_arm, args.turns
    if goal is None and exit_arm is None and spec is not None:
        exit_arm, turns = spec.next_arm(0), 1 if turns is None else turns
    overrides = {"clearance": args.clearance, "spacing": args.spacing,
                 "smoothing": args.smoothing, "turns": turns or 0, "exit_arm": exit_arm}
    if args.beams is not None:
        overrides["n_beams"] = args.beams
    if args.beam_length is not None:
        overrides["beam_length"] = args.beam_length
    result = plan(road_map, start, goal, args.planner, **overrides)
    if args.output:
        _write("-o", args.output, lambda: result.save(args.output, beams=args.with_beams))
    if args.png:
        from .plotting import plot_plan

        _write("--png", args.png, lambda: plot_plan(road_map, result, args.png))
    if not args.quiet:
        st = result.stats
        print(f"{args.planner.upper()} plan: {st['length_m']:.2f} m, min clearance "
              f"{st['min_clearance_m']:.3f} m (stated {st['clearance_m']:g} m), "
              f"{st['violations']} rule violations, {st['n_waypoints']} waypoints, "
              f"{len(result.path)} path points, {st['plan_time_s']:.3f} s")
        for what, path in (("path", args.output), ("plot", args.png)):
            if path:
                print(f"wrote {what} {path}")
    return 0
