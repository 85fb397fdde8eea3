# Beyond the shipped head-on: S4's world and route, a walker toward the robot who walks 1-3 s at
# 0.3-0.5 m/s, stands 2-6 s, and walks on, within 0.3 m of the centre line, never yielding. Not
# one of the benchmark definition's scenarios: a mix the planners are also run on. Its figures
# are in the table of docs/benchmarks.md, "Current figures" (docs/results/summary.json).
name: stop_and_go
description: a stop-and-go walker toward the robot
episodes: 100
seed: 98000
nominal_speed: 0.3
world:
  rows: 4
  trees_per_row: 14
  row_spacing: 2.0
  plant_spacing: 2.0
  trunk_diameter: 0.15
route:
  start: [4.0, 5.0, 0.0]
  waypoints:
    - [24.0, 5.0, 0.0]
reference:
  kind: global_path
obstacles:
  - kind: stop_and_go
    name: walker
    alley: 1
    radius: 0.25
    speed: [0.3, 0.5]
    x: [18.0, 26.0]
    lateral: [-0.3, 0.3]
    meet_time: null
    start_time: 0.0
    travel: 24.0
    go_time: [1.0, 3.0]
    stop_time: [2.0, 6.0]
figures: [success_rate, min_clearance_m, stops]
configs:
  traditional:
    preset: traditional
  improved:
    safety_layer: true    # the independent safety layer on the raw scan, as move_base.launch runs it
  improved_gt:
    perception: ground_truth
    safety_layer: true
