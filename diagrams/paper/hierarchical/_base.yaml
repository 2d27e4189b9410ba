# yaml-language-server: $schema=../../../docs/diagram.schema.json
# ../_base.yaml with the robot as a subsystem (../subsystems/robot.yaml); each case adds a
# controller subsystem and the disturbance. Same simulation, parameters and reference.
name: paper-base-hierarchical
simulation: {step: 0.001, stop_time: 64.0, solver: bs3, seed: 7}
parameters:
  robot: {r: 0.15, b: 0.75, d: 0.03, m: 31.0, m_w: 0.5, I: 15.625, I_w: 0.005}
  gains: {kp: [2.0, 2.0, 2.0], kd: [1.0, 1.0, 1.0]}
  path: {path: figure4b, speed: 0.5}
  constant: [0.1, 0.1]   # N m on both wheels (Figure 6)
blocks:
  ref:   {type: trajectory, params: $path}
  dist:  {type: constant_torque, params: {value: $constant}}
  robot: {type: subsystem, params: {diagram: ../subsystems/robot.yaml, robot: $robot}}
connections:
  - ref.pose -> controller.pose_ref
  - ref.velocity -> controller.vel_ref
  - ref.accel -> controller.acc_ref
  - dist.torque -> robot.disturbance
  - controller.current -> robot.current
record:
  every: 0.01
  signals:
    - ref.pose
    - robot.plant.pose
    - controller.rac.error
    - robot.motor.tau
    - dist.torque
    - {signal: robot.plant.pose, as: pose2d, frame: map}
    - {signal: robot.plant.pose, as: transform2d, parent: map, child: base_link}
