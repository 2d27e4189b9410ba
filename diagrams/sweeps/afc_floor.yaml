# yaml-language-server: $schema=../../docs/sweep.schema.json
# What sets the ideal RAC-AFC's tiny residual (and whether RAC is converged in the step):
# the paper's bs3 at 1 ms, then one change at a time: rk4, h = 0.5 ms, the algebraic loop's
# tolerance 1e-13 instead of 1e-10. 10 s of the path each (docs/study.md, "AFC and RAC-AFC").
#   cosim sweep diagrams/sweeps/afc_floor.yaml -o sweeps/afc_floor
name: afc_floor
diagram:
  - ../paper/rac_none.yaml
  - ../paper/rac_afc_none.yaml
  - ../paper/rac_afc_harmonic.yaml
set:
  simulation.stop_time: 10.0
zip:
  simulation.solver: [bs3, rk4, bs3, bs3]
  simulation.step: [0.001, 0.001, 0.0005, 0.001]
  simulation.algebraic_loops.tolerance: [1.0e-10, 1.0e-10, 1.0e-10, 1.0e-13]
metrics:
  max_ex_mm: 1e3 * max(abs(ref.pose[0] - plant.pose[0]))
  max_ey_mm: 1e3 * max(abs(ref.pose[1] - plant.pose[1]))
