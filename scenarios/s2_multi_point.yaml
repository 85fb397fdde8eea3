# S2 multi-point (docs/benchmark_definition.md, the paper's Fig. 10 test): 4 waypoints, crossing two tree rows
# through inter-tree gaps (row y = 4 at the gap x = 12, row y = 6 at the gap x = 20).
# Main figures: mean and max tracking error to the global path, min trunk clearance.
name: s2_multi_point
description: 4 waypoints across rows through inter-tree gaps (paper Fig. 10)
episodes: 100
seed: 2000
nominal_speed: 0.3
world:
  rows: 4
  trees_per_row: 14
  row_spacing: 2.0
  plant_spacing: 2.0
  trunk_diameter: 0.15
route:
  start: [4.0, 3.0, 0.0]
  waypoints:
    - [11.0, 3.0]         # along alley 0
    - [13.0, 5.0]         # through the gap at x = 12 into alley 1
    - [19.0, 5.0]         # along alley 1
    - [21.0, 7.0, 0.0]    # through the gap at x = 20 into alley 2: the goal
reference:
  kind: global_path
obstacles: []
figures: [mean_tracking_error_m, max_tracking_error_m, min_clearance_m]
goals:                    # docs/benchmark_definition.md goals, judged on the mean of `improved`
  safe_success_rate: ">= 1"
  mean_tracking_error_m: "<= 0.025"
  trunk_collisions: "<= 0"
  decision_ms_median: "<= 1"
configs:
  traditional:
    preset: traditional
  improved:
    safety_layer: true    # the independent safety layer on the raw scan, as move_base.launch runs it
