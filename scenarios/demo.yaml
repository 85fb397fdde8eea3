# `orchard-nav demo`: the paper's multi-point orchard run (S2's route, Fig. 10) with a lateral
# cut-in: a 0.4 m obstacle crosses alley 1 at 0.2 m/s out of a gap, released when the robot is
# 2-4 s from it. Both configurations, a few seeds: the README's main job.
name: demo
description: multi-point orchard run (S2 route) with a lateral cut-in in alley 1
episodes: 4
seed: 7000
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
    - [11.0, 3.0]
    - [13.0, 5.0]
    - [19.0, 5.0]
    - [21.0, 7.0, 0.0]
reference:
  kind: global_path
obstacles:
  - kind: crosser
    alley: 1
    radius: 0.2
    speed: 0.2
    x: [15.0, 17.0]
    side: 0
    meet_time: [2.0, 4.0]
figures: [success_rate, collision_rate, mean_tracking_error_m, max_tracking_error_m,
          min_clearance_m, oscillations_per_10m, decision_ms_median]
goals:                    # docs/benchmark_definition.md goals, judged on the mean of `improved`
  trunk_collisions: "<= 0"
configs:
  traditional:
    preset: traditional
  improved:
    safety_layer: true    # the independent safety layer on the raw scan, as move_base.launch runs it
