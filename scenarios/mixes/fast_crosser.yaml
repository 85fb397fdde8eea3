# Beyond the shipped cut-in: S3's world and route, one crosser at 0.3 m/s (S3's walks at 0.2)
# from the left row, released when the robot is 3 s from its gap. Not one of the benchmark
# definition's scenarios: a mix the planners are also run on. Its figures are in the table of
# docs/benchmarks.md, "Current figures" (docs/results/summary.json).
name: fast_crosser
description: one crosser at 0.3 m/s from the left row, released 3 s before the robot reaches their gap
episodes: 40
seed: 77000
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
  kind: alley
  alley: 1
obstacles:
  - kind: crosser
    name: left
    alley: 1
    radius: 0.2
    speed: 0.3
    x: [8.0, 14.0]
    side: 1
    meet_time: 3.0
figures: [success_rate, collision_rate]
configs:
  traditional:
    preset: traditional
  improved:
    safety_layer: true    # the independent safety layer on the raw scan, as move_base.launch runs it
  improved_gt:
    perception: ground_truth
    safety_layer: true
