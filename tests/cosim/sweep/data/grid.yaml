name: grid
diagram: noise.yaml
grid:
  gain.k: [1.0, 2.0]
repeat: 2
seed: 5
metrics:
  peak: max(abs(gain.y))
  avg: {expr: mean(gain.y - ref.y), window: [0.5, null]}
  last: final(noise.y)
