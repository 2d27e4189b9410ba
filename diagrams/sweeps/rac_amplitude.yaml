# yaml-language-server: $schema=../../docs/sweep.schema.json
# RAC under the harmonic disturbance [A sin t, A cos t] N m: its error against the amplitude
# A (64 s each). The report fits the error per N m and the amplitude that gives the paper's
# 50 / 60 mm (docs/study.md, "RAC under 10^4 N m"); at A = 10^4 the case diverges.
#   cosim sweep diagrams/sweeps/rac_amplitude.yaml -o sweeps/rac_amplitude
name: rac_amplitude
diagram: ../paper/rac_harmonic_paper_scale.yaml
zip:
  dist.amplitude: [[0.1, 0.1], [0.24, 0.24], [0.3, 0.3], [1.0, 1.0]]
metrics:
  max_ex_mm: 1e3 * max(abs(ref.pose[0] - plant.pose[0]))
  max_ey_mm: 1e3 * max(abs(ref.pose[1] - plant.pose[1]))
