# Global costmap (move_base: global_costmap/): the map from map_server (or the simulator's
# latched /map), what the laser sees on top of it, inflation. Common keys: costmap.yaml.
global_costmap:
  global_frame: map
  robot_base_frame: base_link
  update_frequency: 2.0         # [Hz]
  publish_frequency: 1.0        # [Hz]
  rolling_window: false
  always_send_full_costmap: false
  plugins:
    - {name: static_layer, type: "costmap_2d::StaticLayer"}
    - {name: obstacle_layer, type: "costmap_2d::ObstacleLayer"}
    - {name: inflation_layer, type: "costmap_2d::InflationLayer"}
