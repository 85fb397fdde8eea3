# ROS 1 targets, included from CMakeLists.txt only under catkin.
#
# Everything here except the move_base plugins needs only packages that Debian 12 ships
# (roscpp, the message packages, tf2_ros). The plugins are built only where the navigation stack
# is found: nav_core + costmap_2d (+ base_local_planner for the local planner's odometry helper),
# and pluginlib. The move_base_flex (mbf_costmap_core) interface is added where that is found.
#
# Note for Debian 12: its `pluginlib-dev` is ROS 2's pluginlib (ament), whose CMake config fails
# under catkin, so pluginlib is looked for only once nav_core and costmap_2d were found (they
# never are on Debian, where a navigation stack built from source brings ROS 1's pluginlib too).

set(ORCHARD_ROS_COMPONENTS roscpp geometry_msgs nav_msgs sensor_msgs visualization_msgs
    tf2 tf2_ros tf2_geometry_msgs)
find_package(catkin REQUIRED COMPONENTS ${ORCHARD_ROS_COMPONENTS})

# catkin finds its interpreter as PYTHON_EXECUTABLE; make pybind11's FindPython use the same
# one (Debian's rospy and catkin live on /usr/bin/python3, not on whichever python3 is on PATH).
if(DEFINED PYTHON_EXECUTABLE AND NOT DEFINED Python_EXECUTABLE)
  set(Python_EXECUTABLE ${PYTHON_EXECUTABLE})
endif()
# Find that interpreter with its development files now: packages found below (ROS 2-era ament
# configs that Debian ships, e.g. angles) may find Python3 with the interpreter only, and
# pybind11 would then pick that incomplete Python3 (no Python3_add_library).
if(ORCHARD_BUILD_PYTHON AND NOT CMAKE_VERSION VERSION_LESS 3.12)
  find_package(Python COMPONENTS Interpreter Development REQUIRED)
endif()

# --- optional navigation stack --------------------------------------------------------------
set(ORCHARD_WITH_NAV OFF)
set(ORCHARD_WITH_MBF OFF)
find_package(nav_core QUIET)
find_package(costmap_2d QUIET)
if(nav_core_FOUND AND costmap_2d_FOUND)
  find_package(pluginlib QUIET)
  find_package(base_local_planner QUIET)
  find_package(diagnostic_msgs QUIET)  # the local planner's re-plan cause counts
  if(pluginlib_FOUND AND base_local_planner_FOUND AND diagnostic_msgs_FOUND)
    set(ORCHARD_WITH_NAV ON)
    find_package(mbf_costmap_core QUIET)
    find_package(mbf_msgs QUIET)
    if(mbf_costmap_core_FOUND AND mbf_msgs_FOUND)
      set(ORCHARD_WITH_MBF ON)
    endif()
  endif()
endif()
if(ORCHARD_WITH_NAV)
  message(STATUS "orchard_plugins: navigation stack found, building the move_base plugins"
                 " (move_base_flex interface: ${ORCHARD_WITH_MBF})")
else()
  message(STATUS "orchard_plugins: nav_core / costmap_2d / base_local_planner / pluginlib / diagnostic_msgs not all"
                 " found: the move_base plugins are not built")
endif()

# --- dynamic_reconfigure (Debian 12 ships it: python3-dynamic-reconfigure,
# libdynamic-reconfigure-config-init-mutex-dev) ----------------------------------------------
# cfg/*.cfg: every field of AStarParams / DWAParams with the structs' defaults
# (test/python/test_config_dynreconf.py). Generated wherever dynamic_reconfigure is found, so the
# Debian build (no navigation stack) still proves the configs generate; the plugins serve them.
# catkin_python_setup() must come first (dynamic_reconfigure checks the order).
catkin_python_setup()
find_package(dynamic_reconfigure QUIET)
set(ORCHARD_WITH_DYNRECONF OFF)
if(dynamic_reconfigure_FOUND)
  set(ORCHARD_WITH_DYNRECONF ON)
  generate_dynamic_reconfigure_options(cfg/ImprovedAStarPlanner.cfg cfg/ImprovedDWAPlanner.cfg)
endif()
message(STATUS "orchard_plugins: dynamic_reconfigure configs: ${ORCHARD_WITH_DYNRECONF}")

set(ORCHARD_CATKIN_DEPENDS ${ORCHARD_ROS_COMPONENTS})
if(ORCHARD_WITH_DYNRECONF)
  list(APPEND ORCHARD_CATKIN_DEPENDS dynamic_reconfigure)
endif()
set(ORCHARD_NAV_INCLUDE_DIRS "")
set(ORCHARD_NAV_LIBRARIES "")
if(ORCHARD_WITH_NAV)
  list(APPEND ORCHARD_CATKIN_DEPENDS nav_core costmap_2d base_local_planner pluginlib diagnostic_msgs)
  list(APPEND ORCHARD_NAV_INCLUDE_DIRS ${nav_core_INCLUDE_DIRS} ${costmap_2d_INCLUDE_DIRS}
       ${pluginlib_INCLUDE_DIRS} ${base_local_planner_INCLUDE_DIRS} ${diagnostic_msgs_INCLUDE_DIRS})
  list(APPEND ORCHARD_NAV_LIBRARIES ${nav_core_LIBRARIES} ${costmap_2d_LIBRARIES}
       ${pluginlib_LIBRARIES} ${base_local_planner_LIBRARIES})
  if(ORCHARD_WITH_MBF)
    list(APPEND ORCHARD_CATKIN_DEPENDS mbf_costmap_core mbf_msgs)
    list(APPEND ORCHARD_NAV_INCLUDE_DIRS ${mbf_costmap_core_INCLUDE_DIRS} ${mbf_msgs_INCLUDE_DIRS})
    list(APPEND ORCHARD_NAV_LIBRARIES ${mbf_costmap_core_LIBRARIES} ${mbf_msgs_LIBRARIES})
  endif()
endif()

set(ORCHARD_CATKIN_LIBRARIES orchard_core orchard_devices)
if(ORCHARD_WITH_NAV)
  list(APPEND ORCHARD_CATKIN_LIBRARIES orchard_global_planner orchard_local_planner)
endif()
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${ORCHARD_CATKIN_LIBRARIES}
  CATKIN_DEPENDS ${ORCHARD_CATKIN_DEPENDS}
  DEPENDS EIGEN3)

# --- the move_base plugins (thin adapters over orchard_core) --------------------------------
if(ORCHARD_WITH_NAV)
  # Transforms, plan pruning and message conversion shared by both adapters.
  add_library(orchard_ros_utils STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/ros/ros_utils.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/src/ros/ros_params.cpp)
  target_include_directories(orchard_ros_utils PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src/ros)
  target_include_directories(orchard_ros_utils SYSTEM PUBLIC
    ${catkin_INCLUDE_DIRS} ${ORCHARD_NAV_INCLUDE_DIRS})
  target_link_libraries(orchard_ros_utils PUBLIC orchard_core ${catkin_LIBRARIES}
    ${ORCHARD_NAV_LIBRARIES})
  if(ORCHARD_WITH_DYNRECONF)
    # The generated <orchard_plugins/*Config.h> live in the devel space's include directory.
    target_include_directories(orchard_ros_utils SYSTEM PUBLIC
      ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION} ${dynamic_reconfigure_INCLUDE_DIRS})
    target_link_libraries(orchard_ros_utils PUBLIC ${dynamic_reconfigure_LIBRARIES})
    target_compile_definitions(orchard_ros_utils PUBLIC ORCHARD_WITH_DYNRECONF=1)
    add_dependencies(orchard_ros_utils ${PROJECT_NAME}_gencfg)
  endif()

  add_library(orchard_global_planner SHARED
    ${CMAKE_CURRENT_SOURCE_DIR}/src/ros/improved_astar_planner.cpp)
  add_library(orchard_local_planner SHARED
    ${CMAKE_CURRENT_SOURCE_DIR}/src/ros/improved_dwa_planner.cpp)
  foreach(plugin orchard_global_planner orchard_local_planner)
    target_link_libraries(${plugin} PRIVATE orchard_ros_utils)
    if(ORCHARD_WITH_MBF)
      target_compile_definitions(${plugin} PRIVATE ORCHARD_WITH_MBF=1)
    endif()
    if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
      target_compile_options(${plugin} PRIVATE -Wall -Wextra)
    endif()
    if(catkin_EXPORTED_TARGETS)
      add_dependencies(${plugin} ${catkin_EXPORTED_TARGETS})
    endif()
  endforeach()

  install(TARGETS orchard_global_planner orchard_local_planner
    ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

  # gtests of the plugins themselves (test/ros_cpp/): a Costmap2DROS, a tf2 buffer and a ROS
  # node, so they run under rostest (it brings the master): `catkin_make run_tests` or
  # `rostest orchard_plugins plugins.test`. Only here, where the navigation stack was found.
  if(CATKIN_ENABLE_TESTING)
    find_package(rostest QUIET)
    if(rostest_FOUND)
      file(GLOB ORCHARD_ROS_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test/ros_cpp/test_*.cpp)
      add_rostest_gtest(orchard_ros_plugins_gtest test/ros_cpp/plugins.test ${ORCHARD_ROS_TEST_SOURCES})
      if(TARGET orchard_ros_plugins_gtest)
        target_link_libraries(orchard_ros_plugins_gtest orchard_global_planner orchard_local_planner
          orchard_ros_utils)
        target_include_directories(orchard_ros_plugins_gtest PRIVATE
          ${CMAKE_CURRENT_SOURCE_DIR}/test/ros_cpp)
        if(ORCHARD_WITH_MBF)
          target_compile_definitions(orchard_ros_plugins_gtest PRIVATE ORCHARD_WITH_MBF=1)
        endif()
      endif()
    endif()
  endif()
endif()

# --- installed files -------------------------------------------------------------------------
# The rospy nodes (shebang `/usr/bin/env python3`, each calls a main() in orchard_plugins.ros or
# orchard_plugins.drivers): every executable in nodes/.
file(GLOB ORCHARD_NODE_SCRIPTS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*)
if(ORCHARD_NODE_SCRIPTS)
  catkin_install_python(PROGRAMS ${ORCHARD_NODE_SCRIPTS}
    DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
install(FILES orchard_plugins_global.xml orchard_plugins_local.xml orchard_plugins_mbf.xml
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(TARGETS orchard_core orchard_devices
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
