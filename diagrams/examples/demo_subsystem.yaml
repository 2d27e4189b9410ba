# yaml-language-server: $schema=../../docs/diagram.schema.json
# demo.yaml with its loop as a subsystem: the same trace (see docs/subsystems.md).
name: demo-servo-subsystem
simulation: {step: 0.001, stop_time: 5.0, solver: bs3, seed: 1}
parameters:
  kp: 40.0
blocks:
  ref:   {type: step, params: {time: 0.5, before: 0.0, after: 1.0}}
  servo: {type: subsystem, params: {diagram: subsystems/servo_loop.yaml, kp: $kp}}
connections:
  - ref.y -> servo.r
record:
  every: 0.001
  signals: [ref.y, servo.plant.y, servo.err.y, servo.sat.y]
