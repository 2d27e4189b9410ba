# yaml-language-server: $schema=../../../../docs/diagram.schema.json
# Shared by every case of the paper's simulation study (Figures 5-8): the reference path of
# Figure 4(b), the simulation robot, the DC motors and the disturbance source. Each
# controller file (_rac.yaml, _afc.yaml, ...) extends this one; each case file extends a
# controller and sets the disturbance.
name: paper-base
simulation:
  step: 0.001            # 1 ms: see docs/study.md for the choice
  stop_time: 64.0        # the Figure 4(b) path at 0.5 m/s takes 63.6 s with its 1 s ramps
  solver: bs3            # Bogacki-Shampine, as in the paper
  seed: 7
parameters:
  robot:                 # the paper's simulation robot
    {r: 0.15, b: 0.75, d: 0.03, m: 31.0, m_w: 0.5, I: 15.625, I_w: 0.005}
  experimental_robot:    # the paper's experimental robot (V = 0.15 m/s)
    {r: 0.1054, b: 0.5, d: 0.0165, m: 36.0, m_w: 1.5, I: 10.0567, I_w: 0.0083}
  gains: {kp: [2.0, 2.0, 2.0], kd: [1.0, 1.0, 1.0]}
  motor: {mode: current, kt: 0.265}
  current_per_torque: 3.7735849056603774   # 1 / K_t [A/(N m)]
  path: {path: figure4b, speed: 0.5}
  disturbance:
    none: [0.0, 0.0]
    constant: [0.1, 0.1]                    # N m on both wheels (Figure 6)
blocks:
  ref:   {type: trajectory, params: $path}
  dist:  {type: constant_torque, params: {value: $disturbance.none}}
  motor: {type: dc_motor, params: $motor}
  plant: {type: diff_drive, params: $robot}
connections:
  - ref.pose -> rac.pose_ref
  - ref.velocity -> rac.vel_ref
  - ref.accel -> rac.acc_ref
  - motor.tau -> plant.torque
  - plant.wheel_speed -> motor.omega
  - dist.torque -> plant.disturbance
record:
  every: 0.01
  signals:
    - ref.pose
    - plant.pose
    - rac.error
    - motor.tau
    - dist.torque
    - {signal: plant.pose, as: pose2d, frame: map}
    - {signal: plant.pose, as: transform2d, parent: map, child: base_link}
