# yaml-language-server: $schema=../../../docs/diagram.schema.json
# The paper's robot with the Python motor run as a discrete block (outputs held over a step).
extends: ../../paper/subsystems/robot.yaml
name: motor-held
blocks:
  motor: {type: dc_motor, params: {mode: current, kt: $kt}, sample_time: -1}
