# yaml-language-server: $schema=../../docs/sweep.schema.json
# The AFC residual against the step size h: RAC-AFC with the delayed AFC form under the
# harmonic disturbance (error ~ h). Swap the diagram for rac_afc_harmonic.yaml (ideal form)
# to compare; the report's step study runs both forms under both disturbances.
#   cosim sweep diagrams/sweeps/afc_step.yaml -o sweeps/afc_step
name: afc_step
diagram: ../paper/rac_afc_delayed_harmonic.yaml
set:
  simulation.stop_time: 10.0
grid:
  simulation.step: [0.001, 0.0005, 0.00025]
metrics:
  max_err_mm: 1e3 * max(max(abs(ref.pose[0] - plant.pose[0])), max(abs(ref.pose[1] - plant.pose[1])))
  rms_ex_mm: 1e3 * rms(ref.pose[0] - plant.pose[0])
  rms_ey_mm: 1e3 * rms(ref.pose[1] - plant.pose[1])
