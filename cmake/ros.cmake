# ROS 1 targets, included from CMakeLists.txt only under catkin.
# The navigation-stack plugins are built only where nav_core and costmap_2d are found
# (Debian 12 ships neither); everything else needs only Debian's ROS packages.
find_package(catkin REQUIRED COMPONENTS roscpp)
catkin_python_setup()
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES orchard_core
  CATKIN_DEPENDS roscpp
  DEPENDS EIGEN3)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(TARGETS orchard_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
