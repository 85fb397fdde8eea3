# rostest world: a bin (0.4 x 0.4 m, not in the map) 0.4 m north of alley 0's centre line
# leaves 1.1 m on its south side: the robot passes it without leaving the alley.
world:
  rows: 10
  trees_per_row: 19
  headland_x: 2.0
  headland_y: 1.0
  extra_objects:
    - {name: bin, x: 9.0, y: 2.4, length: 0.4, width: 0.4, known: false}
start: [1.0, 2.0, 0.0]
