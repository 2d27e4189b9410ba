# yaml-language-server: $schema=../../../docs/diagram.schema.json
# ../rac_constant.yaml with subsystems: RAC alone under the constant disturbance of Figure 6.
extends: _base.yaml
name: rac-constant
blocks:
  controller: {type: subsystem, params: {diagram: ../subsystems/rac.yaml, robot: $robot, gains: $gains}}
connections:
  - robot.pose -> controller.pose
  - robot.velocity -> controller.velocity
