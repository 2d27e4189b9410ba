# RAC-AFC in the realisable form of the paper's experiment: the AFC estimate uses the
# previous sample's measured wheel acceleration (eq 30) and torque, so there is no
# algebraic loop; the price is a residual of about h times the disturbance's rate of change.
extends: _rac_afc.yaml
name: rac-afc-delayed
simulation:
  algebraic_loops: {mode: error}
blocks:
  afc: {type: afc, params: [$robot, {form: delayed, kt: 0.265}]}
