# S3 lateral cut-in (docs/benchmark_definition.md): S1 plus a 0.4 m obstacle crossing the alley at 0.2 m/s out of
# an inter-tree gap, released when the robot is 2-4 s from the crossing point (the simulator's
# meet_time trigger reads the robot's true state, never the planner's).
# Main figures: success rate, collisions, max lateral deviation.
name: s3_lateral_cut_in
description: S1 plus a 0.4 m crosser at 0.2 m/s from a gap, meeting the robot 2-4 s ahead
episodes: 400
seed: 3000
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
    alley: 1
    radius: 0.2           # [m] 0.4 m across
    speed: 0.2            # [m/s]
    x: [8.0, 20.0]        # [m] drawn; the crosser uses the nearest inter-tree gap
    side: 0               # 0: from either row at random
    meet_time: [2.0, 4.0] # [s] released when the robot is this far (in time) from the gap
figures: [success_rate, collision_rate, max_lateral_deviation_m]
goals:                    # docs/benchmark_definition.md goals, judged on the mean of `improved`
  winnable_safe_success_rate: ">= 0.99"   # safe success over the episodes that have a safe win
  success_rate: ">= 0.99"                 # plain success: the floors are not bought by giving up
  max_lateral_deviation_m: "<= 0.05"
  oscillation_reduction: ">= 0.9"
  trunk_collisions: "<= 0"
  decision_ms_median: "<= 1"
configs:
  traditional:
    preset: traditional
  improved:
    safety_layer: true    # the independent safety layer on the raw scan, as move_base.launch runs it
  improved_gt:            # improved with perfect perception (true obstacle states and geometry):
    perception: ground_truth   # its gap to `improved` is the perception's share of the failures
    safety_layer: true
