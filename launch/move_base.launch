<!-- move_base with the orchard costmaps and (by default) the two orchard_plugins planners.
     Included by robot.launch and move_base_sim.launch. -->
<launch>
  <arg name="map_frame" default="map"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="global_planner" default="orchard_plugins/ImprovedAStarPlanner"/>
  <arg name="local_planner" default="orchard_plugins/ImprovedDWAPlanner"/>
  <arg name="odom_topic" default="odom"/>
  <arg name="safety_layer" default="true" doc="orchard_safety_node between move_base (cmd_vel_in) and the base (cmd_vel)"/>

  <node clear_params="true" pkg="move_base" type="move_base" name="move_base" output="screen">
    <remap if="$(arg safety_layer)" from="cmd_vel" to="cmd_vel_in"/>
    <rosparam file="$(find orchard_plugins)/config/costmap.yaml" command="load" ns="global_costmap"/>
    <rosparam file="$(find orchard_plugins)/config/costmap.yaml" command="load" ns="local_costmap"/>
    <rosparam file="$(find orchard_plugins)/config/global_costmap.yaml" command="load"/>
    <rosparam file="$(find orchard_plugins)/config/local_costmap.yaml" command="load"/>
    <rosparam file="$(find orchard_plugins)/config/move_base.yaml" command="load"/>
    <rosparam file="$(find orchard_plugins)/config/improved_astar.yaml" command="load"/>
    <rosparam file="$(find orchard_plugins)/config/improved_dwa.yaml" command="load"/>
    <param name="base_global_planner" value="$(arg global_planner)"/>
    <param name="base_local_planner" value="$(arg local_planner)"/>
    <param name="global_costmap/global_frame" value="$(arg map_frame)"/>
    <param name="global_costmap/robot_base_frame" value="$(arg base_frame)"/>
    <param name="local_costmap/global_frame" value="$(arg odom_frame)"/>
    <param name="local_costmap/robot_base_frame" value="$(arg base_frame)"/>
    <param name="ImprovedDWAPlanner/odom_topic" value="$(arg odom_topic)"/>
  </node>
  <node if="$(arg safety_layer)" clear_params="true" pkg="orchard_plugins" type="orchard_safety_node" name="orchard_safety" output="screen">
    <param name="footprint_param" value="/move_base/local_costmap/footprint"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <remap from="odom" to="$(arg odom_topic)"/>
  </node>
</launch>
