# yaml-language-server: $schema=../../../docs/diagram.schema.json
# RAC-AFC acting on the Kalman filter's pose (eq 31-39): odometry (eq 7) from the encoder
# speeds gives y and the KF input u = [V, phi_dot]; the laser x and the camera and odometry
# headings form the measurement z (eq 33-34).
extends: rac_afc.yaml
name: rac-afc-kf-controller
inports: [pose_ref, vel_ref, acc_ref, tau, wheel_accel, encoder_speed, lrf_x, camera_pose]
outports: [current, error, disturbance_est, kf_pose, z]
blocks:
  odo:  {type: odometry, params: {r: $robot.r, b: $robot.b, d: $robot.d}}
  meas: {type: pose_measurement}
  kf:   {type: kalman_pose, params: {d: 0.03}}
  vel:  {type: world_velocity, params: {d: 0.03}}
connections:
  - encoder_speed -> odo.wheel_speed
  - lrf_x -> meas.lrf_x
  - camera_pose -> meas.camera_pose
  - odo.pose -> meas.odometry_pose
  - odo.body_velocity -> kf.u, vel.body_velocity
  - meas.z -> kf.z, z
  - kf.pose -> rac.pose, vel.pose, kf_pose
  - vel.velocity -> rac.velocity
