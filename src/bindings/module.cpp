// orchard_plugins._core: the planners' pybind11 module. One bind_*.cpp per topic defines its part.
// The device codecs are a module of their own, orchard_plugins._devices (devices/module.cpp).
#include <pybind11/pybind11.h>

#include "orchard_plugins/version.h"

namespace py = pybind11;

namespace orchard_plugins {
namespace bindings {
void defineGrid(py::module& m);            // bind_grid.cpp: Costmap views, distance field
void defineGlobalPlanner(py::module& m);   // bind_global_planner.cpp: improved A*, smoother
void defineFootprint(py::module& m);       // bind_footprint.cpp: robot footprint and its collision test
void defineLocalPlanner(py::module& m);    // bind_local_planner.cpp: DWA, tracker, fusion, kinematics
void defineSafetyLayer(py::module& m);     // bind_safety_layer.cpp: stop / slow-down zones on the raw scan
}  // namespace bindings
}  // namespace orchard_plugins

PYBIND11_MODULE(_core, m) {
  m.doc() = "ROS-free C++17 core of orchard_plugins (improved A*-DWA fusion, Xu et al.)";
  m.attr("__version__") = orchard_plugins::version();
  orchard_plugins::bindings::defineGrid(m);
  orchard_plugins::bindings::defineGlobalPlanner(m);
  orchard_plugins::bindings::defineFootprint(m);
  orchard_plugins::bindings::defineLocalPlanner(m);
  orchard_plugins::bindings::defineSafetyLayer(m);
}
