# RAC alone (eq 13): a kinematic controller; its acceleration command times the inertia
# estimate IN is the torque; no disturbance compensation.
extends: _base.yaml
name: rac
blocks:
  rac:  {type: rac, params: [$robot, $gains]}
  amps: {type: gain, params: {k: $current_per_torque}}   # torque command -> motor current
connections:
  - plant.pose -> rac.pose
  - plant.velocity -> rac.velocity
  - rac.torque -> amps.u
  - amps.y -> motor.command
