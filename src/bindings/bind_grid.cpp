// Placeholder until this topic's bindings land; replaced wholesale by its owner.
#include <pybind11/pybind11.h>

namespace orchard_plugins {
namespace bindings {
void defineGrid(pybind11::module& /*m*/) {}
}  // namespace bindings
}  // namespace orchard_plugins
