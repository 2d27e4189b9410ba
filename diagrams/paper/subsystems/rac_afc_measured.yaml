# yaml-language-server: $schema=../../../docs/diagram.schema.json
# RAC-AFC with measured AFC inputs: the wheel acceleration from an encoder (windowed) and
# the torque from the motor current (Figure 10's line), both over afc_window seconds.
extends: rac_afc.yaml
name: rac-afc-measured-controller
inports: [pose_ref, vel_ref, acc_ref, pose, velocity, wheel_angle, motor_current]
parameters:
  afc_form: delayed
  afc_window: 0.05
blocks:
  afc_enc: {type: encoder, params: {pulses_per_rev: 2000, accel_window: $afc_window}}
  afc_tq:  {type: torque_from_current, params: {kt: 0.265, match_window: $afc_window}}
connections:
  - wheel_angle -> afc_enc.wheel_angle
  - motor_current -> afc_tq.current
  - afc_tq.torque -> afc.torque_meas
  - afc_enc.accel -> afc.wheel_accel
