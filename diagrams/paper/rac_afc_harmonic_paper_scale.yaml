extends: _rac_afc.yaml
name: rac-afc-harmonic-paper-scale
blocks:
  # Figure 7's shape at the paper-scale amplitude: 0.24 sin t (right), 0.24 cos t (left) N m,
  # the amplitude at which RAC's error matches the paper's 50/60 mm (docs/study.md)
  dist: {type: harmonic_torque, params: {amplitude: [0.24, 0.24], frequency: [1.0, 1.0], phase: [0.0, 1.5707963267948966]}}
