# The Python motor run as a discrete block (outputs held over each step), which is what a
# co-simulation FMU does: its trace matches rac_afc_harmonic_motor_fmu.yaml.
extends: ../paper/rac_afc_harmonic.yaml
name: rac-afc-harmonic-motor-held
blocks:
  robot: {type: subsystem, params: {diagram: robot/motor_held.yaml}}
