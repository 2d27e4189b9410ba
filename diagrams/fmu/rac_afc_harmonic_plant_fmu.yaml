# As rac_afc_harmonic_plant_fmu_me.yaml, with the FMU's co-simulation interface: a discrete
# block that integrates itself over each 1 ms step (n_substeps = 10 RK4 substeps) with the
# torques held, and holds its outputs between steps.
extends: ../paper/rac_afc_harmonic.yaml
name: rac-afc-harmonic-plant-fmu
blocks:
  robot: {type: subsystem, params: {diagram: robot/plant_fmu.yaml}}
