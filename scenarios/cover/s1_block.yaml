# Cover job (orchard-nav cover): a 6-row block of S1's orchard geometry (2 m rows, 2 m trees,
# 0.15 m trunks, 14 trees a row), tool on the right, with S3's lateral cut-in in alley 1 and
# S5's unknown parked objects in alley 3.
name: cover_s1_block
seed: 0
world:
  rows: 6
  trees_per_row: 14
  row_spacing: 2.0        # [m]
  plant_spacing: 2.0      # [m]
  trunk_diameter: 0.15    # [m]
start: [1.0, 1.0, 0.0]    # [m, m, rad]
tool:
  side: right             # left | right | both
  reach: 1.2              # [m] from base_link to the farthest row line it weeds
  width: 0.3              # [m] weeding head length along the row
obstacles:
  - kind: crosser         # S3: a person crossing alley 1 through an inter-tree gap
    alley: 1
    radius: 0.2
    speed: 0.2
    x: [8.0, 20.0]
    side: 0
    meet_time: [2.0, 4.0]
  - kind: parked          # S5: objects not in the map, in alley 3
    name: object
    alley: 3
    count: [1, 2]
    radius: [0.1, 0.2]
    x: [8.0, 20.0]
    lateral: [-0.3, 0.3]
    meet_time: null
