# yaml-language-server: $schema=../../../docs/diagram.schema.json
# ../rac_afc_kf_constant.yaml with subsystems: RAC-AFC on the KF pose from the sensed robot.
extends: _afc.yaml
name: rac-afc-kf-constant
simulation:
  algebraic_loops: {allow: [[controller.afc, robot.plant]], tolerance: 1.0e-10}
blocks:
  robot: {type: subsystem, params: {diagram: ../subsystems/robot_sensed.yaml}}
  controller: {type: subsystem, params: {diagram: ../subsystems/rac_afc_kf.yaml, robot: $robot, gains: $gains}}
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
