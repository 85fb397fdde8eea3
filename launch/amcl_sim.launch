<!-- robot.launch's bring-up without hardware: the simulator node in place of the drivers (its
     scan, wheel odometry and odom -> base_link -> laser tf), map_server with the shipped map,
     AMCL with config/amcl.yaml publishing map -> odom, and move_base with both plugins (needs
     the navigation stack). The simulator's own map and localisation stand-in are off (its map
     is moved to sim_map), so every map -> base_link the planners see is AMCL's; the simulator's
     ~ground_truth is the judge. -->
<launch>
  <arg name="world_file" default="$(find orchard_plugins)/config/sim_orchard_40x20.yaml"/>
  <arg name="map_file" default="$(find orchard_plugins)/config/maps/orchard_40x20.yaml"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="noise" default="true"/>
  <arg name="initial_pose_x" default="1.0"/>
  <arg name="initial_pose_y" default="2.0"/>
  <arg name="initial_pose_a" default="0.0"/>

  <param name="/use_sim_time" value="true"/>
  <node clear_params="true" pkg="orchard_plugins" type="orchard_sim_node" name="orchard_sim" output="screen" required="true">
    <rosparam file="$(arg world_file)" command="load"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="noise" value="$(arg noise)"/>
    <param name="publish_map_odom" value="false"/>
    <remap from="map" to="sim_map"/>
  </node>
  <include file="$(find orchard_plugins)/launch/robot.launch">
    <arg name="with_drivers" value="false"/>
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="initial_pose_x" value="$(arg initial_pose_x)"/>
    <arg name="initial_pose_y" value="$(arg initial_pose_y)"/>
    <arg name="initial_pose_a" value="$(arg initial_pose_a)"/>
  </include>
</launch>
