# yaml-language-server: $schema=../../../docs/diagram.schema.json
# The sensed robot of the KF study with the DC motors as an FMU (model exchange).
extends: ../../paper/subsystems/robot_sensed.yaml
name: sensed-motor-fmu-me
blocks:
  motor: {type: fmu, params: {path: ../../../fmus/dc_motor, kind: me}}
