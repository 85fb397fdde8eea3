# People in S1's orchard and on S1's route: 1-4 people drawn from every kind (crossers from the
# gaps, walkers toward the robot, stop-and-go walkers, people who stand in the lane and then
# step aside), or one of the shipped mixes (scenarios/mixes/) as a whole
# (docs/benchmarks.md, "Scenario families"). Figures are on the hold-out seeds.
family: people
description: 1-4 people of every kind, or one of the shipped mixes, in S1's orchard on S1's route
seeds:
  tuning: [0, 99999]
  holdout: [2000000, 2099999]
episodes: 20
nominal_speed: 0.3
orchard:                  # S1's
  rows: 4
  trees_per_row: 14
  row_spacing: 2.0
  plant_spacing: 2.0
  trunk_diameter: 0.15
route:
  kind: alley
  alley: 1
  length: 20.0            # [m] S1's 4 -> 24 m along alley 1
events:
  count: {integer: [1, 4]}
  kind: {choice: [crosser, walker, stop_and_go, standing]}
  crosser:
    speed: {uniform: [0.2, 0.4]}      # [m/s] the mixes' 0.2-0.3 and a little beyond
  mixes:                  # members: each seed draws a mix with this probability
    - ../mixes/fast_crosser.yaml
    - ../mixes/two_crossers.yaml
    - ../mixes/stop_and_go.yaml
  mix_probability: 0.3
figures: [safe_success_rate, success_rate, min_clearance_m, stops]
configs:
  traditional:
    preset: traditional
  improved: {}
  improved_gt:
    perception: ground_truth
