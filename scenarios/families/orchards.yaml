# Any orchard: every seed draws its own orchard geometry, route, sensor and robot noise and
# 0-4 events of every kind the simulator has (docs/benchmarks.md, "Scenario families").
# Figures are reported on the hold-out seeds; develop on the tuning seeds only.
family: orchards
description: drawn orchards (row spacing 1.8-4 m, plant spacing 1-3 m, trunks 0.08-0.3 m), routes and 0-4 events
seeds:
  tuning: [0, 99999]
  holdout: [1000000, 1099999]
episodes: 20
nominal_speed: 0.3
orchard:
  rows: 6
  row_length: 24.0                          # [m] trees_per_row = row_length / plant_spacing + 1
  headland_x: 4.0                           # [m] room for the serpentine's headland turns
  row_spacing: {uniform: [1.8, 4.0]}        # [m]
  plant_spacing: {uniform: [1.0, 3.0]}      # [m]
  trunk_diameter: {uniform: [0.08, 0.30]}   # [m] mean
  trunk_diameter_sigma: {uniform: [0.0, 0.03]}  # [m] tree-to-tree spread
  position_jitter: {uniform: [0.0, 0.05]}   # [m] 1-sigma
  missing_probability: {uniform: [0.0, 0.15]}
  row_bend_fraction: {uniform: [0.0, 0.25]}   # row_bend (a bow toward +y) as a fraction of half the alley
route:
  kind: {choice: [alley, serpentine, multi_point]}
  alleys: {integer: [2, 4]}                 # serpentine: alleys driven, headland turns between
  points: {integer: [3, 5]}                 # multi_point: waypoints
sensor:
  noise_fraction: {uniform: [0.005, 0.02]}
  dropout: {uniform: [0.0, 0.05]}
  clutter_density: {uniform: [0.0, 0.03]}   # [1/m] grass in the laser's plane (bare to weedy)
sim:
  scan_persistence: 3                       # the robot's grass filter (sim/scan_filter.py)
robot:
  loc_sigma_xy: {uniform: [0.01, 0.05]}     # [m]
  slip_sigma: {uniform: [0.01, 0.08]}
events:
  count: {integer: [0, 4]}
  kind: {choice: [crosser, walker, stop_and_go, standing, parked, blocked]}
figures: [safe_success_rate, success_rate, min_clearance_m, mean_tracking_error_m]
configs:
  traditional:
    preset: traditional
  improved: {}
  improved_gt:
    perception: ground_truth
