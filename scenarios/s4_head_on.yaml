# S4 head-on (docs/benchmark_definition.md): a pedestrian walks down the alley toward the robot at 0.2-0.5 m/s,
# keeping 0.3-0.5 m to its right of the centre line (+y when walking -x).
# Main figures: success rate, min clearance, stops.
name: s4_head_on
description: a pedestrian walking down the alley toward the robot, 0.2-0.5 m/s
episodes: 200
seed: 4000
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
  - kind: walker
    name: pedestrian
    alley: 1
    radius: 0.25          # [m] a person, 0.5 m across
    speed: [0.2, 0.5]     # [m/s]
    x: [18.0, 26.0]       # [m] start, walking toward -x
    lateral: [0.3, 0.5]   # [m] from the centre line
    meet_time: null       # released at start_time instead
    start_time: 0.0       # [s]
    travel: 24.0          # [m] walks past the robot to the far headland
figures: [success_rate, min_clearance_m, stops]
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
