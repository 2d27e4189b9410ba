# yaml-language-server: $schema=../../../docs/diagram.schema.json
# The robot with the sensors of the KF study: encoders, laser range finder (x, eq 34) and
# camera (pose), each measuring the plant.
extends: robot.yaml
name: robot-sensed
outports: [pose, velocity, wheel_speed, wheel_accel, wheel_angle, tau, motor_current,
           encoder_speed, lrf_x, camera_pose]
blocks:
  enc: {type: encoder, params: {pulses_per_rev: 2000}}
  lrf: {type: laser_range_finder}
  cam: {type: camera_pose}
connections:
  - plant.wheel_angle -> enc.wheel_angle
  - plant.pose -> lrf.pose, cam.pose
  - enc.speed -> encoder_speed
  - lrf.x_measured -> lrf_x
  - cam.pose_measured -> camera_pose
