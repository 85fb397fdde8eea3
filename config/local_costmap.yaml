# Local costmap (move_base: local_costmap/): a rolling 5 m x 5 m window in odom around the robot,
# laser obstacles and inflation only. Common keys: costmap.yaml.
local_costmap:
  global_frame: odom
  robot_base_frame: base_link
  update_frequency: 8.0         # [Hz] the A1's scan rate
  publish_frequency: 2.0        # [Hz]
  rolling_window: true
  width: 5.0                    # [m]
  height: 5.0                   # [m]
  plugins:
    - {name: obstacle_layer, type: "costmap_2d::ObstacleLayer"}
    - {name: inflation_layer, type: "costmap_2d::InflationLayer"}
