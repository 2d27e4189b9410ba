# yaml-language-server: $schema=../../../docs/diagram.schema.json
# ../rac_afc_constant.yaml with subsystems: RAC-AFC (ideal AFC, algebraic loop solved).
extends: _afc.yaml
name: rac-afc-constant
simulation:
  algebraic_loops: {allow: [[controller.afc, robot.plant]], tolerance: 1.0e-10}
blocks:
  controller: {type: subsystem, params: {diagram: ../subsystems/rac_afc.yaml, robot: $robot, gains: $gains}}
connections:
  - robot.pose -> controller.pose
  - robot.velocity -> controller.velocity
  - robot.tau -> controller.tau
  - robot.wheel_accel -> controller.wheel_accel
