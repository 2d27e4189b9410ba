# The paper's RAC-AFC case under the harmonic disturbance with the robot plant as an FMU
# (model exchange) built from fmus/wmr_plant: one block differs from
# ../paper/rac_afc_harmonic.yaml. The engine's bs3 solver integrates the FMU's seven states;
# the FMU's ModelStructure keeps the ideal AFC loop afc <-> plant (through wheel_accel) the
# only algebraic loop. `cosim compare` shows the traces equal the Python plant's.
extends: ../paper/rac_afc_harmonic.yaml
name: rac-afc-harmonic-plant-fmu-me
blocks:
  robot: {type: subsystem, params: {diagram: robot/plant_fmu_me.yaml}}
