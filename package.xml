<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>orchard_plugins</name>
  <version>0.1.0</version>
  <description>
    Improved A*-DWA fusion navigation for orchard inter-tree weeding robots (after Xu et al.):
    a global planner (A* with an exponential safety-distance penalty, Bezier smoothing) and a local
    planner (DWA with conflict cone, lateral braking, window expansion) as nav_core plugins on a
    ROS-free C++17 core, with Python tools, a simulator and STM32 / RPLIDAR A1 drivers.
  </description>
  <maintainer email="maintainers@orchard-plugins.invalid">orchard_plugins maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_depend>pybind11-dev</build_depend>

  <!-- Everything below is in Debian 12's ROS packages: the package builds and its nodes run there. -->
  <depend>roscpp</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>move_base_msgs</depend>
  <!-- cfg/*.cfg: generated where found (cmake/ros.cmake); the move_base plugins serve them. -->
  <depend>dynamic_reconfigure</depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <!-- The move_base plugins: built only where the navigation stack is found (cmake/ros.cmake).
       Debian 12 has none of it; on Melodic / Noetic rosdep installs it. -->
  <depend condition="$ROS_DISTRO == melodic or $ROS_DISTRO == noetic">nav_core</depend>
  <depend condition="$ROS_DISTRO == melodic or $ROS_DISTRO == noetic">costmap_2d</depend>
  <depend condition="$ROS_DISTRO == melodic or $ROS_DISTRO == noetic">base_local_planner</depend>
  <depend condition="$ROS_DISTRO == melodic or $ROS_DISTRO == noetic">pluginlib</depend>
  <depend condition="$ROS_DISTRO == melodic or $ROS_DISTRO == noetic">diagnostic_msgs</depend>
  <depend condition="$ROS_DISTRO == melodic or $ROS_DISTRO == noetic">mbf_costmap_core</depend>
  <depend condition="$ROS_DISTRO == melodic or $ROS_DISTRO == noetic">mbf_msgs</depend>

  <!-- The robot bring-up (launch/robot.launch) runs these; they are not needed to build. -->
  <exec_depend condition="$ROS_DISTRO == melodic or $ROS_DISTRO == noetic">move_base</exec_depend>
  <exec_depend condition="$ROS_DISTRO == melodic or $ROS_DISTRO == noetic">amcl</exec_depend>
  <exec_depend condition="$ROS_DISTRO == melodic or $ROS_DISTRO == noetic">map_server</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>

  <export>
    <nav_core plugin="${prefix}/orchard_plugins_global.xml"/>
    <nav_core plugin="${prefix}/orchard_plugins_local.xml"/>
    <mbf_costmap_core plugin="${prefix}/orchard_plugins_mbf.xml"/>
  </export>
</package>
