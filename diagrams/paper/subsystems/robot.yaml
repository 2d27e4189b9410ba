# yaml-language-server: $schema=../../../docs/diagram.schema.json
# The paper's robot: two DC motors (current-commanded) driving the dynamic
# differential-drive plant (eq 1-6), with the wheel disturbance torque as an input.
name: robot
inports: [current, disturbance]
outports: [pose, velocity, wheel_speed, wheel_accel, wheel_angle, tau, motor_current]
extends: _parameters.yaml
parameters:
  pose0: [0.0, 0.0, 0.0]   # initial pose of the plant [m, m, rad]
blocks:
  motor: {type: dc_motor, params: {mode: current, kt: $kt}}
  plant: {type: diff_drive, params: [$robot, {pose0: $pose0}]}
connections:
  - current -> motor.command
  - disturbance -> plant.disturbance
  - motor.tau -> plant.torque, tau
  - motor.current -> motor_current
  - plant.wheel_speed -> motor.omega, wheel_speed
  - plant.pose -> pose
  - plant.velocity -> velocity
  - plant.wheel_accel -> wheel_accel
  - plant.wheel_angle -> wheel_angle
