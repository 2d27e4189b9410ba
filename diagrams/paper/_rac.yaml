# RAC alone (eq 13): a kinematic controller; its acceleration command times the inertia
# estimate IN is the torque; no disturbance compensation (subsystems/rac.yaml).
extends: _base.yaml
name: rac
blocks:
  controller: {type: subsystem,
               params: {diagram: subsystems/rac.yaml, robot: $robot, gains: $gains}}
connections:
  - robot.pose -> controller.pose
  - robot.velocity -> controller.velocity
