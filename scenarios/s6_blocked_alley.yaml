# S6 blocked alley (docs/benchmark_definition.md): a parked tractor (1.5 m x 1.2 m) stands in the middle of alley 1,
# leaving 0.33 m between it and each tree row: the 0.5 m wide robot cannot pass and must re-plan
# through another alley (through the inter-tree gaps or round the headland).
# Main figures: success rate, time to goal.
name: s6_blocked_alley
description: a parked tractor blocks the alley; the robot must re-plan through another alley
episodes: 200
seed: 6000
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
  - kind: parked
    name: tractor
    alley: 1
    length: 1.5           # [m] along the alley
    width: 1.2            # [m] across
    x: [12.0, 16.0]       # [m] centre
    lateral: 0.0
    meet_time: null
figures: [success_rate, time_to_goal_s, replans]
goals:                    # docs/benchmark_definition.md goals, judged on the mean of `improved`
  winnable_safe_success_rate: ">= 0.99"   # safe success over the episodes that have a safe win
  success_rate: ">= 0.99"                 # plain success: the floors are not bought by giving up
  trunk_collisions: "<= 0"
configs:
  traditional:
    preset: traditional
  improved:
    safety_layer: true    # the independent safety layer on the raw scan, as move_base.launch runs it
  improved_gt:            # improved with perfect perception (true obstacle states and geometry):
    perception: ground_truth   # its gap to `improved` is the perception's share of the failures
    safety_layer: true
