<!-- Simulation bring-up without hardware and without the navigation stack: the orchard
     simulator node (robot, RPLIDAR A1 model, odometry, localisation stand-in, map) and the
     standalone navigation node with move_base's interface hosting the same core planners.
     Send goals on the move_base action or /move_base_simple/goal. -->
<launch>
  <arg name="world_file" default="$(find orchard_plugins)/config/sim_orchard_40x20.yaml"
       doc="simulator world: OrchardSpec fields under world:, start: [x, y, yaw]"/>
  <arg name="real_time_factor" default="1.0" doc="sim seconds per wall second"/>
  <arg name="seed" default="0"/>
  <arg name="noise" default="true" doc="false: no slip, localisation error or lidar noise"/>
  <arg name="map_frame" default="map"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="laser_frame" default="laser"/>
  <arg name="sensor_timeout" default="1.0" doc="[s] a silent scan/odom stops the robot and aborts the goal"/>
  <arg name="astar_preset" default="improved" doc="improved | traditional"/>
  <arg name="dwa_preset" default="improved" doc="improved | traditional"/>
  <arg name="sim_params" default="" doc="extra YAML for the simulator (obstacles, robot, lidar)"/>
  <arg name="safety_layer" default="false" doc="true: orchard_safety_node between the navigation node (cmd_vel_in) and the simulator (cmd_vel)"/>

  <param name="/use_sim_time" value="true"/>

  <node clear_params="true" pkg="orchard_plugins" type="orchard_sim_node" name="orchard_sim" output="screen" required="true">
    <rosparam file="$(arg world_file)" command="load"/>
    <rosparam if="$(eval sim_params != '')" file="$(arg sim_params)" command="load"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="noise" value="$(arg noise)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="laser_frame" value="$(arg laser_frame)"/>
  </node>

  <node clear_params="true" pkg="orchard_plugins" type="orchard_nav_node" name="move_base" output="screen">
    <remap if="$(arg safety_layer)" from="cmd_vel" to="cmd_vel_in"/>
    <rosparam file="$(find orchard_plugins)/config/costmap.yaml" command="load" ns="global_costmap"/>
    <rosparam file="$(find orchard_plugins)/config/costmap.yaml" command="load" ns="local_costmap"/>
    <rosparam file="$(find orchard_plugins)/config/global_costmap.yaml" command="load"/>
    <rosparam file="$(find orchard_plugins)/config/local_costmap.yaml" command="load"/>
    <rosparam file="$(find orchard_plugins)/config/move_base.yaml" command="load"/>
    <rosparam file="$(find orchard_plugins)/config/improved_astar.yaml" command="load"/>
    <rosparam file="$(find orchard_plugins)/config/improved_dwa.yaml" command="load"/>
    <param name="ImprovedAStarPlanner/preset" value="$(arg astar_preset)"/>
    <param name="ImprovedDWAPlanner/preset" value="$(arg dwa_preset)"/>
    <param name="global_frame" value="$(arg map_frame)"/>
    <param name="robot_base_frame" value="$(arg base_frame)"/>
    <param name="sensor_timeout" value="$(arg sensor_timeout)"/>
  </node>
  <node if="$(arg safety_layer)" clear_params="true" pkg="orchard_plugins" type="orchard_safety_node" name="orchard_safety" output="screen">
    <param name="footprint_param" value="/move_base/local_costmap/footprint"/>
    <param name="base_frame" value="$(arg base_frame)"/>
  </node>
</launch>
