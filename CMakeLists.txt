# One build for three front doors: catkin (catkin_make / catkin build), colcon, and
# scikit-build-core (`pip install .`). The libraries (the core, the device codecs) and the two
# pybind11 modules are the same targets in all three; only install destinations and the optional
# ROS targets differ.
cmake_minimum_required(VERSION 3.10)  # Ubuntu 18.04 (Melodic) ships 3.10
project(orchard_plugins VERSION 0.1.0 LANGUAGES CXX)

# C++17 without features GCC 7 lacks (no <filesystem>, no std::execution, no CTAD-heavy code).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the core is linked into the Python module
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ORCHARD_BUILD_PYTHON "Build the pybind11 modules orchard_plugins._core and ._devices" ON)
option(ORCHARD_BUILD_TESTS "Build the gtest suite of the core" ON)
option(ORCHARD_INPLACE_MODULE
       "Development: put _core and _devices next to the sources in python/orchard_plugins (PYTHONPATH=python)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# catkin is looked for only when not driven by pip; the ROS targets live in cmake/ros.cmake.
set(ORCHARD_WITH_CATKIN OFF)
if(NOT DEFINED SKBUILD_PROJECT_NAME AND NOT ORCHARD_NO_ROS)
  # catkin's CMake imports catkin_pkg with PYTHON_EXECUTABLE; a pyenv or venv python3 first on
  # PATH lacks it, so prefer the system interpreter that Debian's / ROS's catkin is built for.
  if(NOT DEFINED PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python used by catkin")
  endif()
  find_package(catkin QUIET)
  if(catkin_FOUND)
    set(ORCHARD_WITH_CATKIN ON)
  endif()
endif()

# ---------------------------------------------------------------------------------------------
# The ROS-free core (the planners, the tracker, the fusion loop): every .cpp directly in src/ and
# in src/critics (the DWA's score terms, one a file) and src/dwa (the parts of the DWA's cycle) is
# core by definition (adapters are in src/ros, bindings in src/bindings, the device codecs in
# src/devices), so the glob cannot pull in a ROS file or a codec.
file(GLOB ORCHARD_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/critics/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/dwa/*.cpp)
add_library(orchard_core STATIC ${ORCHARD_CORE_SOURCES})
target_link_libraries(orchard_core PUBLIC Eigen3::Eigen)

# The device codecs (RPLIDAR A1, STM32 chassis, differential-drive kinematics): every .cpp in
# src/devices (headers in include/orchard_plugins/devices). A library of their own, so a planner
# user does not carry serial codecs and a driver user does not build the planners; the two share
# header-only headers (pose.h, call_mutex.h), never a library (test/python/test_module_split.py).
file(GLOB ORCHARD_DEVICES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/devices/*.cpp)
add_library(orchard_devices STATIC ${ORCHARD_DEVICES_SOURCES})

foreach(library orchard_core orchard_devices)
  target_include_directories(${library} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${library} PRIVATE -Wall -Wextra -Wpedantic)
  endif()
endforeach()

if(ORCHARD_WITH_CATKIN)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/ros.cmake)
endif()

# ---------------------------------------------------------------------------------------------
# Python modules: private _core (the planners, src/bindings/*.cpp), re-exported by
# orchard_plugins/__init__.py, and private _devices (the device codecs, src/bindings/devices/),
# used by orchard_plugins.drivers and the driver nodes. Each links its own library only.
if(ORCHARD_BUILD_PYTHON)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.4 CONFIG REQUIRED)
  file(GLOB ORCHARD_CORE_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/bindings/*.cpp)
  pybind11_add_module(_core MODULE ${ORCHARD_CORE_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE orchard_core)
  file(GLOB ORCHARD_DEVICES_BINDING_SOURCES CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/src/bindings/devices/*.cpp)
  pybind11_add_module(_devices MODULE ${ORCHARD_DEVICES_BINDING_SOURCES})
  target_link_libraries(_devices PRIVATE orchard_devices)
  set(ORCHARD_PYTHON_MODULES _core _devices)
  if(DEFINED SKBUILD_PROJECT_NAME)
    install(TARGETS ${ORCHARD_PYTHON_MODULES} LIBRARY DESTINATION orchard_plugins)
    # The shipped benchmark scenarios travel with the package, so `orchard-nav demo` and
    # `orchard-nav bench s3_lateral_cut_in.yaml` work from any directory after `pip install .`.
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/ DESTINATION orchard_plugins/scenarios
            FILES_MATCHING PATTERN "*.yaml")
  elseif(ORCHARD_INPLACE_MODULE)
    set_target_properties(${ORCHARD_PYTHON_MODULES} PROPERTIES LIBRARY_OUTPUT_DIRECTORY
      ${CMAKE_CURRENT_SOURCE_DIR}/python/orchard_plugins)
  elseif(ORCHARD_WITH_CATKIN)
    set_target_properties(${ORCHARD_PYTHON_MODULES} PROPERTIES LIBRARY_OUTPUT_DIRECTORY
      ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})
    install(TARGETS ${ORCHARD_PYTHON_MODULES} LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
  else()
    set_target_properties(${ORCHARD_PYTHON_MODULES} PROPERTIES LIBRARY_OUTPUT_DIRECTORY
      ${CMAKE_BINARY_DIR}/python/orchard_plugins)
  endif()
endif()

# ---------------------------------------------------------------------------------------------
# gtests: one executable per test/cpp/test_*.cpp, linked against the core only, and one per
# test/cpp/devices/test_*.cpp, linked against the device codecs only (so each library building
# and passing without the other and without any ROS header is proven by every test run).
if(ORCHARD_BUILD_TESTS AND NOT DEFINED SKBUILD_PROJECT_NAME)
  find_package(GTest CONFIG QUIET)
  if(NOT GTest_FOUND)
    find_package(GTest MODULE)
  endif()
  if(GTest_FOUND OR GTEST_FOUND)
    enable_testing()
    include(GoogleTest)
    file(GLOB ORCHARD_CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/cpp/test_*.cpp)
    file(GLOB ORCHARD_DEVICES_TEST_SOURCES CONFIGURE_DEPENDS
         ${CMAKE_CURRENT_SOURCE_DIR}/test/cpp/devices/test_*.cpp)
    function(orchard_add_gtests library)
      foreach(test_source ${ARGN})
        get_filename_component(test_name ${test_source} NAME_WE)
        add_executable(${test_name} ${test_source})
        target_link_libraries(${test_name} PRIVATE ${library} GTest::gtest GTest::gtest_main)
        # A hang (a loop that garbage input never ends) fails the test instead of stalling the run.
        gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
      endforeach()
    endfunction()
    orchard_add_gtests(orchard_core ${ORCHARD_CORE_TEST_SOURCES})
    orchard_add_gtests(orchard_devices ${ORCHARD_DEVICES_TEST_SOURCES})
  else()
    message(WARNING "googletest not found: the C++ tests are not built")
  endif()
endif()
