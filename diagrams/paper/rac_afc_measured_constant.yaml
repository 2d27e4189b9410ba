extends: _rac_afc_measured.yaml
name: rac-afc-measured-constant
blocks:
  dist: {type: constant_torque, params: {value: $disturbance.constant}}
