# RAC-AFC: RAC's torque command plus the AFC estimate of eq 14, tau_d* = tau - IN theta_ddot,
# in its ideal form: the loop torque -> wheel acceleration -> AFC is algebraic and solved
# by the engine in every step and solver stage.
extends: _base.yaml
name: rac-afc
simulation:
  algebraic_loops: {allow: [[afc, plant]], tolerance: 1.0e-10}
blocks:
  rac: {type: rac, params: [$robot, $gains]}
  afc: {type: afc, params: [$robot, {form: ideal, kt: 0.265}]}
connections:
  - plant.pose -> rac.pose
  - plant.velocity -> rac.velocity
  - rac.torque -> afc.torque_cmd
  - afc.current_cmd -> motor.command
  - motor.tau -> afc.torque_meas
  - plant.wheel_accel -> afc.wheel_accel
record:
  signals:
    - ref.pose
    - plant.pose
    - rac.error
    - motor.tau
    - dist.torque
    - afc.disturbance_est
    - {signal: plant.pose, as: pose2d, frame: map}
    - {signal: plant.pose, as: transform2d, parent: map, child: base_link}
