# The paper's RAC-AFC-KF case (0.1 N m constant disturbance) with the motor FMU (model
# exchange): for bench/fmu_overhead.py's whole-diagram ratio.
extends: ../paper/rac_afc_kf_constant.yaml
name: rac-afc-kf-constant-motor-fmu
blocks:
  robot: {type: subsystem, params: {diagram: robot/sensed_motor_fmu_me.yaml}}
