# yaml-language-server: $schema=../../../docs/diagram.schema.json
# The paper's robot: two DC motors (current-commanded) driving the dynamic
# differential-drive plant (eq 1-6), with the wheel disturbance torque as an input.
name: robot
inports: [current, disturbance]
outports: [pose, velocity, wheel_speed, wheel_accel, wheel_angle, tau, motor_current]
parameters:
  robot: {r: 0.15, b: 0.75, d: 0.03, m: 31.0, m_w: 0.5, I: 15.625, I_w: 0.005}
  motor_params: {mode: current, kt: 0.265}
blocks:
  motor: {type: dc_motor, params: $motor_params}
  plant: {type: diff_drive, params: $robot}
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
