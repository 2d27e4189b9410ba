# yaml-language-server: $schema=../../../docs/diagram.schema.json
# ../rac_afc_measured_constant.yaml with subsystems: AFC from encoder and current readings.
extends: _afc.yaml
name: rac-afc-measured-constant
blocks:
  controller: {type: subsystem, params: {diagram: ../subsystems/rac_afc_measured.yaml, robot: $robot, gains: $gains}}
connections:
  - robot.pose -> controller.pose
  - robot.velocity -> controller.velocity
  - robot.wheel_angle -> controller.wheel_angle
  - robot.motor_current -> controller.motor_current
