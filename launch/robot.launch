<!-- Robot bring-up of the paper: drivers (STM32 chassis, RPLIDAR A1, base_link -> laser),
     map_server, AMCL and move_base with the improved A* and improved DWA plugins.
     Set global_planner / local_planner to compare against other nav_core planners, e.g.
     global_planner:=global_planner/GlobalPlanner local_planner:=dwa_local_planner/DWAPlannerROS. -->
<launch>
  <arg name="map_file" default="$(find orchard_plugins)/config/maps/orchard_40x20.yaml"
       doc="map_server map (YAML + image)"/>
  <arg name="base_port" default="/dev/ttyACM0"/>
  <arg name="base_baud" default="115200"/>
  <arg name="lidar_port" default="/dev/ttyUSB0"/>
  <arg name="lidar_baud" default="115200"/>
  <arg name="map_frame" default="map"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="laser_frame" default="laser"/>
  <arg name="initial_pose_x" default="1.0" doc="[m] AMCL initial pose in map"/>
  <arg name="initial_pose_y" default="2.0" doc="[m]"/>
  <arg name="initial_pose_a" default="0.0" doc="[rad]"/>
  <arg name="global_planner" default="orchard_plugins/ImprovedAStarPlanner"/>
  <arg name="local_planner" default="orchard_plugins/ImprovedDWAPlanner"/>
  <arg name="with_drivers" default="true" doc="false to run the navigation against recorded / other drivers"/>

  <include if="$(arg with_drivers)" file="$(find orchard_plugins)/launch/drivers.launch">
    <arg name="base_port" value="$(arg base_port)"/>
    <arg name="base_baud" value="$(arg base_baud)"/>
    <arg name="lidar_port" value="$(arg lidar_port)"/>
    <arg name="lidar_baud" value="$(arg lidar_baud)"/>
    <arg name="odom_frame" value="$(arg odom_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="laser_frame" value="$(arg laser_frame)"/>
  </include>

  <node pkg="map_server" type="map_server" name="map_server" args="$(arg map_file)">
    <param name="frame_id" value="$(arg map_frame)"/>
  </node>

  <node clear_params="true" pkg="amcl" type="amcl" name="amcl" output="screen">
    <rosparam file="$(find orchard_plugins)/config/amcl.yaml" command="load"/>
    <param name="global_frame_id" value="$(arg map_frame)"/>
    <param name="odom_frame_id" value="$(arg odom_frame)"/>
    <param name="base_frame_id" value="$(arg base_frame)"/>
    <param name="initial_pose_x" value="$(arg initial_pose_x)"/>
    <param name="initial_pose_y" value="$(arg initial_pose_y)"/>
    <param name="initial_pose_a" value="$(arg initial_pose_a)"/>
  </node>

  <include file="$(find orchard_plugins)/launch/move_base.launch">
    <arg name="map_frame" value="$(arg map_frame)"/>
    <arg name="odom_frame" value="$(arg odom_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="global_planner" value="$(arg global_planner)"/>
    <arg name="local_planner" value="$(arg local_planner)"/>
  </include>
</launch>
