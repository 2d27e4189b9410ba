# RAC-AFC as the paper's experiment measures it (subsystems/rac_afc_measured.yaml): the AFC
# (delayed form, eq 14) gets the wheel acceleration from the encoder counts (eq 30 over a
# 20 ms span: a triangular low-pass, -3 dB at about 16 Hz, delay 20 ms + one sample) and the
# torque from the motor current (K_t i) through the same filter, so the two inputs of eq 14
# carry the same delay. See docs/estimation-and-sensors.md ("measured AFC") for the filter
# and the choice of W.
extends: _with_afc.yaml
name: rac-afc-measured
simulation:
  algebraic_loops: {mode: error}   # no loop: the measurements are filtered and delayed
blocks:
  controller: {type: subsystem,
               params: {diagram: subsystems/rac_afc_measured.yaml, robot: $robot,
                        gains: $gains, kt: $kt}}
connections:
  - robot.pose -> controller.pose
  - robot.velocity -> controller.velocity
  - robot.wheel_angle -> controller.wheel_angle
  - robot.motor_current -> controller.motor_current
