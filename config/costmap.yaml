# Common costmap_2d parameters of both costmaps (loaded into global_costmap/ and local_costmap/).
# Paper set-up: 0.05 m cells, the 0.60 m x 0.50 m footprint centred on base_link, the obstacle
# layer fed by the RPLIDAR A1 on /scan, an inflation layer consistent with the planners' r_safe.
#
# Consistency (kept by test/python/test_config_costmap.py):
#  - inflation_radius (0.55 m) >= the footprint's circumscribed radius (0.39 m) and >= r_safe
#    (0.4 m, config/improved_astar.yaml), so every cell the A* penalty (eq. 6) looks at carries
#    the inflation gradient as well;
#  - obstacle_range / raytrace_range within the A1's 0.15-12 m.

footprint: [[0.30, 0.25], [0.30, -0.25], [-0.30, -0.25], [-0.30, 0.25]]  # [m] in base_link
footprint_padding: 0.0          # [m]
resolution: 0.05                # [m/cell]
transform_tolerance: 0.3        # [s] tf age accepted

obstacle_layer:
  enabled: true
  track_unknown_space: false
  combination_method: 1         # maximum
  obstacle_range: 5.0           # [m] marks obstacles up to this range
  raytrace_range: 6.0           # [m] clears free space up to this range
  observation_sources: laser_scan
  laser_scan:
    topic: /scan
    sensor_frame: laser
    data_type: LaserScan
    clearing: true
    marking: true
    inf_is_valid: true          # the A1 reports no return as inf: clear along the full beam
    expected_update_rate: 0.5   # [s] a slower /scan makes costmap_2d warn (A1: 8 Hz)
    observation_persistence: 0.0
    min_obstacle_height: 0.0
    max_obstacle_height: 2.0

inflation_layer:
  enabled: true
  inflation_radius: 0.55        # [m] cost decays to zero beyond this distance from a lethal cell
  cost_scaling_factor: 10.0     # [1/m] exponential decay of the inflated cost

static_layer:
  enabled: true
  map_topic: /map
  subscribe_to_updates: false
  track_unknown_space: false
