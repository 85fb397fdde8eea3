# S1 straight alley (docs/benchmark_definition.md): 20 m along the centre line of alley 1, no moving obstacles.
# Main figures: max and mean lateral deviation from the centre line, oscillations per 10 m.
#
# World layout (orchard_plugins.sim.OrchardWorld): tree rows along +x at y = 2, 4, 6, 8 m,
# trunks at x = 3, 5, ..., 29 m; alley k's centre line is y = 3 + 2k; gaps between trunks at
# x = 4, 6, ..., 28 m.
name: s1_straight_alley
description: 20 m along an alley centre line, no moving obstacles
episodes: 100
seed: 1000
nominal_speed: 0.3        # [m/s] operating speed; time limit = 3 x route length / this
world:
  rows: 4
  trees_per_row: 14
  row_spacing: 2.0        # [m]
  plant_spacing: 2.0      # [m]
  trunk_diameter: 0.15    # [m]
route:
  start: [4.0, 5.0, 0.0]  # [m, m, rad]
  waypoints:
    - [24.0, 5.0, 0.0]
reference:
  kind: alley             # lateral deviation to the centre line of alley 1 (y = 5 m)
  alley: 1
obstacles: []
figures: [max_lateral_deviation_m, mean_lateral_deviation_m, oscillations_per_10m]
goals:                    # docs/benchmark_definition.md goals, judged on the mean of `improved`
  safe_success_rate: ">= 1"
  max_lateral_deviation_m: "<= 0.05"
  oscillation_reduction: ">= 0.9"
  decision_ms_median: "<= 1"
  trunk_collisions: "<= 0"
configs:
  traditional:
    preset: traditional   # the paper's baseline A*-DWA: improvements switched off
  improved:            # the planners' defaults: improved A* (eq. 5-7) + improved DWA (eq. 8-10)
    safety_layer: true    # the independent safety layer on the raw scan, as move_base.launch runs it
