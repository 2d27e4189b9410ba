# yaml-language-server: $schema=../../docs/sweep.schema.json
# The paper's choice of the KF forgetting factor xi (Table 3: 31.3, 28.8, 26.7, 29.6, 30.5 mm
# for xi = 1..5), with Monte Carlo repeats over the sensor-noise seed.
#   cosim sweep diagrams/sweeps/kf_xi.yaml -o sweeps/kf_xi
name: kf_xi
diagram: ../paper/rac_afc_kf_none.yaml
grid:
  kf.xi: [1, 2, 3, 4, 5]
repeat: 10
seed: 1
metrics:
  # mean distance between the reference and the filter's estimate [mm] (Table 3)
  dist_ref_kf_mm: 1e3 * mean(hypot(ref.pose[0] - kf.pose[0], ref.pose[1] - kf.pose[1]))
  # mean estimation error: true pose against the estimate [mm]
  dist_plant_kf_mm: 1e3 * mean(hypot(plant.pose[0] - kf.pose[0], plant.pose[1] - kf.pose[1]))
  max_ex_mm: 1e3 * max(abs(ref.pose[0] - plant.pose[0]))
  max_ey_mm: 1e3 * max(abs(ref.pose[1] - plant.pose[1]))
