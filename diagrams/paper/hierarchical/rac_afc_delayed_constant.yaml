# yaml-language-server: $schema=../../../docs/diagram.schema.json
# ../rac_afc_delayed_constant.yaml with subsystems: AFC on the previous sample (no loop).
extends: rac_afc_constant.yaml
name: rac-afc-delayed-constant
simulation:
  algebraic_loops: {mode: error}
blocks:
  controller: {type: subsystem, params: {afc_form: delayed}}
