name: sweep-noise
simulation: {step: 0.01, stop_time: 1.0, solver: euler, seed: 3}
parameters:
  k: 2.0
blocks:
  ref:   {type: constant, params: {value: [1.0]}}
  noise: {type: white_noise, params: {std: [0.1]}}
  add:   {type: sum, params: {signs: "++"}}
  gain:  {type: gain, params: {k: $k}}
connections:
  - ref.y -> add.u1
  - noise.y -> add.u2
  - add.y -> gain.u
record:
  signals: [ref.y, gain.y, noise.y]
