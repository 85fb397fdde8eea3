<!-- The simulator node with a real move_base (needs the navigation stack): the check that the
     two plugins work inside move_base, and the comparison with the stock planners on equal terms.

     Stock stack: global_planner:=global_planner/GlobalPlanner local_planner:=dwa_local_planner/DWAPlannerROS.
     The robot, the limits and the planning rate are set for both stacks alike by the arguments
     below (each empty argument leaves the YAML / the planner's default in force):
       footprint        costmap footprint, e.g. "[[0.3,0.25],[0.3,-0.25],[-0.3,-0.25],[-0.3,0.25]]"
                        (config/costmap.yaml's); "[]" = none: costmap_2d then uses robot_radius
       robot_radius     [m] costmap robot_radius (used only with footprint "[]")
       max_vel_x, max_vel_theta, acc_lim_x, acc_lim_theta
                        [m/s], [rad/s], [m/s^2], [rad/s^2]: ImprovedDWAPlanner and DWAPlannerROS
                        (max_vel_x also as its max_vel_trans); target_vel_x [m/s] for ours only
       planner_frequency [Hz] move_base's (config/move_base.yaml: 0 = plan on request)
     The stock configuration docs/ros.md saw fail ("Robot is oscillating", 2026-12-14; it reached
     the goal on 2026-12-17, so the failure depends on the run):
       global_planner:=global_planner/GlobalPlanner local_planner:=dwa_local_planner/DWAPlannerROS
       footprint:="[]" robot_radius:=0.46 planner_frequency:=1.0
     All of these rows, run and tabulated: python -m orchard_plugins.ros.compare_stock -->
<launch>
  <arg name="world_file" default="$(find orchard_plugins)/config/sim_orchard_40x20.yaml"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="noise" default="true"/>
  <arg name="global_planner" default="orchard_plugins/ImprovedAStarPlanner"/>
  <arg name="local_planner" default="orchard_plugins/ImprovedDWAPlanner"/>
  <arg name="footprint" default=""/>
  <arg name="robot_radius" default=""/>
  <arg name="max_vel_x" default=""/>
  <arg name="max_vel_theta" default=""/>
  <arg name="acc_lim_x" default=""/>
  <arg name="acc_lim_theta" default=""/>
  <arg name="target_vel_x" default=""/>
  <arg name="planner_frequency" default=""/>

  <param name="/use_sim_time" value="true"/>
  <node clear_params="true" pkg="orchard_plugins" type="orchard_sim_node" name="orchard_sim" output="screen" required="true">
    <rosparam file="$(arg world_file)" command="load"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="noise" value="$(arg noise)"/>
  </node>
  <include file="$(find orchard_plugins)/launch/move_base.launch">
    <arg name="global_planner" value="$(arg global_planner)"/>
    <arg name="local_planner" value="$(arg local_planner)"/>
  </include>
  <group ns="move_base">
    <group unless="$(eval footprint == '')">
      <param name="global_costmap/footprint" type="str" value="$(arg footprint)"/>
      <param name="local_costmap/footprint" type="str" value="$(arg footprint)"/>
    </group>
    <group unless="$(eval robot_radius == '')">
      <param name="global_costmap/robot_radius" type="double" value="$(arg robot_radius)"/>
      <param name="local_costmap/robot_radius" type="double" value="$(arg robot_radius)"/>
    </group>
    <group unless="$(eval max_vel_x == '')">
      <param name="ImprovedDWAPlanner/max_vel_x" type="double" value="$(arg max_vel_x)"/>
      <param name="DWAPlannerROS/max_vel_x" type="double" value="$(arg max_vel_x)"/>
      <param name="DWAPlannerROS/max_vel_trans" type="double" value="$(arg max_vel_x)"/>
    </group>
    <group unless="$(eval max_vel_theta == '')">
      <param name="ImprovedDWAPlanner/max_vel_theta" type="double" value="$(arg max_vel_theta)"/>
      <param name="DWAPlannerROS/max_vel_theta" type="double" value="$(arg max_vel_theta)"/>
    </group>
    <group unless="$(eval acc_lim_x == '')">
      <param name="ImprovedDWAPlanner/acc_lim_x" type="double" value="$(arg acc_lim_x)"/>
      <param name="DWAPlannerROS/acc_lim_x" type="double" value="$(arg acc_lim_x)"/>
    </group>
    <group unless="$(eval acc_lim_theta == '')">
      <param name="ImprovedDWAPlanner/acc_lim_theta" type="double" value="$(arg acc_lim_theta)"/>
      <param name="DWAPlannerROS/acc_lim_theta" type="double" value="$(arg acc_lim_theta)"/>
    </group>
    <group unless="$(eval target_vel_x == '')">
      <param name="ImprovedDWAPlanner/target_vel_x" type="double" value="$(arg target_vel_x)"/>
    </group>
    <group unless="$(eval planner_frequency == '')">
      <param name="planner_frequency" type="double" value="$(arg planner_frequency)"/>
    </group>
  </group>
</launch>
