# The paper's RAC-AFC case under the harmonic disturbance with the DC motors as an FMU
# (co-simulation) built from fmus/dc_motor: one block differs from
# ../paper/rac_afc_harmonic.yaml. Compare the traces with `cosim compare`.
extends: ../paper/rac_afc_harmonic.yaml
name: rac-afc-harmonic-motor-fmu
blocks:
  robot: {type: subsystem, params: {diagram: robot/motor_fmu.yaml}}
