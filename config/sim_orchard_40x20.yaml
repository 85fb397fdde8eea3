# The 40 m x 20 m orchard lattice of the move_base check (docs/ros.md): trunks of 0.15 m at
# x = 2..38, y = 1..19 every 2 m; loaded into the simulator node's private namespace.
world:
  rows: 10                 # y = 1, 3, ..., 19
  trees_per_row: 19        # x = 2, 4, ..., 38
  row_spacing: 2.0         # [m]
  plant_spacing: 2.0       # [m]
  trunk_diameter: 0.15     # [m]
  headland_x: 2.0          # [m] -> 40 m wide
  headland_y: 1.0          # [m] -> 20 m high
  resolution: 0.05         # [m/cell]
start: [1.0, 2.0, 0.0]     # [m, m, rad]
