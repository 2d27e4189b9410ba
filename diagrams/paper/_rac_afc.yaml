# RAC-AFC: RAC's torque command plus the AFC estimate of eq 14, tau_d* = tau - IN theta_ddot,
# in its ideal form (subsystems/rac_afc.yaml; the algebraic loop: _with_afc.yaml).
extends: _with_afc.yaml
name: rac-afc
blocks:
  controller: {type: subsystem,
               params: {diagram: subsystems/rac_afc.yaml, robot: $robot, gains: $gains,
                        kt: $kt, afc_form: ideal}}
connections:
  - robot.pose -> controller.pose
  - robot.velocity -> controller.velocity
  - robot.tau -> controller.tau
  - robot.wheel_accel -> controller.wheel_accel
