name: sweep-killer
modules: [killer.py]
simulation: {step: 0.01, stop_time: 1.0, solver: euler, seed: 3}
blocks:
  ref:  {type: constant, params: {value: [1.0]}}
  kill: {type: sweep_test_killer, params: {when: 3.0}}
  gain: {type: gain, params: {k: 2.0}}
connections:
  - ref.y -> kill.u
  - kill.y -> gain.u
record:
  signals: [gain.y]
