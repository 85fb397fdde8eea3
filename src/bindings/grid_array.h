// Internal helper of the bindings: a numpy cost array -> GridView without a copy, or a clear
// ValueError naming what is wrong (dtype, shape, layout, resolution, origin).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <string>
#include <utility>

#include "orchard_plugins/grid.h"

namespace orchard_plugins {
namespace bindings {

/// Checks `costs` is a 2-D C-contiguous uint8 array (rows = y, cols = x) and returns a view of
/// it. Throws py::value_error otherwise. An array with zero rows or columns is allowed (the
/// caller reports an empty map); the resolution and origin are not checked here.
inline GridView gridFromArray(const pybind11::array& costs, double resolution,
                              std::pair<double, double> origin, const char* what = "costs") {
  namespace py = pybind11;
  if (!costs.dtype().is(py::dtype::of<std::uint8_t>()))
    throw py::value_error(std::string(what) + " must have dtype uint8 (got " +
                          std::string(py::str(costs.dtype())) + ")");
  if (costs.ndim() != 2)
    throw py::value_error(std::string(what) + " must be a 2-D array (rows = y, cols = x), got " +
                          std::to_string(costs.ndim()) + " dimension(s)");
  if (!(costs.flags() & py::array::c_style))
    throw py::value_error(std::string(what) +
                          " must be C-contiguous (use numpy.ascontiguousarray)");
  if (costs.shape(0) > (1 << 30) || costs.shape(1) > (1 << 30) ||
      static_cast<double>(costs.shape(0)) * static_cast<double>(costs.shape(1)) > 2.0e9)
    throw py::value_error(std::string(what) + " is too large");
  return GridView(static_cast<const std::uint8_t*>(costs.data()), static_cast<int>(costs.shape(1)),
                  static_cast<int>(costs.shape(0)), resolution, origin.first, origin.second);
}

}  // namespace bindings
}  // namespace orchard_plugins
