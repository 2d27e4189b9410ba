# yaml-language-server: $schema=../../../docs/diagram.schema.json
# The paper's robot with the DC motors as an FMU (co-simulation) built from fmus/dc_motor.
extends: ../../paper/subsystems/robot.yaml
name: motor-fmu
blocks:
  motor: {type: fmu, params: {path: ../../../fmus/dc_motor}}
