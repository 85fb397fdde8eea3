# S5 unknown objects (docs/benchmark_definition.md): 1-3 objects of 0.2-0.5 m in the alley that the map does not
# have (the lidar sees them, the global planner's first plan does not).
# Main figures: success rate, re-plans, clearance.
name: s5_unknown_objects
description: 1-3 unknown objects of 0.2-0.5 m in the alley, not in the map
episodes: 200
seed: 5000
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
    name: object
    alley: 1
    count: [1, 3]         # drawn and rounded
    radius: [0.1, 0.25]   # [m] 0.2-0.5 m across
    x: [8.0, 20.0]        # [m]
    lateral: [-0.4, 0.4]  # [m] from the centre line
    meet_time: null
figures: [success_rate, replans, min_clearance_m]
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
