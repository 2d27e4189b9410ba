# _base.yaml for every controller with an AFC (_rac_afc.yaml, _rac_afc_measured.yaml,
# _rac_afc_kf.yaml): the ideal AFC's algebraic loop (torque -> wheel acceleration -> AFC)
# is allowed and solved in every step and solver stage, and the AFC's disturbance estimate
# is recorded too.
extends: _base.yaml
name: paper-base-afc
simulation:
  algebraic_loops: {allow: [[controller.afc, robot.plant]], tolerance: 1.0e-10}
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
