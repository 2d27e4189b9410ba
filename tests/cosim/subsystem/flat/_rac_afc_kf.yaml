# RAC-AFC-KF: RAC acts on the Kalman filter's pose (eq 31-39) from noisy sensors: encoders ->
# odometry (eq 7) for y and the KF input u = [V, phi_dot]; the laser range finder for x; the
# camera and odometry headings fused for phi (eq 33-34).
extends: _rac_afc.yaml
name: rac-afc-kf
blocks:
  enc:   {type: encoder, params: {pulses_per_rev: 2000}}
  odo:   {type: odometry, params: {r: $robot.r, b: $robot.b, d: $robot.d}}
  lrf:   {type: laser_range_finder}
  cam:   {type: camera_pose}
  meas:  {type: pose_measurement}
  kf:    {type: kalman_pose, params: {d: 0.03}}
  vel:   {type: world_velocity, params: {d: 0.03}}
connections:
  - plant.wheel_angle -> enc.wheel_angle
  - enc.speed -> odo.wheel_speed
  - plant.pose -> lrf.pose, cam.pose
  - lrf.x_measured -> meas.lrf_x
  - odo.pose -> meas.odometry_pose
  - cam.pose_measured -> meas.camera_pose
  - odo.body_velocity -> kf.u, vel.body_velocity
  - meas.z -> kf.z
  - kf.pose -> rac.pose, vel.pose
  - vel.velocity -> rac.velocity
record:
  signals:
    - ref.pose
    - plant.pose
    - rac.error
    - motor.tau
    - dist.torque
    - afc.disturbance_est
    - kf.pose
    - meas.z
    - {signal: plant.pose, as: pose2d, frame: map}
    - {signal: kf.pose, as: pose2d, frame: map, topic: /kf/pose/pose2d}
    - {signal: plant.pose, as: transform2d, parent: map, child: base_link}
