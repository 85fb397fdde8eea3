// orchard_plugins._devices: the device codecs' pybind11 module (RPLIDAR A1, STM32 chassis,
// differential-drive kinematics), linked against orchard_devices only: no planner code in it.
#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace orchard_plugins {
namespace bindings {
void defineProtocols(py::module& m);  // bind_protocols.cpp: RPLIDAR A1 and STM32 codecs, wheel kinematics
}  // namespace bindings
}  // namespace orchard_plugins

PYBIND11_MODULE(_devices, m) {
  m.doc() = "Device codecs of orchard_plugins: RPLIDAR A1, STM32 chassis, differential drive";
  orchard_plugins::bindings::defineProtocols(m);
}
