# rostest world: a parked tractor (1.5 x 1.2 m, not in the map) across alley 0 leaves no room
# for the robot: the way to (14, 2) is through another alley.
world:
  rows: 10
  trees_per_row: 19
  headland_x: 2.0
  headland_y: 1.0
  extra_objects:
    - {name: tractor, x: 9.0, y: 2.0, length: 1.5, width: 1.2, known: false}
start: [1.0, 2.0, 0.0]
