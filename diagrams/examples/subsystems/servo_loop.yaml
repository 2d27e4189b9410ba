# yaml-language-server: $schema=../../../docs/diagram.schema.json
# The position loop of demo.yaml as a sub-diagram: PD controller, saturated actuator and
# plant between the inport r (reference) and the outports y (position) and e (error).
name: servo-loop
inports: [r]
outports: [y, e, u]
parameters:
  kp: 40.0               # default; the including block may set it
  limit: 12.0
blocks:
  err:   {type: sum, params: {signs: "+-"}}
  pd:    {type: transfer_fn, params: {num: [2.0, $kp], den: [0.01, 1.0]}}
  sat:   {type: saturation, params: {lower: -12.0, upper: $limit}}
  plant: {type: transfer_fn, params: {num: [10.0], den: [0.05, 1.0, 0.0]}}
connections:
  - r -> err.u1
  - plant.y -> err.u2, y
  - err.y -> pd.u, e
  - pd.y -> sat.u
  - sat.y -> plant.u, u
