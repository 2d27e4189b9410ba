"""Roundabout reference: plan a rule-abiding path through a roundabout, then follow it at V."""
from __future__ import annotations

import dataclasses

from cosim.block import CONTINUOUS, Param
from cosim.errors import ParameterError

from blocks.trajectory.path import ArcLengthSpline, SpeedProfile
from blocks.trajectory.trajectory import Trajectory

from . import scene
from .mission import PAPER_OBSTACLE, build_mission
from .planner import PLANNERS, PlanOptions

TIMING_KEYS = ("map_time_s", "search_time_s", "smooth_time_s", "plan_time_s")


class RoundaboutReference(Trajectory):
    """Reference q_d of eq 17 through a roundabout: grid map, LS (or A*) plan, spline, speed V.

    In check() (before any step runs): the map is built from the parameters (or read from
    map_file with the lane rules of the parameters), the mission resolved (start: the
    entry lane of entry_arm unless given; goal: a point, or the exit lane of exit_arm;
    exit_arm -1 = the next arm after the start's, so turns 1 is the paper's "enter, full
    360 degree rotation, leave", Figure 4) and planned by the laser simulator or A* under
    the road rules of the traffic side (docs/planner.md). Bad input (start or goal off the
    road or in an obstacle, goal unreachable under the rules, a map file that is not a
    grid, lanes wider than the road ...) is a ParameterError naming the parameter.
    The smoothed path is then travelled exactly as by the trajectory block (same spline
    and speed-profile code, same outputs): arc-length cubic spline, s(t) at speed V with
    smooth ramps of ramp_time at both ends, phi = path tangent (unwrapped),
    velocity = p'(s) s_dot, accel = p''(s) s_dot^2 + p'(s) s_ddot.
    initialize publishes at t = 0 (publish: true): /map (foxglove.Grid), /map/obstacles,
    /map/directions, /plan/path, /plan/beams (foxglove.SceneUpdate), /plan/poses
    (foxglove.PosesInFrame), and logs the plan statistics.
    """

    type_name = "roundabout_reference"
    params = (
        Param("traffic", kind="choice", default="left", choices=("left", "right"),
              doc="left: clockwise, drive on the left (Malaysia, the paper); right: "
                  "counter-clockwise"),
        Param("island_radius", kind="float", default=3.5, unit="m",
              doc="radius of the central island"),
        Param("n_lanes", kind="int", default=2, doc="circulating lanes"),
        Param("lane_width", kind="float", default=2.0, unit="m", doc="width of every lane"),
        Param("outer_radius", kind="float", default=0.0, unit="m",
              doc="outer radius of the ring (0 = island_radius + n_lanes lane_width)"),
        Param("arm_angles", kind="vector", default=[0.0, 90.0, 180.0, 270.0], unit="deg",
              doc="directions of the approach arms"),
        Param("entry_lanes", kind="int", default=1, doc="entry lanes per arm"),
        Param("exit_lanes", kind="int", default=1, doc="exit lanes per arm"),
        Param("arm_length", kind="float", default=7.0, unit="m",
              doc="length of the arms beyond the ring"),
        Param("center", kind="vector", default=[0.0, 0.0], unit="m", doc="centre of the island"),
        Param("obstacles", kind="any", default=PAPER_OBSTACLE,
              doc="'paper' (0.5 m circle on the inner lane half way round), 'none', or a list "
              "of 'circle:x,y,r' / 'rect:x,y,w,h[,deg]' / mappings"),
        Param("cell_size", kind="float", default=0.05, unit="m", doc="grid cell size"),
        Param("map_file", kind="str", default="",
              doc="PNG (dark = occupied) or CSV occupancy grid, first row north ('' = none)"),
        Param("map_origin", kind="vector", default=[], unit="m",
              doc="south-west corner of map_file (default: the parametric map's corner)"),
        Param("map_threshold", kind="float", default=0.5,
              doc="CSV values >= this are occupied"),
        Param("map_rules", kind="choice", default="params",
              doc="lane/direction rules of a map file: from the parameters, or none",
              choices=("params", "none")),
        Param("start", kind="vector", default=[],
              doc="start pose [x m, y m, heading rad] ([] = the entry lane of entry_arm)"),
        Param("entry_arm", kind="int", default=0, doc="arm of the default start"),
        Param("goal", kind="vector", default=[], unit="m",
              doc="goal [x, y] ([] = the exit lane of exit_arm)"),
        Param("exit_arm", kind="int", default=-1,
              doc="arm to leave by when no goal is given (-1 = the next arm after the start's)"),
        Param("turns", kind="int", default=1, doc="extra full turns round the island",
              low=0),
        Param("planner", kind="choice", default="ls",
              doc="laser simulator or A* baseline", choices=PLANNERS),
        Param("clearance", kind="float", default=PlanOptions.clearance, unit="m",
              doc="minimum distance of the path to curbs and obstacles (robot half-track + margin)",
              low=0.0),
        Param("planner_options", kind="any", default={},
              doc="more planner options (spacing, smoothing, n_beams, beam_length, ...; "
              "docs/planner.md)"),
        Param("speed", kind="float", default=0.5, unit="m/s", doc="path speed V", low=0.0),
        Param("ramp_time", kind="float", default=1.0, unit="s",
              doc="duration of the smooth start/stop (0 = none)", low=0.0),
        Param("knot_spacing", kind="float", default=0.02, unit="m",
              doc="knot spacing of the arc-length spline", low=1e-4),
        Param("publish", kind="bool", default=True,
              doc="publish map, plan and beams to the trace at t = 0"),
    )
    sample_time = CONTINUOUS

    def check(self) -> None:
        if not self.speed > 0.0:
            raise ParameterError(f"must be > 0, got {self.speed:g}", "speed")
        values = {p.name: getattr(self, p.name) for p in self.params}
        self.mission = build_mission(values, own=set(values))
        self._spline = ArcLengthSpline(self.mission.result.path, self.knot_spacing)
        length = self._spline.length
        if length < self.speed * self.ramp_time:
            raise ParameterError(
                f"the planned path ({length:.3g} m) is shorter than the start and stop ramps "
                f"(speed * ramp_time = {self.speed * self.ramp_time:.3g} m)", "ramp_time")
        self._profile = SpeedProfile(self.speed, self.ramp_time, length)

    @property
    def road_map(self):
        return self.mission.road_map

    @property
    def plan(self):
        """The PlanResult (waypoints, path, beams, stats)."""
        return self.mission.result

    def initialize(self, ctx) -> None:
        self.use_path_kernel()   # the planner ran in check; the per-step lookup is the kernel
        self.output(0.0)
        if ctx.log is not None:
            ctx.log("info", self.summary())
            if ctx.stop_time < self.duration:
                ctx.log("info", f"the run stops at {ctx.stop_time:g} s, before the reference "
                                f"reaches the goal at {self.duration:.2f} s")
        if self.publish and ctx.publish is not None:
            rm = self.road_map
            # no wall-clock timings in messages (they go to the trace's timing metadata)
            res = dataclasses.replace(self.plan, stats={
                k: v for k, v in self.plan.stats.items() if k not in TIMING_KEYS})
            ctx.publish("/map", "foxglove.Grid", scene.map_grid(rm))
            ctx.publish("/map/obstacles", "foxglove.SceneUpdate", scene.obstacles_scene(rm))
            ctx.publish("/map/directions", "foxglove.SceneUpdate", scene.directions_scene(rm))
            ctx.publish("/plan/path", "foxglove.SceneUpdate", scene.path_scene(res))
            ctx.publish("/plan/beams", "foxglove.SceneUpdate", scene.beams_scene(res))
            ctx.publish("/plan/poses", "foxglove.PosesInFrame", scene.plan_poses(res))

    def timings(self) -> dict[str, float]:
        """Wall-clock seconds of planning (map, search, smoothing, total): the run writes them
        into the trace's ``timing`` metadata, never into messages."""
        return {k: float(v) for k, v in self.plan.stats.items() if k in TIMING_KEYS}

    def summary(self) -> str:
        st = self.plan.stats
        return (f"{st['planner'].upper()} plan, {st['traffic'] or 'no'}-hand traffic: "
                f"{st['length_m']:.2f} m, {st['n_waypoints']} waypoints, min clearance "
                f"{st['min_clearance_m']:.3f} m (stated {st['clearance_m']:g} m), "
                f"{st['violations']} rule violations, winding "
                f"{st.get('winding_rad', float('nan')) * 57.29577951308232:.1f} deg, planned "
                f"on a {st['cell_size_m']:g} m grid; "
                f"reference {self.duration:.2f} s at {self.speed:g} m/s")
