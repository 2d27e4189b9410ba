# yaml-language-server: $schema=../../docs/diagram.schema.json
# Shared by every case of the paper's simulation study (Figures 5-8): the reference path of
# Figure 4(b), the robot subsystem (subsystems/robot.yaml: DC motors and plant) and the
# disturbance source. Each controller file (_rac.yaml, _rac_afc.yaml, ...) extends this one
# and adds its `controller` subsystem; each case file extends a controller and sets the
# disturbance. The robot's and controllers' numbers: subsystems/_parameters.yaml.
extends: subsystems/_parameters.yaml
name: paper-base
simulation:
  step: 0.001            # 1 ms: see docs/study.md for the choice
  stop_time: 64.0        # the Figure 4(b) path at 0.5 m/s takes 63.6 s with its 1 s ramps
  solver: bs3            # Bogacki-Shampine, as in the paper
  seed: 7
parameters:
  experimental_robot:    # the paper's experimental robot (V = 0.15 m/s)
    {r: 0.1054, b: 0.5, d: 0.0165, m: 36.0, m_w: 1.5, I: 10.0567, I_w: 0.0083}
  path: {path: figure4b, speed: 0.5}
  disturbance:
    none: [0.0, 0.0]
    constant: [0.1, 0.1]                    # N m on both wheels (Figure 6)
blocks:
  ref:   {type: trajectory, params: $path}
  dist:  {type: constant_torque, params: {value: $disturbance.none}}
  robot: {type: subsystem, params: {diagram: subsystems/robot.yaml, robot: $robot, kt: $kt}}
connections:
  - ref.pose -> controller.pose_ref
  - ref.velocity -> controller.vel_ref
  - ref.accel -> controller.acc_ref
  - controller.current -> robot.current
  - dist.torque -> robot.disturbance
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
