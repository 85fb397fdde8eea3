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
  <depend>roscpp</depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <exec_depend>rospy</exec_depend>

  <export>
  </export>
</package>
