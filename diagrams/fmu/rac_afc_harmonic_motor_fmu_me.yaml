# As rac_afc_harmonic_motor_fmu.yaml, with the FMU's model-exchange interface: the engine's
# bs3 solver integrates the FMU's states together with the plant's.
extends: ../paper/rac_afc_harmonic.yaml
name: rac-afc-harmonic-motor-fmu-me
blocks:
  robot: {type: subsystem, params: {diagram: robot/motor_fmu_me.yaml}}
