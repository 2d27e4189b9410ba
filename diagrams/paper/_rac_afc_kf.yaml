# RAC-AFC-KF: RAC acts on the Kalman filter's pose (eq 31-39) from noisy sensors
# (subsystems/robot_sensed.yaml: encoders, laser range finder, camera), fused in the
# controller (subsystems/rac_afc_kf.yaml): encoders -> odometry (eq 7) for y and the KF
# input u = [V, phi_dot]; the laser range finder for x; the camera and odometry headings
# for phi (eq 33-34).
extends: _with_afc.yaml
name: rac-afc-kf
blocks:
  robot: {type: subsystem, params: {diagram: subsystems/robot_sensed.yaml}}
  controller: {type: subsystem,
               params: {diagram: subsystems/rac_afc_kf.yaml, robot: $robot, gains: $gains,
                        kt: $kt}}
connections:
  - robot.tau -> controller.tau
  - robot.wheel_accel -> controller.wheel_accel
  - robot.encoder_speed -> controller.encoder_speed
  - robot.lrf_x -> controller.lrf_x
  - robot.camera_pose -> controller.camera_pose
record:
  signals:
    - ref.pose
    - robot.plant.pose
    - controller.rac.error
    - robot.motor.tau
    - dist.torque
    - controller.afc.disturbance_est
    - controller.kf.pose
    - controller.meas.z
    - {signal: robot.plant.pose, as: pose2d, frame: map}
    - {signal: controller.kf.pose, as: pose2d, frame: map, topic: /controller/kf/pose/pose2d}
    - {signal: robot.plant.pose, as: transform2d, parent: map, child: base_link}
