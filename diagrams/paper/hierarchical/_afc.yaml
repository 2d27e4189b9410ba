# yaml-language-server: $schema=../../../docs/diagram.schema.json
# _base.yaml recording the AFC's disturbance estimate too (every case with an AFC).
extends: _base.yaml
name: paper-base-afc-hierarchical
record:
  signals:
    - ref.pose
    - robot.plant.pose
    - controller.rac.error
    - robot.motor.tau
    - dist.torque
    - controller.afc.disturbance_est
    - {signal: robot.plant.pose, as: pose2d, frame: map}
    - {signal: robot.plant.pose, as: transform2d, parent: map, child: base_link}
