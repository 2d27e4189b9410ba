# yaml-language-server: $schema=../../docs/sweep.schema.json
# The AFC residual against the step size h (the report's step study: `cosim report` runs this
# file): RAC-AFC with each AFC form (ideal, delayed, measured) under the constant, the
# 10^4 N m harmonic and the paper-scale 0.24 N m harmonic disturbance, at three steps.
# Not listed: the measured form under 10^4 N m, which diverges at every step (its ~21 ms
# filter delay leaves ~200 N m unrejected; the report's comparison table shows the case).
#   cosim sweep diagrams/sweeps/afc_step.yaml -o sweeps/afc_step
name: afc_step
diagram:
  - ../paper/rac_afc_constant.yaml
  - ../paper/rac_afc_harmonic.yaml
  - ../paper/rac_afc_harmonic_paper_scale.yaml
  - ../paper/rac_afc_delayed_constant.yaml
  - ../paper/rac_afc_delayed_harmonic.yaml
  - ../paper/rac_afc_delayed_harmonic_paper_scale.yaml
  - ../paper/rac_afc_measured_constant.yaml
  - ../paper/rac_afc_measured_harmonic_paper_scale.yaml
set:
  simulation.stop_time: 10.0
grid:
  simulation.step: [0.001, 0.0005, 0.00025]
metrics:
  # max(|e_x|, |e_y|) of the point P over the run [mm]: the report's step table
  max_err_mm: 1e3 * max(max(abs(ref.pose[0] - plant.pose[0])), max(abs(ref.pose[1] - plant.pose[1])))
  rms_ex_mm: 1e3 * rms(ref.pose[0] - plant.pose[0])
  rms_ey_mm: 1e3 * rms(ref.pose[1] - plant.pose[1])
