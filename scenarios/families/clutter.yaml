# Grass and sensor noise in a static orchard: S1's orchard and route with no one in it, grass
# clutter in the laser's plane and drawn lidar, localisation and slip noise; the robot runs its
# grass filter (sim.scan_persistence). The figures are success and the tracking error and stops
# against the same seeds with perfect perception (improved_gt) (docs/benchmarks.md, "Scenario
# families"). Figures are on the hold-out seeds.
family: clutter
description: S1's static orchard with grass clutter (0-0.05 stems per m of beam) and drawn lidar, localisation and slip noise
seeds:
  tuning: [0, 99999]
  holdout: [3000000, 3099999]
episodes: 20
nominal_speed: 0.3
orchard:                  # S1's
  rows: 4
  trees_per_row: 14
  row_spacing: 2.0
  plant_spacing: 2.0
  trunk_diameter: 0.15
route:
  kind: alley
  alley: 1
  length: 20.0
sensor:
  clutter_density: {uniform: [0.0, 0.05]}   # [1/m] bare to unmown (LidarSpec.clutter_density)
  noise_fraction: {uniform: [0.005, 0.02]}
  dropout: {uniform: [0.0, 0.05]}
robot:
  loc_sigma_xy: {uniform: [0.01, 0.05]}     # [m] up to the 5 cm of the noisy route
  slip_sigma: {uniform: [0.01, 0.08]}       # up to 8 % slip
sim:
  scan_persistence: 3                       # the robot's grass filter (sim/scan_filter.py)
events:
  count: 0
figures: [safe_success_rate, success_rate, mean_tracking_error_m, max_lateral_deviation_m, stops]
configs:
  traditional:
    preset: traditional
  improved: {}
  improved_gt:            # the same seeds with perfect perception: the yardstick of the goal
    perception: ground_truth
