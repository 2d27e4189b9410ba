# AFC alone: no kinematic (pose) feedback. The outer command is the reference acceleration
# fed forward through IN (RAC with K_p = K_d = 0); AFC cancels the dynamics and disturbances.
# Without pose feedback the initial heading offset is never corrected: the paper's "large
# initial errors" of AFC.
extends: _rac_afc.yaml
name: afc
blocks:
  rac: {type: rac, params: [$robot, {kp: [0.0, 0.0, 0.0], kd: [0.0, 0.0, 0.0]}]}
