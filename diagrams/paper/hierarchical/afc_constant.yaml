# yaml-language-server: $schema=../../../docs/diagram.schema.json
# ../afc_constant.yaml with subsystems: AFC alone (the RAC-AFC controller with zero gains).
extends: rac_afc_constant.yaml
name: afc-constant
blocks:
  controller: {type: subsystem, params: {gains: {kp: [0.0, 0.0, 0.0], kd: [0.0, 0.0, 0.0]}}}
