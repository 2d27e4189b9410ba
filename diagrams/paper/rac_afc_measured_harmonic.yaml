extends: _rac_afc_measured.yaml
name: rac-afc-measured-harmonic
blocks:
  # 10000 sin t (right), 10000 cos t (left) N m (Figure 7)
  dist: {type: harmonic_torque, params: {amplitude: [10000.0, 10000.0], frequency: [1.0, 1.0], phase: [0.0, 1.5707963267948966]}}
