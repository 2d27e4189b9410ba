# yaml-language-server: $schema=../docs/diagram.schema.json
# The roundabout study (paper section "Mobile robot path planning", Figures 4 and 15): the
# laser-simulator plan through a left-hand-traffic roundabout (enter by arm 0, one full
# 360 degree rotation, leave by the next arm, one obstacle on the inner lane) followed by
# RAC-AFC-KF with the fuzzy IN of Tables 1-2 in both RAC and AFC, the Kalman filter over
# the noisy encoders, laser range finder and camera, the DC motors and the paper's constant
# 0.1 N m disturbance on both wheels (Figure 6). See docs/roundabout.md.
extends: paper/_rac_afc_kf.yaml
name: roundabout-rac-afc-kf
simulation:
  stop_time: auto        # the planned path's duration (111.7 s at 0.5 m/s with its ramps) + 1 s
parameters:
  start: [13.0, -1.0, -3.141592653589793]   # arm 0's entry lane, 1.5 m before its end, heading west
  roundabout:            # the map of docs/planner.md (the paper gives no dimensions)
    traffic: left
    island_radius: 3.5
    n_lanes: 2
    lane_width: 2.0
    arm_angles: [0.0, 90.0, 180.0, 270.0]
    arm_length: 7.0
    obstacles: paper     # a 0.5 m circle on the inner lane, half way round
    cell_size: 0.05
  # Table 1 in radians of heading relative to the entry heading (= start[2]): the run's
  # unwrapped heading spans about +0.7 .. -5.7 rad from it (docs/robot-model.md)
  fuzzy_heading: {phi_unit: rad, phi_origin: -3.141592653589793}
  mission: {exit_arm: -1, turns: 1, planner: ls, clearance: 0.85}   # clearance = b + 0.1 m
blocks:
  ref:   {type: roundabout_reference,
          params: [$roundabout, $mission, {start: $start, speed: 0.5, ramp_time: 1.0}]}
  robot: {type: subsystem, params: {pose0: $start}}
  controller: {type: subsystem,
               params: {diagram: paper/subsystems/rac_afc_kf_fuzzy.yaml, pose0: $start,
                        fuzzy_params: $fuzzy_heading}}
  dist:  {type: constant_torque, params: {value: $disturbance.constant}}
record:
  every: 0.01
  signals:
    - ref.pose
    - ref.velocity
    - robot.plant.pose
    - controller.kf.pose
    - controller.rac.error
    - controller.fuzzy.inertia
    - controller.fuzzy.saturated
    - robot.motor.tau
    - dist.torque
    - controller.afc.disturbance_est
    - controller.meas.z
    - {signal: ref.pose, as: pose2d, frame: map, topic: /ref/pose/pose2d}
    - {signal: robot.plant.pose, as: pose2d, frame: map}
    - {signal: controller.kf.pose, as: pose2d, frame: map, topic: /controller/kf/pose/pose2d}
    - {signal: robot.plant.pose, as: transform2d, parent: map, child: base_link}
