# RAC-AFC as the paper's experiment measures it: the AFC (delayed form, eq 14) gets the
# wheel acceleration from the encoder counts (eq 30 over a 20 ms span: a triangular
# low-pass, -3 dB at about 16 Hz, delay 20 ms + one sample) and the torque from the motor
# current (K_t i) through the same filter, so the two inputs of eq 14 carry the same delay.
# See docs/estimation-and-sensors.md ("measured AFC") for the filter and the choice of W.
extends: _rac_afc_delayed.yaml
name: rac-afc-measured
parameters:
  afc_window: 0.02       # s: the shortest span of >= 2 samples at 10 ms (docs)
blocks:
  afc_enc: {type: encoder, params: {pulses_per_rev: 2000, accel_window: $afc_window}}
  afc_tq:  {type: torque_from_current, params: {kt: 0.265, match_window: $afc_window}}
connections:
  - plant.wheel_angle -> afc_enc.wheel_angle
  - motor.current -> afc_tq.current
  - afc_tq.torque -> afc.torque_meas
  - afc_enc.accel -> afc.wheel_accel
