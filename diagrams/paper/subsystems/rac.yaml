# yaml-language-server: $schema=../../../docs/diagram.schema.json
# RAC alone (eq 13): the acceleration command times the inertia estimate is the torque,
# turned into a motor current command; no disturbance compensation.
name: rac-controller
inports: [pose_ref, vel_ref, acc_ref, pose, velocity]
outports: [current, error]
parameters:
  robot: {r: 0.15, b: 0.75, d: 0.03, m: 31.0, m_w: 0.5, I: 15.625, I_w: 0.005}
  gains: {kp: [2.0, 2.0, 2.0], kd: [1.0, 1.0, 1.0]}
  current_per_torque: 3.7735849056603774   # 1 / K_t [A/(N m)]
blocks:
  rac:  {type: rac, params: [$robot, $gains]}
  amps: {type: gain, params: {k: $current_per_torque}}
connections:
  - pose_ref -> rac.pose_ref
  - vel_ref -> rac.vel_ref
  - acc_ref -> rac.acc_ref
  - pose -> rac.pose
  - velocity -> rac.velocity
  - rac.torque -> amps.u
  - amps.y -> current
  - rac.error -> error
