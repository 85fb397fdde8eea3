// Internal helper of the bindings: poses (anything with x, y and yaw: Pose2D, TrajPose) -> a
// new (N, 3) float64 numpy array, one pose a row.
#pragma once

#include <pybind11/numpy.h>

#include <vector>

namespace orchard_plugins {
namespace bindings {

template <typename Pose>
pybind11::array_t<double> posesArray(const std::vector<Pose>& poses) {
  pybind11::array_t<double> a({static_cast<pybind11::ssize_t>(poses.size()), static_cast<pybind11::ssize_t>(3)});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    m(i, 0) = poses[i].x;
    m(i, 1) = poses[i].y;
    m(i, 2) = poses[i].yaw;
  }
  return a;
}

}  // namespace bindings
}  // namespace orchard_plugins
