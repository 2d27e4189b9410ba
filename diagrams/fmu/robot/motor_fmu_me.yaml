# yaml-language-server: $schema=../../../docs/diagram.schema.json
# The paper's robot with the DC motors as an FMU (model exchange) built from fmus/dc_motor.
extends: ../../paper/subsystems/robot.yaml
name: motor-fmu-me
blocks:
  motor: {type: fmu, params: {path: ../../../fmus/dc_motor, kind: me}}
