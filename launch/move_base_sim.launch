<!-- The simulator node with a real move_base (needs the navigation stack): the check that the
     two plugins work inside move_base. Compare with the stock planners by
     global_planner:=global_planner/GlobalPlanner local_planner:=dwa_local_planner/DWAPlannerROS. -->
<launch>
  <arg name="world_file" default="$(find orchard_plugins)/config/sim_orchard_40x20.yaml"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="noise" default="true"/>
  <arg name="global_planner" default="orchard_plugins/ImprovedAStarPlanner"/>
  <arg name="local_planner" default="orchard_plugins/ImprovedDWAPlanner"/>

  <param name="/use_sim_time" value="true"/>
  <node pkg="orchard_plugins" type="orchard_sim_node" name="orchard_sim" output="screen" required="true">
    <rosparam file="$(arg world_file)" command="load"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="noise" value="$(arg noise)"/>
  </node>
  <include file="$(find orchard_plugins)/launch/move_base.launch">
    <arg name="global_planner" value="$(arg global_planner)"/>
    <arg name="local_planner" value="$(arg local_planner)"/>
  </include>
</launch>
