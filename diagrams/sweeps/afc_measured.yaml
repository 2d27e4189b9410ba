# yaml-language-server: $schema=../../docs/sweep.schema.json
# What sets the measured AFC's error with no disturbance (64 s): its filter span W (the
# measurement delay W + T), the encoder quantization through eq 30, and the step, each
# switched in turn. Row 4 is the shipped setting (W = 20 ms; row 1 the earlier 50 ms); the
# last row is W = T = 10 ms at h = 10 ms (docs/study.md, "The measured AFC").
#   cosim sweep diagrams/sweeps/afc_measured.yaml -o sweeps/afc_measured
name: afc_measured
diagram: ../paper/rac_afc_measured_none.yaml
zip:
  parameters.afc_window:  [0.05, 0.05, 0.05, 0.02, 0.02, 0.01, 0.02, 0.01]
  afc_enc.pulses_per_rev: [2000, 0, 2000, 2000, 0, 2000, 2000, 2000]
  simulation.step:        [0.001, 0.001, 0.0005, 0.001, 0.001, 0.001, 0.01, 0.01]
metrics:
  max_err_mm: 1e3 * max(max(abs(ref.pose[0] - plant.pose[0])), max(abs(ref.pose[1] - plant.pose[1])))
  rms_ex_mm: 1e3 * rms(ref.pose[0] - plant.pose[0])
